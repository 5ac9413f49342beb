"""The ToM-exact human: best response over T steps to the robot's full plan, replanned every step.

Modified humans that only change *what the human cares about* (nonisotropic, bounded_controls,
blindspot_protective, aggressive, obstructed_view) subclass `DefaultHuman` and override `make_reward`;
they stay optimisers of the robot's plan, so their true model is their own best response.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import replace

import torch

from hri_bench.humans.base import HumanSimulator
from hri_bench.planning.best_response import BestResponse
from hri_bench.planning.human_model import BestResponseModel, HumanModel
from hri_bench.registry import register_human
from hri_bench.world.rewards import LinearReward
from hri_bench.world.scenario import Scenario, Situation

HUMAN_FEATURES = ("car", "lane", "progress", "control", "offroad", "effort")


def human_reward(scenario: Scenario, weights: Mapping[str, float], feature_overrides: Mapping[str, float],
                 cls: type[LinearReward] = LinearReward, **kwargs) -> LinearReward:
    """The human's linear reward: the paper's features of the human car, with this human's weights."""
    params = replace(scenario.human_params, **{k: float(v) for k, v in feature_overrides.items()})
    reward = cls(scenario.unbounded(weights), params, scenario.road, scenario.dynamics, who="human.weights",
                 trucks_in_car=scenario.human_sees_trucks, **kwargs)
    bad = [n for n in reward.names if n not in HUMAN_FEATURES]
    if bad:
        raise ValueError(f"human.weights: feature(s) {bad} are not human features; allowed: {', '.join(HUMAN_FEATURES)}")
    return reward


@register_human("default")
class DefaultHuman(HumanSimulator):
    """Exactly the ToM assumption: u_H = argmax R_H(u_H, u_R; theta), with access to the robot's plan."""

    def __init__(self, scenario: Scenario, cfg: Mapping, inner_tol: float = 1e-8, inner_max_iter: int = 50) -> None:
        self.scenario, self.cfg = scenario, cfg
        self.horizon = int(cfg["horizon"])
        if self.horizon < 1:
            raise ValueError(f"human.horizon must be >= 1, got {self.horizon}")
        self.reward = self.make_reward(scenario, cfg)
        self.best_response = BestResponse(self.reward, self.horizon, tol=inner_tol, max_iter=inner_max_iter)
        self.solves = 0
        self.unconverged = 0

    def make_reward(self, scenario: Scenario, cfg: Mapping) -> LinearReward:
        """This human's reward (modified humans override it)."""
        return human_reward(scenario, cfg["weights"], cfg.get("features") or {})

    def act(self, sit: Situation, u_R: torch.Tensor, warm_H: torch.Tensor) -> torch.Tensor:
        u_H = self.best_response.solve(sit, u_R.detach(), warm_H)[0]
        self.count(self.best_response.last_converged)
        return u_H

    def true_model(self) -> HumanModel:
        return BestResponseModel(self.best_response)
