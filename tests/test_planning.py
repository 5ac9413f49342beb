"""The optimisers and the nested planner: optimality of best responses, implicit gradients, batching."""

from __future__ import annotations

from dataclasses import replace

import pytest
import torch

from hri_bench.planning.best_response import BestResponse
from hri_bench.planning.hessians import value_grad_hessian
from hri_bench.planning.human_model import PlanContext
from hri_bench.planning.lbfgs import _two_loop, lbfgs_minimize
from hri_bench.planning.nested import PlannerConfig
from hri_bench.planning.newton import ascent_direction, newton_maximize
from hri_bench.world.dynamics import DTYPE

T = 5


def random_robot_plans(scenario, sit, seed: int, noise: float = 0.3) -> torch.Tensor:
    """Constant-velocity robot plans plus Gaussian noise (B, T, 2)."""
    g = torch.Generator().manual_seed(seed)
    keep = scenario.dynamics.constant_velocity_controls(sit.x_R, T)
    return keep + noise * torch.randn(keep.shape, generator=g, dtype=DTYPE)


# --------------------------------------------------------------------------- inner problem: best response


@pytest.fixture(scope="module")
def best_responses(scenario, human):
    """Best responses of the default human to noisy robot plans on random training starts."""
    sit = scenario.sample_starts(6, torch.Generator().manual_seed(11))
    u_R = random_robot_plans(scenario, sit, seed=12)
    warm = scenario.dynamics.constant_velocity_controls(sit.x_H, T)
    u_H, hess = human.best_response.solve(sit, u_R, warm)
    return sit, u_R, u_H, hess


def test_best_response_is_stationary(human, best_responses):
    """First order: max |d R_H / d u_H| < 1e-6 at the returned plan, and Newton reports convergence."""
    sit, u_R, u_H, _ = best_responses
    f = human.best_response.objective(sit, u_R)
    _, grad, _ = value_grad_hessian(f, u_H.reshape(-1, 2 * T), torch.arange(sit.batch))
    assert grad.abs().amax() < 1e-6
    assert human.best_response.last_converged.all()


def test_best_response_is_a_strict_local_maximum(human, best_responses):
    """Second order: the Hessian of R_H is negative definite, and is the one `solve` returned."""
    sit, u_R, u_H, hess = best_responses
    f = human.best_response.objective(sit, u_R)
    _, _, h = value_grad_hessian(f, u_H.reshape(-1, 2 * T), torch.arange(sit.batch))
    torch.testing.assert_close(hess, h, rtol=1e-8, atol=1e-8)
    torch.testing.assert_close(h, h.transpose(-1, -2), rtol=0, atol=1e-10)
    assert torch.linalg.eigvalsh(h).amax() < 0


def test_best_response_beats_nearby_plans(human, best_responses):
    """Small random perturbations of the best response never do better for the human."""
    sit, u_R, u_H, _ = best_responses
    f = human.best_response.objective(sit, u_R)
    idx = torch.arange(sit.batch)
    best = f(u_H.reshape(-1, 2 * T), idx)
    g = torch.Generator().manual_seed(5)
    for _ in range(5):
        d = 1e-3 * torch.randn(sit.batch, 2 * T, generator=g, dtype=DTYPE)
        assert (f(u_H.reshape(-1, 2 * T) + d, idx) < best).all()


# --------------------------------------------------------------------------- implicit gradient


def robot_objective(scenario, model, sit, warm_H, u_R):
    """R_R(u_R, u_H*(u_R)) and its autograd gradient, built as NestedPlanner.plan's `fg` builds them."""
    dyn, reward = scenario.dynamics, scenario.robot_reward
    ctx = PlanContext(sit, warm_H.clone())
    idx = torch.arange(sit.batch)
    u = u_R.detach().clone().requires_grad_(True)
    with torch.enable_grad():
        u_H = model.predict(ctx, idx, u)
        traj_H = dyn.rollout(sit.x_H, u_H)
        val = reward(sit.x_R, u, traj_H[..., None, :2], sit.truck_positions(T, dyn.dt))
        (grad,) = torch.autograd.grad(val.sum(), u)
    return val.detach(), grad, u_H.detach()


def test_implicit_gradient_matches_finite_differences(scenario, human):
    """d R_R / d u_R through the best response (implicit function theorem) = central differences.

    The human drives close behind the robot in its lane and the robot brakes, so the human's reaction
    is a large part of the gradient.
    """
    dyn, reward = scenario.dynamics, scenario.robot_reward
    close_behind = replace(scenario.train, human_lanes=(scenario.robot_lane,), gap=(0.12, 0.18))
    sit = scenario.sample_starts(3, torch.Generator().manual_seed(21), close_behind)
    u_R = random_robot_plans(scenario, sit, seed=22)
    u_R[..., 0] -= 0.6
    warm = dyn.constant_velocity_controls(sit.x_H, T)
    _, grad, u_H = robot_objective(scenario, human.true_model(), sit, warm, u_R)

    # Finite differences of "solve the inner problem tightly, evaluate the robot reward", all in one batch.
    eps, n, B = 1e-5, 2 * T, sit.batch
    tight = BestResponse(human.reward, T, tol=1e-10, max_iter=100)
    steps = eps * torch.eye(n, dtype=DTYPE).reshape(n, T, 2)
    plans = torch.cat([u_R[:, None] + steps, u_R[:, None] - steps], dim=1).reshape(B * 2 * n, T, 2)
    big = sit.repeat(2 * n)
    u_H_fd, _ = tight.solve(big, plans, u_H.repeat_interleave(2 * n, dim=0))
    assert tight.last_converged.all()
    traj_H = dyn.rollout(big.x_H, u_H_fd)
    vals = reward(big.x_R, plans, traj_H[..., None, :2], big.truck_positions(T, dyn.dt)).view(B, 2, n)
    fd = ((vals[:, 0] - vals[:, 1]) / (2 * eps)).reshape(B, T, 2)

    rel = (grad - fd).flatten(1).norm(dim=-1) / fd.flatten(1).norm(dim=-1)
    assert (rel < 1e-4).all(), rel
    # the human's reaction matters in at least one case: holding u_H fixed gives a clearly different gradient
    u = u_R.clone().requires_grad_(True)
    direct = reward(sit.x_R, u, dyn.rollout(sit.x_H, u_H)[..., None, :2], sit.truck_positions(T, dyn.dt))
    (g_direct,) = torch.autograd.grad(direct.sum(), u)
    assert ((g_direct - fd).flatten(1).norm(dim=-1) / fd.flatten(1).norm(dim=-1) > 0.1).any()


# --------------------------------------------------------------------------- Newton and L-BFGS


def test_newton_converges_on_a_smooth_concave_function():
    """f(u) = -sum cosh(u - c) - (u - c)^T A (u - c) / 2 has its maximum at c, Hessian -(I + A)."""
    B, n = 3, 6
    g = torch.Generator().manual_seed(0)
    c = torch.randn(B, n, generator=g, dtype=DTYPE)
    M = torch.randn(n, n, generator=g, dtype=DTYPE)
    A = M @ M.T

    def f(u, idx):
        d = u - c[idx]
        return -torch.cosh(d).sum(-1) - 0.5 * torch.einsum("bi,ij,bj->b", d, A, d)

    res = newton_maximize(f, c + 2.0, tol=1e-10, max_iter=50)

    assert res.converged.all()
    assert res.iterations < 20
    assert (res.grad_norm < 1e-10).all()
    torch.testing.assert_close(res.u, c, rtol=0, atol=1e-10)
    torch.testing.assert_close(res.hessian, -(torch.eye(n, dtype=DTYPE) + A).expand(B, n, n))


def test_newton_reports_hessian_and_gradient_at_the_returned_point():
    """NewtonResult.hessian and grad_norm are 'at u', also for members that hit max_iter unconverged."""
    c = torch.tensor([[0.3, -0.2], [0.1, 0.4]], dtype=DTYPE)

    def f(u, idx):
        d = u - c[idx]
        return -torch.cosh(d).sum(-1) - (d**4).sum(-1)

    res = newton_maximize(f, c + 1.5, tol=1e-12, max_iter=2)

    assert not res.converged.any()
    _, grad, hess = value_grad_hessian(f, res.u, torch.arange(2))
    torch.testing.assert_close(res.grad_norm, grad.abs().amax(-1))
    torch.testing.assert_close(res.hessian, hess)


def quadratic(B: int = 2, n: int = 8, cond: float = 1e3, seed: int = 0):
    """f(x) = x^T A x / 2 - b^T x with eigenvalues of A from 1 to `cond`: (A, b, fg, solution)."""
    g = torch.Generator().manual_seed(seed)
    Q, _ = torch.linalg.qr(torch.randn(n, n, generator=g, dtype=DTYPE))
    A = Q @ torch.diag(torch.logspace(0, torch.log10(torch.tensor(cond)).item(), n, dtype=DTYPE)) @ Q.T
    b = torch.randn(B, n, generator=g, dtype=DTYPE)

    def fg(x, idx):
        return 0.5 * torch.einsum("bi,ij,bj->b", x, A, x) - (b[idx] * x).sum(-1), x @ A - b[idx]

    return A, b, fg, torch.linalg.solve(A, b.T).T


def test_lbfgs_minimises_an_ill_conditioned_quadratic():
    """L-BFGS reaches A^-1 b on a condition-number-1000 quadratic (SciPy's L-BFGS-B needs ~45 iterations)."""
    A, b, fg, x_star = quadratic()
    res = lbfgs_minimize(fg, torch.zeros_like(b), gtol=1e-6, ftol=0.0, max_iter=200)
    assert res.converged.all()
    assert (res.grad_norm < 1e-6).all()
    assert (res.iterations < 100).all()
    # |x - x*| <= |A^-1| |grad| = |grad| (smallest eigenvalue 1)
    torch.testing.assert_close(res.x, x_star, rtol=0, atol=1e-5)


def test_lbfgs_with_exact_preconditioner_solves_in_one_iteration():
    """With precondition = A the first step is the Newton step, exact for a quadratic."""
    A, b, fg, x_star = quadratic()
    res = lbfgs_minimize(fg, torch.zeros_like(b), gtol=1e-9, ftol=0.0, max_iter=200,
                         precondition=A.expand(b.shape[0], -1, -1).clone())
    assert res.converged.all()
    assert res.iterations.tolist() == [1, 1]
    torch.testing.assert_close(res.x, x_star, rtol=0, atol=1e-10)


@pytest.mark.parametrize("preconditioned", [False, True])
def test_the_two_loop_recursion_skips_empty_memory_slots_without_changing_a_bit(preconditioned):
    """Slots no row holds a pair in (the oldest ones early in a solve, all of them after a reset, which leaves old
    pairs behind) add exact zeros: skipping them gives the same direction to the last bit."""
    gen = torch.Generator().manual_seed(0)
    b, m, n = 6, 10, 10
    S = torch.randn(b, m, n, generator=gen, dtype=torch.float64)
    Y = torch.randn(b, m, n, generator=gen, dtype=torch.float64) + 3.0 * S  # positive curvature pairs
    g = torch.randn(b, n, generator=gen, dtype=torch.float64)
    valid = torch.zeros(b, m, dtype=torch.bool)
    valid[0, 7:] = True  # three iterations in
    valid[1, 9:] = True
    valid[2, 4:] = True
    valid[3, [5, 8, 9]] = True  # a pair rejected between them
    # rows 4 and 5: reset, their old pairs still in S and Y
    a = torch.randn(b, n, n, generator=gen, dtype=torch.float64)
    chol = torch.linalg.cholesky(a @ a.transpose(-1, -2) + n * torch.eye(n, dtype=torch.float64)) if preconditioned \
        else None
    assert torch.equal(_two_loop(g, S, Y, valid, chol), _two_loop(g, S, Y, valid, chol, skip_empty=False))
    none = torch.zeros_like(valid)
    assert torch.equal(_two_loop(g, S, Y, none, chol), _two_loop(g, S, Y, none, chol, skip_empty=False))


def test_lbfgs_stops_the_members_a_prune_rule_rejects_and_lets_the_others_converge():
    """`prune` (the planner's screen of its extra starts) is asked after every iteration; a member it rejects
    keeps its last iterate and stops, as if capped there."""
    A, b, fg, x_star = quadratic()
    asked = []

    def prune(f, active):
        asked.append(active.tolist())
        return active != 1

    res = lbfgs_minimize(fg, torch.zeros_like(b), gtol=1e-6, ftol=0.0, max_iter=200, prune=prune)
    assert asked[0] == [0, 1] and all(a == [0] for a in asked[1:])  # member 1 went once, then never again
    assert res.iterations[1] == 1 and not res.converged[1] and res.converged[0]
    torch.testing.assert_close(res.x[0], x_star[0], rtol=0, atol=1e-5)


def test_ascent_direction_for_definite_and_indefinite_hessians():
    """d = (-H)^-1 g where -H is positive definite; otherwise still g . d > 0 (eigenvalues reflected)."""
    g = torch.Generator().manual_seed(1)
    Q, _ = torch.linalg.qr(torch.randn(4, 4, generator=g, dtype=DTYPE))
    definite = Q @ torch.diag(torch.tensor([-3.0, -1.0, -0.5, -0.1], dtype=DTYPE)) @ Q.T
    indefinite = Q @ torch.diag(torch.tensor([-2.0, 1.5, -0.5, 0.3], dtype=DTYPE)) @ Q.T
    abs_h = Q @ torch.diag(torch.tensor([2.0, 1.5, 0.5, 0.3], dtype=DTYPE)) @ Q.T  # |indefinite|
    H = torch.stack([definite, indefinite])
    for _ in range(20):
        grad = torch.randn(2, 4, generator=g, dtype=DTYPE)
        d = ascent_direction(grad, H)
        assert ((grad * d).sum(-1) > 0).all()
        torch.testing.assert_close(d[0], torch.linalg.solve(-definite, grad[0]))
        # the indefinite member gets |H|^-1 g: positive-curvature directions are reflected
        torch.testing.assert_close(d[1], torch.linalg.solve(abs_h, grad[1]))


# --------------------------------------------------------------------------- the nested planner


@pytest.fixture(scope="module")
def warm_planner(make_planner):
    """A single-start planner capped at 5 L-BFGS iterations: what these tests check holds at any iteration."""
    return make_planner(starts=("warm",), outer_max_iter=5)


@pytest.fixture(scope="module")
def batch_plan(scenario, human, warm_planner):
    """Plans for three random training starts, planned as one batch."""
    sit = scenario.sample_starts(3, torch.Generator().manual_seed(31))
    return sit, warm_planner.plan(sit, human.true_model())


def test_plan_result_shapes_and_prediction(scenario, human, batch_plan):
    """PlanResult carries (B, T, 2) plans, and u_H is the human's best response to the chosen u_R."""
    sit, res = batch_plan
    assert res.u_R.shape == res.u_H.shape == (3, T, 2)
    assert res.value.shape == res.start.shape == (3,)
    assert torch.isfinite(res.u_R).all() and torch.isfinite(res.value).all()
    dyn = scenario.dynamics
    value = scenario.robot_reward(sit.x_R, res.u_R, dyn.rollout(sit.x_H, res.u_H)[..., None, :2],
                                  sit.truck_positions(T, dyn.dt))
    torch.testing.assert_close(value, res.value, rtol=1e-9, atol=1e-9)
    f = human.best_response.objective(sit, res.u_R)
    _, grad, _ = value_grad_hessian(f, res.u_H.reshape(-1, 2 * T), torch.arange(3))
    assert grad.abs().amax() < 1e-6
    # the plan is no worse than the constant-velocity plan the "warm" start begins from
    keep = dyn.constant_velocity_controls(sit.x_R, T)
    start_value, _, _ = robot_objective(scenario, human.true_model(), sit,
                                        dyn.constant_velocity_controls(sit.x_H, T), keep)
    assert (res.value >= start_value).all()


def test_batch_plans_equal_one_at_a_time_plans(human, warm_planner, batch_plan):
    """Batch members do not interact: planning each situation alone gives the same plans (the same 5
    L-BFGS iterations, alone or in the batch). The first and the last member, each alone."""
    sit, res = batch_plan
    for i in (0, sit.batch - 1):
        alone = warm_planner.plan(sit.index(slice(i, i + 1)), human.true_model())
        # Same iterate to well within the outer tolerance (gtol 1e-4): rounding of the batched matrix
        # products depends on the batch shape, so the L-BFGS paths differ in the last bits.
        torch.testing.assert_close(alone.u_R[0], res.u_R[i], rtol=0, atol=1e-5)
        torch.testing.assert_close(alone.value[0], res.value[i], rtol=0, atol=1e-8)


def test_planning_is_deterministic(scenario, human, make_planner):
    """Same seed, same inputs: bitwise identical plans, values and chosen starts (multi-start included)."""
    planner = make_planner(starts=("warm", "left"), outer_max_iter=2, extra_start_max_iter=2)  # 2 show it as 50 would
    results = [planner.plan(scenario.sample_starts(2, torch.Generator().manual_seed(0)), human.true_model())
               for _ in range(2)]
    a, b = results
    for name in ("u_R", "u_H", "value", "start"):
        assert torch.equal(getattr(a, name), getattr(b, name)), name
    assert a.evaluations == b.evaluations


def test_screening_the_extra_start_stops_it_where_it_trails_and_a_wide_margin_changes_nothing(scenario, human,
                                                                                                  make_planner):
    """planner.extra_start_screen: the steer-left start stops once its predicted robot reward trails the warm
    start's by more than the margin. A margin nothing trails by plans exactly as no screen; with margin 0 the
    robot, already merged in front of the human (in the human's lane, 0.3 ahead), stops steering left sooner
    and plans as before."""
    from hri_bench.world.scenario import Situation

    sit = scenario.sample_starts(1, torch.Generator().manual_seed(0))  # the human one lane right of the robot
    x_R = sit.x_R.clone()
    x_R[:, 0], x_R[:, 1] = sit.x_H[:, 0], sit.x_H[:, 1] + 0.3  # (x, y, v, heading): the human's lane, ahead
    sit = Situation(x_R, sit.x_H, sit.trucks)
    base = dict(starts=("warm", "left"), outer_max_iter=6, extra_start_max_iter=4)
    plain = make_planner(**base, extra_start_screen=None).plan(sit, human.true_model())
    wide = make_planner(**base, extra_start_screen=1e9).plan(sit, human.true_model())
    for name in ("u_R", "value", "start"):
        assert torch.equal(getattr(plain, name), getattr(wide, name)), name
    tight = make_planner(**base, extra_start_screen=0.0).plan(sit, human.true_model())
    assert tight.evaluations < plain.evaluations
    assert torch.equal(tight.start, plain.start)
    torch.testing.assert_close(tight.u_R, plain.u_R, rtol=0, atol=1e-6)


def test_an_episode_can_start_the_humans_solves_from_its_response_to_a_steady_robot(scenario, human, make_planner):
    """planner.first_human_warm=response: at an episode's first step the model's solves start from the human's
    best response to the robot keeping its velocity, the simulated human's own first solve too (the same plan,
    so the oracle stays exact), and that start is not counted among the human's solves. By default
    (constant_velocity) both start from the human's constant-velocity plan, as before the key existed."""
    from hri_bench.planning.nested import NestedPlanner

    sit = scenario.sample_starts(4, torch.Generator().manual_seed(3))
    dyn = scenario.dynamics
    cv_H = dyn.constant_velocity_controls(sit.x_H, T)
    keep_R = dyn.constant_velocity_controls(sit.x_R, T)
    response = human.best_response.solve(sit, keep_R, cv_H)[0]
    assert not torch.allclose(response, cv_H, atol=1e-3)  # the response is a different start

    steady = NestedPlanner(scenario, PlannerConfig(first_human_warm="response"))
    torch.testing.assert_close(steady.first_warm_H(sit, human.true_model()), response, rtol=0, atol=1e-12)
    assert torch.equal(make_planner().first_warm_H(sit, human.true_model()), cv_H)

    assert torch.equal(human.initial_warm(sit, dyn), cv_H)
    solves = human.solves
    human.first_warm = "response"
    try:
        torch.testing.assert_close(human.initial_warm(sit, dyn), response, rtol=0, atol=1e-12)
    finally:
        human.first_warm = "constant_velocity"
    assert human.solves == solves


def test_the_screen_compares_each_extra_start_with_its_own_situations_first_start():
    """Rows are member-major (situation b, start k -> b*K + k): with K = 2, rows 0-1 are situation 0's and 2-3
    situation 1's. f is -R_R (lower is better)."""
    from hri_bench.planning.nested import screen

    f = torch.tensor([5.0, 5.5, 1.0, 1.8], dtype=DTYPE)  # situation 1's extra start trails by 0.8
    active = torch.arange(4)
    assert screen(f, active, 2, margin=1.0).tolist() == [True, True, True, True]
    assert screen(f, active, 2, margin=0.5).tolist() == [True, True, True, False]
    assert screen(f, torch.tensor([1, 3]), 2, margin=0.6).tolist() == [True, False]  # first starts done: still read
    f3 = torch.tensor([0.0, 2.0, -1.0, 9.0, 9.5, 8.0], dtype=DTYPE)  # K = 3: a start that leads always goes on
    assert screen(f3, torch.arange(6), 3, margin=1.0).tolist() == [True, False, True, True, True, True]


@pytest.mark.parametrize("overrides, message", [
    ({"horizon": 0}, "horizon"),
    ({"horizon": -3}, "horizon"),
    ({"starts": ("warm", "sideways")}, "sideways"),
    ({"starts": ()}, "starts"),
    ({"extra_start_screen": -0.5}, "extra_start_screen"),
    ({"extra_start_screen": float("nan")}, "extra_start_screen"),
    ({"extra_start_screen": "far"}, "extra_start_screen"),
])
def test_planner_config_rejects_invalid_values(planner_cfg, overrides, message):
    """A horizon < 1, an unknown start plan or a screen margin that is not a number >= 0 is a ValueError naming
    the culprit."""
    with pytest.raises(ValueError, match=message):
        PlannerConfig(**{**planner_cfg, **overrides})


def test_a_diverging_best_response_raises_a_clear_error():
    """A non-finite objective stops the solver with PlannerDivergedError naming the problem."""
    from hri_bench.planning.errors import PlannerDivergedError

    def f(u, idx):
        return -(u**2).sum(-1) + torch.log(u[:, 0] - 10.0)  # log of a negative number: nan

    with pytest.raises(PlannerDivergedError, match="best response diverged: non-finite"):
        newton_maximize(f, torch.zeros(2, 3, dtype=DTYPE))


def test_a_diverging_row_can_be_dropped_while_the_others_converge_as_before():
    """on_nonfinite="drop" (the planner's models): the diverging row comes back NaN and marked, the rest unchanged."""
    c = torch.tensor([[0.3, -0.2], [0.1, 0.4], [-0.5, 0.2]], dtype=DTYPE)

    def f(u, idx):
        d = u - c[idx]
        fine = -torch.cosh(d).sum(-1)
        return torch.where(idx == 1, fine + torch.log(u[:, 0] - 10.0), fine)  # row 1: log of a negative number

    dropped = newton_maximize(f, torch.zeros(3, 2, dtype=DTYPE), tol=1e-10, on_nonfinite="drop")
    assert dropped.diverged.tolist() == [False, True, False] and torch.isnan(dropped.u[1]).all()
    assert dropped.converged.tolist() == [True, False, True]
    torch.testing.assert_close(dropped.hessian[1], -torch.eye(2, dtype=DTYPE))
    keep = torch.tensor([0, 2])

    def g(u, idx):
        return f(u, keep[idx])

    healthy = newton_maximize(g, torch.zeros(2, 2, dtype=DTYPE), tol=1e-10)
    torch.testing.assert_close(dropped.u[keep], healthy.u, rtol=0, atol=0)
