"""Shared fixtures: the merge scenario, default human and planner configs, built from conf/ without Hydra."""

from __future__ import annotations

import os
from pathlib import Path

import pytest
import torch
from helpers import load_conf

from hri_bench.humans.default import DefaultHuman
from hri_bench.planning.nested import NestedPlanner, PlannerConfig
from hri_bench.world.scenario import Scenario

# The suite runs the planner eager (conf/planner/nested.yaml reads this; subprocesses inherit it): compiling
# its kernels from a clean cache takes minutes. tests/test_compiled_*.py test the compiled path itself (marked
# `compiled`, in `make test-compiled`): the kernels against the eager ones, and the kernel cache.
os.environ["HRI_BENCH_COMPILE"] = "false"
# Sweeps in tests resume from their own stores only, never from the study's committed export (results/).
os.environ["HRI_BENCH_RESULTS"] = str(Path(__file__).resolve().parent / "no-export")


@pytest.fixture(scope="session", autouse=True)
def _single_thread():
    """One intra-op thread: reproducible timings and results on a small machine."""
    previous = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(previous)


@pytest.fixture(scope="session")
def scenario_cfg() -> dict:
    return load_conf("scenario", "merge")


@pytest.fixture(scope="session")
def human_cfg() -> dict:
    return load_conf("human", "default")


@pytest.fixture(scope="session")
def planner_cfg() -> dict:
    """The `planner` group as keyword arguments of PlannerConfig (starts as a tuple)."""
    cfg = load_conf("planner", "nested")
    cfg["starts"] = tuple(cfg["starts"])
    return cfg


@pytest.fixture(scope="session")
def scenario(scenario_cfg) -> Scenario:
    return Scenario.from_config(scenario_cfg)


@pytest.fixture(scope="session")
def human(scenario, human_cfg) -> DefaultHuman:
    return DefaultHuman(scenario, human_cfg)


@pytest.fixture(scope="session")
def make_planner(scenario, planner_cfg):
    """Factory: a NestedPlanner on the merge scenario with the config file's values, overridden by kwargs."""

    def make(**overrides) -> NestedPlanner:
        return NestedPlanner(scenario, PlannerConfig(**{**planner_cfg, **overrides}))

    return make


@pytest.fixture(scope="session")
def kernel_cache(tmp_path_factory) -> Path:
    """One compiled-kernel cache for the whole test run, shared by xdist workers (a file lock makes one of
    them compile each kernel; planning/kernels.py)."""
    return tmp_path_factory.getbasetemp().parent / "kernels"


@pytest.fixture(scope="session")
def kernel_inputs(scenario):
    """Factory: (situations, robot plans, human plans) at B random training starts, plans near constant velocity."""
    from hri_bench.world.dynamics import DTYPE

    def make(B: int, seed: int, T: int = 5):
        g = torch.Generator().manual_seed(seed)
        sit = scenario.sample_starts(B, g)
        dyn = scenario.dynamics
        u_R = dyn.constant_velocity_controls(sit.x_R, T) + 0.3 * torch.randn(B, T, 2, generator=g, dtype=DTYPE)
        u_H = dyn.constant_velocity_controls(sit.x_H, T) + 0.3 * torch.randn(B, T, 2, generator=g, dtype=DTYPE)
        return sit, u_R, u_H

    return make
