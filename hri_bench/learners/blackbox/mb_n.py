"""mb_n: like mb_i, but the mixed-in data come from the robot planning with the *unmodified* (default) human's
model while the trial's (possibly modified) human answers (the paper's simmods "MB-N")."""

from __future__ import annotations

from collections.abc import Mapping

from hri_bench.data.dataset import Dataset
from hri_bench.learners.base import TrialSetup
from hri_bench.learners.blackbox.iterative import IterativeLearner
from hri_bench.planning.human_model import HumanModel
from hri_bench.registry import build_human, register_learner
from hri_bench.settings import HumanSettings


@register_learner("mb_n")
class MbN(IterativeLearner):
    """The unmodified human is `learner.unmodified` (the default human's config, composed in by Hydra)."""

    extra_source = "unmodified"

    def __init__(self, cfg: Mapping, setup: TrialSetup) -> None:
        super().__init__(cfg, setup)
        self.unmodified = HumanSettings.from_config(cfg["unmodified"])
        self._model: HumanModel | None = None  # the unmodified human's model, built on first use

    def unmodified_model(self) -> HumanModel:
        """The unmodified human's own model (built once, on first use)."""
        if self._model is None:
            s, p = self.setup, self.setup.planner.cfg
            human = build_human(s.scenario, self.unmodified.config, p.inner_tol, p.inner_max_iter)
            model = human.true_model()
            if model is None:
                raise ValueError(f"learner.unmodified: human {self.unmodified.name!r} has no model to plan with")
            self._model = model
        return self._model

    def extra(self, k: int, n: int) -> Dataset:
        s = self.setup
        return s.dataset("unmodified", n, lambda: s.collector.unmodified(self.unmodified_model(), n, tag=k),
                         planner=s.settings.planner_config, unmodified=self.unmodified.config, tag=k)
