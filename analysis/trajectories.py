"""Trajectory panels from a trial's `trajectories.npz` artifact: road, trucks, robot and human paths, and
(where the robot had a model) what it predicted the human would do."""

from __future__ import annotations

import tempfile
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import torch
from omegaconf import OmegaConf

from hri_bench.plotting import HUMAN, draw_scene
from hri_bench.world.scenario import Scenario


@dataclass
class TrialEpisodes:
    """A trial's scenario and its episode arrays (robot, human, trucks, rewards, predicted_H, ...)."""

    scenario: Scenario
    arrays: Mapping[str, np.ndarray]

    @property
    def n_episodes(self) -> int:
        return int(self.arrays["robot"].shape[0])


EpisodeSource = Callable[[str], TrialEpisodes]  # run id -> its episodes


class MlflowEpisodes:
    """EpisodeSource reading a run's trajectories.npz and config.yaml artifacts (downloaded once per run)."""

    def __init__(self, uri: str) -> None:
        self.uri = uri
        self.dir = Path(tempfile.mkdtemp(prefix="hri_bench_traj_"))
        self.cache: dict[str, TrialEpisodes] = {}

    def __call__(self, run_id: str) -> TrialEpisodes:
        from hri_bench import tracking

        if run_id not in self.cache:
            where = self.dir / run_id
            where.mkdir(exist_ok=True)
            npz = tracking.download_artifact(self.uri, run_id, "trajectories.npz", where)
            cfg = OmegaConf.to_container(OmegaConf.load(tracking.download_artifact(self.uri, run_id, "config.yaml", where)))
            with np.load(npz) as data:
                arrays = {k: data[k] for k in data.files}
            self.cache[run_id] = TrialEpisodes(Scenario.from_config(cfg["scenario"]), arrays)
        return self.cache[run_id]


def predicted_paths(trial: TrialEpisodes, episode: int, every: int) -> list[np.ndarray]:
    """(T+1, 2) paths of the human the robot predicted at every `every`-th step (from the human's state then)."""
    pred = trial.arrays.get("predicted_H")
    if pred is None or not np.isfinite(pred[episode]).any():
        return []
    human = trial.arrays["human"][episode]
    paths = []
    for t in range(0, pred.shape[1], every):
        x0 = torch.as_tensor(human[t], dtype=torch.float64)
        states = trial.scenario.dynamics.rollout(x0, torch.as_tensor(pred[episode, t], dtype=torch.float64))
        paths.append(np.vstack([human[t, :2], states[:, :2].numpy()]))
    return paths


def draw(ax: plt.Axes, trial: TrialEpisodes, episode: int, title: str = "", predictions: bool = False,
         every: int = 10) -> None:
    """One test episode on `ax`: lanes, truck paths, robot and human paths (dots every `every` steps), and
    with `predictions` the robot's predicted human plans (dashed) at those steps."""
    a, road = trial.arrays, trial.scenario.road
    robot, human, trucks = a["robot"][episode], a["human"][episode], a["trucks"][episode]
    draw_scene(ax, road, robot, human, trucks, every)
    if predictions:
        for k, p in enumerate(predicted_paths(trial, episode, every)):
            ax.plot(p[:, 0], p[:, 1], color=HUMAN, lw=1.0, ls=":", label="predicted human" if k == 0 else None)
    ys = np.concatenate([robot[:, 1], human[:, 1]])
    ax.set_ylim(ys.min() - 0.1, max(ys.max(), trucks[-1, :, 1].max(initial=ys.max())) + 0.2)
    gap = robot[0, 1] - human[0, 1]
    ax.set_title(f"{title}\ngap {gap:.2f}, R {a['rewards'][episode].sum():.1f}", fontsize=8)
    ax.set_xlabel("x (lateral)")


def middle_episode(trial: TrialEpisodes) -> int:
    """The test episode drawn by default: the middle start gap (test episodes are ordered by gap)."""
    return trial.n_episodes // 2
