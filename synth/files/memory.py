"""The memory limit of MODEL §5: a file too large for the memory left is refused, naming the limit.

synth holds a whole world in memory.  Before reading a file it compares
:data:`BYTES_PER_BYTE` times the file's size, the least memory that
reading it takes, with what the process may still use (:func:`memory_left`):
the smallest of

- ``SYNTH_MEMORY_LIMIT`` (bytes, or with a suffix ``K``, ``M``, ``G``: powers
  of 1024), a limit the user sets;
- the address-space limit (``ulimit -v``, ``RLIMIT_AS``) less what the
  process has mapped;
- the control group's ``memory.max`` less its ``memory.current`` (cgroup v2);
- the system's ``MemAvailable`` (``/proc/meminfo``).

A file that cannot fit is an :class:`~synth.errors.InputError` (exit 2)
naming the file, its size and the limit.  Memory that runs out later (an
estimate is a lower bound) is reported the same way by the command line, as
an input too large, never as a bug.

>>> parse_size("512M")
536870912
>>> parse_size("1.5G")
1610612736
"""

from __future__ import annotations

import os
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Mapping

from synth.errors import InputError

__all__ = ["LIMIT_VARIABLE", "BYTES_PER_BYTE", "Room", "parse_size", "memory_left",
           "require_room", "mib"]

LIMIT_VARIABLE = "SYNTH_MEMORY_LIMIT"
#: Reading a JSON file of n bytes takes at least this many times n bytes: the text, and
#: what is parsed from it.  Measured (``benchmarks/arrays.py`` worlds, 17 and 177 MB):
#: about 5× with the array reader, about 29× with the reference reader.
BYTES_PER_BYTE = 2
_UNITS = {"": 1, "K": 1 << 10, "M": 1 << 20, "G": 1 << 30, "T": 1 << 40}
_SIZE = re.compile(r"\s*(\d+(?:\.\d+)?)\s*([KMGT]?)(?:I?B)?\s*\Z", re.IGNORECASE)


@dataclass(frozen=True)
class Room:
    """``bytes`` the process may still use, and the limit that says so (``source``)."""

    bytes: int
    source: str


def mib(n: int) -> str:
    """``n`` bytes in MiB, for messages."""
    return f"{n / (1 << 20):,.0f} MiB" if n >= 1 << 20 else f"{n:,} bytes"


def parse_size(text: str) -> int:
    """Bytes in ``text``: a number with an optional suffix K, M, G, T (powers of 1024)."""
    m = _SIZE.match(text)
    if m is None:
        raise ValueError(f"not a size: {text!r} (a number of bytes, or with K, M, G, T)")
    return int(float(m.group(1)) * _UNITS[m.group(2).upper()])


def _status_kib(path: Path, key: str) -> int | None:
    """The ``key:`` line of a ``/proc`` status-like file, in KiB."""
    try:
        for row in path.read_text().splitlines():
            if row.startswith(key + ":"):
                return int(row.split()[1])
    except (OSError, ValueError, IndexError):
        return None
    return None


def _cgroup_left(cgroup: Path) -> int | None:
    try:
        high = (cgroup / "memory.max").read_text().strip()
        if high == "max":
            return None
        return int(high) - int((cgroup / "memory.current").read_text().strip())
    except (OSError, ValueError):
        return None


def memory_left(environ: Mapping[str, str] | None = None, *, proc: Path = Path("/proc"),
                cgroup: Path = Path("/sys/fs/cgroup")) -> Room | None:
    """The least of the limits of the module docstring, or ``None`` when none is known.

    Raises :class:`~synth.errors.InputError` for a ``SYNTH_MEMORY_LIMIT`` that is no size.
    """
    environ = os.environ if environ is None else environ
    rooms = []
    given = environ.get(LIMIT_VARIABLE, "").strip()
    if given:
        try:
            rooms.append(Room(parse_size(given), f"{LIMIT_VARIABLE}={given}"))
        except ValueError as err:
            raise InputError(str(err), key=LIMIT_VARIABLE, value=given) from None
    try:
        import resource
        soft, _ = resource.getrlimit(resource.RLIMIT_AS)
    except (ImportError, OSError, ValueError):  # pragma: no cover - not a POSIX system
        soft = -1
    if soft >= 0:
        mapped = _status_kib(proc / "self" / "status", "VmSize")
        rooms.append(Room(soft - (mapped or 0) * 1024, f"the address-space limit "
                                                       f"(ulimit -v) of {mib(soft)}"))
    left = _cgroup_left(cgroup)
    if left is not None:
        rooms.append(Room(left, "the control group's memory.max"))
    available = _status_kib(proc / "meminfo", "MemAvailable")
    if available is not None:
        rooms.append(Room(available * 1024, "the system's MemAvailable"))
    return min(rooms, key=lambda r: r.bytes) if rooms else None


def require_room(path: str | os.PathLike, size: int, room: Room | None = None) -> None:
    """Refuse the file ``path`` of ``size`` bytes when reading it cannot fit (MODEL §5).

    >>> require_room("w.json", 3 << 20, Room(4 << 20, "SYNTH_MEMORY_LIMIT=4M"))
    Traceback (most recent call last):
    ...
    synth.errors.InputError: w.json: the file (3 MiB) needs at least 6 MiB of memory to read, and 4 MiB are left under SYNTH_MEMORY_LIMIT=4M
    """
    room = memory_left() if room is None else room
    need = BYTES_PER_BYTE * size
    if room is not None and need > room.bytes:
        raise InputError(f"the file ({mib(size)}) needs at least {mib(need)} of memory to "
                         f"read, and {mib(max(room.bytes, 0))} are left under {room.source}",
                         file=str(path))
