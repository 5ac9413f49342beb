"""The compiled path (planning/kernels.py): compiled and eager kernels agree, and the compiled planner is right.

Compiling the default human's and the robot's kernels from an empty cache takes about two minutes on this
machine, once per test session (one cache directory for the session).
"""

from __future__ import annotations

import logging

import pytest
import torch

from hri_bench.planning import kernels
from hri_bench.planning.derivatives import SMALL_BATCH, RewardKernels
from hri_bench.planning.human_model import PlanContext
from hri_bench.world.dynamics import DTYPE

T = 5


@pytest.fixture(scope="module")
def kernel_cache(tmp_path_factory):
    """One kernel cache for the module: every kernel compiles once."""
    return tmp_path_factory.mktemp("kernels")


def inputs(scenario, B: int, seed: int):
    """Human-side kernel inputs at random training starts: plans near constant velocity, the robot's too."""
    g = torch.Generator().manual_seed(seed)
    sit = scenario.sample_starts(B, g)
    dyn = scenario.dynamics
    u_R = dyn.constant_velocity_controls(sit.x_R, T) + 0.3 * torch.randn(B, T, 2, generator=g, dtype=DTYPE)
    u_H = dyn.constant_velocity_controls(sit.x_H, T) + 0.3 * torch.randn(B, T, 2, generator=g, dtype=DTYPE)
    return sit, u_R, u_H


@pytest.mark.parametrize("B", [3, SMALL_BATCH + 4])  # both Hessian schemes of RewardKernels.vgh
def test_compiled_human_kernels_equal_the_eager_ones(scenario, human, kernel_cache, B):
    """value, vgh, grads and mixed_vjp of the human's reward: compiled = eager to 1e-10 (rounding only)."""
    k = RewardKernels(human.reward, T)
    sit, u_R, u_H = inputs(scenario, B, seed=B)
    u = u_H.reshape(B, 2 * T)
    others, trucks, theta = k._others(sit.x_R, u_R), sit.truck_positions(T, scenario.dynamics.dt), human.reward.theta
    z = torch.randn(B, 2 * T, generator=torch.Generator().manual_seed(1), dtype=DTYPE)
    calls = {
        "others": lambda: k.others(sit.x_R, u_R),
        "value": lambda: k.value(u, sit.x_H, others, trucks, theta),
        "vgh": lambda: k.vgh(u, sit.x_H, others, trucks, theta),
        "grads": lambda: k.grads(u, sit.x_H, sit.x_R, u_R, trucks, theta),
        "mixed_vjp": lambda: k.mixed_vjp(u, sit.x_H, sit.x_R, u_R, trucks, theta, z),
    }
    for name, call in calls.items():
        eager = call()
        with kernels.compiled(True, kernel_cache):
            fast = call()
        for e, f in zip(eager if isinstance(eager, tuple) else (eager,), fast if isinstance(fast, tuple) else (fast,),
                        strict=True):
            torch.testing.assert_close(f, e, rtol=1e-10, atol=1e-10, msg=name)


def test_a_kernel_is_compiled_once_then_loaded_from_the_cache(scenario, human, kernel_cache, caplog):
    """A second, fresh RewardKernels of the same reward finds the library on disk: nothing is compiled."""
    sit, u_R, _ = inputs(scenario, 4, seed=0)
    with kernels.compiled(True, kernel_cache):
        RewardKernels(human.reward, T).others(sit.x_R, u_R)  # compiled here or by the test above
        kernels._LOADED.clear()  # as in a new process
        with caplog.at_level(logging.INFO, logger="hri_bench.planning.kernels"):
            RewardKernels(human.reward, T).others(sit.x_R, u_R)
    assert not [r for r in caplog.records if "compiled kernel" in r.getMessage()]


def test_a_corrupt_cached_kernel_is_moved_aside_and_rebuilt(scenario, human, tmp_path, caplog):
    """A truncated library is not loaded: it is moved aside with a warning naming it and compiled again."""
    sit, u_R, _ = inputs(scenario, 4, seed=0)
    with kernels.compiled(True, tmp_path):
        expected = RewardKernels(human.reward, T).others(sit.x_R, u_R)
        (lib,) = tmp_path.glob("rollout_positions-*.pt2")
        lib.write_bytes(lib.read_bytes()[:1000])
        kernels._LOADED.clear()
        with caplog.at_level(logging.WARNING, logger="hri_bench.planning.kernels"):
            again = RewardKernels(human.reward, T).others(sit.x_R, u_R)
    torch.testing.assert_close(again, expected, rtol=0, atol=0)
    assert any(lib.name in r.getMessage() and "moved to" in r.getMessage() for r in caplog.records)
    assert list(tmp_path.glob("rollout_positions-*.pt2.corrupt-*"))


def test_compiled_implicit_gradient_matches_finite_differences(scenario, human, kernel_cache):
    """The planner's gradient through the compiled best response (respond + pullback) = central differences."""
    dyn, reward = scenario.dynamics, scenario.robot_reward
    sit, u_R, _ = inputs(scenario, 3, seed=7)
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


def test_compiled_and_eager_planners_choose_the_same_plans(scenario, human, make_planner, kernel_cache):
    """One multi-start planning call on test starts: the compiled planner's plans and values are the eager
    planner's up to the optimiser's own tolerance (its stopping tests compare numbers equal to ~1e-13)."""
    planner, model = make_planner(starts=("warm", "left")), human.true_model()
    sit = scenario.test_starts(6)
    eager = planner.plan(sit, model)
    with kernels.compiled(True, kernel_cache):
        fast = planner.plan(sit, model)
    torch.testing.assert_close(fast.value, eager.value, rtol=0, atol=1e-6)
    torch.testing.assert_close(fast.u_R, eager.u_R, rtol=0, atol=1e-3)
    assert torch.equal(fast.start, eager.start)
