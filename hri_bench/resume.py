"""Trial identity for resuming sweeps: a hash of the config keys that determine a trial's result.

A re-run sweep skips a trial whose hash matches a FINISHED run of the experiment (see `__main__`), so
the hash must ignore what changes no number: where results are logged (`tracking`), progress bars,
the artifact cache's location, the torch thread count, the resume switch, and the sweep's size label
(`scale`; the sizes it selects are in the trial's own keys). `train_human: null` means "the trial's
human", so it hashes like that human's config: a transfer trial evaluated on the human it was trained
against is the same trial as the s0 one.
"""

from __future__ import annotations

import csv
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from hri_bench.cache import spec_key

NOT_RESULT_KEYS = frozenset({"tracking", "progress", "blind", "cache_dir", "torch_threads", "resume", "resume_export",
                             "scale"})
EXPORT_TRIALS = "trials.csv"  # one row per finished trial of an exported sweep: results/<scale>/<sweep>/trials.csv
# Keys added to a config group after trials were recorded, each at the value that behaves as before the key
# existed: there it is left out of the trial hash and of every cache key (settings.planner_config), so adding it
# keeps every finished trial (store and export) and every cached dataset and model valid. A new key whose default
# changes nothing belongs here; one whose default changes results does not (its trials are new).
HASH_NEUTRAL: dict[str, dict[str, Any]] = {"planner": {"extra_start_screen": None,
                                                    "first_human_warm": "constant_velocity"}}
DESIGN_KEY = "design"  # a sweep file's table of sizes per scale (already resolved into the trial's keys)


def trial_config(resolved: Mapping[str, Any]) -> dict[str, Any]:
    """The resolved trial config without a sweep file's `design` table (it is sweep metadata, not a setting)."""
    return {k: v for k, v in resolved.items() if k != DESIGN_KEY}


def hashed(group: str, section: Mapping[str, Any]) -> dict[str, Any]:
    """A config group's section without the keys at their hash-neutral value (HASH_NEUTRAL)."""
    neutral = HASH_NEUTRAL.get(group, {})
    return {k: v for k, v in section.items() if not (k in neutral and v == neutral[k])}


def trial_hash(cfg: Mapping[str, Any]) -> str:
    """16-hex hash of the result-determining part of a resolved trial config (key order does not matter)."""
    keep = {k: hashed(k, v) if isinstance(v, Mapping) else v
            for k, v in trial_config(cfg).items() if k not in NOT_RESULT_KEYS}
    if keep.get("train_human") is None:
        keep["train_human"] = keep.get("human")
    return spec_key(keep)


VARIANT_ROOTS = ("scenario", "human", "learner", "planner", "data", "train_human")  # a trial's config groups


def variant(overrides: Sequence[str]) -> list[str]:
    """The command-line overrides that make a trial a variant beyond what its run name shows (learner, human,
    n, seed, scenario): a setting inside a config group, e.g. an ablation's `planner.horizon=5`, or the
    number of test episodes. Run names end with them, so that two arms of an ablation differ in the UI."""
    def varies(override: str) -> bool:
        key = override.split("=", 1)[0].lstrip("+~")
        if key.endswith(".name"):  # a group's name (learner.name=...) is in the run name already
            return False
        return ("." in key and key.split(".", 1)[0] in VARIANT_ROOTS) or key == "n_test_episodes"

    return [o.lstrip("+") for o in overrides if varies(o)]  # `~key` (a deletion) keeps its ~


def failure_line(name: str, overrides: str, error: str, status: str = "failed") -> str:
    """One line naming a trial that failed or was killed (run name and its sweep overrides) and why; the
    name's variant parts are left out, as the overrides show them."""
    error = " ".join(error.split()) or "no error recorded (killed?)"
    padded = f" {overrides} "  # a variant part is one of the overrides (a value may hold spaces: [warm, left])

    def shown(part: str) -> bool:
        return bool(variant([part])) and any(f" {plus}{part} " in padded for plus in ("", "+", "++"))

    name = " | ".join(p for p in name.split(" | ") if not shown(p))
    where = f"{name} [{overrides}]" if name and overrides else name or f"[{overrides}]"
    return f"hri_bench: trial {status}: {where}: {error[:300]}"


@dataclass(frozen=True)
class ExportedTrial:
    """A finished trial found in a committed export (analysis/export.py) rather than in the store."""

    run_id: str  # its run in the store it was exported from
    test_reward: float
    where: Path  # the export's trials.csv


def exported_trials(results: str | Path | None) -> dict[str, ExportedTrial]:
    """trial_hash -> the exported trial, over every `<scale>/<sweep>/trials.csv` under `results` (none if null).

    A sweep continued on a new machine (empty store) skips what an earlier machine finished and exported.
    """
    out: dict[str, ExportedTrial] = {}
    if not results or not Path(results).is_dir():
        return out
    for path in sorted(Path(results).glob(f"*/*/{EXPORT_TRIALS}")):
        with open(path, newline="") as f:
            for row in csv.DictReader(f):
                reward = row.get("test_reward") or "nan"
                out[row["trial_hash"]] = ExportedTrial(row.get("run_id", ""), float(reward), path)
    return out
