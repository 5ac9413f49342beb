"""The merge env: API checkers, the batched vec env against single envs, rewards, catastrophes, encoding."""

from __future__ import annotations

import copy
import math
import warnings

import gymnasium as gym
import numpy as np
import pytest
import torch
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.vec_env import DummyVecEnv

import hri_bench  # noqa: F401  (registers hri_bench/Merge-v0)
from hri_bench.envs import ENV_ID
from hri_bench.envs.core import EnvConfig
from hri_bench.envs.merge_env import MergeEnv
from hri_bench.envs.vec_env import MergeVecEnv
from hri_bench.envs.world import build_world, default_config
from hri_bench.learners.ppo import PolicyRobot
from hri_bench.rollout import run_episodes


def short_world(steps: int = 4):
    """Scenario, human and env settings of the defaults with episodes of `steps` steps (resets come quickly)."""
    cfg = copy.deepcopy(default_config())
    cfg["scenario"]["episode_steps"] = steps
    return build_world(cfg)


def test_importing_hri_bench_registers_the_env_and_gym_make_builds_it():
    assert ENV_ID == "hri_bench/Merge-v0" and ENV_ID in gym.registry
    env = gym.make(ENV_ID)
    obs, info = env.reset(seed=3)
    assert isinstance(env.unwrapped, MergeEnv) and obs.shape == env.observation_space.shape and info == {}


def test_gymnasium_env_checker_passes_without_warnings():
    from gymnasium.utils.env_checker import check_env

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(MergeEnv(*short_world()), skip_render_check=True)


def test_sb3_env_checker_passes_without_warnings():
    from stable_baselines3.common.env_checker import check_env

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(MergeEnv(*short_world()), warn=True)


def test_batched_vec_env_gives_the_transitions_of_single_envs_with_the_same_seeds():
    world = short_world(steps=4)
    n, seed = 3, 11
    batched = MergeVecEnv(n, *world)
    single = make_vec_env(lambda: MergeEnv(*world), n_envs=n, vec_env_cls=DummyVecEnv)
    batched.seed(seed), single.seed(seed)
    obs_b, obs_s = batched.reset(), single.reset()
    np.testing.assert_allclose(obs_b, obs_s, atol=1e-6)
    rng = np.random.default_rng(0)
    resets = 0
    for _ in range(9):  # episodes of 4 steps: every sub-env resets twice
        actions = rng.uniform(-1, 1, (n, 2)).astype(np.float32)
        obs_b, rew_b, done_b, info_b = batched.step(actions)
        obs_s, rew_s, done_s, info_s = single.step(actions)
        np.testing.assert_allclose(obs_b, obs_s, atol=1e-6)
        np.testing.assert_allclose(rew_b, rew_s, rtol=1e-6, atol=1e-6)
        assert (done_b == done_s).all()
        for ib, is_ in zip(info_b, info_s, strict=True):
            assert ib["TimeLimit.truncated"] == is_["TimeLimit.truncated"]
            assert ib["collision"] == is_["collision"] and ib["offroad"] == is_["offroad"]
            if "terminal_observation" in is_:
                resets += 1
                np.testing.assert_allclose(ib["terminal_observation"], is_["terminal_observation"], atol=1e-6)
                assert ib["episode"]["l"] == is_["episode"]["l"]
                assert ib["episode"]["r"] == pytest.approx(is_["episode"]["r"], rel=1e-5)
    assert resets == 2 * n


def test_a_clean_episode_earns_exactly_the_reward_of_a_test_episode_with_the_same_controls():
    scenario, human, config = short_world(steps=6)
    env = MergeEnv(scenario, human, config)
    env.reset(seed=5)
    start = env.situation
    actions = np.array([[0.9, 0.3], [0.8, 0.2], [0.8, 0.0], [0.8, -0.2], [0.8, -0.2], [0.8, 0.0]], dtype=np.float32)
    env_rewards = []
    for a in actions:
        _, r, terminated, truncated, info = env.step(a)
        assert not info["collision"] and not info["offroad"]
        env_rewards.append(r)
    assert truncated and not terminated

    step = iter(actions)
    robot = PolicyRobot(lambda obs: next(step)[None], env.core.encoding, scenario.dynamics)
    ep = run_episodes(scenario, robot, human, start)
    np.testing.assert_allclose(env_rewards, ep.rewards[0], rtol=1e-12)


def test_a_forced_collision_ends_the_episode_with_the_clipped_penalty():
    scenario, human, _ = short_world(steps=50)
    env = MergeEnv(scenario, human, EnvConfig(catastrophe_penalty=321.0))
    env.reset(seed=0)
    for t in range(50):  # noqa: B007 - `t` is checked after the loop; full throttle, straight: into the truck ahead in the robot's lane
        _, reward, terminated, truncated, info = env.step(np.array([1.0, 0.0], dtype=np.float32))
        if terminated:
            break
        assert reward == info["step_reward"] and not truncated
    assert terminated and t < 49 and info["collision"]
    assert reward == -321.0 and info["step_reward"] > -321.0  # the step's own reward was milder


def test_driving_off_the_road_ends_the_episode_and_the_vec_env_resets_that_sub_env():
    env = MergeVecEnv(2, *short_world(steps=50))
    env.seed(1)
    env.reset()
    for _ in range(50):  # sub-env 0 steers hard left, sub-env 1 keeps straight
        obs, rewards, dones, infos = env.step(np.array([[0.8, 1.0], [0.8, 0.0]], dtype=np.float32))
        if dones[0]:
            break
    assert dones[0] and infos[0]["offroad"] and not infos[0]["TimeLimit.truncated"]
    assert rewards[0] == -1000.0 and infos[0]["episode"]["r"] < -1000.0
    assert not np.allclose(obs[0], infos[0]["terminal_observation"])  # a fresh start
    assert obs[0][0] == 0.0 and obs[0][2] == 0.0  # robot back in the middle lane, heading up the road


def test_the_plan_the_human_sees_is_the_action_then_constant_velocity():
    scenario, _, config = short_world()
    enc = config.encoding(scenario)
    sit = scenario.sample_starts(3, torch.Generator().manual_seed(0))
    controls = enc.controls(np.array([[0.5, -0.25], [2.0, 0.0], [-1.0, 1.0]]))
    assert controls.tolist() == [[0.5, -0.25], [1.0, 0.0], [-1.0, 1.0]]  # clipped to the box, scaled by a_max, w_max
    plan = enc.plan(scenario.dynamics, sit.x_R, controls)
    assert plan.shape == (3, config.horizon, 2) and torch.equal(plan[:, 0], controls)
    states = scenario.dynamics.rollout(sit.x_R, plan)
    torch.testing.assert_close(states[:, 1:, 2], states[:, :1, 2].expand(-1, config.horizon - 1))  # speed kept
    torch.testing.assert_close(states[:, 1:, 3], states[:, :1, 3].expand(-1, config.horizon - 1))  # heading kept


def test_observations_do_not_change_when_the_whole_scene_moves_along_the_road():
    scenario, _, config = short_world()
    enc = config.encoding(scenario)
    sit = scenario.sample_starts(4, torch.Generator().manual_seed(2))
    moved = type(sit)(sit.x_R + torch.tensor([0, 7.0, 0, 0]), sit.x_H + torch.tensor([0, 7.0, 0, 0]),
                      sit.trucks + torch.tensor([0, 7.0, 0]))
    np.testing.assert_allclose(enc.observe(sit), enc.observe(moved), atol=1e-5)
    assert enc.observe(sit).dtype == np.float32 and enc.observe(sit).shape == (4, 3 + 4 + 3 * len(scenario.truck_lanes))


@pytest.mark.parametrize("env_cfg, message", [
    ({"bogus": 1}, "learner.env: unknown key(s) ['bogus']"),
    ({"catastrophe_penalty": -1.0}, "env.catastrophe_penalty must be a finite number >= 0"),
    ({"catastrophe_penalty": math.inf}, "env.catastrophe_penalty must be a finite number >= 0"),
    ({"action_scale": [1.0, 0.0]}, "env.action_scale must be two finite numbers > 0"),
    ({"position_scale": 0}, "env.position_scale must be a finite number > 0"),
])
def test_bad_env_settings_give_a_one_line_error_naming_them(env_cfg, message):
    with pytest.raises(ValueError) as err:
        EnvConfig.from_config(env_cfg, horizon=5)
    assert message in str(err.value) and "\n" not in str(err.value)


def test_bad_actions_and_sizes_are_rejected():
    world = short_world()
    env = MergeVecEnv(2, *world)
    env.reset()
    with pytest.raises(ValueError, match=r"actions must have shape \(batch, 2\)"):
        env.step(np.zeros((2, 3), dtype=np.float32))
    with pytest.raises(ValueError, match="actions must be finite"):
        env.step(np.full((2, 2), np.nan, dtype=np.float32))
    with pytest.raises(ValueError, match="n_envs must be an integer >= 1"):
        MergeVecEnv(0, *world)
