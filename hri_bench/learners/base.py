"""Common base of learners: built from config, `fit` returns the robot that runs the test episodes."""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Mapping
from dataclasses import dataclass

from hri_bench.humans.base import HumanSimulator
from hri_bench.planning.nested import NestedPlanner
from hri_bench.robots import Robot
from hri_bench.world.scenario import Scenario


@dataclass
class TrialSetup:
    """What a learner may use: the task, the planner, the ground-truth human (for data), budget and seed."""

    scenario: Scenario
    planner: NestedPlanner
    human: HumanSimulator
    n_samples: int
    seed: int


class Learner(ABC):
    """Turns up to `n_samples` executed interaction steps with the human into a robot policy."""

    def __init__(self, cfg: Mapping, setup: TrialSetup) -> None:
        self.cfg, self.setup = cfg, setup

    @abstractmethod
    def fit(self) -> Robot:
        """Collect data within the budget, train, and return the robot to evaluate."""

    def logged_params(self) -> dict[str, float]:
        """Learned quantities worth logging (e.g. IRL weights); none by default."""
        return {}
