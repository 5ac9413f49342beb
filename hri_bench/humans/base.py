"""Interface of a ground-truth human simulator, and the config checks its plugins share."""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from collections.abc import Mapping
from typing import Any

import torch

from hri_bench.planning.human_model import HumanModel
from hri_bench.world.dynamics import Dynamics
from hri_bench.world.scenario import Situation


class HumanSimulator(ABC):
    """A simulated human driver: reacts to the robot's plan with a T-step plan and executes its first step.

    `solves` / `unconverged` count the ground-truth human's own best responses (not those its true model
    makes for a planner); trial.py logs their ratio.
    """

    horizon: int
    solves: int = 0
    unconverged: int = 0
    first_warm: str = "constant_velocity"  # planner.first_human_warm (set by registry.build_human)

    @abstractmethod
    def act(self, sit: Situation, u_R: torch.Tensor, warm_H: torch.Tensor) -> torch.Tensor:
        """The human's plans (B, T, 2) given the robot's plans u_R (B, T_R, 2); warm_H is its last plan, shifted."""

    def initial_warm(self, sit: Situation, dynamics: Dynamics) -> torch.Tensor:
        """The warm start (B, T, 2) of the human's solve at an episode's first step (`first_warm`): its
        constant-velocity plan, or its plan if the robot kept its velocity (solved from constant velocity, not
        counted in `solves`). The planner's models start from the same (NestedPlanner.first_warm_H)."""
        cv = dynamics.constant_velocity_controls(sit.x_H, self.horizon)
        if self.first_warm == "constant_velocity":
            return cv
        solves, unconverged = self.solves, self.unconverged
        keep = self.act(sit, dynamics.constant_velocity_controls(sit.x_R, self.horizon), cv).detach()
        self.solves, self.unconverged = solves, unconverged
        return keep

    def true_model(self) -> HumanModel | None:
        """The human's own model, for the oracle and idealized data (None where it is a heuristic)."""
        return None

    def count(self, converged: torch.Tensor) -> None:
        """Record one batch of the human's own solves (converged: (B,) bool)."""
        self.solves += int(converged.numel())
        self.unconverged += int((~converged).sum())


def block(cfg: Mapping, key: str) -> Mapping[str, Any]:
    """The mapping `human.<key>` of a modified human's config; missing -> a one-line error naming it."""
    value = cfg.get(key)
    if not isinstance(value, Mapping):
        raise ValueError(f"human.{key} must be a mapping of this human's parameters, got {value!r}")
    return value


def number(cfg: Mapping, key: str, where: str, low: float | None = None, strict: bool = True) -> float:
    """A finite number `cfg[key]` (optionally > low, or >= low if not strict); else a one-line error."""
    v = cfg.get(key)
    if not isinstance(v, int | float) or isinstance(v, bool) or not math.isfinite(v):
        raise ValueError(f"human.{where}.{key} must be a finite number, got {v!r}")
    if low is not None and (v <= low if strict else v < low):
        raise ValueError(f"human.{where}.{key} must be {'>' if strict else '>='} {low}, got {v}")
    return float(v)
