"""Figure simmods: ToM, MB-I and MB-N against each modified human, a panel per human (seaborn relplot)."""

from __future__ import annotations

from pathlib import Path

import pandas as pd
import seaborn as sns

from analysis import curves, style
from analysis.stats import t_interval
from analysis.trajectories import EpisodeSource

NAME = "simmods"
SWEEPS = ("simmods",)


def draw(frame: pd.DataFrame, out_dir: Path, episodes: EpisodeSource | None = None) -> list[Path]:
    """simmods.png / .pdf: test reward against samples, one panel per modified human."""
    curves.require(frame, NAME)
    data = curves.labelled(frame)
    humans = [style.human_label(h) for h in style.ordered(data["human"], style.HUMANS)]
    order = [style.learner_label(n) for n in style.ordered(data["learner"], style.LEARNERS)]
    grid = sns.relplot(data=data, kind="line", x="n_samples", y="test_reward", col="Human", col_order=humans,
                       col_wrap=min(4, len(humans)), hue="Learner", hue_order=order, style="Learner",
                       style_order=order, palette=style.palette(order), errorbar=t_interval, markers=True,
                       dashes=False, height=3.0, aspect=1.1, facet_kws={"sharey": False})
    grid.set_axis_labels(style.SAMPLES, style.REWARD)
    grid.set_titles("{col_name}")
    for ax in grid.axes.flat:
        ax.grid(alpha=0.3)
    grid.figure.suptitle("Fig. simmods — ToM and black-box model-based against modified humans", y=1.03)
    return style.save(grid.figure, out_dir, NAME)
