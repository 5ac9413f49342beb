"""The CIOC objective: Laplace approximation of the max-ent log-likelihood of T-step demonstrations.

For one segment with reward gradient g and Hessian H in the human's d = 2T controls at the demonstration,
Levine & Koltun (2012) approximate log p(u | theta) by

    1/2 g^T H^-1 g + 1/2 log|-H| - d/2 log 2 pi  =  -1/2 g^T A^-1 g + 1/2 log det A - d/2 log 2 pi,  A = -H.

Here A is regularised to A = -H(theta) + reg I (the original simulator's IRL used reg = 0.1): -H need not
be positive definite at a demonstration that is only approximately optimal, and the term stays defined on
a larger set of theta. With r linear in theta, g and A are affine in theta, and g^T A^-1 g is jointly
convex in (g, A > 0), so the log-likelihood is *concave* in theta on its domain {theta: every A > 0}.
Outside the domain it is -inf. Value, gradient and Hessian in theta are analytic (with z = A^-1 g,
dA_k = -H_k, w_k = G_k - dA_k z, M_k = L^-1 dA_k L^-T for A = L L^T):

    d/dtheta_k    = -G_k.z + 1/2 z.dA_k z + 1/2 tr M_k
    d2/dtheta_kl  = -w_k^T A^-1 w_l - 1/2 <M_k, M_l>
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import torch

from hri_bench.irl.derivatives import FeatureDerivatives
from hri_bench.irl.errors import IRLError


@dataclass(frozen=True)
class Evaluation:
    """Log-likelihood at one theta: value (sum over segments), gradient (F,), Hessian (F, F)."""

    value: torch.Tensor
    grad: torch.Tensor | None
    hess: torch.Tensor | None
    infeasible: int  # segments whose regularised -H is not positive definite (value is then -inf)


class LaplaceObjective:
    """Sum over segments of the Laplace log-likelihood, as a function of the weights theta (F,)."""

    def __init__(self, data: FeatureDerivatives, reg: float) -> None:
        if not (math.isfinite(reg) and reg >= 0):
            raise IRLError(f"IRL hessian_reg must be a finite number >= 0, got {reg}")
        self.data, self.reg = data, float(reg)

    def _factor(self, theta: torch.Tensor) -> tuple[torch.Tensor, ...]:
        """Per segment: g (S, d), Cholesky factor L of the regularised A (S, d, d), PD flags, z = A^-1 g, and
        the log-likelihood (S,) (-inf where A is not PD)."""
        g = torch.einsum("sfd,f->sd", self.data.grad, theta)
        A = -torch.einsum("sfde,f->sde", self.data.hess, theta) + self.reg * torch.eye(self.data.dim, dtype=g.dtype)
        L, info = torch.linalg.cholesky_ex(A)
        ok = info == 0
        z = torch.cholesky_solve(g.unsqueeze(-1), L).squeeze(-1)
        logdet = 2.0 * torch.log(torch.diagonal(L, dim1=-2, dim2=-1)).sum(-1)
        ll = -0.5 * (g * z).sum(-1) + 0.5 * logdet - 0.5 * self.data.dim * math.log(2 * math.pi)
        return g, L, ok, z, torch.where(ok, ll, torch.full_like(ll, -math.inf))

    def per_segment(self, theta: torch.Tensor) -> torch.Tensor:
        """Laplace log-likelihood of each segment (S,); -inf where the regularised -H is not PD."""
        return self._factor(theta.to(self.data.grad.dtype))[-1]

    def __call__(self, theta: torch.Tensor, derivatives: bool = True) -> Evaluation:
        """Value (and, if asked and finite, gradient and Hessian) at theta (F,)."""
        theta = theta.to(self.data.grad.dtype)
        _, L, ok, z, ll = self._factor(theta)
        bad = int((~ok).sum())
        if bad:
            return Evaluation(theta.new_tensor(-math.inf), None, None, bad)
        value = ll.sum()
        if not derivatives:
            return Evaluation(value, None, None, 0)
        F = len(self.data.names)
        dA = -self.data.hess  # (S, F, d, d)
        dAz = torch.einsum("sfde,se->sfd", dA, z)
        Lb = L.unsqueeze(1).expand(-1, F, -1, -1)
        X = torch.linalg.solve_triangular(Lb, dA, upper=False)  # L^-1 dA_k
        M = torch.linalg.solve_triangular(Lb, X.transpose(-1, -2), upper=False)  # L^-1 dA_k L^-T
        w = self.data.grad - dAz  # (S, F, d)
        v = torch.linalg.solve_triangular(Lb, w.unsqueeze(-1), upper=False).squeeze(-1)  # L^-1 w_k
        grad = (-torch.einsum("sfd,sd->f", self.data.grad, z) + 0.5 * torch.einsum("sd,sfd->f", z, dAz)
                + 0.5 * torch.diagonal(M, dim1=-2, dim2=-1).sum((0, -1)))
        hess = -torch.einsum("skd,sld->kl", v, v) - 0.5 * torch.einsum("skde,slde->kl", M, M)
        return Evaluation(value, grad, hess, 0)
