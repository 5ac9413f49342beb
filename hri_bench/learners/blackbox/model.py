"""The planner's human model backed by the black-box network: a forward pass, differentiable in the robot plan.

The planner asks for the prediction and its pullback (`respond`): two kernels (planning/kernels.py) of the
network with its weights as inputs, so one compiled library serves every trained network of a shape: the
forward pass, and the vector-Jacobian product dL/du_H -> dL/du_R (the forward recomputed, then one
backward pass). The encoding of a situation without the plan (states, executed history) is computed once
per planning call.
"""

from __future__ import annotations

import torch
from torch.nn import functional

from hri_bench.learners.blackbox.network import Predictor
from hri_bench.planning.human_model import HumanModel, PlanContext, Response
from hri_bench.planning.kernels import Kernel

BATCHED = 3  # kernel arguments with a batch dimension: context features, robot plan, cotangent (vjp only)


class NetworkHumanModel(HumanModel):
    """u_H = f(H_R, H_H, x_R, x_H, u_R): the robot plans through it by autograd, like through any other model."""

    def __init__(self, predictor: Predictor) -> None:
        self.predictor = predictor.frozen()
        self.horizon = predictor.encoding.horizon
        p = self.predictor
        layers = [m for m in p.net if isinstance(m, torch.nn.Linear)]
        self.params = [p.x_norm.mean, p.x_norm.std, p.y_norm.mean, p.y_norm.std,
                       *[t.detach() for layer in layers for t in (layer.weight, layer.bias)]]
        enc = p.encoding
        self.context_size = enc.size - 2 * enc.horizon
        sig = f"mlp history={enc.history} horizon={enc.horizon} hidden={p.hidden}"
        self.forward = Kernel("mlp_forward", self._forward, sig, static=range(2, 2 + len(self.params)))
        self.vjp = Kernel("mlp_vjp", self._vjp, sig, static=range(BATCHED, BATCHED + len(self.params)))
        self._context: tuple[PlanContext, torch.Tensor] | None = None

    # ------------------------------------------------------------------ the functions (traced by the kernels)
    def _net(self, features: torch.Tensor, u_R: torch.Tensor, params: tuple[torch.Tensor, ...]) -> torch.Tensor:
        """The predictor's function (Predictor.raw) of raw inputs [features | u_R], weights as arguments."""
        x_mean, x_std, y_mean, y_std, *weights = params
        z = (torch.cat([features, u_R.reshape(u_R.shape[0], -1)], dim=-1) - x_mean) / x_std
        for i in range(0, len(weights), 2):
            z = functional.linear(z, weights[i], weights[i + 1])
            if i + 2 < len(weights):
                z = torch.relu(z)
        return (z * y_std + y_mean).view(-1, self.horizon, 2)

    def _forward(self, features: torch.Tensor, u_R: torch.Tensor, *params: torch.Tensor) -> torch.Tensor:
        return self._net(features, u_R, params)

    def _vjp(self, features: torch.Tensor, u_R: torch.Tensor, grad_u_H: torch.Tensor, *params: torch.Tensor):
        u_R = u_R.detach().requires_grad_(True)
        with torch.enable_grad():
            (g,) = torch.autograd.grad((self._net(features, u_R, params) * grad_u_H).sum(), u_R)
        return g

    # ------------------------------------------------------------------ the model
    def features(self, ctx: PlanContext) -> torch.Tensor:
        """Raw inputs without the plan (B, D0) for every row of a planning context (computed once per context)."""
        if self._context is None or self._context[0] is not ctx:
            sit, enc = ctx.situation, self.predictor.encoding
            plan = torch.zeros(sit.batch, enc.horizon, 2, dtype=sit.x_R.dtype)
            self._context = (ctx, enc.from_situation(sit, plan)[:, :self.context_size])
        return self._context[1]

    def predict(self, ctx: PlanContext, idx: torch.Tensor, u_R: torch.Tensor) -> torch.Tensor:
        return self.predictor(ctx.situation.index(idx), u_R)

    def respond(self, ctx: PlanContext, idx: torch.Tensor, u_R: torch.Tensor) -> Response:
        features, u_R = self.features(ctx)[idx], u_R.detach()
        u_H = self.forward(features, u_R, *self.params)
        return Response(u_H, lambda g: self.vjp(features, u_R, g, *self.params))
