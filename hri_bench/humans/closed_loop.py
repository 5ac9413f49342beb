"""Humans whose executed behaviour is not simply their best response to the robot's whole plan.

The myopic (horizon 1), lane_prediction (no access to the robot's plan, swerve rule) and panicking (stop
rule) humans all plan step by step with the default human's machinery: `ClosedLoopHuman.plan_step` maps
the current situation and the robot's plan (as far as the human uses it) to the human's T_h-step plan,
and the human executes its first control. Their true model (oracle, idealized data) is one of two,
chosen by `human.model`:

- ``rollout``: the human's own closed loop over the planner's horizon (`RolloutModel`). It replays
  `plan_step` with the robot executing its plan (the human at step k sees the plan shifted by k, last
  control repeated, like the receding-horizon warm start) and the human executing the first control of
  each step's plan. Every step's best response is differentiable in the car states and the robot plan by
  the implicit function theorem (`StateResponse`), so the planner's gradient flows through the whole
  rollout; the heuristics' switches are piecewise constant. It predicts exactly what the simulator does
  if the robot executes its plan, at T_P sequential solves per prediction (measured 5-30x the cost of
  the default human's model). The only choice for the myopic human, whose 1-step plan predicts too little.
- ``plan``: the human's current T_h-step plan as a function of the robot's plan (`PlanModel`), which is
  what ToM predicts for the default human: one solve, blind to the human's replanning (lane_prediction's
  plan does not depend on the robot's plan at all; panicking's stop applies if the rule holds now).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping

import torch

from hri_bench.humans.default import DefaultHuman
from hri_bench.planning.hessians import Objective
from hri_bench.planning.human_model import HumanModel, PlanContext
from hri_bench.planning.newton import ascent_direction, newton_maximize
from hri_bench.world.dynamics import shift
from hri_bench.world.rewards import LinearReward
from hri_bench.world.scenario import Scenario, Situation

MODELS = ("rollout", "plan")  # values of `human.model` for closed-loop humans
Bonus = Callable[[torch.Tensor, torch.Tensor], torch.Tensor]  # (traj (b, T, 4), aux (b, A)) -> reward (b, T)


def pad_plan(u: torch.Tensor, length: int) -> torch.Tensor:
    """The first `length` controls of u (b, T, 2), the last control repeated where u is shorter."""
    if u.shape[1] >= length:
        return u[:, :length]
    return torch.cat([u, u[:, -1:].expand(-1, length - u.shape[1], -1)], dim=1)


class StateResponse:
    """argmax_u R_H(u; x_H, others) + bonus(u; aux) over T_h steps, differentiable in x_H, others and aux.

    Like `planning.BestResponse`, but the parameters of the human's problem are tensors (its own state,
    the other car's positions, per-row extras) rather than a fixed situation, so a rollout of responses
    can be differentiated end to end. Implicit function theorem: at the optimum grad_u f = 0, so for an
    outer loss L, dL/dp = -(d2 f / du dp)^T H^-1 dL/du for every parameter p.
    """

    def __init__(self, reward: LinearReward, horizon: int, tol: float, max_iter: int, bonus: Bonus | None = None) -> None:
        self.reward, self.horizon, self.tol, self.max_iter, self.bonus = reward, horizon, tol, max_iter, bonus
        self.last_converged: torch.Tensor | None = None

    def objective(self, x_H: torch.Tensor, others: torch.Tensor, trucks: torch.Tensor,
                  aux: torch.Tensor | None) -> Objective:
        """R_H as a function of the flat plan (b, 2T_h) and the rows idx it belongs to (for Newton)."""
        T = self.horizon

        def f(u: torch.Tensor, idx: torch.Tensor) -> torch.Tensor:
            plan = u.view(-1, T, 2)
            val = self.reward(x_H[idx], plan, others[idx], trucks[idx])
            if self.bonus is not None:
                traj = self.reward.dynamics.rollout(x_H[idx], plan)
                val = val + self.bonus(traj, aux[idx]).sum(-1)
            return val

        return f

    def solve(self, x_H: torch.Tensor, others: torch.Tensor, trucks: torch.Tensor, aux: torch.Tensor | None,
              warm: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """Plans (b, T_h, 2) and Hessians (b, 2T_h, 2T_h); no gradient."""
        T = self.horizon
        res = newton_maximize(self.objective(x_H, others, trucks, aux), pad_plan(warm, T).reshape(-1, 2 * T),
                              tol=self.tol, max_iter=self.max_iter)
        self.last_converged = res.converged
        return res.u.view(-1, T, 2), res.hessian

    def __call__(self, x_H: torch.Tensor, others: torch.Tensor, trucks: torch.Tensor, warm: torch.Tensor,
                 aux: torch.Tensor | None = None) -> torch.Tensor:
        """Plans (b, T_h, 2), differentiable in x_H (b, 4), others (b, T_h, K, 2) and aux (b, A)."""
        if not any(t is not None and t.requires_grad for t in (x_H, others, aux)):
            return self.solve(x_H, others, trucks, aux, warm)[0]
        return _ImplicitResponse.apply(self, warm.detach(), trucks.detach(), x_H, others, aux)


class _ImplicitResponse(torch.autograd.Function):
    @staticmethod
    def forward(ctx, resp: StateResponse, warm, trucks, x_H, others, aux):  # type: ignore[override]
        params = tuple(None if t is None else t.detach() for t in (x_H, others, aux))
        u, hess = resp.solve(*params[:2], trucks, params[2], warm)
        ctx.resp, ctx.trucks, ctx.params = resp, trucks, params
        ctx.save_for_backward(u, hess)
        return u

    @staticmethod
    def backward(ctx, grad_u):  # type: ignore[override]
        u, hess = ctx.saved_tensors
        resp: StateResponse = ctx.resp
        b, n = u.shape[0], u.shape[1] * u.shape[2]
        z = -ascent_direction(grad_u.reshape(b, n), hess)  # H^-1 dL/du (regularised as in Newton's step)
        need = ctx.needs_input_grad[3:]
        with torch.enable_grad():
            params = [None if t is None else t.detach().requires_grad_(bool(nd)) for t, nd in zip(ctx.params, need,
                                                                                                     strict=True)]
            uu = u.detach().reshape(b, n).requires_grad_(True)
            val = resp.objective(params[0], params[1], ctx.trucks, params[2])(uu, torch.arange(b))
            (g_u,) = torch.autograd.grad(val.sum(), uu, create_graph=True)
            wanted = [p for p in params if p is not None and p.requires_grad]
            grads = iter(torch.autograd.grad((g_u * z).sum(), wanted, allow_unused=True) if wanted else ())
        out = [None if p is None or not p.requires_grad else next(grads) for p in params]
        return (None, None, None, *(None if g is None else -g for g in out))


class ClosedLoopHuman(DefaultHuman):
    """A default-machinery human that plans step by step from the situation; true model per `human.model`.

    The base behaviour is the default human's best response over `horizon` steps to the robot's plan
    (so with horizon 1 this is the myopic human); subclasses change what the human sees of the robot
    (`observed_robot`), add per-row reward terms (`aux`, `bonus`) or override the plan (`override`).
    """

    def __init__(self, scenario: Scenario, cfg: Mapping, inner_tol: float = 1e-8, inner_max_iter: int = 50) -> None:
        self.model_kind = cfg.get("model", "rollout")
        if self.model_kind not in MODELS:
            raise ValueError(f"human.model must be one of {', '.join(MODELS)}, got {self.model_kind!r}")
        super().__init__(scenario, cfg, inner_tol, inner_max_iter)
        self.response = StateResponse(self.reward, self.horizon, inner_tol, inner_max_iter, self.bonus_term())

    # ---------------------------------------------------------------- hooks
    def observed_robot(self, sit: Situation, u_R: torch.Tensor) -> torch.Tensor:
        """Robot positions (b, T_h, 1, 2) the human plans against: the robot's plan, rolled out."""
        return self.scenario.dynamics.rollout(sit.x_R, pad_plan(u_R, self.horizon))[..., None, :2]

    def aux(self, sit: Situation) -> torch.Tensor | None:
        """Per-row parameters (b, A) of `bonus_term` computed from the situation; None: no bonus."""
        return None

    def bonus_term(self) -> Bonus | None:
        """Reward terms outside the linear features that depend on `aux`; None: none."""
        return None

    def override(self, sit: Situation, plan: torch.Tensor) -> torch.Tensor:
        """The plan actually adopted (heuristics replace the best response here); default: unchanged."""
        return plan

    # ---------------------------------------------------------------- behaviour
    def plan_step(self, sit: Situation, u_R: torch.Tensor, warm: torch.Tensor) -> torch.Tensor:
        """The human's plan (b, T_h, 2) in situation `sit` against robot plan u_R (b, T_R, 2), differentiably."""
        trucks = sit.truck_positions(self.horizon, self.scenario.dynamics.dt)
        plan = self.response(sit.x_H, self.observed_robot(sit, u_R), trucks, warm, self.aux(sit))
        return self.override(sit, plan)

    def act(self, sit: Situation, u_R: torch.Tensor, warm_H: torch.Tensor) -> torch.Tensor:
        with torch.no_grad():
            plan = self.plan_step(sit, u_R.detach(), warm_H)
        self.count(self.response.last_converged)
        return plan

    def true_model(self) -> HumanModel:
        """`human.model` picks the model: `rollout` (default) or `plan` (see the module doc)."""
        return RolloutModel(self) if self.model_kind == "rollout" else PlanModel(self)


class PlanModel(HumanModel):
    """The human's current T_h-step plan as a function of the robot's plan (what ToM predicts for the default
    human): one solve per prediction, blind to the human's later replanning; needs T_h = the plan length."""

    def __init__(self, human: ClosedLoopHuman) -> None:
        self.human, self.horizon = human, human.horizon

    def predict(self, ctx: PlanContext, idx: torch.Tensor, u_R: torch.Tensor) -> torch.Tensor:
        if u_R.shape[1] != self.horizon:
            raise ValueError(f"human.model=plan predicts {self.horizon} steps but the robot plans {u_R.shape[1]}: "
                             "use human.model=rollout")
        return self.human.plan_step(ctx.situation.index(idx), u_R, ctx.warm_H[idx])


class RolloutModel(HumanModel):
    """Predicts a closed-loop human over the robot plan's horizon by replaying its `plan_step` (module doc).

    Warm starts follow the human's own rule (planning/human_model.py): predicted step 0 starts from the
    context's warm start, step k from the plan of step k-1 shifted, exactly as the simulated human would
    replan if the robot executed its plan.
    """

    def __init__(self, human: ClosedLoopHuman) -> None:
        self.human = human
        self.horizon = human.horizon  # the human's own planning horizon; predictions have the robot plan's length

    def _rollout(self, ctx: PlanContext, idx: torch.Tensor, u_R: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """The executed controls (b, T, 2) of the predicted closed loop and the human's plan at its first step."""
        sit = ctx.situation.index(idx)
        dyn, T = self.human.scenario.dynamics, u_R.shape[1]
        traj_R = dyn.rollout(sit.x_R, u_R)
        x_H, trucks = sit.x_H, sit.trucks
        warm = pad_plan(ctx.warm_H[idx], self.human.horizon)
        executed, first = [], None
        for k in range(T):
            x_R = sit.x_R if k == 0 else traj_R[:, k - 1]
            view = torch.cat([u_R[:, k:], u_R[:, -1:].expand(-1, k, -1)], dim=1)  # the plan shifted k times
            plan = self.human.plan_step(Situation(x_R, x_H, trucks), view, warm)
            first = plan if first is None else first
            warm = shift(plan.detach())
            executed.append(plan[:, 0])
            x_H = dyn.step(x_H, plan[:, 0])
            trucks = trucks.clone()
            trucks[..., 1] = trucks[..., 1] + dyn.dt * trucks[..., 2]
        return torch.stack(executed, dim=1), first

    def predict(self, ctx: PlanContext, idx: torch.Tensor, u_R: torch.Tensor) -> torch.Tensor:
        return self._rollout(ctx, idx, u_R)[0]

    def predict_and_warm(self, ctx: PlanContext, idx: torch.Tensor, u_R: torch.Tensor) -> tuple[torch.Tensor, ...]:
        """The next call's warm start is the human's *plan* now, shifted (what the simulated human uses), not the
        shifted prediction, which holds the first controls of later plans."""
        executed, first = self._rollout(ctx, idx, u_R)
        return executed, pad_plan(shift(first.detach()), u_R.shape[1])
