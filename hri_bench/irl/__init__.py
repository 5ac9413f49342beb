"""Inverse optimal control of the human's reward weights (ToM): CIOC with locally optimal examples.

`segments` cuts T-step demonstrations out of a Dataset of executed steps, `derivatives` precomputes each
segment's feature gradients and Hessians in the human's controls once, `objective` is the Laplace
approximation of the max-ent likelihood (cheap in theta after that precomputation), `fit` maximises it,
and `predict` measures how well best responses under given weights predict the executed actions.
"""

from hri_bench.irl.derivatives import FeatureDerivatives, feature_derivatives
from hri_bench.irl.errors import IRLError
from hri_bench.irl.fit import FitResult, IRLConfig, Posterior, fit_weights
from hri_bench.irl.objective import LaplaceObjective
from hri_bench.irl.prior import ShapePrior
from hri_bench.irl.segments import Segments, cut_segments

__all__ = [
    "FeatureDerivatives", "FitResult", "IRLConfig", "IRLError", "LaplaceObjective", "Posterior", "Segments", "ShapePrior",
    "cut_segments", "feature_derivatives", "fit_weights",
]
