"""Same config, same numbers? Compare the trials of an MLflow store with the committed export's trials of the same
learner, human, n_samples and seed, episode by episode (for a refactor's before/after: rerun a few of the
export's trials on the new code into a fresh store and cache, then run this).

    python benchmarks/compare_to_export.py --store sqlite:////tmp/after/mlflow.db --sweep s0 [--scale paper]

The rerun is every parent run of that sweep and scale in the store (analysis.runs.load_sweep_parents, as the
figures read it).

Prints, per trial, test_reward before (export) and after (store), the largest per-episode reward difference and
whether every episode's outcome (merged in front) is the same. The export keeps 10 significant digits
(analysis/export.py FLOAT_FORMAT), so differences below ~1e-7 are its rounding.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from analysis import export  # noqa: E402
from analysis.runs import load_sweep_parents  # noqa: E402


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--store", required=True, help="tracking URI of the rerun trials, e.g. sqlite:////tmp/after/mlflow.db")
    p.add_argument("--experiment", default="hri_bench")
    p.add_argument("--sweep", default="s0")
    p.add_argument("--scale", default="paper")
    p.add_argument("--results", type=Path, default=export.RESULTS)
    args = p.parse_args(argv)
    _, trials, episodes = export._read(export.sweep_dir(args.results, args.scale, args.sweep))
    rerun = load_sweep_parents(args.store, args.experiment, args.sweep, args.scale)
    for t in rerun.frame.itertuples():
        sel = trials[(trials["learner"] == t.learner) & (trials["human"] == t.human) & (trials["n_samples"] == t.n_samples)
                     & (trials["seed"] == t.seed)]
        name = f"{t.learner} | {t.human} | n={t.n_samples} | seed={t.seed}"
        if sel.empty:
            print(f"{name}: not in the export of {args.sweep} ({args.scale})")
            continue
        before = episodes[episodes["trial_hash"] == sel["trial_hash"].iloc[0]].sort_values("episode")
        after = rerun.episodes[rerun.episodes["run_id"] == t.run_id].sort_values("episode")
        same = bool((before["merged_front"].to_numpy().astype(bool) == after["merged_front"].to_numpy().astype(bool)).all())
        diff = np.abs(before["reward"].to_numpy() - after["reward"].to_numpy()).max()
        print(f"{name}: test_reward export {float(sel['test_reward'].iloc[0]):.10g} store {t.test_reward:.10g}; "
              f"max |episode difference| {diff:.1e}; outcomes {'equal' if same else 'DIFFER'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
