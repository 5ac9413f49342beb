"""aggressive: the car-avoidance feature's sign flipped for the robot, its centre moved in front of the robot.

Paper: "flipping the sign of the car-avoidance feature and moving the center of the Gaussian to a spot in
front of the robot car" (a driver who wants to stay in front of autonomous cars). Choices
(conf/human/aggressive.yaml): the flip concerns the robot car only, trucks are still avoided (they stay in
the car feature, whose weight is unchanged); the robot's term becomes
``weight * exp(-d_across^2 / 2 s_across^2 - (d_along + offset)^2 / 2 s_along^2)`` with d the robot's
position relative to the human, i.e. a reward for being at the spot `offset_along` ahead of the robot.

The spot is two car lengths ahead of the robot's centre (0.2), and the human keeps a short-range contact
avoidance of the robot (`contact`: a Gaussian cost within the collision box, sigma 0.02 across and 0.03 along; the
default human avoids cars with sigma 0.04): with the spot one
car length ahead (0.1, the collision box's length) the reward peaked on the collision boundary, and a human
behind the robot braked to ride its bumper — even the oracle collided in 5 of 6 test episodes. With the spot
clear of the box and the contact cost the human still fights for the spot ahead (it speeds up to get in
front, and holds a merging robot off) without aiming at the robot (tests/test_humans.py).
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
                 contact_weight: float, contact_across: float, contact_along: float, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self.weight, self.offset_along = weight, offset_along
        self.sigma_across, self.sigma_along = sigma_across, sigma_along
        self.contact_weight, self.contact_across, self.contact_along = contact_weight, contact_across, contact_along

    def visibility(self, x0: torch.Tensor, traj: torch.Tensor, others: torch.Tensor | None) -> torch.Tensor | None:
        """The robot leaves the (avoidance) car feature; trucks, added there separately, stay."""
        return None if others is None else torch.zeros_like(others[..., 0])

    def extra(self, traj: torch.Tensor, others: torch.Tensor | None) -> torch.Tensor | float:
        if others is None:
            return 0.0
        d_across = others[..., 0] - traj[..., None, 0]
        d_along = others[..., 1] - traj[..., None, 1]
        spot = gaussian_2d(d_across, d_along + self.offset_along, self.sigma_across, self.sigma_along)
        contact = gaussian_2d(d_across, d_along, self.contact_across, self.contact_along)
        return (self.weight * spot - self.contact_weight * contact).sum(-1)


@register_human("aggressive")
class AggressiveHuman(DefaultHuman):
    """The default human drawn to a spot in front of the robot instead of avoiding it."""

    def make_reward(self, scenario: Scenario, cfg: Mapping) -> LinearReward:
        a, c = block(cfg, "attraction"), block(cfg, "contact")
        kw = {"weight": number(a, "weight", "attraction", low=0.0),
              "offset_along": number(a, "offset_along", "attraction", low=0.0),
              "sigma_across": number(a, "sigma_across", "attraction", low=0.0),
              "sigma_along": number(a, "sigma_along", "attraction", low=0.0),
              "contact_weight": number(c, "weight", "contact", low=0.0, strict=False),
              "contact_across": number(c, "sigma_across", "contact", low=0.0),
              "contact_along": number(c, "sigma_along", "contact", low=0.0)}
        return human_reward(scenario, cfg["weights"], cfg.get("features") or {}, AggressiveReward, **kw)
