"""Plugin registries: built-ins, config files for every name, entry points, clear errors."""

from __future__ import annotations

from pathlib import Path

import pytest

from hri_bench import registry
from hri_bench.registry import HUMANS, LEARNERS, Registry

ROOT = Path(__file__).resolve().parents[1]


def test_builtins_are_registered():
    assert "default" in HUMANS.names()
    assert {"oracle", "constant_velocity"} <= set(LEARNERS.names())


@pytest.mark.parametrize("reg, group", [(HUMANS, "human"), (LEARNERS, "learner")])
def test_every_registered_name_has_a_config_file_naming_it(reg, group):
    for name in reg.names():
        conf = ROOT / "conf" / group / f"{name}.yaml"
        assert conf.exists(), f"{conf} missing"
        assert f"name: {name}" in conf.read_text()


def test_unknown_name_lists_the_registered_ones():
    with pytest.raises(KeyError, match="unknown human 'nope'; registered: .*default"):
        HUMANS.get("nope")


def test_a_name_cannot_be_taken_twice():
    reg = Registry("thing", "hri_bench.none")

    @reg.register("a")
    class A: ...

    with pytest.raises(ValueError, match="registered twice"):
        reg.register("a")(type("B", (), {}))


def test_outside_packages_register_through_entry_points(monkeypatch):
    class FakeEntryPoint:
        name = "from_plugin"

        def load(self):
            return type("PluginHuman", (), {})

    monkeypatch.setattr(registry, "entry_points", lambda group: [FakeEntryPoint()] if group == "test.group" else [])
    reg = Registry("human", "test.group")
    assert reg.get("from_plugin").__name__ == "PluginHuman"
