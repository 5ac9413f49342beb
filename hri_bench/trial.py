"""One trial: build the world from config, fit the learner, run the test episodes, log to MLflow."""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import torch

from hri_bench.cache import ArtifactCache
from hri_bench.evaluation import outcome_measures, summarize
from hri_bench.learners.base import TrialSetup
from hri_bench.planning import kernels
from hri_bench.planning.nested import NestedPlanner
from hri_bench.registry import LEARNERS, build_human
from hri_bench.rollout import Episodes, run_episodes
from hri_bench.settings import HumanSettings, TrialSettings
from hri_bench.world.scenario import Scenario

if TYPE_CHECKING:  # mlflow is imported by tracking only where a run is logged
    from hri_bench import tracking


@dataclass
class TrialResult:
    summary: dict[str, float]
    measures: dict[str, np.ndarray]
    episodes: Episodes
    wall_time: float
    curves: dict[str, list[float]] = field(default_factory=dict)
    model_dir: Path | None = None


def run_name(cfg: Mapping, variant: Sequence[str] = ()) -> str:
    """Readable run name: learner | human (| trained on another human) | n | seed (| scenario), then the
    overrides that make a variant of it (e.g. an ablation's `planner.horizon=5`), which the name would hide."""
    human = cfg["human"]["name"]
    if cfg.get("train_human"):
        human = f"{human} (trained on {cfg['train_human']['name']})"
    name = f"{cfg['learner']['name']} | {human} | n={cfg['n_samples']} | seed={cfg['seed']}"
    scenario = cfg["scenario"]["name"]
    parts = [name] + ([scenario] if scenario != "merge" else []) + list(variant)
    return " | ".join(parts)


def build_setup(cfg: Mapping) -> TrialSetup:
    """World, planner and ground-truth human of a trial (all config errors surface here, before work): the
    config is checked once into TrialSettings, and every object is built from those."""
    settings = TrialSettings.from_config(cfg)
    scenario = Scenario.from_config(settings.scenario)
    pcfg = settings.planner
    planner = NestedPlanner(scenario, pcfg)
    kernels.configure(pcfg.compile, None if settings.cache_dir is None else settings.cache_dir / "kernels")

    def make_human(human: HumanSettings):
        return build_human(scenario, human.config, pcfg.inner_tol, pcfg.inner_max_iter, pcfg.first_human_warm)

    train_human = make_human(settings.train_human) if settings.train_human is not None else None
    setup = TrialSetup(settings, scenario, planner, make_human(settings.human), ArtifactCache(settings.cache_dir),
                       train_human=train_human)
    setup.learner = LEARNERS.get(settings.learner_name)(settings.learner, setup)  # its config errors surface here too
    return setup


def run_trial(cfg: Mapping, log: tracking.TrialLogger | None = None, setup: TrialSetup | None = None) -> TrialResult:
    """Fit the learner named in cfg and evaluate it on the fixed test episodes."""
    t0 = time.perf_counter()
    setup = setup or build_setup(cfg)
    s = setup.settings
    torch.set_num_threads(s.torch_threads)
    learner = setup.learner or LEARNERS.get(s.learner_name)(s.learner, setup)
    torch.manual_seed(setup.seed)
    np.random.seed(setup.seed)
    robot = learner.fit()
    t_fit = time.perf_counter() - t0
    start = setup.scenario.test_starts(s.n_test_episodes)
    episodes = run_episodes(setup.scenario, robot, setup.human, start, progress=s.progress)
    measures = outcome_measures(setup.scenario, episodes)
    summary = summarize(measures)
    wall = time.perf_counter() - t0
    summary.update(wall_time=wall, fit_time=t_fit, eval_time=wall - t_fit)
    if getattr(robot, "plans", 0):  # planner health: outer evaluations and plans that missed the tolerance
        summary.update(planner_evaluations=robot.evaluations, planner_unconverged_rate=robot.unconverged / robot.plans)
    if getattr(setup.human, "solves", 0):  # the ground-truth human's best responses that missed inner_tol
        summary["human_unconverged_rate"] = setup.human.unconverged / setup.human.solves
    summary.update({f"learned.{k}": v for k, v in learner.logged_params().items()})
    if getattr(learner, "dir", None) is not None:
        summary["model_from_cache"] = float(learner.from_cache)
    result = TrialResult(summary, measures, episodes, wall, learner.curves(), learner.artifact_dir())
    if log is not None:
        log_result(log, cfg, setup, result)
    return result


def log_result(log: tracking.TrialLogger, cfg: Mapping, setup: TrialSetup, result: TrialResult) -> None:
    """Metrics, per-episode series, the per-episode table and a trajectory plot."""
    log.metrics(result.summary)
    m = result.measures
    log.series("episode_reward", m["reward"].tolist())
    for name, values in result.curves.items():
        log.series(f"train.{name}", [float(v) for v in values])
    if result.model_dir is not None:
        log.artifacts(result.model_dir, "model")
    table = {k: v.astype(float).tolist() for k, v in m.items()}
    log.dict(table, "episodes.json")
    log.npz(dataclasses.asdict(result.episodes), "trajectories.npz")
    n_plot = setup.settings.plot_episodes
    if n_plot > 0:
        from hri_bench.plotting import plot_episodes, spread  # matplotlib: ~1 CPU-s to import, only when plotting

        fig = plot_episodes(setup.scenario, result.episodes, spread(len(m["reward"]), n_plot), title=run_name(cfg))
        log.figure(fig, "trajectories.png")
        import matplotlib.pyplot as plt

        plt.close(fig)
