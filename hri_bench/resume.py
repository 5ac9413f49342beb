"""Trial identity for resuming sweeps: a hash of the config keys that determine a trial's result.

A re-run sweep skips a trial whose hash matches a FINISHED run of the experiment (see `__main__`), so
the hash must ignore what changes no number: where results are logged (`tracking`), progress bars,
the artifact cache's location, the torch thread count, the resume switch, and the sweep's size label
(`scale`; the sizes it selects are in the trial's own keys). `train_human: null` means "the trial's
human", so it hashes like that human's config: a transfer trial evaluated on the human it was trained
against is the same trial as the s0 one.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from hri_bench.cache import spec_key

NOT_RESULT_KEYS = frozenset({"tracking", "progress", "cache_dir", "torch_threads", "resume", "scale"})
DESIGN_KEY = "design"  # a sweep file's table of sizes per scale (already resolved into the trial's keys)


def trial_config(resolved: Mapping[str, Any]) -> dict[str, Any]:
    """The resolved trial config without a sweep file's `design` table (it is sweep metadata, not a setting)."""
    return {k: v for k, v in resolved.items() if k != DESIGN_KEY}


def trial_hash(cfg: Mapping[str, Any]) -> str:
    """16-hex hash of the result-determining part of a resolved trial config (key order does not matter)."""
    keep = {k: v for k, v in trial_config(cfg).items() if k not in NOT_RESULT_KEYS}
    if keep.get("train_human") is None:
        keep["train_human"] = keep.get("human")
    return spec_key(keep)


def failure_line(name: str, overrides: str, error: str, status: str = "failed") -> str:
    """One line naming a trial that failed or was killed (run name and its sweep overrides) and why."""
    error = " ".join(error.split()) or "no error recorded (killed?)"
    where = f"{name} [{overrides}]" if name and overrides else name or f"[{overrides}]"
    return f"hri_bench: trial {status}: {where}: {error[:300]}"
