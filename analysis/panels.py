"""Which trials a figure's trajectory panels show, and drawing a row of them (s0, aggressive)."""

from __future__ import annotations

import matplotlib.pyplot as plt
import pandas as pd

from analysis import style, trajectories
from analysis.trajectories import EpisodeSource


def representatives(frame: pd.DataFrame) -> pd.DataFrame:
    """Per learner, the trial at its largest n_samples with the lowest seed (one row per learner, paper order)."""
    best = frame.sort_values(["n_samples", "seed"], ascending=[False, True]).groupby("learner", sort=False).head(1)
    order = style.ordered(best["learner"], style.LEARNERS)
    return best.set_index("learner").loc[order].reset_index()


def draw_row(axes: list[plt.Axes], frame: pd.DataFrame, episodes: EpisodeSource, predictions: bool = False) -> None:
    """One trajectory panel per learner (its representative trial), all on the same test episode."""
    for ax, (_, row) in zip(axes, representatives(frame).iterrows(), strict=True):
        trial = episodes(row["run_id"])
        title = f"{style.learner_label(row['learner'])}, n={row['n_samples']}"
        trajectories.draw(ax, trial, trajectories.middle_episode(trial), title, predictions=predictions)
    axes[0].set_ylabel("y (along the road; dots every 1 s)")
    axes[0].legend(fontsize=7, loc="lower left")
