"""Content-addressed cache of datasets and trained models, so repeated trials neither recollect nor retrain.

An entry lives in ``<root>/<kind>/<key>/`` where ``key`` hashes the *spec*: the part of the config that
determines the artifact (e.g. scenario, human, planner, collector and seed for a dataset). The spec is
written beside the files (``spec.json``). An entry counts only once its ``done`` mark exists, and the mark
is a checksum manifest of every file (hri_bench/integrity.py): an entry is verified each time it is used, and
one that fails (a truncated or overwritten file, a file its loader cannot read, a mark from an older version)
is moved aside to ``<root>/.corrupt/<kind>/`` with one warning line naming it, then rebuilt.

Builders of one entry take turns on a lock file (``<root>/.locks/<kind>/<key>.lock``): the first builds,
the others wait and then load its result, so joblib workers and array tasks sharing a cache build an entry
once. A build goes to a temporary directory (``<root>/.tmp/``) renamed into place, so an interrupted build
leaves no entry.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import sys
import tempfile
import time
from collections.abc import Callable, Iterator, Mapping
from contextlib import contextmanager
from pathlib import Path
from typing import Any, TypeVar

from hri_bench.integrity import LockError, check_manifest, file_lock, write_manifest

T = TypeVar("T")
DONE = "done"  # the mark of a finished entry: a checksum manifest of its files


class CacheError(RuntimeError):
    """A cache entry that can be neither read nor rebuilt (e.g. a cache_dir that became unwritable)."""


def spec_key(spec: Mapping[str, Any]) -> str:
    """Stable 16-hex hash of a JSON-able spec (key order does not matter)."""
    return hashlib.sha256(json.dumps(spec, sort_keys=True, default=str).encode()).hexdigest()[:16]


def warn(message: str) -> None:
    """One warning line on stderr, in the project's format."""
    print(f"hri_bench: warning: {message}", file=sys.stderr, flush=True)


class ArtifactCache:
    """Directories keyed by spec hash under `root`; `root=None` disables caching (always build, in a temp dir)."""

    def __init__(self, root: str | os.PathLike | None) -> None:
        self.root = None if root is None else Path(root).resolve()

    def path(self, kind: str, spec: Mapping[str, Any]) -> Path:
        """Where the entry of `spec` lives (whether or not it exists)."""
        assert self.root is not None
        return self.root / kind / spec_key(spec)

    def entry(self, kind: str, spec: Mapping[str, Any]) -> Path | None:
        """The finished, verified entry's directory, or None if it is not there (or caching is off)."""
        if self.root is None:
            return None
        path = self.path(kind, spec)
        return path if check_manifest(path, DONE) is None else None

    def get_or_build(self, kind: str, spec: Mapping[str, Any], build: Callable[[Path], None],
                     load: Callable[[Path], T] | None = None) -> Path | T:
        """The entry's directory, built by `build(dir)` if it is missing or corrupt; with `load`, `load(dir)`.

        A verified entry that `load` cannot read is moved aside and rebuilt once (then the error stands).
        """
        if self.root is None:
            tmp = Path(tempfile.mkdtemp(prefix="hri_bench_"))
            self._build_into(tmp, spec, build)
            return load(tmp) if load is not None else tmp
        path = self._ensure(kind, spec, build)
        if load is None:
            return path
        try:
            return load(path)
        except Exception as e:  # noqa: BLE001 - any failure to read the files means the entry is unusable
            reason = f"cannot be read: {type(e).__name__}: {' '.join(str(e).split())[:200]}"
            with self._locked(kind, spec):
                if check_manifest(path, DONE) is None:  # still the entry that failed (nobody rebuilt it meanwhile)
                    self._quarantine(path, reason)
            return load(self._ensure(kind, spec, build))

    def offer(self, kind: str, spec: Mapping[str, Any], build: Callable[[Path], None]) -> bool:
        """Build the entry if it is missing and no other process is building it; never waits. True if built."""
        if self.root is None or self.entry(kind, spec) is not None:
            return False
        with self._locked(kind, spec, wait=False) as held:
            if not held or self.entry(kind, spec) is not None:
                return False
            self._build_locked(kind, spec, build)
            return True

    # ------------------------------------------------------------------ internals
    @contextmanager
    def _locked(self, kind: str, spec: Mapping[str, Any], wait: bool = True) -> Iterator[bool]:
        """The entry's lock (see `file_lock`); a lock that cannot be taken is a CacheError naming cache_dir."""
        assert self.root is not None
        try:
            with file_lock(self.root / ".locks" / kind / f"{spec_key(spec)}.lock", wait) as held:
                yield held
        except LockError as e:
            raise CacheError(f"cache_dir {self.root}: {e.strerror}") from e

    def _ensure(self, kind: str, spec: Mapping[str, Any], build: Callable[[Path], None]) -> Path:
        """The verified entry, built (under its lock) if missing, moved aside and rebuilt if corrupt."""
        path = self.path(kind, spec)
        if check_manifest(path, DONE) is None:
            return path  # the common case: no lock needed to read an immutable, verified entry
        with self._locked(kind, spec):
            if path.exists():
                problem = check_manifest(path, DONE)
                if problem is None:
                    return path  # another process built it while we waited
                self._quarantine(path, problem)
            self._build_locked(kind, spec, build)
            return path

    def _build_locked(self, kind: str, spec: Mapping[str, Any], build: Callable[[Path], None]) -> None:
        """Build into <root>/.tmp/ and rename into place (the caller holds the lock, so leftovers of an
        interrupted build of this entry are nobody's: they are removed first)."""
        assert self.root is not None
        final, prefix = self.path(kind, spec), f"{kind}-{spec_key(spec)}-"
        try:
            tmp_root = self.root / ".tmp"
            tmp_root.mkdir(parents=True, exist_ok=True)
            for stale in tmp_root.glob(prefix + "*"):
                shutil.rmtree(stale, ignore_errors=True)
            tmp = Path(tempfile.mkdtemp(prefix=prefix, dir=tmp_root))
            final.parent.mkdir(parents=True, exist_ok=True)
        except OSError as e:
            raise CacheError(f"cache_dir {self.root}: cannot write a {kind} entry ({e.strerror or e})") from e
        self._build_into(tmp, spec, build)
        if final.exists():  # corrupt, found by `offer`
            self._quarantine(final, check_manifest(final, DONE) or "replaced")
        os.replace(tmp, final)

    @staticmethod
    def _build_into(tmp: Path, spec: Mapping[str, Any], build: Callable[[Path], None]) -> None:
        try:
            build(tmp)
            (tmp / "spec.json").write_text(json.dumps(spec, sort_keys=True, indent=1, default=str))
            write_manifest(tmp, DONE)
        except BaseException:
            shutil.rmtree(tmp, ignore_errors=True)
            raise

    def _quarantine(self, path: Path, problem: str) -> None:
        """Move a bad entry to <root>/.corrupt/<kind>/ (one warning line naming both places)."""
        assert self.root is not None
        dest = self.root / ".corrupt" / path.parent.name / f"{path.name}.{time.strftime('%Y%m%dT%H%M%S')}.{os.getpid()}"
        try:
            dest.parent.mkdir(parents=True, exist_ok=True)
            os.replace(path, dest)
        except OSError as e:
            raise CacheError(f"cache entry {path} is unusable ({problem}) and cannot be moved aside "
                             f"({e.strerror or e}): delete it") from e
        warn(f"cache entry {path} is corrupt ({problem}): moved to {dest}, rebuilding")
