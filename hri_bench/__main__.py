"""`python -m hri_bench [overrides]`: one trial; `-m` sweeps trials in parallel (joblib launcher).

Examples:
    python -m hri_bench learner=constant_velocity seed=3
    python -m hri_bench -m learner=oracle,constant_velocity seed=0,1
    python -m hri_bench -m +sweep=s0 scale=paper      # a figure's sweep (sweeps/sweep/s0.yaml)
    python -m hri_bench --cfg job                     # print the composed config

In a sweep every trial is a child run of the sweep's parent run (hri_bench/callbacks.py). With
`resume=true` (the default) a trial whose hash (hri_bench/resume.py) matches a FINISHED run is skipped
and returns that run's test reward, so re-running an interrupted sweep runs only the missing and failed
trials. A trial that raises is a FAILED run with its error; the other trials go on.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path
from typing import Any

import hydra
from hydra.core.hydra_config import HydraConfig
from hydra.types import RunMode
from omegaconf import DictConfig, OmegaConf

ROOT = Path(__file__).resolve().parent.parent
CONF = str(ROOT / "conf")
os.environ.setdefault("HRI_BENCH_SWEEPS", str(ROOT / "sweeps"))  # conf/config.yaml's hydra.searchpath


def _fail_single_run(message: str, code: int) -> None:
    """A single run ends with one line on stderr; in a sweep the error goes to Hydra (the job fails)."""
    if HydraConfig.get().mode == RunMode.RUN:
        print(f"hri_bench: error: {message}", file=sys.stderr)
        sys.exit(code)


def _tags(resolved: dict[str, Any], key: str) -> dict[str, str]:
    """Run tags: the readable identity of a trial, its hash, its sweep and its command-line overrides."""
    hc = HydraConfig.get()
    train = resolved.get("train_human") or resolved["human"]
    tags = {"trial_hash": key, "learner": resolved["learner"]["name"], "human": resolved["human"]["name"],
            "train_human": train["name"], "n_samples": str(resolved["n_samples"]), "seed": str(resolved["seed"]),
            "scenario": resolved["scenario"]["name"], "overrides": " ".join(hc.overrides.task)[:5000]}
    sweep = hc.runtime.choices.get("sweep")
    if sweep:
        tags.update(sweep=sweep, scale=str(resolved.get("scale")))
    return tags


@hydra.main(config_path=CONF, config_name="config", version_base="1.3")
def main(cfg: DictConfig) -> float:
    """Run one trial (or skip it when a sweep resumes), log it to MLflow, print and return its mean test reward."""
    import torch

    torch.set_num_threads(int(cfg.torch_threads))  # first: joblib workers may set many threads
    from hri_bench.resume import trial_config, trial_hash
    from hri_bench.trial import build_setup, run_name
    from hri_bench.validation import ConfigError

    sweeping = HydraConfig.get().mode == RunMode.MULTIRUN
    resolved = trial_config(OmegaConf.to_container(cfg, resolve=True))
    if sweeping:
        resolved["progress"] = False  # parallel workers' bars would interleave; joblib prints Done k of N
    setup = None
    if not sweeping:  # every config error before any work (and before a run is created)
        try:
            setup = build_setup(resolved)
        except (ConfigError, ValueError, KeyError, TypeError) as e:
            _fail_single_run(str(e), code=2)
            raise
    from hri_bench import tracking  # mlflow imports in ~2 s: only once the config is known to be good
    from hri_bench.trial import run_trial

    uri, experiment = tracking.tracking_uri(resolved["tracking"]["uri"]), resolved["tracking"]["experiment"]
    name, key = run_name(resolved), trial_hash(resolved)
    if sweeping and resolved.get("resume", True):
        done = tracking.find_finished(uri, experiment, key)
        if done is not None:
            tracking.note_trial(uri, key, done.run_id)
            reward = done.metrics.get("test_reward", float("nan"))
            print(f"{name}: already finished in run {done.run_id}, skipped (test_reward {reward:.3f})")
            return reward
    from hri_bench.planning.errors import PlannerDivergedError

    try:
        with tracking.trial_run(uri, experiment, name, _tags(resolved, key)) as log:
            tracking.note_trial(uri, key, log.run_id)
            log.params(tracking.flatten(resolved))
            log.text(OmegaConf.to_yaml(OmegaConf.create(resolved)), "config.yaml")
            # In a sweep a bad value fails only its own trial, recorded as a FAILED run with the error.
            result = run_trial(resolved, log, setup or build_setup(resolved))
    except PlannerDivergedError as e:  # the run is already marked FAILED with the error
        _fail_single_run(f"{e} ({name})", code=1)
        raise
    s = result.summary
    print(f"{name}: test_reward {s['test_reward']:.3f} merge_front {s['merge_front_rate']:.2f} "
          f"collisions {int(s['collisions'])} offroad {int(s['offroad'])} wall {s['wall_time']:.1f}s")
    return s["test_reward"]


if __name__ == "__main__":
    main()
