"""Weights as shape times rationality, and the Gaussian prior on the shape.

Max-ent IRL learns the scale of theta as the human's rationality: executed actions that are nearly
optimal drive it up (here tens of times the simulator's weights), while best responses, and so planning,
depend only on the direction of theta. A prior on theta itself would then act on a weight the data
cannot identify (car proximity in isolation data) in units the data has rescaled. So theta is written as

    theta = exp(rho) * w,   w[reference] = reference_value (progress by default),

with w the reward's shape (what the planner uses) and exp(rho) the rationality: a Gaussian prior acts on
the free entries of w, the rationality is left to the data. phi = (w with rho in the reference slot) is
the vector the optimiser moves.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import torch

from hri_bench.irl.errors import IRLError


@dataclass(frozen=True)
class ShapePrior:
    """Independent Gaussians N(mean_k, std_k^2) on the shape weights w_k, k != reference."""

    names: tuple[str, ...]
    reference: str
    mean: torch.Tensor  # (F,); mean[reference] is the fixed reference value
    std: torch.Tensor  # (F,); std[reference] is unused

    def __post_init__(self) -> None:
        if self.reference not in self.names:
            raise IRLError(f"IRL reference feature {self.reference!r} is not among the learned features {self.names}")
        if self.mean.shape != (len(self.names),) or self.std.shape != self.mean.shape:
            raise IRLError(f"IRL prior: mean and std need one entry per feature {self.names}")
        if not (torch.isfinite(self.mean).all() and torch.isfinite(self.std).all() and (self.std > 0).all()):
            raise IRLError(f"IRL prior: means must be finite and stds finite and > 0, got {self.mean.tolist()}, "
                           f"{self.std.tolist()}")
        if not self.mean[self.ref] > 0:
            raise IRLError(f"IRL prior: the reference weight {self.reference} must be > 0 (a reward the human "
                           f"seeks), got {float(self.mean[self.ref])}")

    @staticmethod
    def from_config(names: tuple[str, ...], reference: str, mean: Mapping[str, float],
                    std: float | Mapping[str, float], dtype: torch.dtype = torch.float64) -> ShapePrior:
        """From {feature: mean} and a common std or {feature: std} (the reference needs no std)."""
        missing = [n for n in names if n not in mean]
        missing += [n for n in names if isinstance(std, Mapping) and n != reference and n not in std]
        if missing:
            raise IRLError(f"IRL prior: no mean/std for feature(s) {sorted(set(missing))}")
        s = [1.0 if n == reference else float(std[n] if isinstance(std, Mapping) else std) for n in names]
        for n, v in [*((n, mean[n]) for n in names), *zip(names, s, strict=True)]:
            if not isinstance(v, int | float) or isinstance(v, bool) or not math.isfinite(v):
                raise IRLError(f"IRL prior: {n} must have a finite number, got {v!r}")
        return ShapePrior(tuple(names), reference, torch.tensor([float(mean[n]) for n in names], dtype=dtype),
                          torch.tensor(s, dtype=dtype))

    @property
    def ref(self) -> int:
        return self.names.index(self.reference)

    @property
    def free(self) -> torch.Tensor:
        """Mask of the shape entries the prior acts on (all but the reference)."""
        m = torch.ones(len(self.names), dtype=torch.bool)
        m[self.ref] = False
        return m

    # ------------------------------------------------------------------ parametrisation
    def theta(self, phi: torch.Tensor) -> torch.Tensor:
        """Weights exp(rho) * w from phi (w with rho in the reference slot)."""
        return torch.exp(phi[self.ref]) * self.shape(phi)

    def shape(self, phi: torch.Tensor) -> torch.Tensor:
        w = phi.clone()
        w[self.ref] = self.mean[self.ref]
        return w

    def phi(self, theta: torch.Tensor) -> torch.Tensor:
        """Inverse of `theta`; the reference weight of theta must be > 0."""
        t_ref = float(theta[self.ref])
        if not t_ref > 0:
            raise IRLError(f"IRL weights need a positive {self.reference} weight to be normalised, got {t_ref}")
        beta = t_ref / float(self.mean[self.ref])
        phi = theta / beta
        phi[self.ref] = math.log(beta)
        return phi

    def chain(self, phi: torch.Tensor, grad: torch.Tensor, hess: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """Gradient and Hessian in phi of a function with gradient `grad` and Hessian `hess` in theta."""
        r, th, e = self.ref, self.theta(phi), torch.exp(phi[self.ref])
        J = torch.eye(len(phi), dtype=phi.dtype) * e  # d theta_k / d w_k = e^rho
        J[:, r] = th  # d theta / d rho = theta
        g = J.T @ grad
        second = torch.zeros_like(hess)  # sum_k grad_k * Hessian of theta_k in phi
        second[r, r] = grad @ th
        cross = grad * e
        cross[r] = 0.0
        second[r] += cross
        second[:, r] += cross
        return g, J.T @ hess @ J + second

    # ------------------------------------------------------------------ prior
    def log_density(self, phi: torch.Tensor) -> torch.Tensor:
        z = ((phi - self.mean) / self.std)[self.free]
        return -0.5 * (z**2).sum()

    def log_density_derivatives(self, phi: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        prec = torch.where(self.free, 1.0 / self.std**2, torch.zeros_like(self.std))
        return -(phi - self.mean) * prec, -torch.diag(prec)
