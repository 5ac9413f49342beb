"""How a trial's test-episode time grows with its number of test episodes (CPU time, one thread).

The planner runs a trial's test episodes as one batch, so their time grows less than linearly with the episodes
(a plan step at B rows costs less per row up to a few hundred rows: benchmarks/results/planner.txt). The power
helper and analysis.cost price a follow-up with more test episodes from its pilot's trials; this measures the
curve they scale by (`analysis.power.fit_exponent`: a power law in E, fitted per planner).

Each point is one trial `python -m hri_bench +scale=paper <learner> n_test_episodes=E` in its own process
(benchmarks/bench_trials.py's `run`: fresh data and model cache, warm kernel cache). An untimed one-episode trial
of each learner first compiles what it lacks, and a point whose run compiled a kernel (a batch shape the cache
lacked) is run again. Blind: no result is printed or kept, since these are the study's own seeds. A point's
test-episode CPU is the trial's CPU less that of the same trial at one test episode (imports, kernels, data,
training). Writes benchmarks/results/episode_cost.json and .txt.

    python benchmarks/bench_episode_cost.py --kernels .hri_cache/kernels [--episodes 1 25 50 100 200 400 800]
    python benchmarks/bench_episode_cost.py --report    # the table again from the committed .json
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

import bench_trials  # benchmarks/bench_trials.py
import machine  # benchmarks/machine.py

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
from analysis import power  # noqa: E402

OUT = ROOT / "benchmarks/results/episode_cost"
# The planners of the study's trials: the true model (nested), ToM's reward model (nested), the network (mb_*).
LEARNERS = {"oracle": ["learner=oracle"], "tom": ["learner=tom", "n_samples=0"],
            "mb_off": ["learner=mb_off", "n_samples=0"]}


def overrides(name: str, episodes: int) -> list[str]:
    """The command line of a learner's trial at this many test episodes: the study's planner, blind."""
    return ["+scale=paper", *LEARNERS[name], f"n_test_episodes={episodes}", "blind=true"]


def measure(learners: list[str], episodes: list[int], workdir: Path, kernels: Path) -> dict[str, dict[int, float]]:
    """CPU-s of each learner's trial at each number of test episodes (one trial each)."""
    env = bench_trials.trial_env()
    cpu: dict[str, dict[int, float]] = {}
    for name in learners:
        cpu[name] = {}
        bench_trials.run(overrides(name, 1), workdir, kernels, env)  # untimed: compiles what the cache lacks
        for e in episodes:
            for _ in range(3):  # a run that compiled a kernel (a batch shape the cache lacked) is run again
                held = set(kernels.iterdir())
                r = bench_trials.run(overrides(name, e), workdir, kernels, env)
                compiled = set(kernels.iterdir()) - held
                print(f"{name:8s} E={e:5d}: CPU {r['cpu_s']:7.1f} s  wall {r['wall_s']:7.1f} s"
                      + (f"  (compiled {len(compiled)} kernel files: again)" if compiled else ""), flush=True)
                if not compiled:
                    break
            cpu[name][e] = r["cpu_s"]
    return cpu


def curve(cpu: dict[int, float]) -> dict[int, float]:
    """Test-episode CPU at each E > 1: the trial's CPU less that at one episode (its fixed part), at least 0."""
    return {e: max(c - cpu[1], 0.0) for e, c in sorted(cpu.items()) if e != 1}


def report(result: dict) -> str:
    """The table of a measurement (episode_cost.json): test CPU per point, and each planner's fitted exponent."""
    test = {name: {int(e): t for e, t in pts.items()} for name, pts in result["test_cpu_s"].items()}
    episodes = sorted({e for pts in test.values() for e in pts})
    lines = [f"cpu={result['cpu_model']!r}  loadavg start {result['loadavg'][0][0]:.2f} end {result['loadavg'][1][0]:.2f}",
             "test-episode CPU-s (trial CPU less the same trial at 1 episode); exponent: power.fit_exponent, the slope "
             "of log CPU on log E from E = 50 up, with which analysis.power and analysis.cost scale a trial's test "
             "episodes",
             f"{'planner':<9}{'at 1 ep':>9}" + "".join(f"{f'E={e}':>9}" for e in episodes) + f"{'exponent':>10}"]
    for name, pts in test.items():
        at_one = result["trial_cpu_s"][name]["1"]
        lines.append(f"{name:<9}{at_one:>9.1f}" + "".join(f"{pts[e]:>9.1f}" if e in pts else f"{'-':>9}" for e in episodes)
                     + f"{power.fit_exponent(pts):>10.2f}")
    lines.append("One trial per point, +scale=paper (the study's planner), blind, one torch thread, fresh data and "
                 "model cache, warm kernels; this VM's CPU time drifts by a few seconds a trial, so the fit, not a "
                 "single ratio, is the figure used.")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--kernels", type=Path, help="a compiled-kernel cache (e.g. .hri_cache/kernels); to measure")
    ap.add_argument("--learners", nargs="+", choices=list(LEARNERS), default=list(LEARNERS))
    ap.add_argument("--episodes", nargs="+", type=int, default=[1, 25, 50, 100, 200, 400, 800])
    ap.add_argument("--workdir", type=Path, default=Path("/tmp/hri_bench_episode_cost"))
    ap.add_argument("--out", type=Path, default=OUT)
    ap.add_argument("--report", action="store_true", help="only rewrite the .txt table from the .json measurement")
    args = ap.parse_args(argv)
    if not args.report:
        if args.kernels is None:
            ap.error("--kernels is needed to measure")
        episodes = sorted(set(args.episodes) | {1})
        args.workdir.mkdir(parents=True, exist_ok=True)
        load0 = os.getloadavg()
        cpu = measure(args.learners, episodes, args.workdir, args.kernels.resolve())
        load1 = os.getloadavg()
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.with_suffix(".json").write_text(json.dumps(
            {"cpu_model": machine.cpu_model(), "loadavg": [load0, load1], "trial_cpu_s": cpu,
             "test_cpu_s": {k: {str(e): t for e, t in curve(v).items()} for k, v in cpu.items()}}, indent=1))
    text = report(json.loads(args.out.with_suffix(".json").read_text()))
    print(text)
    args.out.with_suffix(".txt").write_text(text + "\n")


if __name__ == "__main__":
    main()
