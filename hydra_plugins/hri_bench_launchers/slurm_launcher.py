"""`hydra/launcher=slurm` (conf/hydra/launcher/slurm.yaml): hydra-submitit-launcher's Slurm launcher, robust to lost jobs.

The plugin's launcher submits one array job per sweep and then takes each job's result in turn: the first
task that ended without one (``scancel``, a time limit, out of memory, a lost node) raises
``UncompletedJobError`` at once, while the other tasks are still running, and the whole sweep is reported
as failed. This launcher waits for every task, and turns each into a finished, failed or killed trial
(hri_bench/launchers.py records it for the sweep's report). If the launching process itself is stopped
(SIGTERM/SIGINT), it cancels the sweep's jobs. The steps of a job run with ``srun --export=ALL`` so that
submitit finds its variables even when the job is submitted with ``--export=NONE``; the trial finds its
parent run in its config, and the one variable the config reads (the sweeps' search path) comes with the job.
"""

from __future__ import annotations

import logging
import os
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from hydra.core.singleton import Singleton
from hydra.core.utils import JobReturn, JobStatus, filter_overrides

from hri_bench.launchers import JobLost, settle
from hri_bench.outcomes import SWEEP
from hri_bench.signals import Stopped

try:
    from hydra_plugins.hydra_submitit_launcher.config import BaseQueueConf
    from hydra_plugins.hydra_submitit_launcher.submitit_launcher import SlurmLauncher
except ImportError:  # the `slurm` extra is not installed: hydra/launcher=slurm then names the missing plugin
    SlurmLauncher = None  # type: ignore[assignment,misc]

log = logging.getLogger(__name__)
CANCEL_WAIT_S = 40.0  # after cancelling a stopped sweep's jobs: Slurm's KillWait (30 s) and a margin
POLL_S = 2.0  # how often the launcher looks for finished tasks (result files; sacct at most as submitit allows)
# Slurm states of a task that was stopped from outside (its trial is reported killed, not failed).
# Variables the jobs' config needs (conf/config.yaml's sweeps search path), passed even under --export=NONE.
CONFIG_ENV = ("HRI_BENCH_SWEEPS",)
KILLED_STATES = ("CANCELLED", "TIMEOUT", "PREEMPTED", "NODE_FAIL", "OUT_OF_MEMORY", "DEADLINE", "BOOT_FAIL")


def trace_line(trace: str) -> str:
    """The error line of a job's traceback as submitit reports it (the last unindented line of the trace)."""
    lines = [ln.rstrip() for ln in trace.splitlines()]
    body = [ln for ln in lines if ln and not ln.startswith((" ", "-", "Traceback", "You can check", "or at paths"))]
    return body[-1] if body else "no traceback"


def collect(job: Any, overrides: Sequence[str]) -> JobReturn:
    """A finished task's JobReturn; a task without one (cancelled, lost, crashed) as a failed JobReturn."""
    from submitit.core.utils import FailedJobError, UncompletedJobError

    try:
        return job.results()[0]
    except UncompletedJobError:
        state = str(job.state)
        error: Exception = JobLost(f"Slurm job {job.job_id} ended without a result (state {state})",
                                   killed=state.upper().startswith(KILLED_STATES))
    except FailedJobError as e:  # the job's Python raised outside the trial (e.g. an import error on the node)
        error = JobLost(f"Slurm job {job.job_id} failed: {trace_line(str(e))}", killed=False)
    return JobReturn(overrides=list(overrides), status=JobStatus.FAILED, _return_value=error)


if SlurmLauncher is not None:

    class SlurmTrialLauncher(SlurmLauncher):
        """submitit's Slurm launcher that waits for every task and reports each trial's outcome."""

        def executor(self) -> Any:
            """The submitit executor with this launcher's parameters (as the plugin's `launch` builds it)."""
            import submitit

            params = dict(self.params)
            init = {"folder": params.pop("submitit_folder")}
            if "max_num_timeout" in params:
                init[f"{self._EXECUTOR}_max_num_timeout"] = params.pop("max_num_timeout")
            executor = submitit.AutoExecutor(cluster=self._EXECUTOR, **init)
            base = set(BaseQueueConf.__dataclass_fields__)
            params = {k if k in base else f"{self._EXECUTOR}_{k}": v for k, v in params.items()}
            params.setdefault(f"{self._EXECUTOR}_srun_args", ["--export=ALL"])
            executor.update_parameters(**params)
            return executor

        def __call__(self, *args: Any, **kwargs: Any) -> JobReturn:
            """In the job: the launching process's config variables first, then the plugin's job."""
            for k, v in getattr(self, "config_env", {}).items():
                os.environ.setdefault(k, v)
            return super().__call__(*args, **kwargs)

        def launch(self, job_overrides: Sequence[Sequence[str]], initial_job_idx: int) -> Sequence[JobReturn]:
            assert self.config is not None
            self.config_env = {k: os.environ[k] for k in CONFIG_ENV if k in os.environ}
            executor = self.executor()
            sweep_dir = Path(str(self.config.hydra.sweep.dir))
            sweep_dir.mkdir(parents=True, exist_ok=True)
            args = []
            for i, overrides in enumerate(job_overrides):
                idx = initial_job_idx + i
                log.info(f"\t#{idx} : {' '.join(filter_overrides(overrides))}")
                args.append((list(overrides), "hydra.sweep.dir", idx, f"job_id_for_{idx}", Singleton.get_state()))
            jobs = executor.map_array(self, *zip(*args, strict=True))
            log.info(f"Submitted Slurm array job {jobs[0].job_id.split('_')[0]} ({len(jobs)} tasks), output in {sweep_dir}")
            try:
                wait(jobs)
            except Stopped:
                started = [job for job in jobs if Path(job.paths.stdout).exists()]  # their trials may hold a run
                for job in jobs:
                    job.cancel(check=False)
                wait(jobs, limit_s=CANCEL_WAIT_S, results_of=started)  # their trials close their own runs (SIGTERM)
                SWEEP.settled = True
                raise
            return settle([collect(job, o) for job, o in zip(jobs, job_overrides, strict=True)])


def wait(jobs: Sequence[Any], limit_s: float | None = None, results_of: Sequence[Any] = ()) -> None:
    """Until every task has ended, whatever the others do (a cancelled task ends only itself), or `limit_s`.

    Tasks in `results_of` have ended only once their result file is written: Slurm calls a cancelled task
    CANCELLED at once, while its trial, stopped by SIGTERM, is still closing its run (it has KillWait to do so).
    """
    pending, deadline = list(jobs), None if limit_s is None else time.monotonic() + limit_s
    awaited = {id(job) for job in results_of}

    def ended(job: Any) -> bool:
        if id(job) in awaited:
            return Path(job.paths.result_pickle).exists()
        return job.done(force_check=deadline is not None)

    while pending and (deadline is None or time.monotonic() < deadline):
        pending = [job for job in pending if not ended(job)]
        if pending:
            time.sleep(POLL_S)
