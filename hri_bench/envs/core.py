"""One batched time step of the merge task for a policy: the shared core of the single and the vector env.

A step is a test episode's step, `rollout.step`: the robot's plan (the action, then constant velocity) is
shown to the ground-truth human, who best-responds (one solver call for the whole batch), both cars execute
their first control, and the reward is the robot's `scenario.robot_reward.per_step` of the executed step.
So the return of an episode without a catastrophe is the test reward `rollout.run_episodes` reports for
the same start and controls (tested).

Catastrophes end an episode early: a collision (robot with human, or robot with a truck) or a car off the
road, with the definitions of `evaluation.outcome_measures`, checked on the post-step states. The reward
of that step is replaced by the constant ``-catastrophe_penalty``: the true cost of a catastrophe is
unbounded (the wall feature grows exponentially beyond the road edge, and the drive is over), so it is
clipped to this value (paper: "we also clip some of the penalties for catastrophic events ... and
terminate the episode early to not poison the reward buffer"). A constant rather than the clipped step
reward, and a large one, so that a crash never pays: the robot's reward is negative wherever the truck is
near (measured on training starts: a robot following the truck at its speed scores about -850 over 50
steps, one driving into it about -160 before the crash), and with the crash step's own mild reward ending
the episode early would beat driving on. The default 1000 exceeds every clean return we measured. Returns
of clean drives already reach -850, so the penalty is of their order, not one that swamps the buffer.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
import torch

from hri_bench.envs.encoding import Encoding
from hri_bench.humans.base import HumanSimulator
from hri_bench.rollout import step
from hri_bench.validation import known_keys
from hri_bench.world.dynamics import shift
from hri_bench.world.scenario import Scenario, Situation


@dataclass(frozen=True)
class EnvConfig:
    """Values of the `env` section of conf/learner/ppo.yaml (see there); `horizon` is the planner's."""

    horizon: int = 5
    catastrophe_penalty: float = 1000.0
    position_scale: float = 0.13
    action_scale: tuple[float, float] = (1.0, 1.0)

    def __post_init__(self) -> None:
        if not (math.isfinite(self.catastrophe_penalty) and self.catastrophe_penalty >= 0):
            raise ValueError(f"env.catastrophe_penalty must be a finite number >= 0, got {self.catastrophe_penalty!r}")
        Encoding(0, self.horizon, self.position_scale, self.action_scale)  # checks the other values

    @staticmethod
    def from_config(cfg: Mapping[str, Any] | None, horizon: int) -> EnvConfig:
        """From the `env` mapping of the learner config; unknown keys are an error naming them."""
        cfg = dict(cfg or {})
        known_keys(cfg, {"catastrophe_penalty", "position_scale", "action_scale"}, "learner.env")
        if "action_scale" in cfg:
            scale = cfg["action_scale"]
            if not isinstance(scale, list | tuple) or not all(isinstance(v, int | float) for v in scale):
                raise ValueError(f"learner.env.action_scale must be a list of two numbers (a, omega), got {scale!r}")
            cfg["action_scale"] = tuple(float(v) for v in scale)
        for key in ("catastrophe_penalty", "position_scale"):
            if key in cfg:
                v = cfg[key]
                if not isinstance(v, int | float) or isinstance(v, bool):
                    raise ValueError(f"learner.env.{key} must be a number, got {v!r}")
                cfg[key] = float(v)
        return EnvConfig(horizon=int(horizon), **cfg)

    def encoding(self, scenario: Scenario) -> Encoding:
        return Encoding(len(scenario.truck_lanes), self.horizon, self.position_scale, self.action_scale)


def catastrophes(scenario: Scenario, sit: Situation) -> tuple[torch.Tensor, torch.Tensor]:
    """Per member (B,) bool: (collision, offroad) in `sit`, by `Scenario.contacts` (as the test episodes)."""
    car, truck, offroad = scenario.contacts(sit.x_R, sit.x_H, sit.trucks)
    return car | truck, offroad


def draw_start(scenario: Scenario, rng: np.random.Generator) -> Situation:
    """One training start (batch 1) from the scenario's training distribution, driven by a numpy generator.

    Each (sub-)env owns a gymnasium-style numpy generator; every reset draws a torch seed from it, so a
    sub-env of the vector env and a single env with the same seed meet the same starts.
    """
    g = torch.Generator().manual_seed(int(rng.integers(2**62)))
    return scenario.sample_starts(1, g)


def concat(parts: list[Situation]) -> Situation:
    """Situations (without history) stacked along the batch."""
    return Situation(*(torch.cat([getattr(p, k) for p in parts]) for k in ("x_R", "x_H", "trucks")))


def replace_rows(sit: Situation, rows: torch.Tensor, new: Situation) -> Situation:
    """`sit` with members `rows` replaced by the members of `new` (no history kept)."""
    out = []
    for k in ("x_R", "x_H", "trucks"):
        t = getattr(sit, k).clone()
        t[rows] = getattr(new, k)
        out.append(t)
    return Situation(*out)


@dataclass
class Transition:
    """The outcome of one batched step (tensors of shape (B,) unless noted)."""

    next: Situation
    warm_H: torch.Tensor  # (B, T_H, 2) the human's plan, shifted: its warm start for the next step
    reward: torch.Tensor  # the env's reward: the step reward, or -catastrophe_penalty where terminated
    step_reward: torch.Tensor  # the robot's reward of the executed step, as in the test episodes
    collision: torch.Tensor
    offroad: torch.Tensor

    @property
    def terminated(self) -> torch.Tensor:
        return self.collision | self.offroad


class MergeCore:
    """Batched transition function of the merge task for a robot policy, with one human solve per step."""

    def __init__(self, scenario: Scenario, human: HumanSimulator, config: EnvConfig) -> None:
        self.scenario, self.human, self.config = scenario, human, config
        self.encoding = config.encoding(scenario)

    def initial_warm(self, sit: Situation) -> torch.Tensor:
        """The human's first warm start, as in the test episodes (`HumanSimulator.initial_warm`)."""
        return self.human.initial_warm(sit, self.scenario.dynamics)

    def step(self, sit: Situation, warm_H: torch.Tensor, actions: np.ndarray | torch.Tensor) -> Transition:
        """Execute actions (B, 2) in [-1, 1] from situations `sit` (B members)."""
        dyn, sc = self.scenario.dynamics, self.scenario
        controls = self.encoding.controls(actions)
        if controls.shape[0] != sit.batch:
            raise ValueError(f"got {controls.shape[0]} actions for {sit.batch} environments")
        u_R = self.encoding.plan(dyn, sit.x_R, controls)
        done = step(sc, self.human, sit, u_R, warm_H, history=False)
        collision, offroad = catastrophes(sc, done.next)
        r = done.reward
        reward = torch.where(collision | offroad, torch.full_like(r, -self.config.catastrophe_penalty), r)
        return Transition(done.next, shift(done.u_H), reward, r, collision, offroad)
