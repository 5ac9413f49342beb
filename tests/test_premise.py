"""The paper's premise on the full test set (slow: run by `make bench` / `pytest -m slow`)."""

from __future__ import annotations

from pathlib import Path

import pytest
from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf

from hri_bench.trial import run_trial

ROOT = Path(__file__).resolve().parents[1]


def trial(learner: str):
    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        cfg = compose("config", overrides=[f"learner={learner}", "n_test_episodes=50"])
    return run_trial(OmegaConf.to_container(cfg, resolve=True))


@pytest.mark.e2e
@pytest.mark.slow
def test_oracle_merges_in_front_by_influence_and_the_baseline_does_not():
    """Oracle: mostly ends ahead of the human in the left lane, the human slowing; no crash, offroad or
    reversing. Constant velocity: merges in front far less often, with a lower mean reward."""
    oracle, cv = trial("oracle"), trial("constant_velocity")
    o, c = oracle.summary, cv.summary
    for name, r in (("oracle", o), ("constant_velocity", c)):
        print(f"\n{name}: " + ", ".join(f"{k} {v:.3f}" for k, v in r.items()))
    assert o["merge_front_rate"] > 0.5
    assert c["merge_front_rate"] < o["merge_front_rate"] - 0.2
    assert o["test_reward"] > c["test_reward"]
    m = oracle.measures
    front = m["merged_front"]
    assert (m["human_speed_min"][front] < m["human_speed_start"][front] - 0.02).mean() > 0.5  # the human yields
    for s in (o, c):
        assert s["collisions"] == 0 and s["offroad"] == 0 and s["reversed"] == 0
