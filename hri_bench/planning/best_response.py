"""The human's best response to a robot plan, u_H*(u_R) = argmax_{u_H} R_H(u_H, u_R), batched.

Solved by Newton's method (exact Hessians from autograd). Its derivative with respect to the robot's plan
comes from the implicit function theorem: at the optimum grad_H R_H = 0, so
``du_H*/du_R = -H^-1 d2R_H/du_H du_R`` and, for an outer loss L, ``dL/du_R = -J^T H^-1 dL/du_H``
(`pullback`). ``J^T z`` is one vector-Jacobian product, so J is never formed. Values, gradients, Hessians
and that product come from the reward's kernels (planning/derivatives.py: compiled or eager).
"""

from __future__ import annotations

import torch

from hri_bench.planning.derivatives import RewardKernels
from hri_bench.planning.newton import ascent_direction, newton_maximize
from hri_bench.world.rewards import LinearReward
from hri_bench.world.scenario import Situation


class BestResponse:
    """Batched best response of a car with reward `reward` to the other car's plan."""

    def __init__(self, reward: LinearReward, horizon: int, tol: float = 1e-8, max_iter: int = 50) -> None:
        if horizon < 1:
            raise ValueError(f"best-response horizon must be >= 1, got {horizon}")
        self.reward, self.horizon, self.tol, self.max_iter = reward, horizon, tol, max_iter
        self.kernels = RewardKernels(reward, horizon)
        self.last_converged: torch.Tensor | None = None

    def objective(self, sit: Situation, u_R: torch.Tensor, theta: torch.Tensor | None = None):
        """R_H(u_H) for fixed robot plans, as an (u_H flat (b, 2T), idx) -> (b,) function for Newton."""
        T = self.horizon
        dyn = self.reward.dynamics
        others = dyn.rollout(sit.x_R, u_R[:, :T])[..., None, :2]
        trucks = sit.truck_positions(T, dyn.dt)
        x_H = sit.x_H

        def f(u: torch.Tensor, idx: torch.Tensor) -> torch.Tensor:
            th = None if theta is None else (theta if theta.dim() == 1 else theta[idx])
            return self.reward(x_H[idx], u.view(-1, T, 2), others[idx], trucks[idx], th)

        return f

    def solve(self, sit: Situation, u_R: torch.Tensor, warm: torch.Tensor,
              theta: torch.Tensor | None = None, on_nonfinite: str = "raise") -> tuple[torch.Tensor, torch.Tensor]:
        """Best responses (b, T, 2) and their Hessians (b, 2T, 2T), Newton from the warm start (b, T, 2).

        theta: the human's weights (F,) (default: the reward's own), or per row (b, F) (eager only: IRL).
        on_nonfinite: a row whose solve turns non-finite raises ("raise") or comes back NaN ("drop", newton_maximize).
        """
        T = self.horizon
        u0 = warm[:, :T].reshape(-1, 2 * T)
        if theta is not None and theta.dim() > 1:
            res = newton_maximize(self.objective(sit, u_R.detach(), theta), u0, tol=self.tol, max_iter=self.max_iter,
                                  on_nonfinite=on_nonfinite)
        else:
            dyn, k = self.reward.dynamics, self.kernels
            x_H, th = sit.x_H, self.reward.theta if theta is None else theta
            others = k.others(sit.x_R, u_R.detach())
            trucks = sit.truck_positions(T, dyn.dt)

            def f(u: torch.Tensor, idx: torch.Tensor) -> torch.Tensor:
                return k.value(u, x_H[idx], others[idx], trucks[idx], th)

            def vgh(u: torch.Tensor, idx: torch.Tensor) -> tuple[torch.Tensor, ...]:
                return k.vgh(u, x_H[idx], others[idx], trucks[idx], th)

            res = newton_maximize(f, u0, tol=self.tol, max_iter=self.max_iter, vgh=vgh, on_nonfinite=on_nonfinite)
        self.last_converged = res.converged
        return res.u.view(-1, T, 2), res.hessian

    def pullback(self, sit: Situation, u_R: torch.Tensor, u_H: torch.Tensor, hess: torch.Tensor,
                 grad_u_H: torch.Tensor, theta: torch.Tensor | None = None) -> torch.Tensor:
        """dL/du_R = -J^T H^-1 dL/du_H at the best responses u_H (b, T, 2) with Hessians `hess`."""
        b, T = u_H.shape[0], self.horizon
        # z = H^-1 dL/du_H (H symmetric; regularised like Newton's step where not negative definite).
        z = -ascent_direction(grad_u_H.reshape(b, 2 * T), hess)
        th = self.reward.theta if theta is None else theta
        trucks = sit.truck_positions(T, self.reward.dynamics.dt)
        mixed = self.kernels.mixed_vjp if th.dim() == 1 else self.kernels.mixed_vjp.eager  # per-row weights: eager
        return -mixed(u_H.reshape(b, 2 * T), sit.x_H, sit.x_R, u_R.detach(), trucks, th, z)

    def __call__(self, sit: Situation, u_R: torch.Tensor, warm: torch.Tensor,
                 theta: torch.Tensor | None = None) -> torch.Tensor:
        """Best responses, differentiable in u_R by implicit differentiation."""
        if not u_R.requires_grad:
            return self.solve(sit, u_R, warm, theta)[0]
        return _ImplicitBestResponse.apply(u_R, self, sit, warm, theta)


class _ImplicitBestResponse(torch.autograd.Function):
    @staticmethod
    def forward(ctx, u_R, br: BestResponse, sit: Situation, warm, theta):  # type: ignore[override]
        u_H, hess = br.solve(sit, u_R.detach(), warm, theta)
        ctx.br, ctx.sit, ctx.theta = br, sit, theta
        ctx.save_for_backward(u_R.detach(), u_H, hess)
        return u_H

    @staticmethod
    def backward(ctx, grad_u_H):  # type: ignore[override]
        u_R, u_H, hess = ctx.saved_tensors
        return ctx.br.pullback(ctx.sit, u_R, u_H, hess, grad_u_H, ctx.theta), None, None, None, None
