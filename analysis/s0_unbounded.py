"""Figure s0_unbounded: ToM against black-box model-based (MB-I) when the cars have no control bounds."""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import pandas as pd

from analysis import curves, style
from analysis.trajectories import EpisodeSource

NAME = "s0_unbounded"
SWEEPS = ("s0_unbounded",)


def draw(frame: pd.DataFrame, out_dir: Path, episodes: EpisodeSource | None = None) -> list[Path]:
    """s0_unbounded.png / .pdf from the s0_unbounded sweep's trials."""
    curves.require(frame, NAME)
    fig, ax = plt.subplots(figsize=(5.5, 4.2))
    curves.reward_curve(ax, frame)
    fig.suptitle("Fig. s0 unbounded — no control bounds (scenario merge_unbounded)")
    return style.save(fig, out_dir, NAME)
