"""A synthesis problem: world, goal, plan, disclosure, observer, stipulations (MODEL §4, §5).

``Problem`` holds the paper's objects: the world W with goal V_goal, the plan
P with V_term, the label map h (``disclosure``), the observer, the scope and
the stipulations.  Load one from a file with :func:`synth.files.io.load_problem`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from types import MappingProxyType
from typing import TYPE_CHECKING, Mapping, Union

from synth.model.pgraph import Filter, PGraph, Vertex

if TYPE_CHECKING:  # pragma: no cover
    from synth.model.formula import Formula

__all__ = ["Problem", "Stipulation", "PERFECT", "WORLD", "DIVULGED", "EXECUTED", "Observer"]

PERFECT = "perfect"
WORLD = "world"
DIVULGED = "divulged"
EXECUTED = "executed"

Observer = Union[str, Filter]   # "perfect", "world" or an explicit filter


@dataclass(frozen=True)
class Stipulation:
    """A stipulation as written (``text``) and parsed (``formula``)."""

    text: str
    formula: "Formula"

    def __str__(self) -> str:
        return self.text


@dataclass(frozen=True, eq=False)
class Problem:
    """(W, V_goal, P, V_term, h, observer, scope, stipulations) of MODEL §4.

    ``disclosure`` is h: events it does not list map to themselves (use
    :meth:`h`).  ``groups`` merges the world's groups and the problem's.
    ``source`` is the file it came from, if any (used in messages).
    """

    world: PGraph
    goal: frozenset
    plan: PGraph
    terminal: frozenset
    disclosure: Mapping[str, str] = field(default_factory=lambda: MappingProxyType({}))
    observer: Observer = PERFECT
    scope: str = DIVULGED
    groups: Mapping[str, frozenset] = field(default_factory=lambda: MappingProxyType({}))
    stipulations: tuple[Stipulation, ...] = ()
    source: str | None = None

    def h(self, event: str) -> str:
        """The disclosed image h(e) of an event."""
        return self.disclosure.get(event, event)

    @property
    def events(self) -> frozenset[str]:
        """The events of W and P."""
        return self.world.alphabet | self.plan.alphabet | self.world.events | self.plan.events

    def with_(self, **changes) -> "Problem":
        """A copy with some fields replaced."""
        fields = {k: getattr(self, k) for k in self.__dataclass_fields__}
        fields.update(changes)
        return Problem(**fields)

    def group_members(self, name: str) -> frozenset[Vertex]:
        return self.groups[name]
