"""The nested robot planner: u_R* = argmax_{u_R} R_R(u_R, model(u_R)), receding horizon, batched.

Outer problem by batched L-BFGS on -R_R; its gradient flows through the human model by autograd (for
ToM, through the implicit-differentiation backward of the best response). The outer problem has several
basins (merge left, keep lane, brake): each step is solved from every start plan in `starts` at once (a
B*K batch) and the plan with the highest predicted robot reward is kept. The start scheme is part of the
method and is recorded with each run.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import torch

from hri_bench.planning.human_model import HumanModel, PlanContext
from hri_bench.planning.lbfgs import lbfgs_minimize
from hri_bench.planning.newton import positive_definite, value_grad_hessian
from hri_bench.world.scenario import Scenario, Situation

START_PLANS = ("warm", "keep", "left", "right", "brake")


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
    steer_rate: float = 0.5
    brake_accel: float = -1.0

    def __post_init__(self) -> None:
        if self.horizon < 1:
            raise ValueError(f"planner.horizon must be >= 1, got {self.horizon}")
        for name in ("outer_gtol", "inner_tol", "initial_step", "min_curvature"):
            if not getattr(self, name) > 0:
                raise ValueError(f"planner.{name} must be > 0, got {getattr(self, name)}")
        for name in ("outer_max_iter", "inner_max_iter", "memory"):
            if getattr(self, name) < 1:
                raise ValueError(f"planner.{name} must be >= 1, got {getattr(self, name)}")
        for name in ("steer_rate", "brake_accel", "outer_ftol"):
            if not math.isfinite(getattr(self, name)):
                raise ValueError(f"planner.{name} must be a finite number, got {getattr(self, name)}")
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


def shift(plan: torch.Tensor) -> torch.Tensor:
    """Receding-horizon warm start: drop the executed first control, repeat the last one."""
    return torch.cat([plan[:, 1:], plan[:, -1:]], dim=1)


class NestedPlanner:
    """Plans the robot's next T controls for a batch of situations against any human model."""

    def __init__(self, scenario: Scenario, cfg: PlannerConfig) -> None:
        self.scenario, self.cfg = scenario, cfg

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

    def plan(self, sit: Situation, model: HumanModel, warm_R: torch.Tensor | None = None,
             warm_H: torch.Tensor | None = None) -> PlanResult:
        """Best plan per situation; warm_R / warm_H are the (already shifted) previous plans, or None."""
        B, T, K = sit.batch, self.cfg.horizon, len(self.cfg.starts)
        dyn, reward = self.scenario.dynamics, self.scenario.robot_reward
        starts = self.start_plans(sit, warm_R).reshape(B * K, T, 2)
        big = sit.repeat(K)
        h0 = dyn.constant_velocity_controls(sit.x_H, T) if warm_H is None else warm_H
        ctx = PlanContext(big, h0.repeat_interleave(K, dim=0).clone())
        trucks = big.truck_positions(T, dyn.dt)

        def fg(x: torch.Tensor, idx: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
            u_R = x.view(-1, T, 2).detach().requires_grad_(True)
            with torch.enable_grad():
                u_H = model.predict(ctx, idx, u_R)
                traj_H = dyn.rollout(big.x_H[idx], u_H)
                val = reward(big.x_R[idx], u_R, traj_H[..., None, :2], trucks[idx])
                (g,) = torch.autograd.grad(val.sum(), u_R)
            return -val.detach(), -g.reshape(-1, 2 * T)

        x0 = starts.reshape(B * K, 2 * T)
        curvature = None
        if self.cfg.precondition:
            # Curvature of -R_R in u_R with the human's plan held at its latest prediction: one batched
            # autograd Hessian per iteration. It carries the stiff control-bound terms whose curvature
            # changes by e per 0.05 of control, which make plain L-BFGS take ~40 iterations.
            def curvature(x: torch.Tensor, idx: torch.Tensor) -> torch.Tensor:
                traj_H = dyn.rollout(big.x_H[idx], ctx.warm_H[idx])[..., None, :2]

                def direct(xx: torch.Tensor, sub: torch.Tensor) -> torch.Tensor:
                    return -reward(big.x_R[idx[sub]], xx.view(-1, T, 2), traj_H[sub], trucks[idx[sub]])

                _, _, hess = value_grad_hessian(direct, x, torch.arange(x.shape[0]))
                return positive_definite(hess, self.cfg.min_curvature)

        res = lbfgs_minimize(
            fg, x0, gtol=self.cfg.outer_gtol, ftol=self.cfg.outer_ftol,
            max_iter=self.cfg.outer_max_iter, memory=self.cfg.memory, initial_step=self.cfg.initial_step,
            curvature=curvature,
        )
        value = (-res.f).view(B, K)
        best = value.argmax(dim=1)
        rows = torch.arange(B) * K + best
        u_R = res.x.view(B * K, T, 2)[rows]
        with torch.no_grad():
            u_H = model.predict(PlanContext(sit, ctx.warm_H[rows].clone()), torch.arange(B), u_R)
        return PlanResult(u_R, u_H.detach(), value[torch.arange(B), best], best, res.converged[rows],
                          res.evaluations)

