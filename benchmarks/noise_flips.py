"""How fragile is an episode's outcome? Test episodes rerun from starts perturbed by 1e-9.

For each learner (oracle, tom and one black box by default), the 50 test episodes run twice: from the fixed
test starts, and from the same starts with every car's state moved by +-1e-9 (independent random signs, a
fixed seed). An episode *flips* when its outcome class changes: collision, merged in front, merged behind,
alongside, stayed in the middle lane (in that order of precedence). The flip fraction says how much of a
learner's merge-in-front rate rests on rounding: a verdict must rest on enough episodes and seeds that flips
of this size average out (issue "a study that can measure", item 6).

    python benchmarks/noise_flips.py [--learners oracle tom mb_i] [--n-samples 200] [--episodes 50]

Writes benchmarks/results/noise.json and noise.txt. Trains what it needs through the trial's own cache
(cache_dir, default .hri_cache), compiled planner (planner.compile=true).
"""

from __future__ import annotations

import argparse
import json
import os
import time
from pathlib import Path

import numpy as np
import torch
from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf

from hri_bench.evaluation import outcome_measures
from hri_bench.rollout import run_episodes
from hri_bench.trial import build_setup
from hri_bench.world.dynamics import DTYPE
from hri_bench.world.scenario import Situation

ROOT = Path(__file__).resolve().parents[1]
CLASSES = ("collision", "merged_front", "merged_behind", "alongside", "stayed")


def outcome_class(m: dict[str, np.ndarray]) -> np.ndarray:
    """Each episode's outcome, the first of CLASSES that holds (an index into CLASSES)."""
    flags = np.stack([m[c].astype(bool) for c in CLASSES], axis=1)
    return np.argmax(flags, axis=1)


def perturbed(sit: Situation, eps: float, seed: int) -> Situation:
    """The starts with each state component of both cars moved by +-eps (random signs under `seed`)."""
    g = torch.Generator().manual_seed(seed)

    def move(x: torch.Tensor) -> torch.Tensor:
        signs = torch.randint(0, 2, x.shape, generator=g).to(DTYPE) * 2 - 1
        return x + eps * signs

    return Situation(move(sit.x_R), move(sit.x_H), sit.trucks)


def config(overrides: list[str]) -> dict:
    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        return OmegaConf.to_container(compose("config", overrides=overrides), resolve=True)


def flips(learner: str, n_samples: int, episodes: int, eps: float, seed: int, cache: str) -> dict:
    n = 0 if learner == "oracle" else n_samples
    cfg = config([f"learner={learner}", f"n_samples={n}", f"n_test_episodes={episodes}", f"cache_dir={cache}",
                  "planner.compile=true"])
    setup = build_setup(cfg)
    torch.manual_seed(setup.seed)
    np.random.seed(setup.seed)
    t0 = time.process_time()
    robot = setup.learner.fit()
    start = setup.scenario.test_starts(episodes)
    runs = [outcome_measures(setup.scenario, run_episodes(setup.scenario, robot, setup.human, s))
            for s in (start, perturbed(start, eps, seed))]
    a, b = (outcome_class(m) for m in runs)
    flipped = np.flatnonzero(a != b)
    d = np.abs(runs[0]["reward"] - runs[1]["reward"])
    return {"learner": learner, "n_samples": n, "episodes": episodes, "eps": eps, "cpu_s": time.process_time() - t0,
            "flip_fraction": float(len(flipped) / episodes), "flipped": flipped.tolist(),
            "flips": [f"{CLASSES[a[i]]} -> {CLASSES[b[i]]}" for i in flipped],
            "reward_abs_diff_mean": float(d.mean()), "reward_abs_diff_max": float(d.max()),
            "episodes_reward_diff_over_1e-6": int((d > 1e-6).sum()),
            "test_reward": [float(runs[0]["reward"].mean()), float(runs[1]["reward"].mean())],
            "merge_front_rate": [float(runs[0]["merged_front"].mean()), float(runs[1]["merged_front"].mean())]}


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--learners", nargs="+", default=["oracle", "tom", "mb_i"])
    ap.add_argument("--n-samples", type=int, default=200, help="data budget of the learners that train")
    ap.add_argument("--episodes", type=int, default=50)
    ap.add_argument("--eps", type=float, default=1e-9)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--cache-dir", default=str(ROOT / ".hri_cache"))
    ap.add_argument("--out", type=Path, default=ROOT / "benchmarks/results/noise")
    args = ap.parse_args(argv)
    torch.set_num_threads(1)
    os.environ.setdefault("HYDRA_FULL_ERROR", "1")
    rows = []
    for learner in args.learners:
        r = flips(learner, args.n_samples, args.episodes, args.eps, args.seed, args.cache_dir)
        rows.append(r)
        print(f"{learner:8s} n={r['n_samples']:5d}: {len(r['flipped'])}/{r['episodes']} episodes flip "
              f"({100 * r['flip_fraction']:.0f}%), mean |reward diff| {r['reward_abs_diff_mean']:.2e}, "
              f"max {r['reward_abs_diff_max']:.2e}; {r['flips']}", flush=True)
    lines = [f"Outcome flips under a {args.eps:g} perturbation of the test starts ({args.episodes} test episodes, "
             "compiled planner, seed 0 of each learner)",
             f"{'learner':<9}{'n':>6}{'flipped':>9}{'fraction':>10}{'|dreward| mean':>16}{'max':>10}"
             f"{'test_reward (orig / perturbed)':>33}  flips"]
    for r in rows:
        lines.append(f"{r['learner']:<9}{r['n_samples']:>6}{len(r['flipped']):>9}{r['flip_fraction']:>10.2f}"
                     f"{r['reward_abs_diff_mean']:>16.2e}{r['reward_abs_diff_max']:>10.2e}"
                     f"{r['test_reward'][0]:>18.3f} / {r['test_reward'][1]:.3f}  {', '.join(r['flips']) or '-'}")
    text = "\n".join(lines)
    print(text)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.with_suffix(".txt").write_text(text + "\n")
    args.out.with_suffix(".json").write_text(json.dumps(rows, indent=1))


if __name__ == "__main__":
    main()
