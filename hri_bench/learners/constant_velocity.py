"""constant_velocity: predicts that the human keeps its speed and heading (the no-influence baseline)."""

from __future__ import annotations

from hri_bench.learners.base import Learner
from hri_bench.planning.human_model import ConstantVelocityModel
from hri_bench.registry import register_learner
from hri_bench.robots import PlanningRobot, Robot


@register_learner("constant_velocity")
class ConstantVelocity(Learner):
    def fit(self) -> Robot:
        s = self.setup
        return PlanningRobot(s.planner, ConstantVelocityModel(s.scenario.dynamics, s.planner.cfg.horizon))
