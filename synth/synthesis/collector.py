"""CPython's cyclic garbage collector during a search: collections made rare, then as
they were.

A size search builds models of millions of clauses and checks candidates by
graphs of thousands of observer states; nearly everything it allocates lives
on or is freed by reference counting, yet under CPython's default thresholds
(a collection every 700 new container objects, a full one whenever the heap
has grown by a quarter) the collector took over a third of the CPU time of
``find_divulged`` on a 10 × 10 grid (``benchmarks/RESULTS.md``, *grids up to
10 × 10*).  The console script sets the same thresholds for its whole process
(:func:`synth.files.io.tune_collector`); :func:`rare_collections` gives them
to a library call, and gives the interpreter its own back afterwards.
"""

from __future__ import annotations

import gc
from contextlib import contextmanager
from typing import Iterator

__all__ = ["LARGE_HEAP_THRESHOLDS", "rare_collections"]

#: The collector's thresholds for code that builds large models (mypy's setting; the
#: console script's, ``synth.files.io.LARGE_HEAP_THRESHOLDS``, which sits in a layer above).
LARGE_HEAP_THRESHOLDS = (200_000, 30, 30)


@contextmanager
def rare_collections() -> Iterator[None]:
    """Inside, the collector's thresholds are at least :data:`LARGE_HEAP_THRESHOLDS`
    (a caller's higher ones, or a disabled collector, are left as they are); on
    leaving, the thresholds before are restored.  Cycles are still collected,
    only less often.  The thresholds are the interpreter's: two searches in
    threads of one process share them.

    >>> before = gc.get_threshold()
    >>> with rare_collections():
    ...     gc.get_threshold()[0] >= LARGE_HEAP_THRESHOLDS[0]
    True
    >>> gc.get_threshold() == before
    True
    """
    before = gc.get_threshold()
    gc.set_threshold(*(max(a, b) for a, b in zip(before, LARGE_HEAP_THRESHOLDS)))
    try:
        yield
    finally:
        gc.set_threshold(*before)
