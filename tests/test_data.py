"""Data collection: each collector returns exactly n executed steps of its own distribution; dataset files."""

from __future__ import annotations

import math
import zipfile

import numpy as np
import pytest
import torch
from helpers import load_conf

from hri_bench.data.collect import Collector, generator
from hri_bench.data.dataset import Dataset, DatasetError
from hri_bench.planning.human_model import ConstantVelocityModel

EPISODE = 3  # steps per collection episode: n = 7 takes three episodes and cuts the last


@pytest.fixture(scope="module")
def data_cfg() -> dict:
    cfg = load_conf("data", "default")
    cfg["episode_steps"] = EPISODE
    return cfg


@pytest.fixture(scope="module")
def collector(scenario, human, make_planner, data_cfg) -> Collector:
    return Collector(scenario, human, make_planner(starts=("warm",)), data_cfg, seed=5)


@pytest.fixture(scope="module")
def planning_collector(scenario, human, make_planner, data_cfg) -> Collector:
    """A cheap planner (5 outer iterations): the tests check what is executed, not how good the plan is."""
    return Collector(scenario, human, make_planner(starts=("warm",), outer_max_iter=5), data_cfg, seed=5)


@pytest.fixture(scope="module")
def isolation(collector) -> Dataset:
    return collector.isolation(7)


@pytest.fixture(scope="module")
def off_policy(collector) -> Dataset:
    return collector.off_policy(7)


def assert_executed_steps(scenario, data: Dataset, n: int) -> None:
    """n rows, episode-major, each state the step of the previous row's state under its executed control."""
    assert len(data) == n
    assert data.episode.tolist() == [i // EPISODE for i in range(n)]
    assert data.t.tolist() == [i % EPISODE for i in range(n)]
    dyn = scenario.dynamics
    same = data.episode[1:] == data.episode[:-1]
    for car in ("R", "H"):
        x, u = torch.as_tensor(getattr(data, f"x_{car}")), torch.as_tensor(getattr(data, f"u_{car}"))
        stepped = dyn.step(x[:-1], u[:-1]).numpy()
        np.testing.assert_allclose(stepped[same], getattr(data, f"x_{car}")[1:][same], rtol=0, atol=1e-12)


def assert_constant_velocity(scenario, data: Dataset) -> None:
    """The robot keeps its speed and heading: a = friction * v, omega = 0, speed and heading unchanged."""
    np.testing.assert_allclose(data.u_R[:, 0], scenario.dynamics.friction * data.x_R[:, 2], rtol=1e-12)
    assert (data.u_R[:, 1] == 0).all()
    for ep in np.unique(data.episode):
        rows = data.x_R[data.episode == ep]
        np.testing.assert_allclose(rows[:, 2:], rows[:1, 2:].repeat(len(rows), 0), rtol=1e-12)


def test_isolation_data_is_the_human_alone(scenario, data_cfg, isolation):
    """Exactly n steps; no trucks; the robot parked `robot_behind` back, at constant velocity, out of reach."""
    assert_executed_steps(scenario, isolation, 7)
    assert isolation.kind == "isolation" and isolation.trucks.shape == (7, 0, 3)
    assert_constant_velocity(scenario, isolation)
    starts = isolation.t == 0
    np.testing.assert_allclose(isolation.x_H[starts, 1] - isolation.x_R[starts, 1], data_cfg["isolation"]["robot_behind"])
    assert (isolation.x_H[:, 1] - isolation.x_R[:, 1] > 2.5).all()
    centres = np.asarray(scenario.road.centres)
    off_centre = np.abs(isolation.x_H[starts, 0, None] - centres).min(1)
    assert (off_centre <= data_cfg["isolation"]["lateral_offset"] + 1e-12).all()
    lo, hi = data_cfg["isolation"]["human_speed"]
    assert ((isolation.x_H[starts, 2] >= lo) & (isolation.x_H[starts, 2] <= hi)).all()


def test_off_policy_data_has_the_robot_at_constant_velocity_near_the_human(scenario, data_cfg, off_policy):
    """Exactly n steps; trucks as in the scenario; the robot keeps its velocity from a start near the human."""
    cfg = data_cfg["off_policy"]
    assert_executed_steps(scenario, off_policy, 7)
    assert off_policy.kind == "off_policy" and off_policy.trucks.shape == (7, len(scenario.truck_lanes), 3)
    assert_constant_velocity(scenario, off_policy)
    s = off_policy.t == 0
    rel = off_policy.x_R[s, 1] - off_policy.x_H[s, 1]
    lo, hi = cfg["relative_y"]
    assert ((rel >= lo - cfg["min_gap_same_lane"]) & (rel <= hi + cfg["min_gap_same_lane"])).all()
    lanes_R = scenario.road.lane_of(torch.as_tensor(off_policy.x_R[s, 0])).tolist()
    lanes_H = scenario.road.lane_of(torch.as_tensor(off_policy.x_H[s, 0])).tolist()
    assert set(lanes_R) <= set(cfg["robot_lanes"]) and set(lanes_H) <= set(cfg["human_lanes"])
    same = np.asarray(lanes_R) == np.asarray(lanes_H)
    assert (np.abs(rel[same]) >= cfg["min_gap_same_lane"] - 1e-12).all()


@pytest.mark.parametrize("kind, n", [("idealized", 2), ("on_policy", 4), ("unmodified", 4)])
def test_planning_collectors_execute_the_planners_first_action(scenario, human, planning_collector, kind, n):
    """Robot plans from training starts: its first executed action is the planner's plan under the model.

    (idealized plans through the oracle's best responses, the costly one: one short episode.)"""
    collector = planning_collector
    model = human.true_model() if kind == "idealized" else ConstantVelocityModel(scenario.dynamics, 5)
    data = collector.idealized(n) if kind == "idealized" else getattr(collector, kind)(model, n)
    assert_executed_steps(scenario, data, n)
    assert data.kind == kind
    starts = scenario.sample_starts(math.ceil(n / EPISODE), generator(collector.seed, kind, 0))
    np.testing.assert_allclose(data.x_R[data.t == 0], starts.x_R.numpy(), rtol=0, atol=0)
    np.testing.assert_allclose(data.x_H[data.t == 0], starts.x_H.numpy(), rtol=0, atol=0)
    plan = collector.planner.plan(starts, model)
    np.testing.assert_allclose(data.u_R[data.t == 0], plan.u_R[:, 0].numpy(), rtol=0, atol=1e-10)
    cv = scenario.dynamics.constant_velocity_controls(torch.as_tensor(data.x_R), 1)[:, 0].numpy()
    assert np.abs(data.u_R - cv).max() > 1e-3  # it plans: not the constant-velocity robot


def test_collection_is_reproducible_and_tags_give_independent_draws(collector, isolation):
    again = collector.isolation(7)
    for f in ("x_R", "x_H", "u_R", "u_H"):
        np.testing.assert_array_equal(getattr(again, f), getattr(isolation, f))
    other = collector.isolation(7, tag=1)
    assert not np.array_equal(other.x_H, isolation.x_H)


def test_a_zero_budget_collects_nothing_and_a_negative_one_is_an_error(scenario, collector):
    empty = collector.off_policy(0)
    assert len(empty) == 0 and empty.trucks.shape == (0, len(scenario.truck_lanes), 3)
    with pytest.raises(ValueError, match="need n_steps >= 0"):
        collector.off_policy(-1)


# --------------------------------------------------------------------------- files


def test_save_and_load_round_trip(tmp_path, off_policy):
    off_policy.save(tmp_path / "d.npz")
    back = Dataset.load(tmp_path / "d.npz")
    assert back.kind == "off_policy" and len(back) == 7
    for f in ("x_R", "x_H", "trucks", "u_R", "u_H", "episode", "t"):
        np.testing.assert_array_equal(getattr(back, f), getattr(off_policy, f))
        assert getattr(back, f).dtype == getattr(off_policy, f).dtype
    np.testing.assert_array_equal(back.segment_starts(2), off_policy.segment_starts(2))


def _rewrite(src, dst, drop: str | None = None, **replace) -> None:
    """Copy the .npz at src to dst without array `drop` and with arrays replaced."""
    with np.load(src) as z:
        arrays = {k: z[k] for k in z.files if k != drop}
    arrays.update(replace)
    np.savez(dst, **arrays)


def _broken(tmp_path, good, how: str):
    bad = tmp_path / f"{how}.npz"
    raw = good.read_bytes()
    if how == "corrupt":
        bad.write_bytes(b"not a zip file at all" * 10)
    elif how == "truncated":
        bad.write_bytes(raw[: len(raw) // 2])
    elif how == "flipped":  # a compressed-looking member with damaged bytes in the middle
        mid = len(raw) // 2
        bad.write_bytes(raw[:mid] + bytes(b ^ 0xFF for b in raw[mid:mid + 64]) + raw[mid + 64:])
    elif how == "schema":
        _rewrite(good, bad, schema_version=np.int64(99))
    elif how == "no_schema":
        _rewrite(good, bad, drop="schema_version")
    elif how == "missing":
        _rewrite(good, bad, drop="u_H")
    elif how == "shape":
        _rewrite(good, bad, u_H=np.zeros((7, 3)))
    elif how == "nonfinite":
        with np.load(good) as z:
            x = z["x_H"].copy()
        x[2, 1] = np.nan
        _rewrite(good, bad, x_H=x)
    elif how == "extra":
        _rewrite(good, bad, plans=np.zeros((7, 5, 2)))
    elif how == "absent":
        pass
    return bad


@pytest.mark.parametrize("how, message", [
    ("corrupt", "not a readable hri_bench dataset"),
    ("truncated", "not a readable hri_bench dataset"),
    ("flipped", "not a readable hri_bench dataset"),
    ("absent", "not a readable hri_bench dataset"),
    ("schema", "schema version 99"),
    ("no_schema", "schema version None"),
    ("missing", "lacks array(s) ['u_H']"),
    ("shape", "array u_H has shape (7, 3)"),
    ("nonfinite", "array x_H"),
    ("extra", "unexpected array(s) ['plans']"),
])
def test_a_bad_file_gives_a_one_line_dataset_error_naming_it(tmp_path, off_policy, how, message):
    good = tmp_path / "good.npz"
    off_policy.save(good)
    bad = _broken(tmp_path, good, how)
    with pytest.raises(DatasetError) as err:
        Dataset.load(bad)
    text = str(err.value)
    assert str(bad) in text and message in text and "\n" not in text


def test_flipped_bytes_fixture_really_damages_the_archive(tmp_path, off_policy):
    """Guard for the test above: the 'flipped' file is not a valid archive any more."""
    good = tmp_path / "good.npz"
    off_policy.save(good)
    bad = _broken(tmp_path, good, "flipped")
    with pytest.raises((zipfile.BadZipFile, ValueError, OSError, EOFError)):
        with np.load(bad) as z:
            for k in z.files:
                z[k]
