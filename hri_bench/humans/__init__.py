"""Ground-truth human simulators (registered by name; see hri_bench.registry)."""

from hri_bench.humans.base import HumanSimulator
from hri_bench.humans.default import DefaultHuman

__all__ = ["DefaultHuman", "HumanSimulator"]
