"""The observer of a problem as a type (MODEL §3): perfect, the world, or an explicit filter.

The perfect observer knows W and D and tracks their product; the ``world``
observer and an explicit filter I track a set of their own states, the
belief B, along the disclosed stream (B₀ their initial states, then
:meth:`step`).  :func:`as_observer` turns what a file or a caller names
(``"perfect"``, ``"world"``, a :class:`~synth.model.pgraph.Filter`) into one.

>>> as_observer("perfect").perfect, as_observer("world").name, as_observer(WORLD) is WORLD
(True, 'world', True)
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar, Mapping, Union

from synth.model.pgraph import Filter, PGraph

__all__ = ["PerfectObserver", "WorldObserver", "FilterObserver", "Observer", "PERFECT",
           "WORLD", "as_observer"]


@dataclass(frozen=True)
class PerfectObserver:
    """Knows W and D: its estimate is the set of (w, d) pairs the stream reaches (§3)."""

    perfect: ClassVar[bool] = True
    name: ClassVar[str] = "perfect"

    @property
    def described(self) -> str:
        """The observer as a message names it."""
        return "'perfect'"


@dataclass(frozen=True)
class _Belief:
    """An observer that tracks a belief B over states of its own."""

    perfect: ClassVar[bool] = False

    @property
    def described(self) -> str:
        return f"'{self.name}'"


@dataclass(frozen=True)
class WorldObserver(_Belief):
    """Knows W only: B is the set of world vertices the stream's preimages reach."""

    name: ClassVar[str] = "world"

    def initial(self, world: PGraph) -> frozenset:
        """B₀: W's initial vertices."""
        return frozenset(world.initial)

    def step(self, world: PGraph, B: frozenset, label: str,
             preimage: Mapping[str, "list | tuple | frozenset"]) -> frozenset:
        """B after the disclosed ``label``: W's successors under each event that
        ``preimage`` maps the label back to."""
        return frozenset(t for v in B for e in preimage.get(label, ()) for t in world.succ(v, e))


@dataclass(frozen=True)
class FilterObserver(_Belief):
    """An explicit filter I over the disclosed labels: B is the set of I's states."""

    filter: Filter
    name: ClassVar[str] = "filter"

    @property
    def described(self) -> str:
        return "an explicit filter"

    def initial(self, world: PGraph) -> frozenset:
        """B₀: the filter's initial states."""
        return frozenset(self.filter.initial)

    def step(self, world: PGraph, B: frozenset, label: str, preimage=None) -> frozenset:
        """B after the disclosed ``label``: the filter's successors under it."""
        return frozenset(t for v in B for t in self.filter.succ(v, label))


Observer = Union[PerfectObserver, WorldObserver, FilterObserver]

PERFECT = PerfectObserver()
WORLD = WorldObserver()


def as_observer(value: "Observer | str | Filter") -> Observer:
    """The observer ``value`` names: ``"perfect"``, ``"world"``, a :class:`Filter`, or an
    observer already (returned as it is); ``ValueError`` for anything else.

    >>> as_observer("filter")
    Traceback (most recent call last):
    ...
    ValueError: an observer is 'perfect', 'world', a Filter or an observer, not 'filter'
    """
    if isinstance(value, (PerfectObserver, WorldObserver, FilterObserver)):
        return value
    if isinstance(value, Filter):
        return FilterObserver(value)
    if isinstance(value, str) and value == PERFECT.name:
        return PERFECT
    if isinstance(value, str) and value == WORLD.name:
        return WORLD
    raise ValueError(f"an observer is 'perfect', 'world', a Filter or an observer, "
                     f"not {value!r}")
