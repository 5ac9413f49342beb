"""The merge scenario: vehicles, the robot's reward, trucks, and the initial-state distributions.

The robot starts in the middle lane ahead of the human (left or middle lane, `gap` behind); two trucks
drive ahead of the robot in the middle and right lanes. The robot does best by merging left in front of
the human, which only pays if the human makes room (influence). Test episodes are a fixed, harder subset
of the training distribution (human in the left lane at the close gaps), drawn from `test.seed` so every
trial of every learner meets the same episodes.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import torch

from hri_bench.world.dynamics import DTYPE, Dynamics
from hri_bench.world.features import FeatureParams
from hri_bench.world.rewards import LinearReward
from hri_bench.world.road import Road


def _bounded(weights: Mapping[str, float], control_bounds: bool, effort_weight: float) -> dict[str, float]:
    """Weights with the bounded-control feature swapped for quadratic effort where bounds are off."""
    w = dict(weights)
    if not control_bounds:
        w.pop("control", None)
        w["effort"] = effort_weight
    return w


def _lane(i: int, road: Road, where: str) -> int:
    """A lane index of the config, checked against the road (0 = left lane)."""
    if not 0 <= int(i) < len(road.centres):
        raise ValueError(f"scenario lane index {i} ({where}) is not a lane (0..{len(road.centres) - 1})")
    return int(i)


def _check_numbers(cfg: Mapping) -> None:
    """Scalars of the scenario config must be finite numbers (and sizes, dt positive)."""
    checks = {"dt": cfg["dt"], "friction": cfg["friction"], "trucks.ahead": cfg["trucks"]["ahead"],
              "trucks.speed": cfg["trucks"]["speed"], "trucks.length": cfg["trucks"]["length"],
              "trucks.width": cfg["trucks"]["width"], "car.length": cfg["car"]["length"],
              "car.width": cfg["car"]["width"]}
    if cfg.get("min_speed") is not None:
        checks["min_speed"] = cfg["min_speed"]
    for name, v in checks.items():
        if not isinstance(v, int | float) or isinstance(v, bool) or not math.isfinite(v):
            raise ValueError(f"scenario.{name} must be a finite number, got {v!r}")
    for name in ("dt", "trucks.length", "trucks.width", "car.length", "car.width"):
        if checks[name] <= 0:
            raise ValueError(f"scenario.{name} must be > 0, got {checks[name]}")


@dataclass(frozen=True)
class Situation:
    """Batched current state of the world: robot (B, 4), human (B, 4), trucks (B, M, 3) as (x, y, v).

    `history` (B, t, 4) holds the controls both cars executed so far this episode, oldest first, as
    (a_R, omega_R, a_H, omega_H); None before anything ran. Black-box human models read it.
    """

    x_R: torch.Tensor
    x_H: torch.Tensor
    trucks: torch.Tensor
    history: torch.Tensor | None = None

    @property
    def batch(self) -> int:
        return self.x_R.shape[0]

    def truck_positions(self, horizon: int, dt: float) -> torch.Tensor:
        """Truck positions (B, T, M, 2) at steps 1..T (trucks keep their lane and speed)."""
        k = torch.arange(1, horizon + 1, dtype=DTYPE)[None, :, None]
        x = self.trucks[:, None, :, 0].expand(-1, horizon, -1)
        y = self.trucks[:, None, :, 1] + k * dt * self.trucks[:, None, :, 2]
        return torch.stack([x, y], dim=-1)

    def index(self, idx: torch.Tensor | slice) -> Situation:
        h = None if self.history is None else self.history[idx]
        return Situation(self.x_R[idx], self.x_H[idx], self.trucks[idx], h)

    def repeat(self, k: int) -> Situation:
        """Each member repeated k times in a row (member-major), for multi-start planning."""
        h = None if self.history is None else self.history.repeat_interleave(k, dim=0)
        return Situation(*(t.repeat_interleave(k, dim=0) for t in (self.x_R, self.x_H, self.trucks)), h)

    def past(self, length: int) -> torch.Tensor:
        """The last `length` executed control pairs (B, length, 4), zero-padded before the episode began."""
        out = torch.zeros(self.batch, length, 4, dtype=self.x_R.dtype)
        if self.history is not None and length > 0:
            h = self.history[:, -length:]
            if h.shape[1]:
                out[:, length - h.shape[1]:] = h
        return out

    def advance(self, x_R: torch.Tensor, x_H: torch.Tensor, dt: float,
                executed: torch.Tensor | None = None) -> Situation:
        """The next situation: new car states, trucks moved on, `executed` (B, 4) appended to the history."""
        trucks = self.trucks.clone()
        trucks[..., 1] += dt * trucks[..., 2]
        history = self.history
        if executed is not None:
            prev = history if history is not None else executed.new_zeros(self.batch, 0, 4)
            history = torch.cat([prev, executed[:, None]], dim=1)
        return Situation(x_R, x_H, trucks, history)


@dataclass(frozen=True)
class StartDistribution:
    """Uniform ranges of the human's start relative to the robot; lanes are lane indices (0 = left)."""

    human_lanes: tuple[int, ...]
    gap: tuple[float, float]
    human_speed: tuple[float, float]
    robot_speed: tuple[float, float]
    min_gap_same_lane: float = 0.0  # a human starting in the robot's lane starts at least this far behind

    def __post_init__(self) -> None:
        for name in ("gap", "human_speed", "robot_speed"):
            lo, hi = getattr(self, name)
            if not (math.isfinite(lo) and math.isfinite(hi)) or lo > hi:
                raise ValueError(f"start distribution {name}=[{lo}, {hi}] must be a finite range with low <= high")
        if not self.human_lanes:
            raise ValueError("start distribution human_lanes must name at least one lane")


@dataclass(frozen=True)
class Scenario:
    """Everything fixed about the task: dynamics, road, robot reward, trucks, starts, episode length."""

    name: str
    dynamics: Dynamics
    road: Road
    robot_reward: LinearReward
    human_params: FeatureParams
    episode_steps: int
    robot_lane: int
    truck_lanes: tuple[int, ...]
    truck_ahead: float
    truck_speed: float
    train: StartDistribution
    test: StartDistribution
    test_seed: int
    car_length: float
    car_width: float
    truck_length: float
    truck_width: float
    human_sees_trucks: bool = True
    control_bounds: bool = True
    effort_weight: float = 0.0

    def unbounded(self, weights: Mapping[str, float]) -> dict[str, float]:
        """Weights as this scenario uses them: without control bounds (``merge_unbounded``) the bounded-
        control feature is dropped and the quadratic effort cost ``effort_weight * (a^2 + w^2)`` (the
        original simulator's control term) keeps plans finite. Applied to the robot's and every human's
        reward alike."""
        return _bounded(weights, self.control_bounds, self.effort_weight)

    def contacts(self, x_R: Any, x_H: Any, trucks: Any) -> tuple[Any, Any, Any]:
        """Elementwise (car collision, truck collision, offroad) of states (..., 4) and trucks (..., K, >=2).

        The one definition of a catastrophe, for numpy arrays (test episodes) and torch tensors (the env)
        alike: the robot's box overlaps the human's or a truck's, or any part of either car is beyond a road edge.
        """
        car = (abs(x_R[..., 0] - x_H[..., 0]) < self.car_width) & (abs(x_R[..., 1] - x_H[..., 1]) < self.car_length)
        tw, tl = (self.car_width + self.truck_width) / 2, (self.car_length + self.truck_length) / 2
        truck = ((abs(x_R[..., None, 0] - trucks[..., 0]) < tw) & (abs(x_R[..., None, 1] - trucks[..., 1]) < tl)).any(-1)
        half, road = self.car_width / 2, self.road

        def off(x: Any) -> Any:  # any part of the car beyond a road edge
            return (x - half < road.left) | (x + half > road.right)

        return car, truck, off(x_R[..., 0]) | off(x_H[..., 0])

    # ------------------------------------------------------------------ construction
    @staticmethod
    def from_config(cfg: Mapping) -> Scenario:
        """Build from the `scenario` config group (see conf/scenario/merge.yaml for each key)."""
        _check_numbers(cfg)
        dyn = Dynamics(dt=float(cfg["dt"]), friction=float(cfg["friction"]),
                       min_speed=None if cfg.get("min_speed") is None else float(cfg["min_speed"]))
        if dyn.friction < 0:
            raise ValueError(f"scenario.friction must be >= 0, got {dyn.friction}")
        road = Road(lane_width=float(cfg["road"]["lane_width"]), centres=tuple(float(c) for c in cfg["road"]["centres"]))
        params = FeatureParams(**{k: float(v) for k, v in cfg["features"].items()})
        bounds = bool(cfg.get("control_bounds", True))
        effort = float(cfg.get("effort_weight", 0.0))
        robot_w = _bounded(cfg["robot_weights"], bounds, effort)
        steps = int(cfg["episode_steps"])
        if steps < 1:
            raise ValueError(f"scenario.episode_steps must be >= 1, got {steps}")

        def starts(c: Mapping) -> StartDistribution:
            lanes = tuple(_lane(i, road, "train/test human_lanes") for i in c["human_lanes"])
            return StartDistribution(lanes, tuple(map(float, c["gap"])), tuple(map(float, c["human_speed"])),
                                     tuple(map(float, c["robot_speed"])), float(c.get("min_gap_same_lane", 0.0)))

        robot = LinearReward(robot_w, params, road, dyn, who="scenario.robot_weights")
        t = cfg["trucks"]
        return Scenario(
            name=str(cfg["name"]), dynamics=dyn, road=road, robot_reward=robot, human_params=params,
            episode_steps=steps, robot_lane=_lane(cfg["robot_lane"], road, "robot_lane"),
            truck_lanes=tuple(_lane(i, road, "trucks.lanes") for i in t["lanes"]), truck_ahead=float(t["ahead"]),
            truck_speed=float(t["speed"]), train=starts(cfg["train"]), test=starts(cfg["test"]),
            test_seed=int(cfg["test"]["seed"]), car_length=float(cfg["car"]["length"]),
            car_width=float(cfg["car"]["width"]), truck_length=float(t["length"]), truck_width=float(t["width"]),
            human_sees_trucks=bool(cfg.get("human_sees_trucks", True)), control_bounds=bounds,
            effort_weight=effort,
        )

    # ------------------------------------------------------------------ initial states
    def sample_starts(self, n: int, generator: torch.Generator, dist: StartDistribution | None = None) -> Situation:
        """n initial situations from `dist` (default: the training distribution)."""
        dist = dist or self.train

        def uniform(lo_hi: Sequence[float]) -> torch.Tensor:
            lo, hi = lo_hi
            return lo + (hi - lo) * torch.rand(n, generator=generator, dtype=DTYPE)

        centres = torch.tensor(self.road.centres, dtype=DTYPE)
        lanes = torch.tensor(dist.human_lanes)[torch.randint(len(dist.human_lanes), (n,), generator=generator)]
        heading = torch.full((n,), math.pi / 2, dtype=DTYPE)
        zeros = torch.zeros(n, dtype=DTYPE)
        x_R = torch.stack([zeros + centres[self.robot_lane], zeros, uniform(dist.robot_speed), heading], -1)
        gap = uniform(dist.gap)
        same = lanes == self.robot_lane  # no start overlapping the robot: map the gap onto [max(lo, min_gap), hi]
        lo = max(dist.gap[0], min(dist.min_gap_same_lane, dist.gap[1]))
        gap = torch.where(same, lo + (dist.gap[1] - lo) * (gap - dist.gap[0]) / max(dist.gap[1] - dist.gap[0], 1e-12),
                          gap)
        x_H = torch.stack([centres[lanes], -gap, uniform(dist.human_speed), heading], -1)
        trucks = torch.stack([
            torch.stack([zeros + centres[i], zeros + self.truck_ahead, zeros + self.truck_speed], -1)
            for i in self.truck_lanes
        ], dim=1) if self.truck_lanes else torch.zeros(n, 0, 3, dtype=DTYPE)
        return Situation(x_R, x_H, trucks)

    def test_starts(self, n: int) -> Situation:
        """The fixed test episodes: speeds and lanes drawn under `test_seed`, gaps evenly spaced.

        Gaps are stratified (an increasing linspace over the test range, so episode i has the i-th
        smallest gap) so that outcome rates per gap are comparable between trials. The set depends on n.
        """
        g = torch.Generator().manual_seed(self.test_seed)
        sit = self.sample_starts(n, g, self.test)
        lo, hi = self.test.gap
        gaps = torch.linspace(lo, hi, n, dtype=DTYPE) if n > 1 else torch.tensor([(lo + hi) / 2], dtype=DTYPE)
        x_H = sit.x_H.clone()
        x_H[:, 1] = sit.x_R[:, 1] - gaps
        return Situation(sit.x_R, x_H, sit.trucks)
