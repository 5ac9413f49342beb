"""The command line: Hydra composition, errors before work, one trial logged to MLflow, a parallel sweep."""

from __future__ import annotations

import sqlite3
from pathlib import Path

import pytest
from helpers import CHEAP_PLANNER, NO_PLOTS, SWEEP_TRIAL, cli, cli_here, composed, short_test

from hri_bench.registry import HUMANS, LEARNERS
from hri_bench.trial import run_trial

# Tiny trials: two test episodes of 3 steps, a capped single-start planner (these test the app, not planning).
TINY = [*short_test(2, 3), "tracking.plot_episodes=2", *CHEAP_PLANNER]


@pytest.mark.e2e
def test_help_lists_the_config_groups(tmp_path, monkeypatch, capfd):
    out = cli_here("--help", cwd=tmp_path, monkeypatch=monkeypatch, capfd=capfd).stdout
    groups = out.split("== Config ==")[0]
    lines = {line.split(":")[0].strip(): line for line in groups.splitlines() if ":" in line}
    for name in LEARNERS.names():
        assert name in lines["learner"]
    for name in HUMANS.names():
        assert name in lines["human"]
    assert "nested" in lines["planner"] and "merge" in lines["scenario"]


@pytest.mark.e2e
def test_cfg_job_prints_the_composed_config(tmp_path, monkeypatch, capfd):
    out = cli_here("--cfg", "job", "seed=7", cwd=tmp_path, monkeypatch=monkeypatch, capfd=capfd).stdout
    assert "seed: 7" in out and "n_test_episodes: 50" in out and "horizon: 5" in out


@pytest.mark.e2e
def test_unknown_human_gets_hydras_error_listing_the_options(tmp_path, monkeypatch, capfd):
    res = cli_here("human=nope", cwd=tmp_path, monkeypatch=monkeypatch, capfd=capfd)
    assert res.returncode != 0
    assert "Could not find 'human/nope'" in res.stderr and "default" in res.stderr


@pytest.mark.e2e
def test_same_seed_gives_the_identical_test_reward():
    cfg = composed("learner=oracle", *short_test(1, 2), *CHEAP_PLANNER, *NO_PLOTS)  # 2 plans, each run
    a, b = run_trial(cfg), run_trial(cfg)
    assert a.summary["test_reward"] == b.summary["test_reward"]
    assert (a.measures["reward"] == b.measures["reward"]).all()


def _runs(db: Path) -> list[tuple[str, str, str | None]]:
    with sqlite3.connect(db) as c:
        return c.execute(
            "SELECT r.name, r.status, t.value FROM runs r LEFT JOIN tags t "
            "ON t.run_uuid = r.run_uuid AND t.key = 'mlflow.parentRunId' ORDER BY r.name").fetchall()


@pytest.mark.e2e
def test_one_trial_logs_config_metrics_and_plot_to_a_local_sqlite_store(tmp_path):
    res = cli("learner=constant_velocity", *TINY, cwd=tmp_path, fresh_store=True)  # MLflow creates the store
    assert res.returncode == 0, res.stderr
    assert "test_reward" in res.stdout
    db = tmp_path / "mlflow.db"
    [(name, status, parent)] = _runs(db)
    # the name shows what makes this run a variant of the default trial: the overrides inside config groups
    assert name == ("constant_velocity | default | n=0 | seed=0 | n_test_episodes=2 | scenario.episode_steps=3 | "
                    "planner.starts=[warm] | planner.outer_max_iter=5") and status == "FINISHED" and parent is None
    with sqlite3.connect(db) as c:
        metrics = {k for (k,) in c.execute("SELECT DISTINCT key FROM metrics")}
        params = dict(c.execute("SELECT key, value FROM params"))
    assert {"test_reward", "merge_front_rate", "collisions", "offroad", "wall_time", "episode_reward"} <= metrics
    assert params["learner.name"] == "constant_velocity" and params["planner.horizon"] == "5"
    with sqlite3.connect(db) as c:  # MLflow's own word for a training (not GenAI) experiment
        kind = dict(c.execute("SELECT key, value FROM experiment_tags"))["mlflow.experimentKind"]
    assert kind == "custom_model_development"
    artifacts = {p.name for p in (tmp_path / "mlartifacts").rglob("*") if p.is_file()}
    assert {"trajectories.png", "config.yaml", "episodes.json"} <= artifacts


@pytest.mark.e2e
def test_sweep_runs_trials_in_parallel_as_children_of_one_parent_run(tmp_path):
    res = cli("-m", "human=default,myopic", *SWEEP_TRIAL, cwd=tmp_path, timeout=900)
    assert res.returncode == 0, res.stderr[-2000:]
    assert "Joblib.Parallel(n_jobs=-1" in res.stderr + res.stdout
    runs = _runs(tmp_path / "mlflow.db")
    parents = [r for r in runs if r[0].startswith("sweep ")]
    children = [r for r in runs if not r[0].startswith("sweep ")]
    assert len(parents) == 1 and len(children) == 2
    parent_id = None
    with sqlite3.connect(tmp_path / "mlflow.db") as c:
        (parent_id,) = c.execute("SELECT run_uuid FROM runs WHERE name LIKE 'sweep %'").fetchone()
    assert all(status == "FINISHED" and parent == parent_id for _, status, parent in children)


@pytest.mark.e2e
@pytest.mark.parametrize("override, message", [
    ("learner=nope", "Could not find 'learner/nope'"),
])
def test_unknown_learner_gets_hydras_error(tmp_path, monkeypatch, capfd, override, message):
    res = cli_here(override, cwd=tmp_path, monkeypatch=monkeypatch, capfd=capfd)
    assert res.returncode != 0 and message in res.stderr and "oracle" in res.stderr


@pytest.mark.parametrize("override, message", [
    ("human.horizon=0", "human.horizon must be an integer >= 1"),
    ("scenario.friction=nan", "scenario.friction must be a finite number"),
    ("scenario.robot_lane=7", "scenario.robot_lane must be an integer in [0, 2], got 7"),
    ("+planner.bogus=1", "planner: unknown key(s) ['bogus']"),
    ("planner.min_curvature=0", "planner.min_curvature must be > 0"),
])
def test_more_bad_values_are_caught_in_process(override, message):
    from hri_bench.trial import build_setup

    with pytest.raises(ValueError, match=None) as err:
        build_setup(composed(override))
    assert message in str(err.value)
