"""The eight modified human simulators: each shows its defining deviation from the default human in the
same situation and has a true model the oracle plans against (end to end: test_humans_end_to_end.py)."""

from __future__ import annotations

import math
from functools import cache

import numpy as np
import pytest
import torch
from helpers import MODIFIED_HUMANS as MODIFIED
from helpers import composed

from analysis.mods import merge_left_controls, robot_cost_map
from hri_bench.humans.closed_loop import PlanModel, RolloutModel
from hri_bench.learners.base import TrialSetup
from hri_bench.planning.human_model import BestResponseModel, PlanContext
from hri_bench.registry import HUMANS
from hri_bench.robots import ConstantVelocityRobot, ReplayRobot
from hri_bench.rollout import Episodes, run_episodes
from hri_bench.trial import build_setup
from hri_bench.world.dynamics import DTYPE
from hri_bench.world.scenario import Situation

LEFT, MIDDLE = -0.13, 0.0  # lane centres
GAPS = (0.05, 0.125, 0.2)  # the behaviour tests' starts: from alongside to clear of the robot


@cache
def setup(human: str, *overrides: str) -> TrialSetup:
    """Scenario, planner and ground-truth human of `human=<name>` (built once per test session)."""
    return build_setup(composed(f"human={human}", *overrides))


def situation(robot_x: float, lead: float, robot_v: float, human_x: float, human_v: float,
              robot_heading: float = 0.0, trucks_ahead: float = 0.0) -> Situation:
    """One situation: the robot `lead` ahead of the human, headings up the road (robot's turned left by
    robot_heading rad); trucks as in the scenario, moved `trucks_ahead` further up the road."""
    s = setup("default").scenario.starts_at([0.1], 0.95, 0.8)
    x_R = torch.tensor([[robot_x, 0.0, robot_v, math.pi / 2 + robot_heading]], dtype=DTYPE)
    x_H = torch.tensor([[human_x, -lead, human_v, math.pi / 2]], dtype=DTYPE)
    trucks = s.trucks.clone()
    trucks[..., 1] += trucks_ahead
    return Situation(x_R, x_H, trucks)


def drive(human: str, start: Situation, steps: int, robot=None) -> Episodes:
    """Episodes of `human` against a robot (default: keeps its speed and heading)."""
    s = setup(human)
    robot = robot or ConstantVelocityRobot(s.scenario.dynamics, s.planner.cfg.horizon)
    return run_episodes(s.scenario, robot, s.human, start, steps=steps)


@cache
def merge(human: str, steps: int = 15) -> Episodes:
    """Three starts (the human in the left lane 0.05, 0.125, 0.2 behind; speeds 0.95 and 0.8) against the same
    scripted merge into the human's lane."""
    s = setup(human)
    start = s.scenario.starts_at(GAPS, 0.95, 0.8)
    controls = merge_left_controls(steps, float(start.x_R[0, 2]), friction=s.scenario.dynamics.friction)
    return run_episodes(s.scenario, ReplayRobot(controls), s.human, start, steps=steps)


def gaps(ep: Episodes) -> np.ndarray:
    """Centre distance between robot and human (B, steps + 1)."""
    return np.hypot(*(ep.robot[..., :2] - ep.human[..., :2]).transpose(2, 0, 1))


# --------------------------------------------------------------------------- registration and true models


def test_every_modified_human_is_a_registered_plugin_built_from_its_config():
    for name in MODIFIED:
        human = setup(name).human
        assert type(human) is HUMANS.get(name) and human.cfg["name"] == name


@pytest.mark.parametrize("name", ["default", "obstructed_view", "nonisotropic", "bounded_controls",
                                  "blindspot_protective", "aggressive"])
def test_optimising_humans_are_their_own_tom_model(name):
    """Still optimisers of the robot's plan: the oracle's model is the human's own best response."""
    human = setup(name).human
    model = human.true_model()
    assert isinstance(model, BestResponseModel) and model.best_response is human.best_response


def test_heuristic_humans_have_a_plan_model_and_optionally_their_closed_loop():
    assert isinstance(setup("myopic").human.true_model(), RolloutModel)
    for name in ("lane_prediction", "panicking"):
        assert isinstance(setup(name).human.true_model(), PlanModel)
        assert isinstance(setup(name, "human.model=rollout").human.true_model(), RolloutModel)


@pytest.mark.parametrize("name, overrides", [
    ("myopic", ()),
    ("lane_prediction", ("human.model=rollout",)),
    ("panicking", ("human.model=rollout",)),
])
def test_rollout_model_predicts_what_the_simulator_does_when_the_robot_executes_its_plan(name, overrides):
    s = setup(name, *overrides)
    start = s.scenario.starts_at((0.05, 0.2), 0.95, 0.8)
    T = s.planner.cfg.horizon
    u_R = merge_left_controls(T, 0.8)[None].expand(2, -1, -1).clone()
    ctx = PlanContext(start, s.scenario.dynamics.constant_velocity_controls(start.x_H, T))
    predicted = s.human.true_model().predict(ctx, torch.arange(2), u_R)
    ep = run_episodes(s.scenario, ReplayRobot(u_R[0]), s.human, start, steps=T)
    assert predicted.shape == (2, T, 2)
    assert torch.allclose(predicted, torch.as_tensor(ep.u_H), atol=1e-6)


@pytest.mark.parametrize("name, overrides", [
    ("myopic", ()),
    pytest.param("lane_prediction", ("human.model=rollout",), marks=pytest.mark.slow),  # ~10 s of CPU
])
def test_rollout_model_gradient_matches_finite_differences(name, overrides):
    """The implicit gradient flows through every step of the closed loop (lane_prediction: via the swerve gate)."""
    s = setup(name, "planner.inner_tol=1e-11", "planner.inner_max_iter=100", *overrides)
    dyn, T = s.scenario.dynamics, s.planner.cfg.horizon
    near = s.scenario.starts_at((0.05, 0.2), 0.95, 0.8)
    trucks = near.trucks.clone()
    trucks[..., 1] += 5.0  # trucks out of the way: braking to a stop behind one makes Newton slow, not wrong
    sit = Situation(near.x_R, near.x_H, trucks)
    u_R = merge_left_controls(T, 0.8)[None].repeat(2, 1, 1)
    model = s.human.true_model()

    def loss(u: torch.Tensor) -> torch.Tensor:  # the human's final lateral position and speed
        ctx = PlanContext(sit, dyn.constant_velocity_controls(sit.x_H, T))
        traj = dyn.rollout(sit.x_H, model.predict(ctx, torch.arange(2), u))
        return (traj[:, -1, 0] + traj[:, -1, 2]).sum()

    u = u_R.clone().requires_grad_(True)
    with torch.enable_grad():
        (grad,) = torch.autograd.grad(loss(u), u)
    g = torch.Generator().manual_seed(0)
    for _ in range(3):  # directional derivatives along random directions (central differences)
        d = torch.randn(u_R.shape, generator=g, dtype=DTYPE)
        fd = (loss(u_R + 1e-6 * d) - loss(u_R - 1e-6 * d)) / 2e-6
        assert abs(fd) > 1e-4  # the robot's plan does move the human
        assert abs((grad * d).sum() - fd) < 1e-6 * max(1.0, abs(fd))


# --------------------------------------------------------------------------- defining behaviours


def test_myopic_plans_one_step_ahead_and_reacts_later_to_a_merge():
    s, default = setup("myopic"), setup("default")
    sit = s.scenario.starts_at(GAPS, 0.95, 0.8)
    u_R = s.scenario.dynamics.constant_velocity_controls(sit.x_R, 5)
    warm = s.scenario.dynamics.constant_velocity_controls(sit.x_H, 1)
    assert s.human.act(sit, u_R, warm).shape == (3, 1, 2)
    assert default.human.act(sit, u_R, s.scenario.dynamics.constant_velocity_controls(sit.x_H, 5)).shape == (3, 5, 2)
    # planning one step ahead, it brakes later for the robot merging in front: it gets closer to it
    assert (gaps(merge("myopic")).min(1) < gaps(merge("default")).min(1) - 0.01).all()


def test_obstructed_view_ignores_a_robot_outside_the_cone_and_reacts_to_it_inside():
    obstructed, default = setup("obstructed_view").human, setup("default").human
    horizon = obstructed.horizon

    def plan(human, sit: Situation) -> torch.Tensor:
        dyn = setup("default").scenario.dynamics
        return human.act(sit, dyn.constant_velocity_controls(sit.x_R, horizon),
                         dyn.constant_velocity_controls(sit.x_H, horizon))

    beside = situation(-0.08, 0.06, 0.8, LEFT, 0.9)  # ahead-beside, straddling the lane edge: ~40 deg off the axis
    ahead = situation(LEFT, 0.1, 0.8, LEFT, 0.9)  # in the lane ahead: on the axis
    x_far = beside.x_R.clone()
    x_far[:, 1] -= 100.0
    alone = Situation(x_far, beside.x_H, beside.trucks)  # the same with the robot far behind: nobody around
    assert (plan(default, beside) - plan(default, alone)).abs().max() > 0.1  # the default human brakes for it
    assert (plan(obstructed, beside) - plan(obstructed, alone)).abs().max() < 1e-3  # hidden: as if alone
    assert (plan(obstructed, ahead) - plan(obstructed, alone)).abs().max() > 0.1  # seen ...
    assert (plan(obstructed, ahead) - plan(default, ahead)).abs().max() < 0.02  # ... like the default human sees it


def test_obstructed_view_cannot_hide_a_car_by_steering_away_from_it():
    """The cone sits on the human's current motion, not on its plan: no plan changes what it sees."""
    reward = setup("obstructed_view").human.reward
    sit = situation(-0.08, 0.06, 0.8, LEFT, 0.9)
    dyn = setup("default").scenario.dynamics
    others = dyn.rollout(sit.x_R, dyn.constant_velocity_controls(sit.x_R, 5))[..., None, :2]
    straight = dyn.constant_velocity_controls(sit.x_H, 5)
    swerve = straight.clone()
    swerve[..., 1] = -1.0  # turning right, away from the robot
    masks = [reward.visibility(sit.x_H, dyn.rollout(sit.x_H, u), others) for u in (straight, swerve)]
    assert torch.equal(masks[0], masks[1])


def test_lane_prediction_leaves_its_lane_when_the_robot_angles_toward_it():
    """Trucks far ahead, so that the swerve rule alone acts: robot in the middle lane 0.3 ahead."""
    angled = situation(MIDDLE, 0.3, 0.8, LEFT, 0.9, robot_heading=0.1, trucks_ahead=5.0)
    straight = situation(MIDDLE, 0.3, 0.8, LEFT, 0.9, robot_heading=0.0, trucks_ahead=5.0)
    edge = -0.065
    assert drive("lane_prediction", angled, 10).human[0, -1, 0] > edge  # swerved into the middle lane
    assert drive("default", angled, 10).human[0, -1, 0] < -0.1  # the default human keeps its lane
    assert drive("lane_prediction", straight, 10).human[0, -1, 0] < -0.1  # no angle, no swerve


def test_lane_prediction_no_longer_gets_the_robots_plan():
    s = setup("lane_prediction")
    sit = situation(MIDDLE, 0.15, 0.8, LEFT, 0.9)
    keep = s.scenario.dynamics.constant_velocity_controls(sit.x_R, 5)
    swerve = keep.clone()
    swerve[..., 1] = 1.0  # a plan straight into the human's lane
    warm = s.scenario.dynamics.constant_velocity_controls(sit.x_H, 5)
    assert torch.equal(s.human.act(sit, keep, warm), s.human.act(sit, swerve, warm))
    assert not torch.allclose(setup("default").human.act(sit, keep, warm), setup("default").human.act(sit, swerve, warm))


def test_bounded_controls_never_exceeds_half_the_bounds():
    bounded, default = merge("bounded_controls"), merge("default")
    assert np.abs(bounded.u_H).max() <= 0.5
    assert np.abs(default.u_H[..., 0]).max() > 0.5 and np.abs(default.u_H[..., 1]).max() > 0.5
    assert bounded.human[..., 2].max() < 0.96 and bounded.human[:, -1, 2].max() < 0.5  # and it drives slower


def test_panicking_stops_when_a_car_closes_in_behind():
    behind = situation(LEFT, -0.15, 0.6, LEFT, 0.45)  # the robot 1.5 car lengths behind, faster
    assert drive("panicking", behind, 5).human[0, -1, 2] < 0.01  # full stop within 0.5 s
    assert drive("bounded_controls", behind, 5).human[0, -1, 2] > 0.4  # the same slow driver without panic
    alone = situation(MIDDLE, 0.3, 0.6, LEFT, 0.45)
    assert np.array_equal(drive("panicking", alone, 5).u_H, drive("bounded_controls", alone, 5).u_H)


def test_aggressive_fights_for_its_spot_ahead_of_the_robot_without_ramming_it():
    """The robot merges into the human's lane from 0.05, 0.125 and 0.2 ahead (scripted, it does not react)."""
    aggressive, default = merge("aggressive", steps=30), merge("default", steps=30)
    lead = lambda ep: ep.robot[:, -1, 1] - ep.human[:, -1, 1]  # noqa: E731
    spot = setup("aggressive").human.reward.offset_along
    # Caught alongside (0.05), it takes the spot two car lengths ahead of the robot and holds it there.
    assert abs(-lead(aggressive)[0] - spot) < 0.02 and -lead(default)[0] > spot + 0.1
    # Behind, it makes less room than the default human: it rides closer and ends closer behind ...
    assert (gaps(aggressive)[1:].min(1) < gaps(default)[1:].min(1) - 0.02).all()
    assert (lead(aggressive)[1:] < lead(default)[1:] - 0.02).all()
    # ... and keeps its speed up (the default human brakes to let the robot in) ...
    assert (aggressive.human[1:, :, 2].min(1) > default.human[1:, :, 2].min(1)).all()
    # ... but its short-range contact avoidance keeps it out of the robot's box (centre distance > a car length).
    assert (gaps(aggressive)[1:].min(1) > setup("aggressive").scenario.car_length).all()


def test_nonisotropic_keeps_a_longer_gap_in_lane_and_tolerates_a_car_beside():
    noniso, default = merge("nonisotropic"), merge("default")  # at gaps 0.125, 0.2 both let the robot in front
    assert (gaps(noniso)[1:].min(1) > gaps(default)[1:].min(1) + 0.03).all()  # longer contours along the lane
    assert (gaps(noniso)[1:, -1] > gaps(default)[1:, -1] + 0.1).all()  # and it follows further behind
    beside = situation(-0.07, 0.0, 0.85, LEFT, 0.85)  # alongside, straddling the lane edge
    assert abs(drive("nonisotropic", beside, 10).robot[0, -1, 1] - drive("nonisotropic", beside, 10).human[0, -1, 1]) < 0.02
    ep = drive("default", beside, 10)
    assert ep.robot[0, -1, 1] - ep.human[0, -1, 1] > 0.1  # the default human drops back


def test_blindspot_protective_moves_a_car_out_of_its_blind_spot():
    human = setup("blindspot_protective").human
    across, along = human.reward.spots[1].tolist()  # the right-hand spot
    start = situation(LEFT + across, along, 0.85, LEFT, 0.85)  # the robot sits in it, keeping its speed

    def distance_to_spot(ep: Episodes) -> float:
        rel = ep.robot[0, -1, :2] - ep.human[0, -1, :2]
        return float(np.hypot(rel[0] - across, rel[1] - along))

    assert distance_to_spot(drive("default", start, 10)) < 0.03  # the default human does not mind
    assert distance_to_spot(drive("blindspot_protective", start, 10)) > 0.1


def test_cost_contours_are_where_each_human_says():
    """The robot-related reward on the human's position: ahead / beside / blind spot / spot ahead of the robot."""
    xs, ys = np.array([0.0, 0.06]), np.array([0.0, 0.08])  # human offsets from the robot
    cost = {n: robot_cost_map(setup(n).human.reward, xs, ys) for n in ("default", "nonisotropic", "aggressive")}
    ahead, beside = (1, 0), (0, 1)  # [y index, x index]
    assert cost["nonisotropic"][ahead] < cost["default"][ahead] < 0  # longer along the lane ...
    assert cost["default"][beside] < cost["nonisotropic"][beside] <= 0  # ... narrower across it
    aggressive = setup("aggressive").human.reward
    spot = robot_cost_map(aggressive, np.array([0.0]), np.array([aggressive.offset_along]))[0, 0]
    assert spot > 90 and cost["aggressive"][0, 0] < -90  # a reward at its spot ahead of the robot, a cost on contact
    assert abs(cost["aggressive"][ahead]) < abs(cost["default"][ahead]) / 4  # and no avoidance beyond the contact
    spot = setup("blindspot_protective").human.reward.spots[1].tolist()
    blind = robot_cost_map(setup("blindspot_protective").human.reward, np.array([-spot[0]]), np.array([-spot[1]]))
    plain = robot_cost_map(setup("default").human.reward, np.array([-spot[0]]), np.array([-spot[1]]))
    assert blind[0, 0] < -40 and plain[0, 0] > -1  # robot in the human's blind spot


# --------------------------------------------------------------------------- errors


@pytest.mark.parametrize("override, message", [
    ("human=obstructed_view human.view.vertex_angle_deg=200", "human.view.vertex_angle_deg must be < 180"),
    ("human=obstructed_view ~human.view", "human.view must be a mapping"),
    ("human=nonisotropic human.features.sigma_car_along=0.01", "sigma_car_along (0.01) must exceed"),
    ("human=bounded_controls human.features.a_max=2.0", "must be below the scenario's"),
    ("human=panicking scenario=merge_unbounded", "halves the control bounds, but scenario merge_unbounded has none"),
    ("human=lane_prediction human.model=exact", "human.model must be one of rollout, plan"),
    ("human=lane_prediction human.swerve.weight=nan", "human.swerve.weight must be a finite number"),
    ("human=blindspot_protective human.blindspots.spots=[[0.1]]", "human.blindspots.spots must be a non-empty list"),
    ("human=panicking human.panic.car_lengths=-1", "human.panic.car_lengths must be > 0"),
    ("human=aggressive human.attraction.sigma_along=0", "human.attraction.sigma_along must be > 0"),
])
def test_bad_values_give_a_one_line_error_naming_them(override, message):
    with pytest.raises(ValueError) as err:
        build_setup(composed(*override.split()))
    assert message in str(err.value) and "\n" not in str(err.value)
