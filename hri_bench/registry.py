"""Plugin registries for human simulators and learners.

Register with a decorator (``@register_human("name")`` / ``@register_learner("name")``), or from an outside
package through the entry-point groups ``hri_bench.humans`` and ``hri_bench.learners`` (value:
``module:Class``). Built-ins are found by importing every module of the packages ``hri_bench.humans`` and
``hri_bench.learners`` and of their subpackages (a learner family such as ``learners/blackbox/``), except
``base`` and private modules, so a new plugin is one new file.
Every registered name needs a ``conf/<group>/<name>.yaml`` so Hydra can compose it.
"""

from __future__ import annotations

import pkgutil
from collections.abc import Callable, Mapping
from importlib import import_module
from importlib.metadata import entry_points
from typing import TYPE_CHECKING, Any, TypeVar

if TYPE_CHECKING:
    from hri_bench.humans.base import HumanSimulator
    from hri_bench.world.scenario import Scenario

T = TypeVar("T")


class Registry:
    """Name -> class, filled by decorators and, lazily, by entry points."""

    def __init__(self, kind: str, group: str, package: str | None = None) -> None:
        self.kind, self.group, self.package = kind, group, package
        self._items: dict[str, type] = {}
        self._loaded = False

    def register(self, name: str) -> Callable[[type[T]], type[T]]:
        def deco(cls: type[T]) -> type[T]:
            if name in self._items and self._items[name] is not cls:
                raise ValueError(f"{self.kind} {name!r} is registered twice ({self._items[name].__name__}, {cls.__name__})")
            self._items[name] = cls
            return cls

        return deco

    def _load(self) -> None:
        if self._loaded:
            return
        self._loaded = True
        for module in self.builtins():
            import_module(module)
        for ep in entry_points(group=self.group):
            if ep.name not in self._items:
                self.register(ep.name)(ep.load())

    def builtins(self) -> list[str]:
        """Modules of the built-in package and its subpackages (`base` and private modules hold no plugin)."""
        if self.package is None:
            return []
        pkg = import_module(self.package)
        return [m.name for m in pkgutil.walk_packages(pkg.__path__, prefix=f"{self.package}.")
                if not m.ispkg and not m.name.rsplit(".", 1)[-1].startswith("_") and m.name.rsplit(".", 1)[-1] != "base"]

    def get(self, name: str) -> type:
        self._load()
        if name not in self._items:
            raise KeyError(f"unknown {self.kind} {name!r}; registered: {', '.join(sorted(self._items))}")
        return self._items[name]

    def names(self) -> list[str]:
        self._load()
        return sorted(self._items)


HUMANS = Registry("human", "hri_bench.humans", "hri_bench.humans")
LEARNERS = Registry("learner", "hri_bench.learners", "hri_bench.learners")
register_human = HUMANS.register
register_learner = LEARNERS.register


def build_human(scenario: Scenario, cfg: Mapping[str, Any], inner_tol: float, inner_max_iter: int,
                first_warm: str = "constant_velocity") -> HumanSimulator:
    """The human of a `human` config (its `name` picks the plugin), solving its best responses to the planner's
    inner tolerances and starting an episode from the planner's `first_human_warm`: the one way a trial, the
    gymnasium env and mb_n's unmodified human are built."""
    human = HUMANS.get(cfg["name"])(scenario, cfg, inner_tol=float(inner_tol), inner_max_iter=int(inner_max_iter))
    human.first_warm = first_warm
    return human
