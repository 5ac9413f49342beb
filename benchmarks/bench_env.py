"""Throughput of the batched merge vec env against SB3's DummyVecEnv of single envs, and PPO's wall time.

What is measured (one torch thread, the conf/ defaults: merge scenario, default human, ppo learner):

1. Env steps per second of `MergeVecEnv(n)` (one best-response call for all n sub-envs per step), with the
   planner's kernels compiled (planning/kernels.py, warm cache: one untimed step first) and eager, and of
   `DummyVecEnv` over n `MergeEnv`s (n calls with one member each, eager), n = 1, 8, 32, on the same seeds
   and the same seeded uniform random actions; `--vec-steps` vec steps each (episodes of 50 steps, so the
   timing includes auto-resets). CPU time (``time.process_time``) and wall time; and the largest
   difference between the envs' observations (eager batched and dummy agree, see tests/test_envs.py;
   compiled differs by rounding).
2. PPO (SB3 defaults, the learner's n_envs and rollout_steps) for `--ppo-steps` env steps on the batched
   env (compiled and eager), and for one rollout on a DummyVecEnv of as many sub-envs: wall time per 10k
   env steps, and the share of it spent inside the env's step. Target (issue "planner speed"): the batched
   env at 32 envs >= 1000 env steps per CPU-second.

Writes benchmarks/results/env.json and env.txt. Other processes on the machine inflate wall times (the
load average is recorded at start and end).
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"

import argparse  # noqa: E402
import json  # noqa: E402
import platform  # noqa: E402
import time  # noqa: E402
from collections.abc import Callable  # noqa: E402
from pathlib import Path  # noqa: E402

import machine  # noqa: E402  (benchmarks/machine.py)
import numpy as np  # noqa: E402
import stable_baselines3  # noqa: E402
import torch  # noqa: E402
from stable_baselines3 import PPO  # noqa: E402
from stable_baselines3.common.vec_env import DummyVecEnv, VecEnv  # noqa: E402

from hri_bench.envs.merge_env import MergeEnv  # noqa: E402
from hri_bench.envs.vec_env import MergeVecEnv  # noqa: E402
from hri_bench.envs.world import build_world, default_config, make_human  # noqa: E402
from hri_bench.learners.ppo import PPOSettings  # noqa: E402
from hri_bench.planning import kernels  # noqa: E402

torch.set_num_threads(1)
ROOT = Path(__file__).resolve().parents[1]


KINDS = ("batched-compiled", "batched-eager", "dummy-eager")
TARGET = (32, 1000.0)  # (n_envs, env steps per CPU-s) for the compiled batched env


def make_envs(kind: str, n: int, cfg: dict) -> VecEnv:
    """The batched env or a DummyVecEnv of n single envs, each with its own fresh human."""
    scenario, human, env_cfg = build_world(cfg)
    if kind.startswith("batched"):
        return MergeVecEnv(n, scenario, human, env_cfg)
    return DummyVecEnv([lambda: MergeEnv(scenario, make_human(cfg, scenario), env_cfg) for _ in range(n)])


def time_env(env: VecEnv, vec_steps: int, seed: int, compiled: bool) -> tuple[dict[str, float], np.ndarray]:
    """Steps/s of `vec_steps` steps under seeded random actions; returns the timings and all observations."""
    with kernels.compiled(compiled):
        if compiled:  # load (or compile) the kernels outside the timing: one step from other starts, then reseed
            env.seed(seed + 1)
            env.reset()
            env.step(np.zeros((env.num_envs, 2), dtype=np.float32))
        env.seed(seed)
        obs = [env.reset()]
        rng = np.random.default_rng(seed)
        actions = rng.uniform(-1, 1, (vec_steps, env.num_envs, 2)).astype(np.float32)
        c0, w0 = time.process_time(), time.perf_counter()
        for a in actions:
            obs.append(env.step(a)[0])
        cpu, wall = time.process_time() - c0, time.perf_counter() - w0
    steps = vec_steps * env.num_envs
    return {"env_steps": steps, "cpu_s": cpu, "wall_s": wall, "steps_per_cpu_s": steps / cpu,
            "steps_per_wall_s": steps / wall}, np.stack(obs)


def timed_step(env: VecEnv) -> Callable[[], float]:
    """Wrap env.step_wait to accumulate its wall time; returns a reader of the total."""
    total = [0.0]
    inner = env.step_wait

    def step_wait():
        t = time.perf_counter()
        out = inner()
        total[0] += time.perf_counter() - t
        return out

    env.step_wait = step_wait  # type: ignore[method-assign]
    return lambda: total[0]


def time_ppo(kind: str, settings: PPOSettings, cfg: dict, steps: int, seed: int) -> dict[str, float]:
    env = make_envs(kind, settings.n_envs, cfg)
    env_time = timed_step(env)
    model = PPO(settings.policy, env, n_steps=settings.n_steps, seed=seed, device="cpu", verbose=0, **dict(settings.ppo))
    steps = max(settings.steps_used(steps), settings.rollout_steps)
    with kernels.compiled(kind.endswith("compiled")):
        c0, w0 = time.process_time(), time.perf_counter()
        model.learn(total_timesteps=steps)
        cpu, wall = time.process_time() - c0, time.perf_counter() - w0
    return {"env_steps": steps, "wall_s": wall, "cpu_s": cpu, "wall_s_per_10k": wall * 1e4 / steps,
            "cpu_s_per_10k": cpu * 1e4 / steps, "env_share": env_time() / wall}


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n-envs", type=int, nargs="+", default=[1, 8, 32])
    ap.add_argument("--vec-steps", type=int, default=60, help="vec env steps timed per setting")
    ap.add_argument("--ppo-steps", type=int, default=10240, help="env steps of PPO on the batched env")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--kernel-cache", type=Path, default=ROOT / ".hri_cache/kernels",
                    help="compiled-kernel cache (compiled once there if empty, outside the timings)")
    ap.add_argument("--out", type=Path, default=ROOT / "benchmarks/results/env.json")
    args = ap.parse_args(argv)
    kernels.configure(False, args.kernel_cache)
    cfg = default_config()
    settings = PPOSettings.from_config(cfg["learner"], horizon=int(cfg["planner"]["horizon"]))
    load0, t0 = os.getloadavg(), time.perf_counter()
    lines = [f"torch {torch.__version__} threads={torch.get_num_threads()}  sb3 {stable_baselines3.__version__}  "
             f"python {platform.python_version()}  {machine.describe()}  loadavg={load0[0]:.2f}"]
    print(lines[0], flush=True)

    envs = []
    for n in args.n_envs:
        row = {"n_envs": n}
        observed = {}
        for kind in KINDS:
            row[kind], observed[kind] = time_env(make_envs(kind, n, cfg), args.vec_steps, args.seed,
                                                 kind.endswith("compiled"))
        b, d = row["batched-compiled"], row["dummy-eager"]
        row["speedup_cpu_vs_dummy"] = b["steps_per_cpu_s"] / d["steps_per_cpu_s"]
        row["speedup_cpu_vs_eager"] = b["steps_per_cpu_s"] / row["batched-eager"]["steps_per_cpu_s"]
        row["max_obs_diff_eager"] = float(np.abs(observed["batched-eager"] - observed["dummy-eager"]).max())
        row["max_obs_diff_compiled"] = float(np.abs(observed["batched-compiled"] - observed["batched-eager"]).max())
        envs.append(row)
        print(f"  n_envs={n:3d}: " + "  ".join(f"{k} {row[k]['steps_per_cpu_s']:7.1f}/CPU-s" for k in KINDS), flush=True)

    ppo = {}
    for kind in ("batched-compiled", "batched-eager"):
        ppo[kind] = time_ppo(kind, settings, cfg, args.ppo_steps, args.seed)
        print(f"  ppo {kind}: {ppo[kind]['cpu_s_per_10k']:.1f} CPU-s / 10k steps", flush=True)
    ppo["dummy-eager"] = time_ppo("dummy-eager", settings, cfg, settings.rollout_steps, args.seed)
    print(f"  ppo dummy:   {ppo['dummy-eager']['cpu_s_per_10k']:.1f} CPU-s / 10k steps", flush=True)
    load1 = os.getloadavg()

    lines.append(f"env steps per CPU-second, {args.vec_steps} vec steps per setting, seeded uniform random actions "
                 "(episodes of 50 steps; auto-resets included)")
    lines.append(f"{'n_envs':>6}" + "".join(f"{k:>18}" for k in KINDS)
                 + f"{'x dummy':>9}{'x eager':>9}{'target':>8}{'met':>5}{'|obs diff| eager':>18}{'compiled':>10}")
    for r in envs:
        tgt = TARGET[1] if r["n_envs"] == TARGET[0] else None
        met = "-" if tgt is None else ("yes" if r["batched-compiled"]["steps_per_cpu_s"] >= tgt else "no")
        lines.append(f"{r['n_envs']:>6}" + "".join(f"{r[k]['steps_per_cpu_s']:>18.1f}" for k in KINDS)
                     + f"{r['speedup_cpu_vs_dummy']:>9.2f}{r['speedup_cpu_vs_eager']:>9.2f}"
                     + f"{'-' if tgt is None else f'{tgt:.0f}':>8}{met:>5}"
                     + f"{r['max_obs_diff_eager']:>18.2e}{r['max_obs_diff_compiled']:>10.1e}")
    lines.append(f"PPO (SB3 defaults, n_envs={settings.n_envs}, rollout_steps={settings.rollout_steps}, "
                 f"n_steps={settings.n_steps})")
    for kind, p in ppo.items():
        lines.append(f"  {kind:8s} {p['env_steps']:6d} env steps: {p['wall_s']:7.1f} s wall, {p['cpu_s']:7.1f} s CPU; "
                     f"{p['wall_s_per_10k']:6.1f} s wall / 10k steps ({p['cpu_s_per_10k']:6.1f} CPU); "
                     f"env step {100 * p['env_share']:.0f}% of wall")
    lines.append(f"total wall time {time.perf_counter() - t0:.0f} s; loadavg start {load0[0]:.2f}, end {load1[0]:.2f} "
                 "(other processes on the machine inflate wall time more than CPU time)")
    text = "\n".join(lines)
    print("\n".join(lines[1:]))
    result = {"envs": envs, "ppo": ppo, "settings": {"n_envs": settings.n_envs, "rollout_steps": settings.rollout_steps,
                                                    "vec_steps": args.vec_steps, "seed": args.seed},
              "machine": {"torch": torch.__version__, "sb3": stable_baselines3.__version__,
                          "python": platform.python_version(), "cpu_model": machine.cpu_model(),
                          "cpu_count": os.cpu_count(), "loadavg_start": load0, "loadavg_end": load1}}
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(result, indent=2))
    args.out.with_suffix(".txt").write_text(text + "\n")
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
