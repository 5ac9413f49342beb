"""panicking: bounded_controls' slower driving plus stopping at once when a vehicle closes in behind.

Paper: "combines the slower speed of the Bounded-Controls modification with an additional heuristic of
stopping immediately if another car is fewer than 2 car-lengths behind." Choices
(conf/human/panicking.yaml):

- otherwise it is the bounded-controls human: the default best response to the robot's plan with
  a_max/2 and omega_max/2;
- "behind": another vehicle (the robot or a truck) whose centre is between 0 and `car_lengths` x
  scenario.car.length behind the human's along the road and within `lateral` across it (in its lane);
- "stopping": the plan is replaced by full braking, a = -`brake`, omega = 0, for the whole horizon (a
  panic brake ignores the human's preference for gentle controls); the rule is re-evaluated every step.

Its true model (oracle, idealized data; `human.model`, closed_loop) is by default its current plan:
the bounded best response to the robot's plan, or the stop if the rule holds now. `model=rollout`
checks the rule at every predicted step on the states the robot's plan leads to (the switch has no
gradient, the best responses between switches do), at ~5x the cost.
"""

from __future__ import annotations

from collections.abc import Mapping

import torch

from hri_bench.humans.base import block, number
from hri_bench.humans.bounded_controls import check_reduced
from hri_bench.humans.closed_loop import ClosedLoopHuman
from hri_bench.registry import register_human
from hri_bench.world.scenario import Scenario, Situation


@register_human("panicking")
class PanickingHuman(ClosedLoopHuman):
    """The bounded-controls human that brakes to a stop while a vehicle is close behind it."""

    def __init__(self, scenario: Scenario, cfg: Mapping, inner_tol: float = 1e-8, inner_max_iter: int = 50) -> None:
        p = block(cfg, "panic")
        self.distance = number(p, "car_lengths", "panic", low=0.0) * scenario.car_length
        self.lateral = number(p, "lateral", "panic", low=0.0)
        self.brake = number(p, "brake", "panic", low=0.0)
        super().__init__(scenario, cfg, inner_tol, inner_max_iter)
        check_reduced(self.reward, scenario, "panicking")

    def panics(self, sit: Situation) -> torch.Tensor:
        """(b,) bool: a vehicle is within the panic distance behind the human, in its lane."""
        others = torch.cat([sit.x_R[:, None, :2], sit.trucks[..., :2]], dim=1)  # (b, 1 + M, 2)
        behind = sit.x_H[:, None, 1] - others[..., 1]
        across = (sit.x_H[:, None, 0] - others[..., 0]).abs()
        return ((behind > 0) & (behind < self.distance) & (across < self.lateral)).any(-1)

    def override(self, sit: Situation, plan: torch.Tensor) -> torch.Tensor:
        stop = torch.zeros_like(plan)
        stop[..., 0] = -self.brake
        return torch.where(self.panics(sit)[:, None, None], stop, plan)
