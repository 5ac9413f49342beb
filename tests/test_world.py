"""The merge world: dynamics, features, linear rewards and start distributions, against hand computations."""

from __future__ import annotations

import math

import numpy as np
import pytest
import torch

from hri_bench.world.dynamics import DTYPE, Dynamics
from hri_bench.world.features import FeatureParams, car_features
from hri_bench.world.rewards import LinearReward
from hri_bench.world.road import Road

# --------------------------------------------------------------------------- dynamics


def test_step_matches_hand_computed_semi_implicit_euler():
    """One step: speed and heading update first, the position moves with the new ones."""
    dyn = Dynamics(dt=0.2, friction=0.7)
    x, y, v, alpha = 0.1, 0.2, 0.8, 1.4
    a, omega = 0.5, 0.3
    v1 = v + 0.2 * (a - 0.7 * v)  # 0.788
    alpha1 = alpha + 0.2 * omega  # 1.46
    expected = [x + 0.2 * v1 * math.cos(alpha1), y + 0.2 * v1 * math.sin(alpha1), v1, alpha1]

    out = dyn.step(torch.tensor([x, y, v, alpha], dtype=DTYPE), torch.tensor([a, omega], dtype=DTYPE))

    assert out.dtype == DTYPE
    torch.testing.assert_close(out, torch.tensor(expected, dtype=DTYPE), rtol=0, atol=1e-15)


def test_rollout_equals_repeated_step(scenario):
    """rollout (cumulative sums) gives the same states as stepping one control at a time."""
    g = torch.Generator().manual_seed(0)
    x0 = torch.tensor([[0.0, 0.0, 0.85, math.pi / 2], [-0.13, -0.2, 0.5, 1.3], [0.13, 0.1, 1.2, 1.8]],
                      dtype=DTYPE)
    u = 0.5 * torch.randn(3, 7, 2, generator=g, dtype=DTYPE)
    dyn = scenario.dynamics

    traj = dyn.rollout(x0, u)

    x, stepped = x0, []
    for t in range(u.shape[1]):
        x = dyn.step(x, u[:, t])
        stepped.append(x)
    assert traj.shape == (3, 7, 4)
    torch.testing.assert_close(traj, torch.stack(stepped, dim=1), rtol=0, atol=1e-12)


def test_hard_braking_stops_the_car_but_never_reverses(scenario):
    """With the speed floor, v stays >= 0 and y never decreases; without it the car would back up."""
    x0 = torch.tensor([[0.0, 0.0, 0.85, math.pi / 2]], dtype=DTYPE)
    u = torch.zeros(1, 30, 2, dtype=DTYPE)
    u[..., 0] = -5.0

    traj = scenario.dynamics.rollout(x0, u)

    assert (traj[..., 2] >= 0).all()
    assert traj[0, -1, 2] < 1e-6  # it does come to a stop (the smooth floor leaves ~1e-24)
    assert (torch.diff(traj[0, :, 1]) >= 0).all()
    unfloored = Dynamics(dt=scenario.dynamics.dt, friction=scenario.dynamics.friction, min_speed=None)
    assert unfloored.rollout(x0, u)[0, -1, 2] < 0  # the floor is what prevents reversing


def test_constant_velocity_controls_keep_speed_and_heading(scenario):
    """a = friction * v and omega = 0 hold speed and heading over the horizon; the car moves straight."""
    dyn = scenario.dynamics
    x0 = torch.tensor([[0.0, 0.0, 0.85, math.pi / 2], [0.13, -0.3, 0.4, 1.2]], dtype=DTYPE)

    u = dyn.constant_velocity_controls(x0, 6)
    traj = dyn.rollout(x0, u)

    assert u.shape == (2, 6, 2)
    torch.testing.assert_close(traj[..., 2], x0[:, None, 2].expand(-1, 6), rtol=0, atol=1e-14)
    torch.testing.assert_close(traj[..., 3], x0[:, None, 3].expand(-1, 6), rtol=0, atol=0)
    step = torch.stack([traj[:, -1, 0] - x0[:, 0], traj[:, -1, 1] - x0[:, 1]], -1)
    expected = 6 * dyn.dt * x0[:, 2, None] * torch.stack([torch.cos(x0[:, 3]), torch.sin(x0[:, 3])], -1)
    torch.testing.assert_close(step, expected, rtol=0, atol=1e-14)


# --------------------------------------------------------------------------- features


@pytest.fixture(scope="module")
def params() -> FeatureParams:
    """Explicit feature constants (independent of the tuned config), used by the hand computations below."""
    return FeatureParams(sigma_car_along=0.05, sigma_car_across=0.05, car_offset_along=0.0, sigma_lane=0.0325,
                         wall_scale=0.01, control_scale=0.05, a_max=1.0, w_max=1.0, sigma_truck_along=0.12,
                         sigma_truck_across=0.04)


def one_feature(name, params, road, x, y, *, y_prev=0.0, a=0.0, w=0.0, cars=None, trucks=None):
    """Feature `name` of a single car at (x, y) for a single step, as a Python float."""
    state = torch.tensor([[[x, y, 0.85, math.pi / 2]]], dtype=DTYPE)
    control = torch.tensor([[[a, w]]], dtype=DTYPE)
    others = None if cars is None else torch.tensor([[cars]], dtype=DTYPE)
    trk = None if trucks is None else torch.tensor([[trucks]], dtype=DTYPE)
    f = car_features((name,), params, road, state, torch.tensor([[y_prev]], dtype=DTYPE), control,
                     cars=others, trucks=trk)
    assert f.shape == (1, 1, 1)
    return f.item()


def test_car_feature_is_isotropic_gaussian(params, scenario):
    """car = sum over other cars of exp(-d^2 / (2 * 0.05^2))."""
    cars = [[0.03, 0.52], [-0.01, 0.46]]  # this car is at (0.01, 0.5)
    expected = sum(math.exp(-((cx - 0.01) ** 2 + (cy - 0.5) ** 2) / (2 * 0.05**2)) for cx, cy in cars)
    got = one_feature("car", params, scenario.road, 0.01, 0.5, cars=cars)
    assert got == pytest.approx(expected, rel=1e-12)
    assert got == pytest.approx(math.exp(-(0.02**2 + 0.02**2) / 0.005)
                                + math.exp(-(0.02**2 + 0.04**2) / 0.005))


def test_lane_feature_sums_gaussians_at_the_four_edges(params, scenario):
    """lane = sum over edges -0.195, -0.065, 0.065, 0.195 of exp(-(x - e)^2 / (2 * 0.0325^2))."""
    x = 0.04
    expected = sum(math.exp(-((x - e) ** 2) / (2 * 0.0325**2)) for e in (-0.195, -0.065, 0.065, 0.195))
    assert one_feature("lane", params, scenario.road, x, 0.0) == pytest.approx(expected, rel=1e-12)


def test_progress_feature_is_the_forward_step(params, scenario):
    """progress = y_{t+1} - y_t."""
    assert one_feature("progress", params, scenario.road, 0.0, 0.537, y_prev=0.452) == pytest.approx(0.085)


def test_control_feature_bounds_both_signs(params, scenario):
    """control = exp((a-1)/s) + exp((-a-1)/s) + exp((w-1)/s) + exp((-w-1)/s), s = 0.05."""
    a, w, s = 0.96, -0.93, 0.05
    expected = (math.exp((a - 1) / s) + math.exp((-a - 1) / s)
                + math.exp((w - 1) / s) + math.exp((-w - 1) / s))
    got = one_feature("control", params, scenario.road, 0.0, 0.0, a=a, w=w)
    assert got == pytest.approx(expected, rel=1e-12)
    # braking hard costs as much as accelerating hard
    assert (one_feature("control", params, scenario.road, 0.0, 0.0, a=-0.96)
            == pytest.approx(one_feature("control", params, scenario.road, 0.0, 0.0, a=0.96), rel=1e-12))


@pytest.mark.parametrize("x", [-0.2, 0.0, 0.19])
def test_offroad_feature_is_two_exponential_walls(params, scenario, x):
    """offroad = exp((R_l - x)/s) + exp((x - R_r)/s) with R_l = -0.195, R_r = 0.195, s = 0.01."""
    expected = math.exp((-0.195 - x) / 0.01) + math.exp((x - 0.195) / 0.01)
    assert one_feature("offroad", params, scenario.road, x, 0.0) == pytest.approx(expected, rel=1e-12)


def test_truck_feature_is_elongated_along_the_lane(params, scenario):
    """truck = exp(-dx^2/(2*0.04^2) - dy^2/(2*0.12^2)): wider along the lane than across it."""
    trucks = [[0.02, 0.6]]  # this car is at (0.0, 0.5): 0.02 across, 0.1 along
    expected = math.exp(-0.5 * ((0.02 / 0.04) ** 2 + (0.1 / 0.12) ** 2))
    got = one_feature("truck", params, scenario.road, 0.0, 0.5, trucks=trucks)
    assert got == pytest.approx(expected, rel=1e-12)
    along = one_feature("truck", params, scenario.road, 0.0, 0.5, trucks=[[0.0, 0.55]])
    across = one_feature("truck", params, scenario.road, 0.0, 0.5, trucks=[[0.05, 0.5]])
    assert along > across


def test_linear_reward_is_theta_dot_features(scenario):
    """The reward of a one-step plan is theta . phi at the post-control state."""
    reward = LinearReward({"progress": 25.0, "lane": -5.0}, scenario.human_params, scenario.road,
                          scenario.dynamics)
    x0 = torch.tensor([[0.02, 0.0, 0.85, math.pi / 2]], dtype=DTYPE)
    u = torch.tensor([[[0.85, 0.0]]], dtype=DTYPE)  # constant velocity: moves 0.085 straight up

    got = reward(x0, u, None, None)

    lane = sum(math.exp(-((0.02 - e) ** 2) / (2 * 0.0325**2)) for e in (-0.195, -0.065, 0.065, 0.195))
    assert got.item() == pytest.approx(25.0 * 0.085 - 5.0 * lane, rel=1e-12)


# --------------------------------------------------------------------------- rewards: validation


@pytest.mark.parametrize("weights, bad", [
    ({"car": -50.0, "speed": 1.0}, "speed"),
    ({"lane": float("nan")}, "lane"),
    ({"progress": float("inf")}, "progress"),
    ({"control": "heavy"}, "control"),
])
def test_linear_reward_rejects_bad_weights_naming_the_feature(scenario, weights, bad):
    """Unknown feature names and non-finite weights are ValueErrors that say which feature."""
    with pytest.raises(ValueError, match=bad):
        LinearReward(weights, scenario.human_params, scenario.road, scenario.dynamics)


def test_scenario_rejects_bad_robot_weights(scenario_cfg):
    """The check also guards the robot's weights read from the scenario config."""
    from hri_bench.world.scenario import Scenario

    cfg = {**scenario_cfg, "robot_weights": {**scenario_cfg["robot_weights"], "truck": float("nan")}}
    with pytest.raises(ValueError, match="truck"):
        Scenario.from_config(cfg)


# --------------------------------------------------------------------------- scenario starts


def test_test_starts_are_deterministic(scenario):
    """The fixed test episodes are the same tensors on every call, whatever the global RNG state."""
    torch.manual_seed(1)
    a = scenario.test_starts(6)
    torch.manual_seed(2)
    b = scenario.test_starts(6)
    for name in ("x_R", "x_H", "trucks"):
        assert torch.equal(getattr(a, name), getattr(b, name)), name


def test_test_episodes_are_a_fixed_design_concentrated_on_the_close_gaps(scenario):
    """50 test starts: the robot in the middle lane, the human behind it, mostly in the left lane; 3 in 4 of the
    left-lane gaps below close_gap; speeds within the test ranges; fewer episodes are a prefix of more."""
    n, d = 50, scenario.test
    sit = scenario.test_starts(n)
    left, middle = scenario.road.centres[0], scenario.road.centres[1]
    assert sit.batch == n and sit.x_R.dtype == DTYPE
    assert (sit.x_R[:, 0] == middle).all()
    in_left = sit.x_H[:, 0] == left
    assert ((sit.x_H[:, 0] == middle) | in_left).all() and 0.7 <= in_left.double().mean() <= 0.9
    gaps = sit.x_R[:, 1] - sit.x_H[:, 1]
    assert ((gaps >= d.gap[0]) & (gaps <= d.gap[1])).all()
    assert (gaps[~in_left] >= d.min_gap_same_lane).all()  # a human in the robot's lane starts clear of it
    assert abs((gaps[in_left] <= d.close_gap).double().mean() - d.close_fraction) < 0.1
    (h_lo, h_hi), (r_lo, r_hi) = d.human_speed, d.robot_speed
    assert ((sit.x_H[:, 2] >= h_lo) & (sit.x_H[:, 2] <= h_hi)).all() and sit.x_H[:, 2].std() > 0.03
    assert ((sit.x_R[:, 2] >= r_lo) & (sit.x_R[:, 2] <= r_hi)).all() and sit.x_R[:, 2].std() > 0.02
    torch.testing.assert_close(sit.x_H[:, 3], torch.full((n,), math.pi / 2, dtype=DTYPE))
    few = scenario.test_starts(4)
    assert torch.equal(few.x_H, sit.x_H[:4]) and torch.equal(few.x_R, sit.x_R[:4])


def test_sample_starts_respect_the_training_ranges(scenario):
    """Every sampled start lies in the configured ranges, and both human lanes occur."""
    n = 400
    sit = scenario.sample_starts(n, torch.Generator().manual_seed(3))
    dist, centres = scenario.train, scenario.road.centres

    gap = sit.x_R[:, 1] - sit.x_H[:, 1]
    assert ((gap >= dist.gap[0]) & (gap <= dist.gap[1])).all()
    assert ((sit.x_H[:, 2] >= dist.human_speed[0]) & (sit.x_H[:, 2] <= dist.human_speed[1])).all()
    assert ((sit.x_R[:, 2] >= dist.robot_speed[0]) & (sit.x_R[:, 2] <= dist.robot_speed[1])).all()
    lanes = scenario.road.lane_of(sit.x_H[:, 0])
    assert set(lanes.tolist()) == set(dist.human_lanes)
    torch.testing.assert_close(sit.x_H[:, 0], torch.tensor(centres, dtype=DTYPE)[lanes], rtol=0, atol=0)
    assert (sit.x_R[:, 0] == centres[scenario.robot_lane]).all()
    assert (sit.x_H[:, 3] == math.pi / 2).all() and (sit.x_R[:, 3] == math.pi / 2).all()
    # trucks: one per truck lane, `ahead` in front of the robot, at the truck speed
    assert sit.trucks.shape == (n, len(scenario.truck_lanes), 3)
    torch.testing.assert_close(sit.trucks[0, :, 0], torch.tensor([centres[i] for i in scenario.truck_lanes],
                                                                 dtype=DTYPE))
    assert (sit.trucks[..., 1] == scenario.truck_ahead).all()
    assert (sit.trucks[..., 2] == scenario.truck_speed).all()
    # same generator seed, same starts
    again = scenario.sample_starts(n, torch.Generator().manual_seed(3))
    assert torch.equal(again.x_H, sit.x_H) and torch.equal(again.x_R, sit.x_R)


def test_road_default_edges():
    """Road edges are the lane boundaries, left road edge first."""
    road = Road()
    assert road.edges == pytest.approx((-0.195, -0.065, 0.065, 0.195))
    assert (road.left, road.right) == pytest.approx((-0.195, 0.195))


def test_unbounded_scenario_swaps_the_control_bound_for_quadratic_effort(scenario_cfg):
    """merge_unbounded: no bounded-control feature in either reward; a finite effort cost instead."""
    from conftest import load_conf

    from hri_bench.humans.default import DefaultHuman
    from hri_bench.world.scenario import Scenario

    cfg = {**scenario_cfg, "name": "merge_unbounded", "control_bounds": False, "effort_weight": -0.6}
    scen = Scenario.from_config(cfg)
    assert "control" not in scen.robot_reward.names and "effort" in scen.robot_reward.names
    human = DefaultHuman(scen, load_conf("human", "default"))
    assert "control" not in human.reward.names
    assert human.reward.theta[human.reward.names.index("effort")] == -0.6


def test_speed_floor_is_smooth_and_exact_away_from_zero(scenario):
    """Gradients survive braking to a stop (Newton needs them), and cruising speeds are untouched."""
    dyn = scenario.dynamics
    x0 = torch.tensor([[0.0, 0.0, 0.2, math.pi / 2]], dtype=DTYPE)
    u = torch.full((1, 5, 2), -3.0, dtype=DTYPE).requires_grad_(True)
    (g,) = torch.autograd.grad(dyn.rollout(x0, u)[..., 1].sum(), u)
    assert (g[0, :, 0].abs() > 0).all()  # a hard clamp would give exactly 0 here
    cruise = torch.tensor([[0.0, 0.0, 0.85, math.pi / 2]], dtype=DTYPE)
    plain = Dynamics(dt=dyn.dt, friction=dyn.friction, min_speed=None)
    u2 = torch.full((1, 5, 2), 0.5, dtype=DTYPE)
    assert torch.equal(dyn.rollout(cruise, u2), plain.rollout(cruise, u2))


def test_training_starts_never_overlap_the_robot(scenario):
    """A human sampled into the robot's lane starts at least min_gap_same_lane behind it."""
    sit = scenario.sample_starts(500, torch.Generator().manual_seed(3))
    same = sit.x_H[:, 0] == sit.x_R[:, 0]
    gaps = sit.x_R[:, 1] - sit.x_H[:, 1]
    assert same.any() and (gaps[same] >= scenario.train.min_gap_same_lane - 1e-12).all()
    assert (gaps[~same] < scenario.train.min_gap_same_lane).any()  # other lanes keep the close gaps


def test_contacts_are_one_definition_for_numpy_episodes_and_torch_env_states(scenario):
    """Boxes overlap within a car length/width (or half car + half truck); offroad means any part past an edge."""
    sc, centre, up = scenario, scenario.road.centres[0], math.pi / 2
    robot, human, far_truck = [centre, 0.0, 1, up], [centre, -0.5, 1, up], [centre + 0.5, 2.0, 0.0]
    cases = {  # name: robot, human, truck -> (car hit, truck hit, offroad)
        "clear": (robot, human, far_truck, (0, 0, 0)),
        "car behind": (robot, [centre, -0.9 * sc.car_length, 1, up], far_truck, (1, 0, 0)),
        "car beside": (robot, [centre + 0.9 * sc.car_width, 0, 1, up], far_truck, (1, 0, 0)),
        "truck ahead": (robot, human, [centre, 0.99 * (sc.car_length + sc.truck_length) / 2, 0.0], (0, 1, 0)),
        "robot offroad": ([sc.road.left + 0.4 * sc.car_width, 0.0, 1, up], human, far_truck, (0, 0, 1)),
        "human offroad": (robot, [sc.road.right - 0.4 * sc.car_width, -0.5, 1, up], far_truck, (0, 0, 1)),
    }
    x_R, x_H, trucks = (np.array([c[i] for c in cases.values()], dtype=float) for i in range(3))
    trucks = trucks[:, None, :]  # one truck each

    from_numpy = sc.contacts(x_R, x_H, trucks)
    from_torch = sc.contacts(*(torch.tensor(a, dtype=DTYPE) for a in (x_R, x_H, trucks)))

    for k, (name, case) in enumerate(cases.items()):
        assert tuple(int(m[k]) for m in from_numpy) == case[3], name
    for a, b in zip(from_numpy, from_torch, strict=True):
        assert np.array_equal(a, b.numpy())
    no_trucks = sc.contacts(x_R, x_H, trucks[:, :0])[1]
    assert not no_trucks.any()
