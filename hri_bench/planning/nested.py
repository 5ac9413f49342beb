"""The nested robot planner: u_R* = argmax_{u_R} R_R(u_R, model(u_R)), receding horizon, batched.

Outer problem by batched L-BFGS on -R_R; its gradient flows through the human model by autograd (for
ToM, through the implicit-differentiation backward of the best response). The outer problem has several
basins (merge left, keep lane, brake): each step is solved from every start plan in `starts` at once (a
B*K batch) and the plan with the highest predicted robot reward is kept. The start scheme is part of the
method and is recorded with each run.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import torch

from hri_bench.planning.derivatives import RewardKernels
from hri_bench.planning.human_model import HumanModel, PlanContext
from hri_bench.planning.lbfgs import lbfgs_minimize
from hri_bench.planning.newton import positive_definite
from hri_bench.world.scenario import Scenario, Situation

START_PLANS = ("warm", "keep", "left", "right", "brake")
# Where the human's solves of an episode's first step start (planner.first_human_warm): its constant-velocity
# plan, or its best response to the robot keeping its velocity (solved once from constant velocity).
FIRST_HUMAN_WARM = ("constant_velocity", "response")


@dataclass(frozen=True)
class PlannerConfig:
    """Values of the `planner` config group (conf/planner/nested.yaml documents each)."""

    horizon: int = 5
    outer_gtol: float = 1e-4
    outer_ftol: float = 1e-9
    outer_max_iter: int = 50
    memory: int = 10
    initial_step: float = 0.5
    precondition: bool = True
    min_curvature: float = 1e-3
    inner_tol: float = 1e-8  # every best response of a trial (ground-truth human's and models') uses these
    inner_max_iter: int = 50
    starts: tuple[str, ...] = ("warm", "left")
    extra_start_max_iter: int | None = None  # iteration cap of every start but the first (None: outer_max_iter)
    extra_start_screen: float | None = None  # an extra start stops once it trails the first by this (None: never)
    steer_rate: float = 0.5
    brake_accel: float = -1.0
    compile: bool = False  # hot kernels compiled ahead of time or eager: trial.build_setup switches planning.kernels
    first_human_warm: str = "constant_velocity"  # one of FIRST_HUMAN_WARM: the sim human's and the models' first warm start

    def __post_init__(self) -> None:
        if self.horizon < 1:
            raise ValueError(f"planner.horizon must be >= 1, got {self.horizon}")
        for name in ("outer_gtol", "inner_tol", "initial_step", "min_curvature"):
            if not getattr(self, name) > 0:
                raise ValueError(f"planner.{name} must be > 0, got {getattr(self, name)}")
        for name in ("outer_max_iter", "inner_max_iter", "memory"):
            if getattr(self, name) < 1:
                raise ValueError(f"planner.{name} must be >= 1, got {getattr(self, name)}")
        screen = self.extra_start_screen
        if screen is not None and (isinstance(screen, bool) or not isinstance(screen, int | float)
                                   or not math.isfinite(screen) or screen < 0):
            raise ValueError(f"planner.extra_start_screen must be a number >= 0 or null, got {self.extra_start_screen}")
        if self.extra_start_max_iter is not None and self.extra_start_max_iter < 0:
            raise ValueError(f"planner.extra_start_max_iter must be >= 0 or null, got {self.extra_start_max_iter}")
        for name in ("steer_rate", "brake_accel", "outer_ftol"):
            if not math.isfinite(getattr(self, name)):
                raise ValueError(f"planner.{name} must be a finite number, got {getattr(self, name)}")
        if not isinstance(self.compile, bool):
            raise ValueError(f"planner.compile must be true or false, got {self.compile!r}")
        if self.first_human_warm not in FIRST_HUMAN_WARM:
            raise ValueError(f"planner.first_human_warm must be one of {', '.join(FIRST_HUMAN_WARM)}, "
                             f"got {self.first_human_warm!r}")
        if not self.starts:
            raise ValueError("planner.starts must list at least one start plan")
        for s in self.starts:
            if s not in START_PLANS:
                raise ValueError(f"planner.starts: unknown start plan {s!r}; known: {', '.join(START_PLANS)}")


@dataclass
class PlanResult:
    u_R: torch.Tensor  # (B, T, 2) chosen robot plans
    u_H: torch.Tensor  # (B, T, 2) the model's prediction of the human under them
    value: torch.Tensor  # (B,) predicted robot reward
    start: torch.Tensor  # (B,) index into starts of the chosen plan
    converged: torch.Tensor  # (B,) bool: the chosen plan met the outer tolerance
    evaluations: int
    warm_H: torch.Tensor  # (B, T, 2) the human's warm start at the next step, by the model (human_model.py)


def screen(f: torch.Tensor, active: torch.Tensor, starts: int, margin: float) -> torch.Tensor:
    """Which of the `active` rows of a member-major (situation b, start k -> row b*starts + k) batch go on: every
    first start, and the extra starts whose -R_R (`f`) is within `margin` of their situation's first start's."""
    first = f[active - active % starts]
    return (active % starts == 0) | (f[active] <= first + margin)


class NestedPlanner:
    """Plans the robot's next T controls for a batch of situations against any human model."""

    def __init__(self, scenario: Scenario, cfg: PlannerConfig) -> None:
        self.scenario, self.cfg = scenario, cfg
        self.kernels = RewardKernels(scenario.robot_reward, cfg.horizon)  # of the robot's reward

    def start_plans(self, sit: Situation, warm: torch.Tensor | None) -> torch.Tensor:
        """Start plans (B, K, T, 2), one per entry of cfg.starts."""
        T, dyn = self.cfg.horizon, self.scenario.dynamics
        keep = dyn.constant_velocity_controls(sit.x_R, T)
        plans = []
        for name in self.cfg.starts:
            p = keep.clone()
            if name == "warm":
                p = keep if warm is None else warm
            elif name == "left":
                p[..., 1] = self.cfg.steer_rate
            elif name == "right":
                p[..., 1] = -self.cfg.steer_rate
            elif name == "brake":
                p[..., 0] = self.cfg.brake_accel
            plans.append(p)
        return torch.stack(plans, dim=1)

    def first_warm_H(self, sit: Situation, model: HumanModel) -> torch.Tensor:
        """The warm start (B, T, 2) of the model's solves at an episode's first step (planner.first_human_warm):
        the human's constant-velocity plan, or the model's prediction of the human if the robot kept its velocity
        (solved from constant velocity). The simulated human starts from the same (HumanSimulator.initial_warm),
        so the oracle stays exact."""
        dyn, T = self.scenario.dynamics, self.cfg.horizon
        cv_H = dyn.constant_velocity_controls(sit.x_H, T)
        if self.cfg.first_human_warm == "constant_velocity":
            return cv_H
        with torch.no_grad():
            keep = model.predict(PlanContext(sit, cv_H), torch.arange(sit.batch), dyn.constant_velocity_controls(sit.x_R, T))
        return keep.detach()

    def plan(self, sit: Situation, model: HumanModel, warm_R: torch.Tensor | None = None,
             warm_H: torch.Tensor | None = None) -> PlanResult:
        """Best plan per situation; warm_R / warm_H are the (already shifted) previous plans, or None."""
        B, T, K = sit.batch, self.cfg.horizon, len(self.cfg.starts)
        dyn, reward = self.scenario.dynamics, self.scenario.robot_reward
        starts = self.start_plans(sit, warm_R).reshape(B * K, T, 2)
        big = sit.repeat(K)
        h0 = self.first_warm_H(sit, model) if warm_H is None else warm_H
        ctx = PlanContext(big, h0.repeat_interleave(K, dim=0).clone())
        trucks = big.truck_positions(T, dyn.dt)
        theta, rk = reward.theta, self.kernels

        def fg(x: torch.Tensor, idx: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
            r = model.respond(ctx, idx, x.view(-1, T, 2))
            val, g, g_H = rk.grads(x, big.x_R[idx], big.x_H[idx], r.u_H, trucks[idx], theta)
            if r.pullback is not None:
                g = g + r.pullback(g_H).reshape(-1, 2 * T)
            return -val, -g, r.u_H  # the prediction rides along for the preconditioner

        x0 = starts.reshape(B * K, 2 * T)
        curvature = None
        if self.cfg.precondition:
            # Curvature of -R_R in u_R with the human's plan held at its prediction for the current iterate:
            # one batched Hessian per iteration. It carries the stiff control-bound terms whose curvature
            # changes by e per 0.05 of control, which make plain L-BFGS take ~40 iterations.
            def curvature(x: torch.Tensor, idx: torch.Tensor, u_H: torch.Tensor) -> torch.Tensor:
                others = rk.others(big.x_H[idx], u_H)
                _, _, hess = rk.vgh(x, big.x_R[idx], others, trucks[idx], theta)
                return positive_definite(-hess, self.cfg.min_curvature)

        c = self.cfg
        extra = c.outer_max_iter if c.extra_start_max_iter is None else c.extra_start_max_iter
        caps = torch.tensor([c.outer_max_iter] + [extra] * (K - 1)).repeat(B)  # member-major rows
        prune = None if c.extra_start_screen is None or K == 1 else \
            functools.partial(screen, starts=K, margin=float(c.extra_start_screen))
        res = lbfgs_minimize(
            fg, x0, gtol=c.outer_gtol, ftol=c.outer_ftol, max_iter=caps, memory=c.memory,
            initial_step=c.initial_step, curvature=curvature, prune=prune,
        )
        value = (-res.f).view(B, K)
        best = value.argmax(dim=1)
        rows = torch.arange(B) * K + best
        u_R = res.x.view(B * K, T, 2)[rows]
        with torch.no_grad():  # from the call's warm start, as every solve of the call (human_model.py)
            u_H, next_warm = model.predict_and_warm(PlanContext(sit, h0), torch.arange(B), u_R)
        return PlanResult(u_R, u_H.detach(), value[torch.arange(B), best], best, res.converged[rows],
                          res.evaluations, next_warm.detach())

