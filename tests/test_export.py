"""Results that outlive the machine (analysis/export.py) and the verdict table drawn from them (analysis/verdicts.py).

The store is real: two tiny constant-velocity trials run by `python -m hri_bench -m +sweep=s0` in a subprocess.
"""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from helpers import cli, start_smoke_sweep
from omegaconf import OmegaConf

from analysis import __main__ as analysis_cli
from analysis import cost, describe, export, power, stats, verdicts
from analysis.runs import COLUMNS, SweepRuns, load_sweep, load_sweep_parents, with_episode_rewards
from hri_bench.resume import exported_trials

ROOT = Path(__file__).resolve().parents[1]
SCENARIO_CFG = OmegaConf.to_container(OmegaConf.load(ROOT / "conf" / "scenario" / "merge.yaml"))


@pytest.fixture(scope="module")
def store(tmp_path_factory) -> str:
    """An MLflow store holding a finished smoke s0 sweep of two tiny trials (constant velocity, seeds 0 and 1)."""
    where = tmp_path_factory.mktemp("store")
    done = cli("-m", "+sweep=s0", "learner=constant_velocity", "n_samples=0", "seed=0,1", "n_test_episodes=3",
               "scenario.episode_steps=10", "planner.starts=[warm]", "planner.outer_max_iter=5", "hydra.launcher.n_jobs=1",
               f"cache_dir={where / 'cache'}", f"hydra.sweep.dir={where / 'multirun'}", "tracking.plot_episodes=0",
               cwd=where)  # its store: where/mlflow.db
    assert done.returncode == 0, done.stderr[-2000:]
    return f"sqlite:///{where / 'mlflow.db'}"


def sorted_frame(frame: pd.DataFrame) -> pd.DataFrame:
    return frame.sort_values("run_id").reset_index(drop=True)[sorted(frame.columns)]


@pytest.mark.e2e
def test_an_export_is_compact_sorted_and_a_re_export_gives_no_diff(store, tmp_path):
    results = tmp_path / "results"
    assert export.main(["--tracking-uri", store, "--out", str(results)]) == 0
    d = results / "smoke" / "s0"
    files = {p.relative_to(d).as_posix(): p.read_bytes() for p in d.rglob("*") if p.is_file()}
    trials, episodes = pd.read_csv(d / "trials.csv"), pd.read_csv(d / "episodes.csv")
    assert trials["seed"].tolist() == [0, 1] and set(trials["learner"]) == {"constant_velocity"}
    assert {"run_id", "trial_hash", "test_reward", "params.seed"} <= set(trials.columns)
    assert not any(c.startswith("params.tracking") for c in trials.columns)  # where it ran is not a result
    assert len(episodes) == 2 * 3 and list(episodes.columns[:3]) == ["trial_hash", "episode", "reward"]
    assert {"merged_front", "collision", "offroad"} <= set(episodes.columns)
    rep = trials.loc[0, "run_id"]  # the figures' trajectory panel: largest n_samples, lowest seed
    assert sorted(f for f in files if f.startswith("trajectories/")) == [f"trajectories/{rep}.npz",
                                                                         f"trajectories/{rep}.yaml"]
    assert export.main(["--tracking-uri", store, "--out", str(results)]) == 0
    assert {p.relative_to(d).as_posix(): p.read_bytes() for p in d.rglob("*") if p.is_file()} == files


@pytest.mark.e2e
def test_the_figures_get_the_same_frame_from_the_store_and_from_the_export(store, tmp_path, monkeypatch):
    results = tmp_path / "results"
    export.main(["--tracking-uri", store, "--out", str(results)])
    frames = []
    monkeypatch.setattr("analysis.s0.draw", lambda frame, out, episodes=None: frames.append(frame) or [])
    for source in (["--from-store"], []):
        args = ["--no-run", "--figures", "s0", "--tracking-uri", store, "--results", str(results), "--out",
                str(tmp_path / "figures")]
        assert analysis_cli.main(args + source) == 0
    from_store, from_export = map(sorted_frame, frames)
    assert list(from_store.columns) == list(from_export.columns) and len(from_store) == 2
    pd.testing.assert_frame_equal(from_store, from_export, check_exact=False, rtol=1e-9)
    a, b = load_sweep(store, "hri_bench", "s0", "smoke"), export.load_export(results, "s0", "smoke")
    assert list(a.frame.columns[:len(COLUMNS)]) == list(b.frame.columns[:len(COLUMNS)]) == COLUMNS
    pd.testing.assert_frame_equal(a.episodes.sort_values(["run_id", "episode"]).reset_index(drop=True),
                                  b.episodes.sort_values(["run_id", "episode"]).reset_index(drop=True)[a.episodes.columns],
                                  check_exact=False, rtol=1e-9, check_dtype=False)


@pytest.mark.e2e
def test_figures_are_drawn_from_the_export_on_a_machine_without_the_store(store, tmp_path, monkeypatch, capsys):
    results = tmp_path / "results"
    export.main(["--tracking-uri", store, "--out", str(results)])
    monkeypatch.setattr(analysis_cli.runner, "run", lambda *a, **k: pytest.fail("ran a sweep the export has"))
    fresh = f"sqlite:///{tmp_path / 'new' / 'mlflow.db'}"
    (tmp_path / "new").mkdir()
    args = analysis_cli.parse(["--tracking-uri", fresh, "--results", str(results)])
    assert analysis_cli.run_sweeps(["s0"], args, fresh) == []
    assert "sweep s0 (smoke) is in the export" in capsys.readouterr().err
    out = tmp_path / "figures"
    code = analysis_cli.main(["--no-run", "--figures", "s0", "--tracking-uri", fresh, "--results", str(results),
                              "--out", str(out)])
    assert code == 0, capsys.readouterr().err  # trajectory panel included: from the export, the new store is empty
    assert {p.name for p in out.iterdir()} == {"s0.png", "s0.pdf", "s0.csv"}
    assert pd.read_csv(out / "s0.csv")["seeds"].tolist() == [2]


def _trial_tags(learner: str, seed: int) -> dict[str, str]:
    """The tags the launcher gives a trial run of the smoke s0 sweep (its trial hash made up from learner, seed)."""
    return {"trial_hash": f"{learner}{seed:013d}", "learner": learner, "human": "default", "train_human": "default",
            "scenario": "merge", "n_samples": "50", "seed": str(seed), "sweep": "s0", "scale": "smoke"}


def _log_trial(uri: str, parent: str, learner: str, seed: int, rewards: list[float]) -> None:
    """One finished trial as the launcher logs it (tags, params, metrics, episodes.json, config, trajectories)."""
    from hri_bench import tracking

    tags = _trial_tags(learner, seed)
    with tracking.trial_run(uri, "hri_bench", f"{learner} | seed={seed}", tags, parent) as log:
        tracking.note_trial(uri, parent, tags["trial_hash"], log.run_id)
        log.params({"seed": str(seed), "learner.name": learner, "n_test_episodes": "3"})
        log.metrics({"test_reward": float(np.mean(rewards)), "wall_time": 90.0})
        log.dict({"reward": rewards, "merged_front": [1.0, 0.0, 1.0]}, "episodes.json")
        shape = (3, 11)
        log.npz({"robot": np.zeros((*shape, 4)), "human": np.zeros((*shape, 4)), "trucks": np.zeros((*shape, 2, 3)),
                 "rewards": np.zeros((3, 10)), "predicted_H": None}, "trajectories.npz")
        log.text(OmegaConf.to_yaml({"scenario": SCENARIO_CFG}), "config.yaml")


@pytest.mark.e2e
def test_a_sweep_continues_on_a_new_machine_from_the_export(store, tmp_path):
    from hri_bench import tracking

    results = tmp_path / "results"
    export.main(["--tracking-uri", store, "--out", str(results)])
    first = exported_trials(results)  # what a sweep on the new machine skips
    old = load_sweep(store, "hri_bench", "s0", "smoke").frame.set_index("trial_hash")["test_reward"]
    assert {h: e.test_reward for h, e in first.items()} == pytest.approx(old.to_dict(), rel=1e-9)
    # The new machine's store holds only the trial it ran (the launcher skipped the exported ones).
    uri = f"sqlite:///{tmp_path / 'new.db'}"
    parent = start_smoke_sweep(uri)
    _log_trial(uri, parent, "tom", 2, [-30.0, -31.0, -29.0])
    tracking.end_parent(uri, parent)
    assert export.main(["--tracking-uri", uri, "--out", str(results)]) == 0
    merged = export.load_export(results, "s0", "smoke")
    assert sorted(merged.frame["seed"]) == [0, 1, 2]
    assert set(exported_trials(results)) == {*first, "tom0000000000002"}
    assert merged.frame.set_index("seed").loc[2, "episode_rewards"] == (-30.0, -31.0, -29.0)
    assert len(list((results / "smoke" / "s0" / "trajectories").glob("*.npz"))) == 2  # cv's (old store) and tom's
    meta = json.loads((results / "smoke" / "s0" / "sweep.json").read_text())
    assert meta["overrides"] == ["+sweep=s0"] and meta["commands"][-1] == ["+sweep=s0"]
    assert len(meta["commands"]) == 2 and "learner=constant_velocity" in meta["commands"][0]  # both machines' runs
    # what each machine's command cost stays recorded, though the new store has only the new parent run
    assert [(r["trials_run"], r["status"]) for r in meta["runs"]] == [(2, "FINISHED"), (1, "FINISHED")]
    assert meta["runs"][1]["trial_hours"] == pytest.approx(90 / 3600) and meta["runs"][1]["wall_min"] >= 0
    assert not any(o.startswith(("cache_dir", "hydra.sweep.dir")) for r in meta["runs"] for o in r["overrides"])
    export.main(["--tracking-uri", uri, "--out", str(results), "--replace"])
    assert export.load_export(results, "s0", "smoke").frame["seed"].tolist() == [2]


@pytest.mark.e2e
def test_a_sweep_exported_while_it_runs_continues_from_that_export_when_its_machine_is_lost(tmp_path):
    """A long sweep is exported (and committed) as it runs, so that a replaced machine loses only the trials
    since: the export holds the finished trials, not the one running, and records the command as running
    (its wall time unknown); the new machine's command skips the exported trials and its export adds to them."""
    from hri_bench import tracking

    results = tmp_path / "results"
    lost = f"sqlite:///{tmp_path / 'lost.db'}"
    parent = start_smoke_sweep(lost)
    _log_trial(lost, parent, "tom", 2, [-30.0, -31.0, -29.0])
    tags = _trial_tags("tom", 3)
    with tracking.trial_run(lost, "hri_bench", "tom | seed=3", tags, parent) as log:
        tracking.note_trial(lost, parent, tags["trial_hash"], log.run_id)
        assert export.main(["--tracking-uri", lost, "--out", str(results)]) == 0  # while seed 3 runs
    meta = json.loads((results / "smoke" / "s0" / "sweep.json").read_text())
    assert export.load_export(results, "s0", "smoke").frame["seed"].tolist() == [2]
    assert (meta["parent_status"], meta["unfinished"], meta["complete"]) == ("RUNNING", 1, False)
    assert [(r["status"], r["trials_run"], r["wall_min"]) for r in meta["runs"]] == [("RUNNING", 1, None)]
    assert set(exported_trials(results)) == {"tom0000000000002"}  # what the next machine skips
    # The machine is replaced before the sweep ends: its store is gone, the new command runs seed 3 again.
    new = f"sqlite:///{tmp_path / 'new.db'}"
    again = start_smoke_sweep(new)
    _log_trial(new, again, "tom", 3, [-20.0, -21.0, -19.0])
    tracking.end_parent(new, again)
    assert export.main(["--tracking-uri", new, "--out", str(results)]) == 0
    meta = json.loads((results / "smoke" / "s0" / "sweep.json").read_text())
    assert sorted(export.load_export(results, "s0", "smoke").frame["seed"]) == [2, 3]
    assert [(r["status"], r["trials_run"]) for r in meta["runs"]] == [("RUNNING", 1), ("FINISHED", 1)]
    minutes, complete = cost.wall_minutes(meta["runs"], done=2)  # the lost command's wall time is not known
    assert minutes == meta["runs"][1]["wall_min"] and not complete


@pytest.mark.e2e
def test_trials_a_sweep_reused_from_another_sweeps_export_are_in_its_own_export(store, tmp_path):
    """A follow-up sweep whose first seeds are another sweep's committed trials (same trial hash, resumed from
    the export on a machine whose store lacks them): its export copies them, episodes and all."""
    from hri_bench import tracking

    results = tmp_path / "results"
    export.main(["--tracking-uri", store, "--out", str(results)])
    s0 = results / "smoke" / "s0" / "trials.csv"
    reused = pd.read_csv(s0, dtype={"trial_hash": str})
    uri = f"sqlite:///{tmp_path / 'new.db'}"
    parent = start_smoke_sweep(uri, "s0_more")
    for h, run in zip(reused["trial_hash"], reused["run_id"], strict=True):  # what the launcher records on a skip
        tracking.note_exported(uri, parent, h, f"/another/machine/results/smoke/s0/trials.csv:{run}")
    _log_trial(uri, parent, "tom", 2, [-30.0, -31.0, -29.0])
    tracking.end_parent(uri, parent)
    assert export.main(["--tracking-uri", uri, "--out", str(results)]) == 0
    more = export.load_export(results, "s0_more", "smoke")
    assert sorted(more.frame["seed"]) == [0, 1, 2] and set(reused["trial_hash"]) <= set(more.frame["trial_hash"])
    old = export.load_export(results, "s0", "smoke")
    cv = more.frame[more.frame["learner"] == "constant_velocity"]
    assert sorted_frame(cv[old.frame.columns])["episode_rewards"].tolist() == \
        sorted_frame(old.frame)["episode_rewards"].tolist()
    assert json.loads((results / "smoke" / "s0_more" / "sweep.json").read_text())["runs"][0]["trials_run"] == 1
    # Exported elsewhere than where they were reused from: found at the recorded path; gone: left out, and said.
    other = tmp_path / "other"
    assert export.main(["--tracking-uri", uri, "--out", str(other)]) == 0  # the record names .../results/smoke/s0
    assert sorted(export.load_export(other, "s0_more", "smoke").frame["seed"]) == [2]  # /another/machine: not there
    runs = load_sweep_parents(uri, "hri_bench", "s0_more", "smoke")
    runs = replace(runs, borrowed={h: f"{s0}:{r}" for h, r in zip(reused["trial_hash"], reused["run_id"], strict=True)})
    _, _, lost = export.write_sweep(runs, other, uri=None)
    assert lost == 0 and sorted(export.load_export(other, "s0_more", "smoke").frame["seed"]) == [0, 1, 2]
    runs = replace(runs, borrowed={**runs.borrowed, "gone000000000000": f"{s0}:nowhere"})
    assert export.write_sweep(runs, other, uri=None)[2] == 1


@pytest.mark.e2e
def test_an_export_holds_every_parent_run_of_a_sweep_not_only_the_latest(store, tmp_path):
    """A sweep run as two commands (two parent runs in one store, e.g. a subset, then more learners): one export
    holds the trials of both, the latest parent's run id and both commands."""
    import shutil

    from hri_bench import tracking

    db = tmp_path / "mlflow.db"
    shutil.copy(store.removeprefix("sqlite:///"), db)  # the store's parent run of two cv trials, then one more
    uri = f"sqlite:///{db}"
    parent = start_smoke_sweep(uri, overrides="learner=tom")
    _log_trial(uri, parent, "tom", 2, [-30.0, -31.0, -29.0])
    tracking.end_parent(uri, parent)
    results = tmp_path / "results"
    assert export.main(["--tracking-uri", uri, "--out", str(results)]) == 0
    merged = export.load_export(results, "s0", "smoke")
    assert sorted(zip(merged.frame["learner"], merged.frame["seed"], strict=True)) == [
        ("constant_velocity", 0), ("constant_velocity", 1), ("tom", 2)]
    meta = json.loads((results / "smoke" / "s0" / "sweep.json").read_text())
    assert meta["parent_run_id"] == parent and meta["commands"][-1] == ["+sweep=s0", "learner=tom"]
    assert len(meta["commands"]) == 2
    assert [r["run_id"] for r in meta["runs"]][-1] == parent and [r["trials_run"] for r in meta["runs"]] == [2, 1]
    # the figures drawn from the store (python -m analysis --from-store) read both parent runs as well
    from_store = load_sweep_parents(uri, "hri_bench", "s0", "smoke")
    assert sorted(from_store.frame["trial_hash"]) == sorted(merged.frame["trial_hash"])
    assert from_store.parent_id == parent and len(from_store.episodes) == len(merged.episodes)


# --- the verdict table from an export ----------------------------------------------------------------------------

def synthetic_export(results: Path, means: dict[tuple[str, int], float], seeds: int = 5, episodes: int = 20,
                     sweep: str = "s0", scale: str = "paper", extra: list[dict] | None = None,
                     params: dict[str, str] | None = None) -> None:
    """Write an export of one sweep whose arms (learner, n_samples) have these mean rewards (shared test starts);
    `extra` rows copy the first trial with other values, `params` are more params of every other trial."""
    rng = np.random.default_rng(0)
    starts = rng.normal(0, 5, episodes)
    params_of, rows, eps, params = params, [], [], []
    for (learner, n), mu in means.items():
        for seed in range(seeds):
            run = f"{learner}-{n}-{seed}"
            rewards = mu + starts + rng.normal(0, 0.5) + rng.normal(0, 0.5, episodes)
            rows.append({"run_id": run, "status": "FINISHED", "learner": learner, "human": "default",
                         "train_human": "default", "scenario": "merge", "n_samples": n, "seed": seed, "sweep": sweep,
                         "scale": scale, "trial_hash": f"h{run}", "test_reward": rewards.mean(), "wall_time": 60.0})
            eps += [{"run_id": run, "episode": e, "reward": r} for e, r in enumerate(rewards)]
            params.append({"run_id": run, "params.seed": str(seed), "params.planner.starts": '["warm", "left"]',
                           **(params_of or {})})
    for row in extra or []:
        keys = {k: v for k, v in row.items() if k.startswith("params.")}
        rows.append({**rows[0], **{k: v for k, v in row.items() if k not in keys}})
        eps += [{**e, "run_id": row["run_id"]} for e in eps if e["run_id"] == rows[0]["run_id"]]
        params.append({**params[0], "run_id": row["run_id"], "params.seed": str(rows[-1]["seed"]),
                       **(keys or {"params.planner.starts": '["warm"]'})})
    frame, episodes_long = pd.DataFrame(rows)[[*COLUMNS, "test_reward", "wall_time"]], pd.DataFrame(eps)
    runs = SweepRuns(sweep, scale, "parent", "FINISHED", [], with_episode_rewards(frame, episodes_long), 0,
                     episodes_long, pd.DataFrame(params))
    export.write_sweep(runs, results, uri=None)


def test_the_cost_table_counts_a_trial_two_sweeps_share_once(tmp_path):
    results = tmp_path / "results"
    synthetic_export(results, {("tom", 0): -26.0, ("tom", 2000): -23.0}, seeds=2, episodes=3)  # 4 trials, 60 s each
    synthetic_export(results, {("tom", 2000): -23.0}, seeds=2, episodes=3, sweep="transfer")  # s0's trial hashes
    t = cost.table(results, "paper").set_index("sweep")
    assert t.loc["s0", ["planned", "done", "new"]].tolist() == [120, 4, 4]  # the paper's design: 4 x 6 x 5
    assert t.loc["transfer", ["done", "new"]].tolist() == [2, 0] and t.loc["transfer", "trial_hours"] == 0
    assert t.loc["s0", "trial_hours"] == pytest.approx(4 * 60 / 3600)
    assert t.loc["simmods", ["planned", "done"]].tolist() == [630, 0] and t.loc["s0_ppo", "planned"] == 28
    text = cost.render(t.reset_index(), "paper")
    assert "total" in text and "paper design" in text  # follow-up sweep files are listed beside the paper's design
    assert pd.isna(t.loc["s0", "left_hours"])  # no mb_* trial anywhere to estimate their cost from


def test_what_is_left_is_estimated_from_the_median_cost_of_trials_of_the_same_learner_and_size():
    design = pd.DataFrame({"learner": ["tom"] * 4 + ["mb_i"] * 2, "n_samples": ["0", "0", "2000", "2000", "0", "0"]})
    done = pd.DataFrame({"learner": ["tom"], "n_samples": [0], "wall_time": [60.0]})
    cost_of = pd.DataFrame({"learner": ["tom", "tom", "tom", "tom", "mb_i"], "n_samples": [0, 2000, 2000, 2000, 2000],
                            "wall_time": [20.0, 300.0, 400.0, 1500.0, 900.0]})
    # tom: 1 job left at n=0 at the sweep's own 60 s (not the pooled 40 s), 2 at 2000 at the pooled median 400 s
    # (the 1500 s trial that compiled its kernels does not set it); mb_i has no n=0 trial anywhere: its median
    # over sizes, 900 s
    assert cost.left_hours(design, done, cost_of) == pytest.approx((60 + 2 * 400 + 2 * 900) / 3600)
    more_than_planned = pd.concat([done] * 3, ignore_index=True)  # 3 done of the 2 planned at n=0: none left there
    assert cost.left_hours(design, more_than_planned, cost_of) == pytest.approx((2 * 400 + 2 * 900) / 3600)
    assert np.isnan(cost.left_hours(design.assign(learner="mb_n"), done.iloc[:0], cost_of))  # nothing to go by


def test_a_design_with_more_test_episodes_is_estimated_with_each_trials_test_part_scaled_to_them(tmp_path,
                                                                                                 monkeypatch):
    monkeypatch.setattr(power, "EPISODE_COST", tmp_path / "none.json")  # no measured curve: linear in the episodes
    design = pd.DataFrame({"learner": ["tom"] * 3, "n_samples": ["0"] * 3, "n_test_episodes": ["50", "500", "500"]})
    cost_of = pd.DataFrame({"learner": ["tom", "tom"], "n_samples": [0, 0], "wall_time": [70.0, 90.0],
                            "eval_time": [50.0, 70.0], "params.n_test_episodes": ["50", "50"]})
    # 20 s outside the test episodes, 1.2 s per test episode: 80 s at 50 episodes, 620 s at 500
    assert cost.left_hours(design, cost_of.iloc[:0], cost_of) == pytest.approx((80 + 2 * 620) / 3600)
    # The sweep's own trial, at 500 episodes (20 s + 0.1 s per episode), counts against a 500-episode job and
    # prices the other two: 25 s at 50 episodes, 70 s at 500
    own = cost_of.iloc[:1].assign(**{"params.n_test_episodes": "500"})
    assert cost.left_hours(design, own, cost_of) == pytest.approx((25 + 70) / 3600)
    # tom's planner measured at 30 s for 50 test episodes and 150 s for 500: 500 cost 5x 50, not 10x
    curves = tmp_path / "episode_cost.json"
    curves.write_text('{"test_cpu_s": {"tom": {"50": 30.0, "500": 150.0}}}')
    monkeypatch.setattr(power, "EPISODE_COST", curves)
    assert cost.left_hours(design, cost_of.iloc[:0], cost_of) == pytest.approx((80 + 2 * (20 + 5 * 60)) / 3600)


def test_a_design_that_names_its_human_is_estimated_from_that_humans_trials_where_there_are_some():
    design = pd.DataFrame({"learner": ["tom", "tom"], "n_samples": ["0", "0"], "human": ["myopic", "panicking"]})
    cost_of = pd.DataFrame({"learner": ["tom"] * 3, "n_samples": [0] * 3, "human": ["myopic", "default", "default"],
                            "wall_time": [300.0, 30.0, 60.0]})
    # myopic's own 300 s; panicking has no trial: tom at n=0 against any human, the median 60 s
    assert cost.left_hours(design, cost_of.iloc[:0], cost_of) == pytest.approx((300 + 60) / 3600)
    # a trial of the sweep's own against default prices neither job before the other sweeps' myopic one, and
    # panicking's before the other sweeps' trials against any human
    own = pd.DataFrame({"learner": ["tom"], "n_samples": [0], "human": ["default"], "wall_time": [1000.0]})
    assert cost.left_hours(design, own, pd.concat([cost_of, own])) == pytest.approx((300 + 1000) / 3600)


def test_the_cost_table_marks_a_total_with_an_unknown_part_as_a_lower_bound():
    t = pd.DataFrame({"sweep": ["s0", "simmods"], "planned": [120, 630], "done": [120, 80], "new": [120, 80],
                      "trial_hours": [4.77, 3.05], "left_hours": [0.0, float("nan")], "wall_min": [60.0, 30.0],
                      "wall_complete": [True, False], "by_learner": ["", ""]})
    lines = cost.render(t, "paper").splitlines()
    assert lines[-2].split()[5:7] == ["?", ">=30.0"] and lines[-1].split()[5:7] == [">=0.00", ">=90.0"]
    full = cost.render(t.fillna(22.0).assign(wall_complete=True), "paper").splitlines()[-1].split()
    assert full[5:7] == ["22.00", "90.0"]


def test_a_sweeps_wall_time_is_a_lower_bound_until_its_recorded_commands_ran_all_its_trials():
    two = [{"wall_min": 20.0, "trials_run": 30}, {"wall_min": 12.5, "trials_run": 10}]
    assert cost.wall_minutes(two, done=40) == (32.5, True)
    assert cost.wall_minutes(two, done=50) == (32.5, False)  # 10 trials ran under a command exported unrecorded
    assert cost.wall_minutes([*two, {"wall_min": None, "trials_run": 0}], done=40) == (32.5, False)  # one running
    wall, complete = cost.wall_minutes([], done=40)
    assert np.isnan(wall) and not complete


S0 = {("tom", 0): -26.0, ("tom", 2000): -23.0, ("mb_off", 0): -36.0, ("mb_off", 2000): -30.0, ("mb_on", 0): -36.0,
      ("mb_on", 2000): -36.2, ("mb_i", 0): -36.0, ("mb_i", 2000): -23.2}


def test_the_verdict_table_is_generated_from_the_export(tmp_path):
    results, out = tmp_path / "results", tmp_path / "RESULTS.md"
    synthetic_export(results, S0)
    out.write_text("# Results\n\nintro\n\n<!-- verdicts:begin -->\nold table\n<!-- verdicts:end -->\n\nafter\n")
    assert verdicts.main(["--results", str(results), "--scale", "paper", "--out", str(out), "--resamples", "2000"]) == 0
    text = out.read_text()
    assert text.startswith("# Results\n\nintro\n\n<!-- verdicts:begin -->\n")
    assert text.endswith("<!-- verdicts:end -->\n\nafter\n")
    assert "old table" not in text
    lines = text.splitlines()
    cells = [[c.strip() for c in ln.split("|")[1:-1]] for ln in lines if ln.startswith("| ")]
    summary = {c[0]: c[1] for c in cells if ". " in c[0]}
    assert summary["1. ToM is better at 0 samples"] == "**reproduced**"
    assert summary["2. ToM improves with off-policy data"] == "**reproduced**"
    assert summary["3. MB-OFF and MB-ON do not improve"] == "**not reproduced**"  # mb_off improves by 6, mb_on flat
    assert summary["4. MB-I reaches ToM with more data"] == "**reproduced**"
    assert summary["5. PPO needs orders of magnitude more data"] == "**inconclusive**"  # s0_ppo not exported
    rows = [ln for ln in lines if ln.startswith("| 3 |")]
    assert "mb_on n=2000 [s0] ≈ mb_on n=0 [s0] | 5 x 20 |" in rows[1] and "**reproduced**" in rows[1]
    assert "**not reproduced** (differ by more than 2)" in rows[0]
    assert any("no data: sweep s0_ppo (paper) is not in the export" in ln for ln in lines if ln.startswith("| 5 |"))
    verdicts.main(["--results", str(results), "--scale", "paper", "--out", str(out), "--resamples", "2000"])
    assert out.read_text() == text  # regenerated from the same files: no diff


def test_an_arm_needs_one_trial_per_seed_and_says_which_keys_tell_them_apart(tmp_path):
    synthetic_export(tmp_path, {("tom", 0): -26.0}, extra=[{"run_id": "tom-warm", "trial_hash": "hwarm"}])
    data = verdicts.Results(tmp_path, "paper")
    with pytest.raises(ValueError, match="more than one trial per seed; they differ in params.planner.starts"):
        data.arm(verdicts.Arm("tom", 0))
    warm_key = (("params.planner.starts", '["warm"]'),)
    warm = data.arm(verdicts.Arm("tom", 0, where=warm_key))
    assert warm.index.tolist() == [0] and warm.shape == (1, 20)
    with pytest.raises(LookupError, match="no trials of mb_i n=0"):
        data.arm(verdicts.Arm("mb_i", 0))
    ambiguous = verdicts.Comparison("x", "", verdicts.Arm("tom", 0), verdicts.Arm("tom", 0, where=warm_key))
    [row] = verdicts.evaluate(data, [ambiguous])  # the table still builds; the row says why it has no result
    assert row.verdict == "inconclusive" and row.note.startswith("cannot compare: tom n=0 [s0]: more than one trial")


def test_a_row_with_a_follow_up_sweep_is_decided_from_it_once_it_holds_both_arms(tmp_path):
    synthetic_export(tmp_path, {("tom", 0): -26.0, ("mb_off", 0): -26.5}, episodes=20)
    row = verdicts.Comparison("x", "", verdicts.Arm("tom", 0), verdicts.Arm("mb_off", 0), "equivalence",
                              follow_up="s0_more")
    data = verdicts.Results(tmp_path, "paper")
    assert data.followed_up(row) == row  # no follow-up exported: the row as declared
    synthetic_export(tmp_path, {("tom", 0): -26.0}, episodes=60, sweep="s0_more")
    assert verdicts.Results(tmp_path, "paper").followed_up(row) == row  # only one arm followed up yet
    synthetic_export(tmp_path, {("mb_off", 0): -26.5}, seeds=3, episodes=60, sweep="s0_more")
    assert verdicts.Results(tmp_path, "paper").followed_up(row) == row  # still running: 3 of the pilot's 5 seeds
    synthetic_export(tmp_path, {("mb_off", 0): -26.5}, seeds=8, episodes=20)  # the pilot's own sweep gains seeds:
    assert verdicts.Results(tmp_path, "paper").followed_up(row) == row  # the row still pairs only seeds 0-4
    synthetic_export(tmp_path, {("mb_off", 0): -26.5}, episodes=60, sweep="s0_more")
    data = verdicts.Results(tmp_path, "paper")
    moved = data.followed_up(row)
    assert (moved.a.sweep, moved.b.sweep) == ("s0_more", "s0_more")
    [result] = verdicts.evaluate(data, [row], n_resamples=500)
    assert result.comparison.label == "tom n=0 [s0_more] ≈ mb_off n=0 [s0_more]"
    assert data.paired(moved).describe() == "5 x 60"


def test_a_follow_up_with_more_seeds_decides_the_row_only_once_it_holds_every_planned_seed(tmp_path):
    synthetic_export(tmp_path, {("tom", 0): -26.0, ("mb_off", 0): -26.5}, episodes=20)
    row = verdicts.Comparison("x", "", verdicts.Arm("tom", 0), verdicts.Arm("mb_off", 0), follow_up="s0_seeds",
                              follow_up_seeds=12)
    synthetic_export(tmp_path, {("tom", 0): -26.0, ("mb_off", 0): -26.5}, seeds=9, episodes=20, sweep="s0_seeds")
    assert verdicts.Results(tmp_path, "paper").followed_up(row) == row  # 9 of 12 seeds: still running, not looked at
    synthetic_export(tmp_path, {("tom", 0): -26.0, ("mb_off", 0): -26.5}, seeds=12, episodes=20, sweep="s0_seeds")
    data = verdicts.Results(tmp_path, "paper")
    assert data.paired(data.followed_up(row)).describe() == "12 x 20"


def test_a_follow_up_can_pair_its_arm_with_an_arm_another_follow_up_runs_for_two_rows(tmp_path):
    synthetic_export(tmp_path, {("tom", 0): -26.0, ("mb_off", 0): -26.5}, episodes=20)
    row = verdicts.Comparison("x", "", verdicts.Arm("tom", 0), verdicts.Arm("mb_off", 0), follow_up="s0_tom",
                              follow_up_b="s0_mb_off", follow_up_seeds=8)
    synthetic_export(tmp_path, {("tom", 0): -26.0}, seeds=8, episodes=60, sweep="s0_tom")
    assert verdicts.Results(tmp_path, "paper").followed_up(row) == row  # the shared arm's sweep is not exported yet
    synthetic_export(tmp_path, {("mb_off", 0): -26.5}, seeds=8, episodes=60, sweep="s0_mb_off")
    data = verdicts.Results(tmp_path, "paper")
    moved = data.followed_up(row)
    assert (moved.a.sweep, moved.b.sweep) == ("s0_tom", "s0_mb_off")
    assert data.paired(moved).describe() == "8 x 60"


def test_a_follow_up_that_runs_an_arm_at_two_sizes_is_read_at_the_rows_own_number_of_test_episodes(tmp_path):
    synthetic_export(tmp_path, {("tom", 0): -26.0, ("mb_off", 0): -26.5}, episodes=20)
    size = "params.n_test_episodes"
    extra = [{"run_id": f"tom-0-{s}-more", "seed": s, "trial_hash": f"htom-0-{s}-more", size: "90"} for s in range(5)]
    synthetic_export(tmp_path, {("tom", 0): -26.0, ("mb_off", 0): -26.5}, episodes=60, sweep="s0_more", extra=extra,
                     params={size: "60"})
    row = verdicts.Comparison("x", "", verdicts.Arm("tom", 0), verdicts.Arm("mb_off", 0), follow_up="s0_more")
    with pytest.raises(ValueError, match="more than one trial per seed"):  # which tom trials? ambiguous
        verdicts.Results(tmp_path, "paper").paired(verdicts.Results(tmp_path, "paper").followed_up(row))
    row = replace(row, follow_up_episodes=60)
    data = verdicts.Results(tmp_path, "paper")
    moved = data.followed_up(row)
    assert moved.a.where == moved.b.where == ((size, "60"),)
    assert data.paired(moved).describe() == "5 x 60"
    other = replace(row, follow_up_episodes=90)
    assert data.followed_up(other) == other  # mb_off has no 90-episode trials: the row as declared


def test_an_inconclusive_row_that_already_has_its_planned_size_says_so_instead_of_asking_for_more(tmp_path):
    synthetic_export(tmp_path, {("tom", 0): -26.0, ("mb_off", 0): -28.0})  # a true difference at the margin
    row = verdicts.Comparison("x", "", verdicts.Arm("tom", 0), verdicts.Arm("mb_off", 0), "equivalence")
    [r] = verdicts.evaluate(verdicts.Results(tmp_path, "paper"), [row], n_resamples=500)
    assert r.verdict == "inconclusive"  # the interval straddles 2: neither equivalent nor shown to differ
    assert r.note.startswith("already has the size for 80% power at a true difference of 0: 5 seeds x 20 ep")
    rng = np.random.default_rng(1)
    noisy = [pd.DataFrame(rng.normal(0, 10, (5, 20)) + rng.normal(0, 10, (5, 1))) for _ in range(2)]
    assert not power.powered(stats.pair(*noisy), "equivalence", 2.0, 0.05, 0.8)  # this pilot needs more


def test_the_power_helper_sums_the_plans_of_the_rows_the_table_leaves_inconclusive(tmp_path, capsys):
    synthetic_export(tmp_path, {**S0, ("mb_on", 2000): -35.5}, seeds=3, episodes=2)  # a pilot too small to decide
    assert power.main(["--results", str(tmp_path), "--scale", "paper", "--inconclusive"]) == 0
    lines = capsys.readouterr().out.splitlines()
    planned = [ln.split("\t") for ln in lines if "\tpilot " in ln]
    data = verdicts.Results(tmp_path, "paper")
    open_rows = [r.comparison for r in verdicts.evaluate(data) if r.verdict == "inconclusive" and r.result]
    assert [p[1] for p in planned] == [c.label for c in open_rows] and len(open_rows) == 2  # the decided: gone
    found = [power.advise_on(data, c, data.paired(c)) for c in open_rows]
    assert [p[3] for p in planned] == [f.text for f in found] and all(f.hours > 0 for f in found)
    assert "7 seeds x 2 ep" in found[1].text  # mb_on: the fewest seeds, where more lose power again (df 1)
    missing = sum("\tno pilot: " in ln for ln in lines)  # the sweeps this export lacks (s0_ppo, simmods, ...)
    assert missing > 0 and lines[-1] == power.total(found + [None] * missing)
    assert lines[-1].endswith(f"; {missing} rows without one (beyond these bounds, one seed, no pilot, or an "
                              "unknown trial cost)")
    assert lines[-1].startswith(f"# in all: ~{sum(f.hours for f in found):.0f} trial-hours for the 2 rows")


def test_descriptives_show_a_row_as_the_table_decides_it_so_a_running_follow_up_stays_unseen(tmp_path):
    synthetic_export(tmp_path, {("tom", 0): -26.0, ("mb_off", 0): -29.0}, episodes=20)
    row = verdicts.Comparison("x", "tom beats mb_off", verdicts.Arm("tom", 0), verdicts.Arm("mb_off", 0),
                              follow_up="s0_seeds", follow_up_seeds=8)
    synthetic_export(tmp_path, {("tom", 0): -20.0, ("mb_off", 0): -29.0}, seeds=6, episodes=20, sweep="s0_seeds")
    text = describe.describe(verdicts.Results(tmp_path, "paper"), row)  # 6 of 8 seeds: the pilot is described
    assert text.startswith("x | tom beats mb_off\n") and "[s0_seeds]" not in text and "5 seeds x 20 episodes" in text
    synthetic_export(tmp_path, {("tom", 0): -20.0, ("mb_off", 0): -29.0}, seeds=8, episodes=20, sweep="s0_seeds")
    data = verdicts.Results(tmp_path, "paper")
    text = describe.describe(data, row)
    a, b = data.arm(verdicts.Arm("tom", 0, sweep="s0_seeds")), data.arm(verdicts.Arm("mb_off", 0, sweep="s0_seeds"))
    per_seed = (a - b).mean(axis=1)
    assert "(decided on its follow-up)" in text and "8 seeds x 20 episodes" in text
    assert f"mean reward {a.to_numpy().mean():.2f}, seed means sd {a.mean(axis=1).std():.2f}" in text
    assert f"a - b: {per_seed.mean():+.2f} on 8 x 20" in text
    assert f"median {per_seed.median():+.2f}, sd {per_seed.std():.2f}" in text and "a ahead on 8 of 8 seeds" in text
    missing = verdicts.Comparison("y", "mb_i", verdicts.Arm("mb_i", 0), verdicts.Arm("tom", 0))
    assert describe.describe(data, missing) == "y | mb_i\n  no descriptives: no trials of mb_i n=0 [s0]"


def test_describing_an_unknown_finding_is_a_one_line_error(tmp_path, capsys):
    assert describe.main(["--results", str(tmp_path), "--finding", "3", "Q"]) == 2
    assert capsys.readouterr().err == "analysis.describe: unknown finding Q; known: 1, 2, 3, 4, 5, 6, 7, U, S, O, H\n"


def test_a_deterministic_arm_is_paired_with_every_seed_of_the_other(tmp_path):
    synthetic_export(tmp_path, {("tom", 2000): -30.0})
    synthetic_export(tmp_path, {("oracle", 0): -25.0}, seeds=1)  # merged into the same export: one trial
    data = verdicts.Results(tmp_path, "paper")
    tom, oracle = verdicts.Arm("tom", 2000), verdicts.Arm("oracle", 0, deterministic=True)
    paired = data.paired(verdicts.Comparison("x", "", oracle, tom))
    assert paired.by_seed and paired.describe() == "5 x 20"  # the oracle's trial repeated for each of tom's seeds
    assert paired.effect == pytest.approx(data.arm(oracle).to_numpy().mean() - data.arm(tom).to_numpy().mean())
    [row] = verdicts.evaluate(data, [verdicts.Comparison("x", "", oracle, tom)], n_resamples=500)
    assert row.result.verdict == "reproduced" and row.result.test.startswith("t(")
    alone = data.paired(verdicts.Comparison("x", "", oracle, oracle))
    assert alone.seedless and alone.describe() == "1 x 20"
    with pytest.raises(ValueError, match="a deterministic arm has one trial, this one has 5"):
        data.arm(verdicts.Arm("tom", 2000, deterministic=True))
