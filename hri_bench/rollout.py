"""The task's time step, and test episodes made of it: the one place the world is stepped.

A step shows the robot's plan to the ground-truth human, who best-responds (one solver call for the whole
batch); both cars execute their first control; the robot's reward is `scenario.robot_reward.per_step` of the
executed step. Test episodes, every data collector (through `run_episodes`) and the gymnasium env (envs/core.py)
all use `step`, so an env return and a test reward of the same start and controls are the same number.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch
from tqdm.auto import tqdm

from hri_bench.humans.base import HumanSimulator
from hri_bench.robots import Robot
from hri_bench.world.dynamics import shift
from hri_bench.world.scenario import Scenario, Situation


@dataclass
class Step:
    """What one step did (B members)."""

    next: Situation
    u_H: torch.Tensor  # (B, T_H, 2) the human's plan; its first control was executed
    reward: torch.Tensor  # (B,) the robot's reward of the executed step


def step(scenario: Scenario, human: HumanSimulator, sit: Situation, u_R: torch.Tensor, warm_H: torch.Tensor,
         history: bool = True) -> Step:
    """One step from `sit` with the robot's plans u_R (B, T, 2); the human starts its solve from `warm_H`.

    With `history` the executed controls are appended to the situation's history (what black-box models
    read); the env keeps none, since its members reset at different times.
    """
    dyn = scenario.dynamics
    u_H = human.act(sit, u_R, warm_H).detach()
    x_R, x_H = dyn.step(sit.x_R, u_R[:, 0]), dyn.step(sit.x_H, u_H[:, 0])
    executed = torch.cat([u_R[:, 0], u_H[:, 0]], dim=-1) if history else None
    nxt = sit.advance(x_R, x_H, dyn.dt, executed)
    r = scenario.robot_reward.per_step(sit.x_R, u_R[:, :1], x_H[:, None, None, :2], nxt.trucks[:, None, :, :2])[:, 0]
    return Step(nxt, u_H, r)


@dataclass
class Episodes:
    """Trajectories of a batch of episodes (numpy, for logging and plots)."""

    robot: np.ndarray  # (B, steps + 1, 4)
    human: np.ndarray  # (B, steps + 1, 4)
    trucks: np.ndarray  # (B, steps + 1, M, 3)
    u_R: np.ndarray  # (B, steps, 2) executed robot controls
    u_H: np.ndarray  # (B, steps, 2) executed human controls
    rewards: np.ndarray  # (B, steps) robot reward per executed step
    planned_R: np.ndarray  # (B, steps, T, 2) robot plans the human saw
    predicted_H: np.ndarray | None  # (B, steps, T, 2) the robot's predictions of the human, where it has a model


def run_episodes(scenario: Scenario, robot: Robot, human: HumanSimulator, start: Situation,
                 steps: int | None = None, progress: bool = False) -> Episodes:
    """Run len(start) episodes of `steps` (default: scenario.episode_steps) steps in lock step (one planner
    call per time step for the whole batch); the human's first warm start is `human.initial_warm`."""
    steps = scenario.episode_steps if steps is None else steps
    robot.reset(start.batch)
    sit = start
    warm_H = human.initial_warm(sit, scenario.dynamics)
    xs_R, xs_H, trucks = [sit.x_R], [sit.x_H], [sit.trucks]
    us_R, us_H, rewards, plans, preds = [], [], [], [], []
    for _ in tqdm(range(steps), desc="episode steps", disable=not progress, leave=False):
        u_R = robot.act(sit).detach()
        done = step(scenario, human, sit, u_R, warm_H)
        warm_H = shift(done.u_H)
        xs_R.append(done.next.x_R), xs_H.append(done.next.x_H), trucks.append(done.next.trucks)
        us_R.append(u_R[:, 0]), us_H.append(done.u_H[:, 0]), rewards.append(done.reward), plans.append(u_R)
        pred = getattr(robot, "last_prediction", None)
        preds.append(pred if pred is not None else torch.full_like(u_R, float("nan")))
        sit = done.next

    def np_stack(xs: list[torch.Tensor]) -> np.ndarray:
        return torch.stack(xs, dim=1).detach().numpy()

    pred_arr = np_stack(preds)
    return Episodes(np_stack(xs_R), np_stack(xs_H), np_stack(trucks), np_stack(us_R), np_stack(us_H),
                    np_stack(rewards), np_stack(plans), None if np.isnan(pred_arr).all() else pred_arr)
