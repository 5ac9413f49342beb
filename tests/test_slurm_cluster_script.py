"""scripts/slurm_cluster.sh's idea of which daemons it started still run (no cluster needed: `status` on a state
directory written here). `up` trusts a state directory only if every daemon it lists passes this check, and
clears it otherwise; a pid recorded in another boot, or now running another program, is not ours."""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

SCRIPT = Path(__file__).resolve().parents[1] / "scripts" / "slurm_cluster.sh"
BOOT = Path("/proc/sys/kernel/random/boot_id")


def status(state: Path, started: str, boot_id: str) -> list[str]:
    state.mkdir(exist_ok=True)
    (state / "started").write_text(started)
    (state / "boot_id").write_text(boot_id)
    res = subprocess.run(["bash", str(SCRIPT), "status"], env={**os.environ, "HRI_SLURM_STATE": str(state)},
                         capture_output=True, text=True, timeout=60)
    return [ln for ln in res.stdout.splitlines() if ln.startswith("slurm_cluster:")]


def test_a_recorded_daemon_runs_only_if_its_pid_runs_that_program_in_this_boot(tmp_path):
    me = os.getpid()
    name = Path(f"/proc/{me}/comm").read_text().strip()  # this test's own process stands in for a daemon
    lines = status(tmp_path, f"{name} {me}\nslurmctld {me}\nslurmd 999999999\n", BOOT.read_text())
    assert lines == [f"slurm_cluster: {name} {me} running", f"slurm_cluster: slurmctld {me} gone",
                     "slurm_cluster: slurmd 999999999 gone"]


def test_pids_recorded_in_another_boot_are_not_ours(tmp_path):
    me = os.getpid()
    name = Path(f"/proc/{me}/comm").read_text().strip()
    assert status(tmp_path, f"{name} {me}\n", "00000000-0000-0000-0000-000000000000\n") == \
        [f"slurm_cluster: {name} {me} gone"]
