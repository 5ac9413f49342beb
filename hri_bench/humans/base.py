"""Interface of a ground-truth human simulator."""

from __future__ import annotations

from abc import ABC, abstractmethod

import torch

from hri_bench.planning.human_model import HumanModel
from hri_bench.world.scenario import Situation


class HumanSimulator(ABC):
    """A simulated human driver: reacts to the robot's plan with a T-step plan and executes its first step."""

    horizon: int

    @abstractmethod
    def act(self, sit: Situation, u_R: torch.Tensor, warm_H: torch.Tensor) -> torch.Tensor:
        """The human's plans (B, T, 2) given the robot's plans u_R (B, T_R, 2); warm_H is its last plan, shifted."""

    def true_model(self) -> HumanModel | None:
        """The human's own model, for the oracle and idealized data (None where it is a heuristic)."""
        return None
