"""A trial's config, checked once, as typed settings: what `trial.build_setup` turns into objects.

`TrialSettings.from_config(cfg)` runs the rule table (`validation.validate`: every value's type and range,
one line naming the key) and returns frozen settings of the trial, its planner, its human(s), its data and
its learner. The sections that determine a cached artifact (scenario, human, planner, data, learner) are
kept as composed (`.config`), because the cache and resume keys hash them exactly as the user wrote them;
everything a learner reads is a typed field. A learner family checks its own `learner` section into its own
settings (tom: `ToMSettings`, ppo: `PPOSettings`, the black boxes: network/training/schedule).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from hri_bench.planning.nested import PlannerConfig
from hri_bench.resume import hashed
from hri_bench.validation import known_keys, validate


def _plain(section: Mapping[str, Any]) -> dict[str, Any]:
    """A section as a plain dict (a copy: settings never share a mutable config with their caller)."""
    return {k: _plain(v) if isinstance(v, Mapping) else (list(v) if isinstance(v, list | tuple) else v)
            for k, v in section.items()}


@dataclass(frozen=True)
class HumanSettings:
    """A ground-truth human: the plugin `name` and its section, which the plugin checks and reads."""

    config: dict[str, Any]

    @property
    def name(self) -> str:
        return str(self.config["name"])

    @staticmethod
    def from_config(cfg: Mapping[str, Any]) -> HumanSettings:
        return HumanSettings(_plain(cfg))


@dataclass(frozen=True)
class DataSettings:
    """How data is collected: the pre-training budget, and the section the collectors read (`config`)."""

    isolation_samples: int
    config: dict[str, Any]

    @staticmethod
    def from_config(cfg: Mapping[str, Any]) -> DataSettings:
        return DataSettings(int(cfg["isolation"]["n_samples"]), _plain(cfg))


def planner_settings(cfg: Mapping[str, Any]) -> PlannerConfig:
    """PlannerConfig from the `planner` group; unknown keys are an error naming them."""
    known_keys(cfg, {f.name for f in dataclasses.fields(PlannerConfig)}, "planner")
    p = dict(cfg)
    p["starts"] = tuple(p["starts"])
    return PlannerConfig(**p)


@dataclass(frozen=True)
class TrialSettings:
    """One trial: budget, seed and test size, where it caches, and the settings of its parts."""

    seed: int
    n_samples: int
    n_test_episodes: int
    torch_threads: int
    progress: bool
    cache_dir: Path | None
    plot_episodes: int
    scenario: dict[str, Any]        # the scenario section (Scenario.from_config checks what it means)
    planner: PlannerConfig
    planner_config: dict[str, Any]  # the planner section as composed, less hash-neutral keys (what caches hash)
    human: HumanSettings            # the human the robot is tested against
    train_human: HumanSettings | None  # transfer: the human the learner's data come from (None: `human`)
    data: DataSettings
    learner: dict[str, Any]         # the learner section; its family checks it into its own settings

    @property
    def learner_name(self) -> str:
        return str(self.learner["name"])

    @property
    def data_human(self) -> HumanSettings:
        """The human the learner's data come from."""
        return self.train_human if self.train_human is not None else self.human

    @staticmethod
    def from_config(cfg: Mapping[str, Any]) -> TrialSettings:
        """Check the resolved config (ConfigError naming the first bad key) and type it."""
        validate(cfg)
        cache_dir = cfg.get("cache_dir")
        plot = cfg["tracking"].get("plot_episodes", 6)
        return TrialSettings(
            seed=int(cfg["seed"]), n_samples=int(cfg["n_samples"]), n_test_episodes=int(cfg["n_test_episodes"]),
            torch_threads=int(cfg["torch_threads"]), progress=bool(cfg.get("progress")),
            cache_dir=None if cache_dir is None else Path(cache_dir), plot_episodes=0 if plot is None else int(plot),
            scenario=_plain(cfg["scenario"]), planner=planner_settings(cfg["planner"]),
            planner_config=hashed("planner", _plain(cfg["planner"])), human=HumanSettings.from_config(cfg["human"]),
            train_human=HumanSettings.from_config(cfg["train_human"]) if cfg.get("train_human") else None,
            data=DataSettings.from_config(cfg["data"]), learner=_plain(cfg["learner"]))
