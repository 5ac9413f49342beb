"""Hydra callback: the MLflow side of a sweep, in the launching process.

Before workers start it checks the store and creates it and the sweep's parent run (on a fresh sqlite
database, parallel workers race on schema creation: `table metrics already exists`), with the sweep's name,
scale, overrides, swept values and composed config. The parent run's id travels in every job's config
(`tracking.parent_run`, added to the sweep's overrides), so jobs find it on any launcher and under Slurm's
`--export=NONE`. SIGTERM/SIGINT stop the sweep (hri_bench/signals.py). When the sweep ends it prints one line
per trial that failed or was killed (from the store and from what the launcher saw, hri_bench/outcomes.py)
and the counts, ends the parent run FINISHED, FAILED or KILLED, and exits 1 if a trial did not finish.
"""

from __future__ import annotations

import atexit
import sys
from typing import Any

from hydra.experimental.callback import Callback
from omegaconf import DictConfig, OmegaConf, open_dict, read_write

from hri_bench import signals
from hri_bench.outcomes import SWEEP

PARENT_KEY = "tracking.parent_run"


def _sweep_identity(config: DictConfig) -> tuple[str | None, str | None]:
    """(sweep name, scale) of a `+sweep=<name>` run, else (None, None)."""
    name = config.hydra.runtime.choices.get("sweep")
    return (name, str(config.get("scale"))) if name else (None, None)


def _resolved(node: Any) -> Any:
    """A config node as plain data, resolved where it can be (`${hydra:...}` cannot be at sweep start)."""
    if not OmegaConf.is_config(node):
        return node
    try:
        return OmegaConf.to_container(node, resolve=True)
    except Exception:  # noqa: BLE001 - fall back to the unresolved text
        return OmegaConf.to_container(node, resolve=False)


def parent_params(config: DictConfig) -> tuple[str, dict[str, str], dict[str, str], str]:
    """Run name, params, tags and config.yaml text of a sweep's parent run."""
    overrides = list(config.hydra.overrides.task)
    sweep, scale = _sweep_identity(config)
    shown_ = [o for o in overrides if not o.startswith(("+sweep=", "scale=", "tracking."))]
    name = f"sweep {sweep} | {scale}" + (f" | {' '.join(shown_)}" if shown_ else "") if sweep else \
        "sweep " + (" ".join(overrides) if overrides else "(defaults)")
    swept = _resolved(config.hydra.sweeper.get("params")) or {}
    params = {"sweep.overrides": " ".join(overrides), "sweep.params": str(swept)}
    params.update({f"sweep.params.{k}": str(v) for k, v in swept.items()})
    tags = {"sweep": sweep, "scale": scale} if sweep else {}
    body = OmegaConf.masked_copy(config, [k for k in config if k != "hydra"])
    return name[:250], params, tags, OmegaConf.to_yaml(OmegaConf.create(_resolved(body)))


def pass_parent(config: DictConfig, run_id: str) -> None:
    """Add `tracking.parent_run=<id>` to the overrides every job of the sweep is composed with."""
    with read_write(config.hydra), open_dict(config.hydra):
        config.hydra.overrides.hydra.append(f"{PARENT_KEY}={run_id}")


class MlflowSweepCallback(Callback):
    """One MLflow parent run per sweep, its id passed to every trial in the trial's config."""

    def __init__(self) -> None:
        self.uri: str | None = None
        self.run_id: str | None = None
        self.handlers: dict[int, object] | None = None

    def on_multirun_start(self, config: DictConfig, **kwargs: Any) -> None:
        from hri_bench import tracking  # mlflow: imported only when a sweep really starts
        from hri_bench.validation import ConfigError

        # Hydra turns a callback's exception into a warning; without the store the workers would race,
        # so a failure here stops the sweep (SystemExit is not swallowed).
        try:
            self.uri = tracking.tracking_uri(config.tracking.uri)
            tracking.check_store(self.uri)
            name, params, tags, text = parent_params(config)
            self.run_id = tracking.start_parent(self.uri, config.tracking.experiment, name, params, tags)
            tracking.log_text_to(self.uri, self.run_id, text, "sweep_config.yaml")
        except ConfigError as e:
            raise SystemExit(f"hri_bench: error: {e}") from None
        except Exception as e:  # noqa: BLE001 - reported and fatal
            raise SystemExit(f"hri_bench: error: cannot set up the MLflow store for the sweep: {e}") from None
        pass_parent(config, self.run_id)
        SWEEP.reset()
        self.handlers = signals.install()
        # Hydra calls on_multirun_end only when the sweep returns; if it raises, the parent ends here.
        atexit.register(self._end)

    def on_multirun_end(self, config: DictConfig, **kwargs: Any) -> None:
        if self._end():
            raise SystemExit(1)

    def _end(self) -> bool:
        """Report, end the parent run; True if a trial failed or was killed (or the report could not be made)."""
        from hri_bench import tracking

        if not (self.uri and self.run_id):
            return False
        uri, run_id, self.run_id = self.uri, self.run_id, None
        try:
            failed = report(uri, run_id)
        except Exception as e:  # noqa: BLE001 - the store broke during the sweep
            print(f"hri_bench: error: cannot read the sweep's runs from tracking.uri {uri}: {e}", file=sys.stderr)
            failed = True
        stopped = signals.last
        status = "KILLED" if stopped else "FAILED" if failed else "FINISHED"
        try:
            tracking.end_parent(uri, run_id, status, {tracking.STOP_TAG: stopped.name} if stopped else None)
        except Exception as e:  # noqa: BLE001
            print(f"hri_bench: error: cannot end the sweep's parent run {run_id}: {e}", file=sys.stderr)
        signals.restore(self.handlers)
        return failed or stopped is not None


def report(uri: str, parent_id: str) -> bool:
    """Print a line per failed or killed trial of the sweep, then the counts; True if any did not finish.

    A trial run still RUNNING once the launcher saw every job end belongs to a job that is gone (killed by
    the scheduler, its node lost): it is marked KILLED here. A trial with a FINISHED run counts as finished
    whatever its other runs under this parent say (a pre-empted job that Slurm requeued). A job that never
    opened a run (cancelled while pending, or failing before its run) is reported from the launcher's record.
    """
    from hri_bench import tracking
    from hri_bench.resume import failure_line

    kids = tracking.children(uri, parent_id)
    parent = tracking.get_run(uri, parent_id)
    members = tracking.sweep_members(parent)
    seen = {k.tags.get("overrides", "") for k in kids}
    launcher = {o.overrides: o for o in SWEEP.jobs}
    failed = killed = 0
    done = {k.tags.get("trial_hash") for k in kids if k.status == "FINISHED"}
    for k in sorted(kids, key=lambda k: k.name):
        if k.status == "FINISHED" or k.tags.get("trial_hash") in done:  # e.g. a requeued job finished it later
            continue
        overrides = k.tags.get("overrides", "")
        error = k.tags.get("error", "")
        if k.status == "RUNNING":
            lost = launcher.get(overrides)
            if not SWEEP.settled:
                error = "did not finish (status RUNNING)"
            else:
                why = lost.error if lost else f"the sweep was {signals.last}" if signals.last else "killed"
                error = f"its job ended without closing the run ({why})"
                tracking.mark_killed(uri, k.run_id, error)
        is_killed = k.status == "KILLED" or (k.status == "RUNNING" and SWEEP.settled)
        killed += is_killed
        failed += not is_killed
        print(failure_line(k.name, overrides, error, "killed" if is_killed else "failed"), file=sys.stderr)
    for o in SWEEP.jobs:
        if o.overrides not in seen:  # no run: the job never reached its trial
            killed += o.status == "killed"
            failed += o.status != "killed"
            print(failure_line("", o.overrides, o.error, o.status), file=sys.stderr)
    finished = len(done)
    skipped = sum(run_id not in {k.run_id for k in kids} for run_id in members.values())
    skipped += len(set(tracking.sweep_exported(parent)) - set(members))  # finished on another machine, exported
    print(f"hri_bench: sweep: {finished} trials finished, {skipped} skipped (already finished), {failed} failed, "
          f"{killed} killed", file=sys.stderr)
    return bool(failed or killed)
