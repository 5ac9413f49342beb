"""Linear rewards theta . phi(x, u, others) summed over the horizon, for the human and for the robot."""

from __future__ import annotations

import math
from collections.abc import Mapping

import torch

from hri_bench.world.dynamics import DTYPE, Dynamics
from hri_bench.world.features import FEATURE_NAMES, FeatureParams, car_features
from hri_bench.world.road import Road


def weight_vector(weights: Mapping[str, float], allowed: tuple[str, ...], who: str) -> tuple[tuple[str, ...], torch.Tensor]:
    """Feature names and weight tensor from a {feature: weight} mapping; unknown or non-finite -> ValueError."""
    names = tuple(weights)
    for name in names:
        if name not in allowed:
            raise ValueError(f"{who} weights: unknown feature {name!r}; allowed: {', '.join(allowed)}")
        w = weights[name]
        if not isinstance(w, int | float) or not math.isfinite(w):
            raise ValueError(f"{who} weights: {name} must be a finite number, got {w!r}")
    return names, torch.tensor([float(weights[n]) for n in names], dtype=DTYPE)


class LinearReward:
    """Cumulative reward of one car over a T-step plan: sum_t theta . phi_t."""

    allowed: tuple[str, ...] = FEATURE_NAMES

    def __init__(
        self,
        weights: Mapping[str, float],
        params: FeatureParams,
        road: Road,
        dynamics: Dynamics,
        who: str = "reward",
        trucks_in_car: bool = False,
    ) -> None:
        self.names, self.theta = weight_vector(weights, self.allowed, who)
        self.params, self.road, self.dynamics = params, road, dynamics
        self.trucks_in_car = trucks_in_car

    def features(
        self,
        x0: torch.Tensor,
        u: torch.Tensor,
        others: torch.Tensor | None,
        trucks: torch.Tensor | None,
        traj: torch.Tensor | None = None,
    ) -> torch.Tensor:
        """Per-step features (..., T, F) of the car starting at x0 (..., 4) under plan u (..., T, 2).

        others (..., T, K, 2) and trucks (..., T, M, 2) are the other vehicles' positions at steps 1..T.
        """
        if traj is None:
            traj = self.dynamics.rollout(x0, u)
        y_prev = torch.cat([x0[..., 1, None], traj[..., :-1, 1]], dim=-1)
        return car_features(
            self.names, self.params, self.road, traj, y_prev, u,
            cars=others, car_mask=self.visibility(x0, traj, others), trucks=trucks,
            trucks_in_car=self.trucks_in_car,
        )

    def visibility(self, x0: torch.Tensor, traj: torch.Tensor, others: torch.Tensor | None) -> torch.Tensor | None:
        """Mask (..., T, K) of the other cars this car takes into account (None: all of them)."""
        return None

    def extra(self, traj: torch.Tensor, others: torch.Tensor | None) -> torch.Tensor | float:
        """Reward terms (..., T) outside the linear features (modified humans add them); 0 by default."""
        return 0.0

    def per_step(
        self,
        x0: torch.Tensor,
        u: torch.Tensor,
        others: torch.Tensor | None,
        trucks: torch.Tensor | None,
        theta: torch.Tensor | None = None,
    ) -> torch.Tensor:
        """Reward of each step (..., T). theta (F,) or (..., F) overrides the weights (used by IRL)."""
        traj = self.dynamics.rollout(x0, u)
        phi = self.features(x0, u, others, trucks, traj)
        w = self.theta if theta is None else theta
        if w.dim() > 1:
            w = w[..., None, :]
        return (phi * w).sum(-1) + self.extra(traj, others)

    def __call__(self, x0, u, others, trucks, theta=None) -> torch.Tensor:
        """Cumulative reward (...,) over the horizon."""
        return self.per_step(x0, u, others, trucks, theta).sum(-1)
