"""obstructed_view: cars outside a double cone along the human's heading are hidden from the human.

Paper: "we hide cars that are not in a double-cone from the human, with a vertex angle of 45 degrees" (the
front and back view through windscreen and mirror). Choices made here (conf/human/obstructed_view.yaml):

- the cone is taken per planned step, with its vertex where the human's *current motion* (its speed and
  heading now, kept constant) takes it at that step and its axis along the current heading; a car at
  angle theta from the axis is seen with weight ``sigmoid(sharpness * (cos^2 theta - cos^2(vertex/2)))``:
  cos^2 makes the cone double (front and back), and the smooth mask keeps the reward continuous as a car
  crosses the cone's edge;
- the cone does not follow the human's *planned* trajectory: a cone that turns with the planned heading
  lets the human steer to hide a car it would rather not see, which makes its best response multimodal.
  Measured with such a cone: the oracle's prediction and the human landed in different local optima
  (errors up to 1.8 in the first control) and the oracle collided in 2 of 6 test episodes. With the cone
  on the current motion the mask depends on the state and the robot's plan only, and the human's problem
  has the default human's structure;
- the mask multiplies the hidden car's car-proximity Gaussian, so a hidden car is absent from the reward;
- trucks are not hidden: the paper hides cars, and the trucks ahead in the middle lane sit inside the
  human's front cone whenever they are close enough to matter.

The human is still an optimiser of the robot's plan: its true model is its own best response.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import torch

from hri_bench.humans.base import block, number
from hri_bench.humans.default import DefaultHuman, human_reward
from hri_bench.registry import register_human
from hri_bench.world.rewards import LinearReward
from hri_bench.world.scenario import Scenario

EPS = 1e-3  # distance regularising cos^2 theta at a car on top of the human (it is then hidden, not NaN)


def cone_mask(position: torch.Tensor, heading: torch.Tensor, others: torch.Tensor, half_angle: float,
              sharpness: float) -> torch.Tensor:
    """Visibility (..., K) of cars at `others` (..., K, 2) from `position` (..., 2) facing `heading` (...)."""
    d = others - position[..., None, :]
    axis = torch.stack([torch.cos(heading), torch.sin(heading)], dim=-1)[..., None, :]
    cos2 = (d * axis).sum(-1) ** 2 / ((d * d).sum(-1) + EPS**2)
    return torch.sigmoid(sharpness * (cos2 - math.cos(half_angle) ** 2))


class ObstructedViewReward(LinearReward):
    """The human's reward with other cars masked, at each planned step, by the cone on its current motion."""

    def __init__(self, *args, half_angle: float, sharpness: float, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self.half_angle, self.sharpness = half_angle, sharpness

    def visibility(self, x0: torch.Tensor, traj: torch.Tensor, others: torch.Tensor | None) -> torch.Tensor | None:
        if others is None:
            return None
        T = traj.shape[-2]
        ahead = self.dynamics.rollout(x0, self.dynamics.constant_velocity_controls(x0, T))  # (..., T, 4), not in u
        return cone_mask(ahead[..., :2], ahead[..., 3], others, self.half_angle, self.sharpness)


@register_human("obstructed_view")
class ObstructedViewHuman(DefaultHuman):
    """The default human that sees other cars only inside its double view cone."""

    def make_reward(self, scenario: Scenario, cfg: Mapping) -> LinearReward:
        view = block(cfg, "view")
        vertex = number(view, "vertex_angle_deg", "view", low=0.0)
        if vertex >= 180.0:
            raise ValueError(f"human.view.vertex_angle_deg must be < 180, got {vertex}")
        self.half_angle = math.radians(vertex) / 2
        self.sharpness = number(view, "sharpness", "view", low=0.0)
        return human_reward(scenario, cfg["weights"], cfg.get("features") or {}, ObstructedViewReward,
                            half_angle=self.half_angle, sharpness=self.sharpness)
