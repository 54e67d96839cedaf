"""The machine a benchmark ran on, for its report (``benchmarks/*.py``)."""

from __future__ import annotations

import platform
from pathlib import Path

__all__ = ["processor"]


def processor() -> str:
    """The processor's model name (``/proc/cpuinfo``), else what :mod:`platform` says.

    >>> isinstance(processor(), str) and processor() != ""
    True
    """
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine() or "n/a"
