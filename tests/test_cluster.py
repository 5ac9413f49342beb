"""Sweeps on a real Slurm cluster through `hydra/launcher=slurm`, logged to an MLflow tracking server.

Run by `make test-cluster` (scripts/slurm_cluster.sh stands up a single-node cluster first); marked `cluster`,
so the default `make test` leaves them out. Each test checks what the MLflow store holds afterwards.
"""

from __future__ import annotations

import os
import re
import signal
import socket
import subprocess
import sys
import time
import urllib.request
from collections.abc import Iterator
from pathlib import Path

import pytest

pytestmark = pytest.mark.cluster

# Cheap trials (a second of work each): what is tested is the launcher, Slurm and the store.
CHEAP = ["learner=constant_velocity", "n_test_episodes=1", "scenario.episode_steps=2", "tracking.plot_episodes=0",
         "cache_dir=null"]
# Trials of ~10 s, long enough to cancel one while it runs.
SLOW = ["learner=oracle", "n_test_episodes=3", "planner.starts=[warm]", "tracking.plot_episodes=0", "cache_dir=null"]
SLURM = ["hydra/launcher=slurm", "hydra.launcher.mem_gb=1", "hydra.launcher.timeout_min=20"]


@pytest.fixture(scope="module", autouse=True)
def cluster() -> None:
    res = subprocess.run(["sinfo", "-h", "-o", "%t"], capture_output=True, text=True)
    if res.returncode != 0 or not {"idle", "mix", "alloc", "comp"} & set(res.stdout.split()):
        pytest.fail(f"no Slurm cluster answers (sinfo: {res.stdout.strip() or res.stderr.strip()}): run "
                    "scripts/slurm_cluster.sh up, or make test-cluster")


@pytest.fixture(scope="module")
def server(tmp_path_factory) -> Iterator[str]:
    """An MLflow tracking server (as README's cluster section sets one up), stopped after the module."""
    where = tmp_path_factory.mktemp("mlflow_server")
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    mlflow = Path(sys.executable).with_name("mlflow")
    proc = subprocess.Popen([str(mlflow), "server", "--backend-store-uri", f"sqlite:///{where}/store.db",
                             "--artifacts-destination", str(where / "artifacts"), "--host", "127.0.0.1",
                             "--port", str(port), "--workers", "1"], stdout=open(where / "server.log", "w"),
                            stderr=subprocess.STDOUT, start_new_session=True)
    uri = f"http://127.0.0.1:{port}"
    deadline = time.monotonic() + 180
    while True:
        try:
            with urllib.request.urlopen(uri + "/health", timeout=2):
                break
        except OSError:
            assert proc.poll() is None and time.monotonic() < deadline, (where / "server.log").read_text()[-3000:]
            time.sleep(0.5)
    yield uri
    os.killpg(proc.pid, signal.SIGTERM)  # the server and its workers: the session this fixture started
    proc.wait(timeout=60)


def command(*args: str) -> list[str]:
    return [sys.executable, "-m", "hri_bench", "-m", *SLURM, *args]


def run(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run(command(*args), cwd=cwd, capture_output=True, text=True, timeout=900)


def lines(res: subprocess.CompletedProcess, prefix: str = "hri_bench:") -> list[str]:
    return [ln for ln in res.stderr.splitlines() if ln.startswith(prefix)]


def array_job(text: str) -> str:
    [job] = re.findall(r"Submitted Slurm array job (\d+)", text)
    return job


def sacct(job: str) -> dict[str, tuple[str, str]]:
    """task id -> (job name, final state) of an array job, from Slurm's accounting.

    A task's result file is written before its process exits, so accounting may still say RUNNING (or
    COMPLETING) for a moment after the launcher has every result: wait for the final states.
    """
    deadline = time.monotonic() + 120
    while True:
        out = subprocess.run(["sacct", "-n", "-X", "-P", "-j", job, "-o", "JobID,JobName,State"], capture_output=True,
                             text=True, check=True).stdout
        tasks = {i: (name, state.split()[0]) for i, name, state in (ln.split("|") for ln in out.splitlines() if ln)}
        if not {"PENDING", "RUNNING", "COMPLETING"} & {state for _, state in tasks.values()}:
            return tasks
        assert time.monotonic() < deadline, f"job {job} not finished in Slurm's accounting: {tasks}"
        time.sleep(1)


def store(uri: str, experiment: str) -> tuple[list, list]:
    """(parent runs, trial runs) of an experiment, oldest first."""
    from mlflow.tracking import MlflowClient

    client = MlflowClient(uri)
    exp = client.get_experiment_by_name(experiment)
    runs = client.search_runs([exp.experiment_id], order_by=["attributes.start_time ASC"]) if exp else []
    parents = [r for r in runs if r.data.tags.get("hri_bench.kind") == "sweep"]
    return parents, [r for r in runs if "trial_hash" in r.data.tags]


def by_seed(trials: list) -> dict[str, str]:
    return {r.data.tags["seed"]: r.info.status for r in trials}


def test_a_sweep_is_one_array_job_named_hri_bench_and_its_trials_nest_under_export_none(server, tmp_path):
    res = run(*CHEAP, "seed=0,1", "hydra.launcher.cpus_per_task=2", "+hydra.launcher.additional_parameters={export: NONE}",
              f"tracking.uri={server}", "tracking.experiment=sweep", cwd=tmp_path)
    assert res.returncode == 0, res.stderr[-3000:]
    assert lines(res) == ["hri_bench: sweep: 2 trials finished, 0 skipped (already finished), 0 failed, 0 killed"]
    assert "sacct error" not in res.stderr and "Traceback" not in res.stderr
    job = array_job(res.stdout + res.stderr)
    assert sacct(job) == {f"{job}_0": ("hri_bench", "COMPLETED"), f"{job}_1": ("hri_bench", "COMPLETED")}
    [submission] = {p.read_text() for p in tmp_path.glob("multirun/*/*/.submitit/*/*_submission.sh")}
    assert "#SBATCH --export=NONE" in submission and "#SBATCH --job-name=hri_bench" in submission
    [parent], trials = store(server, "sweep")
    assert parent.info.status == "FINISHED" and by_seed(trials) == {"0": "FINISHED", "1": "FINISHED"}
    assert {r.data.tags["mlflow.parentRunId"] for r in trials} == {parent.info.run_id}  # found in the job's config
    assert {r.data.params["torch_threads"] for r in trials} == {"2"}  # SLURM_CPUS_PER_TASK


def test_a_failing_trial_is_reported_in_one_line_and_the_others_finish(server, tmp_path):
    res = run(*CHEAP, "seed=0,-1", f"tracking.uri={server}", "tracking.experiment=failing", cwd=tmp_path)
    assert res.returncode == 1 and "Traceback" not in res.stderr
    [failed, counts] = lines(res)
    assert failed.startswith("hri_bench: trial failed: constant_velocity | default | n=0 | seed=-1 [")
    assert failed.endswith("ConfigError: seed must be an integer in [0, 4294967295], got -1")
    assert counts == "hri_bench: sweep: 1 trials finished, 0 skipped (already finished), 1 failed, 0 killed"
    [parent], trials = store(server, "failing")
    assert parent.info.status == "FAILED" and by_seed(trials) == {"0": "FINISHED", "-1": "FAILED"}


def test_a_cancelled_task_costs_only_its_own_trial_and_a_resume_runs_it_again(server, tmp_path):
    args = [*SLOW, "seed=0,1,2", f"tracking.uri={server}", "tracking.experiment=cancel"]
    with open(tmp_path / "launcher.log", "w") as log:
        proc = subprocess.Popen(command(*args), cwd=tmp_path, stdout=log, stderr=subprocess.STDOUT, text=True)
    deadline = time.monotonic() + 600
    while by_seed(store(server, "cancel")[1]).get("1") != "RUNNING":  # task 1's trial is under way
        assert proc.poll() is None and time.monotonic() < deadline, (tmp_path / "launcher.log").read_text()[-3000:]
        time.sleep(0.5)
    job = array_job((tmp_path / "launcher.log").read_text())
    subprocess.run(["scancel", f"{job}_1"], check=True)
    assert proc.wait(timeout=900) == 1
    out = (tmp_path / "launcher.log").read_text()
    ours = [ln for ln in out.splitlines() if ln.startswith("hri_bench:")]
    assert ours[-1] == "hri_bench: sweep: 2 trials finished, 0 skipped (already finished), 0 failed, 1 killed"
    assert ours[0].startswith("hri_bench: trial killed: oracle | default | n=0 | seed=1 [") and len(ours) == 2
    assert "Traceback" not in out and "sacct error" not in out
    states = sacct(job)
    assert states[f"{job}_1"] == ("hri_bench", "CANCELLED")
    assert states[f"{job}_0"] == states[f"{job}_2"] == ("hri_bench", "COMPLETED")  # the others ran to the end
    [parent], trials = store(server, "cancel")
    assert parent.info.status == "FAILED" and by_seed(trials) == {"0": "FINISHED", "1": "KILLED", "2": "FINISHED"}
    [killed] = [r for r in trials if r.info.status == "KILLED"]
    assert killed.data.tags["hri_bench.stop_reason"] == "SIGTERM"

    again = run(*args, cwd=tmp_path)  # the resume: only the killed trial runs
    assert again.returncode == 0, again.stderr[-3000:]
    assert lines(again) == ["hri_bench: sweep: 1 trials finished, 2 skipped (already finished), 0 failed, 0 killed"]
    parents, trials = store(server, "cancel")
    assert [p.info.status for p in parents] == ["FAILED", "FINISHED"]
    rerun = [r for r in trials if r.data.tags["mlflow.parentRunId"] == parents[1].info.run_id]
    assert by_seed(rerun) == {"1": "FINISHED"}
    members = {k: v for k, v in parents[1].data.tags.items() if k.startswith("trial.")}
    assert len(members) == 3 and {trials[i].info.run_id for i in range(len(trials))} >= set(members.values())


def test_sigterm_to_the_launching_process_cancels_the_sweeps_jobs_and_their_runs_end_killed(server, tmp_path):
    args = [*SLOW, "seed=0,1,2", f"tracking.uri={server}", "tracking.experiment=stopped"]
    with open(tmp_path / "launcher.log", "w") as log:
        proc = subprocess.Popen(command(*args), cwd=tmp_path, stdout=log, stderr=subprocess.STDOUT, text=True)
    deadline = time.monotonic() + 600
    while list(by_seed(store(server, "stopped")[1]).values()).count("RUNNING") < 2:
        assert proc.poll() is None and time.monotonic() < deadline, (tmp_path / "launcher.log").read_text()[-3000:]
        time.sleep(0.5)
    proc.send_signal(signal.SIGTERM)
    assert proc.wait(timeout=300) == 143
    out = (tmp_path / "launcher.log").read_text()
    assert "hri_bench: error: sweep stopped by SIGTERM" in out and "Traceback" not in out
    job = array_job(out)
    assert {state for _, state in sacct(job).values()} == {"CANCELLED"}  # none left running
    [parent], trials = store(server, "stopped")
    assert parent.info.status == "KILLED" and parent.data.tags["hri_bench.stop_reason"] == "SIGTERM"
    assert set(by_seed(trials).values()) == {"KILLED"} and len(trials) == 2  # the third never started
    assert {r.data.tags["hri_bench.stop_reason"] for r in trials} == {"SIGTERM"}  # each closed its own run
