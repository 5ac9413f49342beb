"""Every human end to end: the oracle, planning with the human's own model, predicts it exactly, and tom and mb_i
learn from its data (a file of its own, so that pytest-xdist runs it beside test_humans.py's behaviour tests)."""

from __future__ import annotations

import math
from itertools import pairwise

import pytest
from helpers import CHEAP_PLANNER, composed, short_test
from helpers import MODIFIED_HUMANS as MODIFIED

from hri_bench.trial import run_trial

# End to end in a few seconds: one short episode, a capped planner.
TINY = [*short_test(1, 2), *CHEAP_PLANNER, "cache_dir=null"]
EXACT = ["n_test_episodes=3", "scenario.episode_steps=2", "planner.outer_max_iter=5", "planner.extra_start_max_iter=2",
         "cache_dir=null"]  # line searches and both starts at every step, capped; the slow test below runs whole episodes


@pytest.mark.e2e
@pytest.mark.parametrize("name", ["default", *MODIFIED])
def test_the_oracle_predicts_exactly_what_each_human_does(name):
    """The oracle's model is the human's own, with the human's own warm starts (planning/human_model.py): its
    predicted first human control equals the executed one at every step of 3 test episodes (multi-start planner)."""
    res = run_trial(composed("learner=oracle", f"human={name}", *EXACT))
    assert res.summary["prediction_error"] <= 1e-6
    assert res.summary["human_unconverged_rate"] == 0.0  # the ground-truth human's own solves, counted
    assert res.summary["collisions"] == 0 and res.summary["offroad"] == 0


@pytest.mark.e2e
@pytest.mark.parametrize("name", ["default", "lane_prediction", "panicking"])
def test_the_oracle_stays_exact_when_episodes_start_from_the_humans_response_to_a_steady_robot(name):
    """planner.first_human_warm=response: the simulated human's first solve and the model's first-step solves
    start from the same plan (the human's best response to the robot keeping its velocity), so the oracle still
    predicts the executed control at every step (default, a human with its own prediction, a closed-loop one)."""
    res = run_trial(composed("learner=oracle", f"human={name}", *EXACT, "planner.first_human_warm=response"))
    assert res.summary["prediction_error"] <= 1e-6
    assert res.summary["human_unconverged_rate"] == 0.0


@pytest.mark.e2e
@pytest.mark.slow
@pytest.mark.parametrize("name", ["default", *MODIFIED])
def test_the_oracle_is_exact_over_whole_test_episodes(name):
    res = run_trial(composed("learner=oracle", f"human={name}", "n_test_episodes=3", "cache_dir=null"))
    assert res.summary["prediction_error"] <= 1e-6


# tom and mb_i learn from a little data of the modified human itself (mb_i's idealized half from its oracle).
# tom against every human (IRL fits the default features to each one's data); mb_i against lane_prediction,
# whose true model (for the idealized half) is a plan model, not a best response: the oracle test above plans
# through every human's true model (best response, plan or rollout) already, and the network learns from any
# human's data alike.
LEARN = ["data.isolation.n_samples=30", "data.episode_steps=6"]
TOM = ["n_samples=12"]
# mb_i: one round of 2 on-policy and 2 idealized steps (the idealized ones plan through lane_prediction's plan
# model at every step: most of this test's time)
MB = ["n_samples=4", "learner.schedule.iterations=1", "learner.training.pretrain_epochs=2", "learner.training.epochs=2"]


@pytest.mark.e2e
@pytest.mark.parametrize("name, learner", [*((name, "tom") for name in MODIFIED), ("lane_prediction", "mb_i")])
def test_learners_run_end_to_end_against_each_human(name, learner):
    res = run_trial(composed(f"learner={learner}", f"human={name}", *LEARN, *(MB if learner == "mb_i" else TOM), *TINY))
    s = res.summary
    assert math.isfinite(s["test_reward"]) and s["collisions"] == s["human_unconverged_rate"] == 0
    if learner == "tom":  # IRL fitted the default human's features to this human's data: converged, uphill, moved
        objective = res.curves["irl_objective"]
        assert s["learned.irl.converged"] == 1 and all(b >= a - 1e-9 for a, b in pairwise(objective))
        weights = [k.removeprefix("learned.weight.") for k in s if k.startswith("learned.weight.")]
        assert weights and any(s[f"learned.weight.{w}"] != s[f"learned.pretrain.weight.{w}"] for w in weights)
    else:
        assert res.curves["round_samples"] == [4.0] and s["learned.interaction_samples"] == 4
