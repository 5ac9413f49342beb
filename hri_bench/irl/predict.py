"""How well best responses under given weights predict the human's executed actions on segments.

For each segment the model's prediction is the best response (Newton from the constant-velocity plan,
the planner's own default warm start for the human) to the robot's executed controls; it is compared
with the human's executed controls: the first action (what the human did next) and all T of them
(the later executed actions come from the human's later replans, so even the true weights do not
predict them exactly).
"""

from __future__ import annotations

from dataclasses import dataclass

import torch

from hri_bench.irl.segments import Segments
from hri_bench.planning.best_response import BestResponse
from hri_bench.world.rewards import LinearReward


@dataclass(frozen=True)
class PredictionError:
    """RMS over segments of the Euclidean (a, omega) error (first action; all T actions), of each control's
    first-action error alone, and the fraction of best responses that converged."""

    first_action_rmse: float
    first_accel_rmse: float
    first_steer_rmse: float
    plan_rmse: float
    converged: float
    segments: int

    def as_dict(self) -> dict[str, float]:
        return dict(self.__dict__)


def prediction_error(reward: LinearReward, seg: Segments, theta: torch.Tensor | None = None,
                     tol: float = 1e-8, max_iter: int = 50) -> PredictionError:
    """Errors of best responses under `theta` (default: the reward's own weights) against seg.u_H."""
    if len(seg) == 0:
        raise ValueError("prediction_error: no segments")
    br = BestResponse(reward, seg.horizon, tol=tol, max_iter=max_iter)
    warm = reward.dynamics.constant_velocity_controls(seg.situation.x_H, seg.horizon)
    with torch.no_grad():
        u = br.solve(seg.situation, seg.u_R, warm, theta)[0]
    err = u - seg.u_H  # (S, T, 2)
    first = err[:, 0]

    def rms(x: torch.Tensor) -> float:
        return float(x.pow(2).mean().sqrt())

    return PredictionError(rms(first) * 2**0.5, rms(first[:, 0]), rms(first[:, 1]), rms(err) * 2**0.5,
                           float(br.last_converged.double().mean()), len(seg))
