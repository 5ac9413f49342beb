"""Does a test episode's result depend on how many episodes are planned beside it in one batch? The oracle on
the first n test episodes alone and as the first n of 2n (compiled kernels, one thread); prints the largest
reward difference. A follow-up sweep with more test episodes (sweeps/sweep/*_episodes.yaml) relies on it.

    python benchmarks/episode_batch.py --kernel-cache .hri_cache/kernels [--episodes 6]
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse  # noqa: E402
import sys  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402
import torch  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))
import bench_inner as bi  # noqa: E402
import bench_planner as bp  # noqa: E402

from hri_bench.planning import kernels  # noqa: E402
from hri_bench.planning.nested import NestedPlanner  # noqa: E402


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--kernel-cache", default=None, help="compiled-kernel cache (default: a fresh temporary one)")
    p.add_argument("--episodes", type=int, default=6)
    args = p.parse_args(argv)
    torch.set_num_threads(1)
    kernels.configure(True, args.kernel_cache)
    scen, human, cfg = bp.load_world()
    planner = NestedPlanner(scen, cfg)
    n = args.episodes
    alone, _ = bi.episodes_under(scen, human, planner, human.true_model(), n)
    within, _ = bi.episodes_under(scen, human, planner, human.true_model(), 2 * n)
    diff = np.abs(np.asarray(within["reward"][:n]) - np.asarray(alone["reward"]))
    print(f"oracle, first {n} test episodes alone vs as the first {n} of {2 * n}: max |reward difference| "
          f"{diff.max():.3e}; rewards alone {np.round(alone['reward'], 6).tolist()}")


if __name__ == "__main__":
    main()
