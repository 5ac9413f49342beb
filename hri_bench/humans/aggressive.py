"""aggressive: the car-avoidance feature's sign flipped for the robot, its centre moved in front of the robot.

Paper: "flipping the sign of the car-avoidance feature and moving the center of the Gaussian to a spot in
front of the robot car" (a driver who wants to stay in front of autonomous cars). Choices
(conf/human/aggressive.yaml): the flip concerns the robot car only, trucks are still avoided (they stay in
the car feature, whose weight is unchanged); the robot's term becomes
``weight * exp(-d_across^2 / 2 s_across^2 - (d_along + offset)^2 / 2 s_along^2)`` with d the robot's
position relative to the human, i.e. a reward for being at the spot `offset_along` ahead of the robot.
Still an optimiser of the robot's plan: its true model is its own best response.
"""

from __future__ import annotations

from collections.abc import Mapping

import torch

from hri_bench.humans.base import block, number
from hri_bench.humans.default import DefaultHuman, human_reward
from hri_bench.registry import register_human
from hri_bench.world.features import gaussian_2d
from hri_bench.world.rewards import LinearReward
from hri_bench.world.scenario import Scenario


class AggressiveReward(LinearReward):
    """The human's reward with the robot's avoidance Gaussian turned into an attraction ahead of it."""

    def __init__(self, *args, weight: float, offset_along: float, sigma_across: float, sigma_along: float,
                 **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self.weight, self.offset_along = weight, offset_along
        self.sigma_across, self.sigma_along = sigma_across, sigma_along

    def visibility(self, x0: torch.Tensor, traj: torch.Tensor, others: torch.Tensor | None) -> torch.Tensor | None:
        """The robot leaves the (avoidance) car feature; trucks, added there separately, stay."""
        return None if others is None else torch.zeros_like(others[..., 0])

    def extra(self, traj: torch.Tensor, others: torch.Tensor | None) -> torch.Tensor | float:
        if others is None:
            return 0.0
        d_across = others[..., 0] - traj[..., None, 0]
        d_along = others[..., 1] + self.offset_along - traj[..., None, 1]
        return self.weight * gaussian_2d(d_across, d_along, self.sigma_across, self.sigma_along).sum(-1)


@register_human("aggressive")
class AggressiveHuman(DefaultHuman):
    """The default human drawn to a spot in front of the robot instead of avoiding it."""

    def make_reward(self, scenario: Scenario, cfg: Mapping) -> LinearReward:
        a = block(cfg, "attraction")
        kw = {"weight": number(a, "weight", "attraction", low=0.0),
              "offset_along": number(a, "offset_along", "attraction", low=0.0),
              "sigma_across": number(a, "sigma_across", "attraction", low=0.0),
              "sigma_along": number(a, "sigma_along", "attraction", low=0.0)}
        return human_reward(scenario, cfg["weights"], cfg.get("features") or {}, AggressiveReward, **kw)
