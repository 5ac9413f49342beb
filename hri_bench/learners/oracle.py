"""oracle: plans with the ground-truth human's own model (the ceiling, u_R*(f_GT)); uses no data."""

from __future__ import annotations

from hri_bench.learners.base import Learner
from hri_bench.registry import register_learner
from hri_bench.robots import PlanningRobot, Robot


@register_learner("oracle")
class Oracle(Learner):
    def fit(self) -> Robot:
        model = self.setup.human.true_model()
        if model is None:
            raise ValueError(f"human {type(self.setup.human).__name__} is a heuristic with no true model: no oracle")
        return PlanningRobot(self.setup.planner, model)
