"""`hri_bench/Merge-v0`: the merge task as a gymnasium env for one robot policy (the PPO baseline's env).

An episode starts from the scenario's training distribution (drawn from the env's seeded generator) and
lasts `scenario.episode_steps` steps (then `truncated`), unless a catastrophe ends it first (`terminated`,
reward ``-catastrophe_penalty``): see `hri_bench.envs.core` for the step and `hri_bench.envs.encoding`
for the observation, the action and the plan the human sees. For many envs at once use
`hri_bench.envs.vec_env.MergeVecEnv`, which solves all the humans' best responses in one call.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import gymnasium as gym
import numpy as np

from hri_bench.envs.core import EnvConfig, draw_start
from hri_bench.envs.world import make_core
from hri_bench.humans.base import HumanSimulator
from hri_bench.world.scenario import Scenario, Situation


class MergeEnv(gym.Env[np.ndarray, np.ndarray]):
    """The robot merges in front of a simulated human; the human best-responds to the robot's plan each step.

    Build it from objects (`scenario`, `human`, `config`) or from a trial-shaped config mapping `cfg`
    (groups scenario, human, planner, learner); with neither, the defaults of conf/.
    """

    metadata = {"render_modes": []}

    def __init__(self, scenario: Scenario | None = None, human: HumanSimulator | None = None,
                 config: EnvConfig | None = None, cfg: Mapping[str, Any] | None = None,
                 render_mode: str | None = None) -> None:
        if render_mode is not None:
            raise ValueError(f"hri_bench/Merge-v0 does not render (render_mode={render_mode!r}); use hri_bench.plotting")
        self.core = make_core("MergeEnv", scenario, human, config, cfg)
        self.render_mode = None
        self.observation_space = self.core.encoding.observation_space()
        self.action_space = self.core.encoding.action_space()
        self._sit: Situation | None = None
        self._warm = None
        self._t = 0

    @property
    def scenario(self) -> Scenario:
        return self.core.scenario

    @property
    def situation(self) -> Situation | None:
        """The current world state (batch of 1); None before the first reset."""
        return self._sit

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict]:
        super().reset(seed=seed)
        self._sit = draw_start(self.scenario, self.np_random)
        self._warm = self.core.initial_warm(self._sit)
        self._t = 0
        return self.core.encoding.observe(self._sit)[0], {}

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        if self._sit is None:
            raise RuntimeError("MergeEnv.step called before reset")
        tr = self.core.step(self._sit, self._warm, np.asarray(action, dtype=np.float64).reshape(1, 2))
        self._sit, self._warm = tr.next, tr.warm_H
        self._t += 1
        terminated = bool(tr.terminated[0])
        truncated = not terminated and self._t >= self.scenario.episode_steps
        info = {"step_reward": float(tr.step_reward[0]), "collision": bool(tr.collision[0]),
                "offroad": bool(tr.offroad[0])}
        return self.core.encoding.observe(self._sit)[0], float(tr.reward[0]), terminated, truncated, info
