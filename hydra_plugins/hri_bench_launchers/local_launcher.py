"""`hydra/launcher=local` (conf/hydra/launcher/local.yaml): hydra-joblib-launcher reporting each trial's outcome."""

from __future__ import annotations

from collections.abc import Sequence

from hydra.core.utils import JobReturn
from hydra_plugins.hydra_joblib_launcher.joblib_launcher import JoblibLauncher

from hri_bench.launchers import settle
from hri_bench.outcomes import SWEEP
from hri_bench.signals import Stopped


class JoblibTrialLauncher(JoblibLauncher):
    """One worker per core (joblib), recording a failed or killed trial instead of raising it (`settle`)."""

    def launch(self, job_overrides: Sequence[Sequence[str]], initial_job_idx: int) -> Sequence[JobReturn]:
        try:
            returns = super().launch(job_overrides, initial_job_idx)
        except Stopped:
            SWEEP.settled = True  # joblib has killed its workers: a run they left RUNNING is dead
            raise
        return settle(returns)
