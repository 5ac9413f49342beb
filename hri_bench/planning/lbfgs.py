"""Batched L-BFGS minimisation: B independent problems advance together, each leaving when converged.

Each member keeps its own curvature pairs and takes its own backtracking (Armijo) line search; only the
members still searching are re-evaluated. This is the quasi-Newton outer solver of the paper (which used
L-BFGS), vectorised over scenarios so one call serves test episodes, data collection and multi-starts.

Members advance in lock step, so a call costs as many rounds of `fg` as its slowest member needs. The line
search therefore tries the full step first and, where it is rejected, the next `search_width` halvings
in one round (one row each): the step it accepts is the one sequential halving would accept, in fewer
rounds.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import torch

from hri_bench.planning.errors import PlannerDivergedError

# (x (b, n), idx (b,)) -> (f (b,), grad (b, n)) or (f, grad, aux (b, ...)): aux is carried per member for
# the accepted iterate (the planner keeps the human's predicted plan there for its preconditioner).
ValueGrad = Callable[[torch.Tensor, torch.Tensor], tuple[torch.Tensor, ...]]
Curvature = Callable[[torch.Tensor, torch.Tensor, torch.Tensor | None], torch.Tensor]


@dataclass
class LBFGSResult:
    x: torch.Tensor  # (B, n)
    f: torch.Tensor  # (B,)
    grad_norm: torch.Tensor  # (B,) max-abs gradient at x
    converged: torch.Tensor  # (B,) bool
    iterations: torch.Tensor  # (B,) iterations each member took
    evaluations: int  # total member-evaluations (the cost that matters)
    aux: torch.Tensor | None = None  # (B, ...) fg's aux at x


def _two_loop(g: torch.Tensor, S: torch.Tensor, Y: torch.Tensor, valid: torch.Tensor,
              chol: torch.Tensor | None, skip_empty: bool = True) -> torch.Tensor:
    """H^-1 g by the L-BFGS two-loop recursion; S, Y (b, m, n) oldest first, valid (b, m).

    The initial inverse Hessian is M^-1 from the Cholesky factor `chol` (b, n, n) of a preconditioner M,
    or the usual scaled identity where chol is None. A slot no row holds a pair in is skipped: its terms are
    exact zeros (rho = 0, and S, Y stay finite), so skipping it changes no number, and in the first iterations
    of a solve (pairs fill the memory from its newest end) most slots are empty (`skip_empty=False` runs every
    slot: the reference the tests and benchmarks/bench_two_loop.py compare with).
    """
    sy = (S * Y).sum(-1)
    rho = torch.where(valid, 1.0 / torch.where(valid, sy, torch.ones_like(sy)), torch.zeros_like(sy))
    q = g.clone()
    # the slots some row holds a pair in, oldest first
    used = torch.nonzero(valid.any(0)).flatten().tolist() if skip_empty else list(range(S.shape[1]))
    alpha = torch.zeros_like(sy)
    for j in reversed(used):
        alpha[:, j] = rho[:, j] * (S[:, j] * q).sum(-1)
        q = q - alpha[:, j, None] * Y[:, j]
    if chol is not None:
        r = torch.cholesky_solve(q.unsqueeze(-1), chol).squeeze(-1)
    else:
        yy = (Y[:, -1] * Y[:, -1]).sum(-1)
        gamma = torch.where(valid[:, -1], sy[:, -1] / yy.clamp(min=1e-300), torch.ones_like(yy))
        r = gamma[:, None] * q
    for j in used:
        beta = rho[:, j] * (Y[:, j] * r).sum(-1)
        r = r + S[:, j] * (alpha[:, j] - beta)[:, None]
    return r


def _evaluate(fg: ValueGrad, x: torch.Tensor, idx: torch.Tensor) -> tuple[torch.Tensor, ...]:
    out = fg(x, idx)
    return out if len(out) == 3 else (*out, None)


def lbfgs_minimize(
    fg: ValueGrad,
    x0: torch.Tensor,
    gtol: float = 1e-4,
    ftol: float = 1e-9,
    max_iter: int | torch.Tensor = 50,
    memory: int = 10,
    initial_step: float = 0.5,
    max_backtracks: int = 20,
    armijo: float = 1e-4,
    precondition: torch.Tensor | None = None,
    curvature: Curvature | None = None,
    search_width: int = 4,
    prune: Callable[[torch.Tensor, torch.Tensor], torch.Tensor] | None = None,
) -> LBFGSResult:
    """Minimise fg's function for every row of x0 (B, n).

    A member stops when max|grad| < gtol, or when an accepted step improves f by less than
    ftol * max(|f|, 1) (SciPy's `factr` rule), or at max_iter (an int, or per member (B,)), or when no step
    of its line search (1, 1/2, ..., 1/2^(max_backtracks-1)) passes the Armijo test. The first step
    of each member (and any step after a reset) is steepest descent scaled to length `initial_step` — or,
    with a positive definite `precondition` M (B, n, n) approximating the Hessian, the step -M^-1 g, and
    M^-1 replaces the scaled identity as the initial inverse Hessian of every L-BFGS update.
    `curvature(x, idx, aux)`, if given, returns such an M (b, n, n) at the current iterates (aux: fg's
    aux there) and is called every iteration (a variable-metric preconditioner: the curvature pairs then
    only correct what M misses).
    `prune(f, active)`, if given, is asked after every iteration which of the members still searching go on
    (a bool per member of `active`, f every member's current value): a caller that compares members (the
    planner's start plans of one situation) can stop the ones that cannot win.
    """
    B, n = x0.shape
    x = x0.detach().clone()
    all_idx = torch.arange(B)
    f, g, aux = _evaluate(fg, x, all_idx)
    f, g = f.clone(), g.clone()
    aux = None if aux is None else aux.clone()
    evaluations = B
    S = torch.zeros(B, memory, n, dtype=x.dtype)
    Y = torch.zeros_like(S)
    valid = torch.zeros(B, memory, dtype=torch.bool)
    iters = torch.zeros(B, dtype=torch.long)
    gnorm = g.abs().amax(-1)
    converged = gnorm < gtol
    caps = torch.as_tensor(max_iter, dtype=torch.long).expand(B)
    active = all_idx[~converged & (caps > 0)]
    chol = None if precondition is None else torch.linalg.cholesky(precondition)
    width = max(1, int(search_width))
    for _ in range(int(caps.max()) if B else 0):
        if active.numel() == 0:
            break
        if curvature is not None:
            chol = torch.zeros(B, n, n, dtype=x.dtype) if chol is None else chol
            chol[active] = torch.linalg.cholesky(curvature(x[active], active, None if aux is None else aux[active]))
        ga = g[active]
        d = -_two_loop(ga, S[active], Y[active], valid[active], None if chol is None else chol[active])
        fresh = ~valid[active].any(-1) if chol is None else torch.zeros(active.numel(), dtype=torch.bool)
        slope = (ga * d).sum(-1)
        reset = fresh | (slope >= 0) | ~torch.isfinite(slope)
        if reset.any():
            gr = ga[reset]
            d[reset] = -gr * (initial_step / gr.norm(dim=-1, keepdim=True).clamp(min=1e-300))
            valid[active[reset]] = False
            slope = (ga * d).sum(-1)
        m = active.numel()
        step = torch.zeros(m, dtype=x.dtype)
        f_new = f[active].clone()
        g_new = ga.clone()
        a_new = None if aux is None else aux[active].clone()
        accepted = torch.zeros(m, dtype=torch.bool)
        base, f_base = x[active], f[active]
        pending, tried = torch.arange(m), 0
        while pending.numel() and tried < max_backtracks:
            k = 1 if tried == 0 else min(width, max_backtracks - tried)  # the full step alone, then blocks
            steps = 0.5 ** torch.arange(tried, tried + k, dtype=x.dtype)  # (k,)
            rows = pending.repeat_interleave(k)
            t = steps.repeat(pending.numel())
            ft, gt, at = _evaluate(fg, base[rows] + t[:, None] * d[rows], active[rows])
            evaluations += rows.numel()
            ok = torch.isfinite(ft) & (ft <= f_base[rows] + armijo * t * slope[rows]) & torch.isfinite(gt).all(-1)
            ok = ok.view(-1, k)
            hit = ok.any(-1)
            first = torch.argmax(ok.to(torch.int8), dim=-1)  # the largest accepted step of each member
            pick = torch.arange(pending.numel()) * k + first
            win, pick = pending[hit], pick[hit]
            step[win], f_new[win], g_new[win] = t[pick], ft[pick], gt[pick]
            if a_new is not None:
                a_new[win] = at[pick]
            accepted[win] = True
            pending = pending[~hit]
            tried += k
        if not torch.isfinite(f_new).all():
            raise PlannerDivergedError("robot plan optimisation diverged: non-finite objective")
        # Members whose line search failed are at a point the model cannot improve: they stop.
        s = step[:, None] * d
        y = g_new - ga
        x[active] = base + s
        f[active], g[active] = f_new, g_new
        if aux is not None:
            aux[active] = a_new
        iters[active] += 1
        good = accepted & ((s * y).sum(-1) > 1e-12 * (y * y).sum(-1).clamp(min=1e-300))
        if good.any():
            ai = active[good]
            S[ai] = torch.cat([S[ai, 1:], s[good, None]], dim=1)
            Y[ai] = torch.cat([Y[ai, 1:], y[good, None]], dim=1)
            valid[ai] = torch.cat([valid[ai, 1:], torch.ones(ai.numel(), 1, dtype=torch.bool)], dim=1)
        gnorm[active] = g_new.abs().amax(-1)
        small_gain = (f_base - f_new) <= ftol * torch.maximum(f_base.abs(), f_new.abs()).clamp(min=1.0)
        stop = ~accepted | (gnorm[active] < gtol) | (accepted & small_gain) | (iters[active] >= caps[active])
        converged[active[gnorm[active] < gtol]] = True
        converged[active[accepted & small_gain]] = True
        active = active[~stop]
        if prune is not None and active.numel():
            active = active[prune(f, active)]
    return LBFGSResult(x, f, gnorm, converged, iters, evaluations, aux)
