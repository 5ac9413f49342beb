"""Hydra callback: the MLflow side of a sweep, in the launching process.

Before workers start it creates the store and the sweep's parent run (on a fresh sqlite database,
parallel workers race on schema creation: `table metrics already exists`), with the sweep's name,
scale, overrides, swept values and composed config; workers inherit the parent run id through the
environment. When the sweep ends it prints one line per trial that failed (or never finished) and a
count of the trials run and skipped, and ends the parent run FINISHED or FAILED.
"""

from __future__ import annotations

import atexit
import os
import sys
from typing import Any

from hydra.experimental.callback import Callback
from omegaconf import DictConfig, OmegaConf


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
    shown = [o for o in overrides if not o.startswith(("+sweep=", "scale=", "tracking."))]
    name = f"sweep {sweep} | {scale}" + (f" | {' '.join(shown)}" if shown else "") if sweep else \
        "sweep " + (" ".join(overrides) if overrides else "(defaults)")
    swept = _resolved(config.hydra.sweeper.get("params")) or {}
    params = {"sweep.overrides": " ".join(overrides), "sweep.params": str(swept)}
    params.update({f"sweep.params.{k}": str(v) for k, v in swept.items()})
    tags = {"sweep": sweep, "scale": scale} if sweep else {}
    body = OmegaConf.masked_copy(config, [k for k in config if k != "hydra"])
    return name[:250], params, tags, OmegaConf.to_yaml(OmegaConf.create(_resolved(body)))


class MlflowSweepCallback(Callback):
    """One MLflow parent run per sweep; trials (child runs) find it through HRI_BENCH_PARENT_RUN."""

    def __init__(self) -> None:
        self.uri: str | None = None
        self.run_id: str | None = None

    def on_multirun_start(self, config: DictConfig, **kwargs: Any) -> None:
        from hri_bench import tracking  # mlflow: imported only when a sweep really starts

        # Hydra turns a callback's exception into a warning; without the store the workers would race,
        # so a failure here stops the sweep (SystemExit is not swallowed).
        try:
            self.uri = tracking.tracking_uri(config.tracking.uri)
            name, params, tags, text = parent_params(config)
            self.run_id = tracking.start_parent(self.uri, config.tracking.experiment, name, params, tags)
            tracking.log_text_to(self.uri, self.run_id, text, "sweep_config.yaml")
        except Exception as e:  # noqa: BLE001 - reported and fatal
            raise SystemExit(f"hri_bench: error: cannot set up the MLflow store for the sweep: {e}") from e
        os.environ[tracking.PARENT_ENV] = self.run_id
        # Hydra calls on_multirun_end only when every job succeeded; otherwise the parent ends FAILED here.
        atexit.register(self._end, failed=True)

    def on_multirun_end(self, config: DictConfig, **kwargs: Any) -> None:
        self._end(failed=False)

    def _end(self, failed: bool) -> None:
        from hri_bench import tracking

        if not (self.uri and self.run_id):
            return
        try:
            failed = report(self.uri, self.run_id) or failed
        finally:
            tracking.end_parent(self.uri, self.run_id, failed=failed)
            os.environ.pop(tracking.PARENT_ENV, None)
            self.run_id = None


def report(uri: str, parent_id: str) -> bool:
    """Print a line per failed or unfinished trial of the sweep, then the counts; True if any failed."""
    from hri_bench import tracking
    from hri_bench.resume import failure_line

    kids = tracking.children(uri, parent_id)
    members = tracking.sweep_members(tracking.get_run(uri, parent_id))
    ran = {k.run_id for k in kids}
    bad = [k for k in kids if k.status != "FINISHED"]
    for k in sorted(bad, key=lambda k: k.name):
        error = k.tags.get("error", "") if k.status == "FAILED" else f"did not finish (status {k.status})"
        print(failure_line(k.name, k.tags.get("overrides", ""), error), file=sys.stderr)
    skipped = sum(run_id not in ran for run_id in members.values())
    print(f"hri_bench: sweep: {len(kids) - len(bad)} trials finished, {skipped} skipped (already finished), "
          f"{len(bad)} failed", file=sys.stderr)
    return bool(bad)
