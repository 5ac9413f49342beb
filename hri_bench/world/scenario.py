"""The merge scenario: vehicles, the robot's reward, trucks, and the initial-state distributions.

The robot starts in the middle lane ahead of the human (left or middle lane, `gap` behind); two trucks
drive ahead of the robot in the middle and right lanes. The robot does best by merging left in front of
the human, which only pays if the human makes room (influence). Test episodes are a fixed, harder part of
the training distribution (`TestDesign`: concentrated on the close gaps where the merge is decided), the
same for every trial of every learner.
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
class TestDesign:
    """The fixed test episodes: points of a scrambled Halton sequence (seed `seed`) mapped onto the test ranges.

    Why this design (conf/scenario/merge.yaml `test`): with only the gap varied, evenly spaced, every planner
    (the constant-velocity baseline included) merged in front above a gap of ~0.11, so most episodes carried no
    signal about the robot's model and the few that did all looked alike. Here the gap, both speeds and the
    human's lane vary, and `close_fraction` of the episodes have gaps below `close_gap`, where the merge is
    decided by whether the human makes room. A low-discrepancy sequence spreads any n episodes evenly over the
    ranges, and the first n of a larger set are the set of n, so trials with fewer episodes meet a prefix of the
    same episodes (paired comparisons stay paired).
    """

    human_lanes: tuple[int, ...]
    lane_weights: tuple[float, ...]
    gap: tuple[float, float]
    close_gap: float
    close_fraction: float
    human_speed: tuple[float, float]
    robot_speed: tuple[float, float]
    min_gap_same_lane: float
    seed: int

    def __post_init__(self) -> None:
        StartDistribution(self.human_lanes, self.gap, self.human_speed, self.robot_speed)  # checks the ranges
        if len(self.lane_weights) != len(self.human_lanes) or any(
                not (math.isfinite(w) and w >= 0) for w in self.lane_weights) or not sum(self.lane_weights) > 0:
            raise ValueError(f"scenario.test.lane_weights must be {len(self.human_lanes)} numbers >= 0 (one per "
                             f"human lane) with a positive sum, got {list(self.lane_weights)}")
        if not self.gap[0] <= self.close_gap <= self.gap[1]:
            raise ValueError(f"scenario.test.close_gap must lie in test.gap {list(self.gap)}, got {self.close_gap}")
        if not 0.0 <= self.close_fraction <= 1.0:
            raise ValueError(f"scenario.test.close_fraction must be in [0, 1], got {self.close_fraction}")

    def points(self, n: int) -> torch.Tensor:
        """The first n points (n, 4) of the design's sequence in [0, 1)^4: gap, human speed, robot speed, lane."""
        from scipy.stats import qmc

        return torch.as_tensor(qmc.Halton(d=4, scramble=True, seed=self.seed).random(n), dtype=DTYPE)

    def gaps(self, u: torch.Tensor) -> torch.Tensor:
        """Gaps from uniforms u: `close_fraction` of the mass uniform on [gap_lo, close_gap], the rest above."""
        (lo, hi), c, f = self.gap, self.close_gap, self.close_fraction
        low = lo + (c - lo) * u / max(f, 1e-12)
        high = c + (hi - c) * (u - f) / max(1.0 - f, 1e-12)
        return torch.where(u < f, low, high)

    def lanes(self, u: torch.Tensor) -> torch.Tensor:
        """Lane indices from uniforms u by the cumulative lane weights."""
        w = torch.tensor(self.lane_weights, dtype=DTYPE)
        edges = torch.cumsum(w / w.sum(), 0)[:-1]
        return torch.tensor(self.human_lanes)[torch.bucketize(u, edges, right=True)]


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
    test: TestDesign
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
            lanes = tuple(_lane(i, road, "train human_lanes") for i in c["human_lanes"])
            return StartDistribution(lanes, tuple(map(float, c["gap"])), tuple(map(float, c["human_speed"])),
                                     tuple(map(float, c["robot_speed"])), float(c.get("min_gap_same_lane", 0.0)))

        def design(c: Mapping) -> TestDesign:
            lanes = tuple(_lane(i, road, "test human_lanes") for i in c["human_lanes"])
            return TestDesign(lanes, tuple(float(w) for w in c["lane_weights"]), tuple(map(float, c["gap"])),
                              float(c["close_gap"]), float(c["close_fraction"]), tuple(map(float, c["human_speed"])),
                              tuple(map(float, c["robot_speed"])), float(c.get("min_gap_same_lane", 0.0)),
                              int(c["seed"]))

        robot = LinearReward(robot_w, params, road, dyn, who="scenario.robot_weights")
        t = cfg["trucks"]
        return Scenario(
            name=str(cfg["name"]), dynamics=dyn, road=road, robot_reward=robot, human_params=params,
            episode_steps=steps, robot_lane=_lane(cfg["robot_lane"], road, "robot_lane"),
            truck_lanes=tuple(_lane(i, road, "trucks.lanes") for i in t["lanes"]), truck_ahead=float(t["ahead"]),
            truck_speed=float(t["speed"]), train=starts(cfg["train"]), test=design(cfg["test"]),
            car_length=float(cfg["car"]["length"]),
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
        return Situation(x_R, x_H, self.trucks(n))

    def test_starts(self, n: int) -> Situation:
        """The first n of the fixed test episodes (`TestDesign`): the same for every trial, a prefix for fewer."""
        d = self.test
        u = self.test.points(n)
        lanes = d.lanes(u[:, 3])
        gap = d.gaps(u[:, 0])
        same = lanes == self.robot_lane  # a human in the robot's lane starts at least min_gap_same_lane behind
        lo = max(d.gap[0], min(d.min_gap_same_lane, d.gap[1]))
        gap = torch.where(same, lo + (d.gap[1] - lo) * (gap - d.gap[0]) / max(d.gap[1] - d.gap[0], 1e-12), gap)
        centres = torch.tensor(self.road.centres, dtype=DTYPE)

        def within(lo_hi: tuple[float, float], v: torch.Tensor) -> torch.Tensor:
            return lo_hi[0] + (lo_hi[1] - lo_hi[0]) * v

        heading = torch.full((n,), math.pi / 2, dtype=DTYPE)
        zeros = torch.zeros(n, dtype=DTYPE)
        x_R = torch.stack([zeros + centres[self.robot_lane], zeros, within(d.robot_speed, u[:, 2]), heading], -1)
        x_H = torch.stack([centres[lanes], -gap, within(d.human_speed, u[:, 1]), heading], -1)
        return Situation(x_R, x_H, self.trucks(n))

    def starts_at(self, gaps: Sequence[float], human_speed: float, robot_speed: float, human_lane: int = 0) -> Situation:
        """Hand-made starts: the human `gap` behind the robot in lane `human_lane`, both heading up the road at
        the given speeds, the trucks as in every episode (behaviour tests, the mods figure)."""
        n, c = len(gaps), self.road.centres
        gap = torch.as_tensor(list(gaps), dtype=DTYPE)
        x_R = torch.tensor([[c[self.robot_lane], 0.0, robot_speed, math.pi / 2]], dtype=DTYPE).expand(n, -1).clone()
        x_H = torch.stack([torch.full((n,), c[_lane(human_lane, self.road, "human_lane")], dtype=DTYPE), -gap,
                           torch.full((n,), float(human_speed), dtype=DTYPE),
                           torch.full((n,), math.pi / 2, dtype=DTYPE)], -1)
        return Situation(x_R, x_H, self.trucks(n))

    def trucks(self, n: int) -> torch.Tensor:
        """The trucks at an episode's start (n, M, 3): centred in their lanes, `truck_ahead` up the road."""
        if not self.truck_lanes:
            return torch.zeros(n, 0, 3, dtype=DTYPE)
        c = self.road.centres
        row = torch.tensor([[c[i], self.truck_ahead, self.truck_speed] for i in self.truck_lanes], dtype=DTYPE)
        return row.expand(n, -1, -1).clone()
