"""File locks and checksum manifests: what any on-disk cache needs to be shared by processes and to heal itself.

`file_lock(path)` is an exclusive ``fcntl.flock`` on a lock file (one per cached entry): processes on one
machine, and on the nodes of a cluster whose shared file system supports locks (NFSv4, Lustre, GPFS), take
turns building an entry instead of racing. `write_manifest(dir)` records the SHA-256 and size of every file
of a directory, and `check_manifest(dir, manifest)` says what differs, so a truncated or overwritten file is
found when the entry is loaded rather than by the code that parses it.
"""

from __future__ import annotations

import errno
import fcntl
import hashlib
import json
import os
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

CHUNK = 1 << 20


def sha256_file(path: Path) -> str:
    """Hex SHA-256 of a file's bytes."""
    h = hashlib.sha256()
    with open(path, "rb") as f:
        while block := f.read(CHUNK):
            h.update(block)
    return h.hexdigest()


def manifest_of(directory: Path, exclude: frozenset[str] = frozenset()) -> dict[str, dict[str, int | str]]:
    """{relative path: {"sha256", "size"}} of every file under `directory` (names in `exclude` at the top left out)."""
    out: dict[str, dict[str, int | str]] = {}
    for p in sorted(directory.rglob("*")):
        rel = p.relative_to(directory).as_posix()
        if p.is_file() and rel not in exclude:
            out[rel] = {"sha256": sha256_file(p), "size": p.stat().st_size}
    return out


def write_manifest(directory: Path, name: str) -> None:
    """Write the manifest of `directory`'s files (all but `name` itself) as JSON into `directory/name`."""
    files = manifest_of(directory, frozenset({name}))
    tmp = directory / f".{name}.tmp"
    tmp.write_text(json.dumps({"files": files}, indent=1, sort_keys=True))
    os.replace(tmp, directory / name)


def read_manifest(path: Path) -> dict[str, dict[str, int | str]] | None:
    """The files recorded in a manifest file, or None if it is missing or not a manifest."""
    try:
        data = json.loads(path.read_text())
    except (OSError, ValueError):
        return None
    files = data.get("files") if isinstance(data, dict) else None
    return files if isinstance(files, dict) else None


def check_manifest(directory: Path, name: str) -> str | None:
    """None if `directory` holds exactly the files its manifest `name` records, else what is wrong (one phrase)."""
    files = read_manifest(directory / name)
    if files is None:
        return f"no valid checksum manifest ({name})"
    for rel, want in files.items():
        p = directory / rel
        try:
            size = p.stat().st_size
            if size != want.get("size"):
                return f"{rel}: {size} bytes, {want.get('size')} expected"
            if sha256_file(p) != want.get("sha256"):
                return f"{rel}: checksum mismatch"
        except FileNotFoundError:
            return f"{rel}: missing"
        except OSError as e:
            return f"{rel}: unreadable ({e.strerror or e})"
    return None


class LockError(OSError):
    """A lock file that cannot be created or locked (unwritable directory, file system without locks)."""


@contextmanager
def file_lock(path: Path, wait: bool = True) -> Iterator[bool]:
    """Hold an exclusive flock on `path` (created if needed). Yields True once held; with `wait=False` it yields
    False at once when another process holds it (the caller then skips what the lock guards)."""
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o644)
    except OSError as e:
        raise LockError(e.errno, f"cannot create lock file {path}: {e.strerror or e}") from e
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | (0 if wait else fcntl.LOCK_NB))
        except OSError as e:
            if wait or e.errno not in (errno.EWOULDBLOCK, errno.EAGAIN):
                raise LockError(e.errno, f"cannot lock {path}: {e.strerror or e}") from e
            yield False
            return
        os.ftruncate(fd, 0)
        os.write(fd, f"{os.getpid()} {time.time():.0f}\n".encode())  # who holds it, for a human looking
        try:
            yield True
        finally:
            fcntl.flock(fd, fcntl.LOCK_UN)
    finally:
        os.close(fd)
