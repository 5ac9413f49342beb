"""IRL of the human's weights (CIOC, Laplace approximation) and the tom learner built on it."""

from __future__ import annotations

import math

import numpy as np
import pytest
import torch
from helpers import CHEAP_PLANNER, composed, load_conf, short_test, small_data

from hri_bench.data.collect import Collector
from hri_bench.data.dataset import Dataset
from hri_bench.irl import (
    FeatureDerivatives,
    IRLError,
    LaplaceObjective,
    Posterior,
    ShapePrior,
    cut_segments,
    feature_derivatives,
    fit_weights,
)
from hri_bench.irl.errors import IRLDivergedError
from hri_bench.irl.predict import prediction_error
from hri_bench.learners.tom import ToM, ToMSettings
from hri_bench.learners.tom.model import tom_reward
from hri_bench.planning.hessians import value_grad_hessian
from hri_bench.trial import build_setup, run_trial
from hri_bench.world.dynamics import DTYPE

T = 5
PRIOR_MEAN = {"car": -10.0, "lane": -10.0, "progress": 10.0, "control": -10.0, "offroad": -10.0}


@pytest.fixture(scope="module")
def collector(scenario, human, make_planner) -> Collector:
    cfg = load_conf("data", "default")
    cfg["episode_steps"] = 10
    return Collector(scenario, human, make_planner(starts=("warm",)), cfg, seed=3)


@pytest.fixture(scope="module")
def data(collector) -> dict[str, Dataset]:
    """Tiny data of the default human: isolation, off-policy, and held-out off-policy (another tag)."""
    return {"isolation": collector.isolation(20), "off_policy": collector.off_policy(30),
            "held_out": collector.off_policy(20, tag="held_out")}


@pytest.fixture(scope="module")
def reward(scenario):
    """The ToM reward with the prior-mean weights (derivatives do not depend on them)."""
    return tom_reward(scenario, PRIOR_MEAN)


@pytest.fixture(scope="module")
def derivs(reward, data) -> dict[str, FeatureDerivatives]:
    return {k: feature_derivatives(reward, cut_segments(v, T)) for k, v in data.items()}


@pytest.fixture(scope="module")
def prior(reward) -> ShapePrior:
    return ShapePrior.from_config(reward.names, "progress", PRIOR_MEAN, 100.0)


@pytest.fixture(scope="module")
def true_theta(human, reward) -> torch.Tensor:
    return torch.tensor([human.reward.theta[human.reward.names.index(n)] for n in reward.names], dtype=DTYPE)


def union(derivs) -> FeatureDerivatives:
    return FeatureDerivatives.concat([derivs["isolation"], derivs["off_policy"]])


# --------------------------------------------------------------------------- segments and derivatives


def test_segments_are_t_consecutive_steps_of_one_episode(data):
    iso = data["isolation"]  # two episodes of 10 steps: 6 full 5-step windows each
    seg = cut_segments(iso, T)
    assert len(seg) == 12 and seg.rows.tolist() == [0, 1, 2, 3, 4, 5, 10, 11, 12, 13, 14, 15]
    np.testing.assert_array_equal(seg.u_H[7].numpy(), iso.u_H[11:16])
    np.testing.assert_array_equal(seg.situation.x_R[7].numpy(), iso.x_R[11])
    assert cut_segments(iso, T, stride=T).rows.tolist() == [0, 5, 10, 15]
    with pytest.raises(IRLError, match="stride >= 1"):
        cut_segments(iso, T, stride=0)


def test_feature_derivatives_combine_into_the_human_rewards_gradient_and_hessian(human, data, derivs, true_theta):
    """sum_k theta_k G_k and sum_k theta_k H_k are the true human's reward derivatives at the demonstration."""
    seg = cut_segments(data["off_policy"], T)
    f = human.best_response.objective(seg.situation, seg.u_R)
    _, g, h = value_grad_hessian(f, seg.u_H.reshape(-1, 2 * T), torch.arange(len(seg)))
    d = derivs["off_policy"]
    torch.testing.assert_close(torch.einsum("sfd,f->sd", d.grad, true_theta), g, rtol=1e-10, atol=1e-10)
    torch.testing.assert_close(torch.einsum("sfde,f->sde", d.hess, true_theta), h, rtol=1e-10, atol=1e-9)


def test_isolation_data_carry_no_car_proximity_signal(derivs):
    assert (derivs["isolation"].grad[:, 0] == 0).all() and (derivs["isolation"].hess[:, 0] == 0).all()
    assert derivs["off_policy"].grad[:, 0].abs().max() > 1e-3  # the robot and the trucks are near


# --------------------------------------------------------------------------- the objective


def test_objective_is_the_laplace_log_likelihood_of_levine_and_koltun(derivs, true_theta):
    """log p = 1/2 g^T H^-1 g + 1/2 log|-H| - d/2 log 2 pi with H regularised to H - reg I."""
    d, reg = derivs["off_policy"], 0.1
    g = torch.einsum("sfd,f->sd", d.grad, true_theta)
    H = torch.einsum("sfde,f->sde", d.hess, true_theta) - reg * torch.eye(2 * T, dtype=DTYPE)
    expected = (0.5 * torch.einsum("sd,sde,se->s", g, torch.linalg.inv(H), g)
                + 0.5 * torch.linalg.slogdet(-H).logabsdet - T * math.log(2 * math.pi))
    torch.testing.assert_close(LaplaceObjective(d, reg).per_segment(true_theta), expected, rtol=1e-10, atol=1e-10)


def central_differences(f, x: torch.Tensor, eps: float) -> torch.Tensor:
    cols = []
    for k in range(len(x)):
        e = torch.zeros_like(x)
        e[k] = eps
        cols.append((f(x + e) - f(x - e)) / (2 * eps))
    return torch.stack(cols, dim=-1)


def test_gradient_and_hessian_in_theta_match_finite_differences(derivs, true_theta):
    obj = LaplaceObjective(union(derivs), 0.1)
    theta = true_theta * torch.tensor([0.7, 1.3, 0.9, 1.5, 0.8], dtype=DTYPE)
    ev = obj(theta)
    fd_grad = central_differences(lambda t: obj(t, derivatives=False).value, theta, 1e-5)
    fd_hess = central_differences(lambda t: obj(t).grad, theta, 1e-5)
    torch.testing.assert_close(ev.grad, fd_grad, rtol=1e-6, atol=1e-6)
    torch.testing.assert_close(ev.hess, fd_hess.T, rtol=1e-5, atol=1e-5)


def test_posterior_gradient_in_rationality_and_shape_matches_finite_differences(derivs, prior, true_theta):
    post = Posterior(LaplaceObjective(union(derivs), 0.1), prior)
    phi = prior.phi(true_theta * 3.0)
    pt = post(phi)
    torch.testing.assert_close(pt.grad, central_differences(lambda p: post(p, False).value, phi, 1e-6),
                               rtol=1e-6, atol=1e-5)
    torch.testing.assert_close(pt.hess, central_differences(lambda p: post(p).grad, phi, 1e-6).T, rtol=1e-5, atol=1e-4)
    torch.testing.assert_close(prior.theta(phi), true_theta * 3.0, rtol=1e-14, atol=0)


def test_log_likelihood_is_concave_in_theta(derivs, true_theta):
    obj = LaplaceObjective(union(derivs), 0.1)
    g = torch.Generator().manual_seed(0)
    for _ in range(5):
        theta = true_theta * torch.exp(0.5 * torch.randn(5, generator=g, dtype=DTYPE))
        ev = obj(theta)
        assert torch.linalg.eigvalsh(ev.hess).max() <= 1e-9 * ev.hess.abs().max()


def test_weights_outside_the_domain_have_minus_infinite_likelihood(derivs):
    obj = LaplaceObjective(derivs["isolation"], 0.1)
    rewarded_bounds = torch.tensor([-10.0, -10.0, 10.0, 1000.0, -10.0], dtype=DTYPE)  # seeks to exceed a_max
    ev = obj(rewarded_bounds)
    assert ev.value == -math.inf and ev.infeasible > 0 and ev.grad is None


# --------------------------------------------------------------------------- the fit


def test_fit_converges_to_a_stationary_point_with_increasing_objective(derivs, prior):
    r = fit_weights(LaplaceObjective(union(derivs), 0.1), prior, prior.mean)
    assert r.converged and r.iterations < 30
    assert all(b >= a for a, b in zip(r.objective, r.objective[1:], strict=False))
    pt = Posterior(LaplaceObjective(union(derivs), 0.1), prior)(prior.phi(r.theta))
    assert pt.grad.abs().max() < 1e-4
    assert r.weights()["progress"] == 10.0 and r.rationality > 0


def test_the_answer_does_not_depend_on_the_start(derivs, prior):
    """The problem is concave in theta: an infeasible start (controls past their bounds rewarded) is moved into
    the domain by shrinking its scale and ends at the same maximum."""
    obj = LaplaceObjective(union(derivs), 0.1)
    a = fit_weights(obj, prior, prior.mean)
    b = fit_weights(obj, prior, torch.tensor([-50.0, -1.0, 10.0, 1000.0, -1.0], dtype=DTYPE))
    torch.testing.assert_close(a.shape, b.shape, rtol=1e-6, atol=1e-8)


def test_car_weight_stays_at_its_prior_mean_on_isolation_data(derivs, prior):
    """Not identifiable: zero likelihood curvature along car; off-policy data identify it."""
    iso = fit_weights(LaplaceObjective(derivs["isolation"], 0.1), prior, prior.mean)
    assert iso.weights()["car"] == PRIOR_MEAN["car"]
    assert (iso.likelihood_hessian_phi[0] == 0).all()
    both = fit_weights(LaplaceObjective(union(derivs), 0.1), prior, iso.theta)
    assert both.weights()["car"] != PRIOR_MEAN["car"] and both.likelihood_hessian_phi[0, 0] < 0


def test_learned_weights_predict_held_out_actions_far_better_than_the_prior(reward, data, derivs, prior, true_theta):
    r = fit_weights(LaplaceObjective(union(derivs), 0.1), prior, prior.mean)
    seg = cut_segments(data["held_out"], T)
    learned, start = prediction_error(reward, seg, r.theta), prediction_error(reward, seg, prior.mean)
    truth = prediction_error(reward, seg, true_theta)
    assert learned.first_action_rmse < start.first_action_rmse / 5
    assert truth.first_action_rmse < 1e-6  # the true weights reproduce what the human did next
    assert learned.plan_rmse < 2 * truth.plan_rmse + 0.05


def test_no_data_returns_the_prior(prior):
    empty = FeatureDerivatives.empty(prior.names, 2 * T, DTYPE)
    r = fit_weights(LaplaceObjective(empty, 0.1), prior, prior.mean)
    assert r.converged and r.weights() == PRIOR_MEAN and r.segments == 0


def test_infeasible_start_without_regularisation_is_a_one_line_error(derivs, prior):
    obj = LaplaceObjective(derivs["isolation"], 0.0)
    with pytest.raises(IRLError, match="raise hessian_reg") as err:
        fit_weights(obj, prior, torch.tensor([-10.0, -10.0, 10.0, 1000.0, -10.0], dtype=DTYPE))
    assert "\n" not in str(err.value)


def test_a_non_finite_objective_is_reported_as_divergence(derivs, prior):
    d = derivs["isolation"]
    grad = d.grad.clone()
    grad[0, 1, 0] = math.nan
    with pytest.raises(IRLDivergedError, match="IRL diverged"):
        fit_weights(LaplaceObjective(FeatureDerivatives(d.names, grad, d.hess), 0.1), prior, prior.mean)


@pytest.mark.parametrize("change, message", [
    ({"prior_mean": {**PRIOR_MEAN, "speed": 1.0}}, "feature(s) ['speed'] are not human features"),
    ({"prior_mean": {**PRIOR_MEAN, "lane": math.nan}}, "lane must be a finite number"),
    ({"prior_std": -1.0}, "stds finite and > 0"),
    ({"reference": "velocity"}, "reference feature 'velocity' is not among"),
    ({"prior_mean": {**PRIOR_MEAN, "progress": -1.0}}, "reference weight progress must be > 0"),
    ({"segment_stride": 0}, "segment_stride must be an integer >= 1"),
    ({"hessian_reg": -0.1}, "hessian_reg must be a finite number >= 0"),
    ({"bogus": 1}, "unknown key(s) ['bogus']"),
    ({"optimiser": {"max_iter": 0}}, "max_iter and max_backtracks must be >= 1"),
    ({"optimiser": {"step": 1}}, "unknown optimiser key(s) ['step']"),
])
def test_bad_learner_config_gives_a_one_line_error(scenario, change, message):
    cfg = {**load_conf("learner", "tom"), **change}
    with pytest.raises(ValueError) as err:
        ToMSettings.from_config(cfg, scenario)
    assert message in str(err.value) and "\n" not in str(err.value)


# --------------------------------------------------------------------------- the learner

# Tiny trials: little data, one test episode of one step, a cheap planner (these test the learner, not planning).
TINY = ["learner=tom", "n_samples=10", *small_data(), *short_test(1, 1), *CHEAP_PLANNER]


@pytest.mark.e2e
def test_a_repeated_trial_reuses_the_cache_and_gives_the_identical_result(tmp_path):
    cfg = composed(*TINY, f"cache_dir={tmp_path}")
    first, second = run_trial(cfg), run_trial(cfg)
    assert first.summary["model_from_cache"] == 0.0 and second.summary["model_from_cache"] == 1.0
    assert first.summary["test_reward"] == second.summary["test_reward"]
    assert first.summary["learned.weight.car"] == second.summary["learned.weight.car"] != PRIOR_MEAN["car"]
    assert first.summary["learned.pretrain.weight.car"] == PRIOR_MEAN["car"]
    assert first.summary["learned.weight.progress"] == PRIOR_MEAN["progress"]
    assert len(list((tmp_path / "data").iterdir())) == 2  # isolation and off-policy, shared by name
    curve = first.curves["irl_objective"]
    assert len(curve) >= 2 and curve[-1] >= curve[0]


def test_tom_plans_with_the_default_features_and_the_planners_horizon(tmp_path):
    """A modified human (its own feature shapes and horizon) does not change what ToM assumes."""
    cfg = composed(*TINY, "n_samples=0", "human.horizon=3", "+human.features.sigma_car_along=0.08",
                   f"cache_dir={tmp_path}")
    setup = build_setup(cfg)
    robot = ToM(cfg["learner"], setup).fit()
    br = robot.model.best_response
    assert br.reward.params == setup.scenario.human_params != setup.human.reward.params
    assert br.horizon == setup.planner.cfg.horizon == 5
    assert sorted(br.reward.names) == sorted(PRIOR_MEAN)
