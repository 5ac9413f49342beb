"""Finished sweeps of an MLflow store -> committed files that outlive the machine, and back into the frames the
figures and verdicts use (layout and conventions: results/README.md).

    python -m analysis.export                          # every sweep of the store, every scale -> results/
    python -m analysis.export --scale paper --sweeps s0,s0_ppo --out results

Every parent run of a sweep in the store is read, oldest first (a sweep run as several commands, or resumed), and
its export is merged with what is already there: trials of the store replace exported ones with the same
trial hash and the others stay, so a sweep continued on a new machine (whose store lacks the old trials)
re-exports without losing them (`--replace` starts the sweep's files afresh). sweep.json keeps the latest parent
run's overrides and, under `commands`, those of every parent exported into it (a sweep run as several commands);
under `runs`, each parent run's start, wall minutes and the trials it ran with their trial-hours (what the
sweep cost in wall time, analysis/cost.py), kept from earlier exports as the store is replaced.
The files are sorted and written with fixed float precision, so re-exporting the same runs gives no diff.
"""

from __future__ import annotations

import argparse
import io
import json
import sys
import tempfile
import zipfile
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import pandas as pd
from omegaconf import OmegaConf

from analysis.runs import COLUMNS, EPISODE_REWARDS, IDENTITY, SweepRuns, load_parents, store_sweeps, with_episode_rewards
from hri_bench.resume import EXPORT_TRIALS, NOT_RESULT_KEYS

if TYPE_CHECKING:  # light imports (torch, matplotlib only where drawn)
    from analysis.trajectories import EpisodeSource, TrialEpisodes

ROOT = Path(__file__).resolve().parent.parent
RESULTS = ROOT / "results"
TRIALS, EPISODES, SWEEP, TRAJECTORIES = EXPORT_TRIALS, "episodes.csv", "sweep.json", "trajectories"
FLOAT_FORMAT = "%.10g"  # 10 significant digits: rewards of -600..0 to 1e-7, far below any difference that matters
PARAM = "params."
# Where/how it ran, not what: the keys the trial hash ignores, except `scale` (an identity column).
SKIPPED_PARAMS = tuple(sorted(NOT_RESULT_KEYS - {"scale"}))
TEXT = ["run_id", "learner", "human", "train_human", "scenario", "sweep", "scale", "trial_hash"]
SORT = ["learner", "human", "train_human", "scenario", "n_samples", "seed", "trial_hash"]
PANEL_ARRAYS = ("robot", "human", "trucks", "rewards", "predicted_H")  # what a trajectory panel draws


def sweep_dir(results: Path, scale: str, name: str) -> Path:
    return Path(results) / scale / name


def exported(results: Path, scale: str, name: str) -> bool:
    """Whether the export holds this sweep at this scale."""
    return (sweep_dir(results, scale, name) / TRIALS).is_file()


# --- reading an export -----------------------------------------------------------------------------------------

def _read_trials(d: Path) -> tuple[dict, pd.DataFrame]:
    """(sweep.json, trials with every param: its row's and the sweep's constant ones) of an exported sweep."""
    meta = json.loads((d / SWEEP).read_text())
    head = pd.read_csv(d / TRIALS, nrows=0).columns
    types = {c: "str" if c in TEXT or c.startswith(PARAM) else "int64" if c in ("n_samples", "seed") else "float64"
             for c in head}
    trials = pd.read_csv(d / TRIALS, dtype=types, keep_default_na=False, na_values={c: [""] for c in head})
    for key, value in meta["params"].items():
        trials[PARAM + key] = value
    return meta, trials


def _read(d: Path) -> tuple[dict, pd.DataFrame, pd.DataFrame]:
    """(sweep.json, trials with every param, episodes) of one exported sweep directory."""
    meta, trials = _read_trials(d)
    return meta, trials, pd.read_csv(d / EPISODES, dtype={"trial_hash": "str"})


def load_export(results: Path, name: str, scale: str) -> SweepRuns:
    """The exported sweep as analysis.runs.load_sweep gives it from the store (same frame columns)."""
    d = sweep_dir(results, scale, name)
    meta, trials, episodes = _read(d)
    params = trials[["run_id", *sorted(c for c in trials.columns if c.startswith(PARAM))]]
    metrics = [c for c in trials.columns if c not in ("run_id", *IDENTITY) and not c.startswith(PARAM)]
    frame = trials[["run_id", *IDENTITY, *metrics]].assign(status="FINISHED")
    frame = frame[[*COLUMNS, *metrics]]
    episodes = episodes.merge(trials[["trial_hash", "run_id"]], on="trial_hash").drop(columns="trial_hash")
    episodes = episodes[["run_id", *[c for c in episodes.columns if c != "run_id"]]]
    return SweepRuns(name, scale, meta.get("parent_run_id"), meta.get("parent_status"), meta.get("overrides", []),
                     with_episode_rewards(frame, episodes), int(meta.get("unfinished", 0)), episodes, params, str(d),
                     meta.get("commands", []), meta.get("runs", []))


class ExportEpisodes:
    """EpisodeSource of the exported trajectory panels (results/<scale>/<sweep>/trajectories/<run_id>.npz),
    falling back to `fallback` (e.g. the store) for runs the export has no trajectories of."""

    def __init__(self, results: Path, fallback: EpisodeSource | None = None) -> None:
        self.files = {p.stem: p for p in Path(results).glob(f"*/*/{TRAJECTORIES}/*.npz")}
        self.fallback = fallback

    def __call__(self, run_id: str) -> TrialEpisodes:
        from analysis.trajectories import TrialEpisodes
        from hri_bench.world.scenario import Scenario

        path = self.files.get(run_id)
        if path is None:
            if self.fallback is None:
                raise LookupError(f"run {run_id}: no trajectories in the export and no store to read them from")
            return self.fallback(run_id)
        with np.load(path) as data:
            arrays = {k: data[k] for k in data.files}
        cfg = OmegaConf.to_container(OmegaConf.load(path.with_suffix(".yaml")))
        return TrialEpisodes(Scenario.from_config(cfg), arrays)


# --- writing an export -----------------------------------------------------------------------------------------

def write_npz(path: Path, arrays: Mapping[str, np.ndarray]) -> None:
    """np.savez_compressed with fixed zip timestamps, so the same arrays give the same bytes."""
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as z:
        for key in sorted(arrays):
            buf = io.BytesIO()
            np.lib.format.write_array(buf, np.ascontiguousarray(arrays[key]), allow_pickle=False)
            info = zipfile.ZipInfo(f"{key}.npy", date_time=(1980, 1, 1, 0, 0, 0))
            info.compress_type = zipfile.ZIP_DEFLATED
            z.writestr(info, buf.getvalue())


def kept_param(column: str) -> bool:
    """Whether a `params.<key>` column is exported: a result's config, not where or how the trial ran."""
    return column.startswith(PARAM) and column[len(PARAM):].split(".")[0] not in SKIPPED_PARAMS


def kept_params(params: pd.DataFrame) -> pd.DataFrame:
    """A SweepRuns.params frame cut to run_id and the exported (kept_param) columns."""
    return params[["run_id", *filter(kept_param, params.columns)]]


def _trials_table(runs: SweepRuns) -> tuple[pd.DataFrame, pd.DataFrame]:
    """(trials with every kept param, long episodes by trial_hash) of a sweep read from the store."""
    params = kept_params(runs.params)
    trials = runs.frame.drop(columns=["status", EPISODE_REWARDS]).merge(params, on="run_id", how="left")
    hashes = runs.frame.set_index("run_id")["trial_hash"]
    episodes = runs.episodes.assign(trial_hash=runs.episodes["run_id"].map(hashes)).drop(columns="run_id")
    return trials, episodes[["trial_hash", *[c for c in episodes.columns if c != "trial_hash"]]]


def _borrowed(results: Path, borrowed: Mapping[str, str]) -> tuple[tuple[pd.DataFrame, pd.DataFrame] | None, int]:
    """((trials, episodes) of the trials a sweep skipped as finished in a committed export, copied from it; how
    many were not found). The export is looked for under `results` by the recorded path's <scale>/<sweep> (so
    one recorded with another machine's absolute path is found), else at the recorded path itself (a
    `resume_export` other than `results`)."""
    by_source: dict[Path, set[str]] = {}
    for trial_hash, where in borrowed.items():
        path = Path(where.rsplit(":", 1)[0]).parent
        here = Path(results, *path.parts[-2:])
        by_source.setdefault(here if (here / TRIALS).is_file() else path, set()).add(trial_hash)
    parts, found = [], 0
    for source, hashes in sorted(by_source.items()):
        if not (source / TRIALS).is_file():
            continue
        _, trials, episodes = _read(source)
        trials = trials[trials["trial_hash"].isin(hashes)]
        found += len(trials)
        parts.append((trials, episodes[episodes["trial_hash"].isin(hashes)]))
    if not parts:
        return None, len(borrowed)
    return ((pd.concat([t for t, _ in parts], ignore_index=True),
             pd.concat([e for _, e in parts], ignore_index=True)), len(borrowed) - found)


def _merge(old: tuple[pd.DataFrame, pd.DataFrame] | None, new: tuple[pd.DataFrame, pd.DataFrame]):
    """The new trials plus the old ones whose hash the new do not have."""
    if old is None:
        return new
    keep = ~old[0]["trial_hash"].isin(new[0]["trial_hash"])
    trials = pd.concat([new[0], old[0][keep]], ignore_index=True)
    episodes = pd.concat([new[1], old[1][old[1]["trial_hash"].isin(old[0].loc[keep, "trial_hash"])]], ignore_index=True)
    return trials, episodes


def _panels(runs: SweepRuns, trials: pd.DataFrame, uri: str | None, where: Path) -> None:
    """Each learner's representative trial's drawn test episode (the figures' trajectory panels), as npz + yaml."""
    from analysis.panels import representatives
    from analysis.trajectories import TrialEpisodes, middle_episode
    from hri_bench import tracking

    if uri is None:  # no store to read trajectories from (the export is built from frames alone)
        return
    keep = set(representatives(trials)["run_id"]) if not trials.empty else set()
    where.mkdir(exist_ok=True)
    for old in where.iterdir():
        if old.stem not in keep:
            old.unlink()
    for run_id in sorted(keep):
        if (where / f"{run_id}.npz").exists() or run_id not in set(runs.frame["run_id"]):
            continue  # exported before (its run may be in another store)
        with tempfile.TemporaryDirectory() as tmp:
            npz = tracking.download_artifact(uri, run_id, "trajectories.npz", tmp)
            cfg = OmegaConf.load(tracking.download_artifact(uri, run_id, "config.yaml", tmp))
            with np.load(npz) as data:
                e = middle_episode(TrialEpisodes(None, {k: data[k] for k in data.files}))
                arrays = {k: data[k][e:e + 1] for k in PANEL_ARRAYS if k in data.files}
        write_npz(where / f"{run_id}.npz", arrays)
        (where / f"{run_id}.yaml").write_text(OmegaConf.to_yaml(cfg["scenario"]))
    if not any(where.iterdir()):
        where.rmdir()


def write_sweep(runs: SweepRuns, results: Path, uri: str | None, replace: bool = False) -> tuple[Path, int, int]:
    """Export one sweep read from the store (merged with its earlier export, and with the trials it reused from
    other exports); (its directory, trials added, reused trials not found in any export)."""
    d = sweep_dir(results, runs.scale, runs.name)
    old, commands, recorded = None, [], {}
    if exported(results, runs.scale, runs.name) and not replace:
        old_meta, old_trials, old_episodes = _read(d)
        old = old_trials, old_episodes
        commands = old_meta.get("commands", [old_meta["overrides"]] if old_meta.get("overrides") else [])
        recorded = {r["run_id"]: r for r in old_meta.get("runs", [])}
    # what the store holds, then what this sweep reused from committed exports, then its own earlier export
    reused, lost = _borrowed(results, runs.borrowed)
    trials, episodes = _merge(reused, _trials_table(runs))
    trials, episodes = _merge(old, (trials, episodes))
    added = len(trials) - (0 if old is None else len(old[0]))
    trials = trials.sort_values(SORT, na_position="first", kind="stable").reset_index(drop=True)
    order = {h: i for i, h in enumerate(trials["trial_hash"])}
    episodes = episodes.sort_values(["trial_hash", "episode"], key=lambda c: c.map(order) if c.name == "trial_hash" else c)
    params = sorted(c for c in trials.columns if kept_param(c))  # an older export's skipped keys drop out too
    trials = trials.drop(columns=[c for c in trials.columns if c.startswith(PARAM) and c not in params])
    constant = [c for c in params if trials[c].notna().all() and trials[c].nunique() == 1]
    metrics = sorted(c for c in trials.columns if c not in ("run_id", *IDENTITY) and not c.startswith(PARAM))
    d.mkdir(parents=True, exist_ok=True)
    table = trials[["run_id", *IDENTITY, *[c for c in params if c not in constant], *metrics]]
    table.to_csv(d / TRIALS, index=False, float_format=FLOAT_FORMAT, lineterminator="\n")
    episodes.to_csv(d / EPISODES, index=False, float_format=FLOAT_FORMAT, lineterminator="\n")
    def kept(command: list[str]) -> list[str]:
        return [o for o in command if not o.lstrip("+").startswith(SKIPPED_PARAMS)]

    overrides = kept(runs.overrides)
    for command in map(kept, runs.commands or [runs.overrides]):  # every command whose trials the export holds
        if command not in commands:
            commands = [*commands, command]
    recorded.update({r["run_id"]: {**r, "overrides": kept(r["overrides"])} for r in runs.parents})
    meta = {"sweep": runs.name, "scale": runs.scale, "parent_run_id": runs.parent_id,
            "parent_status": runs.parent_status, "overrides": overrides, "commands": commands, "trials": len(trials),
            "runs": sorted(recorded.values(), key=lambda r: (r["started"] or "", r["run_id"])),
            "unfinished": runs.unfinished, "complete": runs.complete,
            "params": {c[len(PARAM):]: trials[c].iloc[0] for c in constant}}
    (d / SWEEP).write_text(json.dumps(meta, indent=1, sort_keys=True) + "\n")
    _panels(runs, trials, uri, d / TRAJECTORIES)
    return d, added, lost


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m analysis.export", description=__doc__.split("\n")[0])
    p.add_argument("--scale", default=None, help="only this scale (default: every scale in the store)")
    p.add_argument("--sweeps", type=lambda s: [x for x in s.split(",") if x], default=None,
                   help="comma-separated sweep names (default: every sweep in the store)")
    p.add_argument("--out", type=Path, default=RESULTS, help="export directory (default: results/)")
    p.add_argument("--tracking-uri", default=None, help="MLflow store (default: sqlite:///<cwd>/mlflow.db)")
    p.add_argument("--experiment", default="hri_bench", help="MLflow experiment (default: hri_bench)")
    p.add_argument("--replace", action="store_true", help="overwrite each sweep's export instead of merging into it")
    args = p.parse_args(argv)
    from hri_bench import tracking

    uri = tracking.tracking_uri(args.tracking_uri)
    todo = {(s, sc): parents for (s, sc), parents in store_sweeps(uri, args.experiment).items()
            if (args.scale is None or sc == args.scale) and (args.sweeps is None or s in args.sweeps)}
    if not todo:
        print(f"analysis.export: error: no such sweep in {uri} (experiment {args.experiment})", file=sys.stderr)
        return 1
    for (name, scale), parents in todo.items():
        # Every parent run, oldest first (a sweep run as several commands, or resumed): a trial a later parent
        # ran again replaces the earlier one, as on re-export; the latest parent's status is the sweep's.
        runs = load_parents(uri, name, scale, parents)
        d, added, lost = write_sweep(runs, args.out, uri, args.replace)
        finished = set(runs.frame["trial_hash"])
        note = "" if runs.complete else f"; incomplete in the store ({runs.unfinished} unfinished trial(s))"
        if runs.borrowed:
            note += f"; {len(runs.borrowed) - lost} reused from other exports"
        if lost:
            note += f", {lost} of them not found in {args.out} or where they were recorded (left out)"
        print(f"analysis.export: {name} ({scale}): {len(finished)} finished trial(s) in the store "
              f"({len(parents)} parent run(s)), {added} new to the export -> {d}{note}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
