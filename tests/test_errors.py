"""Bad input, as a new user types it: one line `hri_bench: error: ...` naming the key or file, no traceback,
exit code 2, and no MLflow run; in a sweep, one line per failed trial beside the counts. Signals end runs KILLED."""

from __future__ import annotations

import multiprocessing
import os
import signal
import sqlite3
import subprocess
import threading
import time
from pathlib import Path

import pytest
from helpers import SWEEP_TRIAL as FAST
from helpers import cli, cli_background, cli_here, parents, trials, trials_so_far

# A cheap trial, so that a value the checks let through would at least fail fast.
CHEAP = ["learner=constant_velocity", "n_test_episodes=1", "scenario.episode_steps=2", "planner.starts=[warm]",
         "planner.outer_max_iter=5", "tracking.plot_episodes=0"]

# (overrides, what the one line says). Each case is a value a config accepts syntactically and cannot run.
BAD_INPUT = [
    # top-level keys
    (["seed=-1"], "seed must be an integer in [0, 4294967295], got -1"),
    (["seed=4294967296"], "seed must be an integer in [0, 4294967295], got 4294967296"),
    (["seed=1.5"], "seed must be an integer in [0, 4294967295], got 1.5"),
    (["seed=abc"], "seed must be an integer in [0, 4294967295], got 'abc'"),
    (["seed=null"], "seed must be an integer in [0, 4294967295], got None"),
    (["n_samples=-1"], "n_samples must be an integer >= 0, got -1"),
    (["n_samples=2.5"], "n_samples must be an integer >= 0, got 2.5"),
    (["n_samples=1e3"], "n_samples must be an integer >= 0, got 1000.0"),
    (["n_test_episodes=0"], "n_test_episodes must be an integer >= 1, got 0"),
    (["torch_threads=0"], "torch_threads must be an integer >= 1, got 0"),
    (["torch_threads=many"], "torch_threads must be an integer >= 1, got 'many'"),
    (["progress=sometimes"], "progress must be true or false, got 'sometimes'"),
    (["resume=maybe"], "resume must be true or false, got 'maybe'"),
    (["train_human=5"], "train_human must be a mapping (key: value), got 5"),
    (["+train_human=default"], "train_human must be a mapping (key: value), got 'default'"),
    (["cache_dir=/proc/forbidden"], "cache_dir '/proc/forbidden': cannot create or write /proc"),
    (["cache_dir=/etc/passwd"], "cache_dir '/etc/passwd': /etc/passwd is not a directory"),
    (["cache_dir=/etc/passwd/sub"], "cache_dir '/etc/passwd/sub': /etc/passwd is not a directory"),
    (["tracking.experiment=null"], "tracking.experiment must be a non-empty string, got None"),
    (["tracking.experiment=''"], "tracking.experiment must be a non-empty string, got ''"),
    (["tracking.plot_episodes=-1"], "tracking.plot_episodes must be an integer >= 0, got -1"),
    # the store
    (["tracking.uri=http://127.0.0.1:9"], "tracking.uri http://127.0.0.1:9: no MLflow tracking server answers"),
    (["tracking.uri=bogus://x"], "tracking.uri bogus://x: UnsupportedModelRegistryStoreURIException"),
    (["tracking.uri=sqlite:////proc/mlflow.db"], "tracking.uri sqlite:////proc/mlflow.db: cannot create or write /proc"),
    (["tracking.uri=sqlite:////etc/passwd"], "tracking.uri sqlite:////etc/passwd: file is not a database"),
    (["tracking.uri=sqlite:///{tmp}/readonly.db"], "tracking.uri sqlite:///{tmp}/readonly.db: attempt to write a readonly"),
    (["tracking.uri=sqlite:///{tmp}/folder.db"], "{tmp}/folder.db is a directory, not a database file"),
    # the human
    (["human.weights=null"], "human.weights must be a mapping (key: value), got None"),
    (["human.weights.car=nan"], "human.weights.car must be a finite number, got nan"),
    (["human.weights.car=abc"], "human.weights.car must be a finite number, got 'abc'"),
    (["+human.weights.speed=1.0"], "unknown feature 'speed'"),
    (["human.horizon=0"], "human.horizon must be an integer >= 1, got 0"),
    (["human.name=nope"], "unknown human 'nope'; registered: aggressive"),
    (["+human.features.sigma_lane=-1"], "human.features.sigma_lane must be a finite number > 0, got -1"),
    (["human=nope"], "Could not find 'human/nope' Available options in 'human': aggressive, blindspot_protective"),
    (["human.weights=[1,2]"], "Error merging override human.weights=[1,2]: Cannot merge DictConfig with ListConfig"),
    # the scenario
    (["scenario.dt=0"], "scenario.dt must be a finite number > 0, got 0"),
    (["scenario.friction=nan"], "scenario.friction must be a finite number >= 0, got nan"),
    (["scenario.robot_lane=7"], "scenario.robot_lane must be an integer in [0, 2], got 7"),
    (["scenario.episode_steps=0"], "scenario.episode_steps must be an integer >= 1, got 0"),
    (["scenario.road.centres=[]"], "scenario.road.centres must be a non-empty increasing list of finite numbers"),
    (["scenario.road.lane_width=0"], "scenario.road.lane_width must be a finite number > 0, got 0"),
    (["scenario.trucks=null"], "scenario.trucks must be a mapping (key: value), got None"),
    (["scenario.trucks.lanes=[5]"], "scenario.trucks.lanes must be a non-empty list of lane indices in 0..2, got [5]"),
    (["scenario.test.gap=[0.2,0.05]"], "scenario.test.gap must be a range [low, high] of finite numbers with low <= high"),
    (["scenario.test.seed=-1"], "scenario.test.seed must be an integer in [0, 4294967295], got -1"),
    (["scenario.features.sigma_car_along=0"], "scenario.features.sigma_car_along must be a finite number > 0, got 0"),
    (["scenario.features.sigma_lane=abc"], "scenario.features.sigma_lane must be a finite number, got 'abc'"),
    (["scenario.robot_weights.progress=inf"], "scenario.robot_weights.progress must be a finite number"),
    (["scenario.min_speed=abc"], "scenario.min_speed must be a finite number, got 'abc'"),
    (["scenario.name=null"], "scenario.name must be a non-empty string, got None"),
    (["scenario.train.human_lanes=[]"], "scenario.train.human_lanes must be a non-empty list of lane indices in 0..2"),
    (["scenario=merge_unbounded", "scenario.effort_weight=abc"], "scenario.effort_weight must be a finite number"),
    # the planner
    (["planner.horizon=0"], "planner.horizon must be an integer >= 1, got 0"),
    (["planner.starts=[warm,sideways]"], "unknown start plan 'sideways'"),
    (["planner.starts=[]"], "planner.starts must be a non-empty list of names, got []"),
    (["planner.starts=warm"], "planner.starts must be a non-empty list of names, got 'warm'"),
    (["planner.memory=0"], "planner.memory must be >= 1, got 0"),
    (["planner.inner_tol=-1"], "planner.inner_tol must be > 0, got -1"),
    (["planner.min_curvature=0"], "planner.min_curvature must be > 0"),
    (["planner.first_human_warm=zero"], "planner.first_human_warm must be one of constant_velocity, response, got 'zero'"),
    (["+planner.bogus=1"], "planner: unknown key(s) ['bogus']"),
    (["planner=null"], "Config group override must be a string or a list. Got NoneType"),
    # data collection
    (["data.episode_steps=0"], "data.episode_steps must be an integer >= 1, got 0"),
    (["data.isolation=null"], "data.isolation must be a mapping (key: value), got None"),
    (["data.isolation.n_samples=-1"], "data.isolation.n_samples must be an integer >= 0, got -1"),
    (["data.isolation.human_speed=[2,1]"], "data.isolation.human_speed must be a range [low, high]"),
    (["data.off_policy.robot_lanes=[7]"], "data.off_policy.robot_lanes must be a non-empty list of lane indices in 0..2"),
    # learners
    (["learner=nope"], "Could not find 'learner/nope' Available options in 'learner': constant_velocity, mb_i"),
    (["learner.name=nope"], "unknown learner 'nope'; registered: constant_velocity"),
    (["learner=tom", "learner.prior_mean=null"], "learner.prior_mean must be a mapping (key: value), got None"),
    (["learner=tom", "learner.prior_std=0"], "learner (tom) prior_mean / prior_std / reference: IRL prior: means must"),
    (["learner=tom", "learner.reference=nope"], "reference: IRL reference feature 'nope' is not among"),
    (["learner=tom", "learner.optimiser.max_iter=0"], "learner.optimiser: IRL max_iter and max_backtracks must be >= 1"),
    (["learner=tom", "learner.optimiser=null"], "learner.optimiser must be a mapping (key: value), got None"),
    (["learner=tom", "learner.derivative_chunk=0"], "learner.derivative_chunk must be an integer >= 1, got 0"),
    (["learner=tom", "learner.segment_stride=0"], "learner.segment_stride must be an integer >= 1, got 0"),
    (["learner=tom", "learner.hessian_reg=-1"], "learner.hessian_reg must be a finite number >= 0, got -1"),
    (["learner=mb_off", "learner.training=null"], "learner.training must be a mapping (key: value), got None"),
    (["learner=mb_off", "learner.network.hidden=[0]"], "learner.network.hidden must be a non-empty list of positive"),
    (["learner=mb_n", "learner.unmodified=null"], "learner.unmodified must be a mapping (key: value), got None"),
    (["learner=mb_n", "learner.unmodified.weights.car=abc"], "learner.unmodified.weights.car must be a finite number"),
    (["learner=mb_off", "learner.network.hidden=[]"], "learner.network.hidden must be a non-empty list of positive"),
    (["learner=mb_off", "learner.training.lr=-1"], "learner.training.lr must be a finite number > 0, got -1"),
    (["learner=mb_off", "learner.training.batch_size=0"], "learner.training.batch_size must be an integer >= 1, got 0"),
    (["learner=mb_off", "learner.training.init=bogus"], "learner.training.init must be 'pretrained' or 'previous'"),
    (["learner=mb_on", "learner.schedule.iterations=0"], "learner.schedule.iterations must be an integer >= 1, got 0"),
    (["learner=mb_on", "learner.schedule.fractions=[0.5]"], "learner.schedule.fractions must be null or 5 numbers"),
    (["learner=mb_i", "learner.schedule.mix=2"], "learner.schedule.mix must be a finite number in [0, 1], got 2"),
    (["learner=ppo", "learner.policy=Foo"], "learner.policy: unknown policy 'Foo'; known: CnnPolicy, MlpPolicy"),
    (["learner=ppo", "learner.n_envs=0"], "learner.n_envs must be an integer >= 1, got 0"),
    (["learner=ppo", "learner.rollout_steps=3"], "learner.rollout_steps (3) must be >= 2 and a multiple of learner.n_envs"),
    (["learner=ppo", "+learner.ppo.bogus=1"], "learner.ppo: unknown key(s) ['bogus']: not arguments of stable-baselines3"),
    (["learner=ppo", "learner.ppo.learning_rate=1"], "Could not override 'learner.ppo.learning_rate'. To append to your"),
    (["learner=ppo", "learner.checkpoints=abc"], "learner.checkpoints must be a list of integers >= 0 (budgets), got 'abc'"),
    (["learner=ppo", "learner.env.catastrophe_penalty=abc"], "learner.env.catastrophe_penalty must be a number"),
    # Hydra's own errors
    (["nonsense=1"], "Could not override 'nonsense'. To append to your config use +nonsense=1"),
    (["+sweep=nope"],
     "Could not find 'sweep/nope' Available options in 'sweep': ablation_horizon, ablation_horizon_episodes, "
     "ablation_offpolicy"),
    (["scale=nope"], "Could not override 'scale'. No match in the defaults list."),
]


def _prepare(tmp: Path) -> None:
    """Stores that exist but cannot be used: a read-only database file, a directory named like one."""
    db = tmp / "readonly.db"
    with sqlite3.connect(db) as c:
        c.execute("CREATE TABLE t (x)")
    if subprocess.run(["chattr", "+i", str(db)], capture_output=True).returncode != 0:
        db.unlink()  # no immutable files here (not root, or not ext2/3/4): the read-only case is skipped
    (tmp / "folder.db").mkdir()


def _cleanup(tmp: Path) -> None:
    if (tmp / "readonly.db").exists():
        subprocess.run(["chattr", "-i", str(tmp / "readonly.db")], capture_output=True)


@pytest.mark.e2e
@pytest.mark.parametrize("overrides, message", BAD_INPUT, ids=[" ".join(o) for o, _ in BAD_INPUT])
def test_bad_input_is_one_line_naming_the_key_and_no_run(tmp_path, monkeypatch, capfd, overrides, message):
    _prepare(tmp_path)
    try:
        if "readonly.db" in " ".join(overrides) and not (tmp_path / "readonly.db").exists():
            pytest.skip("needs chattr +i (root on ext2/3/4) to make a read-only database")
        args = [o.format(tmp=tmp_path) for o in CHEAP + overrides]
        if not any(a.startswith("tracking.uri=") for a in args):
            args.append(f"tracking.uri=sqlite:///{tmp_path}/mlflow.db")
        start = time.monotonic()
        res = cli_here(*args, cwd=tmp_path, monkeypatch=monkeypatch, capfd=capfd)
        code, err = res.returncode, res.stderr
    finally:
        _cleanup(tmp_path)
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert code == 2, err
    assert len(lines) == 1 and lines[0].startswith("hri_bench: error: "), err
    assert message.format(tmp=tmp_path) in lines[0]
    assert not (tmp_path / "mlflow.db").exists()  # no store, no run
    assert time.monotonic() - start < 20  # an unreachable server fails in seconds, not after minutes of retries


@pytest.mark.e2e
def test_a_trial_that_fails_at_run_time_is_one_line_and_a_failed_run(tmp_path, monkeypatch, capfd):
    # A weight that passes the checks (finite) but overflows the human's reward: its best response diverges.
    res = cli_here(*CHEAP, "human.weights.progress=1e+300", cwd=tmp_path, monkeypatch=monkeypatch, capfd=capfd)
    err = [ln for ln in res.stderr.splitlines() if ln.strip()]
    assert res.returncode == 1 and len(err) == 1
    assert err[0].startswith("hri_bench: error: constant_velocity | default | n=0 | seed=0: PlannerDivergedError")
    with sqlite3.connect(tmp_path / "mlflow.db") as c:
        [(status, error)] = c.execute("SELECT r.status, t.value FROM runs r JOIN tags t ON t.run_uuid = r.run_uuid "
                                      "AND t.key = 'error'").fetchall()
    assert status == "FAILED" and error.startswith("PlannerDivergedError")


# --- sweeps: a bad value fails its own trial, reported in one line beside the counts --------------------------

SWEEP_CASES = [  # in joblib's worker processes (the error crosses back to the launcher), and in the launcher's own
    (["seed=0,-1", "hydra.launcher.n_jobs=2"], 1, ["trial failed: constant_velocity | default | n=0 | seed=-1 [",
                                                   "]: ConfigError: seed must be an integer in [0, 4294967295]"]),
    (["seed=0,1", "cache_dir=/proc/forbidden", "hydra.launcher.n_jobs=1"], 0,
     ["trial failed: constant_velocity | default | n=0 | seed=0 [",
      "cache_dir '/proc/forbidden': cannot create or write /proc"]),
]


@pytest.mark.e2e
@pytest.mark.parametrize("overrides, finished, words", SWEEP_CASES, ids=[" ".join(o[:-1]) for o, _, _ in SWEEP_CASES])
def test_a_sweep_reports_each_bad_trial_in_one_line_without_a_traceback(tmp_path, monkeypatch, capfd, overrides,
                                                                       finished, words):
    args = ["-m", *FAST, *overrides]
    if "hydra.launcher.n_jobs=2" in overrides:
        res = cli(*args, cwd=tmp_path)
    else:  # no new interpreter needed: the trials run in this one
        res = cli_here(*args, cwd=tmp_path, monkeypatch=monkeypatch, capfd=capfd)
    assert res.returncode == 1
    assert "Traceback" not in res.stderr + res.stdout
    ours = [ln for ln in res.stderr.splitlines() if ln.startswith("hri_bench:")]
    failed = [ln for ln in ours if ln.startswith("hri_bench: trial failed:")]
    assert len(failed) == 2 - finished and all(w in failed[0] for w in words)
    assert ours[-1] == f"hri_bench: sweep: {finished} trials finished, 0 skipped (already finished), " \
                       f"{2 - finished} failed, 0 killed"
    assert len(ours) == len(failed) + 1
    statuses = sorted(s for _, s, _, _ in trials(tmp_path / "mlflow.db"))
    assert statuses == sorted(["FINISHED"] * finished + ["FAILED"] * (2 - finished))
    assert parents(tmp_path / "mlflow.db")[-1][1] == "FAILED"


@pytest.mark.e2e
def test_a_sweep_on_an_unreachable_store_stops_at_once_in_one_line(tmp_path, monkeypatch, capfd):
    start = time.monotonic()
    res = cli_here("-m", *FAST, "seed=0,1", "tracking.uri=http://127.0.0.1:9", cwd=tmp_path, monkeypatch=monkeypatch,
                   capfd=capfd)
    assert res.returncode != 0 and time.monotonic() - start < 30
    assert res.stderr.strip() == "hri_bench: error: tracking.uri http://127.0.0.1:9: no MLflow tracking server " \
                                 "answers ([Errno 111] Connection refused)"


def _open_store(uri: str, barrier, answers) -> None:
    """One command's start on the store (a spawned process): check it, then make the experiment."""
    from hri_bench import tracking
    barrier.wait()
    try:
        tracking.check_store(uri)
        answers.put(tracking.ensure_experiment(uri, "hri_bench"))
    except Exception as e:  # noqa: BLE001 - the test reports what went wrong
        answers.put(f"{type(e).__name__}: {e}")


def test_two_commands_started_at_once_on_a_new_store_both_run(tmp_path):
    # Without a lock, both run MLflow's schema migrations on the new database and one fails
    # ("table _alembic_tmp_metrics already exists"); with it, the second finds the tables and the experiment made.
    ctx = multiprocessing.get_context("spawn")
    for attempt in range(2):
        uri = f"sqlite:///{tmp_path / f'mlflow{attempt}.db'}"
        barrier, answers = ctx.Barrier(2), ctx.Queue()
        procs = [ctx.Process(target=_open_store, args=(uri, barrier, answers)) for _ in range(2)]
        for proc in procs:
            proc.start()
        got = [answers.get(timeout=120) for _ in procs]
        for proc in procs:
            proc.join()
        assert got[0] == got[1] and got[0].isdigit(), got  # one experiment, the same id for both


# --- signals: SIGTERM (a scheduler) and SIGINT end the trial's run KILLED, with the reason ----------------------

def test_a_signal_whose_exception_a_library_clean_up_replaces_still_ends_the_run_killed(tmp_path):
    """SIGTERM inside library code whose `finally` then fails (OmegaConf's flag context did, in a test run):
    the trial is still stopped by the signal, its run KILLED with the reason, not FAILED with the new error."""
    from hri_bench import tracking
    from hri_bench.signals import Stopped, stop_on_signals

    uri = f"sqlite:///{tmp_path / 'mlflow.db'}"
    with pytest.raises(Stopped, match="SIGTERM"):
        with stop_on_signals(), tracking.trial_run(uri, "signals", "trial", {"trial_hash": "h"}):
            try:
                os.kill(os.getpid(), signal.SIGTERM)
                time.sleep(5)  # the handler raises here
            finally:
                raise AttributeError("'NoneType' object has no attribute '_invalidate_flags_cache'")
    [(run, status, _, _)] = trials(tmp_path / "mlflow.db")
    assert status == "KILLED" and _stop_reasons(tmp_path / "mlflow.db") == {run: "SIGTERM"}


@pytest.mark.parametrize("stop", [SystemExit, KeyboardInterrupt])
def test_a_trial_asked_to_exit_ends_its_run_killed_not_failed(tmp_path, stop):
    """SystemExit / KeyboardInterrupt inside a trial (submitit requeueing a pre-empted job exits the process)."""
    from hri_bench import tracking

    uri = f"sqlite:///{tmp_path / 'mlflow.db'}"
    with pytest.raises(stop):
        with tracking.trial_run(uri, "exits", "trial", {"trial_hash": "h"}):
            raise stop()
    [(run, status, _, _)] = trials(tmp_path / "mlflow.db")
    assert status == "KILLED" and _stop_reasons(tmp_path / "mlflow.db") == {run: stop.__name__}


def test_a_signal_while_the_trials_run_is_being_created_still_ends_that_run_killed(tmp_path, monkeypatch):
    """SIGTERM just after MLflow created the run, before its id is back in the trial (a Slurm sweep cancelled
    as its tasks start): the trial still closes that run KILLED, instead of leaving it RUNNING for good."""
    from mlflow.tracking import MlflowClient

    from hri_bench import tracking
    from hri_bench.signals import Stopped, stop_on_signals

    create = MlflowClient.create_run

    def create_then_signal(self, *args, **kwargs):
        run = create(self, *args, **kwargs)
        os.kill(os.getpid(), signal.SIGTERM)  # the run is on the server; the trial does not have it yet
        return run

    monkeypatch.setattr(MlflowClient, "create_run", create_then_signal)
    uri = f"sqlite:///{tmp_path / 'mlflow.db'}"
    done = threading.Event()

    def another_thread() -> None:  # a trial has threads (torch, MLflow): the OS signals any not blocking it
        while not done.is_set():
            time.sleep(0.01)

    threading.Thread(target=another_thread).start()
    try:
        with pytest.raises(Stopped, match="SIGTERM"):
            with stop_on_signals(), tracking.trial_run(uri, "signals", "trial", {"trial_hash": "h"}):
                time.sleep(5)  # not reached: the held signal is raised as the trial starts
    finally:
        done.set()
    [(run, status, _, _)] = trials(tmp_path / "mlflow.db")
    assert status == "KILLED" and _stop_reasons(tmp_path / "mlflow.db") == {run: "SIGTERM"}


def test_a_signal_in_the_middle_of_a_store_write_waits_for_the_write_then_ends_the_run_killed(tmp_path, monkeypatch):
    """SIGINT inside MLflow's write of a batch of params (under load, a test caught one there: the interrupted
    session left the sqlite store locked, and the run could not be marked KILLED): the write completes, then
    the signal stops the trial, and its run ends KILLED with every param of the batch."""
    from mlflow.tracking import MlflowClient

    from hri_bench import tracking
    from hri_bench.signals import Stopped, stop_on_signals

    log_batch, written = MlflowClient.log_batch, []

    def signal_mid_write(self, run_id, metrics=(), params=(), tags=(), **kwargs):
        if params:
            os.kill(os.getpid(), signal.SIGINT)  # arrives while the batch is being written
            time.sleep(0.05)
        log_batch(self, run_id, metrics=metrics, params=params, tags=tags, **kwargs)
        written.append(len(params))

    monkeypatch.setattr(MlflowClient, "log_batch", signal_mid_write)
    uri = f"sqlite:///{tmp_path / 'mlflow.db'}"
    with pytest.raises(Stopped, match="SIGINT"):
        with stop_on_signals(), tracking.trial_run(uri, "signals", "trial", {"trial_hash": "h"}) as log:
            log.params({f"p{i}": str(i) for i in range(150)})  # two batches (100 + 50), both written
            time.sleep(5)  # not reached
    assert written[:2] == [100, 50]
    [(run, status, _, _)] = trials(tmp_path / "mlflow.db")
    assert status == "KILLED" and _stop_reasons(tmp_path / "mlflow.db") == {run: "SIGINT"}
    assert len(MlflowClient(uri).get_run(run).data.params) == 150


def _started(proc: subprocess.Popen, db: Path, cwd: Path, n: int = 1) -> None:
    """Wait until n trial runs are RUNNING."""
    deadline = time.monotonic() + 300
    while sum(s == "RUNNING" for _, s, _, _ in trials_so_far(db)) < n:
        assert proc.poll() is None and time.monotonic() < deadline, (cwd / "background.log").read_text()[-3000:]
        time.sleep(0.2)


def _stop_reasons(db: Path) -> dict[str, str]:
    with sqlite3.connect(db) as c:
        return dict(c.execute("SELECT run_uuid, value FROM tags WHERE key = 'hri_bench.stop_reason'").fetchall())


SLOW = ["learner=oracle", "n_test_episodes=4", "planner.starts=[warm]", "tracking.plot_episodes=0", "cache_dir=null"]


@pytest.mark.e2e
@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT], ids=["SIGTERM", "SIGINT"])
def test_a_signal_ends_a_single_trials_run_killed_with_the_reason(tmp_path, sig):
    proc = cli_background(*SLOW, cwd=tmp_path)
    db = tmp_path / "mlflow.db"
    _started(proc, db, tmp_path)
    os.kill(proc.pid, sig)
    assert proc.wait(timeout=120) == 128 + sig
    [(run, status, _, _)] = trials(db)
    assert status == "KILLED" and _stop_reasons(db) == {run: sig.name}
    log = (tmp_path / "background.log").read_text()
    assert log.strip().splitlines()[-1] == f"hri_bench: error: oracle | default | n=0 | seed=0: stopped by " \
                                           f"{sig.name}; its run is marked KILLED"
    assert "Traceback" not in log


@pytest.mark.e2e
def test_sigterm_ends_a_sweep_whose_trials_run_in_the_launching_process(tmp_path):
    """hydra.launcher.n_jobs=1: joblib runs the trials one after the other in the launcher itself. The signal
    stops the sweep, not only the trial under way (the next one used to start)."""
    proc = cli_background("-m", *SLOW, "seed=0,1,2", "hydra.launcher.n_jobs=1", cwd=tmp_path)
    db = tmp_path / "mlflow.db"
    _started(proc, db, tmp_path)
    os.kill(proc.pid, signal.SIGTERM)
    assert proc.wait(timeout=120) == 143
    assert [s for _, s, _, _ in trials(db)] == ["KILLED"]  # the trial under way; the others never started
    [(parent, status)] = parents(db)
    assert status == "KILLED" and _stop_reasons(db)[parent] == "SIGTERM"
    log = (tmp_path / "background.log").read_text()
    assert "hri_bench: error: sweep stopped by SIGTERM" in log and "Traceback" not in log
    assert "0 failed, 1 killed" in log


@pytest.mark.e2e
@pytest.mark.parametrize("target", ["group", "launcher"])
def test_sigterm_ends_a_sweep_and_its_running_trials_killed(tmp_path, target):
    """A scheduler signals the whole process group; `kill <pid>` only the launching process."""
    proc = cli_background("-m", *SLOW, "seed=0,1,2", "hydra.launcher.n_jobs=2", cwd=tmp_path)
    db = tmp_path / "mlflow.db"
    _started(proc, db, tmp_path, n=2)
    (os.killpg if target == "group" else os.kill)(proc.pid, signal.SIGTERM)
    assert proc.wait(timeout=120) == 143
    statuses = [s for _, s, _, _ in trials(db)]
    assert statuses == ["KILLED"] * len(statuses) and len(statuses) >= 2
    [(parent, status)] = parents(db)
    assert status == "KILLED" and _stop_reasons(db)[parent] == "SIGTERM"
    log = (tmp_path / "background.log").read_text()
    assert "hri_bench: error: sweep stopped by SIGTERM" in log and "Traceback" not in log
    assert f"0 failed, {len(statuses)} killed" in log
