"""Black-box model-based learning: an MLP predicting the human's next T controls, planned through by autograd."""

from hri_bench.blackbox.encoding import Encoding
from hri_bench.blackbox.iterative import IterativeLearner, split_budget
from hri_bench.blackbox.learner import BlackBoxLearner
from hri_bench.blackbox.model import NetworkHumanModel
from hri_bench.blackbox.network import Predictor, Standardizer
from hri_bench.blackbox.training import TrainingConfig, loss, train

__all__ = [
    "BlackBoxLearner", "Encoding", "IterativeLearner", "NetworkHumanModel", "Predictor", "Standardizer",
    "TrainingConfig", "loss", "split_budget", "train",
]
