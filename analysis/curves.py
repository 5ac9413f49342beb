"""Test reward against samples of interaction, one line per learner: the mean and the 95% interval of
analysis.stats.summarize (the two-way bootstrap over seeds x episodes the verdicts use; none from one seed)."""

from __future__ import annotations

import matplotlib.pyplot as plt
import pandas as pd
import seaborn as sns

from analysis import style
from analysis.stats import summarize


def labelled(frame: pd.DataFrame) -> pd.DataFrame:
    """The frame with display columns Learner and Human (the paper's names), where it has learner / human."""
    out = frame.assign(Learner=frame["learner"].map(style.learner_label))
    return out.assign(Human=frame["human"].map(style.human_label)) if "human" in frame else out


def note_intervals(ax: plt.Axes, table: pd.DataFrame) -> None:
    """Say in the axes when some points have no interval because they come from one seed."""
    single = table["seeds"] < 2
    if single.any():
        text = "one seed: no interval" if single.all() else "points from one seed: no interval"
        ax.text(0.99, 0.01, text, transform=ax.transAxes, ha="right", va="bottom", fontsize=7, color="0.3")


def reward_curve(ax: plt.Axes, frame: pd.DataFrame, title: str = "", log_x: bool = False, legend: bool = True) -> None:
    """Lines of mean test reward over n_samples, a colour per learner, shaded 95% interval (stats.summarize;
    error bars for a learner with one sample size)."""
    data = labelled(summarize(frame, ["learner", "n_samples"]))
    order = [style.learner_label(n) for n in style.ordered(data["learner"], style.LEARNERS)]
    colours = style.palette(order)
    sns.lineplot(data=data, x="n_samples", y="mean", hue="Learner", hue_order=order, style="Learner",
                 style_order=order, palette=colours, errorbar=None, markers=True, dashes=False, ax=ax, legend=legend)
    for label, g in data.sort_values("n_samples").groupby("Learner"):
        if len(g) > 1:
            ax.fill_between(g["n_samples"], g["ci_low"], g["ci_high"], color=colours[label], alpha=0.2, linewidth=0)
        elif g["ci_low"].notna().all():  # one sample size: a band would have no width
            ax.errorbar(g["n_samples"], g["mean"], yerr=[g["mean"] - g["ci_low"], g["ci_high"] - g["mean"]], fmt="none",
                        ecolor=colours[label], capsize=3)
    note_intervals(ax, data)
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
