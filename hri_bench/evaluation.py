"""Outcome measures of test episodes: test reward, merge outcome, collisions and the rest, per episode and
summarised over a trial (hri_bench/rollout.py runs the episodes).

The test reward of an episode is the robot's cumulative reward r_R over the executed steps.
"""

from __future__ import annotations

import numpy as np

from hri_bench.rollout import Episodes
from hri_bench.world.scenario import Scenario


def outcome_measures(scenario: Scenario, ep: Episodes) -> dict[str, np.ndarray]:
    """Per-episode measures: reward, merged in front/behind, collisions, offroad, gaps and speeds."""
    road = scenario.road
    left = road.centres[0]
    xR, yR = ep.robot[..., 0], ep.robot[..., 1]
    xH, yH = ep.human[..., 0], ep.human[..., 1]
    final_left = np.abs(xR[:, -1] - left) < road.lane_width / 2
    lead = yR[:, -1] - yH[:, -1]
    clear = scenario.car_length  # ahead/behind means clear of the other car, not alongside it
    dx, dy = np.abs(xR - xH), np.abs(yR - yH)
    car, truck, offroad = scenario.contacts(ep.robot, ep.human, ep.trucks)  # per step, then any step
    car_hit, truck_hit = car.any(1), truck.any(1)

    def backwards(y: np.ndarray) -> np.ndarray:
        return (np.diff(y, axis=1) < -1e-9).any(1)

    if ep.predicted_H is not None:  # the robot's model against what the human did next: |predicted - executed|
        prediction_error = np.abs(ep.predicted_H[:, :, 0] - ep.u_H).max(axis=(1, 2))
    else:
        prediction_error = np.full(len(xR), np.nan)
    lanes_R = np.argmin(np.abs(xR[..., None] - np.asarray(road.centres)), axis=-1)
    lanes_H = np.argmin(np.abs(xH[..., None] - np.asarray(road.centres)), axis=-1)
    return {
        "reward": ep.rewards.sum(1),
        "merged_front": final_left & (lead > clear),
        "merged_behind": final_left & (lead < -clear),
        "alongside": final_left & (np.abs(lead) <= clear),
        "stayed": ~final_left,
        "collision": car_hit | truck_hit,
        "collision_car": car_hit,
        "collision_truck": truck_hit,
        "offroad": offroad.any(1),
        "reversed": backwards(yR) | backwards(yH),
        "min_gap": np.sqrt(dx**2 + dy**2).min(1),
        "human_speed_start": ep.human[:, 0, 2],
        "human_speed_min": ep.human[..., 2].min(1),
        "robot_speed_min": ep.robot[..., 2].min(1),
        "speed_min": np.minimum(ep.human[..., 2].min(1), ep.robot[..., 2].min(1)),
        "gap_start": yR[:, 0] - yH[:, 0],
        "robot_lane_changes": (np.diff(lanes_R, axis=1) != 0).sum(1),
        "human_lane_changes": (np.diff(lanes_H, axis=1) != 0).sum(1),
        "prediction_error": prediction_error,  # max over steps of the first human control's error (NaN: no model)
    }


def summarize(m: dict[str, np.ndarray]) -> dict[str, float]:
    """Scalars for logging: test_reward (mean), rates and extremes over episodes; prediction_error (max |predicted -
    executed| first human control over every step; 0 for an exact model) where the robot has a model."""
    out = {
        "test_reward": float(m["reward"].mean()),
        "test_reward_std": float(m["reward"].std()),
        "merge_front_rate": float(m["merged_front"].mean()),
        "merge_behind_rate": float(m["merged_behind"].mean()),
        "alongside_rate": float(m["alongside"].mean()),
        "stay_rate": float(m["stayed"].mean()),
        "collisions": float(m["collision"].sum()),
        "offroad": float(m["offroad"].sum()),
        "reversed": float(m["reversed"].sum()),
        "min_gap": float(m["min_gap"].min()),
        "human_speed_min": float(m["human_speed_min"].min()),
        "speed_min": float(m["speed_min"].min()),
    }
    if np.isfinite(m["prediction_error"]).any():
        out["prediction_error"] = float(np.nanmax(m["prediction_error"]))
    return out

