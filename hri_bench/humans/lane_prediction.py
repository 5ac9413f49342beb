"""lane_prediction: a conservative human who no longer sees the robot's plan and swerves out of its lane
when the robot angles itself toward that lane.

Paper: "This simulator swerves out of the current lane if the robot angles itself slightly towards said
lane ... this no longer matches our ToM's assumption that the human gets access to the robot's plan."
Choices (conf/human/lane_prediction.yaml):

- the human predicts the robot by extrapolating its current speed and heading (constant velocity) over
  its horizon, and best-responds to that with the default reward;
- swerve rule: when the robot is in another lane, within `window` along the road, and its heading points
  toward the human's lane by more than `threshold` (rad), the human's reward gains
  ``-weight * gate * (x - x_target)^2`` per step, pulling it to the neighbouring lane away from the robot
  (or, with no lane on that side, the other neighbour: the lane the robot is leaving);
  ``gate = sigmoid(sharpness * (angle - threshold))`` is smooth in the robot's heading;
- the rule is stateless: it is re-evaluated every step. Once the human's centre crosses into the new
  lane that lane is its own, so the swerve completes under normal lane keeping.

This is a model of the human (it sees only the situation), so the oracle and idealized data use it
(`human.model`, closed_loop): by default its current plan, which no robot plan changes (the robot
influences it only through its state, at the next step); `model=rollout` predicts its closed loop along
the robot's plan instead, differentiable in the robot's heading through the gate, at ~30x the cost.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import torch

from hri_bench.humans.base import block, number
from hri_bench.humans.closed_loop import Bonus, ClosedLoopHuman
from hri_bench.registry import register_human
from hri_bench.world.dynamics import DTYPE
from hri_bench.world.scenario import Scenario, Situation


@register_human("lane_prediction")
class LanePredictionHuman(ClosedLoopHuman):
    """Best response to a constant-velocity robot, plus a pull to the next lane when the robot angles in."""

    def __init__(self, scenario: Scenario, cfg: Mapping, inner_tol: float = 1e-8, inner_max_iter: int = 50) -> None:
        s = block(cfg, "swerve")
        self.threshold = number(s, "threshold", "swerve", low=0.0, strict=False)
        self.sharpness = number(s, "sharpness", "swerve", low=0.0)
        self.window = number(s, "window", "swerve", low=0.0)
        self.weight = number(s, "weight", "swerve", low=0.0)
        super().__init__(scenario, cfg, inner_tol, inner_max_iter)

    def observed_robot(self, sit: Situation, u_R: torch.Tensor) -> torch.Tensor:
        """The robot extrapolated at its current speed and heading (the human does not get its plan)."""
        dyn = self.scenario.dynamics
        return dyn.rollout(sit.x_R, dyn.constant_velocity_controls(sit.x_R, self.horizon))[..., None, :2]

    def swerve(self, sit: Situation) -> tuple[torch.Tensor, torch.Tensor]:
        """Gate (b,) of the swerve rule and target lane centre x (b,) in situation `sit`."""
        road = self.scenario.road
        centres = torch.tensor(road.centres, dtype=DTYPE)
        lane_H, lane_R = road.lane_of(sit.x_H[:, 0]), road.lane_of(sit.x_R[:, 0])
        side = torch.sign(sit.x_R[:, 0] - sit.x_H[:, 0])  # +1: robot to the human's right
        toward = (sit.x_R[:, 3] - math.pi / 2) * side  # heading deviation toward the human's side (left is +)
        near = (lane_R != lane_H) & ((sit.x_R[:, 1] - sit.x_H[:, 1]).abs() < self.window)
        gate = torch.sigmoid(self.sharpness * (toward - self.threshold)) * near
        away = lane_H - side.long()  # the neighbour lane away from the robot ...
        target = torch.where((away >= 0) & (away < len(centres)), away, lane_H + side.long())  # ... or the other
        return gate, centres[target.clamp(0, len(centres) - 1)]

    def aux(self, sit: Situation) -> torch.Tensor:
        return torch.stack(self.swerve(sit), dim=-1)

    def bonus_term(self) -> Bonus:
        weight = self.weight

        def pull(traj: torch.Tensor, aux: torch.Tensor) -> torch.Tensor:
            return -weight * aux[:, None, 0] * (traj[..., 0] - aux[:, None, 1]) ** 2

        return pull
