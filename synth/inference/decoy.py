"""Decoy covers and plans inside a divulged plan (MODEL §4.2, §4.3), by the plan closure.

A p-graph D is a *decoy cover* iff L(D) ∩ L(W) is a union of languages of
plans that solve (W, V_goal) (the observer cannot tell D from a genuine,
nondeterministic plan).  The test of MODEL §4.2: run the plan closure on the
reachable part of W ⊗ D, where an ``obs`` vertex with an observation that W
emits but D lacks counts as red; D is a decoy iff every reachable vertex is
green.  The same world, :func:`inside_world`, has a green start iff some plan
that solves (W, V_goal) lies inside D (its executions in W are executions of
D): the closure's policy then gives one.  Both tests take the solution
concept (MODEL §2.1): with ``"strong-cyclic"`` the closure run is the
strong-cyclic one, and so are the plans.

Like :mod:`synth.inference.verify`, this shares no code with the encodings:
only products and :func:`synth.model.closure.closure`.

Functions
---------
inside_world, is_decoy, plan_inside
"""

from __future__ import annotations

from collections import deque
from typing import Callable, Iterable

from synth.model.closure import closure
from synth.model.pgraph import ACT, OBS, PGraph
from synth.model.problem import STRONG

__all__ = ["BOTTOM", "is_bottom", "inside_world", "is_decoy", "plan_inside"]


class _Bottom:
    """The sink of a derived world: the execution has left D (or met a bad state)."""

    __slots__ = ()

    def __repr__(self) -> str:
        return "⊥"

    def __reduce__(self):
        return "BOTTOM"


#: The sink vertex of :func:`inside_world` (one per type: ``(BOTTOM, "act")``, ...).
BOTTOM = _Bottom()


def is_bottom(state) -> bool:
    """Whether a world vertex is a sink ``⊥`` of :func:`inside_world`, ``(BOTTOM, type)``
    (find-pair's derived world, MODEL §4.3; not the ``"bad"`` sinks)."""
    return isinstance(state, tuple) and len(state) == 2 and state[0] is BOTTOM


def inside_world(W: PGraph, D: PGraph, goal: Iterable, *, label: Callable | None = None,
                 bad: Callable | None = None) -> tuple[PGraph, frozenset]:
    """W ⊗ D (reachable part) with the events W allows and D lacks leading to ``⊥``.

    Parameters
    ----------
    W, D : PGraph
        State-determined, D with one initial vertex.
    goal : iterable
        W's goal vertices; a vertex (w, d, …) is a goal iff w is.
    label : callable, optional
        ``label(tag, image)``: a third component of each vertex, advanced on
        every event by its image (e.g. the observer's state); ``None``: none.
        The start's tag is ``label(None, None)``.
    bad : callable, optional
        ``bad(tag)``: an event of D into a vertex whose tag is bad leads to a
        sink of its own, ``(BOTTOM, type, "bad")``, instead (a plan may not go
        there; the event is D's, so a plan that leaves it out is strictly
        inside D).

    Returns
    -------
    (PGraph, frozenset)
        The derived world (state-determined; vertices (w, d) or (w, d, tag),
        and the sinks ``(BOTTOM, "act")``, ``(BOTTOM, "obs")`` of the events D
        lacks, and those of the bad tags) and its goal vertices.  A plan solves it iff it solves (W, V_goal), lies inside D
        and avoids the bad tags.
    """
    goal = frozenset(goal)
    (w0,) = W.initial
    (d0,) = D.initial
    tag0 = label(None, None) if label is not None else None

    def key(w, d, tag):
        return (w, d) if label is None else (w, d, tag)

    start = key(w0, d0, tag0)
    types = {start: W.types[w0]}
    edges = []
    sinks = {ACT: (BOTTOM, ACT), OBS: (BOTTOM, OBS)}
    used_sinks = set()
    queue = deque([(w0, d0, tag0)])
    while queue:
        w, d, tag = queue.popleft()
        here = key(w, d, tag)
        for e in sorted(W.labels_at(w)):
            (w2,) = W.succ(w, e)
            ds = D.succ(d, e)
            tag2 = label(tag, e) if label is not None else None
            if not ds or (bad is not None and bad(tag2)):
                sink = sinks[W.types[w2]] if not ds else (BOTTOM, W.types[w2], "bad")
                used_sinks.add(sink)
                edges.append((here, sink, e))
                continue
            nxt = key(w2, ds[0], tag2)
            if nxt not in types:
                types[nxt] = W.types[w2]
                queue.append((w2, ds[0], tag2))
            edges.append((here, nxt, e))
    for sink in sorted(used_sinks):
        types[sink] = sink[1]
    goals = frozenset(v for v in types if v[0] in goal)
    return PGraph.build(types, [start], edges), goals


def is_decoy(W: PGraph, D: PGraph, goal: Iterable, solution: str = STRONG) -> bool:
    """Whether D is a decoy cover (MODEL §4.2): every reachable vertex of W ⊗ D is green.

    Green for the concept ``solution`` (MODEL §2.1): a decoy cover of
    strong-cyclic plans when it is ``"strong-cyclic"``.

    >>> from synth.model.pgraph import ACT, OBS, PGraph
    >>> W = PGraph.build({"s": ACT, "o": OBS, "g": ACT, "x": OBS, "dead": ACT}, ["s"],
    ...                  [("s", "o", "go"), ("o", "g", "ok"), ("s", "x", "jump"),
    ...                   ("x", "dead", "fall")])
    >>> plan = PGraph.build({"a": ACT, "b": OBS, "c": ACT}, ["a"], [("a", "b", "go"), ("b", "c", "ok")])
    >>> is_decoy(W, plan, ["g"]), is_decoy(W, W, ["g"])
    (True, False)
    """
    G, goals = inside_world(W, D, goal)
    c = closure(G, goals, solution)
    reachable = {v for v in G.vertices if v[0] is not BOTTOM}
    # observations D lacks lead to ⊥, which is red: exactly the test of MODEL §4.2
    return reachable <= set(c.green)


def plan_inside(W: PGraph, D: PGraph, goal: Iterable, solution: str = STRONG,
                **kw) -> PGraph | None:
    """A plan that solves (W, V_goal) inside D (and avoids ``bad`` tags), or None.

    It solves for the concept ``solution`` (MODEL §2, §2.1).

    The closure's policy on :func:`inside_world`, from the start: at each
    green non-goal ``act`` vertex its action, at each green non-goal ``obs``
    vertex every observation, stopping at goals.  Vertex ids are those of
    the derived world.  Keyword arguments go to :func:`inside_world`.
    """
    G, goals = inside_world(W, D, goal, **kw)
    c = closure(G, goals, solution)
    if not c.solvable:
        return None
    green = set(c.green)
    (start,) = G.initial
    types, edges = {start: G.types[start]}, []
    queue = deque([start])
    while queue:
        v = queue.popleft()
        if v in goals:
            continue
        labels = [c.policy[v]] if G.types[v] == ACT else sorted(G.labels_at(v))
        for e in labels:
            (v2,) = G.succ(v, e)
            assert v2 in green
            edges.append((v, v2, e))
            if v2 not in types:
                types[v2] = G.types[v2]
                queue.append(v2)
    return PGraph.build(types, [start], edges)
