"""blindspot_protective: extra Gaussian costs where the human's blind spots are.

Paper: "adding additional points of Gaussian cost where blindspots are" (the human dislikes a car in its
blind spot and speeds up or slows down to avoid it). Choices (conf/human/blindspot_protective.yaml): one
spot per side, one lane over and most of a car length behind the human's centre, in road axes like the
car feature; each spot is an unnormalised Gaussian of the other car's position around it; only cars
count (trucks are absent from the `extra` hook and drive far ahead of the human in the merge task).
Still an optimiser: its true model is its own best response.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import torch

from hri_bench.humans.base import block, number
from hri_bench.humans.default import DefaultHuman, human_reward
from hri_bench.registry import register_human
from hri_bench.world.features import gaussian_2d
from hri_bench.world.rewards import LinearReward
from hri_bench.world.scenario import Scenario


def spot_gaussians(traj: torch.Tensor, others: torch.Tensor, spots: torch.Tensor, s_across: float,
                   s_along: float) -> torch.Tensor:
    """Sum over spots (S, 2) = (across, along) offsets from the car and other cars of their Gaussians (..., T)."""
    centre = traj[..., None, None, :2] + spots  # (..., T, 1, S, 2)
    d = others[..., :, None, :] - centre  # (..., T, K, S, 2)
    return gaussian_2d(d[..., 0], d[..., 1], s_across, s_along).sum((-1, -2))


class BlindspotReward(LinearReward):
    """The human's reward plus `weight` times the blind-spot Gaussians of the other cars."""

    def __init__(self, *args, spots: Sequence[Sequence[float]], weight: float, sigma_across: float,
                 sigma_along: float, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self.spots = torch.tensor([list(map(float, s)) for s in spots], dtype=torch.float64)
        self.weight, self.sigma_across, self.sigma_along = weight, sigma_across, sigma_along

    def extra(self, traj: torch.Tensor, others: torch.Tensor | None) -> torch.Tensor | float:
        if others is None:
            return 0.0
        return self.weight * spot_gaussians(traj, others, self.spots, self.sigma_across, self.sigma_along)


def blindspot_params(cfg: Mapping) -> dict:
    """Keyword arguments of BlindspotReward from `human.blindspots`; bad values -> a one-line error."""
    b = block(cfg, "blindspots")
    spots = b.get("spots")
    ok = isinstance(spots, Sequence) and len(spots) > 0 and all(
        isinstance(s, Sequence) and len(s) == 2
        and all(isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v) for v in s) for s in spots)
    if not ok:
        raise ValueError(f"human.blindspots.spots must be a non-empty list of finite [across, along] offsets, got {spots!r}")
    return {"spots": spots, "weight": number(b, "weight", "blindspots"),
            "sigma_across": number(b, "sigma_across", "blindspots", low=0.0),
            "sigma_along": number(b, "sigma_along", "blindspots", low=0.0)}


@register_human("blindspot_protective")
class BlindspotProtectiveHuman(DefaultHuman):
    """The default human with Gaussian costs at its blind spots."""

    def make_reward(self, scenario: Scenario, cfg: Mapping) -> LinearReward:
        return human_reward(scenario, cfg["weights"], cfg.get("features") or {}, BlindspotReward,
                            **blindspot_params(cfg))
