"""Test reward against samples of interaction, one line per learner: mean and 95% CI over seeds (seaborn)."""

from __future__ import annotations

import matplotlib.pyplot as plt
import pandas as pd
import seaborn as sns

from analysis import style
from analysis.stats import t_interval


def labelled(frame: pd.DataFrame) -> pd.DataFrame:
    """The frame with display columns Learner and Human (the paper's names)."""
    return frame.assign(Learner=frame["learner"].map(style.learner_label), Human=frame["human"].map(style.human_label))


def reward_curve(ax: plt.Axes, frame: pd.DataFrame, title: str = "", log_x: bool = False, legend: bool = True) -> None:
    """Lines of test reward over n_samples, a colour per learner, shaded 95% t-interval over seeds."""
    data = labelled(frame)
    order = [style.learner_label(n) for n in style.ordered(data["learner"], style.LEARNERS)]
    sns.lineplot(data=data, x="n_samples", y="test_reward", hue="Learner", hue_order=order, style="Learner",
                 style_order=order, palette=style.palette(order), errorbar=t_interval, markers=True, dashes=False,
                 ax=ax, legend=legend)
    if log_x:
        ax.set_xscale("log")
    ax.set_xlabel(style.SAMPLES)
    ax.set_ylabel(style.REWARD)
    if title:
        ax.set_title(title)
    if legend and ax.get_legend() is not None:
        ax.legend(title="learner", fontsize=8, title_fontsize=8)
    ax.grid(alpha=0.3)


def require(frame: pd.DataFrame, figure: str) -> None:
    """A figure drawn from no trials is an error naming the figure (not an empty plot)."""
    if frame.empty:
        raise ValueError(f"figure {figure}: no finished trials to draw (run its sweep: python -m analysis)")
