"""What a sweep's launcher saw of its jobs, for the report at the end of the sweep (hri_bench/callbacks.py).

The launchers (hri_bench/launchers.py, hri_bench/slurm_launcher.py) record every job that did not return a
result: a trial that raised or was stopped (its run says so too), a job the scheduler cancelled or lost (its
run, if it got one, may still say RUNNING). Once `settled`, every job of the sweep has ended, so a trial run
still RUNNING belongs to a job that is gone.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

HIDDEN = ("tracking.parent_run=",)  # overrides a sweep adds to every job: not part of a trial's identity


@dataclass(frozen=True)
class Outcome:
    """A job that did not complete: its overrides (as its run's `overrides` tag shows them), why, one line."""

    overrides: str
    status: str  # "failed" or "killed"
    error: str


class Outcomes:
    """The jobs of the current sweep that did not complete, and whether all its jobs have ended."""

    def __init__(self) -> None:
        self.jobs: list[Outcome] = []
        self.settled = False
        self.launching = False  # this process launched the sweep (its trials run here with hydra.launcher.n_jobs=1)

    def reset(self) -> None:
        """A sweep starts, launched by this process."""
        self.jobs, self.settled, self.launching = [], False, True

    def record(self, overrides: Sequence[str], status: str, error: str) -> None:
        self.jobs.append(Outcome(shown(overrides), status, " ".join(error.split())))


SWEEP = Outcomes()  # one sweep per launching process


def shown(overrides: Sequence[str]) -> str:
    """A job's overrides as one string, without those the sweep adds to every job (max 5000 characters)."""
    return " ".join(o for o in overrides if not o.startswith(HIDDEN))[:5000]
