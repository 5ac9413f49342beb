"""Figure transfer: models trained against the default human, tested against each modified human (points:
mean and 95% CI over seeds, a colour per learner; the original human is the reference)."""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import pandas as pd
import seaborn as sns

from analysis import curves, style
from analysis.stats import t_interval
from analysis.trajectories import EpisodeSource

NAME = "transfer"
SWEEPS = ("transfer",)


def draw(frame: pd.DataFrame, out_dir: Path, episodes: EpisodeSource | None = None) -> list[Path]:
    """transfer.png / .pdf: test reward per tested human, at each learner's largest training sample size."""
    curves.require(frame, NAME)
    largest = frame.groupby("learner")["n_samples"].transform("max")
    data = curves.labelled(frame[frame["n_samples"] == largest])
    humans = [style.human_label(h) for h in style.ordered(data["human"], style.HUMANS)]
    order = [style.learner_label(n) for n in style.ordered(data["learner"], style.LEARNERS)]
    fig, ax = plt.subplots(figsize=(2.0 + 0.8 * len(humans), 4.2), layout="constrained")
    sns.pointplot(data=data, x="Human", y="test_reward", order=humans, hue="Learner", hue_order=order,
                  palette=style.palette(order), errorbar=t_interval, capsize=0.1, dodge=0.4, linestyle="none",
                  markers=["o", "X", "s", "P", "D", "^"][:len(order)], ax=ax)
    trained = ", ".join(sorted(set(data["train_human"].dropna().map(style.human_label)))) or "Original"
    sizes = ", ".join(f"{style.learner_label(k)} n={v}" for k, v in data.groupby("learner")["n_samples"].max().items())
    ax.set_xlabel(f"human tested against (models trained against: {trained}; {sizes})")
    ax.set_ylabel(style.REWARD)
    ax.tick_params(axis="x", rotation=30)
    ax.legend(title="learner", fontsize=8, title_fontsize=8)
    ax.grid(alpha=0.3)
    fig.suptitle("Fig. transfer — models trained on the original human, tested on modified humans")
    return style.save(fig, out_dir, NAME)
