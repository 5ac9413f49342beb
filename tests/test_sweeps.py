"""Figure sweeps: composition at both scales, trial hashes, resume after a kill, failure isolation, submitit."""

from __future__ import annotations

import functools
import math
import os
import re
import signal
import sqlite3
import time
from pathlib import Path

import pytest
from helpers import ROOT, SWEEP_TRIAL, cli, cli_background, cli_here, composed, parents, trials, trials_so_far
from omegaconf import OmegaConf

from hri_bench.resume import failure_line, trial_hash, variant
from hri_bench.trial import run_name

SWEEPS = sorted(p.stem for p in (ROOT / "sweeps" / "sweep").glob("*.yaml"))
FAST = SWEEP_TRIAL


@pytest.fixture(autouse=True)
def _sweeps_on_search_path(monkeypatch):
    monkeypatch.setenv("HRI_BENCH_SWEEPS", str(ROOT / "sweeps"))  # what python -m hri_bench sets


@functools.cache
def swept(name: str, scale: str, *overrides: str) -> tuple[dict[str, str], dict]:
    """A sweep file's sweeper params at a scale, resolved (what Hydra's BasicSweeper expands), and its config."""
    cfg = composed(f"+sweep={name}", f"scale={scale}", *overrides, hydra=True)
    params = OmegaConf.to_container(cfg.hydra.sweeper.params, resolve=True)
    body = OmegaConf.to_container(OmegaConf.masked_copy(cfg, [k for k in cfg if k != "hydra"]), resolve=True)
    return {k: str(v) for k, v in params.items()}, body


def members(db: Path, parent: str) -> dict[str, str]:
    """trial hash -> run id recorded on a sweep's parent run."""
    with sqlite3.connect(db) as c:
        rows = c.execute("SELECT key, value FROM tags WHERE run_uuid = ? AND key LIKE 'trial.%'", (parent,))
        return {k[len("trial."):]: v for k, v in rows}


# --- composition --------------------------------------------------------------------------------------------

def test_there_is_a_sweep_per_figure_per_ablation_and_per_powered_follow_up():
    assert SWEEPS == ["ablation_horizon", "ablation_horizon_episodes", "ablation_offpolicy", "ablation_offpolicy_mb_off",
                      "ablation_starts",
                      "ablation_starts_episodes", "ablation_starts_mb_i", "ablation_starts_mb_i_gain",
                      "ablation_starts_mb_on", "aggressive", "s0", "s0_episodes", "s0_mb_off",
                      "s0_ppo", "s0_unbounded", "simmods", "simmods_bounded", "simmods_panicking", "simmods_seeds",
                      "transfer", "transfer_bounded", "transfer_episodes", "transfer_panicking_episodes"]


@pytest.mark.parametrize("scale", ["smoke", "paper"])
@pytest.mark.parametrize("name", SWEEPS)
def test_every_sweep_composes_and_names_existing_configs(name, scale):
    params, cfg = swept(name, scale)
    for group in ("learner", "human", "scenario"):
        for option in params.get(group, "").split(","):
            if option:
                assert (ROOT / "conf" / group / f"{option}.yaml").exists(), f"{name}: {group}={option}"
    assert cfg["scale"] == scale and cfg["n_test_episodes"] == (50 if scale == "paper" else 3)


def test_paper_scale_is_the_papers_design():
    (s0, paper), (ppo, _) = swept("s0", "paper"), swept("s0_ppo", "paper")
    assert set(s0["learner"].split(",")) == {"tom", "mb_off", "mb_on", "mb_i"} and s0["seed"] == "range(5)"
    sizes = [int(n) for n in s0["n_samples"].split(",")]
    assert min(sizes) == 0 and max(sizes) >= 1000 and sizes == sorted(sizes, reverse=True)  # longest trials first
    assert ppo["seed"] == "range(4)" and min(map(int, ppo["n_samples"].split(","))) >= 10 * 1000
    assert paper["planner"]["starts"] == composed()["planner"]["starts"]  # the smoke scale's shortcut is gone
    assert len(swept("simmods", "paper")[0]["human"].split(",")) == 7


def test_command_line_values_override_the_sweep_file():
    cfg = composed("+sweep=s0", "n_test_episodes=1", "learner=oracle")
    assert cfg["n_test_episodes"] == 1 and cfg["learner"]["name"] == "oracle"


def test_transfer_episodes_is_the_transfer_sweep_with_the_test_episodes_the_power_helper_asked_for():
    params, _ = swept("transfer_episodes", "paper")
    assert (params["learner"], params["human"], params["n_test_episodes"]) == ("mb_i", "blindspot_protective,default", "102")
    same = ["human=blindspot_protective", "learner=mb_i", "n_samples=2000", "n_test_episodes=102"]
    follow_up, transfer = (composed(f"+sweep={s}", *same) for s in ("transfer_episodes", "transfer"))
    assert trial_hash(follow_up) == trial_hash(transfer)  # the same trial, whichever sweep runs it
    assert trial_hash(follow_up) != trial_hash(composed("+sweep=transfer", *same[:3]))  # 50 episodes: another trial


def test_the_horizon_follow_up_is_the_oracle_trial_of_the_horizon_ablation_on_more_test_episodes():
    params, _ = swept("ablation_horizon_episodes", "paper")
    assert (params["learner"], params["planner.horizon"], params["seed"], params["n_test_episodes"]) == \
        ("oracle", "10,5", "0", "603")
    same = ["human=aggressive", "learner=oracle", "n_samples=0", "seed=0", "planner.horizon=10"]
    follow_up, pilot = (composed(f"+sweep={s}", *same, "n_test_episodes=50") for s in ("ablation_horizon_episodes",
                                                                                       "ablation_horizon"))
    assert follow_up["human"]["horizon"] == 10 and trial_hash(follow_up) == trial_hash(pilot)  # the same trial


def _followed_up_rows() -> list:
    from analysis.verdicts import COMPARISONS

    # transfer_episodes runs two of its three rows at sizes given on the command line (sweeps/README.md), not in
    # its file: those two are left out here
    return [c for c in COMPARISONS if c.follow_up and not (c.follow_up == "transfer_episodes" and
                                                            c.follow_up_episodes != 102)]


@pytest.mark.parametrize("row", _followed_up_rows(), ids=lambda c: f"{c.follow_up}:{c.a.learner}-{c.b.learner}")
def test_every_follow_up_sweep_runs_its_rows_arms_at_the_size_the_row_declares(row):
    params, cfg = swept(row.follow_up, "paper")
    pilot, pilot_cfg = swept(row.a.sweep, "paper")
    if row.follow_up_seeds:  # the row waits for all of them (Comparison.follow_up_seeds)
        assert params["seed"] == f"range({row.follow_up_seeds})"
    if row.follow_up_episodes:
        assert params["n_test_episodes"] == str(row.follow_up_episodes)
    arms = [row.a] if row.follow_up_b else [row.a, row.b]  # b runs in another follow-up (row O's n = 0 arm)
    for arm in arms:
        assert arm.learner in params["learner"].split(",")
        assert arm.human in params.get("human", cfg["human"]["name"]).split(",")
        if isinstance(arm.n_samples, int) and "n_samples" in params:
            assert str(arm.n_samples) in params["n_samples"].split(",")
    trained_on = [(c.get("train_human") or {}).get("name") for c in (cfg, pilot_cfg)]
    assert trained_on[0] == trained_on[1]  # transfer's: the default human
    for key in set(pilot) - {"seed", "learner", "n_samples", "human", "n_test_episodes"}:
        assert params[key] == pilot[key], key  # e.g. planner.starts: the pilot's planner


def test_the_simmods_seeds_follow_up_runs_nonisotropics_row_at_98_seeds_and_reuses_simmods_first_five():
    params, _ = swept("simmods_seeds", "paper")
    assert (params["human"], params["learner"], params["n_samples"], params["seed"]) == \
        ("nonisotropic", "mb_i,tom", "2000", "range(98)")
    assert list(params).index("seed") < list(params).index("learner")  # a seed's two arms run next to each other
    same = ["human=nonisotropic", "learner=tom", "n_samples=2000", "seed=4", "scale=paper"]
    follow_up = composed("+sweep=simmods_seeds", *same)
    assert follow_up["blind"] is True  # its lines show no results until the row is decided
    assert trial_hash(follow_up) == trial_hash(composed("+sweep=simmods", *same))  # blind is not a setting


def test_the_simmods_bounded_follow_up_runs_bounded_controls_first_row_at_78_seeds_and_329_episodes():
    params, _ = swept("simmods_bounded", "paper")
    assert (params["human"], params["learner"], params["n_samples"], params["seed"], params["n_test_episodes"]) == \
        ("bounded_controls", "mb_i,tom", "0", "range(78)", "329")
    assert list(params).index("seed") < list(params).index("learner")  # a seed's two arms run next to each other
    same = ["human=bounded_controls", "learner=tom", "n_samples=0", "seed=4", "scale=paper"]
    pilot = composed("+sweep=simmods", *same)
    assert trial_hash(composed("+sweep=simmods_bounded", *same, "n_test_episodes=50")) == trial_hash(pilot)
    assert trial_hash(composed("+sweep=simmods_bounded", *same, "n_test_episodes=329")) != trial_hash(pilot)
    from analysis.verdicts import COMPARISONS

    [row] = [c for c in COMPARISONS if c.follow_up == "simmods_bounded"]  # decided there only at its full size
    assert (row.a.learner, row.b.learner, row.a.n_samples, row.a.human, row.follow_up_seeds, row.follow_up_episodes) \
        == ("tom", "mb_i", 0, "bounded_controls", 78, 329)


def test_the_ablation_starts_mb_i_follow_up_runs_row_s_mb_i_against_tom_at_53_seeds_and_187_episodes():
    params, _ = swept("ablation_starts_mb_i", "paper")
    assert (params["human"], params["learner"], params["n_samples"], params["seed"], params["n_test_episodes"],
            params["planner.starts"]) == ("default", "mb_i,tom", "2000", "range(53)", "187", "[warm]")
    assert list(params).index("seed") < list(params).index("learner")  # a seed's two arms run next to each other
    same = ["learner=mb_i", "n_samples=2000", "seed=4", "scale=paper", "planner.starts=[warm]"]
    follow_up = composed("+sweep=ablation_starts_mb_i", *same, "n_test_episodes=50")
    assert follow_up["blind"] is True
    assert trial_hash(follow_up) == trial_hash(composed("+sweep=ablation_starts", *same))  # the pilot's trial at 50
    from analysis.verdicts import COMPARISONS

    [row] = [c for c in COMPARISONS if c.follow_up == "ablation_starts_mb_i"]  # decided there only at its full size
    assert (row.a.learner, row.b.learner, row.a.sweep, row.kind, row.follow_up_seeds, row.follow_up_episodes) \
        == ("mb_i", "tom", "ablation_starts", "equivalence", 53, 187)


def test_the_ablation_starts_mb_on_follow_up_runs_row_s_mb_on_at_209_seeds_and_reuses_the_pilots_first_five():
    params, _ = swept("ablation_starts_mb_on", "paper")
    assert (params["human"], params["learner"], params["n_samples"], params["seed"], params["planner.starts"]) == \
        ("default", "mb_on", "2000,0", "range(209)", "[warm]")
    assert list(params).index("seed") < list(params).index("n_samples")  # a seed's two arms run next to each other
    same = ["learner=mb_on", "n_samples=0", "seed=4", "scale=paper", "planner.starts=[warm]"]
    follow_up = composed("+sweep=ablation_starts_mb_on", *same)
    assert follow_up["blind"] is True and follow_up["n_test_episodes"] == 50
    assert trial_hash(follow_up) == trial_hash(composed("+sweep=ablation_starts", *same))  # the pilot's trial
    from analysis.verdicts import COMPARISONS

    [row] = [c for c in COMPARISONS if c.follow_up == "ablation_starts_mb_on"]  # decided there at all 209 seeds
    assert (row.a.learner, row.b.learner, row.a.sweep, row.kind, row.follow_up_seeds, row.follow_up_episodes) \
        == ("mb_on", "mb_on", "ablation_starts", "equivalence", 209, None)


def test_the_ablation_starts_mb_i_gain_follow_up_runs_row_s_mb_i_improves_at_121_seeds_and_200_episodes():
    params, _ = swept("ablation_starts_mb_i_gain", "paper")
    assert (params["human"], params["learner"], params["n_samples"], params["seed"], params["n_test_episodes"],
            params["planner.starts"]) == ("default", "mb_i", "2000,0", "range(121)", "200", "[warm]")
    assert list(params).index("seed") < list(params).index("n_samples")  # a seed's two arms run next to each other
    same = ["learner=mb_i", "n_samples=0", "seed=4", "scale=paper", "planner.starts=[warm]"]
    follow_up = composed("+sweep=ablation_starts_mb_i_gain", *same, "n_test_episodes=50")
    assert follow_up["blind"] is True
    assert trial_hash(follow_up) == trial_hash(composed("+sweep=ablation_starts", *same))  # the pilot's trial at 50
    from analysis.verdicts import COMPARISONS

    [row] = [c for c in COMPARISONS if c.follow_up == "ablation_starts_mb_i_gain"]
    assert (row.a.learner, row.a.n_samples, row.b.learner, row.b.n_samples, row.a.sweep, row.kind) == \
        ("mb_i", "max", "mb_i", 0, "ablation_starts", "superiority")
    assert (row.follow_up_seeds, row.follow_up_episodes) == (121, 200)


def test_the_simmods_panicking_follow_up_runs_finding_6s_panicking_row_at_n_0_with_1195_seeds():
    params, _ = swept("simmods_panicking", "paper")
    assert (params["human"], params["learner"], params["n_samples"], params["seed"]) == \
        ("panicking", "mb_i,tom", "0", "range(1195)")
    assert list(params).index("seed") < list(params).index("learner")  # a seed's two arms run next to each other
    same = ["human=panicking", "learner=mb_i", "n_samples=0", "seed=4", "scale=paper"]
    follow_up = composed("+sweep=simmods_panicking", *same)
    assert follow_up["blind"] is True and follow_up["n_test_episodes"] == 50
    assert trial_hash(follow_up) == trial_hash(composed("+sweep=simmods", *same))  # seeds 0-4: simmods' trials
    from analysis.verdicts import COMPARISONS

    [row] = [c for c in COMPARISONS if c.follow_up == "simmods_panicking"]  # decided there at all 1195 seeds
    assert (row.finding, row.a.learner, row.b.learner, row.a.n_samples, row.a.human, row.follow_up_seeds,
            row.follow_up_episodes) == ("6", "tom", "mb_i", 0, "panicking", 1195, None)


def test_the_transfer_panicking_follow_up_runs_finding_7s_panicking_row_at_5551_episodes():
    params, _ = swept("transfer_panicking_episodes", "paper")
    assert (params["human"], params["learner"], params["n_samples"], params["seed"], params["n_test_episodes"]) == \
        ("panicking", "tom,mb_i", "2000", "range(5)", "5551")
    assert list(params).index("seed") < list(params).index("learner")  # a seed's two arms run next to each other
    same = ["human=panicking", "learner=tom", "n_samples=2000", "seed=4", "scale=paper"]
    follow_up = composed("+sweep=transfer_panicking_episodes", *same, "n_test_episodes=50")
    assert follow_up["blind"] is True and follow_up["train_human"]["name"] == "default"  # the s0 models
    assert trial_hash(follow_up) == trial_hash(composed("+sweep=transfer", *same))  # the pilot's trial at 50
    from analysis.verdicts import COMPARISONS

    [row] = [c for c in COMPARISONS if c.follow_up == "transfer_panicking_episodes"]
    assert (row.finding, row.a.learner, row.b.learner, row.a.human, row.a.train_human, row.a.sweep) == \
        ("7", "tom", "mb_i", "panicking", "default", "transfer")
    assert (row.follow_up_seeds, row.follow_up_episodes) == (None, 5551)


def test_the_transfer_bounded_follow_up_runs_finding_7s_bounded_controls_row_at_102_seeds_and_226_episodes():
    params, _ = swept("transfer_bounded", "paper")
    assert (params["human"], params["learner"], params["n_samples"], params["seed"], params["n_test_episodes"]) == \
        ("bounded_controls", "tom,mb_i", "2000", "range(102)", "226")
    assert list(params).index("seed") < list(params).index("learner")  # a seed's two arms run next to each other
    same = ["human=bounded_controls", "learner=mb_i", "n_samples=2000", "seed=4", "scale=paper"]
    follow_up = composed("+sweep=transfer_bounded", *same, "n_test_episodes=50")
    assert follow_up["blind"] is True and follow_up["train_human"]["name"] == "default"  # the s0 models
    assert trial_hash(follow_up) == trial_hash(composed("+sweep=transfer", *same))  # the pilot's trial at 50
    from analysis.verdicts import COMPARISONS

    [row] = [c for c in COMPARISONS if c.follow_up == "transfer_bounded"]  # decided there only at its full size
    assert (row.finding, row.a.learner, row.b.learner, row.a.human, row.a.train_human, row.a.sweep) == \
        ("7", "tom", "mb_i", "bounded_controls", "default", "transfer")
    assert (row.follow_up_seeds, row.follow_up_episodes) == (102, 226)


def test_finding_3s_mb_off_follow_up_and_row_os_share_the_n_0_arm_at_254_seeds_and_157_episodes():
    wide, _ = swept("s0_mb_off", "paper")
    mild, _ = swept("ablation_offpolicy_mb_off", "paper")
    assert (wide["learner"], wide["n_samples"], wide["seed"], wide["n_test_episodes"], wide["human"]) \
        == ("mb_off", "2000,0", "range(254)", "157", "default")
    assert (mild["learner"], mild["n_samples"], mild["seed"], mild["n_test_episodes"]) \
        == ("mb_off", "2000", "range(254)", "157")  # the mild arm only: its n = 0 baseline is s0_mb_off's
    assert mild["data.off_policy.relative_y"] == swept("ablation_offpolicy", "paper")[0]["data.off_policy.relative_y"]
    for params in (wide, mild):
        assert list(params).index("seed") < list(params).index("learner")  # a seed's arms run next to each other
    same = ["learner=mb_off", "n_samples=2000", "seed=4", "scale=paper", "n_test_episodes=50"]
    follow_up = composed("+sweep=s0_mb_off", *same)
    assert follow_up["blind"] is True
    assert trial_hash(follow_up) == trial_hash(composed("+sweep=s0", *same))  # the pilot's trial at 50 episodes
    mild_cfg = composed("+sweep=ablation_offpolicy_mb_off", *same, "data.off_policy.relative_y=[-0.3,0.0]")
    assert trial_hash(mild_cfg) == trial_hash(composed("+sweep=ablation_offpolicy", *same,
                                                       "data.off_policy.relative_y=[-0.3,0.0]"))
    from analysis.verdicts import COMPARISONS

    [f3] = [c for c in COMPARISONS if c.follow_up == "s0_mb_off"]
    [o] = [c for c in COMPARISONS if c.follow_up == "ablation_offpolicy_mb_off"]
    assert (f3.finding, f3.kind, f3.a.sweep, f3.follow_up_seeds, f3.follow_up_episodes) \
        == ("3", "equivalence", "s0", 254, 157)
    assert (o.finding, o.a.sweep, o.b.sweep, o.follow_up_b) == ("O", "ablation_offpolicy", "s0", "s0_mb_off")
    assert (o.follow_up_seeds, o.follow_up_episodes) == (f3.follow_up_seeds, f3.follow_up_episodes)
    assert o.b == f3.b  # the same arm: mb_off n = 0 on s0's seeds


def test_every_follow_up_row_names_a_size_its_sweep_file_runs():
    from analysis.verdicts import COMPARISONS

    followed = [c for c in COMPARISONS if c.follow_up]
    assert len(followed) >= 6
    for c, sweep in [(row, s) for row in followed for s in {row.follow_up, row.follow_up_b or row.follow_up}]:
        params, _ = swept(sweep, "paper")
        text = (ROOT / "sweeps" / "sweep" / f"{sweep}.yaml").read_text()
        if c.follow_up_seeds:  # its design runs exactly that many seeds
            assert params["seed"] == f"range({c.follow_up_seeds})", c.label
        if c.follow_up_episodes:  # its design, or one of its commands, runs that many test episodes
            assert params["n_test_episodes"] == str(c.follow_up_episodes) or \
                f"n_test_episodes={c.follow_up_episodes}" in text, c.label


def test_transfer_trains_against_the_default_human_and_shares_s0s_trials():
    transfer = composed("+sweep=transfer", "human=myopic", "learner=tom", "n_samples=200")
    assert transfer["train_human"] == composed()["human"] and transfer["human"]["name"] == "myopic"
    assert composed()["train_human"] is None
    # Evaluated on the default human, a transfer trial is the s0 trial: a resumed sweep reuses it.
    same = [f"+sweep={s}" for s in ("transfer", "s0")]
    a, b = (composed(s, "human=default", "learner=tom", "n_samples=200") for s in same)
    assert trial_hash(a) == trial_hash(b)
    assert trial_hash(a) != trial_hash(transfer)


def test_the_horizon_ablation_moves_the_humans_horizon_with_the_robots_and_shares_the_aggressive_sweeps_trials():
    long = composed("+sweep=ablation_horizon", "human=aggressive", "planner.horizon=10")
    assert long["human"]["horizon"] == long["planner"]["horizon"] == 10
    # Its horizon-5 tom trials are the aggressive sweep's at the same size and seed: a resumed sweep reuses them.
    same = ("learner=tom", "n_samples=2000", "scale=paper", "human=aggressive")
    a = composed("+sweep=ablation_horizon", "planner.horizon=5", *same)
    assert trial_hash(a) == trial_hash(composed("+sweep=aggressive", *same))
    assert trial_hash(a) != trial_hash(composed("+sweep=ablation_horizon", "planner.horizon=10", *same))


def test_trial_hash_ignores_what_changes_no_result():
    base = composed("learner=oracle")
    moved = composed("learner=oracle", "tracking.uri=sqlite:////tmp/elsewhere.db", "progress=true",
                     "cache_dir=null", "torch_threads=2", "resume=false", "resume_export=/elsewhere")
    assert trial_hash(base) == trial_hash(moved)
    assert trial_hash(base) != trial_hash(composed("learner=oracle", "seed=1"))
    assert trial_hash(base) != trial_hash(composed("learner=oracle", "n_test_episodes=49"))


# --- running sweeps -----------------------------------------------------------------------------------------

@pytest.mark.e2e
def test_a_killed_sweep_resumes_without_rerunning_finished_trials(tmp_path, monkeypatch, capfd):
    db = tmp_path / "mlflow.db"
    args = ["-m", *FAST, "seed=range(4)", "hydra.launcher.n_jobs=1"]  # one at a time: a kill always lands mid-sweep
    proc = cli_background(*args, cwd=tmp_path)
    deadline = time.monotonic() + 400
    while not any(status == "FINISHED" for _, status, _, _ in trials_so_far(db)):
        assert proc.poll() is None and time.monotonic() < deadline, (tmp_path / "background.log").read_text()[-3000:]
        time.sleep(0.1)
    os.killpg(proc.pid, signal.SIGKILL)  # the launcher (and any joblib workers), mid-sweep
    proc.wait()
    first = trials(db)
    done = {h: run for run, status, h, _ in first if status == "FINISHED"}
    assert 1 <= len(done) < 4, f"the kill came too late to test anything: {len(done)} finished"

    res = cli_here(*args, cwd=tmp_path, monkeypatch=monkeypatch, capfd=capfd)  # the resume
    assert res.returncode == 0, res.stderr[-3000:]
    (parent, status) = parents(db)[-1]
    assert status == "FINISHED"
    trial_of = members(db, parent)
    assert len(trial_of) == 4  # all four trials, run now or earlier
    assert all(trial_of[h] == run for h, run in done.items())  # finished ones were skipped, not re-run
    finished = [h for _, status, h, _ in trials(db) if status == "FINISHED"]
    assert sorted(finished) == sorted(trial_of)  # exactly one FINISHED run per trial, none missing
    rerun = [run for run, _, _, p in trials(db) if p == parent]
    assert len(rerun) == 4 - len(done)
    assert f"{4 - len(done)} trials finished, {len(done)} skipped" in res.stderr


def test_a_blind_trial_shows_its_wall_time_only_and_returns_no_result_to_the_launcher(capsys):
    from hri_bench.__main__ import _summary

    s = {"test_reward": -23.5, "merge_front_rate": 0.8, "collisions": 0.0, "offroad": 0.0, "wall_time": 12.0}
    assert _summary("tom | default", s) == -23.5
    assert "test_reward -23.500 merge_front 0.80" in capsys.readouterr().out
    # a launcher may keep the return value on disk (submitit: a result pickle beside the job's logs)
    assert math.isnan(_summary("tom | default", s, blind=True))
    assert capsys.readouterr().out == "tom | default: wall 12.0s\n"


@pytest.mark.e2e
def test_a_sweep_continues_on_a_new_machine_from_the_committed_export(tmp_path, monkeypatch, capfd):
    from analysis import export

    old, new, results = tmp_path / "old", tmp_path / "new", tmp_path / "results"
    old.mkdir(), new.mkdir()
    sweep = ["-m", "+sweep=s0", *FAST, "hydra.launcher.n_jobs=1"]
    assert cli_here(*sweep, "seed=0,1", cwd=old, monkeypatch=monkeypatch, capfd=capfd).returncode == 0
    assert export.main(["--tracking-uri", f"sqlite:///{old / 'mlflow.db'}", "--out", str(results)]) == 0
    exported = {h for _, _, h, _ in trials(old / "mlflow.db")}

    # The old machine is gone; the new one has the committed export and an empty store.
    # Blind, as a follow-up that is decided only once complete: its lines show no trial's results.
    res = cli_here(*sweep, "seed=0,1,2", f"resume_export={results}", "blind=true", cwd=new, monkeypatch=monkeypatch,
                   capfd=capfd)
    assert res.returncode == 0, res.stderr[-3000:]
    ran = trials(new / "mlflow.db")
    assert len(ran) == 1 and ran[0][2] not in exported  # only seed 2 ran
    assert res.stdout.count("skipped") == 2 and str(results) in res.stdout
    assert "test_reward" not in res.stdout and re.search(r"seed=2.*: wall \d", res.stdout)
    assert "1 trials finished, 2 skipped (already finished)" in res.stderr
    assert parents(new / "mlflow.db")[-1][1] == "FINISHED"


@pytest.mark.e2e
def test_failing_trials_are_reported_and_do_not_stop_the_others(tmp_path, monkeypatch, capfd):
    # Two ways a trial fails at run time: a weight that passes validation (finite) but overflows the human's
    # reward, so that its best response diverges; and a bad value, which in a sweep fails only its own trial.
    res = cli_here("-m", *FAST, "human.weights.progress=35,1e+300", "n_test_episodes=1,0", "hydra.launcher.n_jobs=1",
                   cwd=tmp_path, monkeypatch=monkeypatch, capfd=capfd)  # test_app's sweep test covers parallel workers
    assert res.returncode != 0
    db = tmp_path / "mlflow.db"
    assert sorted(s for _, s, _, _ in trials(db)) == ["FAILED", "FAILED", "FAILED", "FINISHED"]
    lines = [ln for ln in res.stderr.splitlines() if ln.startswith("hri_bench: trial failed:")]
    assert len(lines) == 3 and all("constant_velocity | default | n=0 | seed=0 [" in ln for ln in lines)
    heads_errors = [ln.split("]: ", 1) for ln in lines]  # "<trial> [<overrides>]: <error>"
    named = {frozenset(head.split(" [", 1)[1].split()): error for head, error in heads_errors}
    [diverged] = [e for o, e in named.items() if {"human.weights.progress=1e+300", "n_test_episodes=1"} <= o]
    assert diverged.startswith("PlannerDivergedError: best response diverged")
    bad = [e for o, e in named.items() if "n_test_episodes=0" in o]
    assert len(bad) == 2 and all("n_test_episodes must be an integer >= 1, got 0" in e for e in bad)
    assert "1 trials finished, 0 skipped (already finished), 3 failed" in res.stderr
    assert re.search(r"Done\s+4 out of\s+4", res.stderr)  # joblib's progress lines
    assert parents(db)[-1][1] == "FAILED"


@pytest.mark.e2e
@pytest.mark.slow
def test_submitit_local_launcher_runs_a_sweep(tmp_path):
    pytest.importorskip("hydra_plugins.hydra_submitit_launcher", reason="pip install -e '.[slurm]'")
    res = cli("-m", "hydra/launcher=submitit_local", *FAST, "seed=0,1", cwd=tmp_path, timeout=900)
    assert res.returncode == 0, res.stderr[-3000:]
    db = tmp_path / "mlflow.db"
    [(parent, status)] = parents(db)
    assert status == "FINISHED"
    assert sorted((s, p) for _, s, _, p in trials(db)) == [("FINISHED", parent)] * 2


def test_the_arms_of_an_ablation_get_run_names_that_tell_them_apart():
    overrides = ["+sweep=ablation_horizon", "scale=paper", "human=aggressive", "planner.horizon=5", "learner=tom",
                 "n_samples=2000", "seed=3", "tracking.uri=sqlite:///x.db", "cache_dir=/tmp/c"]
    assert variant(overrides) == ["planner.horizon=5"]  # identity keys are in the name already, paths are not trial settings
    cfg = composed(*overrides[2:7])
    name = run_name(cfg, variant(overrides))
    assert name == "tom | aggressive | n=2000 | seed=3 | planner.horizon=5"
    assert run_name(composed(*overrides[2:3], "planner.horizon=10", *overrides[4:7]),
                    variant(["planner.horizon=10"])) != name
    # a deletion keeps its ~, a group's name is in the run name already, a list value stays one part
    assert variant(["~planner.starts", "learner.name=tom", "+planner.starts=[warm, left]", "n_test_episodes=3"]) == [
        "~planner.starts", "planner.starts=[warm, left]", "n_test_episodes=3"]
    # a failure line shows the overrides in brackets, so the name does not repeat them
    line = failure_line(name, "human=aggressive planner.horizon=5 learner=tom n_samples=2000 seed=3", "boom")
    assert line == ("hri_bench: trial failed: tom | aggressive | n=2000 | seed=3 "
                    "[human=aggressive planner.horizon=5 learner=tom n_samples=2000 seed=3]: boom")
    spaced = failure_line("tom | default | n=0 | seed=0 | planner.starts=[warm, left]", "planner.starts=[warm, left]", "x")
    assert spaced == "hri_bench: trial failed: tom | default | n=0 | seed=0 [planner.starts=[warm, left]]: x"
