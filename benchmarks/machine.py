"""The machine a benchmark ran on, for its results header: numbers from different CPUs are not comparable."""

from __future__ import annotations

import os
import platform
from pathlib import Path


def cpu_model() -> str:
    """The CPU's model name (/proc/cpuinfo on Linux, else what platform reports), e.g. 'AMD EPYC'."""
    info = Path("/proc/cpuinfo")
    if info.is_file():
        for line in info.read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    return platform.processor() or "unknown CPU"


def describe() -> str:
    """'cpu=<model> cpus=<n>' for a results header line."""
    return f"cpu={cpu_model()!r} cpus={os.cpu_count()}"
