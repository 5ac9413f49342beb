"""Per-segment gradients and Hessians of each feature's T-step sum in the human's controls.

The human's reward r = theta . Phi(u_H) is linear in theta, so g(theta) = sum_k theta_k G_k and
H(theta) = sum_k theta_k H_k, with G_k (d,) and H_k (d, d) the derivatives of feature k's sum over the
segment at the demonstrated controls (d = 2T). They are computed once per data set, after which the IRL
likelihood and its derivatives in theta cost a few small batched linear-algebra calls.
"""

from __future__ import annotations

from dataclasses import dataclass

import torch
from tqdm.auto import tqdm

from hri_bench.irl.segments import Segments
from hri_bench.planning.best_response import BestResponse
from hri_bench.planning.hessians import value_grad_hessian
from hri_bench.world.rewards import LinearReward


@dataclass(frozen=True)
class FeatureDerivatives:
    """grad (S, F, d) and hess (S, F, d, d) of each feature's segment sum, features in the order `names`."""

    names: tuple[str, ...]
    grad: torch.Tensor
    hess: torch.Tensor

    def __len__(self) -> int:
        return self.grad.shape[0]

    @property
    def dim(self) -> int:
        return self.grad.shape[-1]

    def index(self, idx: torch.Tensor | slice) -> FeatureDerivatives:
        return FeatureDerivatives(self.names, self.grad[idx], self.hess[idx])

    @staticmethod
    def concat(parts: list[FeatureDerivatives]) -> FeatureDerivatives:
        """Segments of all parts (data sets of different truck counts combine here, after differentiation)."""
        if not parts:
            raise ValueError("FeatureDerivatives.concat needs at least one part")
        names = parts[0].names
        if any(p.names != names for p in parts):
            raise ValueError(f"FeatureDerivatives.concat: feature names differ: {[p.names for p in parts]}")
        return FeatureDerivatives(names, torch.cat([p.grad for p in parts]), torch.cat([p.hess for p in parts]))

    @staticmethod
    def empty(names: tuple[str, ...], dim: int, dtype: torch.dtype) -> FeatureDerivatives:
        F = len(names)
        return FeatureDerivatives(names, torch.zeros(0, F, dim, dtype=dtype), torch.zeros(0, F, dim, dim, dtype=dtype))


def feature_derivatives(reward: LinearReward, seg: Segments, chunk: int = 512,
                        progress: bool = False) -> FeatureDerivatives:
    """G_k and H_k of every segment, in batches of `chunk` segments (one autograd graph per batch).

    Each segment is replicated once per feature with theta = e_k, so one batched Hessian call of the
    human's own best-response objective (same features, robot rollout and truck motion as the
    simulator's) gives every feature's derivatives.
    """
    if chunk < 1:
        raise ValueError(f"feature_derivatives: chunk must be >= 1, got {chunk}")
    S, T, F = len(seg), seg.horizon, len(reward.names)
    d = 2 * T
    if S == 0:
        return FeatureDerivatives.empty(reward.names, d, seg.u_H.dtype)
    br = BestResponse(reward, T)
    basis = torch.eye(F, dtype=seg.u_H.dtype)
    grads, hessians = [], []
    for lo in tqdm(range(0, S, chunk), desc="IRL feature derivatives", disable=not progress, leave=False):
        part = seg.index(slice(lo, lo + chunk))
        b = len(part)
        sit = part.situation.repeat(F)  # row j: segment j // F with theta = e_(j % F)
        f = br.objective(sit, part.u_R.repeat_interleave(F, dim=0), basis.repeat(b, 1))
        u = part.u_H.reshape(b, d).repeat_interleave(F, dim=0)
        _, g, h = value_grad_hessian(f, u, torch.arange(b * F))
        grads.append(g.view(b, F, d))
        hessians.append(h.view(b, F, d, d))
    return FeatureDerivatives(reward.names, torch.cat(grads), torch.cat(hessians))
