"""The house's import rules: every import points down (read from the source, so a new module is checked too)."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parent.parent / "hri_bench"


def imports() -> dict[str, set[str]]:
    """Module -> the hri_bench modules it imports (at any depth of the file, TYPE_CHECKING blocks included)."""
    found: dict[str, set[str]] = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
        module = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
        names: set[str] = set()
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("hri_bench"):
                names.add(node.module)
            elif isinstance(node, ast.Import):
                names.update(a.name for a in node.names if a.name.startswith("hri_bench"))
        found[module] = names
    return found


IMPORTS = imports()


def under(module: str, package: str) -> bool:
    return module == package or module.startswith(package + ".")


def offenders(where: str, allowed) -> list[str]:
    return [f"{m} imports {i}" for m, targets in IMPORTS.items() if under(m, where)
            for i in sorted(targets) if not allowed(i)]


@pytest.mark.parametrize("floor, may_import", [
    ("hri_bench.world", ("hri_bench.world",)),
    ("hri_bench.planning", ("hri_bench.world", "hri_bench.planning")),
    ("hri_bench.irl", ("hri_bench.world", "hri_bench.planning", "hri_bench.irl", "hri_bench.data")),
])
def test_the_lower_floors_import_only_what_is_below_them(floor, may_import):
    assert offenders(floor, lambda i: any(under(i, p) for p in may_import)) == []


def test_learner_families_import_the_common_base_and_never_each_other():
    families = ["tom", "blackbox", "ppo", "baselines"]
    for family in families:
        others = [f"hri_bench.learners.{f}" for f in families if f != family]
        assert offenders(f"hri_bench.learners.{family}", lambda i, others=others: not any(under(i, o) for o in others)) == []
    assert offenders("hri_bench.learners.base", lambda i: not under(i, "hri_bench.learners")
                     or i == "hri_bench.learners.base") == []


def test_only_the_trial_imports_learners_and_then_only_their_base():
    outside = {m: t for m, t in IMPORTS.items() if not under(m, "hri_bench.learners")}
    uses = {m: sorted(i for i in t if under(i, "hri_bench.learners")) for m, t in outside.items()}
    assert {m: i for m, i in uses.items() if i} == {"hri_bench.trial": ["hri_bench.learners.base"]}
