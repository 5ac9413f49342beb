"""Black-box model-based learning: an MLP predicting the human's next T controls, planned through by autograd.

Bottom up: `encoding` (network inputs/targets from situations), `network` (the MLP and its standardisation),
`training` (Adam on the segments), `model` (the planner-facing human model, compiled kernels), `learner`
(pre-train on isolation data, then rounds of collect -> fit, cached), `iterative` (the round schedule),
and the four learners over them: `mb_off`, `mb_on`, `mb_i`, `mb_n`.
"""

from hri_bench.learners.blackbox.encoding import Encoding
from hri_bench.learners.blackbox.iterative import IterativeLearner, split_budget
from hri_bench.learners.blackbox.learner import BlackBoxLearner
from hri_bench.learners.blackbox.model import NetworkHumanModel
from hri_bench.learners.blackbox.network import Predictor, Standardizer
from hri_bench.learners.blackbox.training import TrainingConfig, loss, train

__all__ = [
    "BlackBoxLearner", "Encoding", "IterativeLearner", "NetworkHumanModel", "Predictor", "Standardizer",
    "TrainingConfig", "loss", "split_budget", "train",
]
