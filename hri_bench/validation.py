"""Checks of a composed trial config that must fail before any work starts, each with a one-line message naming the key.

`validate(cfg)` runs a table of rules (`rules(cfg)`: key path -> check) over the resolved config; building
the world, planner and learner (`trial.build_setup`) checks what only those objects know (feature names,
planner options, a learner's own keys). `check_cache_dir` checks that the artifact cache can be written;
`tracking.check_store` does the same for the MLflow store. The checks are small reusable functions
(`integer`, `number`, `mapping`, `known_keys`, ...), shared by every section's own checks;
`settings.TrialSettings.from_config` runs `validate` once and types the result.
"""

from __future__ import annotations

import math
import os
import tempfile
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

SEED_MAX = 2**32 - 1  # numpy's legacy seeding (np.random.seed) takes 0 .. 2**32 - 1
MISSING = object()    # what `at` returns for an absent key


class ConfigError(ValueError):
    """A config value that cannot describe a trial."""


Check = Callable[[str, Any], None]  # (key path, value) -> None, or ConfigError naming the path


def _is_int(v: Any) -> bool:
    return isinstance(v, int) and not isinstance(v, bool)


def _is_number(v: Any) -> bool:
    return isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v)


def _bounds(low: float | None, high: float | None, above: float | None = None) -> str:
    if above is not None:
        return f" > {above}"
    if low is not None and high is not None:
        return f" in [{low}, {high}]"
    return f" >= {low}" if low is not None else (f" <= {high}" if high is not None else "")


def _fail(path: str, what: str, value: Any) -> None:
    raise ConfigError(f"{path} must be {what}, got {value!r}")


def integer(low: int | None = None, high: int | None = None) -> Check:
    """An int (not a bool) within [low, high]."""
    def check(path: str, v: Any) -> None:
        if not _is_int(v) or (low is not None and v < low) or (high is not None and v > high):
            _fail(path, "an integer" + _bounds(low, high), v)
    return check


def number(low: float | None = None, high: float | None = None, above: float | None = None) -> Check:
    """A finite int or float within [low, high] (or strictly above `above`)."""
    def check(path: str, v: Any) -> None:
        if (not _is_number(v) or (low is not None and v < low) or (high is not None and v > high)
                or (above is not None and v <= above)):
            _fail(path, "a finite number" + _bounds(low, high, above), v)
    return check


def boolean() -> Check:
    def check(path: str, v: Any) -> None:
        if not isinstance(v, bool):
            _fail(path, "true or false", v)
    return check


def text() -> Check:
    """A non-empty string."""
    def check(path: str, v: Any) -> None:
        if not isinstance(v, str) or not v.strip():
            _fail(path, "a non-empty string", v)
    return check


def optional(inner: Check) -> Check:
    """null (or absent), else `inner`."""
    def check(path: str, v: Any) -> None:
        if v is not None and v is not MISSING:
            inner(path, v)
    check.may_be_missing = True  # type: ignore[attr-defined]
    return check


def mapping(values: Check | None = None) -> Check:
    """A mapping (a config group or section); with `values`, each entry checked as `path.key`."""
    def check(path: str, v: Any) -> None:
        if not isinstance(v, Mapping):
            _fail(path, "a mapping (key: value)", v)
        for k, item in v.items() if values else ():
            values(f"{path}.{k}", item)
    return check


def interval(low: float | None = None) -> Check:
    """[lo, hi]: two finite numbers with lo <= hi (and lo >= low)."""
    def check(path: str, v: Any) -> None:
        if (not isinstance(v, list | tuple) or len(v) != 2 or not all(map(_is_number, v)) or v[0] > v[1]
                or (low is not None and v[0] < low)):
            _fail(path, "a range [low, high] of finite numbers with low <= high" + (f", low >= {low}" if low else ""), v)
    return check


def numbers(low: float | None = None) -> Check:
    """A non-empty list of finite numbers (each >= low)."""
    def check(path: str, v: Any) -> None:
        if (not isinstance(v, list | tuple) or not v or not all(map(_is_number, v))
                or (low is not None and min(v) < low)):
            _fail(path, "a non-empty list of finite numbers" + _bounds(low, None), v)
    return check


def increasing() -> Check:
    """A non-empty, strictly increasing list of finite numbers (e.g. lane centres)."""
    def check(path: str, v: Any) -> None:
        if not isinstance(v, list | tuple) or not v or not all(map(_is_number, v)) or list(v) != sorted(set(v)):
            _fail(path, "a non-empty increasing list of finite numbers", v)
    return check


def indices(n: int, what: str) -> Check:
    """A non-empty list of integers in 0 .. n-1 (e.g. lane indices)."""
    def check(path: str, v: Any) -> None:
        if not isinstance(v, list | tuple) or not v or not all(_is_int(i) and 0 <= i < n for i in v):
            _fail(path, f"a non-empty list of {what} in 0..{n - 1}", v)
    return check


def feature_params() -> Check:
    """Feature shape constants (scenario.features, a human's features): finite, > 0 but for car_offset_along."""
    def check(path: str, v: Any) -> None:
        mapping(number())(path, v)
        for k, x in v.items():
            if k != "car_offset_along" and x <= 0:
                _fail(f"{path}.{k}", "a finite number > 0", x)
    return check


def known_keys(cfg: Mapping, known: set[str] | frozenset[str], where: str,
               error: type[ValueError] = ConfigError) -> None:
    """Every key of the section `where` is one of `known`; else `error` naming the unknown ones and the known."""
    unknown = sorted(set(cfg) - set(known))
    if unknown:
        raise error(f"{where}: unknown key(s) {unknown}; known: {', '.join(sorted(known))}")


def at(cfg: Mapping, path: str) -> Any:
    """The value at a dotted key path, MISSING if absent (a non-mapping on the way is a ConfigError)."""
    node: Any = cfg
    walked: list[str] = []
    for part in path.split("."):
        if not isinstance(node, Mapping):
            _fail(".".join(walked), "a mapping (key: value)", node)
        if part not in node:
            return MISSING
        node = node[part]
        walked.append(part)
    return node


def human_rules(prefix: str) -> list[tuple[str, Check]]:
    """A human config (`human`, or `train_human` for transfer)."""
    return [(prefix, mapping()), (f"{prefix}.name", text()), (f"{prefix}.horizon", integer(1)),
            (f"{prefix}.weights", mapping(number())), (f"{prefix}.features", optional(feature_params()))]


def scenario_rules() -> list[tuple[str, Check]]:
    """Types and sections of `scenario`; Scenario.from_config checks the values' meaning (lanes, signs)."""
    s = "scenario"
    rules: list[tuple[str, Check]] = [
        (s, mapping()), (f"{s}.name", text()), (f"{s}.dt", number(above=0)), (f"{s}.friction", number(low=0)),
        (f"{s}.min_speed", optional(number())), (f"{s}.episode_steps", integer(1)), (f"{s}.robot_lane", integer(0)),
        (f"{s}.human_sees_trucks", boolean()), (f"{s}.control_bounds", boolean()), (f"{s}.effort_weight", number()),
        (f"{s}.road", mapping()), (f"{s}.road.lane_width", number(above=0)), (f"{s}.road.centres", increasing()),
        (f"{s}.car", mapping(number(above=0))),
        (f"{s}.trucks", mapping()), (f"{s}.trucks.speed", number()), (f"{s}.trucks.ahead", number()),
        (f"{s}.trucks.length", number(above=0)), (f"{s}.trucks.width", number(above=0)),
        (f"{s}.features", feature_params()), (f"{s}.robot_weights", mapping(number())),
    ]
    for part in ("train", "test"):
        rules += [(f"{s}.{part}", mapping()), (f"{s}.{part}.gap", interval()),
                  (f"{s}.{part}.human_speed", interval()), (f"{s}.{part}.robot_speed", interval())]
    return rules + [(f"{s}.test.seed", integer(0, SEED_MAX)), (f"{s}.test.lane_weights", numbers(low=0)),
                    (f"{s}.test.close_gap", number()), (f"{s}.test.close_fraction", number(low=0)),
                    (f"{s}.test.min_gap_same_lane", number(low=0))]


def data_rules(n_lanes: int) -> list[tuple[str, Check]]:
    """`data`: collection episodes, the isolation and off-policy start distributions (hri_bench/data/collect.py)."""
    lanes = indices(n_lanes, "lane indices")
    iso, off = "data.isolation", "data.off_policy"
    return [("data", mapping()), ("data.episode_steps", integer(1)),
            (iso, mapping()), (f"{iso}.n_samples", integer(0)), (f"{iso}.human_lanes", lanes),
            (f"{iso}.lateral_offset", number(low=0)), (f"{iso}.heading_offset", number(low=0)),
            (f"{iso}.human_speed", interval(low=0)), (f"{iso}.robot_behind", number()),
            (off, mapping()), (f"{off}.robot_lanes", lanes), (f"{off}.human_lanes", lanes),
            (f"{off}.relative_y", interval()), (f"{off}.min_gap_same_lane", number(low=0)),
            (f"{off}.robot_speed", interval(low=0)), (f"{off}.human_speed", interval(low=0))]


def number_or_mapping() -> Check:
    """One finite number, or a mapping of them (e.g. a prior std for all features or per feature)."""
    def check(path: str, v: Any) -> None:
        (mapping(number()) if isinstance(v, Mapping) else number())(path, v)
    return check


def strings() -> Check:
    """A non-empty list of non-empty strings."""
    def check(path: str, v: Any) -> None:
        if not isinstance(v, list | tuple) or not v or not all(isinstance(x, str) and x for x in v):
            _fail(path, "a non-empty list of names", v)
    return check


_BLACK_BOX = [("learner.network", mapping()), ("learner.training", mapping())]
_ROUNDS = [*_BLACK_BOX, ("learner.schedule", mapping())]
# The built-in learners' sections (their modules check the values inside; a plugin learner checks its own).
LEARNER_RULES: dict[str, list[tuple[str, Check]]] = {
    "tom": [("learner.prior_mean", mapping(number())), ("learner.prior_std", number_or_mapping()),
            ("learner.reference", text()), ("learner.optimiser", mapping()), ("learner.hessian_reg", number(low=0)),
            ("learner.segment_stride", integer(1)), ("learner.derivative_chunk", integer(1))],
    "mb_off": _BLACK_BOX, "mb_on": _ROUNDS, "mb_i": _ROUNDS, "mb_n": [*_ROUNDS, *human_rules("learner.unmodified")],
    "ppo": [("learner.policy", text()), ("learner.ppo", optional(mapping())), ("learner.env", optional(mapping())),
            ("learner.n_envs", integer(1)), ("learner.rollout_steps", integer(1))],
}


def rules(cfg: Mapping) -> list[tuple[str, Check]]:
    """Every rule, in order: a section is checked before the keys inside it."""
    top: list[tuple[str, Check]] = [
        ("seed", integer(0, SEED_MAX)), ("n_samples", integer(0)), ("n_test_episodes", integer(1)),
        ("torch_threads", integer(1)), ("progress", boolean()), ("blind", boolean()), ("resume", boolean()),
        ("cache_dir", optional(text())), ("resume_export", optional(text())),
        ("tracking", mapping()), ("tracking.uri", optional(text())), ("tracking.experiment", text()),
        ("tracking.plot_episodes", optional(integer(0))), ("tracking.parent_run", optional(text())),
        *human_rules("human"), ("train_human", optional(mapping())),
        *scenario_rules(),
        ("planner", mapping()), ("planner.horizon", integer(1)), ("planner.starts", strings()),
        ("learner", mapping()), ("learner.name", text()),
    ]
    learner = at(cfg, "learner.name") if isinstance(at(cfg, "learner"), Mapping) else None
    top += LEARNER_RULES.get(learner, []) if isinstance(learner, str) else []
    if isinstance(at(cfg, "train_human"), Mapping):
        top += human_rules("train_human")
    road = at(cfg, "scenario.road") if isinstance(at(cfg, "scenario"), Mapping) else None
    centres = road.get("centres") if isinstance(road, Mapping) else None
    n_lanes = len(centres) if isinstance(centres, list | tuple) else 0
    lanes = indices(n_lanes, "lane indices")
    top += [("scenario.robot_lane", integer(0, n_lanes - 1)), ("scenario.trucks.lanes", lanes),
            ("scenario.train.human_lanes", lanes), ("scenario.test.human_lanes", lanes)]
    return top + data_rules(n_lanes)


def validate(cfg: Mapping) -> None:
    """Raise ConfigError, naming the key, on the first value that cannot describe a trial."""
    for path, check in rules(cfg):
        v = at(cfg, path)
        if v is MISSING:
            if getattr(check, "may_be_missing", False):
                continue
            raise ConfigError(f"{path} is missing (conf/ defines it; was it deleted with ~{path}?)")
        check(path, v)


def check_writable_dir(path: str | os.PathLike, key: str) -> None:
    """`path` is, or can be created as, a directory this process writes in; else ConfigError naming `key`."""
    p = Path(path).resolve()
    existing = p
    while not existing.exists():  # the nearest existing ancestor: where the directory would be created
        existing = existing.parent
    if not existing.is_dir():
        raise ConfigError(f"{key}: {existing} is not a directory")
    try:  # a real probe: root passes every permission test, but not /proc or a read-only mount
        tempfile.TemporaryDirectory(prefix=".hri_bench-probe-", dir=existing).cleanup()
    except OSError as e:
        raise ConfigError(f"{key}: cannot create or write {existing} ({e.strerror or e})") from None


def check_cache_dir(path: str | os.PathLike | None) -> None:
    """cache_dir must be a directory this process can create and write (null: caching off)."""
    if path is not None:
        check_writable_dir(path, f"cache_dir {str(path)!r}")
