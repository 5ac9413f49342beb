"""planner.first_human_warm, before (constant_velocity) and after (response): CPU of whole trials and their test
episodes paired one by one.

An episode's first plan step is the costliest of all: every outer evaluation re-solves the human's best response
from its constant-velocity plan, ~30 Newton iterations each, where later steps start from the last prediction
(benchmarks/results/first_warm.txt gives the first test step's CPU beside all test steps'). With `response`
the human's first solves start from its best response to the robot keeping its velocity instead: the simulated
human's and the model's alike, so the oracle stays exact. Which local optimum a solve lands in can change, so
the test episodes can change too; this says how much.

Each trial runs in this process (`trial.run_trial`, compiled kernels from --kernel-cache, a fresh data and model
cache per run), the two settings alternating in each round; CPU is `time.process_time` around the trial (no
imports, no MLflow). The episodes of the first round are paired by index (the same test starts). With
`--process`, the oracle trial also runs as the issue's target states it, `python -m hri_bench learner=oracle
n_test_episodes=50` in its own process (bench_trials.run: imports, kernel loading and MLflow included).

    python benchmarks/bench_first_warm.py --kernel-cache .hri_cache/kernels --rounds 2
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"

import argparse  # noqa: E402
import dataclasses  # noqa: E402
import json  # noqa: E402
import shutil  # noqa: E402
import statistics  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402
import torch  # noqa: E402
from hydra import compose, initialize_config_dir  # noqa: E402
from omegaconf import OmegaConf  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))
import bench_planner  # noqa: E402  (benchmarks/bench_planner.py)
import bench_trials  # noqa: E402  (benchmarks/bench_trials.py)
import machine  # noqa: E402  (benchmarks/machine.py)

import hri_bench.planning.best_response as best_response  # noqa: E402
import hri_bench.planning.nested as nested  # noqa: E402
from hri_bench.planning import kernels  # noqa: E402
from hri_bench.trial import run_trial  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
SETTINGS = ("constant_velocity", "response")
TRIALS = {"oracle-50": ["learner=oracle", "n_test_episodes=50"],
          "tom-50": ["learner=tom", "n_test_episodes=50"]}


def first_steps() -> list[float]:
    """Patch NestedPlanner.plan to record each call's CPU; returns the list it appends to."""
    calls: list[float] = []
    plan = nested.NestedPlanner.plan

    def timed(self, *args, **kwargs):
        t0 = time.process_time()
        out = plan(self, *args, **kwargs)
        calls.append(time.process_time() - t0)
        return out

    nested.NestedPlanner.plan = timed
    return calls


def profile_steps(kernel_cache: Path, B: int, steps: int) -> list[str]:
    """The first `steps` receding-horizon plan steps of B of the planner benchmark's starts (bench_planner: default
    planner, compiled, against the default human), per setting: CPU, outer evaluations per member, and the Newton
    iterations of the best-response solves (mean and max over the step's solves)."""
    scen, human, cfg = bench_planner.load_world()
    iters: list[int] = []
    newton = best_response.newton_maximize

    def counted(*args, **kwargs):
        res = newton(*args, **kwargs)
        iters.append(res.iterations)
        return res

    best_response.newton_maximize = counted
    out = []
    try:
        with kernels.compiled(True, kernel_cache):
            for setting in SETTINGS:
                planner = nested.NestedPlanner(scen, dataclasses.replace(cfg, first_human_warm=setting))
                human.first_warm = setting
                sit = scen.sample_starts(B, torch.Generator().manual_seed(0))
                st = bench_planner.State(sit, None, None, human.initial_warm(sit, scen.dynamics))
                for k in range(steps):
                    del iters[:]
                    t0 = time.process_time()
                    res = planner.plan(st.sit, human.true_model(), st.warm_R, st.warm_H)
                    cpu = time.process_time() - t0
                    out.append(f"  {setting:18s} step {k}: CPU {cpu:6.2f} s  evaluations/member "
                               f"{res.evaluations / (B * len(cfg.starts)):6.1f}  best-response solves {len(iters):4d}, "
                               f"Newton iterations mean {np.mean(iters):5.1f} max {max(iters)}")
                    print(out[-1], flush=True)
                    st = bench_planner.advance(scen, human, st, res)
    finally:
        best_response.newton_maximize = newton
        human.first_warm = "constant_velocity"
    return out


def run(overrides: list[str], setting: str, kernels: Path, calls: list[float]) -> dict:
    cache = Path(tempfile.mkdtemp(prefix="first_warm_"))
    (cache / "kernels").symlink_to(kernels.resolve(), target_is_directory=True)
    try:
        with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
            cfg = compose("config", overrides=[*overrides, f"planner.first_human_warm={setting}", f"cache_dir={cache}",
                                               "planner.compile=true", "tracking.plot_episodes=0"])
        del calls[:]
        t0 = time.process_time()
        res = run_trial(OmegaConf.to_container(cfg, resolve=True))
        cpu = time.process_time() - t0
    finally:
        shutil.rmtree(cache, ignore_errors=True)
    test_calls = calls[-res.episodes.rewards.shape[1]:]  # one plan call per test step (earlier ones: data collection)
    return {"cpu_s": cpu, "plan_calls": len(calls), "test_plan_cpu_s": sum(test_calls),
            "first_test_step_cpu_s": test_calls[0],
            "reward": res.measures["reward"].tolist(), "merged_front": res.measures["merged_front"].tolist(),
            "summary": {k: float(v) for k, v in res.summary.items() if isinstance(v, int | float)}}


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--kernel-cache", type=Path, required=True, help="a warm compiled-kernel cache")
    ap.add_argument("--rounds", type=int, default=2)
    ap.add_argument("--trials", nargs="+", choices=list(TRIALS), default=list(TRIALS))
    ap.add_argument("--profile-batch", type=int, default=50, help="B of the per-step profile")
    ap.add_argument("--profile-steps", type=int, default=4, help="plan steps of the per-step profile")
    ap.add_argument("--process", action="store_true", help="also time the oracle trial as whole processes")
    ap.add_argument("--workdir", type=Path, default=Path("/tmp/hri_bench_first_warm"))
    ap.add_argument("--out", type=Path, default=ROOT / "benchmarks/results/first_warm")
    args = ap.parse_args(argv)
    torch.set_num_threads(1)
    steps = profile_steps(args.kernel_cache, args.profile_batch, args.profile_steps)
    calls = first_steps()
    load0 = os.getloadavg()[0]
    runs: dict[str, dict[str, list[dict]]] = {t: {s: [] for s in SETTINGS} for t in args.trials}
    for trial in args.trials:
        for r in range(args.rounds):
            for s in SETTINGS:
                runs[trial][s].append(run(TRIALS[trial], s, args.kernel_cache, calls))
                x = runs[trial][s][-1]
                print(f"{trial} {s:18s} round {r}: CPU {x['cpu_s']:.1f} s, test planning {x['test_plan_cpu_s']:.1f} s "
                      f"(first step {x['first_test_step_cpu_s']:.1f} s)", flush=True)
    whole: dict[str, list[float]] = {s: [] for s in SETTINGS}
    for r in range(args.rounds if args.process else 0):
        for s in SETTINGS:
            x = bench_trials.run([*TRIALS["oracle-50"], f"planner.first_human_warm={s}"], args.workdir / s,
                                 args.kernel_cache, bench_trials.trial_env())
            whole[s].append(x["cpu_s"])
            print(f"oracle-50 {s:18s} round {r}, whole process: CPU {x['cpu_s']:.1f} s, {x['stdout'][-90:]}", flush=True)
    flags = f"--rounds {args.rounds}{' --process' * args.process}"
    lines = [f"python benchmarks/bench_first_warm.py {flags}  torch {torch.__version__} threads=1  "
             f"{machine.describe()}  loadavg start {load0:.2f} end {os.getloadavg()[0]:.2f}",
             "CPU = time.process_time of run_trial (fit + test episodes; no imports or MLflow), fresh data/model "
             "cache per run, warm kernels; median over rounds. Paired: the first round's episodes, by index.", ""]
    lines += [f"The first {args.profile_steps} plan steps at B = {args.profile_batch} of the planner benchmark's starts "
              "(benchmarks/bench_planner.py: default planner, compiled, the default human's true model):", *steps, ""]
    for trial in args.trials:
        a, b = (runs[trial][s] for s in SETTINGS)
        med = {s: {k: statistics.median(x[k] for x in runs[trial][s])
                   for k in ("cpu_s", "test_plan_cpu_s", "first_test_step_cpu_s")} for s in SETTINGS}
        ra, rb = np.array(a[0]["reward"]), np.array(b[0]["reward"])
        fa, fb = np.array(a[0]["merged_front"], bool), np.array(b[0]["merged_front"], bool)
        d = rb - ra
        lines.append(f"{trial} ({' '.join(TRIALS[trial])}):")
        for s in SETTINGS:
            m, x = med[s], runs[trial][s][0]["summary"]
            lines.append(f"  {s:18s} CPU {m['cpu_s']:7.1f} s  test planning {m['test_plan_cpu_s']:6.1f} s  first test "
                         f"step {m['first_test_step_cpu_s']:5.1f} s  test_reward {x['test_reward']:.3f}  merge_front "
                         f"{x['merge_front_rate']:.2f}  collisions {int(x['collisions'])}  runs "
                         f"{[round(r['cpu_s'], 1) for r in runs[trial][s]]}")
        ratio = med["response"]["cpu_s"] / med["constant_velocity"]["cpu_s"]
        lines.append(f"  response / constant_velocity CPU: {ratio:.3f}; "
                     f"paired reward diff (response - cv) over {len(d)} episodes: mean {d.mean():+.4f}, "
                     f"max |diff| {np.abs(d).max():.4f}, episodes differing by > 1e-6: {int((np.abs(d) > 1e-6).sum())}; "
                     f"merge-in-front outcome changed in {int((fa != fb).sum())}")
        lines.append("")
    if args.process:
        lines.append("oracle-50 as whole processes (python -m hri_bench learner=oracle n_test_episodes=50 "
                     "planner.first_human_warm=..., warm kernels), CPU-s per round and median (target <= 30):")
        lines += [f"  {s:18s} {[round(c, 1) for c in whole[s]]}  median {statistics.median(whole[s]):.1f}"
                  for s in SETTINGS]
    runs["whole_process_oracle_50"] = whole  # type: ignore[assignment]
    text = "\n".join(lines)
    print("\n" + text)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.with_suffix(".txt").write_text(text + "\n")
    args.out.with_suffix(".json").write_text(json.dumps(runs, indent=1))


if __name__ == "__main__":
    main()
