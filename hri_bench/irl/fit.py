"""Maximum a posteriori weights: damped Newton ascent on the CIOC log posterior in (rationality, shape).

The log-likelihood is concave in theta on its domain; in phi = (log rationality, shape) it is a smooth
reparametrisation of the half-space of positive reference weight, so its maximiser is the same point, and
the Gaussian shape prior keeps weights the data does not identify at their prior mean. Newton steps use
the exact Hessian (negative curvature reflected, see planning.newton.ascent_direction) and a backtracking
(Armijo) line search, which also rejects points outside the domain (value -inf). The fit stops when the
Newton decrement, the predicted gain in nats, falls below `tol`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import torch

from hri_bench.irl.errors import IRLDivergedError, IRLError
from hri_bench.irl.objective import LaplaceObjective
from hri_bench.irl.prior import ShapePrior
from hri_bench.planning.newton import ascent_direction


@dataclass(frozen=True)
class IRLConfig:
    """Optimiser settings (conf/learner/tom.yaml documents each)."""

    max_iter: int = 100
    tol: float = 1e-9
    max_backtracks: int = 60
    armijo: float = 1e-4

    def __post_init__(self) -> None:
        if self.max_iter < 1 or self.max_backtracks < 1:
            raise IRLError(f"IRL max_iter and max_backtracks must be >= 1, got {self.max_iter}, {self.max_backtracks}")
        if not (self.tol > 0 and math.isfinite(self.tol)) or not 0 < self.armijo < 1:
            raise IRLError(f"IRL tol must be > 0 and armijo in (0, 1), got {self.tol}, {self.armijo}")


@dataclass
class FitResult:
    """The maximiser theta = rationality * shape, the log posterior by iteration (at the start, then after
    each step), and the Hessians of the log-likelihood (no prior) at the maximiser: in theta, and in phi."""

    names: tuple[str, ...]
    theta: torch.Tensor
    shape: torch.Tensor
    rationality: float
    likelihood_hessian: torch.Tensor
    likelihood_hessian_phi: torch.Tensor
    objective: list[float] = field(default_factory=list)
    iterations: int = 0
    converged: bool = False
    segments: int = 0

    def weights(self) -> dict[str, float]:
        """The shape weights by feature name (the reward the planner uses)."""
        return {n: float(v) for n, v in zip(self.names, self.shape, strict=True)}


@dataclass(frozen=True)
class _Point:
    value: torch.Tensor
    grad: torch.Tensor | None = None
    hess: torch.Tensor | None = None
    infeasible: int = 0


class Posterior:
    """Log posterior in phi: Laplace log-likelihood of theta(phi) plus the shape prior."""

    def __init__(self, likelihood: LaplaceObjective, prior: ShapePrior) -> None:
        if likelihood.data.names != prior.names:
            raise IRLError(f"IRL prior features {prior.names} differ from the data's {likelihood.data.names}")
        self.likelihood, self.prior = likelihood, prior

    def __call__(self, phi: torch.Tensor, derivatives: bool = True) -> _Point:
        ev = self.likelihood(self.prior.theta(phi), derivatives)
        if ev.infeasible:
            return _Point(ev.value, infeasible=ev.infeasible)
        value = ev.value + self.prior.log_density(phi)
        if not derivatives:
            return _Point(value)
        g, h = self.prior.chain(phi, ev.grad, ev.hess)
        pg, ph = self.prior.log_density_derivatives(phi)
        return _Point(value, g + pg, h + ph)


def fit_weights(likelihood: LaplaceObjective, prior: ShapePrior, start: torch.Tensor,
                cfg: IRLConfig | None = None) -> FitResult:
    """MAP weights by Newton ascent from the weights `start` (F,) (positive reference weight).

    A start outside the likelihood's domain is moved in by halving its rationality (with hessian_reg > 0,
    -H + reg I is positive definite at small enough scale); without data the start's shape is returned.
    """
    cfg = cfg or IRLConfig()
    post = Posterior(likelihood, prior)
    phi = prior.phi(start.detach().to(likelihood.data.grad.dtype).clone())
    pt = post(phi)
    for _ in range(cfg.max_backtracks):
        if not pt.infeasible:
            break
        phi[prior.ref] -= math.log(2.0)
        pt = post(phi)
    if pt.infeasible:
        raise IRLError(f"IRL: -H + reg*I is indefinite in {pt.infeasible} of {len(likelihood.data)} segments at "
                       f"every scale of the start weights: raise hessian_reg (now {likelihood.reg})")
    _check(pt, phi)
    curve = [float(pt.value)]
    converged, it = len(likelihood.data) == 0, 0
    while not converged and it < cfg.max_iter:
        step = ascent_direction(pt.grad[None], pt.hess[None])[0]
        decrement = float(pt.grad @ step)
        if decrement / 2 <= cfg.tol:
            converged = True
            break
        t, accepted = 1.0, None
        for _ in range(cfg.max_backtracks):
            trial = phi + t * step
            value = post(trial, derivatives=False).value
            if torch.isfinite(value) and value >= pt.value + cfg.armijo * t * decrement:
                accepted = trial
                break
            t *= 0.5
        if accepted is None:  # no ascent left above rounding: converged if the predicted gain is rounding too
            converged = decrement / 2 <= max(cfg.tol, 1e-12 * abs(float(pt.value)))
            break
        phi, it = accepted, it + 1
        pt = post(phi)
        _check(pt, phi)
        curve.append(float(pt.value))
    theta = prior.theta(phi)
    ev = likelihood(theta)
    h_theta = ev.hess if ev.hess is not None else torch.zeros(len(phi), len(phi), dtype=phi.dtype)
    h_phi = prior.chain(phi, ev.grad, h_theta)[1] if ev.grad is not None else h_theta
    return FitResult(prior.names, theta, prior.shape(phi), float(torch.exp(phi[prior.ref])), h_theta, h_phi,
                     curve, it, converged, len(likelihood.data))


def _check(pt: _Point, phi: torch.Tensor) -> None:
    if not torch.isfinite(pt.value) or pt.grad is None or not torch.isfinite(pt.grad).all():
        raise IRLDivergedError(f"IRL diverged: non-finite objective or gradient at phi {phi.tolist()}")
