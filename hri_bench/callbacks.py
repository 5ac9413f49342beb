"""Hydra callback: before a sweep's workers start, create the MLflow store and the sweep's parent run.

On a fresh sqlite database, parallel workers race on schema creation (`table metrics already exists`),
so the launching process creates it first. Workers inherit the parent run id through the environment.
"""

from __future__ import annotations

import atexit
import os
from typing import Any

from hydra.experimental.callback import Callback
from omegaconf import DictConfig, OmegaConf


class MlflowSweepCallback(Callback):
    def __init__(self) -> None:
        self.uri: str | None = None
        self.run_id: str | None = None

    def on_multirun_start(self, config: DictConfig, **kwargs: Any) -> None:
        from hri_bench import tracking  # mlflow: imported only when a sweep really starts

        # Hydra turns a callback's exception into a warning; without the store the workers would race,
        # so a failure here stops the sweep (SystemExit is not swallowed).
        try:
            self.uri = tracking.tracking_uri(config.tracking.uri)
            overrides = list(config.hydra.overrides.task)
            name = "sweep " + (" ".join(overrides) if overrides else "(defaults)")
            swept = config.hydra.sweeper.get("params")
            params = {"sweep.overrides": " ".join(overrides),
                      "sweep.params": str(OmegaConf.to_container(swept) if OmegaConf.is_config(swept) else swept)}
            self.run_id = tracking.start_parent(self.uri, config.tracking.experiment, name[:250], params)
        except Exception as e:  # noqa: BLE001 - reported and fatal
            raise SystemExit(f"hri_bench: error: cannot set up the MLflow store for the sweep: {e}") from e
        os.environ[tracking.PARENT_ENV] = self.run_id
        # Hydra calls on_multirun_end only when every job succeeded; otherwise the parent ends FAILED here.
        atexit.register(self._end, failed=True)

    def on_multirun_end(self, config: DictConfig, **kwargs: Any) -> None:
        self._end(failed=False)

    def _end(self, failed: bool) -> None:
        from hri_bench import tracking

        if self.uri and self.run_id:
            tracking.end_parent(self.uri, self.run_id, failed=failed)
            os.environ.pop(tracking.PARENT_ENV, None)
            self.run_id = None
