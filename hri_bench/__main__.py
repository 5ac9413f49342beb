"""`python -m hri_bench [overrides]`: one trial; `-m` sweeps trials in parallel (joblib launcher).

Examples:
    python -m hri_bench learner=constant_velocity seed=3
    python -m hri_bench -m learner=oracle,constant_velocity seed=0,1
    python -m hri_bench --cfg job          # print the composed config
"""

from __future__ import annotations

import sys
from pathlib import Path

import hydra
from hydra.core.hydra_config import HydraConfig
from hydra.types import RunMode
from omegaconf import DictConfig, OmegaConf

CONF = str(Path(__file__).resolve().parent.parent / "conf")


def _fail_single_run(message: str, code: int) -> None:
    """A single run ends with one line on stderr; in a sweep the error goes to Hydra (the job fails)."""
    if HydraConfig.get().mode == RunMode.RUN:
        print(f"hri_bench: error: {message}", file=sys.stderr)
        sys.exit(code)


@hydra.main(config_path=CONF, config_name="config", version_base="1.3")
def main(cfg: DictConfig) -> float:
    """Run one trial, log it to MLflow, print and return its mean test reward."""
    import torch

    torch.set_num_threads(int(cfg.torch_threads))  # first: joblib workers may set many threads
    from hri_bench.trial import build_setup, run_name, trial_hash
    from hri_bench.validation import ConfigError

    resolved = OmegaConf.to_container(cfg, resolve=True)
    try:
        setup = build_setup(resolved)  # every config error before any work (and before a run is created)
    except (ConfigError, ValueError, KeyError, TypeError) as e:
        _fail_single_run(str(e), code=2)
        raise
    from hri_bench import tracking  # mlflow imports in ~2 s: only once the config is known to be good
    from hri_bench.trial import run_trial

    uri = tracking.tracking_uri(resolved["tracking"]["uri"])
    tags = {"trial_hash": trial_hash(resolved), "learner": resolved["learner"]["name"],
            "human": resolved["human"]["name"], "n_samples": str(resolved["n_samples"]),
            "seed": str(resolved["seed"]), "scenario": resolved["scenario"]["name"]}
    from hri_bench.planning.errors import PlannerDivergedError

    try:
        with tracking.trial_run(uri, resolved["tracking"]["experiment"], run_name(resolved), tags) as log:
            log.params(tracking.flatten(resolved))
            log.text(OmegaConf.to_yaml(cfg, resolve=True), "config.yaml")
            result = run_trial(resolved, log, setup)
    except PlannerDivergedError as e:  # the run is already marked FAILED with the error
        _fail_single_run(f"{e} ({run_name(resolved)})", code=1)
        raise
    s = result.summary
    print(f"{run_name(resolved)}: test_reward {s['test_reward']:.3f} merge_front {s['merge_front_rate']:.2f} "
          f"collisions {int(s['collisions'])} offroad {int(s['offroad'])} wall {s['wall_time']:.1f}s")
    return s["test_reward"]


if __name__ == "__main__":
    main()
