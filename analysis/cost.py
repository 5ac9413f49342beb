"""What a scale's sweeps have cost so far, from the export: trials done of each sweep's design and trial-hours.

    python -m analysis.cost --scale paper                     # table on stdout
    python -m analysis.cost --scale paper --out results/paper/cost.txt

A trial's cost is its `wall_time` in trials.csv (one worker per core, so about its CPU time). A trial whose
hash an earlier sweep of the table already holds (e.g. transfer's trials evaluated on the human they were
trained against are s0's) is counted once, under the first sweep. "planned" is the number of jobs the sweep
file's `hydra.sweeper.params` expand to at this scale (Hydra's override parser), for the whole design; "done"
counts every exported trial, so it exceeds "planned" where commands ran more (a companion command, a powered
follow-up's extra seeds: sweeps/README.md).
"left" estimates what the rest would cost: for each learner and n_samples (and human, where the design sweeps
it), the planned jobs not done yet times the median wall_time of exported trials of that learner and size, in
the order of `left_hours`, else the learner's median over all sizes (medians, as the power helper's: the first
trials of a machine compile kernels, and later ones do not); '?' where no trial of the learner exists (the
total then shows the known part as a lower bound, '>='). Where the design sets n_test_episodes, the test
episodes' time is scaled to it along the measured curve of the learner's planner (`power.trial_cost` with
`power.curve_of`, the power helper's own estimate; benchmarks/results/episode_cost.txt): the planner runs a trial's
test episodes as one batch, so their time grows less than linearly. A guide for planning, not a measurement.
"wall-min" sums the wall minutes of the sweep's parent runs (one per command) recorded in sweep.json's `runs`;
'>=' where some of its trials ran under a parent the export has no record of (exported before the record
existed, or still running), '-' where none is recorded.
"""

from __future__ import annotations

import argparse
import itertools
import sys
from pathlib import Path

import pandas as pd
from hydra.core.override_parser.overrides_parser import OverridesParser
from omegaconf import OmegaConf

from analysis import export, power

ROOT = Path(__file__).resolve().parent.parent
SWEEPS = ROOT / "sweeps" / "sweep"
# The paper's design in the order the paper-scale issue runs it, then the ablations.
ORDER = ("s0", "s0_ppo", "transfer", "aggressive", "s0_unbounded", "simmods",
         "ablation_starts", "ablation_offpolicy", "ablation_horizon")


def jobs(sweep: str, scale: str, sweeps: Path = SWEEPS) -> pd.DataFrame:
    """The jobs `python -m hri_bench -m +sweep=<sweep> scale=<scale>` launches (no override added), one row each,
    a column per swept key (values as the command line spells them)."""
    cfg = OmegaConf.load(sweeps / f"{sweep}.yaml")
    cfg.scale = scale
    params = OmegaConf.to_container(cfg.hydra.sweeper.params, resolve=True)
    parsed = OverridesParser.create().parse_overrides([f"{k}={v}" for k, v in params.items()])
    values = {o.key_or_group: list(o.sweep_string_iterator()) if o.is_sweep_override()
              else [o.get_value_element_as_str()] for o in parsed}
    return pd.DataFrame(list(itertools.product(*values.values())), columns=list(values))


def left_hours(planned_jobs: pd.DataFrame, done: pd.DataFrame, cost_of: pd.DataFrame) -> float:
    """Estimated trial-hours of the planned jobs not done: per (learner, n_samples), and human where the design
    names one, the jobs beyond the done trials times a trial's cost from trials of that learner and size: the
    sweep's own (`done`) against that human, else all exported ones (`cost_of`) against it, else the sweep's own,
    else all exported ones, against any human; else `cost_of`'s trials of the learner. A trial's cost is the
    sources' median wall_time; where the design sets n_test_episodes, `power.trial_cost` of the sources that record
    eval_time and params.n_test_episodes at the planned episodes (along the learner's `power.curve_of`). NaN if
    some missing job's learner has no trial at all, or the design does not sweep learner and n_samples."""
    if not {"learner", "n_samples"} <= set(planned_jobs):
        return float("nan")
    done, cost_of = _typed(done), _typed(cost_of)
    scaled = "n_test_episodes" in planned_jobs and {"eval_time", "params.n_test_episodes"} <= set(cost_of)
    by_human = "human" in planned_jobs and "human" in cost_of
    match = ["learner", "n_samples"] + (["human"] if by_human else []) + (["n_test_episodes"] if scaled else [])
    planned = planned_jobs.astype({"n_samples": int} | ({"n_test_episodes": int} if scaled else {}))
    if scaled:  # a done trial counts against the planned jobs of its own size only
        done = done.assign(n_test_episodes=_episodes(done))
    if by_human and "human" not in done:
        done = done.assign(human=pd.Series(index=done.index, dtype=str))
    want = planned.value_counts(match)
    missing = (want - done.value_counts(match).reindex(want.index, fill_value=0)).clip(lower=0)
    seconds = 0.0
    for key, count in missing[missing > 0].items():
        job = dict(zip(match, key, strict=True))
        learner, n = job["learner"], job["n_samples"]
        human = (_of(done, learner, n, job["human"]), _of(cost_of, learner, n, job["human"])) if by_human else ()
        source = next((d for d in (*human, _of(done, learner, n), _of(cost_of, learner, n), _of(cost_of, learner))
                       if len(d)), None)
        if source is None:
            return float("nan")
        seconds += count * _trial_seconds(source, job["n_test_episodes"] if scaled else None)
    return seconds / 3600


def _typed(trials: pd.DataFrame) -> pd.DataFrame:
    """The trials with n_samples an int and wall_time a float."""
    return trials.astype({"n_samples": int, "wall_time": float})


def _episodes(trials: pd.DataFrame) -> pd.Series:
    """Each trial's test episodes (params.n_test_episodes as a number; NaN where not recorded)."""
    recorded = trials.get("params.n_test_episodes", pd.Series(index=trials.index, dtype=float))
    return pd.to_numeric(recorded, errors="coerce")


def _trial_seconds(source: pd.DataFrame, episodes: int | None) -> float:
    """A job's seconds from its source trials: at `episodes` test episodes, `power.trial_cost` of the sources that
    record their test time and episodes; else (no episodes planned, or none recorded) their median wall_time."""
    if episodes is not None and "eval_time" in source:
        ran = _episodes(source)
        timed = ran.notna() & source["eval_time"].notna()
        if timed.any():
            growth = power.curve_of(str(source["learner"].iloc[0]))
            return power.trial_cost(source[timed], ran[timed], growth=growth).seconds(episodes)
    return float(source["wall_time"].median())


def _of(trials: pd.DataFrame, learner: str, n: int | None = None, human: str | None = None) -> pd.DataFrame:
    """The trials of a learner (and size, and human)."""
    pick = trials["learner"] == learner
    if n is not None:
        pick &= trials["n_samples"] == n
    if human is not None:
        pick &= trials["human"] == human
    return trials[pick]


def wall_minutes(runs: list[dict], done: int) -> tuple[float, bool]:
    """(summed wall minutes of the recorded parent runs that ended, whether they account for all `done` trials):
    NaN if none ended; a parent still running, or trials run under unrecorded parents, make it a lower bound."""
    ended = [r["wall_min"] for r in runs if r.get("wall_min") is not None]
    complete = len(ended) == len(runs) and sum(r.get("trials_run", 0) for r in runs) >= done
    return (sum(ended) if ended else float("nan")), complete


def table(results: Path, scale: str, sweeps: Path = SWEEPS) -> pd.DataFrame:
    """One row per sweep of ORDER (then any other sweep file): planned, done, new, trial-hours, estimated hours
    left (left_hours over every exported trial of the scale), by learner."""
    names = [s for s in ORDER if (sweeps / f"{s}.yaml").is_file()]
    names += sorted(p.stem for p in sweeps.glob("*.yaml") if p.stem not in names)
    empty = pd.DataFrame(columns=["trial_hash", "learner", "n_samples", "wall_time"])
    read = {n: export._read_trials(export.sweep_dir(results, scale, n)) if export.exported(results, scale, n)
            else ({}, empty) for n in names}
    exported = {n: trials for n, (_, trials) in read.items()}
    cost_of = pd.concat([d for d in exported.values() if len(d)] or [empty], ignore_index=True)
    cost_of = cost_of.drop_duplicates("trial_hash").astype({"n_samples": int, "wall_time": float})
    seen: set[str] = set()
    rows = []
    for name, done in exported.items():
        new = done[~done["trial_hash"].isin(seen)]
        seen |= set(done["trial_hash"])
        hours = new.groupby("learner")["wall_time"].sum() / 3600
        design = jobs(name, scale, sweeps)
        wall, complete = wall_minutes(read[name][0].get("runs", []), len(done))
        rows.append({"sweep": name, "planned": len(design), "done": len(done), "new": len(new),
                     "trial_hours": hours.sum(), "left_hours": left_hours(design, done, cost_of),
                     "wall_min": wall, "wall_complete": complete,
                     "by_learner": ", ".join(f"{k} {v:.2f}" for k, v in hours.items())})
    return pd.DataFrame(rows)


def render(t: pd.DataFrame, scale: str) -> str:
    w = max([18, *map(len, t["sweep"])])
    lines = [f"cost of the {scale}-scale sweeps in the export (trial-hours = summed trials.csv wall_time / 3600; "
             "'new': not in an earlier sweep of the table; 'left-h': estimated trial-hours of the planned jobs "
             "not done, from the median wall_time of exported trials of the same learner and n_samples, "
             "against the job's human first (the sweep's own, then any sweep's), then against any human; where "
             "the design sets n_test_episodes, the test episodes' time scaled to it along the measured curve of the "
             "learner's planner (power.curve_of, benchmarks/results/episode_cost.txt); 'wall-min': summed wall "
             "minutes of its recorded commands, '>=' a lower bound where some trials ran under unrecorded ones, "
             "'-' none recorded; 'done' above 'planned': trials of commands beyond the sweep file's design, e.g. a "
             "companion command or a powered follow-up's extra seeds)",
             f"{'sweep':<{w}} {'planned':>7} {'done':>5} {'new':>5} {'trial-h':>8} {'left-h':>7} {'wall-min':>9}  "
             "by learner"]
    lines += [f"{r.sweep:<{w}} {r.planned:>7} {r.done:>5} {r.new:>5} {r.trial_hours:>8.2f} {_hours(r.left_hours):>7} "
              f"{_minutes(r.wall_min, r.wall_complete):>9}  {r.by_learner}" for r in t.itertuples()]
    design = t[t["sweep"].isin(ORDER)]
    if len(design) < len(t):  # other sweep files (powered follow-ups): the paper's design is a tracked figure
        lines.append(_total_line("paper design", design, w))
    lines.append(_total_line("total", t, w))
    return "\n".join(lines) + "\n"


def _total_line(label: str, t: pd.DataFrame, w: int) -> str:
    total = t[["planned", "done", "new", "trial_hours"]].sum()
    left = _hours(t["left_hours"].sum()) if t["left_hours"].notna().all() else f">={t['left_hours'].sum():.2f}"
    wall = _minutes(t["wall_min"].sum(), bool(t["wall_complete"].all() and t["wall_min"].notna().all()))
    return (f"{label:<{w}} {int(total.planned):>7} {int(total.done):>5} {int(total.new):>5} "
            f"{total.trial_hours:>8.2f} {left:>7} {wall:>9}")


def _hours(h: float) -> str:
    """Hours with two decimals; '?' where no exported trial gives an estimate."""
    return "?" if pd.isna(h) else f"{h:.2f}"


def _minutes(m: float, complete: bool) -> str:
    """Wall minutes with one decimal, '>=' if a lower bound; '-' if no command of the sweep is recorded."""
    return "-" if pd.isna(m) else f"{'' if complete else '>='}{m:.1f}"


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m analysis.cost", description=__doc__.split("\n")[0])
    p.add_argument("--scale", default="paper", choices=("smoke", "paper"))
    p.add_argument("--results", type=Path, default=export.RESULTS, help="export directory (default: results/)")
    p.add_argument("--out", type=Path, default=None, help="also write the table to this file")
    args = p.parse_args(argv)
    text = render(table(args.results, args.scale), args.scale)
    sys.stdout.write(text)
    if args.out is not None:
        args.out.write_text(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
