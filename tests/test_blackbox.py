"""The black-box learners: input encoding, training, planning through the MLP, budgets, caching of tiny trials."""

from __future__ import annotations

import numpy as np
import pytest
import torch
from helpers import CHEAP_PLANNER, composed, short_test, small_data

from hri_bench.data.collect import episodes_to_dataset
from hri_bench.data.dataset import Dataset
from hri_bench.learners.blackbox import (
    Encoding,
    NetworkHumanModel,
    Predictor,
    Standardizer,
    TrainingConfig,
    split_budget,
    train,
)
from hri_bench.planning.human_model import BestResponseModel, PlanContext
from hri_bench.robots import ConstantVelocityRobot
from hri_bench.rollout import run_episodes
from hri_bench.trial import build_setup, run_trial
from hri_bench.world.dynamics import DTYPE
from hri_bench.world.scenario import Situation

T, K = 5, 5
# A tiny trial: 60 isolation steps, short collection episodes, 5 epochs, one test episode of 5 steps, a planner
# capped at 5 L-BFGS and 10 Newton iterations (these test the learners and their data, not planning).
TINY = [*small_data(60, 15), "learner.training.pretrain_epochs=5", "learner.training.epochs=5", *short_test(1, 5),
        *CHEAP_PLANNER, "planner.inner_max_iter=10"]


class WavingRobot(ConstantVelocityRobot):
    """Constant velocity plus a control wiggle that changes every step; remembers each situation it saw."""

    def reset(self, batch: int) -> None:
        self.seen: list[Situation] = []

    def act(self, sit: Situation) -> torch.Tensor:
        self.seen.append(sit)
        u = super().act(sit)
        t = len(self.seen)
        u[..., 0] += 0.2 * np.sin(t)
        u[..., 1] += 0.1 * np.cos(t)
        return u


@pytest.fixture(scope="module")
def episode(scenario, human):
    """Two 9-step episodes of the default human beside a waving robot, and the robot's view of each step."""
    robot = WavingRobot(scenario.dynamics, T)
    ep = run_episodes(scenario, robot, human, scenario.sample_starts(2, torch.Generator().manual_seed(3)), steps=9)
    return ep, robot.seen


@pytest.fixture(scope="module")
def tiny_data(episode) -> Dataset:
    return episodes_to_dataset(episode[0], "test")


# --------------------------------------------------------------------------- encoding


def test_planning_time_inputs_equal_the_dataset_inputs_of_the_same_step(episode, tiny_data):
    """At step t the network sees exactly what training showed it for that step: states, the last K executed
    controls (zero-padded and flagged before the episode began) and the robot's next T controls."""
    ep, seen = episode
    enc = Encoding(K, T)
    x, y = enc.from_dataset(tiny_data)
    rows = tiny_data.segment_starts(T)
    steps = ep.u_R.shape[1]
    assert len(rows) == 2 * (steps - T + 1) and x.shape == (len(rows), enc.size) == (10, 8 + 5 * K + 2 * T)
    for i, row in enumerate(rows):
        b, t = divmod(int(row), steps)
        u_R = torch.as_tensor(ep.u_R[b:b + 1, t:t + T], dtype=DTYPE)
        at_planning = enc.from_situation(seen[t].index(slice(b, b + 1)), u_R)
        torch.testing.assert_close(at_planning[0], x[i], rtol=0, atol=1e-12)
        torch.testing.assert_close(y[i], torch.as_tensor(ep.u_H[b, t:t + T], dtype=DTYPE).reshape(-1))
    valid = [j for j, n in enumerate(enc.names) if n.startswith("valid")]
    assert x[:, valid].sum(1).tolist() == [min(int(r) % steps, K) for r in rows]  # steps of history that exist


def test_encoding_rejects_a_plan_of_the_wrong_horizon(episode):
    with pytest.raises(ValueError, match=r"robot plan of shape \(2, 3, 2\), expected \(B, 5, 2\)"):
        Encoding(K, T).from_situation(episode[1][0], torch.zeros(2, 3, 2, dtype=DTYPE))


# --------------------------------------------------------------------------- network and training


def test_restandardizing_keeps_the_function(tiny_data):
    x, y = Encoding(K, T).from_dataset(tiny_data)
    pred = Predictor.initial(Encoding(K, T), [16, 16], seed=0)
    before = pred.raw(x)
    pred.restandardize(Standardizer.of(x, 0.05), Standardizer.of(y, 0.05))
    torch.testing.assert_close(pred.raw(x), before, rtol=1e-12, atol=1e-12)


def test_training_reduces_the_loss_and_the_same_seed_gives_the_same_weights(tiny_data):
    x, y = Encoding(K, T).from_dataset(tiny_data)
    cfg = TrainingConfig(batch_size=4)

    def fit() -> tuple[Predictor, list[float]]:
        pred = Predictor.initial(Encoding(K, T), [32, 32, 32], seed=1)
        pred.x_norm, pred.y_norm = Standardizer.of(x, cfg.min_std), Standardizer.of(y, cfg.min_std)  # as pre-training
        curve = train(pred, x, y, cfg, epochs=100, generator=torch.Generator().manual_seed(2))
        return pred, curve

    (a, curve), (b, again) = fit(), fit()
    assert len(curve) == 101 and curve[-1] < 0.2 * curve[0]
    assert curve == again
    for p, q in zip(a.net.parameters(), b.net.parameters(), strict=True):
        assert torch.equal(p, q)


def test_a_saved_model_predicts_the_same(tmp_path, episode, tiny_data):
    x, y = Encoding(K, T).from_dataset(tiny_data)
    pred = Predictor.initial(Encoding(K, T), [8], seed=0)
    train(pred, x, y, TrainingConfig(), epochs=2, generator=torch.Generator().manual_seed(0))
    pred.save(tmp_path / "model.pt")
    torch.testing.assert_close(Predictor.load(tmp_path / "model.pt").raw(x), pred.raw(x), rtol=0, atol=0)
    (tmp_path / "bad.pt").write_text("not a model")
    with pytest.raises(ValueError, match="bad.pt: not a saved black-box model"):
        Predictor.load(tmp_path / "bad.pt")


# --------------------------------------------------------------------------- planning through the network


def test_planner_gradients_through_the_network_are_finite_and_non_zero(scenario, make_planner, episode, tiny_data):
    """d R_R / d u_R has a non-zero part through the predicted human plan, and the planner runs on it."""
    _, seen = episode
    sit = seen[6]  # six executed steps of history
    pred = Predictor.initial(Encoding(K, T), [128, 128, 128], seed=0)
    x, y = Encoding(K, T).from_dataset(tiny_data)
    train(pred, x, y, TrainingConfig(), epochs=3, generator=torch.Generator().manual_seed(0))
    model = NetworkHumanModel(pred)
    dyn, reward = scenario.dynamics, scenario.robot_reward
    u_R = (dyn.constant_velocity_controls(sit.x_R, T) + 0.1).requires_grad_(True)
    ctx = PlanContext(sit, torch.zeros(sit.batch, T, 2, dtype=DTYPE))
    trucks = sit.truck_positions(T, dyn.dt)

    def grad(through_model: bool) -> torch.Tensor:
        u_H = model.predict(ctx, torch.arange(sit.batch), u_R)
        u_H = u_H if through_model else u_H.detach()
        value = reward(sit.x_R, u_R, dyn.rollout(sit.x_H, u_H)[..., None, :2], trucks)
        return torch.autograd.grad(value.sum(), u_R)[0]

    total, direct = grad(True), grad(False)
    through = total - direct
    assert torch.isfinite(total).all() and through.abs().amax() > 1e-8
    r = model.respond(ctx, torch.arange(sit.batch), u_R)  # the planner's view: prediction and its pullback
    torch.testing.assert_close(r.u_H, pred(sit, u_R).detach())
    torch.testing.assert_close(r.pullback(torch.ones_like(r.u_H)),
                               torch.autograd.grad(pred(sit, u_R).sum(), u_R)[0])
    assert not ctx.warm_H.any()  # models read the call's warm starts and never write them
    res = make_planner(starts=("warm", "left")).plan(sit, model)
    assert res.u_R.shape == (sit.batch, T, 2) and torch.isfinite(res.u_R).all() and torch.isfinite(res.value).all()
    torch.testing.assert_close(res.u_H, pred(sit, res.u_R))


# --------------------------------------------------------------------------- budgets and configs


@pytest.mark.parametrize("n, fractions", [(0, [1, 1]), (7, [1, 1, 1]), (100, [0.1, 0.2, 0.7]), (13, [0.5, 0.5]),
                                          (1001, [1] * 5), (3, [0.0, 1.0])])
def test_budget_splits_sum_exactly_to_n(n, fractions):
    parts = split_budget(n, fractions)
    assert sum(parts) == n and len(parts) == len(fractions) and min(parts) >= 0
    assert all(abs(p - n * f / sum(fractions)) < 1 for p, f in zip(parts, fractions, strict=True))


@pytest.mark.parametrize("learner, n", [("mb_on", 337), ("mb_i", 501), ("mb_n", 99), ("mb_off", 250)])
def test_every_round_and_source_sums_to_n_samples(learner, n):
    schedule = [] if learner == "mb_off" else ["learner.schedule.fractions=[0.1,0.2,0.3,0.2,0.2]"]
    cfg = composed(f"learner={learner}", f"n_samples={n}", *schedule)
    lrn = build_setup(cfg).learner
    rounds = lrn.budgets()
    assert sum(rounds) == n
    if learner != "mb_off":
        assert len(rounds) == 5 and sum(sum(lrn.sources(r)) for r in rounds) == n
        assert sum(lrn.sources(r)[1] for r in rounds) == pytest.approx(n * lrn.mix, abs=5)


def test_mb_n_plans_with_the_default_humans_model_whatever_the_trial_human():
    cfg = composed("learner=mb_n")
    assert cfg["learner"]["unmodified"] == composed()["human"]
    lrn = build_setup(cfg).learner
    assert isinstance(lrn.unmodified_model(), BestResponseModel)


@pytest.mark.parametrize("override, message", [
    ("learner.schedule.iterations=0", "learner.schedule.iterations must be an integer >= 1"),
    ("learner.schedule.fractions=[0.5,0.2]", "learner.schedule.fractions must be null or 5 numbers"),
    ("learner.schedule.mix=1.5", "learner.schedule.mix must be a finite number in [0, 1]"),
    ("learner.training.init=random", "learner.training.init must be 'pretrained' or 'previous'"),
    ("learner.network.hidden=[]", "learner.network.hidden must be a non-empty list of positive integers"),
    ("learner.training.lr=0", "learner.training.lr must be a finite number > 0"),
    ("+learner.training.dropout=0.1", "learner.training: unknown key(s) ['dropout']"),
])
def test_bad_learner_config_gives_a_one_line_error_before_any_work(override, message):
    cfg = composed("learner=mb_i", override)
    with pytest.raises(ValueError) as err:
        build_setup(cfg)
    assert message in str(err.value) and "\n" not in str(err.value)


# --------------------------------------------------------------------------- tiny trials


def test_mb_off_fits_on_the_shared_off_policy_dataset(tmp_path):
    cfg = composed("learner=mb_off", "n_samples=30", f"cache_dir={tmp_path}", *TINY)
    setup = build_setup(cfg)
    lrn = setup.learner
    lrn.fit()
    shared = setup.dataset("off_policy", 30, lambda: pytest.fail("the off-policy data should be cached"))
    seen = Dataset.load(lrn.dir / "interaction.npz")
    assert np.array_equal(seen.u_H, shared.u_H) and seen.kind == "off_policy"
    curves = lrn.curves()
    assert len(curves["pretrain_loss"]) == 6 and len(curves["fit0_loss"]) == 6 and curves["round_samples"] == [30.0]


@pytest.mark.e2e
def test_a_repeated_mb_i_trial_hits_the_cache_and_gives_the_identical_test_reward(tmp_path):
    """Two rounds of 6 steps, each 3 on-policy + 3 idealized; the second run loads the trained model."""
    cfg = composed("learner=mb_i", "n_samples=12", "learner.schedule.iterations=2", f"cache_dir={tmp_path}", *TINY)
    first = run_trial(cfg)
    again = run_trial(cfg)
    assert first.summary["model_from_cache"] == 0.0 and again.summary["model_from_cache"] == 1.0
    assert again.summary["test_reward"] == first.summary["test_reward"]
    assert np.isfinite(first.summary["test_reward"])
    data = Dataset.load(first.model_dir / "interaction.npz")
    assert len(data) == 12 and data.kind == "on_policy+idealized"
    assert np.bincount(data.episode).tolist() == [3, 3, 3, 3]  # per round: an on-policy, then an idealized episode
    assert set(first.curves) >= {"pretrain_loss", "fit0_loss", "fit1_loss", "new_data_loss"}
    assert first.curves["round_samples"] == [6.0, 6.0] and (first.model_dir / "model.pt").exists()


@pytest.mark.e2e
def test_black_box_learners_of_one_seed_share_one_cached_pretraining(tmp_path):
    """mb_on's pre-trained net is reused by mb_off (same isolation data, net and seed) without changing it."""
    alone = run_trial(composed("learner=mb_off", "n_samples=20", f"cache_dir={tmp_path / 'a'}", *TINY))
    run_trial(composed("learner=mb_on", "n_samples=10", "learner.schedule.iterations=1",
                       f"cache_dir={tmp_path / 'b'}", *TINY))
    assert len(list((tmp_path / "b" / "pretrained").glob("*/done"))) == 1
    cfg = composed("learner=mb_off", "n_samples=20", f"cache_dir={tmp_path / 'b'}", *TINY)
    setup = build_setup(cfg)
    shared = run_trial(cfg, setup=setup)
    assert len(list((tmp_path / "b" / "pretrained").glob("*/done"))) == 1  # loaded, not built again
    assert shared.summary["test_reward"] == alone.summary["test_reward"]
    assert shared.curves["pretrain_loss"] == alone.curves["pretrain_loss"]
    a, b = Predictor.load(alone.model_dir / "model.pt"), Predictor.load(shared.model_dir / "model.pt")
    assert all(torch.equal(p, q) for p, q in zip(a.net.state_dict().values(), b.net.state_dict().values(), strict=True))
