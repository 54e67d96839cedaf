"""Child processes that end with their parent (``synth bench`` runs, a portfolio's racers).

A run's child must not outlive a ``synth bench`` (or ``benchmarks/scale.py``)
that was killed, nor a portfolio's child its portfolio, whatever signal
killed the parent: the child watches its parent's pid.
"""

from __future__ import annotations

import os
import threading
import time

__all__ = ["PARENT_VARIABLE", "exit_with_parent"]

#: The environment variable through which a parent tells its child its pid.
PARENT_VARIABLE = "SYNTH_BENCH_PARENT"


def exit_with_parent(poll: float = 0.5) -> None:
    """End this process as soon as its parent has gone (a watch thread reads ``os.getppid``).

    A run's child must not outlive a ``synth bench`` (or ``benchmarks/scale.py``)
    that was killed, nor a portfolio's child its portfolio
    (:mod:`synth.bench.portfolio` calls this too): its parent changes (to
    init or a subreaper) when the parent dies, whatever signal killed it.  The
    parent's pid comes from the environment variable :data:`PARENT_VARIABLE`
    when the bench runner (or the portfolio) set it, so that a parent killed
    before this call is noticed too.
    """
    parent = int(os.environ.get(PARENT_VARIABLE) or os.getppid())

    def watch() -> None:
        while os.getppid() == parent:
            time.sleep(poll)
        os._exit(3)
    threading.Thread(target=watch, daemon=True, name="exit-with-parent").start()
