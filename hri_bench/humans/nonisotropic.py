"""nonisotropic: car-avoidance cost contours longer along the lane than across it.

Paper: "modifies the cost contours to be longer than they are wide ... some people are more comfortable
with cars to their sides rather than in their own lane." A config variation of the default human: its
`features` override sigma_car_along > sigma_car_across (conf/human/nonisotropic.yaml takes the original
simulator's heading-aligned 0.07 / 0.03 against the ToM model's isotropic 0.04). Still an optimiser: its
true model is its own best response.
"""

from __future__ import annotations

from collections.abc import Mapping

from hri_bench.humans.default import DefaultHuman
from hri_bench.registry import register_human
from hri_bench.world.rewards import LinearReward
from hri_bench.world.scenario import Scenario


@register_human("nonisotropic")
class NonisotropicHuman(DefaultHuman):
    """The default human with an elongated car Gaussian (checked: longer along the lane than across)."""

    def make_reward(self, scenario: Scenario, cfg: Mapping) -> LinearReward:
        reward = super().make_reward(scenario, cfg)
        p = reward.params
        if not p.sigma_car_along > p.sigma_car_across:
            raise ValueError(f"human nonisotropic: features.sigma_car_along ({p.sigma_car_along}) must exceed "
                             f"sigma_car_across ({p.sigma_car_across})")
        return reward
