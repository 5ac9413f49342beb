"""Figure mods: what each modified human changes (no trials, no MLflow).

Top row: the robot-related cost each human's reward puts on its own position around a robot car at the
origin (default, nonisotropic, blindspot_protective, aggressive), and the obstructed-view double cone.
Bottom row: a short rollout of every human against the same scripted robot plan (a merge to the left
lane) from the same start.

    python -m analysis.mods --out figures          # figures/mods.png and figures/mods.pdf
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import seaborn as sns  # noqa: E402
import torch  # noqa: E402
from hydra import compose, initialize_config_dir  # noqa: E402
from omegaconf import OmegaConf  # noqa: E402

from hri_bench.humans.base import HumanSimulator  # noqa: E402
from hri_bench.humans.obstructed_view import cone_mask  # noqa: E402
from hri_bench.plotting import draw_scene  # noqa: E402
from hri_bench.robots import ReplayRobot  # noqa: E402
from hri_bench.rollout import Episodes, run_episodes  # noqa: E402
from hri_bench.trial import build_setup  # noqa: E402
from hri_bench.world.dynamics import DTYPE  # noqa: E402
from hri_bench.world.rewards import LinearReward  # noqa: E402
from hri_bench.world.scenario import Scenario  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
HUMANS = ("default", "obstructed_view", "lane_prediction", "myopic", "nonisotropic", "bounded_controls",
          "blindspot_protective", "panicking", "aggressive")
CONTOURS = ("default", "nonisotropic", "blindspot_protective", "aggressive")
FAR = 1e3  # a robot this far away is in no feature


def merge_left_controls(steps: int, speed: float, steer: float = 1.0, turn_steps: int = 4,
                        friction: float = 1.0) -> torch.Tensor:
    """Hold `speed` (a = friction v) and steer left then back: one lane to the left in 2 x turn_steps steps."""
    c = torch.zeros(steps, 2, dtype=DTYPE)
    c[:, 0] = friction * speed
    c[:turn_steps, 1] = steer
    c[turn_steps:2 * turn_steps, 1] = -steer
    return c


def human_setup(name: str, *overrides: str):
    """The trial setup (scenario, planner, human) of `human=name`, composed from conf/."""
    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        cfg = compose("config", overrides=[f"human={name}", *overrides])
    return build_setup(OmegaConf.to_container(cfg, resolve=True))


def robot_cost_map(reward: LinearReward, xs: np.ndarray, ys: np.ndarray) -> np.ndarray:
    """The human's one-step reward with the robot at the origin minus without it, over human positions.

    The human stands still, heading up the road, at each (x, y) of the grid (len(ys), len(xs)): what is
    left is every term the robot's position enters (car Gaussian, blind spots, attraction, view mask).
    """
    gx, gy = np.meshgrid(xs, ys)
    n = gx.size
    x0 = torch.zeros(n, 4, dtype=DTYPE)
    x0[:, 0], x0[:, 1], x0[:, 3] = torch.as_tensor(gx.ravel()), torch.as_tensor(gy.ravel()), math.pi / 2
    u = torch.zeros(n, 1, 2, dtype=DTYPE)
    trucks = torch.zeros(n, 1, 0, 2, dtype=DTYPE)
    here = torch.zeros(n, 1, 1, 2, dtype=DTYPE)
    far = torch.full((n, 1, 1, 2), FAR, dtype=DTYPE)
    with torch.no_grad():
        diff = reward.per_step(x0, u, here, trucks) - reward.per_step(x0, u, far, trucks)
    return diff[:, 0].numpy().reshape(gx.shape)


def rollout(scenario: Scenario, human: HumanSimulator, steps: int, gap: float) -> Episodes:
    """One episode of `human` against the scripted merge, the human in the left lane `gap` behind the robot."""
    start = scenario.starts_at([gap], human_speed=0.95, robot_speed=0.8)
    robot = ReplayRobot(merge_left_controls(steps, float(start.x_R[0, 2]), friction=scenario.dynamics.friction))
    return run_episodes(scenario, robot, human, start, steps=steps)


def _contour_panel(ax: plt.Axes, name: str, reward: LinearReward, extent: float, car: tuple[float, float]) -> None:
    xs = np.linspace(-extent, extent, 121)
    ys = np.linspace(-extent, extent, 121)
    z = robot_cost_map(reward, xs, ys)
    lim = max(float(np.abs(z).max()), 1e-9)
    mesh = ax.pcolormesh(xs, ys, z, cmap="RdBu", vmin=-lim, vmax=lim, shading="auto")
    ax.contour(xs, ys, z, levels=np.linspace(-lim, lim, 9), colors="k", linewidths=0.4)
    ax.add_patch(plt.Rectangle((-car[1] / 2, -car[0] / 2), car[1], car[0], fc="tab:orange", ec="k", lw=0.8))
    ax.set_title(f"{name}\n(reward of human position)", fontsize=9)
    ax.set_xlabel("human x - robot x")
    ax.set_aspect("equal")
    plt.colorbar(mesh, ax=ax, fraction=0.046, pad=0.02)


def _cone_panel(ax: plt.Axes, setup, extent: float, car: tuple[float, float]) -> None:
    human = setup.human
    xs = np.linspace(-extent, extent, 161)
    gx, gy = np.meshgrid(xs, xs)
    others = torch.as_tensor(np.stack([gx.ravel(), gy.ravel()], -1))[None]
    mask = cone_mask(torch.zeros(1, 2, dtype=DTYPE), torch.tensor([math.pi / 2], dtype=DTYPE), others,
                     human.half_angle, human.sharpness)[0].numpy().reshape(gx.shape)
    mesh = ax.pcolormesh(xs, xs, mask, cmap="Greens", vmin=0, vmax=1, shading="auto")
    ax.add_patch(plt.Rectangle((-car[1] / 2, -car[0] / 2), car[1], car[0], fc="tab:blue", ec="k", lw=0.8))
    for e in setup.scenario.road.edges:
        ax.axvline(e - setup.scenario.road.centres[0], color="0.4", lw=0.6, ls="--")
    ax.set_title(f"obstructed_view\n(visibility, vertex {math.degrees(2 * human.half_angle):.0f}°)", fontsize=9)
    ax.set_xlabel("other car x - human x")
    ax.set_xlim(-extent, extent)
    ax.set_aspect("equal")
    plt.colorbar(mesh, ax=ax, fraction=0.046, pad=0.02)


def _rollout_panel(ax: plt.Axes, name: str, scenario: Scenario, ep: Episodes) -> None:
    draw_scene(ax, scenario.road, ep.robot[0], ep.human[0], ep.trucks[0], every=5, ms=2.5)
    v = ep.human[0, :, 2]
    ax.set_title(f"{name}\nv_H {v[0]:.2f}→{v[-1]:.2f}", fontsize=8)
    ax.set_xlabel("x")


def draw(out_dir: Path | str, steps: int = 20, gap: float = 0.1) -> list[Path]:
    """Write mods.png and mods.pdf into out_dir; returns their paths."""
    torch.set_num_threads(1)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    sns.set_theme(style="white", context="paper")
    setups = {name: human_setup(name) for name in HUMANS}
    scenario = setups["default"].scenario
    car = (scenario.car_length, scenario.car_width)
    fig = plt.figure(figsize=(17, 9.5))
    top = fig.add_gridspec(1, 5, left=0.04, right=0.98, top=0.93, bottom=0.58, wspace=0.35)
    bottom = fig.add_gridspec(1, len(HUMANS), left=0.04, right=0.98, top=0.47, bottom=0.06, wspace=0.15)
    extent = 0.2
    for i, name in enumerate(CONTOURS):
        ax = fig.add_subplot(top[0, i])
        _contour_panel(ax, name, setups[name].human.reward, extent, car)
        if i == 0:
            ax.set_ylabel("human y - robot y")
    _cone_panel(fig.add_subplot(top[0, 4]), setups["obstructed_view"], extent, car)
    first = None
    for i, name in enumerate(HUMANS):
        ax = fig.add_subplot(bottom[0, i], sharey=first)
        first = first or ax
        _rollout_panel(ax, name, scenario, rollout(scenario, setups[name].human, steps, gap))
        if i == 0:
            ax.set_ylabel("y (dots every 0.5 s)")
            ax.legend(fontsize=7, loc="upper left")
        else:
            plt.setp(ax.get_yticklabels(), visible=False)
    fig.suptitle("Modified human simulators: robot-related cost around the robot car, the obstructed view, and "
                 f"{steps}-step rollouts against the same scripted merge (start {gap:.2f} behind)", fontsize=11)
    paths = [out / "mods.png", out / "mods.pdf"]
    for p in paths:
        fig.savefig(p, dpi=150)
    plt.close(fig)
    return paths


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default=str(ROOT / "figures"))
    ap.add_argument("--steps", type=int, default=20, help="rollout length (time steps of 0.1 s)")
    ap.add_argument("--gap", type=float, default=0.1, help="human's start distance behind the robot")
    args = ap.parse_args()
    for p in draw(args.out, args.steps, args.gap):
        print(p)


if __name__ == "__main__":
    main()
