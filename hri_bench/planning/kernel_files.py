"""The compiled kernels' files: load a library, lock one while it compiles, name the CPU it is built for.

Nothing here changes what a kernel computes, so this module is not among planning/kernels.py's SOURCES:
editing it recompiles nothing. A warm process loads libraries without importing torch._inductor (about
1.2 CPU-s, a twentieth of a 50-episode oracle trial): the loader is libtorch's, and the vector ISA that
inductor picks for this CPU is remembered in the kernel cache.
"""

from __future__ import annotations

import contextlib
import fcntl
import hashlib
import logging
import os
import platform
import re
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import torch

log = logging.getLogger(__name__)

_ISA: dict[Path, str] = {}  # kernel cache directory -> this machine's key part, once per process
# inductor names an ISA in one or more words (e.g. "avx512 avx512_vnni" on a CPU with VNNI): words, single spaces
_KEY = re.compile(r"[\w.-]+( [\w.-]+)*")


def machine(root: Path) -> str:
    """The CPU the compiled code is specialised for (architecture and inductor's vector ISA), remembered in
    `root` by a fingerprint of the CPU and torch, so that only the first process on a machine asks inductor."""
    if root not in _ISA:
        memo = root / f"isa-{_fingerprint()}.txt"
        try:
            text = memo.read_text().strip()
        except OSError:
            text = ""
        if not (text.startswith(f"{platform.machine()}-") and _KEY.fullmatch(text)):  # missing or corrupt
            from torch._inductor import cpu_vec_isa

            text = f"{platform.machine()}-{cpu_vec_isa.pick_vec_isa()}"
            tmp = memo.with_name(f".{os.getpid()}-{memo.name}")
            tmp.write_text(text + "\n")
            os.replace(tmp, memo)  # atomic: another process reads the old file or the new one, never half
        _ISA[root] = text
    return _ISA[root]


def _fingerprint() -> str:
    """What inductor's ISA pick depends on: the CPU (model and feature flags), torch, its capability override."""
    cpu = ""
    info = Path("/proc/cpuinfo")
    if info.is_file():
        lines = info.read_text().split("\n\n", 1)[0].splitlines()  # the first processor's block
        cpu = "\n".join(line for line in lines if line.startswith(("model name", "flags")))
    text = repr((platform.machine(), platform.processor(), cpu, torch.__version__,
                 os.environ.get("ATEN_CPU_CAPABILITY")))
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def load(path: Path) -> Callable[..., Any] | None:
    """The library at `path` (its flat entry point), or None if it is missing or unreadable (a corrupt file
    is moved aside, so the caller compiles it again)."""
    if not path.exists():
        return None
    try:
        # libtorch's loader of an AOTInductor package, as torch._inductor.aoti_load_package builds it (model
        # "model", one runner, CPU), without importing inductor. boxed_run is the flat entry point: the
        # packaged model's __call__ re-parses its pytree specs on every call (~60 us), more than a small
        # kernel computes.
        return torch._C._aoti.AOTIModelPackageLoader(str(path), "model", False, 1, -1).boxed_run
    except Exception as e:  # noqa: BLE001 - any failure to load means: compile again
        aside = path.with_name(f"{path.name}.corrupt-{int(time.time())}")
        os.replace(path, aside)
        log.warning("hri_bench: compiled kernel %s could not be loaded (%s): moved to %s, compiling again",
                    path, type(e).__name__, aside.name)
        return None


@contextlib.contextmanager
def locked(path: Path) -> Iterator[None]:
    """An exclusive advisory lock on `path` (created if needed) for the duration of the block."""
    with open(path, "a+") as handle:
        fcntl.flock(handle, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(handle, fcntl.LOCK_UN)
