"""Where one planning step's time goes: the human's best responses inside the nested planner (issue "planner speed").

What is measured (one torch thread, CPU time ``time.process_time``, compiled kernels unless ``--eager``), on the
receding-horizon states of benchmarks/bench_planner.py (a batch of B test-like starts driven ``--warmup-steps``
steps by the default planner against the default human, then ``--steps`` timed plan steps):

1. Profile: cProfile of one default-planner plan call, summed into the parts of the algorithm (the compiled
   kernels, Newton's own Python, Newton's direction solve, the outer L-BFGS, the rest).
2. Newton's work: per best-response solve, the value/gradient/Hessian calls (a call serves every row still
   active, so a solve costs as many calls as its slowest row needs: the inner lock step) and per row the calls
   it took part in.
3. The inner solves' warm start. Today's rule (planning/human_model.py) starts every solve of a planning call
   from the call's warm start, so the model is one function of the robot's plan, the one the simulated human
   computes. The measured alternative, "chain", starts each row's solve from that row's last answer within the
   call (the final prediction is still solved from the call's warm start). Both plan the same states; the table
   gives their cost and how far their plans and predicted values are apart. Chain is not in the planner: this
   measures what it would buy.
4. The same two rules over whole test episodes (``--episodes``, default 50; 0 skips): the oracle (the default
   planner through the true model) on the first test episodes, once per rule, paired by episode: CPU, test
   reward, merge outcomes and the episodes whose reward or outcome differs. A plan step's differences of 1e-5
   can grow over an episode's closed loop; this says whether they do.

    python benchmarks/bench_inner.py --kernel-cache .hri_cache/kernels   # -> benchmarks/results/inner.{txt,json}

(``inner.txt`` is an earlier run, from before section 4 existed; ``inner_episodes.txt`` has all four sections.)
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"

import argparse  # noqa: E402
import cProfile  # noqa: E402
import io  # noqa: E402
import json  # noqa: E402
import pstats  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from dataclasses import dataclass, field  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402
import torch  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))
import bench_planner as bp  # noqa: E402
import machine  # noqa: E402  (benchmarks/machine.py)

from hri_bench.evaluation import outcome_measures  # noqa: E402
from hri_bench.planning import best_response, kernels, newton  # noqa: E402
from hri_bench.planning.human_model import BestResponseModel, HumanModel, PlanContext, Response  # noqa: E402
from hri_bench.robots import PlanningRobot  # noqa: E402
from hri_bench.rollout import run_episodes  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
PARTS = (  # (part, cProfile entries whose own time it sums); first match wins
    ("compiled kernels", ("boxed_run",)),
    ("direction solve (cholesky, eigh)", ("cholesky", "eigh", "ascent_direction", "positive_definite")),
    ("Newton loop (Python, indexing)", ("newton_maximize",)),
    ("outer L-BFGS (Python, two-loop)", ("lbfgs",)),
)


@dataclass
class NewtonLog:
    """Counts of every Newton solve while it is installed (calls, and per row the calls it took part in)."""

    solves: list[tuple[int, int]] = field(default_factory=list)  # (calls, rows)
    per_row: list[torch.Tensor] = field(default_factory=list)

    def install(self) -> None:
        inner = self._original = newton.newton_maximize

        def traced(f, u0, tol=1e-8, max_iter=50, max_backtracks=30, armijo=1e-4, vgh=None, **options):
            rows = torch.zeros(u0.shape[0], dtype=torch.long)
            calls = [0]

            def counting(u: torch.Tensor, idx: torch.Tensor):
                calls[0] += 1
                rows[idx] += 1
                return vgh(u, idx)

            res = inner(f, u0, tol, max_iter, max_backtracks, armijo, counting if vgh is not None else None, **options)
            self.solves.append((calls[0], u0.shape[0]))
            self.per_row.append(rows)
            return res

        best_response.newton_maximize = traced

    def uninstall(self) -> None:
        best_response.newton_maximize = self._original

    def clear(self) -> None:
        self.solves.clear()
        self.per_row.clear()

    def summary(self) -> dict:
        calls = torch.tensor([c for c, _ in self.solves], dtype=torch.float64)
        rows = torch.tensor([r for _, r in self.solves], dtype=torch.float64)
        per_row = torch.cat(self.per_row).double() if self.per_row else torch.zeros(0, dtype=torch.float64)
        slots = float((calls * rows).sum())
        return {"solves": len(self.solves), "calls": int(calls.sum()), "row_calls": int(per_row.sum()),
                "calls_per_solve_mean": float(calls.mean()), "calls_per_solve_max": int(calls.max()),
                "rows_per_solve_mean": float(rows.mean()),
                "row_calls_mean": float(per_row.mean()), "row_calls_median": float(per_row.median()),
                "row_calls_p90": float(per_row.quantile(0.9)), "row_calls_max": int(per_row.max()),
                "lock_step_share_used": float(per_row.sum()) / slots,
                "row_calls_histogram": torch.bincount(per_row.long()).tolist()}


class ChainedBestResponse(BestResponseModel):
    """The true model, but each row's next solve within a planning call starts from its last answer."""

    def respond(self, ctx: PlanContext, idx: torch.Tensor, u_R: torch.Tensor) -> Response:
        r = super().respond(ctx, idx, u_R)
        ctx.warm_H[idx] = r.u_H  # PlanContext.warm_H is the call's own copy (nested.py clones it)
        return r


def profile_parts(planner, model, st: bp.State) -> tuple[dict, float, str]:
    """(CPU-s per part, total, the top of the profile) of one plan call under cProfile."""
    prof = cProfile.Profile()
    prof.enable()
    planner.plan(st.sit, model, st.warm_R, st.warm_H)
    prof.disable()
    stats = pstats.Stats(prof)
    parts = {name: 0.0 for name, _ in PARTS}
    total = 0.0
    for (file, _line, func), (_cc, _nc, tt, _ct, _callers) in stats.stats.items():
        total += tt
        where = f"{file}:{func}"
        for name, keys in PARTS:
            if any(k in where for k in keys):
                parts[name] += tt
                break
    parts["the rest"] = total - sum(parts.values())
    solve = next(ct for (file, _l, func), (_cc, _nc, _tt, ct, _c) in stats.stats.items()
                 if func == "solve" and file.endswith("best_response.py"))
    parts["(of the total: inside BestResponse.solve)"] = solve
    buf = io.StringIO()
    pstats.Stats(prof, stream=buf).sort_stats("tottime").print_stats(12)
    return parts, total, buf.getvalue()


def episodes_under(scen, human, planner, model: HumanModel, n: int) -> tuple[dict, float]:
    """Outcome measures of the first n test episodes planned through `model`, and their CPU seconds."""
    t0 = time.process_time()
    ep = run_episodes(scen, PlanningRobot(planner, model), human, scen.test_starts(n))
    return outcome_measures(scen, ep), time.process_time() - t0


def paired(ref: dict, other: dict) -> tuple[np.ndarray, int]:
    """Per-episode reward differences other - ref and the number of episodes whose merge in front flips, between
    two runs of the same test episodes (outcome measures as `episodes_under` returns them)."""
    diff = np.asarray(other["reward"]) - np.asarray(ref["reward"])
    return diff, int((np.asarray(other["merged_front"]) != np.asarray(ref["merged_front"])).sum())


def compare_episodes(scen, human, planner, n: int) -> tuple[dict, list[str]]:
    """Section 4: the oracle's test episodes under the warm-start rule and under chaining, paired."""
    runs = {name: episodes_under(scen, human, planner, model, n)
            for name, model in (("call", human.true_model()), ("chain", ChainedBestResponse(human.best_response)))}
    (a, cpu_a), (b, cpu_b) = runs["call"], runs["chain"]
    diff, flips = paired(a, b)
    out = {"episodes": n, "cpu_s": {"call": cpu_a, "chain": cpu_b},
           "test_reward": {"call": float(a["reward"].mean()), "chain": float(b["reward"].mean())},
           "merge_front_rate": {"call": float(a["merged_front"].mean()), "chain": float(b["merged_front"].mean())},
           "reward_diff_mean": float(diff.mean()), "reward_diff_max_abs": float(np.abs(diff).max()),
           "episodes_differing_1e-6": int((np.abs(diff) > 1e-6).sum()), "merge_front_flips": flips,
           "differing": [{"episode": int(i), "call": float(a["reward"][i]), "chain": float(b["reward"][i])}
                         for i in np.flatnonzero(np.abs(diff) > 1e-3)]}
    lines = [f"\n4. The oracle's first {n} test episodes under each rule (default planner, paired by episode):"]
    for name in ("call", "chain"):
        lines.append(f"   {name:>5}: CPU {out['cpu_s'][name]:7.1f} s  test_reward {out['test_reward'][name]:9.4f}  "
                     f"merge_front {out['merge_front_rate'][name]:.3f}")
    lines.append(f"   chain / call CPU {cpu_b / cpu_a:.2f}; reward chain - call: mean {out['reward_diff_mean']:+.2e}, "
                 f"max |diff| {out['reward_diff_max_abs']:.2e}; {out['episodes_differing_1e-6']} of {n} episodes "
                 f"differ by > 1e-6, {flips} change merge-in-front")
    lines += [f"   episode {d['episode']:>3}: call {d['call']:9.3f}  chain {d['chain']:9.3f}" for d in out["differing"]]
    return out, lines


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--batch", type=int, default=50, help="situations B (default 50: the rows of a 50-episode trial)")
    ap.add_argument("--steps", type=int, default=3, help="timed receding-horizon plan steps")
    ap.add_argument("--warmup-steps", type=int, default=2)
    ap.add_argument("--repeats", type=int, default=2, help="times each setting plans each state (CPU: the least)")
    ap.add_argument("--eager", action="store_true", help="eager kernels instead of compiled")
    ap.add_argument("--episodes", type=int, default=50, help="test episodes of section 4 (0: skip it)")
    ap.add_argument("--kernel-cache", type=Path, default=ROOT / ".hri_cache/kernels")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", type=Path, default=ROOT / "benchmarks/results/inner.json")
    args = ap.parse_args(argv)

    compiled = not args.eager
    kernels.configure(compiled, args.kernel_cache)
    scen, human, cfg = bp.load_world()
    planner = bp.planner_for(scen, cfg, f"{'compiled' if compiled else 'eager'}-multi")
    log = NewtonLog()
    log.install()
    lines = [f"torch {torch.__version__} threads={torch.get_num_threads()} {machine.describe()} "
             f"loadavg={os.getloadavg()[0]:.2f} kernels={'compiled' if compiled else 'eager'} B={args.batch} "
             f"starts={list(cfg.starts)} inner_tol={cfg.inner_tol}"]
    st, _ = bp.warm_up(scen, human, planner, args.batch, args.warmup_steps, args.seed)
    true, chained = human.true_model(), ChainedBestResponse(human.best_response)
    out: dict = {"batch": args.batch, "compiled": compiled, "steps": []}
    with kernels.compiled(compiled):
        planner.plan(st.sit, true, st.warm_R, st.warm_H)  # loads every kernel before anything is timed
        parts, total, top = profile_parts(planner, true, st)
        out["profile_cpu_s"] = parts
        lines.append(f"\n1. Profile of one plan call (cProfile, {total:.3f} CPU-s under the profiler):")
        lines += [f"   {name:<44s}{v:8.3f} s  {100 * v / total:5.1f}%" for name, v in parts.items()]
        lines.append("   top entries by own time:\n" + "\n".join("     " + ln for ln in top.splitlines()[6:20]))
        rows = []
        for _ in range(args.steps):
            res_of, step = {}, {}
            for name, model in (("call", true), ("chain", chained)):
                best = float("inf")
                for _ in range(args.repeats):
                    log.clear()
                    t0 = time.process_time()
                    res = planner.plan(st.sit, model, st.warm_R, st.warm_H)
                    best = min(best, time.process_time() - t0)
                step[name] = {"cpu_s": best, "evaluations": res.evaluations, **log.summary()}
                res_of[name] = res
            a, b = res_of["call"], res_of["chain"]
            step["chain_vs_call"] = {"max_abs_u_R": float((a.u_R - b.u_R).abs().max()),
                                     "max_abs_value": float((a.value - b.value).abs().max()),
                                     "same_start_chosen": float((a.start == b.start).double().mean())}
            out["steps"].append(step)
            rows.append(step)
            st = bp.advance(scen, human, st, a)
    lines.append(f"\n2.-3. Newton's work per plan step and the inner warm start (call = today's rule, chain = each "
                 f"row from its last answer); CPU the least of {args.repeats} runs:")
    hdr = (f"   {'step':>4} {'start':>6} {'CPU s':>7} {'outer ev':>9} {'solves':>7} {'calls':>6} {'calls/solve':>12} "
           f"{'max':>4} {'row-calls':>10} {'per row mean/med/p90/max':>25} {'lock-step used':>15}")
    lines.append(hdr)
    for k, step in enumerate(rows):
        for name in ("call", "chain"):
            s = step[name]
            lines.append(f"   {k:>4} {name:>6} {s['cpu_s']:7.3f} {s['evaluations']:9d} {s['solves']:7d} {s['calls']:6d} "
                         f"{s['calls_per_solve_mean']:12.1f} {s['calls_per_solve_max']:4d} {s['row_calls']:10d} "
                         f"{s['row_calls_mean']:7.1f}/{s['row_calls_median']:4.0f}/{s['row_calls_p90']:4.0f}/"
                         f"{s['row_calls_max']:<4d}     {100 * s['lock_step_share_used']:9.0f}%")
        d = step["chain_vs_call"]
        lines.append(f"          chain vs call: max |u_R diff| {d['max_abs_u_R']:.1e}, max |value diff| "
                     f"{d['max_abs_value']:.1e}, same start chosen {100 * d['same_start_chosen']:.0f}%")
    cpu = {n: sum(s[n]["cpu_s"] for s in rows) for n in ("call", "chain")}
    calls = {n: sum(s[n]["row_calls"] for s in rows) for n in ("call", "chain")}
    lines.append(f"   total: chain / call CPU {cpu['chain'] / cpu['call']:.2f}, row-calls "
                 f"{calls['chain'] / calls['call']:.2f}; per-row call histogram (call, step 0): "
                 f"{rows[0]['call']['row_calls_histogram']}")
    if args.episodes > 0:
        log.uninstall()  # the episodes are timed without the counting wrapper
        with kernels.compiled(compiled):
            out["episodes"], more = compare_episodes(scen, human, planner, args.episodes)
        lines += more
    text = "\n".join(lines) + "\n"
    print(text, end="")
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(out, indent=1) + "\n")
    args.out.with_suffix(".txt").write_text(text)


if __name__ == "__main__":
    main()
