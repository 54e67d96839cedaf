"""Plan closure P* of a planning problem (MODEL §2, the seed's Algorithm 1; §2.1).

Given a state-determined world W and goal vertices V_goal, colour every
vertex green (it lies on some plan that solves (W, V_goal)), red (it lies on
none) or leave it grey, compute P* = the sub-graph of W on the green vertices
and a policy π choosing, at each green ``act`` vertex, an action that leads
to green.  With ``solution="strong-cyclic"`` the closure is that of
strong-cyclic plans (MODEL §2.1): the greatest set of vertices from which
the goal stays reachable (the nested fixpoint of Cimatti, Pistore, Roveri
and Traverso 2003), and π is a strong-cyclic policy.

Functions
---------
closure, Closure, named_divulged (the D that ``plan``, ``closure``, ``world`` name)

>>> from synth.model.pgraph import ACT, OBS, PGraph
>>> w = PGraph.build({"s": ACT, "o": OBS, "g": ACT, "d": OBS}, ["s"],
...                  [("s", "o", "go"), ("s", "d", "jump"), ("o", "g", "ok")])
>>> c = closure(w, ["g"])
>>> c.solvable, sorted(c.green), sorted(c.red), dict(c.policy)
(True, ['g', 'o', 's'], ['d'], {'s': 'go'})
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass, field
from itertools import compress
from types import MappingProxyType
from typing import Iterable, Mapping

from synth.errors import InputError
from synth.model.ops import new_pgraph, state_determined_witness, union
from synth.model.pgraph import ACT, PGraph, Vertex
from synth.model.problem import STRONG, STRONG_CYCLIC, check_solution

__all__ = ["closure", "Closure", "named_divulged", "DIVULGED_NAMES"]

#: The divulged plans a problem names itself (``--divulged plan``, ...).
DIVULGED_NAMES = ("plan", "closure", "world")

_GREY, _GREEN, _RED = 0, 1, 2


@dataclass(frozen=True)
class Closure:
    """The plan closure of (W, V_goal) (MODEL §2).

    ``graph`` is P* (a :class:`PGraph`), or None when no initial vertex of
    W is green (then ``solvable`` is False: no plan solves the problem);
    ``policy`` maps each green ``act`` vertex that is not a goal to the
    action π chose for it; ``green`` and ``red`` are the coloured vertices
    (the rest are grey).
    """

    graph: PGraph | None
    policy: Mapping[Vertex, str] = field(repr=False)
    green: frozenset = field(repr=False)
    red: frozenset = field(repr=False)
    solvable: bool = True


def closure(world: PGraph, goal: Iterable[Vertex], solution: str = STRONG) -> Closure:
    """The plan closure P* and the policy π of (W, V_goal) (MODEL §2, seed Alg. 1; §2.1).

    Parameters
    ----------
    world : PGraph
        W, state-determined.
    goal : iterable of vertices
        V_goal ⊆ V(W).
    solution : str
        ``"strong"`` (default) or ``"strong-cyclic"``: the latter is
        :func:`_cyclic` (MODEL §2.1): ``green`` is the greatest set S of
        MODEL §2.1, ``red`` the other vertices, π a strong-cyclic policy.

    Returns
    -------
    Closure
        ``green``: the least set containing V_goal and closed under the
        rules below; ``red`` likewise for the red rules; ``graph`` = P*, the
        sub-graph of W on the green vertices (edges with both ends green,
        W's alphabets, W's groups restricted to green vertices, the green
        initial vertices), or None when no initial vertex is green;
        ``policy`` = π; ``solvable`` = some initial vertex is green.

        Rules: goal vertices are green; non-goal vertices without out-edges
        are red; an ``act`` vertex is green if some action leads to green,
        red if all lead to red; an ``obs`` vertex is green if all its
        observations lead to green, red if some leads to red.  π[v] is the
        smallest action leading from v to a green vertex at the moment v
        turns green.

        Lemma (seed, Thm. 1): L(P*) = ⋃ { L(P) ∩ L(W) : P solves (W, V_goal) }.
        (A plan may stop at a terminal vertex; it need not handle the
        observations there, see :func:`synth.model.solves.solves`.)

    Raises
    ------
    InputError
        If W is not state-determined (the message names a witness execution
        reaching two vertices) or a goal vertex is not a vertex of W.

    Examples
    --------
    >>> from synth.model.pgraph import ACT, OBS, PGraph
    >>> w = PGraph.build({"s": ACT, "o": OBS, "g": ACT, "b": ACT}, ["s"],
    ...                  [("s", "o", "go"), ("o", "g", "ok"), ("o", "b", "bump")])
    >>> c = closure(w, ["g"])          # o may emit "bump" to a dead end
    >>> c.solvable, c.graph, sorted(c.red)
    (False, None, ['b', 'o', 's'])
    >>> closure(w, ["g", "b"]).graph.vertices
    ('s', 'o', 'g', 'b')

    Notes
    -----
    A backward attractor computation: reverse adjacency built once; each
    uncoloured vertex keeps a counter (``act``: out-transitions not yet
    red; ``obs``: out-transitions not yet green); a worklist of newly
    coloured vertices decrements the counters of their predecessors.  Every
    transition (v, x, v') is looked at O(1) times, so the time is
    O(|V| + |E|) (plus O(deg v) once per vertex turning green, to choose π).
    The worklist is seeded in W's vertex order, so π repeats.  An
    array-backed W (:class:`~synth.model.arrays.ArrayPGraph`) is closed on its
    arrays, with the same answer (:mod:`synth.model.fast_ops` for strong,
    :mod:`synth.model.fast_cyclic` for strong-cyclic plans).
    """
    if not isinstance(world, PGraph):
        raise InputError("the world must be a p-graph", key="world", value=type(world).__name__)
    w = state_determined_witness(world)
    if w is not None:
        raise InputError("the world is not state-determined: this execution reaches "
                         "two or more vertices", key="world", value=list(w))
    check_solution(solution)
    goal = frozenset(goal)
    if getattr(world, "arrays", None) is not None:
        return _array_closure(world, goal, solution)
    types = world.types
    for v in goal:
        if v not in types:
            raise InputError("goal vertex is not a world vertex", key="goal", value=v)
    if solution == STRONG_CYCLIC:
        green, policy = _cyclic(world, goal)
        return _result(world, green, frozenset(world.vertices) - green, policy)
    out = world._out
    colour: dict = {}
    count: dict = {}
    pred: dict = {v: [] for v in world.vertices}
    for v in world.vertices:
        row = out[v]
        n = 0
        for ts in row.values():
            for t in ts:
                pred[t].append(v)
                n += 1
        count[v] = n
    policy: dict = {}
    queue: deque = deque()
    for v in world.vertices:
        if v in goal:
            colour[v] = _GREEN
            queue.append(v)
        elif count[v] == 0:
            colour[v] = _RED
            queue.append(v)
    while queue:
        t = queue.popleft()
        c = colour[t]
        for u in pred[t]:
            if u in colour:
                continue
            if types[u] == ACT:
                if c == _GREEN:
                    colour[u] = _GREEN
                    best = None
                    for x, ts in out[u].items():
                        if (best is None or x < best) and any(colour.get(s) == _GREEN
                                                              for s in ts):
                            best = x
                    policy[u] = best
                    queue.append(u)
                else:
                    count[u] -= 1
                    if count[u] == 0:
                        colour[u] = _RED
                        queue.append(u)
            else:
                if c == _RED:
                    colour[u] = _RED
                    queue.append(u)
                else:
                    count[u] -= 1
                    if count[u] == 0:
                        colour[u] = _GREEN
                        queue.append(u)
    green = frozenset(v for v, c in colour.items() if c == _GREEN)
    red = frozenset(v for v, c in colour.items() if c == _RED)
    return _result(world, green, red, policy)


def _array_closure(world, goal: frozenset, solution: str = STRONG) -> Closure:
    """:func:`closure` on the arrays of W: the colours and π of
    :func:`synth.model.fast_ops.closure_colours` (strong) or the set and π of
    :func:`synth.model.fast_cyclic.cyclic_set` (strong-cyclic; every other vertex red),
    P* an :class:`~synth.model.arrays.ArrayPGraph`."""
    # deferred: numpy (about 0.1 s of start-up) is loaded only for an array-backed graph
    import numpy as np
    from synth.model.arrays import ArrayPGraph
    from synth.model.fast_cyclic import cyclic_set
    from synth.model.fast_ops import GREEN, RED, closure_colours
    A = world.arrays
    where = A.positions
    mask = np.zeros(A.n, bool)
    for v in goal:
        i = where.get(v)
        if i is None:
            raise InputError("goal vertex is not a world vertex", key="goal", value=v)
        mask[i] = True
    if solution == STRONG_CYCLIC:
        green_mask, chosen = cyclic_set(A, mask)
        red_mask = ~green_mask
    else:
        colour, chosen = closure_colours(A, mask)
        green_mask, red_mask = colour == GREEN, colour == RED
    names, labels = A.names, A.labels
    green = frozenset(compress(names, green_mask.tolist()))
    red = frozenset(compress(names, red_mask.tolist()))
    picked = np.flatnonzero(chosen >= 0)
    policy = MappingProxyType(dict(zip([names[i] for i in picked.tolist()],
                                       [labels[x] for x in chosen[picked].tolist()])))
    initial = A.initial[green_mask[A.initial]]
    if not len(initial):
        return Closure(None, policy, green, red, False)
    return Closure(ArrayPGraph(A.subgraph(green_mask, initial)), policy, green, red, True)


def _result(world: PGraph, green: frozenset, red: frozenset, policy: dict) -> Closure:
    """The :class:`Closure` of W on ``green``: edges with both ends green (MODEL §2, §2.1)."""
    initial = [v for v in world.initial if v in green]
    pol = MappingProxyType(policy)
    if not initial:
        return Closure(None, pol, green, red, False)
    types = world.types
    vs = {v: types[v] for v in world.vertices if v in green}
    edges = [e for e in world.edges if e.source in green and e.target in green]
    groups = {n: [v for v in m if v in green] for n, m in world.groups.items()}
    graph = new_pgraph(vs, initial, edges, world.actions, world.observations, groups)
    return Closure(graph, pol, green, red, True)


def named_divulged(problem, specs: Iterable[str]) -> PGraph:
    """The D named by ``specs``: ``plan``, ``closure``, ``world``; several give their union
    (seed case II).

    Raises InputError for an empty closure (no plan solves the problem), for
    no name, and for any other value: a p-graph file is read by
    :func:`synth.files.io.divulged_from_spec`.
    """
    graphs = []
    for spec in specs:
        if spec == "plan":
            graphs.append(problem.require_plan("divulging the plan"))
        elif spec == "world":
            graphs.append(problem.world)
        elif spec == "closure":
            c = closure(problem.world, problem.goal, problem.solution)
            if not c.solvable:
                raise InputError("the plan closure is empty: no plan solves the problem",
                                 key="--divulged", value=spec)
            graphs.append(c.graph)
        else:
            raise InputError("must be 'plan', 'closure' or 'world' (read a p-graph file with "
                             "synth.files.io.divulged_from_spec)", key="--divulged", value=spec)
    if not graphs:
        raise InputError("name at least one divulged plan", key="--divulged", value=[])
    return graphs[0] if len(graphs) == 1 else union(*graphs)
def _cyclic(world: PGraph, goal: frozenset) -> tuple[frozenset, dict]:
    """The strong-cyclic set S and policy π of (W, V_goal) (MODEL §2.1).

    S is the greatest set such that every non-goal ``obs`` vertex of S has
    observations, all into S; every non-goal ``act`` vertex of S has a
    *good* action (into S); and from every vertex of S a goal is reachable
    inside S (W is state-determined, so an action has one target and every
    edge between vertices of S is good).  π gives each non-goal ``act``
    vertex of S the smallest action into S that shortens the distance to
    the goal inside S, so following π reaches the goal with positive
    probability from every vertex of S.

    Nested fixpoint (Cimatti et al. 2003): the outer loop shrinks S; each
    round first removes, by counters, the vertices that break the local
    conditions (a removed vertex removes its ``obs`` predecessors and
    decrements the good-action counters of its ``act`` predecessors), then
    runs one backward breadth-first search from the goals inside S and
    removes what it does not reach.  Each round is O(|V| + |E|); at most
    |V| rounds remove something.

    >>> from synth.model.pgraph import ACT, OBS, PGraph
    >>> w = PGraph.build({"s": ACT, "o": OBS, "g": ACT}, ["s"],
    ...                  [("s", "o", "try"), ("o", "g", "ok"), ("o", "s", "slip")])
    >>> sorted(_cyclic(w, frozenset({"g"}))[0]), _cyclic(w, frozenset({"g"}))[1]
    (['g', 'o', 's'], {'s': 'try'})
    """
    types, out = world.types, world._out
    pred: dict = {v: [] for v in world.vertices}
    good: dict = {}
    for v in world.vertices:
        n = 0
        for ts in out[v].values():
            for t in ts:
                pred[t].append(v)
                n += 1
        good[v] = n
    alive = set(world.vertices)
    doomed = deque()

    def remove(v) -> None:
        alive.discard(v)
        doomed.append(v)

    for v in world.vertices:
        if v not in goal and good[v] == 0:
            remove(v)
    while True:
        while doomed:
            t = doomed.popleft()
            for u in pred[t]:
                if u not in alive or u in goal:
                    continue
                if types[u] == ACT:
                    good[u] -= 1
                    if good[u] == 0:
                        remove(u)
                else:
                    remove(u)
        dist = {v: 0 for v in world.vertices if v in goal}
        queue = deque(dist)
        while queue:
            t = queue.popleft()
            for u in pred[t]:
                if u in alive and u not in dist:
                    dist[u] = dist[t] + 1
                    queue.append(u)
        lost = [v for v in world.vertices if v in alive and v not in dist]
        if not lost:
            break
        for v in lost:
            remove(v)
    policy = {}
    for v in world.vertices:
        if v in alive and v not in goal and types[v] == ACT:
            policy[v] = min(x for x, ts in out[v].items()
                            if any(dist.get(t) == dist[v] - 1 for t in ts))
    return frozenset(alive), policy
