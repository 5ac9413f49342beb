"""The world of an env from a trial-shaped config: scenario, ground-truth human and env settings.

A trial passes its own resolved config; `gym.make("hri_bench/Merge-v0")` without arguments uses the
defaults of conf/ (scenario merge, human default, planner nested, learner ppo), read without Hydra.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

from omegaconf import OmegaConf

from hri_bench.envs.core import EnvConfig, MergeCore
from hri_bench.humans.base import HumanSimulator
from hri_bench.registry import build_human
from hri_bench.world.scenario import Scenario

CONF = Path(__file__).resolve().parents[2] / "conf"
DEFAULTS = {"scenario": "merge", "human": "default", "planner": "nested", "learner": "ppo"}


def default_config(**groups: str) -> dict[str, Any]:
    """{group: config} of conf/<group>/<name>.yaml for scenario, human, planner and learner (names overridable)."""
    names = {**DEFAULTS, **groups}
    return {g: OmegaConf.to_container(OmegaConf.load(CONF / g / f"{n}.yaml"), resolve=True) for g, n in names.items()}


def make_human(cfg: Mapping[str, Any], scenario: Scenario) -> HumanSimulator:
    """A fresh ground-truth human of the config, with the planner's inner tolerances and first warm start
    (as `trial.build_setup`)."""
    p = cfg["planner"]
    return build_human(scenario, cfg["human"], p["inner_tol"], p["inner_max_iter"],
                       p.get("first_human_warm", "constant_velocity"))


def build_world(cfg: Mapping[str, Any] | None = None) -> tuple[Scenario, HumanSimulator, EnvConfig]:
    """Scenario, human and env settings of a config with groups scenario, human, planner, learner (env key)."""
    cfg = default_config() if cfg is None else cfg
    missing = [g for g in ("scenario", "human", "planner") if g not in cfg]
    if missing:
        raise ValueError(f"env config lacks the group(s) {missing}")
    scenario = Scenario.from_config(cfg["scenario"])
    env = EnvConfig.from_config((cfg.get("learner") or {}).get("env"), horizon=int(cfg["planner"]["horizon"]))
    return scenario, make_human(cfg, scenario), env


def make_core(who: str, scenario: Scenario | None, human: HumanSimulator | None, config: EnvConfig | None,
              cfg: Mapping[str, Any] | None) -> MergeCore:
    """The env core from objects (scenario and human, config optional) or, with neither, from `cfg` / conf/ defaults."""
    if scenario is None or human is None:
        if scenario is not None or human is not None:
            raise ValueError(f"{who}: pass both scenario and human, or neither (then cfg or the conf/ defaults)")
        scenario, human, from_cfg = build_world(cfg)
        config = config or from_cfg
    return MergeCore(scenario, human, config or EnvConfig())
