"""The size search shared by ``find_divulged`` and ``find_pair`` (MODEL §4, §4.3).

Both ask a bounded model (:class:`synth.encodings.interface.BoundedModel`) for
exactly n vertices, n = lo, lo + 1, …, hi, on one model per capacity N (the
number of vertex slots): the first n with an answer is the minimum.  A model
whose capacity is used up is closed and a wider one built (``grow``), so that
each n is asked once; an attempt may also ask for the same capacity to be
built again (:attr:`Outcome.GROW`: the exact observer model needs more
knowledge slots, ``encodings/sat.md``).  :func:`size_search` is that loop;
what one attempt does (solve, decode, cut, verify, refine) is the caller's.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum
from typing import Any, Callable

__all__ = ["Outcome", "SizeAnswer", "size_search"]


class Outcome(Enum):
    """What one attempt at exactly n vertices answers."""

    FOUND = "sat"          # a verified D with n vertices
    NONE = "unsat"         # none with n vertices: a proof
    UNKNOWN = "unknown"    # the time limit passed
    GROW = "more slots"    # rebuild the model at this capacity, then ask n again

    @property
    def word(self) -> str:
        """The step's ``result`` in the JSON (``sat``, ``unsat``, ``unknown``,
        ``more slots``)."""
        return self.value

    @classmethod
    def of(cls, answer: bool | None) -> "Outcome":
        """A solver's True / False / None as an outcome."""
        return cls.UNKNOWN if answer is None else cls.FOUND if answer else cls.NONE

    def answer(self) -> bool | None:
        """The outcome as a solver's True / False / None (GROW: None, nothing proven)."""
        return {Outcome.FOUND: True, Outcome.NONE: False}.get(self)


@dataclass(frozen=True)
class SizeAnswer:
    """The end of :func:`size_search`: ``outcome`` (FOUND, NONE or UNKNOWN) at size ``n``
    (FOUND: the minimum; NONE: ``hi``, every size up to it refuted; UNKNOWN: the size
    being asked), the attempt's ``found`` value, and for NONE with ``keep`` the last
    model, left open (the caller closes it)."""

    outcome: Outcome
    n: int
    found: Any = None
    model: Any = None


def size_search(lo: int, hi: int, capacity: int, build: Callable[[int], Any],
                attempt: Callable[[Any, int], tuple], grow: Callable[[int], int],
                keep: bool = False) -> SizeAnswer:
    """Ask ``attempt(model, n)`` for n = lo … hi on models ``build(capacity)``.

    ``attempt`` returns (:class:`Outcome`, value).  Past a model's capacity
    the model is closed and ``grow(capacity)`` gives the next one (never asked
    past ``hi``); GROW rebuilds at the same capacity and asks n again.  Needs
    lo ≤ hi and lo ≤ capacity.  Every model is closed but, with ``keep``, the
    last one of a NONE answer.

    >>> class M:
    ...     def __init__(self, N): self.N, self.open = N, True
    ...     def close(self): self.open = False
    >>> built = []
    >>> def build(N):
    ...     built.append(M(N)); return built[-1]
    >>> a = size_search(1, 5, 1, build, lambda m, n: (Outcome.of(n == 3), n), lambda c: 2 * c)
    >>> (a.outcome, a.n, a.found), [m.N for m in built], any(m.open for m in built)
    ((<Outcome.FOUND: 'sat'>, 3, 3), [1, 2, 4], False)
    >>> a = size_search(2, 3, 2, build, lambda m, n: (Outcome.NONE, None), lambda c: c + 1,
    ...                 keep=True)
    >>> a.outcome, a.n, a.model.N, a.model.open
    (<Outcome.NONE: 'unsat'>, 3, 3, True)
    """
    n = lo
    while True:
        model = build(capacity)
        kept = False
        try:
            while n <= capacity and n <= hi:
                outcome, value = attempt(model, n)
                if outcome is Outcome.GROW:
                    break
                if outcome is not Outcome.NONE:
                    return SizeAnswer(outcome, n, value)
                n += 1
            else:
                if capacity >= hi:
                    kept = keep
                    return SizeAnswer(Outcome.NONE, hi, None, model if keep else None)
                capacity = min(grow(capacity), hi)
        finally:
            if not kept:
                model.close()
