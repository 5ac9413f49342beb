"""bounded_controls: the default human with a_max / 2 and omega_max / 2.

Paper: "the ground truth human simulator's values of a_max and omega_max are reduced to a_max/2, omega_max/2".
A config variation: `features` override a_max and w_max in the bounded-control feature (the bound stays
the paper's soft exponential barrier, so controls may pass it by a fraction of `control_scale` where the
stakes are high). Still an optimiser: its true model is its own best response.
"""

from __future__ import annotations

from collections.abc import Mapping

from hri_bench.humans.default import DefaultHuman
from hri_bench.registry import register_human
from hri_bench.world.rewards import LinearReward
from hri_bench.world.scenario import Scenario


def check_reduced(reward: LinearReward, scenario: Scenario, who: str) -> None:
    """The human's control bounds must lie below the scenario's (the modification reduces them)."""
    if not scenario.control_bounds:
        raise ValueError(f"human {who} halves the control bounds, but scenario {scenario.name} has none "
                         "(control_bounds: false)")
    p, base = reward.params, scenario.human_params
    if not (p.a_max < base.a_max and p.w_max < base.w_max):
        raise ValueError(f"human {who}: features.a_max/w_max ({p.a_max}, {p.w_max}) must be below the scenario's "
                         f"({base.a_max}, {base.w_max})")


@register_human("bounded_controls")
class BoundedControlsHuman(DefaultHuman):
    """The default human with reduced control bounds (checked: below the scenario's)."""

    def make_reward(self, scenario: Scenario, cfg: Mapping) -> LinearReward:
        reward = super().make_reward(scenario, cfg)
        check_reduced(reward, scenario, "bounded_controls")
        return reward
