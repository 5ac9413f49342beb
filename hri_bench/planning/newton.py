"""Batched Newton ascent with exact Hessians from one batched autograd call.

The Hessians of all b members come from a single backward pass: differentiate the batch *sum* of the
objective once with create_graph (rows are independent, so the gradient of the sum is every member's own
gradient), then take the Hessian rows in one more pass. ``torch.func`` costs ~75 ms per call on this CPU
whatever the batch; this costs ~6 ms per call at small batches (autograd overhead) and ~35 us per member
at thousands of members. Converged members leave the working set.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import torch

from hri_bench.planning.errors import PlannerDivergedError

Objective = Callable[[torch.Tensor, torch.Tensor], torch.Tensor]  # (u (b, n), idx (b,)) -> values (b,)


REPLICATE_BELOW = 128  # rows; measured crossover of the two Hessian strategies on this CPU


def value_grad_hessian(f: Objective, u: torch.Tensor, idx: torch.Tensor) -> tuple[torch.Tensor, ...]:
    """Values (b,), gradients (b, n) and Hessians (b, n, n) of f at u, one autograd graph for the batch.

    Small batches replicate the rows n times and take one double backward (the k-th replica's gradient
    component k gives Hessian row k): ~30% less overhead than ``is_grads_batched``'s vmap, which wins
    from ~128 rows on. Both give the same Hessian to the last bit.
    """
    b, n = u.shape
    if b < REPLICATE_BELOW:
        ur = u.detach().repeat(n, 1).requires_grad_(True)  # replica k = rows k*b .. (k+1)*b - 1
        with torch.enable_grad():
            val = f(ur, idx.repeat(n))
            (g,) = torch.autograd.grad(val.sum(), ur, create_graph=True)
            pick = torch.eye(n, dtype=u.dtype).repeat_interleave(b, dim=0)
            (h,) = torch.autograd.grad((g * pick).sum(), ur)
        return val[:b].detach(), g[:b].detach(), h.view(n, b, n).transpose(0, 1).contiguous()
    u = u.detach().requires_grad_(True)
    with torch.enable_grad():
        val = f(u, idx)
        (g,) = torch.autograd.grad(val.sum(), u, create_graph=True)
        eye = torch.eye(n, dtype=u.dtype).unsqueeze(1).expand(n, b, n)
        (h,) = torch.autograd.grad(g, u, grad_outputs=eye, is_grads_batched=True)
    return val.detach(), g.detach(), h.transpose(0, 1).detach()


def ascent_direction(g: torch.Tensor, h: torch.Tensor, min_curvature: float = 1e-6) -> torch.Tensor:
    """Newton direction d = (-H)^-1 g, with -H made positive definite where it is not.

    Cholesky first (the usual case near a maximum); members where it fails get their eigenvalues
    reflected and floored (|lambda| >= min_curvature), which keeps d an ascent direction.
    """
    a = -h
    chol, info = torch.linalg.cholesky_ex(a)
    d = torch.cholesky_solve(g.unsqueeze(-1), chol).squeeze(-1)
    bad = info != 0
    if bad.any():
        lam, vec = torch.linalg.eigh(a[bad])
        lam = lam.abs().clamp(min=min_curvature)
        d[bad] = (vec @ ((vec.transpose(-1, -2) @ g[bad].unsqueeze(-1)) / lam.unsqueeze(-1))).squeeze(-1)
    return d


def positive_definite(h: torch.Tensor, min_curvature: float = 1e-6) -> torch.Tensor:
    """h (b, n, n) with eigenvalues reflected and floored at min_curvature: a PD curvature model."""
    lam, vec = torch.linalg.eigh(h)
    lam = lam.abs().clamp(min=min_curvature)
    return (vec * lam.unsqueeze(-2)) @ vec.transpose(-1, -2)


@dataclass
class NewtonResult:
    u: torch.Tensor  # (B, n) maximisers
    hessian: torch.Tensor  # (B, n, n) at u
    grad_norm: torch.Tensor  # (B,) max-abs gradient at u
    converged: torch.Tensor  # (B,) bool
    iterations: int


def newton_maximize(
    f: Objective,
    u0: torch.Tensor,
    tol: float = 1e-8,
    max_iter: int = 50,
    max_backtracks: int = 30,
    armijo: float = 1e-4,
) -> NewtonResult:
    """Maximise f independently for each of the B rows of u0, stopping each row at max|grad| < tol."""
    B, n = u0.shape
    u = u0.detach().clone()
    hess = torch.zeros(B, n, n, dtype=u.dtype)
    gnorm = torch.full((B,), float("inf"), dtype=u.dtype)
    converged = torch.zeros(B, dtype=torch.bool)
    active = torch.arange(B)
    it = 0
    for it in range(1, max_iter + 1):  # noqa: B007 - `it` is reported
        val, g, h = value_grad_hessian(f, u[active], active)
        if not (torch.isfinite(val).all() and torch.isfinite(g).all()):
            raise PlannerDivergedError("best response diverged: non-finite reward or gradient of the human's plan")
        hess[active] = h
        gn = g.abs().amax(-1)
        gnorm[active] = gn
        done = gn < tol
        converged[active[done]] = True
        keep = ~done
        if not keep.any() or it == max_iter:
            break  # the returned u is the last evaluated point, so its Hessian and gradient match it
        active, val, g, h = active[keep], val[keep], g[keep], h[keep]
        d = ascent_direction(g, h)
        slope = (g * d).sum(-1)
        step = torch.ones(active.shape[0], dtype=u.dtype)
        # Where the predicted gain is at rounding level, the full Newton step is taken: an Armijo test
        # there compares round-off and would shrink a step that is already converging quadratically.
        pending = torch.nonzero(slope > 1e-12 * (1.0 + val.abs())).squeeze(-1)
        base = u[active]
        with torch.no_grad():
            for _ in range(max_backtracks):
                trial = base[pending] + step[pending, None] * d[pending]
                ok = f(trial, active[pending]) >= val[pending] + armijo * step[pending] * slope[pending]
                pending = pending[~ok]
                if pending.numel() == 0:
                    break
                step[pending] *= 0.5
        u[active] = base + step[:, None] * d
    return NewtonResult(u, hess, gnorm, converged, it)
