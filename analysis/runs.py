"""MLflow runs -> one pandas DataFrame with a row per trial (identity columns, then its metrics).

A sweep's trials are the runs its latest parent run lists (`trial.<hash>` tags): the ones it ran and
the ones a resumed sweep skipped because an earlier run had finished them. Only FINISHED runs count.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import pandas as pd

IDENTITY = ["learner", "human", "train_human", "scenario", "n_samples", "seed", "sweep", "scale", "trial_hash"]
COLUMNS = ["run_id", "status", *IDENTITY]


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


@dataclass
class SweepRuns:
    """The trials of a sweep's latest parent run at one scale."""

    name: str
    scale: str
    parent_id: str | None = None
    parent_status: str | None = None
    overrides: list[str] = field(default_factory=list)
    frame: pd.DataFrame = field(default_factory=lambda: pd.DataFrame(columns=COLUMNS))
    unfinished: int = 0  # listed trials whose run is not FINISHED (failed, killed, running)

    @property
    def complete(self) -> bool:
        return self.parent_status == "FINISHED" and self.unfinished == 0


def load_sweep(uri: str, experiment: str, name: str, scale: str) -> SweepRuns:
    """The FINISHED trials of the latest `name` sweep at `scale` in the store (an empty frame if it never ran)."""
    from hri_bench import tracking

    parent = tracking.latest_sweep(uri, experiment, name, scale)
    if parent is None:
        return SweepRuns(name, scale)
    frame = tidy(tracking.runs_frame(uri, sorted(set(tracking.sweep_members(parent).values()))))
    finished = frame[frame["status"] == "FINISHED"].reset_index(drop=True)
    overrides = parent.params.get("sweep.overrides", "").split()
    return SweepRuns(name, scale, parent.run_id, parent.status, overrides, finished, len(frame) - len(finished))
