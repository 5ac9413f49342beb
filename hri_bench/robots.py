"""Robot policies run in episodes: a planner with a human model, a fixed behaviour, or a learned policy."""

from __future__ import annotations

from abc import ABC, abstractmethod

import torch

from hri_bench.planning.human_model import HumanModel
from hri_bench.planning.nested import NestedPlanner
from hri_bench.world.dynamics import Dynamics, shift
from hri_bench.world.scenario import Situation


class Robot(ABC):
    """Produces the robot's T-step plan each step; the human sees the whole plan, the first step runs."""

    @abstractmethod
    def reset(self, batch: int) -> None:
        """Forget warm starts before a new batch of episodes."""

    @abstractmethod
    def act(self, sit: Situation) -> torch.Tensor:
        """Plans (B, T, 2) for the current situations."""


class PlanningRobot(Robot):
    """Receding-horizon nested planning against a human model (oracle, ToM, black box, baselines)."""

    def __init__(self, planner: NestedPlanner, model: HumanModel) -> None:
        self.planner, self.model = planner, model
        self.warm_R: torch.Tensor | None = None
        self.warm_H: torch.Tensor | None = None
        self.last_prediction: torch.Tensor | None = None
        self.evaluations = 0
        self.plans = 0
        self.unconverged = 0

    def reset(self, batch: int) -> None:
        self.warm_R = self.warm_H = self.last_prediction = None

    def act(self, sit: Situation) -> torch.Tensor:
        res = self.planner.plan(sit, self.model, self.warm_R, self.warm_H)
        self.warm_R, self.warm_H, self.last_prediction = shift(res.u_R), res.warm_H, res.u_H
        self.evaluations += res.evaluations
        self.plans += int(res.converged.numel())
        self.unconverged += int((~res.converged).sum())
        return res.u_R


class ConstantVelocityRobot(Robot):
    """Keeps its speed and heading (the off-policy data's robot, and the robot parked in isolation data)."""

    def __init__(self, dynamics: Dynamics, horizon: int) -> None:
        self.dynamics, self.horizon = dynamics, horizon

    def reset(self, batch: int) -> None:
        pass

    def act(self, sit: Situation) -> torch.Tensor:
        return self.dynamics.constant_velocity_controls(sit.x_R, self.horizon)


class ReplayRobot(Robot):
    """Drives a fixed control sequence (steps, 2); its plan at step t is the next T controls (last repeated).
    Scripted manoeuvres: the human-modification figure (analysis/mods.py) and the humans' tests."""

    def __init__(self, controls: torch.Tensor, horizon: int = 5) -> None:
        self.controls, self.horizon, self.t = controls, horizon, 0

    def reset(self, batch: int) -> None:
        self.t = 0

    def act(self, sit: Situation) -> torch.Tensor:
        idx = torch.arange(self.t, self.t + self.horizon).clamp(max=len(self.controls) - 1)
        self.t += 1
        return self.controls[idx].expand(sit.batch, -1, -1).clone()
