"""Before/after CPU time of one whole trial: two checkouts run alternately in one session, so that the machine's
drift (CPU time on this VM moves by 10% between runs an hour apart) falls on both alike.

    python benchmarks/ab_trials.py --before /work/old-checkout --rounds 3      # after = this checkout

Each checkout keeps its own kernel cache under --workdir (kernel keys hash the source, so two versions of
planning/kernels.py do not share libraries); an untimed first run of each compiles what is missing. Writes
benchmarks/results/ab_trials.txt and .json: every run's CPU-s, and the median of each side.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import bench_trials  # noqa: E402
import machine  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--before", type=Path, required=True, help="the baseline checkout (e.g. a git worktree)")
    ap.add_argument("--after", type=Path, default=ROOT, help="the changed checkout (default: this one)")
    ap.add_argument("--trial", choices=list(bench_trials.TRIALS), default="oracle-50")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--workdir", type=Path, default=Path("/tmp/hri_bench_ab"))
    ap.add_argument("--out", type=Path, default=ROOT / "benchmarks/results/ab_trials")
    args = ap.parse_args(argv)
    env = bench_trials.trial_env()
    overrides = bench_trials.TRIALS[args.trial][0]
    sides = {"before": args.before.resolve(), "after": args.after.resolve()}
    for side, root in sides.items():  # untimed: compile or load what each side's trial needs
        (args.workdir / side / "kernels").mkdir(parents=True, exist_ok=True)
        if args.trial in bench_trials.PRIME:
            bench_trials.run(bench_trials.PRIME[args.trial], args.workdir / side, args.workdir / side / "kernels",
                             env, root)
        bench_trials.run(overrides, args.workdir / side, args.workdir / side / "kernels", env, root)
    load0 = os.getloadavg()
    runs: dict[str, list[dict]] = {side: [] for side in sides}
    for i in range(args.rounds):
        for side, root in sides.items():
            r = bench_trials.run(overrides, args.workdir / side, args.workdir / side / "kernels", env, root)
            runs[side].append(r)
            print(f"round {i + 1} {side:6s}: CPU {r['cpu_s']:6.1f} s  wall {r['wall_s']:6.1f} s  "
                  f"test_reward {r['test_reward']}", flush=True)
    load1 = os.getloadavg()
    median = {side: statistics.median(r["cpu_s"] for r in rs) for side, rs in runs.items()}
    lines = [f"{machine.describe()}  loadavg start {load0[0]:.2f} end {load1[0]:.2f}  trial {args.trial}: "
             f"{' '.join(overrides)}",
             *(f"{side:6s} {sides[side]}  CPU-s " + " ".join(f"{r['cpu_s']:.1f}" for r in rs)
               + f"  median {median[side]:.1f}  test_reward {rs[0]['test_reward']}" for side, rs in runs.items()),
             f"after / before (medians): {median['after'] / median['before']:.3f}; runs alternate before, after "
             f"in each of {args.rounds} rounds; kernel caches warm (an untimed run of each side first)"]
    text = "\n".join(lines)
    print(text)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.with_suffix(".txt").write_text(text + "\n")
    args.out.with_suffix(".json").write_text(json.dumps(
        {"cpu_model": machine.cpu_model(), "loadavg": [load0, load1], "sides": {k: str(v) for k, v in sides.items()},
         "runs": runs, "median_cpu_s": median}, indent=1))


if __name__ == "__main__":
    main()
