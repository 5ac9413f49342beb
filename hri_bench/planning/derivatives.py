"""Autograd derivatives of one car's T-step reward, as kernels (compiled or eager, planning/kernels.py).

Every optimiser of the planner asks the same few questions of a car's reward R(u; x, others, trucks, theta),
u the car's flat plan (b, 2T):

- ``value``      R, for line searches;
- ``vgh``        R, dR/du and d2R/du2, for Newton's best response and the robot's preconditioner;
- ``grads``      R and its gradients in u and in the other car's plan u_o, with the other car's positions
                 rolled out from (x_o, u_o): the robot's objective through a predicted human plan;
- ``mixed_vjp``  d/du_o of (dR/du . z), with the other car rolled out from (x_o, u_o): the J^T z of the
                 implicit-function-theorem gradient of a best response (planning/best_response.py).

theta is always an explicit input (weights vector (F,)), so one compiled kernel serves every weight vector
(ToM's learned weights, the robot's). What else the reward bakes in (its features' shapes, a modified
human's extra terms) is in the kernel's signature.
"""

from __future__ import annotations

from functools import cached_property

import torch

from hri_bench.planning.hessians import hessian_rows, replicated_hessian, value_grad_hessian
from hri_bench.planning.kernels import Kernel, signature_of
from hri_bench.world.rewards import LinearReward

SMALL_BATCH = 16  # rows; below it the compiled replicate-rows Hessian is faster than n backward passes


class RewardKernels:
    """The derivative kernels of one LinearReward over `horizon` steps (module doc); each built on first use."""

    def __init__(self, reward: LinearReward, horizon: int) -> None:
        self.reward, self.horizon = reward, horizon
        self.signature = f"T={horizon} " + signature_of(reward, exclude=("theta",))

    # ------------------------------------------------------------------ the functions
    def _r(self, u: torch.Tensor, x: torch.Tensor, others: torch.Tensor, trucks: torch.Tensor,
           theta: torch.Tensor) -> torch.Tensor:
        return self.reward(x, u.view(-1, self.horizon, 2), others, trucks, theta)

    def _others(self, x_o: torch.Tensor, u_o: torch.Tensor) -> torch.Tensor:
        """Positions (b, T, 1, 2) of the other car under its plan u_o (b, T_o >= T, 2)."""
        return self.reward.dynamics.rollout(x_o, u_o[:, :self.horizon])[..., None, :2]

    def _vgh_eager(self, u, x, others, trucks, theta, how=value_grad_hessian):
        def f(uu: torch.Tensor, idx: torch.Tensor) -> torch.Tensor:
            return self._r(uu, x[idx], others[idx], trucks[idx], theta)

        return how(f, u, torch.arange(u.shape[0]))

    def _vgh_replicate(self, u, x, others, trucks, theta):
        return self._vgh_eager(u, x, others, trucks, theta, how=replicated_hessian)

    def _vgh_rows(self, u, x, others, trucks, theta):
        u = u.detach().requires_grad_(True)
        with torch.enable_grad():
            val = self._r(u, x, others, trucks, theta)
            g, h = hessian_rows(val, u)
        return val.detach(), g.detach(), h.detach()

    def _grads_fn(self, u, x, x_o, u_o, trucks, theta):
        u = u.detach().requires_grad_(True)
        u_o = u_o.detach().requires_grad_(True)
        with torch.enable_grad():
            val = self._r(u, x, self._others(x_o, u_o), trucks, theta)
            g, g_o = torch.autograd.grad(val.sum(), (u, u_o))
        return val.detach(), g, g_o

    def _mixed_fn(self, u, x, x_o, u_o, trucks, theta, z):
        u = u.detach().requires_grad_(True)
        u_o = u_o.detach().requires_grad_(True)
        with torch.enable_grad():
            val = self._r(u, x, self._others(x_o, u_o), trucks, theta)
            (g,) = torch.autograd.grad(val.sum(), u, create_graph=True)
            (jtz,) = torch.autograd.grad((g * z).sum(), u_o)
        return jtz

    # ------------------------------------------------------------------ the kernels
    @cached_property
    def others(self) -> Kernel:
        """(x_o (b, 4), u_o (b, T_o, 2)) -> the other car's positions (b, T, 1, 2) at steps 1..T."""
        return Kernel("rollout_positions", self._others, self.signature)

    @cached_property
    def value(self) -> Kernel:
        """(u (b, 2T), x (b, 4), others (b, T, K, 2), trucks (b, T, M, 2), theta (F,)) -> R (b,)."""
        return Kernel("reward_value", self._r, self.signature, static=(4,))

    def vgh(self, u: torch.Tensor, x: torch.Tensor, others: torch.Tensor, trucks: torch.Tensor,
            theta: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        """Same inputs as `value` -> (R (b,), dR/du (b, 2T), d2R/du2 (b, 2T, 2T)).

        Compiled, small batches replicate the rows (eager `value_grad_hessian`'s scheme, which has the
        least overhead) and larger ones take 2T backward passes over one forward pass (the least work).
        """
        kernel = self._vgh_replicated if u.shape[0] < SMALL_BATCH else self._vgh_by_rows
        return kernel(u, x, others, trucks, theta)

    @cached_property
    def _vgh_replicated(self) -> Kernel:
        return Kernel("reward_vgh_rep", self._vgh_replicate, self.signature, static=(4,), eager=self._vgh_eager)

    @cached_property
    def _vgh_by_rows(self) -> Kernel:
        return Kernel("reward_vgh", self._vgh_rows, self.signature, static=(4,), eager=self._vgh_eager)

    @cached_property
    def grads(self) -> Kernel:
        """(u (b, 2T), x, x_o (b, 4), u_o (b, T_o, 2), trucks, theta) -> (R, dR/du (b, 2T), dR/du_o (b, T_o, 2))."""
        return Kernel("reward_grads", self._grads_fn, self.signature, static=(5,))

    @cached_property
    def mixed_vjp(self) -> Kernel:
        """(u, x, x_o, u_o, trucks, theta, z (b, 2T)) -> d/du_o (dR/du . z) (b, T_o, 2)."""
        return Kernel("reward_mixed_vjp", self._mixed_fn, self.signature, static=(5,))
