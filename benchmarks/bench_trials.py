"""Whole trials as a user runs them: CPU and wall time of `python -m hri_bench ...`, cold and warm compile cache.

Each trial runs as its own process (`python -m hri_bench <overrides>`, one torch thread, a private MLflow
store and cache directory under --workdir), so the CPU time is everything the command costs: imports, the
compile or the load of the planner's kernels, data collection and training, the test episodes, MLflow
logging and the trajectory plot. CPU time is the user + system time of the finished child processes
(the trial and the C++ compiler it starts); wall time too.

Trials (issue "planner speed" targets):
- `learner=oracle n_test_episodes=50`: <= 30 CPU-s with a warm kernel cache; the cold run (empty cache)
  is reported too; and the same trial with `planner.compile=false` (eager), for the speed-up;
- `learner=mb_i n_samples=2000 n_test_episodes=4`: <= 180 s (warm kernel cache: an untimed `n_samples=50` run
  compiles the network's kernels first; empty data/model cache).

Writes benchmarks/results/trials.json and trials.txt.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import re
import resource
import shutil
import subprocess
import sys
import time
from pathlib import Path

import machine  # benchmarks/machine.py

ROOT = Path(__file__).resolve().parents[1]
TRIALS = {  # name -> (overrides, target CPU-s or None), run in this order (the oracle's cold run compiles first)
    "oracle-50": (["learner=oracle", "n_test_episodes=50"], 30.0),
    "mb_i-2000": (["learner=mb_i", "n_samples=2000", "n_test_episodes=4"], 180.0),
    # no target: the paper-scale study's commonest black-box trial, mostly planning through the network
    "mb_off-2000": (["learner=mb_off", "n_samples=2000", "n_test_episodes=50"], None),
}
# An untimed small run before a warm trial compiles the kernels the oracle's runs did not need (the network's).
PRIME = {"mb_i-2000": ["learner=mb_i", "n_samples=50", "n_test_episodes=1"],
         "mb_off-2000": ["learner=mb_off", "n_samples=50", "n_test_episodes=1"]}
LINE = re.compile(r"test_reward (?P<reward>-?[\d.]+) merge_front (?P<front>[\d.]+) collisions (?P<coll>\d+)")


def trial_env() -> dict[str, str]:
    """The environment every timed trial runs in: one BLAS/OpenMP thread, no telemetry, compiled planner."""
    return {**os.environ, "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1",
            "MLFLOW_DISABLE_TELEMETRY": "true", "HRI_BENCH_COMPILE": "true"}


def run(overrides: list[str], workdir: Path, kernels: Path, env: dict[str, str], root: Path = ROOT) -> dict:
    """One trial in a subprocess, with the code of checkout `root`: its CPU (user + sys of it and its children),
    wall time and printed result."""
    cache = workdir / "cache"
    shutil.rmtree(cache, ignore_errors=True)  # data and models are rebuilt every run; kernels are not
    cache.mkdir(parents=True)
    kernel_dir = cache / "kernels"
    if kernels.exists():
        kernel_dir.symlink_to(kernels.resolve(), target_is_directory=True)
    cmd = [sys.executable, "-m", "hri_bench", *overrides, f"cache_dir={cache}",
           f"tracking.uri=sqlite:///{workdir / 'mlflow.db'}", "torch_threads=1"]
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, cwd=root, env=env, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if proc.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed ({proc.returncode}):\n{proc.stderr[-3000:]}")
    m = LINE.search(proc.stdout)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return {"overrides": overrides, "cpu_s": cpu, "wall_s": wall, "stdout": proc.stdout.strip().splitlines()[-1],
            "test_reward": float(m["reward"]) if m else None, "merge_front_rate": float(m["front"]) if m else None,
            "collisions": int(m["coll"]) if m else None}


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--workdir", type=Path, default=Path("/tmp/hri_bench_trials"))
    ap.add_argument("--trials", nargs="+", choices=list(TRIALS), default=list(TRIALS))
    ap.add_argument("--no-cold", action="store_true", help="keep the kernel cache of an earlier run (no cold run)")
    ap.add_argument("--no-eager", action="store_true", help="skip the eager (planner.compile=false) oracle run")
    ap.add_argument("--out", type=Path, default=ROOT / "benchmarks/results/trials")
    args = ap.parse_args(argv)

    args.workdir.mkdir(parents=True, exist_ok=True)
    kernels = args.workdir / "kernels"
    env = trial_env()
    load0 = os.getloadavg()
    rows = []
    for name in args.trials:
        overrides, target = TRIALS[name]
        if name == "oracle-50" and not args.no_cold:
            shutil.rmtree(kernels, ignore_errors=True)
        kernels.mkdir(exist_ok=True)
        runs = []
        if name == "oracle-50" and not args.no_cold:
            runs.append(("cold", run(overrides, args.workdir, kernels, env)))
        if name in PRIME:
            run(PRIME[name], args.workdir, kernels, env)  # untimed: compiles what this trial alone uses
        runs.append(("warm", run(overrides, args.workdir, kernels, env)))
        if name == "oracle-50" and not args.no_eager:
            runs.append(("eager", run([*overrides, "planner.compile=false"], args.workdir, kernels, env)))
        for cache, r in runs:
            r.update(trial=name, cache=cache, target_cpu_s=target if cache == "warm" else None)
            rows.append(r)
            print(f"{name:10s} {cache:5s}: CPU {r['cpu_s']:7.1f} s  wall {r['wall_s']:7.1f} s  "
                  f"test_reward {r['test_reward']}  front {r['merge_front_rate']}  collisions {r['collisions']}",
                  flush=True)
    load1 = os.getloadavg()
    lines = [f"python {platform.python_version()}  {machine.describe()}  loadavg start {load0[0]:.2f} end {load1[0]:.2f}",
             f"{'trial':<11}{'kernels':<8}{'CPU s':>9}{'wall s':>9}{'target':>8}{'met':>5}{'test_reward':>13}"
             f"{'front':>7}{'coll':>6}  overrides"]
    for r in rows:
        t = r["target_cpu_s"]
        met = "-" if t is None else ("yes" if r["cpu_s"] <= t else "no")
        lines.append(f"{r['trial']:<11}{r['cache']:<8}{r['cpu_s']:>9.1f}{r['wall_s']:>9.1f}"
                     f"{'-' if t is None else f'{t:.0f}':>8}{met:>5}{r['test_reward']:>13.3f}"
                     f"{r['merge_front_rate']:>7.2f}{r['collisions']:>6}  {' '.join(r['overrides'])}")
    lines.append("CPU = user + system time of the trial process and its children (the C++ compiler on a cold cache);"
                 " 'cold': empty kernel cache, 'warm': kernels compiled by an earlier run, 'eager': planner.compile=false."
                 " Data and model caches start empty in every run.")
    text = "\n".join(lines)
    print(text)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.with_suffix(".txt").write_text(text + "\n")
    args.out.with_suffix(".json").write_text(json.dumps(
        {"cpu_model": machine.cpu_model(), "loadavg": [load0, load1], "trials": rows}, indent=1))


if __name__ == "__main__":
    main()
