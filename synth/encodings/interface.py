"""The one interface the search driver sees of every solver model (MODEL §4).

Two kinds of model implement it, in each back end (``sat``, ``cpsat``,
``ilp``):

- a *bounded* model: D with at most N vertices (``SatEncoding``,
  ``CpSatEncoding``, ``IlpEncoding``, and the exact perfect-observer models);
  ``solve(n)`` asks for exactly n vertices;
- a *reached-set* model: existence at any size for an explicit or ``world``
  observer (``SatReachedSets``, ``CpSatReachedSets``, ``IlpReachedSets``);
  it ignores ``n``.

Every stipulation constraint carries a selector, keyed ``(stipulation index,
where)``; ``solve`` switches on the selectors ``keys`` (all when ``None``),
so that the driver can shrink an unsatisfiable set (explanations of
``none``).
"""

from __future__ import annotations

from synth.deadline import NO_DEADLINE, Deadline
from typing import Any, Iterable, Mapping, Protocol, runtime_checkable

__all__ = ["SolverModel", "BoundedModel"]


@runtime_checkable
class SolverModel(Protocol):
    """What the driver calls on any model (bounded or reached-set)."""

    name: str
    selectors: Mapping[tuple, Any]

    def solve(self, n: int | None = None, keys: Iterable[tuple] | None = None,
              deadline: Deadline = NO_DEADLINE) -> bool | None:
        """True (a model), False (none: a proof) or None (``deadline`` passed).

        ``n``: exactly n vertices (bounded models; ``None``: at most N).
        ``keys``: the selectors switched on (``None``: all of them).
        """

    def core_selectors(self) -> list:
        """The keys of the selectors in the core of the last unsatisfiable solve."""

    @property
    def size(self) -> tuple[int, int]:
        """(variables, clauses or constraints) of the model as built so far."""

    def close(self) -> None:
        """Free the solver."""


@runtime_checkable
class BoundedModel(SolverModel, Protocol):
    """A model of D with at most ``N`` vertices."""

    N: int
    streams: list
    #: executions numbered by the lower bound's clique, or None (``sat.md``, family 3)
    anchors: tuple | None

    def decode(self) -> dict:
        """The last model's D: ``{"n", "act": [...], "delta": {(d, e): d2}}``."""

    def cut_unfounded(self, D: dict) -> int:
        """Add loop formulas for reachability the model claims but D lacks; the count."""

    def add_stream(self, stream: tuple) -> None:
        """The exact constraint of the perfect observer on one disclosed stream (CEGAR)."""

    def add_hindsight(self, index: int, earlier: tuple, stream: tuple) -> None:
        """The exact constraint of stipulation ``index`` in hindsight on one pair of
        streams u = ``earlier``, u·v = ``stream`` (MODEL §3.1), under its selector."""
