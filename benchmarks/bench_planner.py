"""Throughput of the batched nested planner, compiled and eager, against a naive one-scenario-at-a-time SciPy planner.

What is measured (one torch thread, CPU time ``time.process_time``; wall time too):

1. Batched planner: scenario-plan-steps per CPU-second for each batch size B. A plan step is one
   ``NestedPlanner.plan`` call for the batch at the configured tolerances. The regime is the receding-horizon
   one the planner runs in: a batch of situations is first driven for ``--warmup-steps`` receding-horizon
   steps (plan with the default planner, the ground-truth human responds, both cars step, warm starts
   shift), then each planner setting is timed on a few warm-started plan steps from that common state (the
   world advances between timed steps, untimed). The warm-up runs once at the largest B; smaller batches
   are its first B members (members of a batch are solved independently). Four settings: the config default
   (multi-start, ``conf/planner/nested.yaml``) and a single start (``starts=("warm",)``), each compiled
   (``planner.compile=true``, kernels from AOTInductor, planning/kernels.py) and eager (the same algorithm
   in plain PyTorch: today's planner without compilation).
2. Compile cost: the kernel cache starts empty (a temporary directory unless ``--kernel-cache`` names one),
   so the warm-up's first plan call compiles every kernel it uses; its CPU time (this process and the
   compiler's child processes) and wall time are reported apart ("cold"); every timed call is warm.
3. Naive baseline: ``scipy.optimize.minimize(method="L-BFGS-B")`` over torch autograd, one scenario at a
   time, single start "warm", on the first few members of the same warmed-up state (the same problems as the
   batched planners' first timed step). Each outer evaluation solves the human's best response with SciPy
   L-BFGS-B from the planning call's warm start (the warm-start rule of planning/human_model.py) and takes the
   implicit gradient from ``torch.autograd.functional.hessian`` of R_H in (u_H, u_R).
4. Mean outer evaluations per member, ``res.evaluations / (B * n_starts)``.

Targets (issue "planner speed"): the default planner >= 100 steps/CPU-s at B=50 (the rows of one 50-episode
trial); a single start >= 300 at B=256 and >= 1000 at B=1024.
Run ``python benchmarks/bench_planner.py --quick`` for B = 1, 16, 50 only; the default is B = 1, 16, 50, 256, 1024.
"""

from __future__ import annotations

import os

# One thread everywhere, set before numpy/scipy load their BLAS: torch.set_num_threads does not reach the
# OpenBLAS bundled with numpy/scipy, and a multi-threaded OpenBLAS makes each SciPy L-BFGS-B iteration
# (setulb, n = 10) ~50x slower on this machine (~3.7 ms instead of ~0.07 ms, CPU time summed over threads).
for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"

import argparse  # noqa: E402
import cProfile  # noqa: E402
import gc  # noqa: E402
import io  # noqa: E402
import json  # noqa: E402
import math  # noqa: E402
import platform  # noqa: E402
import pstats  # noqa: E402
import resource  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from dataclasses import dataclass, replace  # noqa: E402
from pathlib import Path  # noqa: E402

import machine  # noqa: E402  (benchmarks/machine.py)
import numpy as np  # noqa: E402
import scipy  # noqa: E402
import scipy.optimize  # noqa: E402
import torch  # noqa: E402
from omegaconf import OmegaConf  # noqa: E402

from hri_bench.humans.default import DefaultHuman  # noqa: E402
from hri_bench.planning import kernels  # noqa: E402
from hri_bench.planning.nested import NestedPlanner, PlannerConfig  # noqa: E402
from hri_bench.world.dynamics import DTYPE, shift  # noqa: E402
from hri_bench.world.scenario import Scenario, Situation  # noqa: E402

torch.set_num_threads(1)
try:  # in case numpy was imported before this module (the variables above then came too late)
    from threadpoolctl import threadpool_info, threadpool_limits

    threadpool_limits(1)
except ImportError:  # pragma: no cover - threadpoolctl is optional
    threadpool_info = None

ROOT = Path(__file__).resolve().parents[1]
TARGETS = {("multi", 50): 100.0, ("single", 256): 300.0, ("single", 1024): 1000.0}  # steps / CPU-s the issue asks
SETTINGS = ("compiled-multi", "compiled-single", "eager-multi", "eager-single")  # compile x (default starts, warm)
INNER_FTOL = 0.0  # SciPy L-BFGS-B accepts factr = 0: the inner solve then stops on gtol (or a failed search)
INNER_MAXITER = 1000  # quasi-Newton needs more iterations than the batched planner's Newton (inner_max_iter)


# ---------------------------------------------------------------------------------------------- setup
def load_world() -> tuple[Scenario, DefaultHuman, PlannerConfig]:
    sc = OmegaConf.to_container(OmegaConf.load(ROOT / "conf/scenario/merge.yaml"))
    hc = OmegaConf.to_container(OmegaConf.load(ROOT / "conf/human/default.yaml"))
    pc = OmegaConf.to_container(OmegaConf.load(ROOT / "conf/planner/nested.yaml"), resolve=True)
    pc["starts"] = tuple(pc["starts"])
    cfg = PlannerConfig(**{**pc, "compile": True})
    scen = Scenario.from_config(sc)
    # As hri_bench.trial.build_setup does: the human's best response uses the planner's inner tolerances.
    human = DefaultHuman(scen, hc, inner_tol=cfg.inner_tol, inner_max_iter=cfg.inner_max_iter)
    return scen, human, cfg


def planner_for(scen: Scenario, cfg: PlannerConfig, setting: str) -> NestedPlanner:
    """The planner of a setting `<compiled|eager>-<multi|single>` (planner.compile is switched by `timed`)."""
    mode, starts = setting.split("-")
    cfg = replace(cfg, compile=mode == "compiled")
    return NestedPlanner(scen, cfg if starts == "multi" else replace(cfg, starts=("warm",)))


def children_cpu() -> float:
    """CPU seconds of this process's finished children (the C++ compiler runs there)."""
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


@dataclass
class State:
    """A receding-horizon state: situations plus the robot's and the human's shifted previous plans."""

    sit: Situation
    warm_R: torch.Tensor | None  # robot's previous plan, shifted (B, T, 2)
    warm_H: torch.Tensor | None  # robot's previous prediction of the human, shifted (B, T, 2)
    human_warm: torch.Tensor  # the simulated human's own previous plan, shifted (B, T, 2)

    def head(self, n: int) -> State:
        def cut(t: torch.Tensor | None) -> torch.Tensor | None:
            return None if t is None else t[:n].clone()

        return State(self.sit.index(slice(0, n)), cut(self.warm_R), cut(self.warm_H), cut(self.human_warm))


def advance(scen: Scenario, human: DefaultHuman, st: State, res) -> State:
    """Execute the first controls of the plan and the human's response (as hri_bench.evaluation does)."""
    dyn = scen.dynamics
    u_H = human.act(st.sit, res.u_R, st.human_warm).detach()
    x_R, x_H = dyn.step(st.sit.x_R, res.u_R[:, 0]), dyn.step(st.sit.x_H, u_H[:, 0])
    return State(st.sit.advance(x_R, x_H, dyn.dt), shift(res.u_R), res.warm_H, shift(u_H))


def warm_up(scen: Scenario, human: DefaultHuman, planner: NestedPlanner, B: int, steps: int,
            seed: int) -> tuple[State, list[float]]:
    sit = scen.sample_starts(B, torch.Generator().manual_seed(seed))
    st = State(sit, None, None, scen.dynamics.constant_velocity_controls(sit.x_H, human.horizon))
    times = []
    model = human.true_model()
    with kernels.compiled(planner.cfg.compile):
        for _ in range(steps):
            t0 = time.process_time()
            res = planner.plan(st.sit, model, st.warm_R, st.warm_H)
            st = advance(scen, human, st, res)
            times.append(time.process_time() - t0)
    return st, times


# ---------------------------------------------------------------------------------------------- batched
def time_batched(scen: Scenario, human: DefaultHuman, planner: NestedPlanner, st: State, steps: int) -> dict:
    """Time `steps` receding-horizon plan calls from st (the world advances between them, untimed)."""
    B, K = st.sit.batch, len(planner.cfg.starts)
    model = human.true_model()
    cpu, wall, evals, values = [], [], [], []
    first_value = None
    with kernels.compiled(planner.cfg.compile):
        for k in range(steps):
            gc.collect()
            c0, w0 = time.process_time(), time.perf_counter()
            res = planner.plan(st.sit, model, st.warm_R, st.warm_H)
            c1, w1 = time.process_time(), time.perf_counter()
            cpu.append(c1 - c0)
            wall.append(w1 - w0)
            evals.append(res.evaluations / (B * K))
            values.append(float(res.value.mean()))
            if k == 0:
                first_value = res.value.clone()
            if k + 1 < steps:
                st = advance(scen, human, st, res)
    cpu_s, wall_s = sum(cpu), sum(wall)
    return {
        "B": B, "n_starts": K, "steps_timed": steps,
        "cpu_s": cpu, "wall_s": wall, "cpu_s_per_step": cpu_s / steps, "wall_s_per_step": wall_s / steps,
        "steps_per_cpu_s": B * steps / cpu_s, "steps_per_wall_s": B * steps / wall_s,
        "evaluations_per_member": evals, "mean_evaluations_per_member": float(np.mean(evals)),
        "mean_value": values, "_first_value": first_value,
    }


# ---------------------------------------------------------------------------------------------- naive
class NaivePlanner:
    """One scenario at a time: SciPy L-BFGS-B outer and inner, implicit gradient from dense Hessians."""

    def __init__(self, scen: Scenario, human: DefaultHuman, cfg: PlannerConfig) -> None:
        self.scen, self.human, self.cfg = scen, human, cfg
        self.T = cfg.horizon
        self.inner_log: list[dict] = []

    def plan(self, sit: Situation, warm_R: torch.Tensor, warm_H: torch.Tensor) -> dict:
        """sit: a single situation (batch 1); warm_R, warm_H (1, T, 2). Returns value, plans and counters."""
        T, dyn = self.T, self.scen.dynamics
        r_H, r_R = self.human.reward, self.scen.robot_reward
        trucks = sit.truck_positions(T, dyn.dt)
        x_R, x_H = sit.x_R, sit.x_H
        n = 2 * T

        def human_reward(u_H: torch.Tensor, u_R: torch.Tensor) -> torch.Tensor:
            others = dyn.rollout(x_R, u_R.view(1, T, 2))[..., None, :2]
            return r_H(x_H, u_H.view(1, T, 2), others, trucks).sum()

        def robot_reward(u_R: torch.Tensor, u_H: torch.Tensor) -> torch.Tensor:
            traj_H = dyn.rollout(x_H, u_H.view(1, T, 2))
            return r_R(x_R, u_R.view(1, T, 2), traj_H[..., None, :2], trucks).sum()

        inner_warm = warm_H.reshape(n).detach().numpy().copy()

        def best_response(u_R: torch.Tensor) -> np.ndarray:
            def fg(z: np.ndarray) -> tuple[float, np.ndarray]:
                u = torch.tensor(z, dtype=DTYPE, requires_grad=True)
                with torch.enable_grad():
                    val = -human_reward(u, u_R)
                    (g,) = torch.autograd.grad(val, u)
                return float(val.detach()), g.numpy()

            r = scipy.optimize.minimize(fg, inner_warm, jac=True, method="L-BFGS-B", options={
                "gtol": self.cfg.inner_tol, "ftol": INNER_FTOL, "maxiter": INNER_MAXITER, "maxcor": 10})
            self.inner_log.append({"nit": int(r.nit), "nfev": int(r.nfev), "grad": float(np.abs(r.jac).max()),
                                   "success": bool(r.success), "message": str(r.message)})
            return r.x  # every solve starts from the call's warm start (planning/human_model.py)

        def outer(z: np.ndarray) -> tuple[float, np.ndarray]:
            u_R = torch.tensor(z, dtype=DTYPE)
            u_H = torch.tensor(best_response(u_R), dtype=DTYPE)
            # Implicit gradient: du_H/du_R = -H_HH^-1 H_HR, from the dense Hessian of R_H in (u_H, u_R).
            hess = torch.autograd.functional.hessian(lambda w: human_reward(w[:n], w[n:]), torch.cat([u_H, u_R]))
            du_H = -torch.linalg.solve(hess[:n, :n], hess[:n, n:])
            uR, uH = u_R.clone().requires_grad_(True), u_H.clone().requires_grad_(True)
            with torch.enable_grad():
                val = robot_reward(uR, uH)
                g_R, g_H = torch.autograd.grad(val, (uR, uH))
            grad = g_R + du_H.T @ g_H
            return -float(val.detach()), -grad.numpy()

        n_inner0 = len(self.inner_log)
        r = scipy.optimize.minimize(outer, warm_R.reshape(n).detach().numpy(), jac=True, method="L-BFGS-B",
                                    options={"gtol": self.cfg.outer_gtol, "ftol": self.cfg.outer_ftol,
                                             "maxiter": self.cfg.outer_max_iter, "maxcor": self.cfg.memory})
        return {"value": -float(r.fun), "nfev": int(r.nfev), "nit": int(r.nit), "message": str(r.message),
                "grad": float(np.abs(r.jac).max()), "inner_solves": len(self.inner_log) - n_inner0}


def time_naive(naive: NaivePlanner, st: State, n: int) -> dict:
    cpu, wall, out = [], [], []
    for i in range(n):
        warm_R = st.warm_R[i:i + 1]
        warm_H = st.warm_H[i:i + 1]
        gc.collect()
        c0, w0 = time.process_time(), time.perf_counter()
        r = naive.plan(st.sit.index(slice(i, i + 1)), warm_R, warm_H)
        c1, w1 = time.process_time(), time.perf_counter()
        cpu.append(c1 - c0)
        wall.append(w1 - w0)
        out.append(r)
    inner = naive.inner_log
    grads = np.array([d["grad"] for d in inner])
    return {
        "scenarios": n, "cpu_s": cpu, "wall_s": wall,
        "steps_per_cpu_s": n / sum(cpu), "steps_per_wall_s": n / sum(wall),
        "cpu_s_per_step": sum(cpu) / n, "wall_s_per_step": sum(wall) / n,
        "values": [r["value"] for r in out], "outer_nfev": [r["nfev"] for r in out],
        "outer_nit": [r["nit"] for r in out], "outer_messages": [r["message"] for r in out],
        "outer_final_grad": [r["grad"] for r in out],
        "mean_evaluations_per_member": float(np.mean([r["nfev"] for r in out])),
        "inner": {
            "solves": len(inner), "mean_nit": float(np.mean([d["nit"] for d in inner])),
            "mean_nfev": float(np.mean([d["nfev"] for d in inner])),
            "grad_median": float(np.median(grads)), "grad_max": float(grads.max()),
            "frac_reached_gtol": float((grads <= naive.cfg.inner_tol).mean()),
            "frac_success": float(np.mean([d["success"] for d in inner])),
            "messages": sorted({d["message"] for d in inner}),
        },
    }


# ---------------------------------------------------------------------------------------------- profile
def profile_once(scen: Scenario, human: DefaultHuman, planner: NestedPlanner, st: State, top: int = 15) -> str:
    prof = cProfile.Profile()
    prof.enable()
    planner.plan(st.sit, human.true_model(), st.warm_R, st.warm_H)
    prof.disable()
    buf = io.StringIO()
    stats = pstats.Stats(prof, stream=buf)
    stats.sort_stats("tottime").print_stats(top)
    stats.sort_stats("cumulative").print_stats(top)
    return buf.getvalue()


# ---------------------------------------------------------------------------------------------- main
# Timed plan steps per (setting, B), the same at every B so that every row of the table averages the same steps:
# the first timed step after the warm-up costs 2-3x the later ones at every B (more outer evaluations per member),
# so timing fewer steps at the larger batches (5/3/2/1 at B <= 1/50/256/larger, as this benchmark did before)
# made them look slower per row than the smaller ones.
TIMED_STEPS, QUICK_TIMED_STEPS = 3, 1


def fmt(x: float | None, spec: str = ".2f") -> str:
    return "-" if x is None or (isinstance(x, float) and math.isnan(x)) else format(x, spec)


class _Tee(io.TextIOBase):
    """stdout that also keeps what was printed (the report is written to <out>.txt beside the JSON)."""

    def __init__(self, inner: io.TextIOBase) -> None:
        self.inner, self.kept = inner, io.StringIO()

    def write(self, s: str) -> int:
        self.kept.write(s)
        return self.inner.write(s)

    def flush(self) -> None:
        self.inner.flush()


def main(argv: list[str] | None = None) -> None:
    tee = _Tee(sys.stdout)
    sys.stdout = tee
    try:
        out = _main(argv)
    finally:
        sys.stdout = tee.inner
    out.with_suffix(".txt").write_text("".join(ln for ln in tee.kept.getvalue().splitlines(keepends=True)
                                               if not ln.startswith("wrote ")))


def _main(argv: list[str] | None = None) -> Path:
    """The benchmark; returns the JSON path (its .txt sibling gets the printed report)."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--batch-sizes", type=int, nargs="+", default=None,
                    help="batch sizes B (default 1 16 50 256 1024; with --quick 1 16 50)")
    ap.add_argument("--quick", action="store_true", help="B = 1, 16, 50 only, fewer timed steps and naive scenarios")
    ap.add_argument("--steps", type=int, default=None,
                    help="timed plan steps per (setting, B) (default 3 at every B; quick 1)")
    ap.add_argument("--warmup-steps", type=int, default=2, help="receding-horizon steps before timing")
    ap.add_argument("--naive-scenarios", type=int, default=None, help="scenarios for the naive baseline (6; quick 4)")
    ap.add_argument("--settings", nargs="+", choices=SETTINGS, default=list(SETTINGS))
    ap.add_argument("--eager-max-batch", type=int, default=1024, help="time the eager settings up to this B only")
    ap.add_argument("--kernel-cache", type=Path, default=None,
                    help="compiled-kernel cache (default: a fresh temporary one, so the compile cost is measured)")
    ap.add_argument("--profile-batch", type=int, default=0,
                    help="if > 0, cProfile one default-planner plan call at this B (<= max B) and print it")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", type=Path, default=ROOT / "benchmarks/results/planner.json")
    args = ap.parse_args(argv)

    sizes = sorted(set(args.batch_sizes or ([1, 16, 50] if args.quick else [1, 16, 50, 256, 1024])))
    n_naive = args.naive_scenarios or (4 if args.quick else 6)
    n_naive = min(n_naive, max(sizes))
    cache = args.kernel_cache or Path(tempfile.mkdtemp(prefix="bench_kernels_"))
    kernels.configure(False, cache)
    scen, human, cfg = load_world()
    planners = {s: planner_for(scen, cfg, s) for s in args.settings}
    load0 = os.getloadavg()
    t_start = time.perf_counter()
    print(f"torch {torch.__version__} threads={torch.get_num_threads()}  scipy {scipy.__version__}  "
          f"python {platform.python_version()}  {machine.describe()}  loadavg={load0[0]:.2f}  kernels={cache}")
    print(f"planner: starts={list(cfg.starts)} extra_start_max_iter={cfg.extra_start_max_iter} "
          f"outer_gtol={cfg.outer_gtol} outer_ftol={cfg.outer_ftol} outer_max_iter={cfg.outer_max_iter} "
          f"memory={cfg.memory} precondition={cfg.precondition} inner_tol={cfg.inner_tol} "
          f"inner_max_iter={cfg.inner_max_iter} extra_start_screen={cfg.extra_start_screen} "
          f"first_human_warm={cfg.first_human_warm}")

    # Compile cost: the first compiled plan call at a small and at a large batch (both Hessian schemes).
    cold_sizes = sorted({min(sizes), max(sizes)})
    c0, w0, k0 = time.process_time(), time.perf_counter(), children_cpu()
    for B in cold_sizes:
        warm_up(scen, human, planner_for(scen, cfg, "compiled-multi"), B, 1, args.seed)
    cold = {"cpu_s": time.process_time() - c0, "compiler_cpu_s": children_cpu() - k0,
            "wall_s": time.perf_counter() - w0, "batch_sizes": cold_sizes}
    print(f"cold compile (empty kernel cache, one plan step at B={cold_sizes}): CPU {cold['cpu_s']:.1f} s here + "
          f"{cold['compiler_cpu_s']:.1f} s in the C++ compiler, wall {cold['wall_s']:.1f} s", flush=True)

    # Warm-up once at the largest B with the default planner; smaller batches are its first members.
    t0 = time.perf_counter()
    state, warm_cpu = warm_up(scen, human, planner_for(scen, cfg, "compiled-multi"), max(sizes), args.warmup_steps,
                              args.seed)
    print(f"warm-up: {args.warmup_steps} receding-horizon steps at B={max(sizes)} (default planner, compiled): "
          f"CPU {sum(warm_cpu):.1f} s, wall {time.perf_counter() - t0:.1f} s", flush=True)

    batched: dict[str, dict[int, dict]] = {s: {} for s in args.settings}
    for B in sizes:
        steps = args.steps or (QUICK_TIMED_STEPS if args.quick else TIMED_STEPS)
        for s in args.settings:
            if s.startswith("eager") and B > args.eager_max_batch:
                continue
            r = time_batched(scen, human, planners[s], state.head(B), steps)
            batched[s][B] = r
            print(f"  {s:16s} B={B:5d}: {steps} step(s) timed, {r['cpu_s_per_step']:.3f} CPU-s/step, "
                  f"{r['steps_per_cpu_s']:.2f} steps/CPU-s, {r['mean_evaluations_per_member']:.1f} evals/member",
                  flush=True)

    naive_planner = NaivePlanner(scen, human, cfg)
    naive = time_naive(naive_planner, state.head(n_naive), n_naive)
    print(f"  naive  B=    1: {n_naive} scenario(s), {naive['cpu_s_per_step']:.2f} CPU-s/step", flush=True)

    # Same problems: member i of the warmed-up state, first timed step, start "warm" (and multi-start).
    naive_vals = torch.tensor(naive["values"], dtype=DTYPE)
    check = {}
    for s in args.settings:
        ref_B = max(batched[s])
        ref = batched[s][ref_B]["_first_value"][:n_naive]
        diff = (naive_vals - ref).abs()
        check[s] = {"reference_B": ref_B, "batched_values": ref.tolist(),
                    "mean_abs_diff": float(diff.mean()), "max_abs_diff": float(diff.max()),
                    "mean_batched_minus_naive": float((ref - naive_vals).mean())}

    profile_text = None
    if args.profile_batch > 0:
        pb = min(args.profile_batch, max(sizes))
        with kernels.compiled(True):
            profile_text = profile_once(scen, human, planners.get("compiled-multi")
                                        or planner_for(scen, cfg, "compiled-multi"), state.head(pb))

    # ------------------------------------------------------------------------------------ report
    print()
    print("Throughput, scenario-plan-steps per CPU-second (one thread); x eager = the same setting without compilation.")
    hdr = (f"{'planner':<18}{'B':>6}{'timed':>7}{'CPU s/step':>12}{'wall s/step':>13}{'steps/CPU-s':>13}"
           f"{'evals/member':>14}{'target':>8}{'met':>5}{'x eager':>9}{'x naive':>9}")
    print(hdr)
    print("-" * len(hdr))
    for s in args.settings:
        for B, r in batched[s].items():
            mode, starts = s.split("-")
            tgt = TARGETS.get((starts, B))
            eager = batched.get(f"eager-{starts}", {}).get(B)
            r["x_eager"] = None if eager is None or mode == "eager" else r["steps_per_cpu_s"] / eager["steps_per_cpu_s"]
            r["ratio_vs_naive_cpu"] = r["steps_per_cpu_s"] / naive["steps_per_cpu_s"]
            r["target_steps_per_s"] = tgt
            met = "-" if tgt is None else ("yes" if r["steps_per_cpu_s"] >= tgt else "no")
            print(f"{s:<18}{B:>6}{r['steps_timed']:>7}{r['cpu_s_per_step']:>12.3f}{r['wall_s_per_step']:>13.3f}"
                  f"{r['steps_per_cpu_s']:>13.2f}{r['mean_evaluations_per_member']:>14.1f}{fmt(tgt, '.0f'):>8}"
                  f"{met:>5}{fmt(r['x_eager'], '.1f'):>9}{r['ratio_vs_naive_cpu']:>9.1f}")
    print(f"{'naive scipy (warm)':<18}{1:>6}{n_naive:>7}{naive['cpu_s_per_step']:>12.3f}{naive['wall_s_per_step']:>13.3f}"
          f"{naive['steps_per_cpu_s']:>13.2f}{naive['mean_evaluations_per_member']:>14.1f}{'-':>8}{'-':>5}{'-':>9}"
          f"{1.0:>9.1f}")
    multi_cost = {B: batched["compiled-single"][B]["steps_per_cpu_s"] / r["steps_per_cpu_s"]
                  for B, r in batched.get("compiled-multi", {}).items() if B in batched.get("compiled-single", {})}
    if multi_cost:
        print("  multi-start cost, CPU per step relative to a single start (compiled): "
              + ", ".join(f"B={B}: {v:.2f}x" for B, v in multi_cost.items()))
    print("  timed = plan steps timed (naive: scenarios, one plan step each); evals/member = res.evaluations /"
          " (B * n_starts), naive: outer nfev.")
    inner = naive["inner"]
    print(f"  naive: outer L-BFGS-B gtol={cfg.outer_gtol} ftol={cfg.outer_ftol} maxiter={cfg.outer_max_iter} "
          f"maxcor={cfg.memory}; inner L-BFGS-B gtol={cfg.inner_tol} ftol={INNER_FTOL} maxiter={INNER_MAXITER} "
          f"maxcor=10; implicit gradient from torch.autograd.functional.hessian (20x20) + dense solve.")
    print(f"  naive inner solves: {inner['solves']}, mean nit {inner['mean_nit']:.1f}, mean nfev "
          f"{inner['mean_nfev']:.1f}, final max|grad| median {inner['grad_median']:.1e} max {inner['grad_max']:.1e}, "
          f"{100 * inner['frac_reached_gtol']:.0f}% reached gtol; messages: {inner['messages']}")
    print(f"  naive outer: nfev {naive['outer_nfev']}, final max|grad| "
          f"{[f'{g:.1e}' for g in naive['outer_final_grad']]}, messages: {sorted(set(naive['outer_messages']))}")
    print()
    print(f"Robot objective (res.value) on the same {n_naive} problems (first timed step):")
    print(f"  naive           : {[round(v, 6) for v in naive['values']]}")
    for s in args.settings:
        c = check[s]
        print(f"  {s:<16}: {[round(v, 6) for v in c['batched_values']]}  mean|diff| {c['mean_abs_diff']:.3e}"
              f"  max|diff| {c['max_abs_diff']:.3e}  mean(batched - naive) {c['mean_batched_minus_naive']:+.3e}")
    if profile_text is not None:
        print()
        print(f"cProfile of one default-planner plan call (compiled) at B={min(args.profile_batch, max(sizes))}:")
        print(profile_text)

    load1 = os.getloadavg()
    total = time.perf_counter() - t_start
    print(f"total wall time {total:.0f} s; loadavg start {load0[0]:.2f}, end {load1[0]:.2f} "
          f"(other processes on the machine inflate wall time more than CPU time)")

    for s in batched:
        for r in batched[s].values():
            r.pop("_first_value")
    result = {
        "environment": {"torch": torch.__version__, "scipy": scipy.__version__, "numpy": np.__version__,
                        "python": platform.python_version(), "threads": torch.get_num_threads(),
                        "cpu_model": machine.cpu_model(), "cpu_count": os.cpu_count(),
                        "loadavg_start": load0, "loadavg_end": load1,
                        "blas_threads": None if threadpool_info is None else
                        [(d.get("internal_api"), d.get("num_threads")) for d in threadpool_info()],
                        "argv": sys.argv[1:], "kernel_isa": kernels.machine()},
        "planner_config": {k: (list(v) if isinstance(v, tuple) else v) for k, v in vars(cfg).items()},
        "cold_compile": cold,
        "warmup": {"steps": args.warmup_steps, "B": max(sizes), "cpu_s": warm_cpu, "seed": args.seed},
        "targets_steps_per_s": {f"{k[0]}@{k[1]}": v for k, v in TARGETS.items()},
        "multi_start_cost": {str(B): v for B, v in multi_cost.items()},
        "batched": {s: {str(B): r for B, r in v.items()} for s, v in batched.items()},
        "naive": {**naive, "inner_ftol": INNER_FTOL, "inner_maxiter": INNER_MAXITER},
        "value_check": check,
        "profile": profile_text,
        "total_wall_s": total,
    }
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(result, indent=2))
    print(f"wrote {args.out} and {args.out.with_suffix('.txt')}")
    return args.out


if __name__ == "__main__":
    main()
