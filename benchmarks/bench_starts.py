"""What the multi-start planner's extra start costs and buys, per cap on its iterations (issue "planner speed").

The default planner (``planner.starts=[warm, left]``) optimises the steer-left start for at most
``planner.extra_start_max_iter`` L-BFGS iterations per plan step. For each cap in ``--caps`` (0: the extra start is
only evaluated, not optimised, and kept where its value beats the optimised warm start's, which is "evaluate the
starts first and drop the dominated ones"), this measures, one torch thread, compiled kernels:

1. Cost: CPU per plan step relative to a single start (``starts=[warm]``) on the receding-horizon states of
   benchmarks/bench_planner.py (B = ``--batch`` situations, ``--warmup-steps`` steps, then ``--steps`` timed
   steps; CPU the least of 2 runs), and the same ratio in Newton row-calls (a count, independent of the load).
For each margin in ``--screens`` (``planner.extra_start_screen``: an extra start stops once its predicted robot
reward trails the first start's by more), the same at the config's cap; the caps are measured unscreened.

2. Quality: the oracle (the default human's true model) on the first ``--episodes`` test episodes with each cap
   and margin, paired by episode against the config's cap, unscreened (the paper-scale study's planner): test
   reward, merges in front, episodes whose reward differs by more than 1e-3 and episodes whose merge outcome flips.

    python benchmarks/bench_starts.py --kernel-cache .hri_cache/kernels   # -> benchmarks/results/starts.{txt,json}
    python benchmarks/bench_starts.py --caps 4 --screens 0 0.3 1 3 --out benchmarks/results/starts_screen.json
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"

import argparse  # noqa: E402
import json  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from dataclasses import replace  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402
import torch  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))
import bench_inner as bi  # noqa: E402
import bench_planner as bp  # noqa: E402
import machine  # noqa: E402  (benchmarks/machine.py)

from hri_bench.planning import kernels  # noqa: E402
from hri_bench.planning.nested import NestedPlanner  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


def step_costs(scen, human, planners: dict[str, NestedPlanner], ref: str, batch: int, warmup: int, steps: int,
               seed: int) -> dict[str, dict]:
    """CPU (least of 2 runs) and Newton row-calls per planner, summed over `steps` receding-horizon steps that
    every planner plans from the same states (the world advances by planner `ref`'s plans)."""
    model, log = human.true_model(), bi.NewtonLog()
    st, _ = bp.warm_up(scen, human, planners[ref], batch, warmup, seed)
    out = {name: {"cpu_s": 0.0, "row_calls": 0, "evaluations": 0} for name in planners}
    log.install()
    try:
        for p in planners.values():  # loads every kernel before anything is timed
            p.plan(st.sit, model, st.warm_R, st.warm_H)
        for _ in range(steps):
            for name, p in planners.items():
                best = float("inf")
                for _ in range(2):
                    log.clear()
                    t0 = time.process_time()
                    res = p.plan(st.sit, model, st.warm_R, st.warm_H)
                    best = min(best, time.process_time() - t0)
                out[name]["cpu_s"] += best
                out[name]["row_calls"] += log.summary()["row_calls"]
                out[name]["evaluations"] += res.evaluations
                if name == ref:
                    chosen = res
            st = bp.advance(scen, human, st, chosen)
    finally:
        log.uninstall()
    return out


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--caps", type=int, nargs="+", default=[0, 1, 2, 3, 4, 6, 10, 50])
    ap.add_argument("--screens", type=float, nargs="*", default=[0.3, 1.0, 3.0],
                    help="planner.extra_start_screen margins to measure at the config's cap (an extra start stops "
                         "once its predicted robot reward trails the first start's by more)")
    ap.add_argument("--batch", type=int, default=50, help="situations B of the cost part (50: a 50-episode trial)")
    ap.add_argument("--steps", type=int, default=3)
    ap.add_argument("--warmup-steps", type=int, default=2)
    ap.add_argument("--episodes", type=int, default=50, help="test episodes of the quality part (0: skip it)")
    ap.add_argument("--kernel-cache", type=Path, default=ROOT / ".hri_cache/kernels")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", type=Path, default=ROOT / "benchmarks/results/starts.json")
    args = ap.parse_args(argv)

    torch.set_num_threads(1)
    kernels.configure(True, args.kernel_cache)
    scen, human, cfg = bp.load_world()
    default_cap = cfg.outer_max_iter if cfg.extra_start_max_iter is None else cfg.extra_start_max_iter  # None: uncapped
    caps = sorted(set(args.caps) | {default_cap})
    ref_name = f"cap {default_cap}"
    planners = {"single": NestedPlanner(scen, replace(cfg, starts=cfg.starts[:1]))}
    planners |= {f"cap {c}": NestedPlanner(scen, replace(cfg, extra_start_max_iter=c, extra_start_screen=None))
                 for c in caps}  # unscreened, the paper-scale study's planner at the config's cap
    planners |= {f"screen {m:g}": NestedPlanner(scen, replace(cfg, extra_start_screen=m)) for m in args.screens}
    lines = [f"torch {torch.__version__} threads={torch.get_num_threads()} {machine.describe()} "
             f"loadavg={os.getloadavg()[0]:.2f} starts={list(cfg.starts)} config cap (extra_start_max_iter)={default_cap}"]
    with kernels.compiled(True):
        cost = step_costs(scen, human, planners, ref_name, args.batch, args.warmup_steps, args.steps, args.seed)
        quality: dict[str, dict] = {}
        if args.episodes > 0:
            measures = {}
            for name in (n for n in planners if n != "single"):  # every cap, then every margin
                m, cpu = bi.episodes_under(scen, human, planners[name], human.true_model(), args.episodes)
                measures[name] = m
                quality[name] = {"cpu_s": cpu, "test_reward": float(m["reward"].mean()),
                                 "merge_front_rate": float(m["merged_front"].mean())}
            ref = measures[ref_name]
            for name, m in measures.items():
                d, flips = bi.paired(ref, m)
                quality[name] |= {"reward_diff_mean": float(d.mean()), "reward_diff_max_abs": float(np.abs(d).max()),
                                  "episodes_differing_1e-3": int((np.abs(d) > 1e-3).sum()), "merge_front_flips": flips}
    single = cost["single"]
    lines.append(f"\n1. Cost at B={args.batch}, {args.steps} plan steps after {args.warmup_steps} warm-up steps "
                 f"(CPU the least of 2 runs), relative to a single start:")
    lines.append(f"   {'planner':<12}{'CPU s':>8}{'x single':>10}{'row-calls':>11}{'x single':>10}{'outer ev':>10}")
    for name, c in cost.items():
        lines.append(f"   {name:<12}{c['cpu_s']:8.3f}{c['cpu_s'] / single['cpu_s']:10.2f}{c['row_calls']:11d}"
                     f"{c['row_calls'] / single['row_calls']:10.2f}{c['evaluations']:10d}")
    if quality:
        lines.append(f"\n2. The oracle on the first {args.episodes} test episodes, paired by episode against the config's "
                     f"cap ({default_cap}), unscreened:")
        lines.append(f"   {'planner':<12}{'CPU s':>8}{'reward':>10}{'merge front':>13}{'diff mean':>11}{'max |diff|':>11}"
                     f"{'> 1e-3':>8}{'flips':>7}")
        for name, q in quality.items():
            lines.append(f"   {name:<12}{q['cpu_s']:8.1f}{q['test_reward']:10.4f}{q['merge_front_rate']:13.3f}"
                         f"{q['reward_diff_mean']:+11.3f}{q['reward_diff_max_abs']:11.2f}{q['episodes_differing_1e-3']:8d}"
                         f"{q['merge_front_flips']:7d}")
    text = "\n".join(lines) + "\n"
    print(text, end="")
    args.out.parent.mkdir(parents=True, exist_ok=True)
    record = {"batch": args.batch, "config_cap": default_cap, "caps": caps, "screens": args.screens, "cost": cost,
              "quality": quality}
    args.out.write_text(json.dumps(record, indent=1) + "\n")
    args.out.with_suffix(".txt").write_text(text)


if __name__ == "__main__":
    main()
