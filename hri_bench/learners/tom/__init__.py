"""Theory of mind: IRL of the human's reward weights (`hri_bench.irl` as the library), then nested planning
against the human's best responses under them (`model`: the ToM human model; `learner`: the `tom` learner)."""

from hri_bench.learners.tom.learner import ToM, ToMSettings
from hri_bench.learners.tom.model import TOM_FEATURES, tom_model, tom_reward

__all__ = ["TOM_FEATURES", "ToM", "ToMSettings", "tom_model", "tom_reward"]
