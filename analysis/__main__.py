"""`python -m analysis`: run the figures' sweeps that the store lacks, then draw every figure into figures/.

    python -m analysis                          # smoke scale: the sweeps in minutes, then the six figures
    python -m analysis --scale paper            # the paper's design (days on 2 cores: see README)
    python -m analysis --no-run --figures s0    # redraw s0 from the runs already in the store
    python -m analysis -- learner=oracle,constant_velocity   # extra overrides for every sweep

A sweep that the export (results/<scale>/<sweep>/, written by `python -m analysis.export`) holds is drawn from
it and not run, so a committed export draws the figures on a machine without the store (--from-store: ignore
the export). Each figure is written as PNG and PDF (and its mean/CI table as CSV) and logged to the parent run of the
figure's first sweep, under `figures/`. Exits non-zero if a sweep failed or a figure could not be drawn.
"""

from __future__ import annotations

import argparse
import importlib.util
import os
import sys
from pathlib import Path
from typing import TYPE_CHECKING

import matplotlib
import pandas as pd

from analysis import export, runner
from analysis.figures import Figure, select, sweeps_of
from analysis.runs import SweepRuns, load_sweep, load_sweep_parents
from analysis.stats import summarize

ROOT = Path(__file__).resolve().parent.parent
os.environ.setdefault("HRI_BENCH_SWEEPS", str(ROOT / "sweeps"))  # for modules that compose conf/ (as __main__ does)

if TYPE_CHECKING:
    from analysis.trajectories import EpisodeSource


def parse(argv: list[str] | None) -> argparse.Namespace:
    p = argparse.ArgumentParser(prog="python -m analysis", description=__doc__.split("\n")[0])
    p.add_argument("--scale", choices=("smoke", "paper"), default="smoke", help="sweep size (default: smoke)")
    p.add_argument("--figures", type=lambda s: [x for x in s.split(",") if x], default=None,
                   help="comma-separated subset of s0,s0_unbounded,mods,simmods,aggressive,transfer (default: all)")
    p.add_argument("--out", type=Path, default=Path("figures"), help="output directory (default: figures/)")
    p.add_argument("--no-run", action="store_true", help="draw from the store only; run no sweep")
    p.add_argument("--rerun", action="store_true",
                   help="invoke every sweep even if its last run finished (finished trials are still skipped)")
    p.add_argument("--tracking-uri", default=None, help="MLflow store (default: sqlite:///<cwd>/mlflow.db)")
    p.add_argument("--experiment", default="hri_bench", help="MLflow experiment (default: hri_bench)")
    p.add_argument("--results", type=Path, default=export.RESULTS,
                   help="export to draw from where it has the sweep (default: results/)")
    p.add_argument("--from-store", action="store_true", help="ignore the export: draw from (and run into) the store")
    p.add_argument("overrides", nargs="*", help="Hydra overrides passed to every sweep (after --)")
    return p.parse_args(argv)


def in_export(name: str, args: argparse.Namespace) -> bool:
    return not args.from_store and export.exported(args.results, args.scale, name)


def sweep_runs(name: str, args: argparse.Namespace, uri: str) -> SweepRuns:
    """The sweep's trials from the export if it has them, else from the store (every parent run of it)."""
    if in_export(name, args):
        return export.load_export(args.results, name, args.scale)
    return load_sweep_parents(uri, args.experiment, name, args.scale)


def run_sweeps(names: list[str], args: argparse.Namespace, uri: str) -> list[str]:
    """Run each sweep that neither the export nor the store has (or all, with --rerun); those that failed."""
    failed = []
    for name in names:
        if in_export(name, args):
            print(f"analysis: sweep {name} ({args.scale}) is in the export "
                  f"{export.sweep_dir(args.results, args.scale, name)}: drawn from it, not run", file=sys.stderr)
            continue
        state = load_sweep(uri, args.experiment, name, args.scale)
        if not (args.rerun or runner.needs_run(state, args.overrides)):
            print(f"analysis: sweep {name} ({args.scale}) is complete in the store: not run", file=sys.stderr)
            continue
        if runner.run(name, args.scale, uri, args.experiment, args.overrides) != 0:
            failed.append(name)
    return failed


def draw_mods(figure: Figure, out: Path) -> list[Path]:
    """The mods figure comes from analysis/mods.py (the modified humans' own module), without trials."""
    if importlib.util.find_spec("analysis.mods") is None:
        print("analysis: figure mods skipped: analysis/mods.py (drawn by the modified humans' module) "
              "is not there yet", file=sys.stderr)
        return []
    return list(figure.load().draw(out))


def draw_figure(figure: Figure, args: argparse.Namespace, uri: str, episodes: EpisodeSource) -> list[Path]:
    """Load the figure's sweeps into one frame, draw it, write its table, log the files to the sweep's parent."""
    from hri_bench import tracking

    sweeps: list[SweepRuns] = [sweep_runs(s, args, uri) for s in figure.sweeps]
    for s in sweeps:
        if s.source == "store" and s.parent_id is None:
            print(f"analysis: figure {figure.name}: sweep {s.name} ({args.scale}) is not in the store", file=sys.stderr)
        elif s.unfinished and s.source != "store":
            print(f"analysis: figure {figure.name}: the export of sweep {s.name} lacks {s.unfinished} trial(s) "
                  "unfinished when it was exported; continue the sweep and re-export to add them", file=sys.stderr)
        elif s.unfinished:
            print(f"analysis: figure {figure.name}: sweep {s.name} has {s.unfinished} unfinished trial(s), "
                  "drawn without them", file=sys.stderr)
    frames = [s.frame for s in sweeps if not s.frame.empty] or [sweeps[0].frame]
    # A trial shared by two sweeps (same hash, e.g. resumed from the other's run) counts once.
    frame = pd.concat(frames, ignore_index=True).drop_duplicates("run_id")
    frame = frame[frame["trial_hash"].isna() | ~frame.duplicated("trial_hash")].reset_index(drop=True)
    # The table first, with each trial's result params: two trials of one seed in a group are an error that names
    # the keys they differ in (the figure's own frame has no params).
    params = pd.concat([export.kept_params(s.params) for s in sweeps])
    keys = ["scenario", "train_human", "human", "learner", "n_samples"]
    summary = summarize(frame.merge(params.drop_duplicates("run_id"), on="run_id", how="left"), keys) \
        if not frame.empty else None
    paths = figure.load().draw(frame, args.out, episodes)  # no trials: an error naming the figure
    args.out.mkdir(parents=True, exist_ok=True)
    table = args.out / f"{figure.name}.csv"
    summary.to_csv(table, index=False)
    paths.append(table)
    parent = next((s.parent_id for s in sweeps if s.parent_id and s.source == "store"), None)
    if parent:
        tracking.log_files(uri, parent, paths, "figures")
    return paths


def main(argv: list[str] | None = None) -> int:
    args = parse(argv)
    try:
        figures = select(args.figures)
    except ValueError as e:
        print(f"analysis: error: {e}", file=sys.stderr)
        return 2
    from analysis.trajectories import MlflowEpisodes
    from hri_bench import tracking

    uri = tracking.tracking_uri(args.tracking_uri)
    failed = [] if args.no_run else run_sweeps(sweeps_of(figures), args, uri)
    episodes = export.ExportEpisodes(args.results, MlflowEpisodes(uri)) if not args.from_store else MlflowEpisodes(uri)
    written, problems = [], [f"sweep {s} failed (its failed trials are listed above)" for s in failed]
    for figure in figures:
        try:
            with matplotlib.rc_context():  # a module's style changes (e.g. sns.set_theme) stay in its figure
                written += draw_mods(figure, args.out) if not figure.sweeps else draw_figure(figure, args, uri, episodes)
        except Exception as e:  # noqa: BLE001 - one figure's problem does not stop the others
            problems.append(f"figure {figure.name}: {type(e).__name__}: {e}")
    for path in written:
        print(f"analysis: wrote {path}")
    for p in problems:
        print(f"analysis: error: {p}", file=sys.stderr)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
