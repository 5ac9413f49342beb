"""mb_i: like mb_on, each round mixing in idealized data (the robot planning with the true human model)."""

from __future__ import annotations

from hri_bench.data.dataset import Dataset
from hri_bench.learners.blackbox.iterative import IterativeLearner
from hri_bench.registry import register_learner


@register_learner("mb_i")
class MbI(IterativeLearner):
    """On-policy data plus `schedule.mix` of each round from the oracle policy, from other initial states."""

    extra_source = "idealized"

    def extra(self, k: int, n: int) -> Dataset:
        s = self.setup
        return s.dataset("idealized", n, lambda: s.collector.idealized(n, tag=k), planner=s.settings.planner_config, tag=k)
