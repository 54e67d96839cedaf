"""Running on a Dask cluster: one way to connect, for the benchmarks and the portfolio.

:func:`dask_client` accepts what ``--scheduler`` may name (a ``tcp://``
address, a ``distributed.LocalCluster`` or a ``distributed.Client``) and
yields a client, closing it afterwards if it opened it; a missing
``distributed`` package or an unreachable scheduler is bad input (exit 2).
"""

from __future__ import annotations

from contextlib import contextmanager
from typing import Any, Iterator

from synth.errors import InputError

__all__ = ["dask_client"]


@contextmanager
def dask_client(scheduler: Any, key: str = "--scheduler") -> Iterator[Any]:
    """A ``distributed.Client`` for ``scheduler`` (closed on exit if opened here)."""
    try:
        from distributed import Client
    except ImportError:
        raise InputError("the Dask scheduler needs dask[distributed]: pip install 'synth[bench]'",
                         key=key, value=str(scheduler)) from None
    if isinstance(scheduler, Client):
        yield scheduler
        return
    address = getattr(scheduler, "scheduler_address", scheduler)
    try:
        client = Client(address, timeout="15s")
    except Exception as e:
        raise InputError(f"cannot connect to the Dask scheduler: {e}", key=key,
                         value=str(address)) from None
    try:
        yield client
    finally:
        client.close()
