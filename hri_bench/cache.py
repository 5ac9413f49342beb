"""Content-addressed cache of datasets and trained models, so repeated trials neither recollect nor retrain.

An entry lives in ``<root>/<kind>/<key>/`` where ``key`` hashes the *spec*: the part of the config that
determines the artifact (e.g. scenario, human, planner, collector and seed for a dataset). The spec is
written beside the files (``spec.json``), and an entry counts only once ``done`` exists, so an interrupted
build is rebuilt rather than half-read. Builds go to a temporary directory and are renamed into place,
which is atomic on one file system: two workers building the same entry both succeed and one copy wins.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import tempfile
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any


def spec_key(spec: Mapping[str, Any]) -> str:
    """Stable 16-hex hash of a JSON-able spec (key order does not matter)."""
    return hashlib.sha256(json.dumps(spec, sort_keys=True, default=str).encode()).hexdigest()[:16]


class ArtifactCache:
    """Directories keyed by spec hash under `root`; `root=None` disables caching (always build, in a temp dir)."""

    def __init__(self, root: str | os.PathLike | None) -> None:
        self.root = None if root is None else Path(root).resolve()

    def entry(self, kind: str, spec: Mapping[str, Any]) -> Path | None:
        """The finished entry's directory, or None if it has not been built (or caching is off)."""
        if self.root is None:
            return None
        path = self.root / kind / spec_key(spec)
        return path if (path / "done").exists() else None

    def get_or_build(self, kind: str, spec: Mapping[str, Any], build: Callable[[Path], None]) -> Path:
        """Directory holding the artifact; `build(dir)` writes it there when it is not cached yet."""
        found = self.entry(kind, spec)
        if found is not None:
            return found
        base = self.root / kind if self.root is not None else Path(tempfile.mkdtemp(prefix="hri_bench_"))
        base.mkdir(parents=True, exist_ok=True)
        tmp = Path(tempfile.mkdtemp(prefix=".building-", dir=base))
        try:
            build(tmp)
            (tmp / "spec.json").write_text(json.dumps(spec, sort_keys=True, indent=1, default=str))
            (tmp / "done").touch()
        except BaseException:
            shutil.rmtree(tmp, ignore_errors=True)
            raise
        if self.root is None:
            return tmp
        final = base / spec_key(spec)
        try:
            os.replace(tmp, final)  # atomic; fails if another worker finished the same entry first
        except OSError:
            shutil.rmtree(tmp, ignore_errors=True)
            if not (final / "done").exists():
                raise
        return final
