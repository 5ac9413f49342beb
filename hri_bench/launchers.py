"""What hri_bench's launchers share: each trial's failure is recorded instead of raised.

Hydra re-raises the first failed job's exception after a batch (a traceback beside the sweep's report) and
then skips the callbacks' `on_multirun_end`. `settle` records every job that did not complete in
`outcomes.SWEEP` and hands Hydra a completed return (NaN) in its place: the sweep callback then prints one
line per failed or killed trial and exits 1 (hri_bench/callbacks.py). The launchers themselves live where
Hydra looks for plugins: hydra_plugins/hri_bench_launchers/ (`local`: joblib, `slurm`: submitit).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from hydra.core.utils import JobReturn, JobStatus

from hri_bench.outcomes import SWEEP
from hri_bench.signals import TrialStopped


class JobLost(RuntimeError):
    """A job that ended without a result (cancelled, timed out, out of memory, its node lost: `killed`)."""

    def __init__(self, message: str, killed: bool) -> None:
        super().__init__(message)
        self.killed = killed


def one_line(e: BaseException) -> str:
    """An error as one line: its type and the first line of its message (a lost job: its message)."""
    text = [ln.strip() for ln in str(e).splitlines() if ln.strip()]
    if isinstance(e, TrialStopped | JobLost):
        return text[0] if text else type(e).__name__
    return f"{type(e).__name__}: {text[0] if text else ''}"[:500]


def settle(returns: Sequence[JobReturn]) -> list[JobReturn]:
    """Record each job that did not complete (failed or killed) and replace its return by a completed NaN."""
    for r in returns:
        if r.status == JobStatus.COMPLETED:
            continue
        error = r._return_value
        killed = isinstance(error, TrialStopped) or (isinstance(error, JobLost) and error.killed)
        SWEEP.record(list(r.overrides or []), "killed" if killed else "failed",
                     one_line(error) if isinstance(error, BaseException) else str(error))
        r.status, r._return_value = JobStatus.COMPLETED, math.nan
    SWEEP.settled = True
    return list(returns)
