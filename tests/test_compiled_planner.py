"""The compiled planner (planner.compile=true) chooses the eager planner's plans: through the true human's best
response (the robot's reward kernels) and through a black-box network (its forward and VJP kernels)."""

from __future__ import annotations

import pytest
import torch

from hri_bench.learners.blackbox.encoding import Encoding
from hri_bench.learners.blackbox.model import NetworkHumanModel
from hri_bench.learners.blackbox.network import Predictor
from hri_bench.planning import kernels
from hri_bench.planning.human_model import PlanContext

pytestmark = pytest.mark.compiled  # `make test-compiled`: compiles the planner's kernels

T = 5


def test_compiled_and_eager_planners_choose_the_same_plans(scenario, human, make_planner, kernel_cache):
    """One multi-start planning call on test starts: the compiled planner's plans and values are the eager
    planner's up to the optimiser's own tolerance (its stopping tests compare numbers equal to ~1e-13)."""
    planner, model = make_planner(starts=("warm", "left")), human.true_model()
    sit = scenario.test_starts(6)
    eager = planner.plan(sit, model)
    with kernels.compiled(True, kernel_cache):
        fast = planner.plan(sit, model)
    torch.testing.assert_close(fast.value, eager.value, rtol=0, atol=1e-6)
    torch.testing.assert_close(fast.u_R, eager.u_R, rtol=0, atol=1e-3)
    assert torch.equal(fast.start, eager.start)


def test_compiled_network_model_answers_as_the_eager_one(scenario, make_planner, kernel_cache, kernel_inputs):
    """A network human model: prediction and pullback compiled = eager (1e-10), and one planning call through it
    chooses the same plans (the network's weights are kernel inputs, not constants baked into the library)."""
    model = NetworkHumanModel(Predictor.initial(Encoding(history=5, horizon=T), [128, 128, 128], seed=3))
    sit, u_R, _ = kernel_inputs(4, seed=11)
    ctx, idx, g = PlanContext(sit, torch.zeros_like(u_R)), torch.arange(4), torch.ones_like(u_R)
    eager = model.respond(ctx, idx, u_R)
    with kernels.compiled(True, kernel_cache):
        fast = model.respond(ctx, idx, u_R)
        torch.testing.assert_close(fast.u_H, eager.u_H, rtol=1e-10, atol=1e-10)
        torch.testing.assert_close(fast.pullback(g), eager.pullback(g), rtol=1e-10, atol=1e-10)
        compiled_plan = make_planner().plan(scenario.test_starts(3), model)
    eager_plan = make_planner().plan(scenario.test_starts(3), model)
    torch.testing.assert_close(compiled_plan.value, eager_plan.value, rtol=0, atol=1e-6)


def test_the_test_episodes_tell_the_oracle_from_the_constant_velocity_robot(scenario, human, make_planner,
                                                                            kernel_cache):
    """On the 50 test episodes, paired by episode, the oracle's reward beats the no-influence baseline's
    (one-sided Wilcoxon signed-rank, p < 0.01). Run in chunks of 7 episodes: the kernels of small batches
    are the ones the other compiled tests build."""
    from scipy.stats import wilcoxon

    from hri_bench.evaluation import outcome_measures
    from hri_bench.robots import ConstantVelocityRobot, PlanningRobot
    from hri_bench.rollout import run_episodes

    start = scenario.test_starts(50)
    robots = {"oracle": PlanningRobot(make_planner(), human.true_model()),
              "cv": ConstantVelocityRobot(scenario.dynamics, T)}
    reward = {}
    with kernels.compiled(True, kernel_cache):
        for name, robot in robots.items():
            parts = [outcome_measures(scenario, run_episodes(scenario, robot, human, start.index(slice(i, i + 7))))
                     for i in range(0, 50, 7)]
            reward[name] = torch.cat([torch.as_tensor(p["reward"]) for p in parts])
    diff = (reward["oracle"] - reward["cv"]).numpy()
    assert diff.mean() > 0 and wilcoxon(diff, alternative="greater").pvalue < 0.01, diff
