"""Analysis: MLflow runs -> DataFrame -> figures, on synthetic trials (no sweep is run here)."""

from __future__ import annotations

import math
import sqlite3
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from helpers import start_smoke_sweep
from omegaconf import OmegaConf

from analysis import figures, panels, runner, style
from analysis.__main__ import main as analysis_main
from analysis.runs import SweepRuns, tidy
from analysis.stats import summarize
from analysis.trajectories import TrialEpisodes
from hri_bench.world.scenario import Scenario

ROOT = Path(__file__).resolve().parents[1]
SCENARIO_CFG = OmegaConf.to_container(OmegaConf.load(ROOT / "conf" / "scenario" / "merge.yaml"))
SCENARIO = Scenario.from_config(SCENARIO_CFG)


def synthetic_trials(learners=("tom", "mb_i", "mb_n"), humans=("default",), sizes=(0, 100, 200), seeds=5,
                     train_human="default", episodes=4) -> pd.DataFrame:
    """A row per trial as analysis.runs.load_sweep returns them; the reward grows with n_samples for ToM."""
    rng = np.random.default_rng(0)
    rows = []
    for h in humans:
        for i, learner in enumerate(learners):
            for n in sizes:
                for seed in range(seeds):
                    rewards = -40 + i + n / 50 * (learner == "tom") + rng.normal() + rng.normal(0, 2, episodes)
                    rows.append({"run_id": f"{learner}-{h}-{n}-{seed}", "status": "FINISHED", "learner": learner,
                                 "human": h, "train_human": train_human, "scenario": "merge", "n_samples": n,
                                 "seed": seed, "test_reward": rewards.mean(), "merge_front_rate": rng.uniform(),
                                 "episode_rewards": tuple(rewards)})
    return pd.DataFrame(rows)


def synthetic_episodes(run_id: str, n: int = 3, steps: int = 20, horizon: int = 5) -> TrialEpisodes:
    """Episodes in which the robot drifts into the left lane ahead of a human driving straight up it."""
    t = np.linspace(0, 1, steps + 1)
    robot = np.zeros((n, steps + 1, 4))
    robot[..., 0], robot[..., 1], robot[..., 2], robot[..., 3] = -0.13 * t, 0.8 * t, 0.8, math.pi / 2
    human = np.zeros((n, steps + 1, 4))
    human[..., 0], human[..., 1], human[..., 2], human[..., 3] = -0.13, -0.1 + 0.9 * t, 0.9, math.pi / 2
    trucks = np.zeros((n, steps + 1, 2, 3))
    trucks[..., 0], trucks[..., 1] = [0.0, 0.13], 0.5 + 0.5 * t[:, None]
    predicted = np.zeros((n, steps, horizon, 2))
    predicted[..., 0] = -0.5  # the robot expects the human to brake
    arrays = {"robot": robot, "human": human, "trucks": trucks, "rewards": np.full((n, steps), -1.0),
              "predicted_H": predicted}
    return TrialEpisodes(SCENARIO, arrays)


# --- statistics -----------------------------------------------------------------------------------------------

def test_summarize_gives_mean_and_ci_over_seeds_and_episodes_per_group():
    table = summarize(synthetic_trials(), ["learner", "n_samples"])
    assert len(table) == 3 * 3 and set(table["seeds"]) == {5} and set(table["episodes"]) == {4}
    assert (table["ci_low"] < table["mean"]).all() and (table["mean"] < table["ci_high"]).all()
    tom = table[table["learner"] == "tom"].sort_values("n_samples")["mean"].to_numpy()
    assert tom[-1] - tom[0] == pytest.approx(4.0, abs=1.5)
    with pytest.raises(KeyError, match="no column 'reward'"):
        summarize(synthetic_trials(), ["learner"], value="reward")


def test_one_seed_gives_a_mean_but_no_interval():
    table = summarize(synthetic_trials(("tom",), sizes=(0,), seeds=1), ["learner"])
    assert table["seeds"].tolist() == [1] and np.isfinite(table["mean"]).all()
    assert table[["ci_low", "ci_high"]].isna().all().all()


def test_two_trials_of_one_seed_in_a_group_are_an_error_naming_the_key_they_differ_in():
    one = synthetic_trials(("tom",), sizes=(0,), seeds=2)
    longer = one.assign(**{"params.planner.horizon": "10"})
    frame = pd.concat([one.assign(**{"params.planner.horizon": "5"}), longer], ignore_index=True)
    with pytest.raises(ValueError, match=r"more than one trial per seed .*params\.planner\.horizon"):
        summarize(frame, ["learner", "n_samples"])
    assert summarize(frame, ["learner", "n_samples", "params.planner.horizon"])["seeds"].tolist() == [2, 2]


def test_a_curve_draws_no_band_from_one_seed_and_says_so():
    import matplotlib.pyplot as plt

    from analysis import curves

    for seeds, note in ((1, ["one seed: no interval"]), (5, [])):
        fig, ax = plt.subplots()
        curves.reward_curve(ax, synthetic_trials(("tom", "mb_i"), seeds=seeds))
        bands = [p for c in ax.collections for p in c.get_paths() if len(p.vertices)]
        assert [t.get_text() for t in ax.texts] == note
        assert len(bands) == (0 if seeds == 1 else 2)  # one band per learner
        plt.close(fig)


def test_tidy_turns_mlflow_columns_into_a_row_per_trial():
    raw = pd.DataFrame({"run_id": ["a", "b"], "status": ["FINISHED", "FAILED"], "tags.learner": ["tom", "mb_i"],
                        "tags.human": ["default"] * 2, "tags.n_samples": ["200", "0"], "tags.seed": ["1", "0"],
                        "metrics.test_reward": [-30.0, -40.0], "params.seed": ["1", "0"]})
    frame = tidy(raw)
    assert list(frame.columns[:4]) == ["run_id", "status", "learner", "human"]
    assert frame["n_samples"].tolist() == [200, 0] and frame["seed"].dtype.kind == "i"
    assert frame["test_reward"].tolist() == [-30.0, -40.0] and "params.seed" not in frame
    assert frame["train_human"].isna().all()  # runs from before train_human was tagged


# --- figures --------------------------------------------------------------------------------------------------

@pytest.mark.parametrize("name, frame", [
    ("s0", pd.concat([synthetic_trials(("tom", "mb_off", "mb_on", "mb_i")),
                      synthetic_trials(("ppo",), sizes=(10_000, 100_000), seeds=4)])),
    ("s0_unbounded", synthetic_trials(("tom", "mb_i"))),
    ("simmods", synthetic_trials(humans=("myopic", "nonisotropic", "panicking"))),
    ("aggressive", synthetic_trials(("tom", "mb_i"), humans=("aggressive",))),
    ("transfer", synthetic_trials(("tom", "mb_i"), humans=("default", "myopic", "aggressive"), sizes=(2000,))),
])
def test_each_figure_plots_every_groups_mean_reward_and_is_written_as_png_and_pdf(tmp_path, monkeypatch, name, frame):
    drawn = []
    save = style.save
    monkeypatch.setattr(style, "save", lambda fig, out, stem: drawn.append(fig) or save(fig, out, stem))
    paths = figures.FIGURES[name].load().draw(frame, tmp_path, synthetic_episodes)
    assert [p.name for p in paths] == [f"{name}.png", f"{name}.pdf"] and all(p.stat().st_size > 0 for p in paths)
    [fig] = drawn
    plotted = {round(float(y), 9) for ax in fig.axes for line in ax.get_lines() for y in line.get_ydata()}
    shown = frame if name != "transfer" else frame[frame["n_samples"] == frame.groupby("learner")["n_samples"]
                                                   .transform("max")]  # transfer: each learner's largest size
    means = shown.groupby(["human", "learner", "n_samples"])["test_reward"].mean()  # 4 episodes per trial each
    assert {round(m, 9) for m in means} <= plotted, f"{name}: a group's mean reward is not drawn"
    if name in ("s0", "aggressive"):  # a trajectory panel per learner: the robot and the human, and a title
        trajectory_panels = [ax for ax in fig.axes if ", n=" in ax.get_title() and len(ax.get_lines()) >= 2]
        assert len(trajectory_panels) == frame["learner"].nunique()


def test_a_figure_without_trials_is_an_error_naming_it(tmp_path):
    with pytest.raises(ValueError, match="figure simmods: no finished trials"):
        figures.FIGURES["simmods"].load().draw(synthetic_trials().iloc[:0], tmp_path)


def test_trajectory_panels_show_each_learners_largest_sample_size_and_first_seed():
    reps = panels.representatives(synthetic_trials(("mb_i", "tom")))
    assert reps["learner"].tolist() == ["tom", "mb_i"]  # the paper's order
    assert reps["n_samples"].tolist() == [200, 200] and reps["seed"].tolist() == [0, 0]


# --- which sweeps run -------------------------------------------------------------------------------------------

def test_figures_name_their_sweeps_and_transfer_runs_after_s0():
    assert list(figures.FIGURES) == ["s0", "s0_unbounded", "mods", "simmods", "aggressive", "transfer"]
    assert figures.sweeps_of(figures.select(["transfer", "s0"])) == ["s0", "s0_ppo", "transfer"]
    assert all((ROOT / "sweeps" / "sweep" / f"{s}.yaml").exists() for s in figures.SWEEP_ORDER)
    with pytest.raises(ValueError, match="unknown figure.*nope; known: s0"):
        figures.select(["nope"])


def test_a_sweep_runs_again_unless_its_last_run_finished_with_the_same_overrides():
    done = SweepRuns("s0", "smoke", "p", "FINISHED", ["+sweep=s0", "scale=smoke", "tracking.uri=x", "seed=0"])
    assert not runner.needs_run(done, ["seed=0"])
    assert runner.needs_run(done, ["seed=1"])
    assert runner.needs_run(SweepRuns("s0", "smoke", "p", "FAILED", done.overrides), ["seed=0"])
    assert runner.needs_run(SweepRuns("s0", "smoke"), [])  # never ran
    cmd = runner.command("s0", "paper", "sqlite:////tmp/x.db", "exp", ["seed=0"])
    assert cmd[1:] == ["-m", "hri_bench", "-m", "+sweep=s0", "scale=paper", "tracking.uri=sqlite:////tmp/x.db",
                       "tracking.experiment=exp", "seed=0"]


# --- from the store -------------------------------------------------------------------------------------------

def _store_a_sweep(uri: str) -> str:
    """A finished s0 sweep of two trials, logged as __main__ and the callback log them; returns the parent id."""
    from hri_bench import tracking

    parent = start_smoke_sweep(uri)
    for learner, reward in (("tom", -30.0), ("mb_i", -35.0)):
        tags = {"trial_hash": learner, "learner": learner, "human": "default", "train_human": "default",
                "scenario": "merge", "n_samples": "200", "seed": "0", "sweep": "s0", "scale": "smoke"}
        with tracking.trial_run(uri, "hri_bench", f"{learner} | default | n=200 | seed=0", tags, parent) as log:
            tracking.note_trial(uri, parent, learner, log.run_id)
            log.metrics({"test_reward": reward})
            log.dict({"reward": [reward - 1.0, reward, reward + 1.0]}, "episodes.json")
            log.npz(synthetic_episodes(learner).arrays, "trajectories.npz")
            log.text(OmegaConf.to_yaml({"scenario": SCENARIO_CFG}), "config.yaml")
    tracking.end_parent(uri, parent)
    return parent


def test_figures_are_drawn_from_the_store_and_logged_to_the_sweeps_parent_run(tmp_path, capsys):
    uri = f"sqlite:///{tmp_path / 'mlflow.db'}"
    parent = _store_a_sweep(uri)
    out = tmp_path / "figures"
    code = analysis_main(["--no-run", "--figures", "s0,aggressive", "--tracking-uri", uri, "--out", str(out),
                          "--results", str(tmp_path / "results")])
    err = capsys.readouterr().err
    assert code == 1  # the aggressive sweep never ran: an error naming the figure, after s0 was drawn
    assert "sweep s0_ppo (smoke) is not in the store" in err
    assert "analysis: error: figure aggressive: ValueError: figure aggressive: no finished trials" in err
    assert {p.name for p in out.iterdir()} == {"s0.png", "s0.pdf", "s0.csv"}
    table = pd.read_csv(out / "s0.csv")
    assert table.set_index("learner")["mean"].to_dict() == {"mb_i": -35.0, "tom": -30.0}
    logged = {p.name for p in (tmp_path / "mlartifacts").rglob("*") if p.parent.name == "figures" and parent in p.parts}
    assert logged == {"s0.png", "s0.pdf", "s0.csv"}
    with sqlite3.connect(tmp_path / "mlflow.db") as c:
        assert c.execute("SELECT status FROM runs WHERE run_uuid = ?", (parent,)).fetchone() == ("FINISHED",)


def test_an_unknown_figure_is_a_one_line_error(capsys):
    assert analysis_main(["--figures", "s1"]) == 2
    assert capsys.readouterr().err.strip() == "analysis: error: unknown figure(s) s1; known: s0, s0_unbounded, mods, " \
                                              "simmods, aggressive, transfer"
