"""Checks of a composed trial config that must fail before any work starts, with one-line messages."""

from __future__ import annotations

import math
from collections.abc import Mapping


class ConfigError(ValueError):
    """A config value that cannot describe a trial."""


def _finite_weights(weights: Mapping, where: str) -> None:
    for k, v in weights.items():
        if not isinstance(v, int | float) or isinstance(v, bool) or not math.isfinite(v):
            raise ConfigError(f"{where}.{k} must be a finite number, got {v!r}")


def validate(cfg: Mapping) -> None:
    """Raise ConfigError on impossible numbers; building the world/planner checks the rest."""
    for key, low in (("n_test_episodes", 1), ("n_samples", 0), ("torch_threads", 1)):
        v = cfg[key]
        if not isinstance(v, int) or isinstance(v, bool) or v < low:
            raise ConfigError(f"{key} must be an integer >= {low}, got {v!r}")
    if not isinstance(cfg["seed"], int) or isinstance(cfg["seed"], bool):
        raise ConfigError(f"seed must be an integer, got {cfg['seed']!r}")
    h = cfg["planner"]["horizon"]
    if not isinstance(h, int) or h < 1:
        raise ConfigError(f"planner.horizon must be an integer >= 1, got {h!r}")
    hh = cfg["human"]["horizon"]
    if not isinstance(hh, int) or hh < 1:
        raise ConfigError(f"human.horizon must be an integer >= 1, got {hh!r}")
    _finite_weights(cfg["human"]["weights"], "human.weights")
    _finite_weights(cfg["scenario"]["robot_weights"], "scenario.robot_weights")
    steps = cfg["scenario"]["episode_steps"]
    if not isinstance(steps, int) or isinstance(steps, bool) or steps < 1:
        raise ConfigError(f"scenario.episode_steps must be an integer >= 1, got {steps!r}")
