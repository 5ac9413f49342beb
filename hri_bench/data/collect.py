"""Collectors of each data distribution of the paper; every one returns exactly `n_steps` executed steps.

- ``isolation``:  the human drives alone (the robot far behind at constant velocity, no trucks): pre-training data.
- ``off_policy``: the robot keeps a constant velocity near the human, from varied relative positions and lanes.
- ``on_policy``:  the robot plans with the learner's current human model against the true human.
- ``idealized``:  the robot plans with the true human's own model (the oracle), from training starts.
- ``unmodified``: the robot plans with the *unmodified* (default) human's model against the trial's human.

Episodes of one collection run in lock step (one planner call per time step for all of them); the last
episode is cut so the dataset holds exactly the budget. Only executed controls are stored, never plans.
"""

from __future__ import annotations

import hashlib
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import torch

from hri_bench.data.dataset import Dataset
from hri_bench.humans.base import HumanSimulator
from hri_bench.planning.human_model import HumanModel
from hri_bench.planning.nested import NestedPlanner
from hri_bench.robots import ConstantVelocityRobot, PlanningRobot, Robot
from hri_bench.rollout import Episodes, run_episodes
from hri_bench.world.dynamics import DTYPE
from hri_bench.world.scenario import Scenario, Situation


def generator(seed: int, *tags: object) -> torch.Generator:
    """A torch generator seeded from the trial seed and tags (collector, iteration): independent streams."""
    digest = hashlib.sha256(repr((int(seed), *tags)).encode()).digest()
    return torch.Generator().manual_seed(int.from_bytes(digest[:8], "little") >> 1)


def episodes_to_dataset(ep: Episodes, kind: str) -> Dataset:
    """Flatten lock-step episodes (B, steps) into rows, episode-major."""
    B, steps = ep.u_R.shape[:2]
    return Dataset(
        x_R=ep.robot[:, :-1].reshape(B * steps, 4), x_H=ep.human[:, :-1].reshape(B * steps, 4),
        trucks=ep.trucks[:, :-1].reshape(B * steps, *ep.trucks.shape[2:]),
        u_R=ep.u_R.reshape(B * steps, 2), u_H=ep.u_H.reshape(B * steps, 2),
        episode=np.repeat(np.arange(B), steps), t=np.tile(np.arange(steps), B), kind=kind,
    )


def collect_episodes(scenario: Scenario, human: HumanSimulator, robot: Robot, starts: Callable[[int], Situation],
                     n_steps: int, episode_steps: int, kind: str, progress: bool = False) -> Dataset:
    """Run ceil(n_steps / episode_steps) episodes from `starts(n)` in lock step and keep the first n_steps rows."""
    if n_steps < 0 or episode_steps < 1:
        raise ValueError(f"collect {kind}: need n_steps >= 0 and episode_steps >= 1, got {n_steps}, {episode_steps}")
    if n_steps == 0:
        return Dataset.empty(len(scenario.truck_lanes), kind)
    n_eps = math.ceil(n_steps / episode_steps)
    ep = run_episodes(scenario, robot, human, starts(n_eps), steps=min(episode_steps, n_steps), progress=progress)
    return episodes_to_dataset(ep, kind).take(n_steps)


def _uniform(lo_hi: Sequence[float], n: int, g: torch.Generator) -> torch.Tensor:
    lo, hi = map(float, lo_hi)
    if not (math.isfinite(lo) and math.isfinite(hi) and lo <= hi):
        raise ValueError(f"data: range [{lo}, {hi}] must be finite with low <= high")
    return lo + (hi - lo) * torch.rand(n, generator=g, dtype=DTYPE)


def _choice(options: Sequence[int], n: int, g: torch.Generator, n_lanes: int) -> torch.Tensor:
    bad = [i for i in options if not 0 <= int(i) < n_lanes]
    if not options or bad:
        raise ValueError(f"data: lane indices {list(options)} must be non-empty and within 0..{n_lanes - 1}")
    return torch.tensor([int(i) for i in options])[torch.randint(len(options), (n,), generator=g)]


def isolation_starts(scenario: Scenario, cfg: Mapping, n: int, g: torch.Generator) -> Situation:
    """The human alone: any lane, off-centre and slightly turned; the robot far behind at constant velocity; no trucks."""
    centres = torch.tensor(scenario.road.centres, dtype=DTYPE)
    lanes = _choice(cfg["human_lanes"], n, g, len(centres))
    off = float(cfg["lateral_offset"])
    heading = math.pi / 2 + _uniform((-cfg["heading_offset"], cfg["heading_offset"]), n, g)
    x_H = torch.stack([centres[lanes] + _uniform((-off, off), n, g), torch.zeros(n, dtype=DTYPE),
                       _uniform(cfg["human_speed"], n, g), heading], -1)
    x_R = torch.stack([torch.zeros(n, dtype=DTYPE) + centres[scenario.robot_lane],
                       torch.full((n,), -float(cfg["robot_behind"]), dtype=DTYPE),
                       _uniform(cfg["human_speed"], n, g), torch.full((n,), math.pi / 2, dtype=DTYPE)], -1)
    return Situation(x_R, x_H, torch.zeros(n, 0, 3, dtype=DTYPE))


def off_policy_starts(scenario: Scenario, cfg: Mapping, n: int, g: torch.Generator) -> Situation:
    """Robot in any configured lane at a relative position near the human; trucks as in the scenario."""
    centres = torch.tensor(scenario.road.centres, dtype=DTYPE)
    base = scenario.sample_starts(n, g)
    lanes_R = _choice(cfg["robot_lanes"], n, g, len(centres))
    lanes_H = _choice(cfg["human_lanes"], n, g, len(centres))
    rel = _uniform(cfg["relative_y"], n, g)  # robot y minus human y
    clear = float(cfg["min_gap_same_lane"])
    same = lanes_R == lanes_H
    rel = torch.where(same & (rel.abs() < clear), torch.where(rel < 0, -clear, clear) + rel, rel)
    x_R = base.x_R.clone()
    x_R[:, 0], x_R[:, 2] = centres[lanes_R], _uniform(cfg["robot_speed"], n, g)
    x_H = base.x_H.clone()
    x_H[:, 0], x_H[:, 1], x_H[:, 2] = centres[lanes_H], -rel, _uniform(cfg["human_speed"], n, g)
    return Situation(x_R, x_H, base.trucks)


@dataclass
class Collector:
    """Everything a collection needs: the world, the true human, the planner and the `data` config."""

    scenario: Scenario
    human: HumanSimulator
    planner: NestedPlanner
    cfg: Mapping  # the `data` config group
    seed: int
    progress: bool = False

    @property
    def episode_steps(self) -> int:
        return int(self.cfg["episode_steps"])

    def _run(self, kind: str, robot: Robot, starts: Callable[[int], Situation], n: int) -> Dataset:
        return collect_episodes(self.scenario, self.human, robot, starts, n, self.episode_steps, kind, self.progress)

    def _cv(self) -> Robot:
        return ConstantVelocityRobot(self.scenario.dynamics, self.planner.cfg.horizon)

    def isolation(self, n: int, tag: object = 0) -> Dataset:
        g = generator(self.seed, "isolation", tag)
        return self._run("isolation", self._cv(), lambda k: isolation_starts(self.scenario, self.cfg["isolation"], k, g), n)

    def off_policy(self, n: int, tag: object = 0) -> Dataset:
        g = generator(self.seed, "off_policy", tag)
        cfg = self.cfg["off_policy"]
        return self._run("off_policy", self._cv(), lambda k: off_policy_starts(self.scenario, cfg, k, g), n)

    def planning(self, kind: str, model: HumanModel, n: int, tag: object = 0) -> Dataset:
        """The robot plans with `model` from training starts (on_policy, idealized, unmodified)."""
        g = generator(self.seed, kind, tag)
        robot = PlanningRobot(self.planner, model)
        return self._run(kind, robot, lambda k: self.scenario.sample_starts(k, g), n)

    def on_policy(self, model: HumanModel, n: int, tag: object = 0) -> Dataset:
        return self.planning("on_policy", model, n, tag)

    def idealized(self, n: int, tag: object = 0) -> Dataset:
        model = self.human.true_model()
        if model is None:
            raise ValueError(f"human {type(self.human).__name__} has no true model: no idealized data")
        return self.planning("idealized", model, n, tag)

    def unmodified(self, model: HumanModel, n: int, tag: object = 0) -> Dataset:
        """`model` is the unmodified (default) human's model; the trial's human answers."""
        return self.planning("unmodified", model, n, tag)


COLLECTORS = ("isolation", "off_policy", "on_policy", "idealized", "unmodified")
