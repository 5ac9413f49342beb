"""L-BFGS's two-loop recursion with its empty memory slots skipped against every slot run (the reference), in one
process, one thread, CPU time: what the skip saves per call as the memory fills (a solve's first iterations hold
1, 2, ... pairs), and that the two give the same direction to the bit.
    python benchmarks/bench_two_loop.py [--rows 100] [--calls 2000] [--out benchmarks/results/two_loop]
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from pathlib import Path

import machine
import torch

from hri_bench.planning.lbfgs import _two_loop

ROOT = Path(__file__).resolve().parents[1]


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rows", type=int, default=100, help="batch rows (a 50-episode trial plans 100 with two starts)")
    ap.add_argument("--calls", type=int, default=2000)
    ap.add_argument("--rounds", type=int, default=3, help="alternating rounds of each side; the median is shown")
    ap.add_argument("--out", type=Path, default=ROOT / "benchmarks/results/two_loop")
    args = ap.parse_args(argv)
    torch.set_num_threads(1)
    gen = torch.Generator().manual_seed(0)
    b, m, n = args.rows, 10, 10  # the planner's memory and plan size (T = 5 steps x 2 controls)
    S = torch.randn(b, m, n, generator=gen, dtype=torch.float64)
    Y = 3.0 * S + torch.randn(b, m, n, generator=gen, dtype=torch.float64)
    g = torch.randn(b, n, generator=gen, dtype=torch.float64)
    a = torch.randn(b, n, n, generator=gen, dtype=torch.float64)
    chol = torch.linalg.cholesky(a @ a.transpose(-1, -2) + n * torch.eye(n, dtype=torch.float64))  # the planner's
    rows = []
    for held in (1, 2, 3, 5, 10):
        valid = torch.zeros(b, m, dtype=torch.bool)
        valid[:, m - held:] = True
        same = torch.equal(_two_loop(g, S, Y, valid, chol), _two_loop(g, S, Y, valid, chol, skip_empty=False))
        times: dict[str, list[float]] = {"every slot": [], "skip empty": []}
        for _ in range(args.rounds):
            for side, skip in (("every slot", False), ("skip empty", True)):
                t0 = time.process_time()
                for _ in range(args.calls):
                    _two_loop(g, S, Y, valid, chol, skip_empty=skip)
                times[side].append((time.process_time() - t0) / args.calls * 1e6)
        med = {k: statistics.median(v) for k, v in times.items()}
        rows.append({"pairs_held": held, "us_every_slot": med["every slot"], "us_skip_empty": med["skip empty"],
                     "ratio": med["skip empty"] / med["every slot"], "bit_equal": same, "runs_us": times})
    lines = [f"{machine.describe()}  torch {torch.__version__}  threads=1  rows={b} memory={m} n={n} "
             f"calls={args.calls} rounds={args.rounds} (median of the rounds)",
             f"{'pairs held':>10} {'every slot us':>14} {'skip empty us':>14} {'ratio':>6} {'bit-equal':>9}"]
    lines += [f"{r['pairs_held']:>10} {r['us_every_slot']:>14.0f} {r['us_skip_empty']:>14.0f} {r['ratio']:>6.2f} "
              f"{str(r['bit_equal']):>9}" for r in rows]
    text = "\n".join(lines)
    print(text)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.with_suffix(".txt").write_text(text + "\n")
    args.out.with_suffix(".json").write_text(json.dumps(rows, indent=1) + "\n")


if __name__ == "__main__":
    main()
