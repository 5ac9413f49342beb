"""Figure aggressive: rewards against the aggressive human, and a trajectory per learner with the robot's
predictions of the human (dotted) beside what the human did: ToM predicts more yielding than happens."""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import pandas as pd

from analysis import curves, panels, style
from analysis.trajectories import EpisodeSource

NAME = "aggressive"
SWEEPS = ("aggressive",)


def draw(frame: pd.DataFrame, out_dir: Path, episodes: EpisodeSource | None = None) -> list[Path]:
    """aggressive.png / .pdf from the aggressive sweep's trials."""
    curves.require(frame, NAME)
    n_traj = frame["learner"].nunique() if episodes is not None else 0
    widths = [4.0] + [1.6] * n_traj
    fig, axes = plt.subplots(1, len(widths), figsize=(sum(widths) + 0.5, 4.8), width_ratios=widths, squeeze=False,
                             layout="constrained")
    axes = list(axes[0])
    curves.reward_curve(axes[0], frame, "test reward")
    if n_traj:
        panels.draw_row(axes[1:], frame, episodes, predictions=True)
    fig.suptitle("Fig. aggressive — the aggressive human: rewards and trajectories (dotted: predicted human)")
    return style.save(fig, out_dir, NAME)
