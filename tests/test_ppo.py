"""The ppo learner: tiny trials (4 sub-envs, 32-step rollouts, 5-step episodes) through `run_trial`."""

from __future__ import annotations

import json

import numpy as np
import pytest
import torch
from helpers import NO_PLOTS, composed, short_test

from hri_bench.learners.ppo import PPOSettings
from hri_bench.trial import build_setup, run_trial

TINY = ["learner=ppo", *short_test(2, 5), "learner.n_envs=4", "learner.rollout_steps=32", "+learner.ppo.batch_size=32",
        "+learner.ppo.n_epochs=2", *NO_PLOTS]


def tiny(tmp_path, *overrides: str) -> dict:
    return composed(*TINY, f"cache_dir={tmp_path}", *overrides)


def parameters(model_dir) -> dict[str, torch.Tensor]:
    from stable_baselines3 import PPO

    return PPO.load(model_dir / "model.zip", device="cpu").policy.state_dict()


@pytest.mark.e2e
def test_a_repeated_trial_loads_the_cached_model_and_gives_the_identical_result(tmp_path):
    cfg = tiny(tmp_path, "n_samples=64")
    first = run_trial(cfg)
    again = run_trial(cfg)
    assert first.summary["model_from_cache"] == 0.0 and again.summary["model_from_cache"] == 1.0
    assert first.model_dir == again.model_dir
    assert again.summary["test_reward"] == first.summary["test_reward"]
    assert (again.measures["reward"] == first.measures["reward"]).all()
    assert first.summary["learned.env_steps"] == 64  # two rollouts of 32 steps
    assert {p.name for p in first.model_dir.iterdir()} >= {"model.zip", "curves.json", "learned.json", "spec.json"}
    assert first.curves["timesteps"] == [32.0, 64.0] and len(first.curves["return_mean"]) == 2


@pytest.mark.e2e
def test_a_budget_is_used_in_whole_rollouts_and_budgets_with_the_same_rollouts_share_the_model(tmp_path):
    a = run_trial(tiny(tmp_path, "n_samples=64"))
    b = run_trial(tiny(tmp_path, "n_samples=95"))  # 95 steps: still two rollouts of 32
    assert b.summary["learned.env_steps"] == 64 and b.summary["model_from_cache"] == 1.0
    assert b.summary["test_reward"] == a.summary["test_reward"]


@pytest.mark.e2e
def test_the_checkpoint_of_a_longer_run_is_the_model_of_the_shorter_budget(tmp_path):
    long = run_trial(tiny(tmp_path / "one_run", "n_samples=64", "learner.checkpoints=[32]"))
    served = run_trial(tiny(tmp_path / "one_run", "n_samples=32", "learner.checkpoints=[32]"))
    fresh = run_trial(tiny(tmp_path / "fresh", "n_samples=32"))
    assert served.summary["model_from_cache"] == 1.0 and fresh.summary["model_from_cache"] == 0.0
    p_served, p_fresh = parameters(served.model_dir), parameters(fresh.model_dir)
    assert all(torch.equal(p_served[k], p_fresh[k]) for k in p_fresh)
    assert not all(torch.equal(p_served[k], v) for k, v in parameters(long.model_dir).items())
    assert served.summary["test_reward"] == fresh.summary["test_reward"]
    assert served.curves == fresh.curves and served.curves["timesteps"] == [32.0]


@pytest.mark.e2e
def test_zero_samples_give_the_seeded_untrained_policy(tmp_path):
    cfg = tiny(tmp_path, "n_samples=0")
    result = run_trial(cfg)
    assert result.summary["learned.env_steps"] == 0 and result.curves == {}
    assert json.loads((result.model_dir / "learned.json").read_text())["train_episodes"] == 0
    other_seed = run_trial(tiny(tmp_path, "n_samples=0", "seed=1"))
    assert other_seed.summary["test_reward"] != result.summary["test_reward"]


def test_the_robot_acts_with_the_policys_mean_action_extrapolated_at_constant_velocity(tmp_path):
    from hri_bench.learners.ppo import PPOLearner

    cfg = tiny(tmp_path, "n_samples=32")
    setup = build_setup(cfg)
    learner = PPOLearner(cfg["learner"], setup)
    robot = learner.fit()
    sit = setup.scenario.test_starts(3)
    plan = robot.act(sit)
    from stable_baselines3 import PPO

    policy = PPO.load(learner.dir / "model.zip", device="cpu").policy
    obs = torch.as_tensor(learner.settings.env.encoding(setup.scenario).observe(sit))
    with torch.no_grad():
        mean = policy.get_distribution(obs).distribution.mean.clamp(-1, 1).double()
    torch.testing.assert_close(plan[:, 0], mean, rtol=0, atol=1e-7)  # a_max = w_max = 1
    assert torch.equal(robot.act(sit), plan)  # no sampling
    v1 = setup.scenario.dynamics.step(sit.x_R, plan[:, 0])[:, 2]
    torch.testing.assert_close(plan[:, 1:, 0], v1[:, None].expand(-1, plan.shape[1] - 1))  # a = friction v
    assert (plan[:, 1:, 1] == 0).all()


@pytest.mark.parametrize("override, message", [
    ("+learner.ppo.n_steps=16", "learner.ppo.n_steps cannot be set: set learner.rollout_steps"),
    ("learner.rollout_steps=30", "learner.rollout_steps (30) must be >= 2 and a multiple of learner.n_envs (4)"),
    ("learner.n_envs=0", "learner.n_envs must be an integer >= 1"),
    ("+learner.bogus=1", "learner (ppo): unknown key(s) ['bogus']"),
    ("learner.checkpoints=[-5]", "learner.checkpoints (each a budget) must be an integer >= 0"),
])
def test_bad_ppo_settings_give_a_one_line_error_naming_them(tmp_path, override, message):
    cfg = tiny(tmp_path, override)
    with pytest.raises(ValueError) as err:
        PPOSettings.from_config(cfg["learner"], horizon=5)
    assert message in str(err.value) and "\n" not in str(err.value)


def test_the_cache_key_ignores_what_does_not_change_the_model(tmp_path):
    from hri_bench.learners.ppo import PPOLearner

    def spec(*overrides: str) -> dict:
        cfg = tiny(tmp_path, "n_samples=70", *overrides)
        return PPOLearner(cfg["learner"], build_setup(cfg)).spec()

    base = spec()
    assert base["n_samples"] == 64 and "data" not in base and "checkpoints" not in base["learner"]
    assert spec("learner.checkpoints=[1,2]") == base and spec("data.isolation.n_samples=7") == base
    assert spec("seed=1") != base and spec("learner.env.catastrophe_penalty=5.0") != base
    assert np.isfinite(base["learner"]["env"]["catastrophe_penalty"])


@pytest.mark.e2e
@pytest.mark.slow
def test_the_command_line_trains_once_and_a_repeated_trial_comes_from_the_cache(tmp_path):
    import sqlite3

    from helpers import cli

    args = ("learner=ppo", "n_samples=4096", "n_test_episodes=4", f"tracking.uri=sqlite:///{tmp_path}/p.db",
            f"cache_dir={tmp_path}/cache")
    first, second = (cli(*args, cwd=tmp_path, timeout=900) for _ in range(2))
    assert first.returncode == 0 and second.returncode == 0, first.stderr[-2000:] + second.stderr[-2000:]

    def outcome(out: str) -> str:  # the printed result line without its wall time
        (line,) = [ln for ln in out.splitlines() if "test_reward" in ln]
        return line.split(" wall ")[0]

    assert outcome(second.stdout) == outcome(first.stdout)
    with sqlite3.connect(tmp_path / "p.db") as c:
        cached = [v for (v,) in c.execute("SELECT value FROM metrics WHERE key = 'model_from_cache' ORDER BY timestamp")]
        assets = [k for (k,) in c.execute("SELECT DISTINCT key FROM metrics WHERE key LIKE 'train.%'")]
    assert cached == [0.0, 1.0] and "train.return_mean" in assets


def test_a_transfer_trial_trains_against_the_training_human_it_is_cached_under(tmp_path):
    cfg = tiny(tmp_path, "n_samples=32", "human=myopic", "+human@train_human=aggressive")
    learner = build_setup(cfg).learner
    env_human = learner.make_env().core.human
    assert type(env_human).__name__ == type(learner.setup.train_human).__name__ != type(learner.setup.human).__name__
    assert learner.spec()["human"]["name"] == "aggressive"  # the cache key names the human it trained against

