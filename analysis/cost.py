"""What a scale's sweeps have cost so far, from the export: trials done of each sweep's design and trial-hours.

    python -m analysis.cost --scale paper                     # table on stdout
    python -m analysis.cost --scale paper --out results/paper/cost.txt

A trial's cost is its `wall_time` in trials.csv (one worker per core, so about its CPU time). A trial whose
hash an earlier sweep of the table already holds (e.g. transfer's trials evaluated on the human they were
trained against are s0's) is counted once, under the first sweep. "planned" is the number of jobs the sweep
file's `hydra.sweeper.params` expand to at this scale (Hydra's override parser), for the whole design.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import pandas as pd
from hydra.core.override_parser.overrides_parser import OverridesParser
from omegaconf import OmegaConf

from analysis import export

ROOT = Path(__file__).resolve().parent.parent
SWEEPS = ROOT / "sweeps" / "sweep"
# The paper's design in the order the paper-scale issue runs it, then the ablations.
ORDER = ("s0", "s0_ppo", "transfer", "aggressive", "s0_unbounded", "simmods",
         "ablation_starts", "ablation_offpolicy", "ablation_horizon")


def planned(sweep: str, scale: str, sweeps: Path = SWEEPS) -> int:
    """How many jobs `python -m hri_bench -m +sweep=<sweep> scale=<scale>` launches (no override added)."""
    cfg = OmegaConf.load(sweeps / f"{sweep}.yaml")
    cfg.scale = scale
    params = OmegaConf.to_container(cfg.hydra.sweeper.params, resolve=True)
    parsed = OverridesParser.create().parse_overrides([f"{k}={v}" for k, v in params.items()])
    n = 1
    for o in parsed:
        n *= len(list(o.sweep_string_iterator())) if o.is_sweep_override() else 1
    return n


def table(results: Path, scale: str, sweeps: Path = SWEEPS) -> pd.DataFrame:
    """One row per sweep of ORDER (then any other exported one): planned, done, new, trial-hours, by learner."""
    names = [s for s in ORDER if (sweeps / f"{s}.yaml").is_file()]
    names += sorted(p.stem for p in sweeps.glob("*.yaml") if p.stem not in names)
    seen: set[str] = set()
    rows = []
    for name in names:
        done = pd.DataFrame(columns=["trial_hash", "learner", "wall_time"])
        if export.exported(results, scale, name):
            _, done = export._read_trials(export.sweep_dir(results, scale, name))
        new = done[~done["trial_hash"].isin(seen)]
        seen |= set(done["trial_hash"])
        hours = new.groupby("learner")["wall_time"].sum() / 3600
        rows.append({"sweep": name, "planned": planned(name, scale, sweeps), "done": len(done), "new": len(new),
                     "trial_hours": hours.sum(), "by_learner": ", ".join(f"{k} {v:.2f}" for k, v in hours.items())})
    return pd.DataFrame(rows)


def render(t: pd.DataFrame, scale: str) -> str:
    total = t[["planned", "done", "new", "trial_hours"]].sum()
    lines = [f"cost of the {scale}-scale sweeps in the export (trial-hours = summed trials.csv wall_time / 3600; "
             "'new': not in an earlier sweep of the table)",
             f"{'sweep':<18} {'planned':>7} {'done':>5} {'new':>5} {'trial-h':>8}  by learner"]
    lines += [f"{r.sweep:<18} {r.planned:>7} {r.done:>5} {r.new:>5} {r.trial_hours:>8.2f}  {r.by_learner}"
              for r in t.itertuples()]
    lines.append(f"{'total':<18} {int(total.planned):>7} {int(total.done):>5} {int(total.new):>5} "
                 f"{total.trial_hours:>8.2f}")
    return "\n".join(lines) + "\n"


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
