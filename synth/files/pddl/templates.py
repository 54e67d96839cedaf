"""Action schemas compiled once into functions of a binding (grounding, MODEL §1–§2).

Grounding (:mod:`synth.files.pddl.task`) turns a schema's precondition and
effect into ground formulas and effects for each binding of its parameters.
Walking the ``pddl`` package's formula objects for every binding repeats the
same work (names lowercased, predicates and objects looked up, arities
checked) hundreds of thousands of times when a schema has that many
bindings (rectangle-tireworld's ``ghostTeleport ?x ?y ?x2 ?y2``: 810 000).
:func:`compile_formula` and :func:`compile_effect` do that work once and
return a function of the tuple of parameter values that builds the same
ground formula or effect as the grounder's walk: the same folding of
constants (:func:`junction`, :func:`negation`, :func:`effects`) in the same
order.  They return None for whatever they do not compile exactly
(quantifiers, an undeclared predicate, a wrong arity, an unbound variable,
an unknown object, an unsupported feature): the grounder then walks the
schema as before, and reports the error if there is one.
tests/test_pddl_templates.py compares both on random tasks.

Functions
---------
compile_formula, compile_effect, junction, negation, effects

Data
----
NOTHING
"""

from __future__ import annotations

from typing import Callable, Iterable, Mapping

from pddl.logic.base import And, Imply, Not, OneOf, Or
from pddl.logic.effects import When
from pddl.logic.predicates import EqualTo, Predicate
from pddl.logic.terms import Variable

__all__ = ["compile_formula", "compile_effect", "junction", "negation", "effects", "NOTHING"]

#: The empty effect.
NOTHING: tuple = ("and", ())

Compiled = Callable[[tuple], object]


def negation(f: object) -> object:
    """``not f`` of a ground formula, constants folded and double negations removed."""
    if f is True or f is False:
        return not f
    return f[1] if f[0] == "not" else ("not", f)


def junction(kind: str, parts: Iterable[object]) -> object:
    """``and``/``or`` of ``parts``, with constants folded and one-part junctions unwrapped."""
    absorbing = kind == "or"
    kept = []
    for p in parts:
        if p is absorbing:
            return absorbing
        if p is not (not absorbing):
            kept.append(p)
    if not kept:
        return not absorbing
    return kept[0] if len(kept) == 1 else (kind, tuple(kept))


def effects(kind: str, parts: Iterable[object]) -> object:
    """``and``/``oneof`` of ground effects, empty ones dropped, one part unwrapped."""
    kept = tuple(p for p in parts if p != NOTHING)
    return kept[0] if len(kept) == 1 else (kind, kept)


class _Refused(Exception):
    """Something :func:`compile_formula` does not compile exactly."""


class _Compiler:
    def __init__(self, params: list[str], predicates: Mapping[str, int], objects: Mapping,
                 fluents: frozenset, static: set):
        self.index = {p: i for i, p in enumerate(params)}   # dict(zip(…)): the last wins
        self.predicates, self.objects = predicates, objects
        self.fluents, self.static = fluents, static

    def term(self, t) -> tuple:
        name = str(t.name).lower()
        if isinstance(t, Variable):
            if name not in self.index:
                raise _Refused
            return (True, self.index[name])
        if name not in self.objects:
            raise _Refused
        return (False, name)

    def atom(self, pred) -> Compiled:
        name = str(pred.name).lower()
        if name not in self.predicates:
            raise _Refused
        terms = tuple(self.term(t) for t in pred.terms)
        if len(terms) != self.predicates[name]:
            raise _Refused
        head = (name,)
        if all(var for var, _ in terms):
            at = tuple(x for _, x in terms)
            return lambda v: head + tuple([v[x] for x in at])
        return lambda v: head + tuple([v[x] if var else x for var, x in terms])

    def formula(self, f) -> Compiled:
        if f is None:
            return lambda v: True
        if isinstance(f, Predicate):
            atom = self.atom(f)
            if str(f.name).lower() in self.fluents:
                return lambda v: ("atom", atom(v))
            static = self.static
            return lambda v: atom(v) in static
        if isinstance(f, EqualTo):
            (lv, lx), (rv, rx) = self.term(f.left), self.term(f.right)
            return lambda v: (v[lx] if lv else lx) == (v[rx] if rv else rx)
        if isinstance(f, Not):
            g = self.formula(f.argument)
            return lambda v: negation(g(v))
        if isinstance(f, (And, Or)):
            kind = "and" if isinstance(f, And) else "or"
            parts = tuple(self.formula(g) for g in f.operands)
            return lambda v: junction(kind, (g(v) for g in parts))
        if isinstance(f, Imply):
            left, right = (self.formula(g) for g in f.operands)
            return lambda v: junction("or", (negation(left(v)), right(v)))
        raise _Refused

    def effect(self, e) -> Compiled:
        if e is None:
            return lambda v: NOTHING
        if isinstance(e, Predicate):
            atom = self.atom(e)
            return lambda v: ("add", atom(v))
        if isinstance(e, Not) and isinstance(e.argument, Predicate):
            atom = self.atom(e.argument)
            return lambda v: ("del", atom(v))
        if isinstance(e, And):
            parts = tuple(self.effect(x) for x in e.operands)
            return lambda v: effects("and", [x(v) for x in parts])
        if isinstance(e, OneOf):
            parts = tuple(self.effect(x) for x in e.operands)
            return lambda v: ("oneof", tuple([x(v) for x in parts]))
        if isinstance(e, When):
            cond, eff = self.formula(e.condition), self.effect(e.effect)

            def when(v):
                c = cond(v)
                if c is False:
                    return NOTHING
                g = eff(v)
                return g if c is True else ("when", c, g)
            return when
        raise _Refused


def compile_formula(f, params: list[str], predicates: Mapping[str, int], objects: Mapping,
                    fluents: frozenset, static: set) -> Compiled | None:
    """The function ``values → ground formula`` of the condition ``f`` over the parameters
    ``params`` (lowercased names), or None when ``f`` is not compiled exactly."""
    try:
        return _Compiler(params, predicates, objects, fluents, static).formula(f)
    except _Refused:
        return None


def compile_effect(e, params: list[str], predicates: Mapping[str, int], objects: Mapping,
                   fluents: frozenset, static: set) -> Compiled | None:
    """The function ``values → ground effect`` of the effect ``e``, or None (see
    :func:`compile_formula`)."""
    try:
        return _Compiler(params, predicates, objects, fluents, static).effect(e)
    except _Refused:
        return None
