"""T-step demonstrations cut from executed steps: what the human did and what it was responding to.

A segment starting at row i of a Dataset holds the human's executed controls of rows i..i+T-1 (the
demonstration, treated as a locally optimal T-step plan), the states of both cars and the trucks at row
i, and the robot's executed controls over the same rows, held fixed as "the robot plan" the human
responds to. Only rows of one episode with consecutive time indices form a segment.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch

from hri_bench.data.dataset import Dataset
from hri_bench.irl.errors import IRLError
from hri_bench.world.dynamics import DTYPE
from hri_bench.world.scenario import Situation


@dataclass(frozen=True)
class Segments:
    """S segments: situation at the first row (x_R, x_H (S, 4), trucks (S, M, 3)); u_R, u_H (S, T, 2)."""

    situation: Situation
    u_R: torch.Tensor
    u_H: torch.Tensor
    rows: np.ndarray  # (S,) first dataset row of each segment

    def __len__(self) -> int:
        return self.u_H.shape[0]

    @property
    def horizon(self) -> int:
        return self.u_H.shape[1]

    def index(self, idx: torch.Tensor | slice) -> Segments:
        rows = self.rows[idx.numpy() if isinstance(idx, torch.Tensor) else idx]
        return Segments(self.situation.index(idx), self.u_R[idx], self.u_H[idx], rows)


def cut_segments(data: Dataset, horizon: int, stride: int = 1) -> Segments:
    """Segments of `horizon` consecutive steps of one episode, starting where t % stride == 0.

    stride 1 uses every full window (overlapping segments: each executed action enters up to T of
    them); stride T gives the original simulator's non-overlapping windows.
    """
    if horizon < 1 or stride < 1:
        raise IRLError(f"IRL segments need horizon >= 1 and stride >= 1, got horizon={horizon}, stride={stride}")
    starts = data.segment_starts(horizon)
    starts = starts[data.t[starts] % stride == 0]

    def tensor(a: np.ndarray) -> torch.Tensor:
        return torch.as_tensor(np.ascontiguousarray(a), dtype=DTYPE)

    sit = Situation(tensor(data.x_R[starts]), tensor(data.x_H[starts]), tensor(data.trucks[starts]))
    return Segments(sit, tensor(data.window(starts, horizon, "u_R")), tensor(data.window(starts, horizon, "u_H")),
                    starts)
