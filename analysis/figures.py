"""The six figures of the paper (DESIGN.md §5): which module draws each and which sweeps feed it."""

from __future__ import annotations

import importlib
from dataclasses import dataclass
from types import ModuleType


@dataclass(frozen=True)
class Figure:
    """A figure: `analysis.<module>.draw`, fed by the FINISHED trials of `sweeps` (none: drawn from the model)."""

    name: str
    module: str
    sweeps: tuple[str, ...]

    def load(self) -> ModuleType:
        return importlib.import_module(f"analysis.{self.module}")


FIGURES = {f.name: f for f in (
    Figure("s0", "s0", ("s0", "s0_ppo")),
    Figure("s0_unbounded", "s0_unbounded", ("s0_unbounded",)),
    Figure("mods", "mods", ()),  # illustrations of the modified humans (analysis/mods.py), no trials
    Figure("simmods", "simmods", ("simmods",)),
    Figure("aggressive", "aggressive", ("aggressive",)),
    Figure("transfer", "transfer", ("transfer",)),
)}
# transfer after s0: its trials load the models that s0's trials trained against the default human.
SWEEP_ORDER = ("s0", "s0_ppo", "s0_unbounded", "simmods", "aggressive", "transfer")


def select(names: list[str] | None) -> list[Figure]:
    """The named figures (all when None); an unknown name is a one-line error listing the known ones."""
    if not names:
        return list(FIGURES.values())
    unknown = [n for n in names if n not in FIGURES]
    if unknown:
        raise ValueError(f"unknown figure(s) {', '.join(unknown)}; known: {', '.join(FIGURES)}")
    return [FIGURES[n] for n in names]


def sweeps_of(figures: list[Figure]) -> list[str]:
    """The sweeps these figures need, in the order they must run."""
    needed = {s for f in figures for s in f.sweeps}
    return [s for s in SWEEP_ORDER if s in needed]
