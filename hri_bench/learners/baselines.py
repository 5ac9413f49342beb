"""The data-free baselines: the oracle (the ceiling) and constant velocity (the no-influence floor)."""

from __future__ import annotations

from hri_bench.learners.base import Learner
from hri_bench.planning.human_model import ConstantVelocityModel
from hri_bench.registry import register_learner
from hri_bench.robots import PlanningRobot, Robot


@register_learner("oracle")
class Oracle(Learner):
    """Plans with the ground-truth human's own model (u_R*(f_GT)); uses no data."""

    def fit(self) -> Robot:
        model = self.setup.human.true_model()
        if model is None:
            raise ValueError(f"human {type(self.setup.human).__name__} is a heuristic with no true model: no oracle")
        return PlanningRobot(self.setup.planner, model)


@register_learner("constant_velocity")
class ConstantVelocity(Learner):
    """Predicts that the human keeps its speed and heading."""

    def fit(self) -> Robot:
        s = self.setup
        return PlanningRobot(s.planner, ConstantVelocityModel(s.scenario.dynamics, s.planner.cfg.horizon))
