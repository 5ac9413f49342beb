"""What a policy sees and does in the merge task, shared by the env and the evaluation robot.

Observation (float32), translation-invariant along the road (the robot's y is dropped, everything else is
relative to it), positions divided by `position_scale` (one lane width by default) so entries are O(1):

    robot   x_R / s,  v_R,  alpha_R - pi/2
    human   (x_H - x_R) / s,  (y_H - y_R) / s,  v_H,  alpha_H - pi/2
    truck m (x_m - x_R) / s,  (y_m - y_R) / s,  v_m            for each truck of the scenario

No time index: the task's rewards do not depend on time, and SB3 bootstraps the value at the time limit
(``TimeLimit.truncated``), so a stationary policy is enough (the planners are stationary too).

Action: a Box [-1, 1]^2 (SB3 prefers it) mapped to controls (a, omega) = action * `action_scale`; by
default the scale is the control bounds (a_max, w_max) of the scenario's features. Actions outside the box
are clipped to it, as SB3 clips the samples of a Box policy.

Plan the human sees: the action as the first control, then constant-velocity controls from the post-action
state (the car keeps the speed and heading it reached: a = friction v_1, omega = 0) for the rest of the
horizon. This is our reading of the paper's "a robot plan that was generated assuming the person continues
at a constant velocity for the rest of the planning horizon": a policy outputs one control, so the rest of
the plan is an extrapolation, and the constant-velocity one is the only one the paper names.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import torch
from gymnasium import spaces

from hri_bench.world.dynamics import DTYPE, Dynamics
from hri_bench.world.scenario import Situation

ROBOT_DIM, HUMAN_DIM, TRUCK_DIM = 3, 4, 3
OBS_BOUND = 100.0  # a generous finite box (gymnasium warns on infinite bounds); observations are never clipped


@dataclass(frozen=True)
class Encoding:
    """Observation and action encoding of a scenario with `n_trucks` trucks, and the plan built from an action."""

    n_trucks: int
    horizon: int = 5
    position_scale: float = 0.13
    action_scale: tuple[float, float] = (1.0, 1.0)

    def __post_init__(self) -> None:
        if self.horizon < 1:
            raise ValueError(f"env horizon (robot plan length) must be >= 1, got {self.horizon}")
        if not (math.isfinite(self.position_scale) and self.position_scale > 0):
            raise ValueError(f"env.position_scale must be a finite number > 0, got {self.position_scale!r}")
        if len(self.action_scale) != 2 or not all(math.isfinite(s) and s > 0 for s in self.action_scale):
            raise ValueError(f"env.action_scale must be two finite numbers > 0 (a, omega), got {list(self.action_scale)}")

    @property
    def obs_dim(self) -> int:
        return ROBOT_DIM + HUMAN_DIM + TRUCK_DIM * self.n_trucks

    def observation_space(self) -> spaces.Box:
        return spaces.Box(-OBS_BOUND, OBS_BOUND, shape=(self.obs_dim,), dtype=np.float32)

    def action_space(self) -> spaces.Box:
        return spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float32)

    def observe(self, sit: Situation) -> np.ndarray:
        """Observations (B, obs_dim) float32 of a batch of situations."""
        s, up = self.position_scale, math.pi / 2
        x_R, x_H, tr = sit.x_R, sit.x_H, sit.trucks
        robot = torch.stack([x_R[:, 0] / s, x_R[:, 2], x_R[:, 3] - up], -1)
        human = torch.stack([(x_H[:, 0] - x_R[:, 0]) / s, (x_H[:, 1] - x_R[:, 1]) / s, x_H[:, 2], x_H[:, 3] - up], -1)
        trucks = torch.stack([(tr[..., 0] - x_R[:, None, 0]) / s, (tr[..., 1] - x_R[:, None, 1]) / s, tr[..., 2]], -1)
        obs = torch.cat([robot, human, trucks.reshape(sit.batch, -1)], dim=-1)
        return obs.detach().numpy().astype(np.float32)

    def controls(self, actions: np.ndarray | torch.Tensor) -> torch.Tensor:
        """Controls (B, 2) float64 of actions (B, 2) in [-1, 1] (clipped to it)."""
        a = torch.as_tensor(np.asarray(actions, dtype=np.float64), dtype=DTYPE)
        if a.dim() != 2 or a.shape[-1] != 2:
            raise ValueError(f"actions must have shape (batch, 2), got {tuple(a.shape)}")
        if not torch.isfinite(a).all():
            raise ValueError("actions must be finite numbers")
        return a.clamp(-1.0, 1.0) * torch.tensor(self.action_scale, dtype=DTYPE)

    def plan(self, dynamics: Dynamics, x_R: torch.Tensor, controls: torch.Tensor) -> torch.Tensor:
        """The robot plan (B, horizon, 2) the human sees: `controls` first, then constant velocity."""
        first = controls[:, None, :]
        if self.horizon == 1:
            return first
        after = dynamics.step(x_R, controls)
        return torch.cat([first, dynamics.constant_velocity_controls(after, self.horizon - 1)], dim=1)
