"""mb_off: the black box fitted once on off-policy data (the robot keeps a constant velocity near the human)."""

from __future__ import annotations

from hri_bench.data.dataset import Dataset
from hri_bench.learners.blackbox.learner import BlackBoxLearner
from hri_bench.planning.human_model import HumanModel
from hri_bench.registry import register_learner


@register_learner("mb_off")
class MbOff(BlackBoxLearner):
    """Pre-train on isolation data, then one fit on n_samples off-policy steps (the same data tom sees)."""

    def budgets(self) -> list[int]:
        return [self.setup.n_samples]

    def collect(self, k: int, n: int, model: HumanModel) -> list[Dataset]:
        s = self.setup
        return [s.dataset("off_policy", n, lambda: s.collector.off_policy(n))]
