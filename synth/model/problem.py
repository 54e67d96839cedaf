"""A synthesis problem: world, goal, plan, disclosure, observer, stipulations (MODEL §4, §5).

``Problem`` holds the paper's objects: the world W with goal V_goal, the plan
P with V_term (both optional: docs/MODEL.md §4.3 searches for P), the label
map h (``disclosure``) and the options it may choose from
(``disclosure_options``, §4.4), the observer, the scope and the
stipulations.  Load one from a file with :func:`synth.files.io.load_problem`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from types import MappingProxyType
from typing import TYPE_CHECKING, Mapping

from synth.errors import InputError
from synth.model.observer import PERFECT, WORLD, Observer, as_observer
from synth.model.pgraph import PGraph

if TYPE_CHECKING:  # pragma: no cover
    from synth.model.formula import Formula

__all__ = ["Problem", "Stipulation", "PERFECT", "WORLD", "DIVULGED", "EXECUTED", "Observer",
           "STRONG", "STRONG_CYCLIC", "SOLUTIONS", "check_solution"]

DIVULGED = "divulged"
EXECUTED = "executed"

#: The solution concepts of MODEL §2: strong plans (the seed's, the default)
#: and strong-cyclic plans (MODEL §2.1).
STRONG = "strong"
STRONG_CYCLIC = "strong-cyclic"
SOLUTIONS = (STRONG, STRONG_CYCLIC)


def check_solution(solution: str) -> str:
    """``solution`` if it names a concept of :data:`SOLUTIONS`, else ValueError."""
    if solution not in SOLUTIONS:
        raise ValueError(f"unknown solution concept {solution!r}; expected one of "
                         f"{', '.join(SOLUTIONS)}")
    return solution


@dataclass(frozen=True)
class Stipulation:
    """A stipulation as written (``text``) and parsed (``formula``)."""

    text: str
    formula: "Formula"

    def __str__(self) -> str:
        return self.text


def _empty() -> Mapping:
    return MappingProxyType({})


@dataclass(frozen=True, eq=False)
class Problem:
    """(W, V_goal, P, V_term, h, observer, scope, stipulations) of MODEL §4.

    ``plan`` may be None (no plan given, MODEL §4.3); ``terminal`` is then
    None too, and otherwise defaults to the plan's vertices without
    out-edges.  ``disclosure`` is h: events it does not list map to
    themselves (use :meth:`h`).  ``disclosure_options`` maps an event to the
    (label, weight) pairs it may be disclosed as (MODEL §4.4).  ``groups``
    merges the world's groups and the problem's.  ``observer`` is an
    :mod:`synth.model.observer` type; ``"perfect"``, ``"world"`` or a ``Filter`` given
    here become one.  ``solution`` is the solution concept every "solves" follows
    (MODEL §2, §2.1): ``"strong"`` or ``"strong-cyclic"``.  ``source`` is the file it
    came from, if any (used in messages); ``warnings`` are the located
    messages about inputs that were accepted but look wrong (MODEL §5).

    Examples
    --------
    >>> W = PGraph.build({"w0": "act", "w1": "obs"}, ["w0"], [("w0", "w1", "go")])
    >>> p = Problem(W, frozenset({"w1"}), W)
    >>> sorted(p.terminal), p.h("go")
    (['w1'], 'go')
    >>> Problem(W, frozenset({"w1"})).require_plan("solves")
    Traceback (most recent call last):
    ...
    synth.errors.InputError: plan: the problem has no plan, and solves needs one
    """

    world: PGraph
    goal: frozenset
    plan: PGraph | None = None
    terminal: frozenset | None = None
    disclosure: Mapping[str, str] = field(default_factory=_empty)
    observer: Observer = PERFECT
    scope: str = DIVULGED
    groups: Mapping[str, frozenset] = field(default_factory=_empty)
    stipulations: tuple[Stipulation, ...] = ()
    source: str | None = None
    disclosure_options: Mapping[str, tuple[tuple[str, int], ...]] = field(default_factory=_empty)
    warnings: tuple[str, ...] = ()
    solution: str = STRONG

    def __post_init__(self) -> None:
        check_solution(self.solution)
        object.__setattr__(self, "observer", as_observer(self.observer))
        if self.plan is None:
            if self.terminal is not None:
                raise ValueError("terminal vertices need a plan")
        elif self.terminal is None:
            object.__setattr__(self, "terminal",
                               frozenset(v for v in self.plan.vertices if not self.plan.out(v)))

    def h(self, event: str) -> str:
        """The disclosed image h(e) of an event."""
        return self.disclosure.get(event, event)

    @property
    def events(self) -> frozenset[str]:
        """The events of W and P (of W alone when there is no plan)."""
        graphs = (self.world,) if self.plan is None else (self.world, self.plan)
        return frozenset().union(*(g.alphabet | g.events for g in graphs))

    def require_plan(self, what: str) -> PGraph:
        """The plan P; an :class:`InputError` naming the problem file if there is none.

        ``what`` (a command or function name) says who needs it.
        """
        if self.plan is None:
            raise InputError(f"the problem has no plan, and {what} needs one", file=self.source,
                             key="plan")
        return self.plan

    def require_strong(self, what: str) -> None:
        """An :class:`InputError` naming the problem file unless the concept is strong.

        For the searches whose encodings know strong plans only (``what``
        names the command); MODEL §2.1, §4.3.
        """
        if self.solution != STRONG:
            raise InputError(f"{what} searches strong plans only: the solution concept "
                             f"'{self.solution}' (MODEL §2.1) is not yet supported there",
                             file=self.source, key="solution", value=self.solution)

    def with_(self, **changes) -> "Problem":
        """A copy with some fields replaced; a new ``plan`` without ``terminal``
        gets the default terminal vertices (its sinks), or none without a plan."""
        fields = {k: getattr(self, k) for k in self.__dataclass_fields__}
        if "plan" in changes and "terminal" not in changes:
            fields["terminal"] = None
        fields.update(changes)
        return Problem(**fields)
