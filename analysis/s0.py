"""Figure s0: test reward against samples for every learner against the ground-truth human, PPO on its own
(log) axis since its budgets are orders of magnitude larger, and a sample trajectory per learner."""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import pandas as pd

from analysis import curves, panels, style
from analysis.trajectories import EpisodeSource

NAME = "s0"
SWEEPS = ("s0", "s0_ppo")


def draw(frame: pd.DataFrame, out_dir: Path, episodes: EpisodeSource | None = None) -> list[Path]:
    """s0.png / s0.pdf from the trials of the s0 and s0_ppo sweeps."""
    curves.require(frame, NAME)
    model_based, ppo = frame[frame["learner"] != "ppo"], frame[frame["learner"] == "ppo"]
    n_traj = frame["learner"].nunique() if episodes is not None else 0
    widths = [4.0] * (not model_based.empty) + [3.0] * (not ppo.empty) + [1.4] * n_traj
    fig, axes = plt.subplots(1, len(widths), figsize=(sum(widths) + 0.5, 4.8), width_ratios=widths, squeeze=False,
                             layout="constrained")
    axes = list(axes[0])
    if not model_based.empty:
        curves.reward_curve(axes.pop(0), model_based, "model-based and ToM learners")
    if not ppo.empty:
        ax = axes.pop(0)
        curves.reward_curve(ax, ppo, "model-free (PPO)", log_x=True)
        if not model_based.empty:
            ax.set_ylabel("")
    if n_traj:
        panels.draw_row(axes, frame, episodes)
    fig.suptitle("Fig. s0 — learning to merge in front of the ground-truth human")
    return style.save(fig, out_dir, NAME)
