"""Shared look of the figures: the paper's names for learners and humans, fixed colours, axis labels, saving."""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

LEARNERS = {"tom": "ToM", "mb_off": "MB-OFF", "mb_on": "MB-ON", "mb_i": "MB-I", "mb_n": "MB-N", "ppo": "PPO",
            "oracle": "Oracle", "constant_velocity": "Constant velocity"}
HUMANS = {"default": "Original", "obstructed_view": "Obstructed view", "lane_prediction": "Lane prediction",
          "myopic": "Myopic", "nonisotropic": "Nonisotropic distance", "bounded_controls": "Bounded controls",
          "blindspot_protective": "Blindspot protective", "panicking": "Panicking", "aggressive": "Aggressive"}
_COLOURS = ["#1b9e77", "#d95f02", "#7570b3", "#e7298a", "#66a61e", "#e6ab02", "#a6761d", "#666666"]
PALETTE = {LEARNERS[k]: c for k, c in zip(LEARNERS, _COLOURS, strict=True)}

SAMPLES = "samples of interaction (executed time steps)"
REWARD = "test reward (mean, 95% CI over seeds × episodes)"


def learner_label(name: str) -> str:
    return LEARNERS.get(name, name)


def human_label(name: str) -> str:
    return HUMANS.get(name, name)


def ordered(names: Iterable[str], known: dict[str, str]) -> list[str]:
    """Names in the paper's order (known ones first, in `known`'s order), unknown ones after, sorted."""
    names = set(names)
    return [k for k in known if k in names] + sorted(names - set(known))


def palette(labels: Iterable[str]) -> dict[str, str]:
    """A colour per learner label: the fixed one where there is one, so a learner looks the same everywhere."""
    extra = iter(plt.get_cmap("tab10").colors)
    return {lab: PALETTE.get(lab) or next(extra) for lab in labels}


def save(fig: plt.Figure, out_dir: Path, stem: str) -> list[Path]:
    """Write the figure as `<stem>.png` (150 dpi) and `<stem>.pdf` into out_dir, close it, return both paths."""
    out_dir.mkdir(parents=True, exist_ok=True)
    paths = [out_dir / f"{stem}.png", out_dir / f"{stem}.pdf"]
    for p in paths:
        fig.savefig(p, dpi=150, bbox_inches="tight")
    plt.close(fig)
    return paths
