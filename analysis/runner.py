"""Running a figure's sweep when the store lacks it: `python -m hri_bench -m +sweep=<name> scale=<scale> ...`."""

from __future__ import annotations

import subprocess
import sys
from collections.abc import Sequence

from analysis.runs import SweepRuns

_IDENTITY = ("+sweep=", "scale=", "tracking.")  # overrides that name the sweep and the store, not its trials


def command(name: str, scale: str, uri: str, experiment: str, overrides: Sequence[str] = ()) -> list[str]:
    """The command line of one sweep (its trials log into `uri`, experiment `experiment`)."""
    return [sys.executable, "-m", "hri_bench", "-m", f"+sweep={name}", f"scale={scale}", f"tracking.uri={uri}",
            f"tracking.experiment={experiment}", *overrides]


def needs_run(runs: SweepRuns, overrides: Sequence[str]) -> bool:
    """A sweep runs again unless its latest parent run finished every trial with these same overrides."""
    def extra(items: Sequence[str]) -> list[str]:
        return sorted(o for o in items if not o.startswith(_IDENTITY))

    return not runs.complete or extra(runs.overrides) != extra(overrides)


def run(name: str, scale: str, uri: str, experiment: str, overrides: Sequence[str] = ()) -> int:
    """Run the sweep in a subprocess, its output (joblib's Done k of N lines) on this console; its exit code.

    Trials finished earlier are skipped by the sweep itself (resume), so this only runs what is missing.
    """
    cmd = command(name, scale, uri, experiment, overrides)
    print("analysis: running " + " ".join(cmd[1:]), file=sys.stderr, flush=True)
    return subprocess.run(cmd).returncode
