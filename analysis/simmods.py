"""Figure simmods: ToM, MB-I and MB-N against each modified human, a panel per human (analysis.curves)."""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib.pyplot as plt
import pandas as pd

from analysis import curves, style
from analysis.trajectories import EpisodeSource

NAME = "simmods"
SWEEPS = ("simmods",)


def draw(frame: pd.DataFrame, out_dir: Path, episodes: EpisodeSource | None = None) -> list[Path]:
    """simmods.png / .pdf: test reward against samples, one panel per modified human."""
    curves.require(frame, NAME)
    humans = style.ordered(frame["human"], style.HUMANS)
    cols = min(4, len(humans))
    rows = math.ceil(len(humans) / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(3.3 * cols, 3.0 * rows + 0.4), squeeze=False, layout="constrained")
    for i, (ax, human) in enumerate(zip(axes.flat, humans, strict=False)):
        curves.reward_curve(ax, frame[frame["human"] == human], style.human_label(human), legend=i == 0)
        ax.set(xlabel="", ylabel="")  # shared labels below and left of the grid: the panels' own would touch
    for ax in list(axes.flat)[len(humans):]:
        ax.set_visible(False)
    fig.supxlabel(style.SAMPLES, fontsize=10)
    fig.supylabel(style.REWARD, fontsize=10)
    fig.suptitle("Fig. simmods — ToM and black-box model-based against modified humans")
    return style.save(fig, out_dir, NAME)
