"""Errors of inverse optimal control."""

from hri_bench.planning.errors import PlannerDivergedError


class IRLError(ValueError):
    """Bad IRL input (weights, data, settings) or a fit that cannot start (one-line message)."""


class IRLDivergedError(IRLError, PlannerDivergedError):
    """The IRL optimiser met a non-finite objective or gradient (reported like a diverging planner)."""
