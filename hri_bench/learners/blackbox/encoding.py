"""The black box's input vector f(H_R, H_H, x_R, x_H, u_R) and its target u_H, from a Situation or a Dataset.

One raw input row is, in this order (``Encoding.names`` spells it out):

- 8 state quantities: for each car its lateral position x (the road is fixed in x, so x says which lane
  and how far off-centre), speed v and heading relative to straight up the road (alpha - pi/2); then the
  robot's position relative to the human's (dx, dy). Absolute y is left out: the road is the same
  everywhere along it, so only the gap matters.
- the last K executed control pairs (a_R, omega_R, a_H, omega_H), oldest first, zero before the episode began
  (H_R and H_H: the paper's state-action histories; the past states follow from the current state and
  these controls, so only controls are fed);
- K flags, 1 where that history step exists (t >= K - j), so that "before the episode" and "coasted at
  a = omega = 0" are told apart;
- the robot's plan u_R (T x 2), flattened.

The target is the human's next T executed controls (T x 2), flattened. The trucks are not an input: the
paper's f takes the two cars' histories, states and the robot plan only, and the isolation data has no
trucks to encode.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import torch

from hri_bench.data.dataset import Dataset
from hri_bench.world.dynamics import DTYPE
from hri_bench.world.scenario import Situation

STATE_NAMES = ("x_H", "v_H", "heading_H", "x_R", "v_R", "heading_R", "dx", "dy")


@dataclass(frozen=True)
class Encoding:
    """Input layout for a history of `history` (K) steps and a plan horizon `horizon` (T)."""

    history: int
    horizon: int

    def __post_init__(self) -> None:
        if self.history < 0:
            raise ValueError(f"learner.network.history must be >= 0, got {self.history}")
        if self.horizon < 1:
            raise ValueError(f"black-box horizon must be >= 1, got {self.horizon}")

    @property
    def size(self) -> int:
        """Length of one raw input row."""
        return len(STATE_NAMES) + 5 * self.history + 2 * self.horizon

    @property
    def output_size(self) -> int:
        return 2 * self.horizon

    @property
    def names(self) -> list[str]:
        """Name of each input column (for inspection and tests)."""
        K, T = self.history, self.horizon
        past = [f"{c}[t-{K - j}]" for j in range(K) for c in ("a_R", "omega_R", "a_H", "omega_H")]
        valid = [f"valid[t-{K - j}]" for j in range(K)]
        plan = [f"{c}_R[t+{k}]" for k in range(T) for c in ("a", "omega")]
        return [*STATE_NAMES, *past, *valid, *plan]

    def inputs(self, x_R: torch.Tensor, x_H: torch.Tensor, past: torch.Tensor, valid: torch.Tensor,
               u_R: torch.Tensor) -> torch.Tensor:
        """Raw inputs (B, size) from states (B, 4), past controls (B, K, 4), flags (B, K), plans (B, T, 2)."""
        if u_R.shape[-2:] != (self.horizon, 2):
            raise ValueError(f"black-box model: robot plan of shape {tuple(u_R.shape)}, expected (B, {self.horizon}, 2)")
        up = math.pi / 2
        state = torch.stack([x_H[:, 0], x_H[:, 2], x_H[:, 3] - up, x_R[:, 0], x_R[:, 2], x_R[:, 3] - up,
                             x_R[:, 0] - x_H[:, 0], x_R[:, 1] - x_H[:, 1]], dim=-1)
        B = state.shape[0]
        return torch.cat([state, past.reshape(B, -1), valid.to(state.dtype), u_R.reshape(B, -1)], dim=-1)

    def from_situation(self, sit: Situation, u_R: torch.Tensor) -> torch.Tensor:
        """Raw inputs at planning time: states and executed history of `sit`, candidate plans u_R (B, T, 2)."""
        t = 0 if sit.history is None else sit.history.shape[1]  # steps executed so far (lock step: one t)
        valid = (torch.arange(self.history) >= self.history - t).expand(sit.batch, -1)
        return self.inputs(sit.x_R, sit.x_H, sit.past(self.history), valid, u_R)

    def from_dataset(self, ds: Dataset) -> tuple[torch.Tensor, torch.Tensor]:
        """Training pairs of one dataset: (inputs (N, size), targets (N, 2T)) for every full T-step segment.

        The robot-plan input of row i is the robot's next T *executed* controls and the target the human's
        next T executed controls (the data holds actions, never plans).
        """
        T, K = self.horizon, self.history
        rows = ds.segment_starts(T)
        if len(rows) == 0:
            return torch.zeros(0, self.size, dtype=DTYPE), torch.zeros(0, self.output_size, dtype=DTYPE)

        def tensor(a: np.ndarray) -> torch.Tensor:
            return torch.as_tensor(np.asarray(a, dtype=np.float64), dtype=DTYPE)

        past = np.concatenate([ds.history(rows, K, "u_R"), ds.history(rows, K, "u_H")], axis=-1)
        valid = ds.t[rows][:, None] - K + np.arange(K)[None, :] >= 0
        x = self.inputs(tensor(ds.x_R[rows]), tensor(ds.x_H[rows]), tensor(past), tensor(valid),
                        tensor(ds.window(rows, T, "u_R")))
        y = tensor(ds.window(rows, T, "u_H")).reshape(len(rows), -1)
        return x, y

    def from_datasets(self, parts: list[Dataset]) -> tuple[torch.Tensor, torch.Tensor]:
        """Training pairs of several datasets (each cut into segments on its own, then stacked)."""
        pairs = [self.from_dataset(p) for p in parts]
        if not pairs:
            return self.from_dataset(Dataset.empty())
        return torch.cat([p[0] for p in pairs]), torch.cat([p[1] for p in pairs])
