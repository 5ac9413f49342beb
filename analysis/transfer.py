"""Figure transfer: models trained against the default human, tested against each modified human (points:
mean and 95% interval of analysis.stats.summarize, a colour per learner; the original human is the reference)."""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from analysis import curves, style
from analysis.stats import summarize
from analysis.trajectories import EpisodeSource

NAME = "transfer"
SWEEPS = ("transfer",)
MARKERS = ["o", "X", "s", "P", "D", "^"]


def draw(frame: pd.DataFrame, out_dir: Path, episodes: EpisodeSource | None = None) -> list[Path]:
    """transfer.png / .pdf: test reward per tested human, at each learner's largest training sample size."""
    curves.require(frame, NAME)
    largest = frame.groupby("learner")["n_samples"].transform("max")
    chosen = frame[frame["n_samples"] == largest]
    table = curves.labelled(summarize(chosen, ["human", "learner"]))
    humans = style.ordered(table["human"], style.HUMANS)
    learners = style.ordered(table["learner"], style.LEARNERS)
    colours = style.palette([style.learner_label(n) for n in learners])
    fig, ax = plt.subplots(figsize=(max(5.5, 2.0 + 0.8 * len(humans)), 4.2), layout="constrained")
    width = 0.4
    for k, learner in enumerate(learners):
        rows = table[table["learner"] == learner].set_index("human").reindex(humans)
        x = np.arange(len(humans)) + (k - (len(learners) - 1) / 2) * width / max(1, len(learners) - 1)
        label = style.learner_label(learner)
        ax.plot(x, rows["mean"], MARKERS[k % len(MARKERS)], color=colours[label], label=label, ls="none")
        err = np.vstack([rows["mean"] - rows["ci_low"], rows["ci_high"] - rows["mean"]])
        ok = np.isfinite(err).all(axis=0)
        ax.errorbar(x[ok], rows["mean"][ok], yerr=err[:, ok], fmt="none", ecolor=colours[label], capsize=3)
    curves.note_intervals(ax, table)
    ax.set_xticks(np.arange(len(humans)), [style.human_label(h) for h in humans], rotation=30, ha="right")
    trained = ", ".join(sorted(set(chosen["train_human"].dropna().map(style.human_label)))) or "Original"
    sizes = ", ".join(f"{style.learner_label(k)} n={v}" for k, v in chosen.groupby("learner")["n_samples"].max().items())
    ax.set_xlabel(f"human tested against (models trained against: {trained}; {sizes})")
    ax.set_ylabel(style.REWARD)
    ax.legend(title="learner", fontsize=8, title_fontsize=8)
    ax.grid(alpha=0.3)
    fig.suptitle("Fig. transfer — models trained on the original human, tested on modified humans")
    return style.save(fig, out_dir, NAME)
