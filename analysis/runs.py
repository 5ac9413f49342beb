"""MLflow runs -> one pandas DataFrame with a row per trial (identity columns, then its metrics, then its
per-episode rewards), beside the long table of its per-episode measures and its params.

A parent run's trials are the runs it lists (`trial.<hash>` tags): the ones it ran and the ones a resumed
sweep skipped because an earlier run had finished them. A sweep's trials are those of all its parent runs (a
sweep run as several commands has one per command). Only FINISHED runs count.
The same frames come from an export of the store (analysis/export.py), so every figure works on either.
"""

from __future__ import annotations

import datetime as dt
import json
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import pandas as pd

if TYPE_CHECKING:
    from hri_bench.tracking import RunInfo

IDENTITY = ["learner", "human", "train_human", "scenario", "n_samples", "seed", "sweep", "scale", "trial_hash"]
COLUMNS = ["run_id", "status", *IDENTITY]
EPISODE_REWARDS = "episode_rewards"  # frame column: each trial's test rewards, a tuple in episode order
EPISODES_FILE = "episodes.json"  # a trial's artifact: measure -> one value per test episode (hri_bench/trial.py)


def tidy(raw: pd.DataFrame) -> pd.DataFrame:
    """mlflow.search_runs' frame (tags.*, metrics.*) -> columns run_id, status, IDENTITY..., then metrics by name."""
    if raw.empty:
        return pd.DataFrame(columns=COLUMNS)
    out = pd.DataFrame({"run_id": raw["run_id"], "status": raw["status"]})
    for key in IDENTITY:
        out[key] = raw[f"tags.{key}"] if f"tags.{key}" in raw else None
    for key in ("n_samples", "seed"):
        out[key] = pd.to_numeric(out[key], errors="raise").astype(int)
    metrics = raw[[c for c in raw.columns if c.startswith("metrics.")]]
    metrics = metrics.rename(columns=lambda c: c[len("metrics."):])
    return pd.concat([out, metrics], axis=1).reset_index(drop=True)


def episode_table(uri: str, run_ids: list[str]) -> pd.DataFrame:
    """Long table (run_id, episode, measures...) from each run's episodes.json artifact."""
    from hri_bench import tracking

    parts = []
    with tempfile.TemporaryDirectory() as tmp:
        for run_id in run_ids:
            where = Path(tmp, run_id)
            where.mkdir()
            path = tracking.download_artifact(uri, run_id, EPISODES_FILE, where)
            table = pd.DataFrame(json.loads(path.read_text()))
            parts.append(table.rename_axis("episode").reset_index().assign(run_id=run_id))
    if not parts:
        return pd.DataFrame(columns=["run_id", "episode", "reward"])
    long = pd.concat(parts, ignore_index=True)
    return long[["run_id", "episode", *[c for c in long.columns if c not in ("run_id", "episode")]]]


def with_episode_rewards(frame: pd.DataFrame, episodes: pd.DataFrame) -> pd.DataFrame:
    """The frame with column EPISODE_REWARDS: each trial's per-episode rewards (a tuple, episode order)."""
    rewards = episodes.sort_values(["run_id", "episode"]).groupby("run_id")["reward"].agg(tuple)
    missing = sorted(set(frame["run_id"]) - set(rewards.index))
    if missing:
        raise ValueError(f"run(s) without per-episode rewards ({EPISODES_FILE}): {', '.join(missing)}")
    return frame.assign(**{EPISODE_REWARDS: frame["run_id"].map(rewards)})


@dataclass
class SweepRuns:
    """The trials of a sweep at one scale (from the store, or from an export): of one parent run, or of several
    (`load_parents`); parent_id, parent_status and overrides are the latest parent's, `commands` every one's."""

    name: str
    scale: str
    parent_id: str | None = None
    parent_status: str | None = None
    overrides: list[str] = field(default_factory=list)
    frame: pd.DataFrame = field(default_factory=lambda: pd.DataFrame(columns=[*COLUMNS, EPISODE_REWARDS]))
    unfinished: int = 0  # listed trials whose run is not FINISHED (failed, killed, running)
    episodes: pd.DataFrame = field(default_factory=lambda: pd.DataFrame(columns=["run_id", "episode", "reward"]))
    params: pd.DataFrame = field(default_factory=lambda: pd.DataFrame(columns=["run_id"]))  # run_id, params.<key>...
    source: str = "store"  # or the export directory the sweep was read from
    commands: list[list[str]] = field(default_factory=list)  # overrides of each parent run read, oldest first
    parents: list[dict] = field(default_factory=list)  # parent_record of each parent run read, oldest first
    # trial hash -> "<export's trials.csv>:<run id>" of each trial the sweep skipped as finished in a committed
    # export (another sweep's, or its own from another machine): not in this store, copied from there on export
    borrowed: dict[str, str] = field(default_factory=dict)

    @property
    def complete(self) -> bool:
        return self.parent_status == "FINISHED" and self.unfinished == 0


def load_sweep(uri: str, experiment: str, name: str, scale: str, parent: RunInfo | None = None) -> SweepRuns:
    """The FINISHED trials of the latest `name` sweep at `scale` in the store (an empty frame if it never ran),
    or of the parent run `parent` of it."""
    from hri_bench import tracking

    parent = parent or tracking.latest_sweep(uri, experiment, name, scale)
    return load_parents(uri, name, scale, [parent] if parent is not None else [])


def load_sweep_parents(uri: str, experiment: str, name: str, scale: str) -> SweepRuns:
    """The FINISHED trials of every parent run of the `name` sweep at `scale` in the store (a sweep run as
    several commands, or resumed), as `load_parents` merges them; an empty frame if it never ran."""
    return load_parents(uri, name, scale, store_sweeps(uri, experiment).get((name, scale), []))


def store_sweeps(uri: str, experiment: str) -> dict[tuple[str, str], list[RunInfo]]:
    """(sweep, scale) of every sweep parent run in the store, sorted -> its parent runs, oldest first."""
    from hri_bench import tracking

    found: dict[tuple[str, str], list[RunInfo]] = {}
    for p in reversed(tracking.sweep_parents(uri, experiment)):  # the store lists the latest first
        if p.tags.get("sweep"):
            found.setdefault((p.tags["sweep"], p.tags.get("scale", "")), []).append(p)
    return dict(sorted(found.items(), key=lambda kv: kv[0]))


def parent_record(parent: RunInfo, raw: pd.DataFrame) -> dict:
    """When one parent run (one command) ran and what it cost: its start (UTC), wall minutes from start to end
    (None while running), and the FINISHED trials it ran itself (not those it skipped) with their trial-hours."""
    ran = raw[(raw["tags.mlflow.parentRunId"] == parent.run_id) & (raw["status"] == "FINISHED")] \
        if "tags.mlflow.parentRunId" in raw else raw.iloc[:0]
    hours = float(ran["metrics.wall_time"].sum()) / 3600 if "metrics.wall_time" in ran else 0.0
    start = parent.start_time
    return {"run_id": parent.run_id, "status": parent.status,
            "overrides": parent.params.get("sweep.overrides", "").split(),
            "started": None if start is None else
            dt.datetime.fromtimestamp(start / 1000, dt.UTC).strftime("%Y-%m-%d %H:%M:%S"),
            "wall_min": None if start is None or parent.end_time is None else
            round((parent.end_time - start) / 60000, 1),
            "trials_run": len(ran), "trial_hours": round(hours, 3)}


def load_parents(uri: str, name: str, scale: str, parents: list[RunInfo]) -> SweepRuns:
    """The trials the parent runs list, oldest parent first: a trial (hash) a later parent lists again (it ran
    it again, or skipped it as finished) is the later parent's run. Status and overrides are the latest
    parent's, `commands` every parent's; `unfinished` counts the trials whose run is not FINISHED."""
    from hri_bench import tracking

    if not parents:
        return SweepRuns(name, scale)
    members: dict[str, str] = {}
    borrowed: dict[str, str] = {}
    for p in parents:  # a later parent's record of a trial (run here, or skipped as exported) replaces an earlier
        ran, skipped = tracking.sweep_members(p), tracking.sweep_exported(p)
        for h in ran:
            borrowed.pop(h, None)
        for h in skipped:
            members.pop(h, None)
        members.update(ran)
        borrowed.update(skipped)
    split = [p.params.get("sweep.overrides", "").split() for p in parents]
    commands = [c for i, c in enumerate(split) if c not in split[:i]]  # each distinct command once, oldest first
    raw = tracking.runs_frame(uri, sorted(set(members.values())))
    frame = tidy(raw)
    finished = frame[frame["status"] == "FINISHED"].reset_index(drop=True)
    episodes = episode_table(uri, finished["run_id"].tolist())
    params = raw[["run_id", *sorted(c for c in raw.columns if c.startswith("params."))]] if not raw.empty else \
        pd.DataFrame(columns=["run_id"])
    params = params[params["run_id"].isin(finished["run_id"])].reset_index(drop=True)
    last = parents[-1]
    return SweepRuns(name, scale, last.run_id, last.status, split[-1], with_episode_rewards(finished, episodes),
                     len(frame) - len(finished), episodes, params, commands=commands,
                     parents=[parent_record(p, raw) for p in parents],
                     borrowed=borrowed)
