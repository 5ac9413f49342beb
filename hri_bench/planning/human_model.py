"""The planner's view of the human: anything that predicts the human's plan from the robot's plan.

A human model maps (histories, current states, robot plan) to a predicted human plan, differentiably in
the robot plan. The planner never knows which learner made it: ToM predicts by solving the best response
under (learned) weights, a black-box model by a network forward pass, the no-influence baseline by
assuming the human keeps its velocity.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass

import torch

from hri_bench.planning.best_response import BestResponse
from hri_bench.world.dynamics import Dynamics
from hri_bench.world.scenario import Situation


@dataclass
class PlanContext:
    """One planning call: the situations (full batch) and the warm starts of the human's plan (B, T, 2).

    Models read and update rows `idx` of `warm_H`, so each outer iteration starts the inner solve from
    the previous answer.
    """

    situation: Situation
    warm_H: torch.Tensor


class HumanModel(ABC):
    """Predicts the human's T-step plan for rows `idx` of a planning context."""

    horizon: int

    @abstractmethod
    def predict(self, ctx: PlanContext, idx: torch.Tensor, u_R: torch.Tensor) -> torch.Tensor:
        """Predicted human plans (b, T, 2), differentiable in u_R (b, T, 2) where the model allows."""


class BestResponseModel(HumanModel):
    """Theory of mind: the human best-responds to the robot's whole plan under reward weights theta."""

    def __init__(self, best_response: BestResponse, theta: torch.Tensor | None = None) -> None:
        self.best_response, self.theta, self.horizon = best_response, theta, best_response.horizon

    def predict(self, ctx: PlanContext, idx: torch.Tensor, u_R: torch.Tensor) -> torch.Tensor:
        u_H = self.best_response(ctx.situation.index(idx), u_R, ctx.warm_H[idx], self.theta)
        ctx.warm_H[idx] = u_H.detach()
        return u_H


class ConstantVelocityModel(HumanModel):
    """No influence: the human keeps its current speed and heading whatever the robot plans."""

    def __init__(self, dynamics: Dynamics, horizon: int) -> None:
        self.dynamics, self.horizon = dynamics, horizon

    def predict(self, ctx: PlanContext, idx: torch.Tensor, u_R: torch.Tensor) -> torch.Tensor:
        return self.dynamics.constant_velocity_controls(ctx.situation.x_H[idx], self.horizon)
