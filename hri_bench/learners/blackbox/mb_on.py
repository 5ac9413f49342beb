"""mb_on: the black box trained iteratively on its own on-policy data (fit, plan with it against the human, refit)."""

from __future__ import annotations

from hri_bench.learners.blackbox.iterative import IterativeLearner
from hri_bench.registry import register_learner


@register_learner("mb_on")
class MbOn(IterativeLearner):
    """Rounds of: collect on-policy with the current network, add to the data, fit (schedule in the config)."""
