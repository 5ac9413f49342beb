"""The merge world: car dynamics, road, features, linear rewards and scenarios (all batched, float64)."""

from hri_bench.world.dynamics import DTYPE, Dynamics
from hri_bench.world.features import FeatureParams, car_features
from hri_bench.world.road import Road
from hri_bench.world.scenario import Scenario, Situation

__all__ = ["DTYPE", "Dynamics", "FeatureParams", "Road", "Scenario", "Situation", "car_features"]
