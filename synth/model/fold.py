"""Folding a formula without recursion, and the ropes its text is built from (MODEL §3).

Every traversal of a stipulation (``str``, ``repr``, ``==``, its names, its
evaluation, its compilation into solver literals) is a :func:`fold`: a post-order
walk over ``children()`` with an explicit stack, so no formula is too deep.  The
tree itself is :mod:`synth.model.formula`'s; a node here is anything with ``_leaf``
(true for a leaf) and ``children()``.  :func:`flatten` joins a rope (a string or a
tuple of ropes) in linear time.

Classes
-------
Node

Functions
---------
fold, flatten
"""

from __future__ import annotations

from typing import Callable, Protocol, TypeVar

__all__ = ["fold", "flatten", "Node"]

T = TypeVar("T")


class Node(Protocol):
    """What :func:`fold` reads of a tree node (a ``synth.model.formula.Formula``)."""

    _leaf: bool

    def children(self) -> tuple: ...


def fold(formula: Node, leaf: Callable[[Node], T], node: Callable[[Node, tuple], T]) -> T:
    """Fold ``formula`` bottom-up, without recursion.

    Parameters
    ----------
    formula : Formula
        The tree to fold.
    leaf : callable
        ``leaf(f)`` gives the value of a leaf: :class:`Const`, :class:`Atom`,
        :class:`SetTest` or :class:`Count`.
    node : callable
        ``node(f, values)`` gives the value of any other node (:class:`Not`,
        :class:`And`, :class:`Or`, :class:`Implies`, :class:`Iff`,
        :class:`Later`, including an ``And``/``Or`` without arguments);
        ``values`` is the tuple of the values of ``f.children()``, in order.

    Returns
    -------
    The value of ``formula``.

    Notes
    -----
    The calls come in post-order: every child (left to right) before its
    parent, so ``leaf`` and ``node`` may also record things as they go.  A
    sub-formula object that occurs several times in the tree is folded once
    and its value reused.  Time and extra memory are linear in the number of
    distinct nodes, whatever the depth.

    Examples
    --------
    >>> from synth.model.formula import parse
    >>> f = parse("a & not (b | c) -> d")
    >>> fold(f, lambda g: 1, lambda g, vs: 1 + sum(vs))       # number of nodes
    8
    >>> fold(f, lambda g: 0, lambda g, vs: 1 + max(vs, default=0))   # depth
    4
    >>> fold(f, str, lambda g, vs: f"{type(g).__name__}({', '.join(vs)})")
    'Implies(And(a, Not(Or(b, c))), d)'
    """
    memo: dict[int, object] = {}
    stack = [formula]
    while stack:
        f = stack[-1]
        key = id(f)
        if key in memo:
            stack.pop()
            continue
        if f._leaf:
            stack.pop()
            memo[key] = leaf(f)
            continue
        kids = f.children()
        pending = [c for c in kids if id(c) not in memo]
        if pending:
            stack.extend(reversed(pending))
            continue
        stack.pop()
        memo[key] = node(f, tuple(memo[id(c)] for c in kids))
    return memo[id(formula)]   # type: ignore[return-value]


def flatten(rope) -> str:
    """The text of a rope: a string or a tuple of ropes (built in linear time)."""
    out: list[str] = []
    stack = [rope]
    while stack:
        r = stack.pop()
        if isinstance(r, str):
            out.append(r)
        else:
            stack.extend(reversed(r))
    return "".join(out)
