"""The planner's view of the human: anything that predicts the human's plan from the robot's plan.

A human model maps (histories, current states, robot plan) to a predicted human plan, differentiably in
the robot plan. The planner never knows which learner made it: ToM predicts by solving the best response
under (learned) weights, a black-box model by a network forward pass, the no-influence baseline by
assuming the human keeps its velocity.

**The warm-start rule** (shared with the simulated humans, so the oracle is exact): a human plans each
step by Newton from its previous plan shifted by one step (`planning.nested.shift`; constant velocity at
an episode's start). A planning call hands its models that same warm start, the shift of the previous
*prediction*, and every solve of the call starts from it: the model is then one function of the robot's
plan, the one the simulated human computes, rather than one that depends on the order of the optimiser's
evaluations. Where the previous prediction was exact, the model predicts exactly what the human does.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable
from dataclasses import dataclass

import torch

from hri_bench.planning.best_response import BestResponse
from hri_bench.world.dynamics import Dynamics, shift
from hri_bench.world.scenario import Situation


@dataclass
class PlanContext:
    """One planning call: the situations (full batch) and the warm starts of the human's plan (B, T, 2).

    Models read rows `idx` of `warm_H` and never write it (the warm-start rule of the module doc).
    """

    situation: Situation
    warm_H: torch.Tensor


@dataclass
class Response:
    """A prediction u_H (b, T, 2) and its pullback: dL/du_H (b, T, 2) -> dL/du_R (b, T_R, 2) (None: u_H does
    not depend on u_R)."""

    u_H: torch.Tensor
    pullback: Callable[[torch.Tensor], torch.Tensor] | None = None


class HumanModel(ABC):
    """Predicts the human's T-step plan for rows `idx` of a planning context."""

    horizon: int

    @abstractmethod
    def predict(self, ctx: PlanContext, idx: torch.Tensor, u_R: torch.Tensor) -> torch.Tensor:
        """Predicted human plans (b, T, 2), differentiable in u_R (b, T, 2) where the model allows."""

    def predict_and_warm(self, ctx: PlanContext, idx: torch.Tensor, u_R: torch.Tensor) -> tuple[torch.Tensor, ...]:
        """A planning call's final prediction under the chosen plans and the warm start (b, T, 2) of the
        human's plan at the next call: by default the prediction shifted (the human's plan is the prediction)."""
        u_H = self.predict(ctx, idx, u_R)
        return u_H, shift(u_H)

    def respond(self, ctx: PlanContext, idx: torch.Tensor, u_R: torch.Tensor) -> Response:
        """The prediction and its pullback, which is all the planner asks of a model (one call per evaluation).

        By default through autograd of `predict`; models with their own derivative kernels override it.
        """
        u = u_R.detach().requires_grad_(True)
        with torch.enable_grad():
            u_H = self.predict(ctx, idx, u)
        if not u_H.requires_grad:
            return Response(u_H.detach())

        def pullback(grad_u_H: torch.Tensor) -> torch.Tensor:
            (g,) = torch.autograd.grad(u_H, u, grad_u_H, allow_unused=True)
            return torch.zeros_like(u) if g is None else g

        return Response(u_H.detach(), pullback)


class BestResponseModel(HumanModel):
    """Theory of mind: the human best-responds to the robot's whole plan under reward weights theta."""

    def __init__(self, best_response: BestResponse, theta: torch.Tensor | None = None) -> None:
        self.best_response, self.theta, self.horizon = best_response, theta, best_response.horizon

    def predict(self, ctx: PlanContext, idx: torch.Tensor, u_R: torch.Tensor) -> torch.Tensor:
        return self.best_response(ctx.situation.index(idx), u_R, ctx.warm_H[idx], self.theta)

    def respond(self, ctx: PlanContext, idx: torch.Tensor, u_R: torch.Tensor) -> Response:
        # A robot plan under which the modelled human's solve diverges is predicted as NaN, so the planner's line
        # search rejects that trial plan instead of the whole batch failing (a rare extreme trial step: one
        # test episode in 1522 of a single-start ToM, docs/RESULTS.md, Powered follow-ups).
        br, sit, u_R = self.best_response, ctx.situation.index(idx), u_R.detach()
        u_H, hess = br.solve(sit, u_R, ctx.warm_H[idx], self.theta, on_nonfinite="drop")
        return Response(u_H, lambda g: br.pullback(sit, u_R, u_H, hess, g, self.theta))


class ConstantVelocityModel(HumanModel):
    """No influence: the human keeps its current speed and heading whatever the robot plans."""

    def __init__(self, dynamics: Dynamics, horizon: int) -> None:
        self.dynamics, self.horizon = dynamics, horizon

    def predict(self, ctx: PlanContext, idx: torch.Tensor, u_R: torch.Tensor) -> torch.Tensor:
        return self.dynamics.constant_velocity_controls(ctx.situation.x_H[idx], self.horizon)
