"""Plugin registries for human simulators and learners.

Register with a decorator (``@register_human("name")`` / ``@register_learner("name")``), or from an outside
package through the entry-point groups ``hri_bench.humans`` and ``hri_bench.learners`` (value:
``module:Class``). Every registered name needs a ``conf/<group>/<name>.yaml`` so Hydra can compose it.
"""

from __future__ import annotations

from collections.abc import Callable
from importlib import import_module
from importlib.metadata import entry_points
from typing import TypeVar

T = TypeVar("T")


class Registry:
    """Name -> class, filled by decorators and, lazily, by entry points."""

    def __init__(self, kind: str, group: str, builtins: tuple[str, ...]) -> None:
        self.kind, self.group, self.builtins = kind, group, builtins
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
        for module in self.builtins:
            import_module(module)
        for ep in entry_points(group=self.group):
            if ep.name not in self._items:
                self.register(ep.name)(ep.load())

    def get(self, name: str) -> type:
        self._load()
        if name not in self._items:
            raise KeyError(f"unknown {self.kind} {name!r}; registered: {', '.join(sorted(self._items))}")
        return self._items[name]

    def names(self) -> list[str]:
        self._load()
        return sorted(self._items)


HUMANS = Registry("human", "hri_bench.humans", ("hri_bench.humans.default",))
LEARNERS = Registry("learner", "hri_bench.learners", ("hri_bench.learners.oracle", "hri_bench.learners.constant_velocity"))
register_human = HUMANS.register
register_learner = LEARNERS.register
