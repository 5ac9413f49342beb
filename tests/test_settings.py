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
    not change when the typed settings came in)."""
    cfg = composed("learner=mb_off", "n_samples=30", "seed=2")
    spec = build_setup(cfg).base_spec()
    assert {k: spec[k] for k in ("scenario", "human", "planner", "data", "learner")} == {
        k: cfg[k] for k in ("scenario", "human", "planner", "data", "learner")}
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
