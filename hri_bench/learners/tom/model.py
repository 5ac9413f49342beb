"""The ToM human model: the default human's features and planning, with (learned) weights.

ToM assumes the features and the planning of the human are known and only the weights are not, so the
model always uses the *scenario's* feature shapes (scenario.human_params, never a modified human's
`features:` overrides), sees the trucks as the scenario's humans do, and best-responds over the
planner's horizon with the planner's inner tolerances.
"""

from __future__ import annotations

from collections.abc import Mapping

from hri_bench.planning.best_response import BestResponse
from hri_bench.planning.human_model import BestResponseModel
from hri_bench.planning.nested import NestedPlanner
from hri_bench.world.rewards import LinearReward
from hri_bench.world.scenario import Scenario

TOM_FEATURES = ("car", "lane", "progress", "control", "offroad", "effort")


def tom_reward(scenario: Scenario, weights: Mapping[str, float]) -> LinearReward:
    """Linear reward of the human car with the default features and the given weights (as given)."""
    bad = [n for n in weights if n not in TOM_FEATURES]
    if bad:
        raise ValueError(f"tom weights: feature(s) {bad} are not human features; allowed: {', '.join(TOM_FEATURES)}")
    return LinearReward(weights, scenario.human_params, scenario.road, scenario.dynamics, who="tom weights",
                        trucks_in_car=scenario.human_sees_trucks)


def tom_model(scenario: Scenario, planner: NestedPlanner, weights: Mapping[str, float]) -> BestResponseModel:
    """Best responses under `weights` over the planner's horizon: what the ToM robot plans against."""
    c = planner.cfg
    br = BestResponse(tom_reward(scenario, weights), c.horizon, tol=c.inner_tol, max_iter=c.inner_max_iter)
    return BestResponseModel(br)
