"""Helpers the test files share: the composed config, the command line in a subprocess, and what a store holds."""

from __future__ import annotations

import copy
import functools
import logging
import os
import shutil
import sqlite3
import subprocess
import sys
import tempfile
from pathlib import Path

from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf

ROOT = Path(__file__).resolve().parents[1]

MODIFIED_HUMANS = ("obstructed_view", "lane_prediction", "myopic", "nonisotropic", "bounded_controls",
                   "blindspot_protective", "panicking", "aggressive")  # the paper's eight modifications

# Building blocks of the tests' tiny trials: each test file composes what it does not test from these.
CHEAP_PLANNER = ["planner.starts=[warm]", "planner.outer_max_iter=5"]  # one start, at most 5 L-BFGS iterations
NO_PLOTS = ["tracking.plot_episodes=0"]


def short_test(episodes: int = 1, steps: int = 2) -> list[str]:
    """`episodes` test episodes of `steps` steps each."""
    return [f"n_test_episodes={episodes}", f"scenario.episode_steps={steps}"]


def small_data(isolation: int = 20, episode_steps: int = 10) -> list[str]:
    """`isolation` pre-training steps, data collected in episodes of `episode_steps`."""
    return [f"data.isolation.n_samples={isolation}", f"data.episode_steps={episode_steps}"]


# A sweep's trial of a few tenths of a second (one short episode, a capped planner): what is tested is the sweep.
SWEEP_TRIAL = ["learner=constant_velocity", "n_samples=0", *short_test(1, 5), *CHEAP_PLANNER, *NO_PLOTS, "cache_dir=null"]


def load_conf(group: str, name: str) -> dict:
    """A config file of conf/<group>/<name>.yaml as a plain dict (no Hydra)."""
    return OmegaConf.to_container(OmegaConf.load(ROOT / "conf" / group / f"{name}.yaml"), resolve=True)


def composed(*overrides: str, hydra: bool = False):
    """conf/config.yaml with Hydra `overrides`, resolved to a plain dict (with `hydra`: the DictConfig, Hydra's
    own config included). Each distinct plain config is composed once per test process; callers get a copy."""
    if not hydra:
        return copy.deepcopy(_composed(overrides, tuple(os.environ.get(v) for v in CONF_ENV)))
    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        return compose("config", overrides=list(overrides), return_hydra_config=True)


CONF_ENV = ("HRI_BENCH_COMPILE", "HRI_BENCH_RESULTS", "HRI_BENCH_SWEEPS", "SLURM_CPUS_PER_TASK")  # what conf/ reads


@functools.cache
def _composed(overrides: tuple[str, ...], env: tuple[str | None, ...]) -> dict:
    """The plain config of `overrides` under the values `env` of CONF_ENV (part of the key)."""
    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        return OmegaConf.to_container(compose("config", overrides=list(overrides)), resolve=True)


@functools.cache
def empty_store() -> Path:
    """An MLflow sqlite store with its tables created and no runs, made once per test process: MLflow spends
    ~9 CPU-s creating a store's tables, so a test running the command line starts from a copy (`cli`)."""
    import mlflow

    db = Path(tempfile.mkdtemp(prefix="hri_bench_empty_store_")) / "mlflow.db"
    mlflow.MlflowClient(f"sqlite:///{db}").search_experiments()
    return db


def _store_for(args: tuple[str, ...], cwd: Path) -> None:
    """A copy of the empty store where the default `tracking.uri` points (cwd/mlflow.db), unless ARGS name
    another store or one is there already."""
    if not (cwd / "mlflow.db").exists() and not any(a.startswith("tracking.uri=") for a in args):
        shutil.copy(empty_store(), cwd / "mlflow.db")


def _prepared(args: tuple[str, ...], cwd: Path, fresh_store: bool) -> dict[str, str]:
    """The subprocess environment, after `_store_for` unless the test wants MLflow to create the store."""
    if not fresh_store:
        _store_for(args, cwd)
    env = {**os.environ, "MLFLOW_DISABLE_TELEMETRY": "true"}
    env.pop("MLFLOW_TRACKING_URI", None)
    return env


def cli(*args: str, cwd: Path, timeout: float = 600, fresh_store: bool = False) -> subprocess.CompletedProcess:
    """`python -m hri_bench ARGS` in `cwd` (its store: cwd/mlflow.db), to the end."""
    env = _prepared(args, cwd, fresh_store)
    return subprocess.run([sys.executable, "-m", "hri_bench", *args], cwd=cwd, env=env, capture_output=True,
                          text=True, timeout=timeout)


def cli_here(*args: str, cwd: Path, monkeypatch, capfd) -> subprocess.CompletedProcess:
    """`python -m hri_bench ARGS` in this process, as `cli` gives it (exit code, stdout, stderr), ~12 CPU-s sooner:
    no new interpreter importing torch and MLflow. Not for what needs a process of its own (signals, kills), nor
    for sweeps with joblib workers (loky keeps them for the next sweep, in the directory of the first)."""
    from hri_bench.__main__ import cli as hri_bench_cli

    _store_for(args, cwd)
    monkeypatch.chdir(cwd)
    monkeypatch.setattr(sys, "argv", ["hri_bench", *args])
    monkeypatch.setenv("MLFLOW_TRACKING_URI", "")  # recorded, so that what mlflow.set_tracking_uri sets is undone
    monkeypatch.delenv("MLFLOW_TRACKING_URI")
    monkeypatch.setenv("MLFLOW_DISABLE_TELEMETRY", "true")
    capfd.readouterr()
    root = logging.getLogger()
    level, handlers = root.level, list(root.handlers)
    code = 0
    try:
        hri_bench_cli()
    except SystemExit as e:  # what the interpreter does with it: a message goes to stderr, exit 1
        if isinstance(e.code, str):
            print(e.code, file=sys.stderr)
        code = e.code if isinstance(e.code, int) else (0 if e.code is None else 1)
    finally:  # Hydra set the root logger up for its job (INFO, its own handlers): the next tests get theirs back
        root.handlers[:] = handlers
        root.setLevel(level)
    out = capfd.readouterr()
    return subprocess.CompletedProcess(["hri_bench", *args], code, out.out, out.err)


def cli_background(*args: str, cwd: Path) -> subprocess.Popen:
    """The same, started in its own process group (so that the launcher and its workers can be killed);
    its output goes to cwd/background.log."""
    env = _prepared(args, cwd, fresh_store=False)
    with open(cwd / "background.log", "w") as log:
        return subprocess.Popen([sys.executable, "-m", "hri_bench", *args], cwd=cwd, env=env,
                                start_new_session=True, stdout=log, stderr=subprocess.STDOUT)


def trials(db: Path) -> list[tuple[str, str, str, str | None]]:
    """(run id, status, trial hash, parent run id) of every trial run in the store."""
    if not db.exists():
        return []
    with sqlite3.connect(db) as c:
        return c.execute(
            "SELECT r.run_uuid, r.status, h.value, p.value FROM runs r JOIN tags h ON h.run_uuid = r.run_uuid "
            "AND h.key = 'trial_hash' LEFT JOIN tags p ON p.run_uuid = r.run_uuid AND p.key = 'mlflow.parentRunId'"
        ).fetchall()


def trials_so_far(db: Path) -> list[tuple[str, str, str, str | None]]:
    """trials(), while the sweep may still be creating the database's tables."""
    try:
        return trials(db)
    except sqlite3.OperationalError:
        return []


def parents(db: Path) -> list[tuple[str, str]]:
    """(run id, status) of every sweep's parent run, oldest first."""
    with sqlite3.connect(db) as c:
        return c.execute("SELECT r.run_uuid, r.status FROM runs r JOIN tags t ON t.run_uuid = r.run_uuid "
                         "AND t.key = 'hri_bench.kind' ORDER BY r.start_time").fetchall()


def start_smoke_sweep(uri: str, sweep: str = "s0", overrides: str = "") -> str:
    """A smoke sweep's parent run as the launcher starts it (`+sweep=<sweep>` and `overrides`); its run id."""
    from hri_bench import tracking  # mlflow: only in the tests that log to a store

    command = f"+sweep={sweep} {overrides}".strip()
    return tracking.start_parent(uri, "hri_bench", f"sweep {sweep} | smoke", {"sweep.overrides": command},
                                 {"sweep": sweep, "scale": "smoke"})
