"""Monotonicity of stipulations in the estimate, read off their syntax (MODEL §3).

A formula is *increasing* when true on E implies true on every E' ⊇ E, and
*decreasing* when true on E implies true on every E' ⊆ E.  Both the cuts of
``find_disclosure`` (``encodings/disclosure.md``) and the knowledge game in
hindsight (:mod:`synth.synthesis.delayed`, ``encodings/knowledge.md``,
theorem H) rest on it.  Pure functions of the formula, no solver.

Functions
---------
polarity, conjuncts
"""

from __future__ import annotations

from synth.model.formula import And, Atom, Const, Count, Formula, Later, Not, SetTest, fold

__all__ = ["polarity", "conjuncts"]


def polarity(formula: Formula) -> tuple[bool, bool]:
    """(increasing, decreasing): a sound syntactic test of monotonicity in the estimate.

    Increasing: true on E implies true on every E' ⊇ E; decreasing: true on
    E implies true on every E' ⊆ E.  ``later(φ)`` has the polarity of φ.
    A False answer means "not shown", not "not monotone".

    Examples
    --------
    >>> from synth.model.formula import parse
    >>> [polarity(parse(t)) for t in ("not only(a)", "any(y) -> only(y)", "atmost(1, {a, b})",
    ...                               "later(2, a & all({b}))", "true", "exactly(1, a)", "a <-> b")]
    [(True, False), (False, True), (False, True), (True, False), (True, True), (False, False), (False, False)]
    """
    def leaf(f):
        if isinstance(f, SetTest):
            return (f.kind != "only", f.kind == "only")
        if isinstance(f, Count):
            return (f.kind == "atleast", f.kind == "atmost")
        if isinstance(f, Const):
            return (True, True)
        assert isinstance(f, Atom), f
        return (True, False)

    def node(f, values):
        kind = type(f).__name__
        if isinstance(f, Not):
            inc, dec = values[0]
            return (dec, inc)
        if kind in ("And", "Or"):
            return (all(v[0] for v in values), all(v[1] for v in values))
        if kind == "Implies":
            (li, ld), (ri, rd) = values
            return (ld and ri, li and rd)
        if isinstance(f, Later):
            return values[0]
        (li, ld), (ri, rd) = values     # Iff: monotone only when both sides are constant
        const = li and ld and ri and rd
        return (const, const)

    return fold(formula, leaf, node)


def conjuncts(formula: Formula) -> list[Formula]:
    """The conjuncts of ``formula``, nested ``&`` flattened (itself when it is no ``&``).

    >>> from synth.model.formula import parse
    >>> [str(type(c).__name__) for c in conjuncts(parse("a & (b & not c) & (d | e)"))]
    ['Atom', 'Atom', 'Not', 'Or']
    """
    out, todo = [], [formula]
    while todo:
        f = todo.pop()
        if isinstance(f, And):
            todo.extend(reversed(f.args))
        else:
            out.append(f)
    return out
