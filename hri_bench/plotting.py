"""Trajectory plot of test episodes (road, trucks, robot and human paths), for MLflow and the figures."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from hri_bench.rollout import Episodes  # noqa: E402
from hri_bench.world.road import Road  # noqa: E402
from hri_bench.world.scenario import Scenario  # noqa: E402

ROBOT, HUMAN = "tab:orange", "tab:blue"


def draw_scene(ax: plt.Axes, road: Road, robot: np.ndarray, human: np.ndarray, trucks: np.ndarray,
               every: int = 10, ms: float = 3.0) -> None:
    """One episode on `ax`: lane and road edges, truck paths (T, M, >=2), human and robot paths (T, >=2) with
    dots every `every` steps, and the road's x range; callers add limits along y, titles and labels."""
    for e in road.edges:
        outer = e in (road.left, road.right)
        ax.axvline(e, color="0.3", lw=1.2 if outer else 0.6, ls="-" if outer else "--")
    for m in range(trucks.shape[1]):
        ax.plot(trucks[:, m, 0], trucks[:, m, 1], color="0.5", lw=6, alpha=0.4, solid_capstyle="butt")
    for path, colour, label in ((human, HUMAN, "human"), (robot, ROBOT, "robot")):
        ax.plot(path[:, 0], path[:, 1], color=colour, lw=1.5, label=label)
        ax.plot(path[::every, 0], path[::every, 1], "o", color=colour, ms=ms)
    ax.set_xlim(road.left - 0.05, road.right + 0.05)
    ax.tick_params(labelsize=7)


def plot_episodes(scenario: Scenario, ep: Episodes, which: list[int], title: str = "") -> plt.Figure:
    """One panel per episode: lanes, truck paths, and the robot (orange) and human (blue) paths."""
    n = len(which)
    fig, axes = plt.subplots(1, n, figsize=(1.8 * n + 0.6, 5.0), squeeze=False, sharey=True)
    for ax, i in zip(axes[0], which, strict=True):
        y_lo = min(ep.robot[i, :, 1].min(), ep.human[i, :, 1].min()) - 0.1
        y_hi = max(ep.robot[i, :, 1].max(), ep.human[i, :, 1].max(), ep.trucks[i, -1, :, 1].max(initial=0)) + 0.2
        draw_scene(ax, scenario.road, ep.robot[i], ep.human[i], ep.trucks[i])
        ax.set_ylim(y_lo, y_hi)
        gap = ep.robot[i, 0, 1] - ep.human[i, 0, 1]
        ax.set_title(f"ep {i}\ngap {gap:.2f}\nR {ep.rewards[i].sum():.1f}", fontsize=8)
        ax.set_xlabel("x")
    axes[0, 0].set_ylabel("y (dots every 1 s)")
    axes[0, 0].legend(fontsize=7, loc="lower left")
    if title:
        fig.suptitle(title, fontsize=9)
    fig.tight_layout()
    return fig


def spread(n_total: int, k: int) -> list[int]:
    """k episode indices spread evenly over n_total (test episodes are ordered by start gap)."""
    return sorted({int(round(v)) for v in np.linspace(0, n_total - 1, min(k, n_total))})
