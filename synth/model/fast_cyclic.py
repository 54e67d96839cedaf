"""The strong-cyclic closure (MODEL §2.1) on :class:`~synth.model.arrays.GraphArrays`.

The same set S, distances and policy π as the reference
(``synth.model.closure._cyclic``), which walks the dict-of-dicts adjacency
of a :class:`~synth.model.pgraph.PGraph`; here each step takes a whole
frontier of vertices at once with numpy.  S is the greatest set of MODEL
§2.1, so the order in which vertices leave it does not change it; the
distances are those of a backward breadth-first search inside S, which do
not depend on the order either; π[v] is the smallest action into S that
shortens the distance.

Functions
---------
cyclic_set, backward_levels, incident

>>> from synth.model.arrays import arrays_of
>>> from synth.model.pgraph import ACT, OBS, PGraph
>>> w = PGraph.build({"s": ACT, "o": OBS, "g": ACT, "d": ACT}, ["s"],
...                  [("s", "o", "try"), ("o", "g", "ok"), ("o", "s", "slip"),
...                   ("s", "o", "jump")])
>>> A = arrays_of(w)
>>> keep, policy = cyclic_set(A, np.array([False, False, True, False]))
>>> keep.tolist(), [A.labels[x] if x >= 0 else None for x in policy.tolist()]
([True, True, True, False], ['jump', None, None, None])
"""

from __future__ import annotations

import numpy as np

from synth.model.arrays import INDEX, Adjacency, GraphArrays
from synth.model.fast_ops import incident

__all__ = ["cyclic_set", "backward_levels"]

#: Frontiers smaller than this are stepped vertex by vertex in Python (a numpy call
#: costs microseconds whatever its size: a long chain of tiny frontiers would pay it
#: once per vertex).
SMALL = 48


def backward_levels(r: Adjacency, sources: np.ndarray, inside: np.ndarray) -> np.ndarray:
    """The distance of each vertex to ``sources`` (indices) along transitions, walking the
    reverse adjacency ``r`` (``r.end`` = the predecessors), through vertices where the
    boolean ``inside`` holds; -1 for a vertex that does not reach them.  Sources are at
    distance 0 whether inside or not."""
    dist = np.full(len(r.ptr) - 1, -1, INDEX)
    dist[sources] = 0
    frontier = np.asarray(sources, INDEX)
    level, lists = 0, None
    while len(frontier):
        level += 1
        if len(frontier) < SMALL:
            if lists is None:
                lists = (r.ptr.tolist(), r.end.tolist())
            ptr, end = lists
            new = []
            for t in frontier.tolist():
                for k in range(ptr[t], ptr[t + 1]):
                    u = end[k]
                    if dist[u] < 0 and inside[u]:
                        dist[u] = level
                        new.append(u)
            frontier = np.array(new, INDEX)
        else:
            u = r.end[incident(r.ptr, frontier)]
            u = np.unique(u[(dist[u] < 0) & inside[u]])
            dist[u] = level
            frontier = u
    return dist


def _cascade(r: Adjacency, act: np.ndarray, goal: np.ndarray, alive: np.ndarray,
             good: np.ndarray, doomed: np.ndarray) -> None:
    """Remove ``doomed`` (indices, already out of ``alive``) and what they take along:
    an alive non-goal ``obs`` predecessor leaves, an alive non-goal ``act`` one loses a
    good action per transition into a removed vertex and leaves at zero.  Updates
    ``alive`` and ``good`` in place."""
    frontier, lists = doomed, None
    while len(frontier):
        if len(frontier) < SMALL:
            if lists is None:
                lists = (r.ptr.tolist(), r.end.tolist(), act.tolist(), goal.tolist())
            ptr, end, is_act, is_goal = lists
            new = []
            for t in frontier.tolist():
                for k in range(ptr[t], ptr[t + 1]):
                    u = end[k]
                    if not alive[u] or is_goal[u]:
                        continue
                    if is_act[u]:
                        good[u] -= 1
                        if good[u]:
                            continue
                    alive[u] = False
                    new.append(u)
            frontier = np.array(new, INDEX)
            continue
        u = r.end[incident(r.ptr, frontier)]
        u = u[alive[u] & ~goal[u]]
        hit, times = np.unique(u[act[u]], return_counts=True)
        good[hit] -= times
        gone = np.union1d(u[~act[u]], hit[good[hit] <= 0])
        alive[gone] = False
        frontier = gone


def cyclic_set(A: GraphArrays, goal: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The strong-cyclic set S and policy π of (W, V_goal) on arrays (MODEL §2.1).

    ``goal`` is a boolean array over the vertices.  Returns ``(keep,
    policy)``: ``keep`` the boolean array of S; ``policy[v]`` the label index
    π chose for a non-goal ``act`` vertex of S (else -1).  The rounds of the
    reference: remove by counters the vertices that break the local
    conditions, then those of S from which no goal is reachable inside S, until
    a round removes nothing.  Each round O(|V| + |E|) plus a constant number
    of numpy calls per frontier.
    """
    o, r, act = A.out, A.into, A.act
    good = np.diff(o.ptr).astype(INDEX)
    alive = np.ones(A.n, bool)
    doomed = np.flatnonzero(~goal & (good == 0)).astype(INDEX)
    goals = np.flatnonzero(goal).astype(INDEX)
    while True:
        alive[doomed] = False
        _cascade(r, act, goal, alive, good, doomed)
        dist = backward_levels(r, goals, alive)
        doomed = np.flatnonzero(alive & (dist < 0)).astype(INDEX)
        if not len(doomed):
            break
    src, t = o.owner(), o.end
    cand = alive[src] & act[src] & ~goal[src] & (dist[t] >= 0) & (dist[t] == dist[src] - 1)
    policy = np.full(A.n, -1, INDEX)
    us, first = np.unique(src[cand], return_index=True)     # sorted by (source, label)
    policy[us] = o.lab[cand][first]
    return alive, policy
