"""The iterative black-box learners' schedule: n_samples split over rounds, each round collect on-policy (+ mix) -> fit.

Round k spends its share n_k of the budget: n_k * (1 - mix) steps with the robot planning through the
current network against the true human (on-policy), and n_k * mix steps from the learner's other source
(`extra`: idealized for mb_i, unmodified-model planning for mb_n; mb_on has none). Integer splits use
the largest-remainder rule, so the rounds and sources sum to exactly n_samples.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

from hri_bench.data.dataset import Dataset
from hri_bench.learners.base import TrialSetup
from hri_bench.learners.blackbox.learner import BlackBoxLearner
from hri_bench.planning.human_model import HumanModel
from hri_bench.validation import integer, known_keys, number


def split_budget(n: int, fractions: Sequence[float]) -> list[int]:
    """Non-negative integers summing to n, proportional to `fractions` (largest remainder; ties to the first)."""
    if n < 0:
        raise ValueError(f"budget must be >= 0, got {n}")
    total = float(sum(fractions))
    if not fractions or total <= 0 or any(f < 0 for f in fractions):
        raise ValueError(f"budget fractions must be non-negative with a positive sum, got {list(fractions)}")
    exact = [n * f / total for f in fractions]
    parts = [math.floor(e) for e in exact]
    by_remainder = sorted(range(len(exact)), key=lambda i: (-(exact[i] - parts[i]), i))
    for i in by_remainder[: n - sum(parts)]:
        parts[i] += 1
    return parts


class IterativeLearner(BlackBoxLearner):
    """mb_on and its mixes: `learner.schedule` = iterations, fractions (null: equal), mix (where there is an extra)."""

    extra_source: str | None = None  # name of the mixed-in data source; None: on-policy only

    def __init__(self, cfg: Mapping, setup: TrialSetup) -> None:
        super().__init__(cfg, setup)
        sched = cfg["schedule"]
        known_keys(sched, {"iterations", "fractions"} | ({"mix"} if self.extra_source else set()), "learner.schedule")
        it = sched["iterations"]
        integer(1)("learner.schedule.iterations", it)
        fr = sched.get("fractions")
        if fr is None:
            fr = [1.0] * it  # equal shares (split_budget normalises)
        elif (not isinstance(fr, list | tuple) or len(fr) != it
              or not all(isinstance(f, int | float) and not isinstance(f, bool) and f >= 0 for f in fr)
              or not math.isclose(sum(fr), 1.0, rel_tol=0, abs_tol=1e-6)):
            raise ValueError(f"learner.schedule.fractions must be null or {it} numbers >= 0 summing to 1, got {fr!r}")
        self.fractions = [float(f) for f in fr]
        mix = sched.get("mix", 0.0)
        number(0, 1)("learner.schedule.mix", mix)
        self.mix = float(mix)

    def budgets(self) -> list[int]:
        return split_budget(self.setup.n_samples, self.fractions)

    def sources(self, n: int) -> tuple[int, int]:
        """A round's budget split into (on-policy steps, extra-source steps)."""
        on, extra = split_budget(n, [1.0 - self.mix, self.mix]) if self.mix > 0 else (n, 0)
        return on, extra

    def collect(self, k: int, n: int, model: HumanModel) -> list[Dataset]:
        n_on, n_extra = self.sources(n)
        parts = []
        if n_on:
            parts.append(self.setup.collector.on_policy(model, n_on, tag=k))
        if n_extra:
            parts.append(self.extra(k, n_extra))
        return parts

    def extra(self, k: int, n: int) -> Dataset:
        """Round k's n steps from the mixed-in source (learners with `extra_source` override this)."""
        raise NotImplementedError(f"{type(self).__name__} mixes in no other data source")
