"""The config checked once into typed settings: typed values for learners, sections as composed for cache keys."""

from __future__ import annotations

import dataclasses

import pytest
from helpers import composed

from hri_bench.planning.nested import PlannerConfig
from hri_bench.settings import TrialSettings
from hri_bench.trial import build_setup
from hri_bench.validation import ConfigError


def test_settings_are_typed_and_frozen():
    s = TrialSettings.from_config(composed("learner=tom", "n_samples=20", "seed=3", "data.isolation.n_samples=40"))
    assert (s.n_samples, s.seed, s.learner_name, s.data.isolation_samples) == (20, 3, "tom", 40)
    assert isinstance(s.planner, PlannerConfig) and isinstance(s.planner.starts, tuple)
    with pytest.raises(dataclasses.FrozenInstanceError):
        s.seed = 4


def test_a_transfer_trials_data_come_from_its_training_human():
    plain = TrialSettings.from_config(composed("human=myopic"))
    transfer = TrialSettings.from_config(composed("human=myopic", "+human@train_human=aggressive"))
    assert plain.data_human is plain.human and plain.data_human.name == "myopic"
    assert transfer.human.name == "myopic" and transfer.data_human.name == "aggressive"


def test_cache_keys_hash_the_sections_as_composed():
    """What determines a trained model is the config the user wrote, key for key (so caches and resume keys did
    not change when the typed settings came in), less the keys at their hash-neutral value (resume.HASH_NEUTRAL:
    the default planner.first_human_warm, which behaves as before the key existed)."""
    cfg = composed("learner=mb_off", "n_samples=30", "seed=2")
    spec = build_setup(cfg).base_spec()
    assert {k: spec[k] for k in ("scenario", "human", "data", "learner")} == {
        k: cfg[k] for k in ("scenario", "human", "data", "learner")}
    assert spec["planner"] == {k: v for k, v in cfg["planner"].items() if k != "first_human_warm"}
    assert (spec["n_samples"], spec["seed"]) == (30, 2)


def test_settings_do_not_share_the_callers_config():
    cfg = composed()
    s = TrialSettings.from_config(cfg)
    cfg["human"]["weights"]["car"] = 123.0
    assert s.human.config["weights"]["car"] != 123.0


@pytest.mark.parametrize("override, key", [("n_samples=-1", "n_samples"), ("planner.horizon=0", "planner.horizon"),
                                           ("data.isolation.n_samples=1.5", "data.isolation.n_samples")])
def test_a_bad_value_is_a_config_error_naming_its_key(override, key):
    with pytest.raises(ConfigError, match=key):
        TrialSettings.from_config(composed(override))


def test_a_planner_key_added_at_its_neutral_value_changes_no_trial_hash_or_cache_key():
    """planner.extra_start_screen came after the paper-scale trials, which pin it at null (sweeps/scale/paper.yaml):
    at null (resume.HASH_NEUTRAL) it is left out of the trial hash and of the planner section the caches hash, so
    every finished trial and cached model stays valid; any other value, the default 1.0 included, is a new trial."""
    import copy

    from hri_bench.resume import trial_hash

    cfg = composed("+sweep=s0", "scale=paper", "learner=tom", "n_samples=100", "seed=0")
    assert cfg["planner"]["extra_start_screen"] is None
    older = copy.deepcopy(cfg)
    del older["planner"]["extra_start_screen"]  # the config as it was before the key existed
    assert trial_hash(cfg) == trial_hash(older)
    assert TrialSettings.from_config(cfg).planner_config == TrialSettings.from_config(older).planner_config
    default = composed("learner=tom", "n_samples=100", "seed=0")
    assert default["planner"]["extra_start_screen"] == 1.0
    assert composed("+sweep=s0")["planner"]["extra_start_screen"] is None  # smoke: one start, nothing to screen
    screened = copy.deepcopy(cfg)
    screened["planner"]["extra_start_screen"] = 1.0
    assert trial_hash(screened) != trial_hash(cfg)
    assert TrialSettings.from_config(screened).planner_config["extra_start_screen"] == 1.0


def test_the_first_human_warm_start_is_hash_neutral_at_constant_velocity_and_a_new_trial_otherwise():
    """planner.first_human_warm came after every finished trial: at its default, constant_velocity (how episodes
    started before), trials and caches hash as without the key; `response` plans differently, so it is new."""
    import copy

    from hri_bench.resume import trial_hash

    cfg = composed("learner=tom", "n_samples=100", "seed=0")
    assert cfg["planner"]["first_human_warm"] == "constant_velocity"
    older = copy.deepcopy(cfg)
    del older["planner"]["first_human_warm"]
    assert trial_hash(cfg) == trial_hash(older)
    assert TrialSettings.from_config(cfg).planner_config == TrialSettings.from_config(older).planner_config
    steady = composed("learner=tom", "n_samples=100", "seed=0", "planner.first_human_warm=response")
    assert trial_hash(steady) != trial_hash(cfg)
    assert TrialSettings.from_config(steady).planner_config["first_human_warm"] == "response"


def test_a_committed_paper_trial_keeps_its_hash():
    """The hash a sweep composes today for a trial of the committed export is the one recorded there, so resume
    reuses it (a config key added without a neutral value would break this)."""
    import pandas as pd
    from helpers import ROOT

    from hri_bench.resume import trial_hash

    trials = pd.read_csv(ROOT / "results/paper/simmods/trials.csv")
    row = trials.query("learner == 'tom' and human == 'nonisotropic' and n_samples == 2000 and seed == 4").iloc[0]
    cfg = composed("+sweep=simmods", "human=nonisotropic", "learner=tom", "n_samples=2000", "seed=4", "scale=paper",
                   "planner.compile=true")  # as the study ran (the suite runs eager)
    assert trial_hash(cfg) == row["trial_hash"]
