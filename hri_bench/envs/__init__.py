"""Gymnasium envs of the merge task; importing this package registers ``hri_bench/Merge-v0``.

Registration names the entry point as a string, so it imports neither torch nor stable-baselines3:
``gymnasium.make("hri_bench/Merge-v0")`` builds `MergeEnv` from the conf/ defaults (keyword arguments of
`MergeEnv` pass through, e.g. ``cfg=`` a trial config). `MergeEnv` and the batched SB3 VecEnv `MergeVecEnv`
are importable from here too; they load on first access.
"""

from importlib import import_module
from typing import Any

import gymnasium

ENV_ID = "hri_bench/Merge-v0"

if ENV_ID not in gymnasium.registry:
    gymnasium.register(id=ENV_ID, entry_point="hri_bench.envs.merge_env:MergeEnv")

_LAZY = {"MergeEnv": "hri_bench.envs.merge_env", "MergeVecEnv": "hri_bench.envs.vec_env"}


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        return getattr(import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'hri_bench.envs' has no attribute {name!r}")


__all__ = ["ENV_ID", "MergeEnv", "MergeVecEnv"]
