"""Stipulations in hindsight: what the observer later concludes about an earlier moment (MODEL §3.1).

For the perfect observer, a disclosed stream u·v of L(W) ∩ L(D) and its
prefix u, the hindsight estimate is

    H(u, u·v) = { w : s·t ∈ L(W) ∩ L(D), h(s) = u, h(t) = v, s reaches w },

the world states at the moment u ended that are consistent with all of u·v.
``later(φ)`` asks φ of H(u, u·v) for every checked u·v and every prefix u;
``later(k, φ)`` only for |v| ≤ k.

One forward construction gives every hindsight estimate.  After u the
observer knows X(u), the (world, D) pairs reached by the executions behind
u.  From each X(u) start the set of triples {(w, w, d) : (w, d) ∈ X(u)};
advance the last two components as the observer does on each image x, keep
the first: after v the set is {(w, w', d') : (w, d) ∈ X(u), (w, d) reaches
(w', d') on some t with h(t) = v}, and its first components are H(u, u·v).
Triple sets are memoised, and the search is breadth-first from all starts
at once, so each set is expanded once, at the least |v| that reaches it:
that |v| decides every ``later(k, ·)`` together, and the work is linear in
the number of triple sets explored.  For scope ``executed`` the key also
holds the (world, P) pairs of the stream, and only triple sets with some
are followed: a stream P cannot produce is not checked, and neither is any
continuation of it.  A triple set whose estimate is a single world state is not
expanded: every later set has that same estimate (H only shrinks and is
never empty), so nothing new can be learnt below it.

Functions
---------
hindsight_nodes, hindsight_estimate, hindsight_violations, is_hindsight, present_tense,
advance (one image further, for :mod:`synth.synthesis.pairs`)

Examples
--------
The observer sees ``a`` then ``x`` or ``y``; ``a`` leads to w1 or w2 (h
merges ``a`` and ``b``), and only w1 emits ``x``: after ``a`` the estimate is
{w1, w2}, and once ``x`` is seen the observer knows it was w1.  (The
streams ``a x`` and ``a y`` end at the same observer state, one start.)

>>> from synth.model.pgraph import PGraph
>>> from synth.model.problem import Problem
>>> W = PGraph.build({"w0": "act", "w1": "obs", "w2": "obs", "w3": "act"}, ["w0"],
...                  [("w0", "w1", "a"), ("w0", "w2", "b"), ("w1", "w3", "x"),
...                   ("w2", "w3", "y")])
>>> p = Problem(W, frozenset(), W, frozenset(), disclosure={"b": "a"})
>>> for n in hindsight_nodes(p, W):
...     print(n.earlier_stream, n.stream, sorted(n.estimate), n.steps)
() () ['w0'] 0
('a',) ('a',) ['w1', 'w2'] 0
('a', 'x') ('a', 'x') ['w3'] 0
('a',) ('a', 'x') ['w1'] 1
('a',) ('a', 'y') ['w2'] 1
>>> sorted(hindsight_estimate(p, W, ("a",), ("a", "y")))
['w2']
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass, field
from functools import cached_property

from synth.inference.streams import (Violation, events_by_image, images_at, materialise,
                                     pair_successors, step_pairs, stream_search)
from synth.model.formula import Later, predicate
from synth.model.pgraph import PGraph
from synth.model.problem import EXECUTED, PERFECT, Problem, Stipulation

__all__ = ["HindsightNode", "hindsight_nodes", "hindsight_estimate", "hindsight_violations",
           "is_hindsight", "present_tense", "advance"]


def is_hindsight(stipulation: Stipulation) -> bool:
    """Whether a stipulation is ``later(φ)`` or ``later(k, φ)`` (MODEL §3.1)."""
    return isinstance(stipulation.formula, Later)


def present_tense(problem: Problem) -> Problem:
    """``problem`` with every ``later(φ)`` and ``later(k, φ)`` replaced by φ (MODEL §3.1).

    A relaxation: H(u, u) is the ordinary estimate of u, so a D that
    satisfies ``later(k, φ)`` satisfies φ on every checked estimate.  Every
    D of ``problem`` is a D of the result, which the encodings and the
    knowledge game can take (they know no ``later``).  Each stipulation
    keeps its text and its index, so explanations name what was written.
    The problem itself is returned when it has no stipulation in hindsight.

    >>> from synth.model.formula import parse
    >>> from synth.model.pgraph import PGraph
    >>> W = PGraph.build({"w0": "act"}, ["w0"], [])
    >>> later = Stipulation("later(2, not w1)", parse("later(2, not w1)"))
    >>> p = present_tense(Problem(W, frozenset(), W, frozenset(), stipulations=(later,)))
    >>> [(s.text, s.formula) for s in p.stipulations]
    [('later(2, not w1)', Not(arg=Atom(name='w1')))]
    """
    if not any(is_hindsight(s) for s in problem.stipulations):
        return problem
    return problem.with_(stipulations=tuple(
        Stipulation(s.text, s.formula.arg) if is_hindsight(s) else s
        for s in problem.stipulations))


@dataclass(frozen=True)
class HindsightNode:
    """One set of triples reached by the construction (see the module docstring).

    ``estimate`` is H(u, u·v), ``state`` the observer state X(u·v) (the
    current (world, D) pairs), ``steps`` the least |v| that reaches this
    set; u·v is a checked stream of the scope.
    ``earlier_stream`` (u) and ``stream`` (u·v) are built on demand: u is
    a shortest stream to its start, v a shortest continuation from there.
    """

    estimate: frozenset
    state: frozenset
    steps: int
    _group: frozenset = field(repr=False)       # ((w, d), frozenset of earlier w) pairs
    _start: object = field(default=None, repr=False, compare=False)   # node of u
    _path: object = field(default=None, repr=False, compare=False)    # node of v

    @property
    def triples(self) -> frozenset:
        """The set of triples (earlier world state, current world state, current D state)."""
        return frozenset((w0, w, d) for (w, d), earlier in self._group for w0 in earlier)

    @cached_property
    def earlier_stream(self) -> tuple:
        """u: a shortest disclosed stream to the start of this node."""
        return materialise(self._start)

    @cached_property
    def stream(self) -> tuple:
        """u·v: the earlier stream continued by a shortest v reaching this node."""
        return self.earlier_stream + materialise(self._path)


def advance(W: PGraph, D: PGraph, group: dict, events: tuple) -> dict:
    """One image further: ``group`` maps each current (world, D) pair to the earlier
    world states behind it; the result maps the pairs reached by one of ``events``."""
    out: dict = {}
    for (w, d), earlier in group.items():
        for nxt in pair_successors(W, D, w, d, events, set()):
            acc = out.get(nxt)
            out[nxt] = earlier if acc is None else acc | earlier
    return out


def _construction(problem: Problem, D: PGraph, scope: str, max_steps: int | None, search):
    """Yield (key, group, estimate, steps, start node, path node) per checked triple set.

    ``key`` is the memo key (the grouped triple set, and the (world, P)
    pairs for scope ``executed``); ``group`` maps each current pair to the
    earlier world states behind it.
    """
    W, P = problem.world, problem.plan
    inv = events_by_image(problem, W.events | D.events | P.events)
    track_q = scope == EXECUTED
    seen: set = set()
    queue: deque = deque()
    for (T, _B, Q), start in search.states:       # u in breadth-first order
        group = {(w, d): frozenset((w,)) for w, d in T}
        key = (frozenset(group.items()), Q)
        if key not in seen and (Q or not track_q):
            seen.add(key)
            queue.append((key, group, 0, start, None))
    while queue:
        key, group, steps, start, path = queue.popleft()
        Q = key[1]
        estimate = frozenset().union(*group.values())
        yield key, group, estimate, steps, start, path
        if len(estimate) == 1 or (max_steps is not None and steps >= max_steps):
            continue
        for x in images_at(problem, W, D, group):
            es = inv[x]
            group2 = advance(W, D, group, es)
            if not group2:
                continue
            Q2 = step_pairs(W, P, Q, es) if track_q else frozenset()
            key2 = (frozenset(group2.items()), Q2)
            if key2 not in seen and (Q2 or not track_q):
                seen.add(key2)
                queue.append((key2, group2, steps + 1, start, (path, x)))


def hindsight_nodes(problem: Problem, divulged: PGraph, *, scope: str | None = None,
                    max_steps: int | None = None) -> tuple[HindsightNode, ...]:
    """Every triple set of the hindsight construction for the perfect observer (MODEL §3.1).

    Parameters
    ----------
    problem : Problem
        W, P, h and (unless ``scope`` overrides it) the scope.
    divulged : PGraph
        The divulged plan D.
    max_steps : int, optional
        Do not continue past |v| = ``max_steps`` (None: no bound).

    Returns
    -------
    tuple of HindsightNode
        The triple sets of checked streams u·v, in breadth-first order: by
        the least |v|, then by the start's position in the observer's
        breadth-first order.  The estimates of the nodes with ``steps ≤ k``
        are exactly the hindsight estimates H(u, u·v) with |v| ≤ k of the
        checked streams.
    """
    scope = problem.scope if scope is None else scope
    search = stream_search(problem, divulged, PERFECT, scope)
    return tuple(HindsightNode(estimate, frozenset(group), steps, key[0], start, path)
                 for key, group, estimate, steps, start, path
                 in _construction(problem, divulged, scope, max_steps, search))


def hindsight_estimate(problem: Problem, divulged: PGraph, earlier: tuple,
                       later: tuple) -> frozenset:
    """H(u, u·v) for one pair of disclosed streams: u = ``earlier``, u·v = ``later``.

    Empty when ``later`` is not a stream of L(W) ∩ L(D).  Raises ValueError
    when ``earlier`` is not a prefix of ``later``.

    >>> from synth.model.pgraph import PGraph
    >>> W = PGraph.build({"w0": "act", "w1": "obs"}, ["w0"], [("w0", "w1", "a")])
    >>> p = Problem(W, frozenset(), W, frozenset())
    >>> sorted(hindsight_estimate(p, W, (), ("a",))), hindsight_estimate(p, W, (), ("b",))
    (['w0'], frozenset())
    """
    earlier, later = tuple(earlier), tuple(later)
    if later[:len(earlier)] != earlier:
        raise ValueError(f"{earlier!r} is not a prefix of {later!r}")
    W, D = problem.world, divulged
    inv = events_by_image(problem, W.events | D.events)
    T = frozenset((w, d) for w in W.initial for d in D.initial)
    for x in earlier:
        T = step_pairs(W, D, T, inv.get(x, ()))
    group = {(w, d): frozenset((w,)) for w, d in T}
    for x in later[len(earlier):]:
        group = advance(W, D, group, inv.get(x, ()))
    return frozenset().union(*group.values())


def _violations(problem: Problem, D: PGraph, scope: str, search) -> list[Violation]:
    tests = [(stip, stip.formula.k, predicate(stip.formula, problem.groups))
             for stip in problem.stipulations if is_hindsight(stip)]
    if not tests:
        return []
    bounds = [k for _, k, _ in tests]
    max_steps = None if None in bounds else max(bounds)
    found: list = []
    reported: set = set()
    for key, group, estimate, steps, start, path in _construction(
            problem, D, scope, max_steps, search):
        for i, (stip, k, holds) in enumerate(tests):
            if (k is None or steps <= k) and (i, key[0]) not in reported and not holds(estimate):
                reported.add((i, key[0]))
                earlier = materialise(start)
                found.append(Violation(stip, frozenset(group), earlier + materialise(path),
                                       estimate, (), earlier_stream=earlier))
    return found


def hindsight_violations(problem: Problem, divulged: PGraph, *, scope: str | None = None,
                         search=None) -> tuple[Violation, ...]:
    """Every violated ``later`` stipulation, with its pair of streams (MODEL §3.1).

    One :class:`~synth.inference.streams.Violation` per (stipulation, triple
    set of the construction) on which the stipulation fails:
    ``earlier_stream`` is u, ``stream`` is u·v (with |v| within the
    stipulation's bound), ``estimate`` is H(u, u·v) and ``state`` the
    observer state after u·v; ``executions`` is left empty (``check`` fills
    it).  This is what a refinement loop turns into constraints.  The
    observer is the perfect one whatever the problem says.  ``search``: the
    perfect observer's :func:`~synth.inference.streams.stream_search` of this
    D and scope, when the caller has it (``check`` does).

    >>> from synth.model.formula import parse
    >>> from synth.model.pgraph import PGraph
    >>> W = PGraph.build({"w0": "act", "w1": "obs", "w2": "obs", "w3": "act"}, ["w0"],
    ...                  [("w0", "w1", "a"), ("w0", "w2", "b"), ("w1", "w3", "x"),
    ...                   ("w2", "w3", "y")])
    >>> later = Stipulation("later(not only(w1))", parse("later(not only(w1))"))
    >>> p = Problem(W, frozenset(), W, frozenset(), disclosure={"b": "a"}, stipulations=(later,))
    >>> [(v.earlier_stream, v.stream, sorted(v.estimate)) for v in hindsight_violations(p, W)]
    [(('a',), ('a', 'x'), ['w1'])]
    """
    scope = problem.scope if scope is None else scope
    if search is None:
        search = stream_search(problem, divulged, PERFECT, scope)
    return tuple(_violations(problem, divulged, scope, search))
