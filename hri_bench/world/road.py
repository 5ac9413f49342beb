"""Three-lane straight road along +y: lane centres, lane edges and road edges (x coordinates)."""

from __future__ import annotations

from dataclasses import dataclass

import torch


@dataclass(frozen=True)
class Road:
    """Lanes of equal width side by side; `centres` are the lane centre lines, left to right."""

    lane_width: float = 0.13
    centres: tuple[float, ...] = (-0.13, 0.0, 0.13)

    def __post_init__(self) -> None:
        if self.lane_width <= 0:
            raise ValueError(f"road.lane_width must be > 0, got {self.lane_width}")
        if len(self.centres) < 1 or list(self.centres) != sorted(self.centres):
            raise ValueError(f"road.centres must be a non-empty increasing list, got {list(self.centres)}")

    @property
    def edges(self) -> tuple[float, ...]:
        """Lane edges, including the two road edges: (-0.195, -0.065, 0.065, 0.195) by default."""
        half = self.lane_width / 2
        return tuple([self.centres[0] - half] + [c + half for c in self.centres])

    @property
    def left(self) -> float:
        return self.edges[0]

    @property
    def right(self) -> float:
        return self.edges[-1]

    def lane_of(self, x: torch.Tensor) -> torch.Tensor:
        """Index of the nearest lane centre for each x (0 = left lane)."""
        centres = torch.tensor(self.centres, dtype=x.dtype)
        return torch.argmin((x[..., None] - centres).abs(), dim=-1)
