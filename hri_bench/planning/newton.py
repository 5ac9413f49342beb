"""Batched Newton ascent with exact Hessians from autograd (planning/hessians.py by default; the planner passes
Newton a compiled equivalent, planning/derivatives.py). Converged members leave the working set."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import torch

from hri_bench.planning.errors import PlannerDivergedError
from hri_bench.planning.hessians import Objective, value_grad_hessian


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
    diverged: torch.Tensor | None = None  # (B,) bool, with on_nonfinite="drop": rows returned as NaN


def newton_maximize(
    f: Objective,
    u0: torch.Tensor,
    tol: float = 1e-8,
    max_iter: int = 50,
    max_backtracks: int = 30,
    armijo: float = 1e-4,
    vgh: Callable[[torch.Tensor, torch.Tensor], tuple[torch.Tensor, ...]] | None = None,
    on_nonfinite: str = "raise",
) -> NewtonResult:
    """Maximise f independently for each of the B rows of u0, stopping each row at max|grad| < tol.

    `vgh(u, idx)` gives f's values, gradients and Hessians (default: `value_grad_hessian` of f).
    A row whose value, gradient (or, with "drop", Hessian) turns non-finite raises PlannerDivergedError
    (`on_nonfinite="raise"`), or (`"drop"`) leaves the working set with u = NaN, Hessian -I and `diverged`
    set, the other rows going on unchanged: a caller that can reject that row's problem (the outer line
    search rejects a trial plan whose predicted response is NaN) need not fail the whole batch.
    """
    if on_nonfinite not in ("raise", "drop"):
        raise ValueError(f"on_nonfinite must be 'raise' or 'drop', got {on_nonfinite!r}")
    if vgh is None:
        def vgh(u: torch.Tensor, idx: torch.Tensor) -> tuple[torch.Tensor, ...]:
            return value_grad_hessian(f, u, idx)

    B, n = u0.shape
    u = u0.detach().clone()
    hess = torch.zeros(B, n, n, dtype=u.dtype)
    gnorm = torch.full((B,), float("inf"), dtype=u.dtype)
    converged = torch.zeros(B, dtype=torch.bool)
    diverged = torch.zeros(B, dtype=torch.bool)
    active = torch.arange(B)
    val, g, h = vgh(u, active)
    it = 1
    while True:
        finite = torch.isfinite(val) & torch.isfinite(g).all(-1)
        if on_nonfinite == "drop":
            finite &= torch.isfinite(h).flatten(1).all(-1)
        if not finite.all():
            if on_nonfinite == "raise":
                raise PlannerDivergedError("best response diverged: non-finite reward or gradient of the human's plan")
            lost = active[~finite]
            diverged[lost] = True
            u[lost] = float("nan")
            hess[lost] = -torch.eye(n, dtype=u.dtype)
            active, val, g, h = active[finite], val[finite], g[finite], h[finite]
            if active.numel() == 0:
                break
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
        base = u[active]
        # The full step is evaluated with its derivatives in one call: it is the next iterate wherever the
        # Armijo test accepts it (the usual case), so no separate line-search evaluation is needed there.
        trial = base + d
        t_val, t_g, t_h = vgh(trial, active)
        it += 1
        # Where the predicted gain is at rounding level, the full Newton step is taken: an Armijo test
        # there compares round-off and would shrink a step that is already converging quadratically.
        tested = slope > 1e-12 * (1.0 + val.abs())
        ok = ~tested | (t_val >= val + armijo * slope)
        bad = torch.nonzero(~ok).squeeze(-1)
        if bad.numel():  # backtrack (halving, Armijo) on the rows that rejected the full step
            step = torch.full((bad.numel(),), 0.5, dtype=u.dtype)
            pending = torch.arange(bad.numel())
            with torch.no_grad():
                for _ in range(max_backtracks - 1):
                    rows = bad[pending]
                    pt = base[rows] + step[pending, None] * d[rows]
                    passed = f(pt, active[rows]) >= val[rows] + armijo * step[pending] * slope[rows]
                    pending = pending[~passed]
                    if pending.numel() == 0:
                        break
                    step[pending] *= 0.5
            trial[bad] = base[bad] + step[:, None] * d[bad]
            t_val[bad], t_g[bad], t_h[bad] = vgh(trial[bad], active[bad])
        u[active] = trial
        val, g, h = t_val, t_g, t_h
    return NewtonResult(u, hess, gnorm, converged, it, diverged)
