"""Stipulations as solver literals: one compiler for every back end (MODEL §3).

A back end (CNF for ``sat``, CP-SAT literals for ``cpsat``, MIP binaries for
``ilp``) provides the small :class:`Gates` interface; :func:`compile_formula`
turns a stipulation into one literal of that back end, equivalent to the
formula on an estimate whose membership is given by literals, and
:func:`require_stipulations` adds ``sel ∧ active → Φ_i(E)`` for every
stipulation i of a problem.  The traversal of the formula is iterative, so
deep formulas compile without recursion.

The estimate is a mapping ``w → literal`` over the world vertices that may be
in E (a vertex not in the mapping is not in E).  Several vertices may share
one literal (the knowledge game does so for vertices it treats alike).

Classes
-------
Gates, Lower, PythonConstants (the constants of a back end whose constants are Python booleans)

Data
----
BOOLEANS
    Python booleans as a back end (evaluates a formula; counts what it reads).

Functions
---------
compile_formula, require_stipulations, hindsight_estimate, cut_in_hindsight, decided
"""

from __future__ import annotations

from typing import Any, Callable, Hashable, Iterable, Mapping, Protocol

from synth.model.formula import (And, Atom, Const, Count, Formula, Iff, Implies, Later, Not, Or,
                                 SetTest, members)

__all__ = ["Gates", "Lower", "BOOLEANS", "compile_formula", "require_stipulations", "memoised_layer",
           "hindsight_estimate", "cut_in_hindsight", "decided", "PythonConstants"]

Lit = Any


class Gates(Protocol):
    """What :func:`compile_formula` needs from a back end.

    Constants are back-end literals too (``const(True)``); every gate may
    simplify (``or_`` of a true literal is the true constant, and so on).
    """

    def const(self, value: bool) -> Lit:
        """The constant literal ``value``."""

    def value_of(self, lit: Lit) -> bool | None:
        """``True``/``False`` when ``lit`` is a constant, else ``None``."""

    def neg(self, lit: Lit) -> Lit:
        """The negation of ``lit``."""

    def or_(self, lits: Iterable[Lit]) -> Lit:
        """A literal equivalent to the disjunction of ``lits``."""

    def and_(self, lits: Iterable[Lit]) -> Lit:
        """A literal equivalent to the conjunction of ``lits``."""

    def iff(self, a: Lit, b: Lit) -> Lit:
        """A literal equivalent to ``a ↔ b``."""

    def at_least(self, lits: list, k: int) -> Lit:
        """A literal equivalent to "at least ``k`` of ``lits`` are true" (repeats count)."""

    def clause(self, lits: list) -> None:
        """Require the disjunction of ``lits`` (empty: unsatisfiable)."""


def decided(lits: Iterable[Lit], unit: bool) -> tuple[list, Lit]:
    """The inputs of an ``or_`` (``unit`` False) or ``and_`` (``unit`` True) over literals
    whose constants are Python booleans, without the constant ``unit``; and the gate's
    literal when it needs no new one (``not unit`` if an input is, ``unit`` if none is
    left, the input if one is), else ``None``."""
    lits = [x for x in lits if x is not unit]
    if any(x is (not unit) for x in lits):
        return lits, not unit
    if not lits:
        return lits, unit
    if len(lits) == 1:
        return lits, lits[0]
    return lits, None


class PythonConstants:
    """``const`` and ``value_of`` of a back end whose constants are Python booleans, as
    :func:`decided` folds them (cpsat's ``Lits``, ilp's ``_Mip``)."""

    @staticmethod
    def const(value: bool):
        return bool(value)

    @staticmethod
    def value_of(x):
        return x if isinstance(x, bool) else None


class _Booleans:
    """Python booleans as :class:`Gates`: formulas evaluated, no clauses made."""
    const = staticmethod(bool)
    value_of = staticmethod(bool)
    neg = staticmethod(lambda a: not a)
    or_ = staticmethod(any)
    and_ = staticmethod(all)
    iff = staticmethod(lambda a, b: a == b)
    at_least = staticmethod(lambda lits, k: sum(map(bool, lits)) >= k)
    clause = staticmethod(lambda lits: None)


BOOLEANS = _Booleans()


class Lower(Protocol):
    """Lower bounds of an estimate, for :func:`compile_formula`'s ``lower``.

    Each literal may be true only when what it says holds of the real E, and
    can be true whenever it does.
    """

    def any(self, ws: list) -> Lit:
        """A literal that implies "some vertex of ``ws`` is in E"."""

    def each(self, ws: list) -> list:
        """For each vertex of ``ws``, a literal that implies "it is in E"."""


def compile_formula(g: Gates, formula: Formula, estimate: Mapping[Hashable, Lit],
                    groups: Mapping[str, Iterable], lower: Lower | None = None) -> Lit:
    """A literal of ``g`` equivalent to ``formula`` on the estimate E.

    Parameters
    ----------
    g : Gates
    formula : Formula
    estimate : mapping
        World vertex → literal "the vertex is in E", for every vertex that
        may be in E; any other vertex is not in E.
    groups : mapping
        Group name → members (a NAME in it is a group, MODEL §3).
    lower : Lower, optional
        With it, ``estimate`` need only hold upper bounds (its literal is
        true whenever the vertex is in E, and may be true when it is not),
        and ``lower`` gives the lower bounds.  The formula is compiled by
        polarity: a vertex's membership that the formula needs to hold
        (it occurs under an even number of negations) is read from
        ``lower``, one it needs not to hold from ``estimate``.  The literal
        returned then implies the formula on the real E, and is equivalent
        to it when the bounds are exact (so ``sel → literal`` loses no D).

    Returns
    -------
    A literal (possibly a constant) of ``g``.

    Raises
    ------
    ValueError
        For ``later(...)`` (MODEL §3.1): a hindsight estimate is no estimate
        of one observer state, so no literal of E expresses it.  The search
        gives the encodings the present-tense problem
        (:func:`synth.inference.hindsight.present_tense`) and checks every
        candidate in hindsight itself.

    Examples
    --------
    With plain Python booleans as the back end:

    >>> class Bools:
    ...     const = staticmethod(bool); value_of = staticmethod(bool)
    ...     neg = staticmethod(lambda a: not a)
    ...     or_ = staticmethod(any); and_ = staticmethod(all)
    ...     iff = staticmethod(lambda a, b: a == b)
    ...     at_least = staticmethod(lambda lits, k: sum(lits) >= k)
    >>> from synth.model.formula import parse
    >>> f = parse("any(yard) -> only(yard)")
    >>> compile_formula(Bools(), f, {"B": True, "K": False}, {"yard": {"B", "F"}})
    True
    >>> compile_formula(Bools(), f, {"B": True, "K": True}, {"yard": {"B", "F"}})
    False
    """
    if isinstance(formula, Later):
        raise ValueError("later(...) has no encoding: give the encodings the present-tense "
                         "problem (synth.inference.hindsight.present_tense)")
    E = _Reading(g, estimate, groups, lower)
    # post-order with an explicit stack: (node, polarity, children done?)
    done: dict[tuple, Lit] = {}
    stack = [(formula, True, False)]
    while stack:
        f, pos, expanded = stack.pop()
        ks = E.kids(f, pos)
        if not ks and not isinstance(f, (And, Or)):
            done[id(f), pos] = E.leaf(f, pos)
            continue
        if not expanded:
            stack.append((f, pos, True))
            stack.extend((c, p, False) for c, p in reversed(ks) if (id(c), p) not in done)
            continue
        done[id(f), pos] = _connective(g, f, [done[id(c), p] for c, p in ks], E.bounds)
    return done[id(formula), True]


class _Reading:
    """How :func:`compile_formula` reads the estimate: "w ∈ E" from ``estimate`` (its
    upper bounds, with ``lower``), "some / each w ∈ E" from ``lower`` at positive
    polarity when given; the literal of each leaf, and the polarity of each child."""

    def __init__(self, g: Gates, estimate: Mapping[Hashable, Lit],
                 groups: Mapping[str, Iterable], lower: Lower | None):
        self.g, self.estimate, self.groups, self.lower = g, estimate, groups, lower
        self.false = g.const(False)
        self.bounds = lower is not None

    def up(self, w) -> Lit:
        return self.estimate.get(w, self.false)

    def low_any(self, ws) -> Lit:
        ws = [w for w in ws if w in self.estimate]
        if self.bounds and ws:
            return self.lower.any(ws)
        return self.up(ws[0]) if len(ws) == 1 else self.g.or_([self.up(w) for w in ws])

    def low_each(self, ws) -> list:
        inside = [w for w in ws if w in self.estimate]
        got = dict(zip(inside, self.lower.each(inside))) if self.bounds else self.estimate
        return [got.get(w, self.false) for w in ws]

    def at_least(self, S, k, pos) -> Lit:
        """At least k of S are in E, at polarity ``pos``."""
        if pos and self.bounds and k == 1:
            return self.low_any(S)
        inside = [w for w in S if w in self.estimate]
        return self.g.at_least(self.low_each(inside) if pos else [self.up(w) for w in inside],
                               k)

    def leaf(self, f: Formula, pos: bool) -> Lit:
        """The literal of a leaf (a constant, a name, a set test or a count) at ``pos``."""
        g, up, low_any, low_each = self.g, self.up, self.low_any, self.low_each
        if isinstance(f, Const):
            return g.const(bool(f.value))
        if isinstance(f, Atom):
            S = _sorted(self.groups[f.name]) if f.name in self.groups else [f.name]
            return low_any(S) if pos else g.or_([up(w) for w in S])
        named = members(f.names, self.groups)
        if isinstance(f, SetTest) and f.kind == "only":
            outside = [w for w in self.estimate if w not in named]
            if pos:
                return g.and_([g.neg(up(w)) for w in outside])
            return g.neg(low_any(outside))
        S = _sorted(named)
        if isinstance(f, SetTest):
            if f.kind == "any":
                return low_any(S) if pos else g.or_([up(w) for w in S if w in self.estimate])
            return g.and_(low_each(S) if pos else [up(w) for w in S])     # all
        if isinstance(f, Count):
            if f.kind == "atleast":
                return self.at_least(S, f.k, pos)
            atmost = g.neg(self.at_least(S, f.k + 1, not pos))
            if f.kind == "atmost":
                return atmost
            return g.and_([self.at_least(S, f.k, pos), atmost])
        raise TypeError(f"not a formula: {f!r}")   # pragma: no cover

    def kids(self, f: Formula, pos: bool) -> list:
        """(child, polarity) pairs; without bounds every polarity is True."""
        bounds = self.bounds
        if isinstance(f, Not):
            return [(f.arg, not pos or not bounds)]
        if isinstance(f, (And, Or)):
            return [(c, pos) for c in f.args]
        if isinstance(f, Implies):
            return [(f.left, not pos or not bounds), (f.right, pos)]
        if isinstance(f, Iff):
            same = [(f.left, pos), (f.right, pos)]
            return same + [(f.left, not pos), (f.right, not pos)] if bounds else same
        return []


def _connective(g: Gates, f: Formula, vals: list, bounds: bool) -> Lit:
    """The literal of a connective from its children's, in :meth:`_Reading.kids`' order."""
    if isinstance(f, Not):
        return g.neg(vals[0])
    if isinstance(f, And):
        return g.and_(vals)
    if isinstance(f, Or):
        return g.or_(vals)
    if isinstance(f, Implies):
        return g.or_([g.neg(vals[0]), vals[1]])
    if not bounds:
        return g.iff(vals[0], vals[1])
    # (a ∧ b) ∨ (¬a ∧ ¬b), each side read at its own polarity
    return g.or_([g.and_(vals[:2]), g.and_([g.neg(vals[2]), g.neg(vals[3])])])


def _sorted(ws: Iterable) -> list:
    return sorted(ws, key=str)


def require_stipulations(g: Gates, stipulations, groups, estimate: Mapping, active: Lit,
                         where: Hashable, selectors: dict,
                         new_selector: Callable[[tuple], Lit], only=None,
                         lower: Lower | None = None) -> None:
    """``sel(i, where) ∧ active → Φ_i(E)`` for every stipulation i (the indices in
    ``only``, if given).

    ``selectors`` maps (i, where) to the selector literal (an assumption the
    driver switches on), created with ``new_selector((i, where))`` the first
    time; ``active`` says that the observer state exists (a constant
    ``True`` for one that always does).  Stipulations that hold on E whatever
    the literals get no constraint.  With ``lower`` (see :func:`compile_formula`),
    ``estimate`` and ``active`` need only be upper bounds.
    """
    if g.value_of(active) is False:
        return
    for i in range(len(stipulations)) if only is None else only:
        stip = stipulations[i]
        f = compile_formula(g, stip.formula, estimate, groups, lower)
        if g.value_of(f) is True:
            continue
        key = (i, where)
        sel = selectors.get(key)
        if sel is None:
            sel = selectors[key] = new_selector(key)
        clause = [g.neg(sel)]
        if g.value_of(active) is not True:
            clause.append(g.neg(active))
        if g.value_of(f) is not False:
            clause.append(f)
        g.clause(clause)


def memoised_layer(cache: dict, stream: tuple, step: Callable[[Mapping, tuple], Mapping]
                   ) -> Mapping:
    """The stream layer of ``stream``, unrolled from its longest prefix in ``cache``
    (which holds the empty stream's) by ``step(layer, prefix)`` (the layer one image
    before ``prefix`` → ``prefix``'s, whose last image is ``prefix[-1]``), each new
    prefix's layer cached: the counterexamples of one round share prefixes."""
    i = len(stream)
    while stream[:i] not in cache:
        i -= 1
    layer = cache[stream[:i]]
    for i in range(i, len(stream)):
        layer = cache[stream[:i + 1]] = step(layer, stream[:i + 1])
    return layer


def hindsight_estimate(g: Gates, inst, layer: Callable[[tuple], Mapping], edge: Callable,
                       N: int, earlier: tuple, stream: tuple) -> tuple[dict, Lit]:
    """The hindsight estimate H(u, u·v) of MODEL §3.1 as literals, u = ``earlier`` a
    prefix of the disclosed stream u·v = ``stream`` (``encodings/sat.md``, family 10,
    *in hindsight*).

    ``layer(prefix)`` is the back end's stream layer ``{(w, d): q}`` (q: some s with
    h(s) = prefix reaches (w, d) in W ⊗ D, exact); ``edge(d, e, d2)`` its literal of
    D's edge d –e→ d2.  Backwards from the end of u·v, c(w, d) says that from (w, d)
    the rest of the stream can still be produced; H(w) ⇔ ∨_d q(|u|, w, d) ∧ c(w, d).
    Returns ({w: H(w)}, active) with active ⇔ H ≠ ∅ ⇔ u·v is a stream of W ⊗ D.
    """
    index = {x: i for i, x in enumerate(inst.images)}
    true = g.const(True)
    reach = {wd: true for wd in layer(stream)}
    for j in range(len(stream) - 1, len(earlier) - 1, -1):
        support: dict = {}
        steps = inst.stream_step(list(layer(stream[:j])), index[stream[j]])
        for w2, preds in steps.items():
            for d2 in range(N):
                c = reach.get((w2, d2))
                if c is None:
                    continue
                for w, d, e in preds:
                    support.setdefault((w, d), []).append(g.and_([edge(d, e, d2), c]))
        reach = {wd: g.or_(lits) for wd, lits in support.items()}
    parts: dict = {}
    for (w, d), q in layer(earlier).items():
        if (w, d) in reach:
            parts.setdefault(w, []).append(g.and_([q, reach[w, d]]))
    estimate = {w: g.or_(lits) for w, lits in parts.items()}
    return estimate, g.or_(list(estimate.values()))


def cut_in_hindsight(model, g: Gates, edge: Callable, index: int, earlier: tuple,
                     stream: tuple) -> None:
    """Stipulation ``index`` in hindsight on the pair of streams u = ``earlier``,
    u·v = ``stream``: (sel ∧ H ≠ ∅) → φ(H(u, u·v)), φ its present tense, once per
    pair (the ``add_hindsight`` of every bounded model; ``sat.md``, family 10).

    ``model`` has ``inst``, ``N``, ``hindsight_cuts`` (the pairs cut so far),
    ``stream_layer(prefix)`` and ``stipulation_constraints(estimate, active, where,
    only)``; ``g`` and ``edge`` as for :func:`hindsight_estimate`.
    """
    key = (index, tuple(earlier), tuple(stream))
    if key in model.hindsight_cuts:
        return
    model.hindsight_cuts.append(key)
    estimate, active = hindsight_estimate(g, model.inst, model.stream_layer, edge, model.N,
                                          key[1], key[2])
    model.stipulation_constraints(estimate, active, ("hindsight",) + key[1:], only=(index,))
