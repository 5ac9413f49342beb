"""The planner's human model backed by the black-box network: a forward pass, differentiable in the robot plan."""

from __future__ import annotations

import torch

from hri_bench.blackbox.network import Predictor
from hri_bench.planning.human_model import HumanModel, PlanContext


class NetworkHumanModel(HumanModel):
    """u_H = f(H_R, H_H, x_R, x_H, u_R): the robot plans through it by autograd, like through any other model."""

    def __init__(self, predictor: Predictor) -> None:
        self.predictor = predictor.frozen()
        self.horizon = predictor.encoding.horizon

    def predict(self, ctx: PlanContext, idx: torch.Tensor, u_R: torch.Tensor) -> torch.Tensor:
        u_H = self.predictor(ctx.situation.index(idx), u_R)
        ctx.warm_H[idx] = u_H.detach()  # the planner's preconditioner reads the latest prediction from here
        return u_H
