"""The compiled best response's derivatives: the Hessian by 2T backward passes (batches of 16 rows and more)
equals the eager one, and the implicit gradient through the compiled best response equals finite differences."""

from __future__ import annotations

import pytest
import torch

from hri_bench.planning import kernels
from hri_bench.planning.derivatives import SMALL_BATCH, RewardKernels
from hri_bench.planning.human_model import PlanContext
from hri_bench.world.dynamics import DTYPE

pytestmark = pytest.mark.compiled  # `make test-compiled`: compiles the planner's kernels

T = 5


def test_compiled_hessian_by_backward_passes_equals_the_eager_one(scenario, human, kernel_cache, kernel_inputs):
    """At SMALL_BATCH rows and more, vgh's compiled kernel takes 2T backward passes: = eager to 1e-10."""
    k = RewardKernels(human.reward, T)
    B = SMALL_BATCH + 4
    sit, u_R, u_H = kernel_inputs(B, seed=B)
    args = (u_H.reshape(B, 2 * T), sit.x_H, k._others(sit.x_R, u_R), sit.truck_positions(T, scenario.dynamics.dt),
            human.reward.theta)
    eager = k.vgh(*args)
    with kernels.compiled(True, kernel_cache):
        fast = k.vgh(*args)
    for e, f in zip(eager, fast, strict=True):
        torch.testing.assert_close(f, e, rtol=1e-10, atol=1e-10)


def test_compiled_implicit_gradient_matches_finite_differences(scenario, human, kernel_cache, kernel_inputs):
    """The planner's gradient through the compiled best response (respond + pullback) = central differences."""
    dyn, reward = scenario.dynamics, scenario.robot_reward
    sit, u_R, _ = kernel_inputs(3, seed=7)
    warm = dyn.constant_velocity_controls(sit.x_H, T)
    model, idx = human.true_model(), torch.arange(3)

    def robot_value(plans: torch.Tensor, response: torch.Tensor, s=sit) -> torch.Tensor:
        return reward(s.x_R, plans, dyn.rollout(s.x_H, response)[..., None, :2], s.truck_positions(T, dyn.dt))

    with kernels.compiled(True, kernel_cache):
        r = model.respond(PlanContext(sit, warm), idx, u_R)
        u, u_H = u_R.clone().requires_grad_(True), r.u_H.clone().requires_grad_(True)
        g_R, g_H = torch.autograd.grad(robot_value(u, u_H).sum(), (u, u_H))
        grad = g_R + r.pullback(g_H)  # direct + through the human's best response
        # central differences of "best response, then robot reward", all 2 x 2T perturbations in one batch
        eps, n = 1e-5, 2 * T
        steps = eps * torch.eye(n, dtype=DTYPE).reshape(n, T, 2)
        plans = torch.cat([u_R[:, None] + steps, u_R[:, None] - steps], dim=1).reshape(3 * 2 * n, T, 2)
        big = sit.repeat(2 * n)
        u_fd, _ = human.best_response.solve(big, plans, r.u_H.repeat_interleave(2 * n, dim=0))
    vals = robot_value(plans, u_fd, big).view(3, 2, n)
    fd = ((vals[:, 0] - vals[:, 1]) / (2 * eps)).reshape(3, T, 2)
    rel = (grad - fd).flatten(1).norm(dim=-1) / fd.flatten(1).norm(dim=-1)
    assert (rel < 1e-4).all(), rel


