"""Errors of the optimisers."""


class PlannerDivergedError(RuntimeError):
    """An optimiser produced a non-finite objective or gradient."""
