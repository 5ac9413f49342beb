"""A batched SB3 `VecEnv` of n merge envs whose humans best-respond in one solver call per step.

A `DummyVecEnv` of n `MergeEnv`s calls the best-response solver n times per step with one member each;
the solver's cost per call hardly grows with the batch (see benchmarks/results/env.txt), so this env steps
all members at once through the same `MergeCore`. It behaves as SB3's DummyVecEnv over `MergeEnv`s with
the same seeds: sub-env i is seeded with seed + i (`VecEnv.seed`), draws its starts from its own
gymnasium-style generator, resets itself when its episode ends and reports the last observation as
``terminal_observation`` and ``TimeLimit.truncated`` in its info. Its info also carries Monitor's
``episode`` entry ({"r", "l", "t"}) at the end of each episode, so SB3 logs episode returns without a
VecMonitor. There are no sub-env objects: `get_attr` reads this object's attributes; `set_attr` and `env_method` raise.
"""

from __future__ import annotations

import time
from collections.abc import Mapping, Sequence
from typing import Any

import gymnasium as gym
import numpy as np
import torch
from gymnasium.utils import seeding
from stable_baselines3.common.vec_env.base_vec_env import VecEnv, VecEnvIndices, VecEnvObs, VecEnvStepReturn

from hri_bench.envs.core import EnvConfig, concat, draw_start, replace_rows
from hri_bench.envs.world import make_core
from hri_bench.humans.base import HumanSimulator
from hri_bench.world.scenario import Scenario


class MergeVecEnv(VecEnv):
    """`n_envs` merge envs stepped in lock step; built like `MergeEnv` (objects, a config, or the defaults)."""

    def __init__(self, n_envs: int, scenario: Scenario | None = None, human: HumanSimulator | None = None,
                 config: EnvConfig | None = None, cfg: Mapping[str, Any] | None = None) -> None:
        if not isinstance(n_envs, int) or isinstance(n_envs, bool) or n_envs < 1:
            raise ValueError(f"n_envs must be an integer >= 1, got {n_envs!r}")
        self.core = make_core("MergeVecEnv", scenario, human, config, cfg)
        self.render_mode = None
        enc = self.core.encoding
        super().__init__(n_envs, enc.observation_space(), enc.action_space())
        self._rngs: list[np.random.Generator | None] = [None] * n_envs
        self._sit = self._warm = None
        self._t = np.zeros(n_envs, dtype=np.int64)
        self._return = np.zeros(n_envs, dtype=np.float64)
        self._t0 = np.zeros(n_envs, dtype=np.float64)
        self._actions: np.ndarray | None = None

    @property
    def scenario(self) -> Scenario:
        return self.core.scenario

    # ------------------------------------------------------------------ episodes
    def _starts(self, rows: Sequence[int]) -> None:
        """New episodes in sub-envs `rows` (seeded from `self._seeds` where set, as `Env.reset(seed=)`)."""
        for i in rows:
            if self._seeds[i] is not None or self._rngs[i] is None:
                self._rngs[i], _ = seeding.np_random(self._seeds[i])
        new = concat([draw_start(self.scenario, self._rngs[i]) for i in rows])
        idx = torch.as_tensor(list(rows), dtype=torch.long)
        if self._sit is None:
            self._sit, self._warm = new, self.core.initial_warm(new)
        else:
            self._sit = replace_rows(self._sit, idx, new)
            self._warm = self._warm.clone()
            self._warm[idx] = self.core.initial_warm(new)
        self._t[idx.numpy()] = 0
        self._return[idx.numpy()] = 0.0
        self._t0[idx.numpy()] = time.perf_counter()

    def reset(self) -> VecEnvObs:
        self._sit = None
        self._starts(range(self.num_envs))
        self._reset_seeds()
        self._reset_options()
        self.reset_infos = [{} for _ in range(self.num_envs)]
        return self.core.encoding.observe(self._sit)

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = np.asarray(actions)

    def step_wait(self) -> VecEnvStepReturn:
        if self._sit is None or self._actions is None:
            raise RuntimeError("MergeVecEnv.step called before reset")
        actions = self._actions.reshape(self.num_envs, -1)
        tr = self.core.step(self._sit, self._warm, actions)
        self._sit, self._warm, self._actions = tr.next, tr.warm_H, None
        rewards = tr.reward.numpy().astype(np.float32)
        self._t += 1
        self._return += rewards
        terminated = tr.terminated.numpy()
        truncated = ~terminated & (self._t >= self.scenario.episode_steps)
        dones = terminated | truncated
        obs = self.core.encoding.observe(self._sit)
        step_r, coll, off = tr.step_reward.tolist(), tr.collision.tolist(), tr.offroad.tolist()
        infos: list[dict[str, Any]] = [
            {"step_reward": step_r[i], "collision": coll[i], "offroad": off[i],
             "TimeLimit.truncated": bool(truncated[i])} for i in range(self.num_envs)]
        done_rows = np.flatnonzero(dones).tolist()
        if done_rows:
            now = time.perf_counter()
            for i in done_rows:
                infos[i]["terminal_observation"] = obs[i].copy()
                infos[i]["episode"] = {"r": round(float(self._return[i]), 6), "l": int(self._t[i]),
                                       "t": round(now - self._t0[i], 6)}
            self._starts(done_rows)
            obs[done_rows] = self.core.encoding.observe(self._sit.index(torch.as_tensor(done_rows)))
        return obs, rewards, dones, infos

    def close(self) -> None:
        self._sit = self._warm = None

    # ------------------------------------------------------------------ VecEnv plumbing (no sub-env objects)
    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> list[Any]:
        return [getattr(self, attr_name) for _ in self._get_indices(indices)]

    def set_attr(self, attr_name: str, value: Any, indices: VecEnvIndices = None) -> None:
        raise AttributeError(f"MergeVecEnv has no sub-env objects: cannot set {attr_name!r} per sub-env")

    def env_method(self, method_name: str, *method_args, indices: VecEnvIndices = None, **method_kwargs) -> list[Any]:
        raise AttributeError(f"MergeVecEnv has no sub-env objects: cannot call {method_name!r} per sub-env")

    def env_is_wrapped(self, wrapper_class: type[gym.Wrapper], indices: VecEnvIndices = None) -> list[bool]:
        return [False for _ in self._get_indices(indices)]
