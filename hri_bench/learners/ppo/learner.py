"""ppo: the model-free baseline, stable-baselines3 PPO with default hyperparameters on the merge env.

Training runs SB3's PPO on `MergeVecEnv` (n_envs sub-envs, training starts, the trial's ground-truth
human best-responding to the policy's action extrapolated at constant velocity; `hri_bench.envs`). The
test episodes run the policy's *mean* action (paper: the controls must be precise, so no sampling at
evaluation) through the same encoding, via `rollout.run_episodes` like every learner.

Budget. n_samples counts env steps. PPO updates after every rollout of `rollout_steps` env steps (n_steps
= rollout_steps / n_envs per sub-env; 2048 in all is SB3's default with one env, kept for any n_envs so that
samples per update do not change with the batching). SB3 cannot stop inside a rollout, so a budget is used
in whole rollouts: the model is trained on floor(n_samples / rollout_steps) rollouts and never sees more
than n_samples steps (`learned.env_steps` records how many it saw; below one rollout it is the untrained,
seeded initial policy, as for n_samples=0). Budgets with the same number of rollouts train the same model
and share one cache entry.

Checkpoints. With SB3's constant learning rate and clip range (the defaults), nothing in training
depends on the final budget, so the model after k rollouts of a long run *is* the model of a run stopped
after k rollouts (bit-identical parameters; tested). A run therefore caches, on its way, the model of each
budget in `checkpoints` below its own as that budget's own cache entry: a later trial with that budget
(same config and seed) loads it instead of training. Exact for every budget that rounds to the same
rollout count; not exact if a schedule (e.g. a linear learning rate) is configured, since the schedule
then depends on the total. A run never resumes from a smaller budget's checkpoint (SB3 does not save the
env and RNG state needed to continue identically), so sweeps should run the largest budget first.
"""

from __future__ import annotations

import inspect
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import torch
from stable_baselines3 import PPO
from stable_baselines3.common.callbacks import BaseCallback
from tqdm.auto import tqdm

from hri_bench.envs.core import EnvConfig
from hri_bench.envs.encoding import Encoding
from hri_bench.envs.vec_env import MergeVecEnv
from hri_bench.learners.base import TrainedLearner, TrialSetup, write_json
from hri_bench.registry import build_human, register_learner
from hri_bench.robots import Robot
from hri_bench.validation import integer, known_keys
from hri_bench.world.dynamics import Dynamics
from hri_bench.world.scenario import Situation

RESERVED = {"n_steps": "set learner.rollout_steps (n_steps = rollout_steps / n_envs)", "seed": "the trial seed is used",
            "device": "training runs on cpu", "env": "the env is built from the trial", "policy": "set learner.policy"}
NOT_IN_SPEC = ("checkpoints",)  # learner keys that do not change the trained model
LOSSES = ("value_loss", "policy_gradient_loss", "entropy_loss", "approx_kl", "clip_fraction", "explained_variance", "std")


@dataclass(frozen=True)
class PPOSettings:
    """The `learner` group of conf/learner/ppo.yaml, checked."""

    policy: str = "MlpPolicy"
    n_envs: int = 32
    rollout_steps: int = 2048
    ppo: Mapping[str, Any] = field(default_factory=dict)
    checkpoints: tuple[int, ...] = ()
    env: EnvConfig = field(default_factory=EnvConfig)

    @staticmethod
    def from_config(cfg: Mapping[str, Any], horizon: int) -> PPOSettings:
        known_keys(cfg, {"name", "policy", "n_envs", "rollout_steps", "ppo", "checkpoints", "env"}, "learner (ppo)")
        for key in ("n_envs", "rollout_steps"):
            integer(1)(f"learner.{key}", cfg.get(key, 1))
        n_envs, rollout = int(cfg.get("n_envs", 32)), int(cfg.get("rollout_steps", 2048))
        if rollout % n_envs or rollout < 2:
            raise ValueError(f"learner.rollout_steps ({rollout}) must be >= 2 and a multiple of learner.n_envs ({n_envs})")
        ppo = dict(cfg.get("ppo") or {})
        for key, why in RESERVED.items():
            if key in ppo:
                raise ValueError(f"learner.ppo.{key} cannot be set: {why}")
        policy = str(cfg.get("policy", "MlpPolicy"))
        if policy not in PPO.policy_aliases:
            raise ValueError(f"learner.policy: unknown policy {policy!r}; known: {', '.join(sorted(PPO.policy_aliases))}")
        accepted = {p for p in inspect.signature(PPO.__init__).parameters if not p.startswith("_")}
        accepted -= {"self", "policy", "env"}
        unknown = sorted(set(ppo) - accepted)
        if unknown:
            raise ValueError(f"learner.ppo: unknown key(s) {unknown}: not arguments of stable-baselines3's PPO "
                             f"(e.g. {', '.join(sorted(accepted)[:6])}, ...)")
        if not isinstance(cfg.get("checkpoints") or [], list | tuple):
            raise ValueError(f"learner.checkpoints must be a list of integers >= 0 (budgets), got {cfg['checkpoints']!r}")
        checkpoints = list(cfg.get("checkpoints") or [])
        for c in checkpoints:
            integer(0)("learner.checkpoints (each a budget)", c)
        return PPOSettings(str(cfg.get("policy", "MlpPolicy")), n_envs, rollout, ppo, tuple(sorted(set(checkpoints))),
                           EnvConfig.from_config(cfg.get("env"), horizon))

    @property
    def n_steps(self) -> int:
        return self.rollout_steps // self.n_envs

    def steps_used(self, budget: int) -> int:
        """Env steps a budget trains on: whole rollouts only."""
        return budget // self.rollout_steps * self.rollout_steps


class PolicyRobot(Robot):
    """Acts with a policy's mean action as first control, extrapolated at constant velocity (the env's plan)."""

    def __init__(self, predict: Callable[[np.ndarray], np.ndarray], encoding: Encoding, dynamics: Dynamics) -> None:
        self.predict, self.encoding, self.dynamics = predict, encoding, dynamics

    def reset(self, batch: int) -> None:
        pass

    def act(self, sit: Situation) -> torch.Tensor:
        actions = self.predict(self.encoding.observe(sit))
        return self.encoding.plan(self.dynamics, sit.x_R, self.encoding.controls(actions))


class TrainingLog(BaseCallback):
    """Per-update curves, a progress bar, and the models of intermediate budgets handed to `save_checkpoint`.

    Row k of the curves describes rollout k: env steps so far, the mean return, length and catastrophe
    rate of the episodes that ended in it, and SB3's training losses of the update that followed it.
    Rollouts in which no episode ended get no row.
    """

    def __init__(self, total: int, rollout_steps: int, checkpoint_steps: set[int],
                 save_checkpoint: Callable[[PPO, int, dict], None], progress: bool) -> None:
        super().__init__()
        self.model: PPO | None = None
        self.rollout_steps = rollout_steps
        self.total, self.checkpoint_steps, self.save_checkpoint = total, checkpoint_steps, save_checkpoint
        self.curves: dict[str, list[float]] = {k: [] for k in ("timesteps", "return_mean", "length_mean",
                                                               "catastrophe_rate", *LOSSES)}
        self.episodes = 0
        self._pending: dict[str, float] | None = None
        self._ended: list[tuple[float, int, bool]] = []
        self.bar = tqdm(total=total, desc="ppo env steps", disable=not progress, leave=False)

    def _on_step(self) -> bool:
        for info, done in zip(self.locals["infos"], self.locals["dones"], strict=True):
            if done:
                ep = info["episode"]
                self._ended.append((float(ep["r"]), int(ep["l"]), bool(info["collision"] or info["offroad"])))
        self.bar.update(self.training_env.num_envs)
        return True

    def _on_rollout_start(self) -> None:
        self._close_row()
        if self.model.num_timesteps in self.checkpoint_steps:  # the model of the updates so far
            self.save_checkpoint(self.model, self.model.num_timesteps, self.summary())

    def _on_rollout_end(self) -> None:
        if self._ended:
            r, n, c = zip(*self._ended, strict=True)
            self._pending = {"timesteps": float(self.model.num_timesteps), "return_mean": float(np.mean(r)),
                             "length_mean": float(np.mean(n)), "catastrophe_rate": float(np.mean(c))}
            self.episodes += len(self._ended)
        self._ended = []

    def _on_training_end(self) -> None:
        self._close_row()
        self.bar.close()

    def _close_row(self) -> None:
        """Add the finished rollout's row with the losses of the update that followed it."""
        if self._pending is None:
            return
        logged = self.model.logger.name_to_value
        row = {**self._pending, **{k: float(logged.get(f"train/{k}", math.nan)) for k in LOSSES}}
        for k in self.curves:
            self.curves[k].append(row[k])
        self._pending = None

    def summary(self) -> dict[str, Any]:
        """Curves so far (those with values, all finite) and scalars for learned.json."""
        curves = {k: v for k, v in self.curves.items() if v and all(math.isfinite(x) for x in v)}
        steps = self.model.num_timesteps if self.model is not None else 0
        return {"curves": curves, "learned": {"env_steps": steps, "updates": steps // self.rollout_steps,
                                              "train_episodes": self.episodes}}


@register_learner("ppo")
class PPOLearner(TrainedLearner):
    """SB3 PPO on the batched merge env; the robot acts with the policy's mean action."""

    def __init__(self, cfg: Mapping, setup: TrialSetup) -> None:
        super().__init__(cfg, setup)
        self.settings = PPOSettings.from_config(cfg, horizon=setup.planner.cfg.horizon)

    @property
    def steps_used(self) -> int:
        return self.settings.steps_used(self.setup.n_samples)

    def spec_for(self, steps: int) -> dict[str, Any]:
        """Cache spec of the model trained on `steps` env steps: the trial's, without what PPO does not use."""
        spec = self.setup.base_spec()
        spec.pop("data", None)  # PPO collects no datasets
        spec["learner"] = {k: v for k, v in spec["learner"].items() if k not in NOT_IN_SPEC}
        spec["n_samples"] = int(steps)
        return spec

    def spec(self) -> dict[str, Any]:
        return self.spec_for(self.steps_used)

    def make_env(self) -> MergeVecEnv:
        """The training env: its human is the one the model is trained (and cached) against, `train_human`."""
        s = self.setup
        p = s.planner.cfg
        human = build_human(s.scenario, s.settings.data_human.config, p.inner_tol, p.inner_max_iter, p.first_human_warm)
        return MergeVecEnv(self.settings.n_envs, s.scenario, human, self.settings.env)

    def make_model(self, env: MergeVecEnv) -> PPO:
        st = self.settings
        return PPO(st.policy, env, n_steps=st.n_steps, seed=self.setup.seed, device="cpu", verbose=0, **dict(st.ppo))

    def train(self, out: Path) -> None:
        total = self.steps_used
        model = self.make_model(self.make_env())
        wanted = {self.settings.steps_used(c) for c in self.settings.checkpoints} - {total}
        log = TrainingLog(total, self.settings.rollout_steps, {c for c in wanted if c < total}, self._save_checkpoint,
                          self.setup.progress)
        if total > 0:
            model.learn(total_timesteps=total, callback=log)
        log.bar.close()
        save(model, out, log.summary())

    def _save_checkpoint(self, model: PPO, steps: int, summary: dict) -> None:
        """Cache the model after `steps` env steps as the entry of that budget (unless it is there already)."""
        # Never waits: if another process is building that budget's entry, it will be there without this copy.
        self.setup.cache.offer(self.kind, self.spec_for(steps), lambda out: save(model, out, summary))

    def load(self, path: Path) -> Robot:
        model = PPO.load(path / "model.zip", device="cpu")
        enc = self.settings.env.encoding(self.setup.scenario)
        return PolicyRobot(lambda obs: model.predict(obs, deterministic=True)[0], enc, self.setup.scenario.dynamics)


def save(model: PPO, out: Path, summary: Mapping[str, Any]) -> None:
    """model.zip, curves.json and learned.json of a trained (or initial) model."""
    model.save(out / "model.zip")
    write_json(out / "curves.json", summary["curves"])
    write_json(out / "learned.json", summary["learned"])

