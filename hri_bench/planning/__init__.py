"""Batched trajectory optimisation: the human's best response (inner) and the nested robot planner (outer)."""

from hri_bench.planning.best_response import BestResponse
from hri_bench.planning.errors import PlannerDivergedError
from hri_bench.planning.human_model import ConstantVelocityModel, HumanModel, PlanContext
from hri_bench.planning.nested import NestedPlanner, PlannerConfig

__all__ = [
    "BestResponse", "ConstantVelocityModel", "HumanModel", "NestedPlanner", "PlanContext",
    "PlannerConfig", "PlannerDivergedError",
]
