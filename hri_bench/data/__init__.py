"""Interaction data: executed time steps of robot and human, collected in batches with the planner."""

from hri_bench.data.collect import COLLECTORS, Collector, collect_episodes
from hri_bench.data.dataset import SCHEMA_VERSION, Dataset, DatasetError

__all__ = ["COLLECTORS", "SCHEMA_VERSION", "Collector", "Dataset", "DatasetError", "collect_episodes"]
