"""Does a plan (P, V_term) solve a planning problem (W, V_goal)?  (MODEL §2, §2.1)

The joint states are the pairs (p, w) reachable in P ⊗ W.  P solves
(W, V_goal) iff it is *safe* (at an ``act`` p every action P may take is
available at w; at a non-terminal ``obs`` p every observation W can emit at w
is handled by P), every joint state with p ∈ V_term has w ∈ V_goal, and every
maximal joint execution is finite and ends at V_term (no dead end outside
V_term, no reachable cycle of joint states that avoids V_term).

With ``solution="strong-cyclic"`` (MODEL §2.1) the last condition is
replaced: no dead end outside V_term, and from every reachable joint state
some joint execution reaches a joint state with p ∈ V_term (cycles are
allowed; under fairness the plan reaches the goal with certainty).

A joint state with p ∈ V_term *may stop there*: the plan is allowed to end,
so observations P does not handle at a terminal vertex simply end the
execution; those it does handle, and any actions it takes, continue it and
are checked like any other.

Functions
---------
solves, Solves

>>> from synth.model.pgraph import ACT, OBS, PGraph
>>> w = PGraph.build({"s": ACT, "o": OBS, "g": ACT}, ["s"], [("s", "o", "go"), ("o", "g", "ok")])
>>> p = PGraph.build({"p0": ACT, "p1": OBS, "p2": ACT}, ["p0"], [("p0", "p1", "go"), ("p1", "p2", "ok")])
>>> solves(w, ["g"], p, ["p2"])
Solves(ok=True, reason=None, witness=None, state=None, event=None)
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass
from typing import Iterable

from synth.errors import InputError
from synth.model.ops import ordered_initial, path_word
from synth.model.pgraph import ACT, PGraph, Vertex
from synth.model.problem import STRONG, STRONG_CYCLIC, check_solution

__all__ = ["solves", "Solves", "REASONS"]

REASONS = ("unsafe-action", "unhandled-observation", "terminal-not-goal", "cycle", "dead-end",
           "type-mismatch", "goal-unreachable")


@dataclass(frozen=True)
class Solves:
    """The verdict of :func:`solves`.

    ``ok`` is True iff P solves (W, V_goal).  Otherwise ``reason`` is one of
    :data:`REASONS`, ``witness`` a shortest joint execution reaching the
    offending joint state ``state`` = (p, w); for ``"unsafe-action"`` and
    ``"unhandled-observation"``, ``event`` is the offending action or
    observation at that state (else None).
    """

    ok: bool
    reason: str | None = None
    witness: tuple | None = None
    state: tuple | None = None
    event: str | None = None


def _ends(world: PGraph, goal: Iterable[Vertex], plan: PGraph,
          terminal: Iterable[Vertex]) -> tuple[frozenset, frozenset]:
    """V_goal and V_term as sets, each vertex checked to be one of its graph's."""
    goal = frozenset(goal)
    terminal = frozenset(terminal)
    for v in goal:
        if v not in world.types:
            raise InputError("goal vertex is not a world vertex", key="goal", value=v)
    for v in terminal:
        if v not in plan.types:
            raise InputError("terminal vertex is not a plan vertex", key="terminal", value=v)
    return goal, terminal


def solves(world: PGraph, goal: Iterable[Vertex], plan: PGraph,
           terminal: Iterable[Vertex], solution: str = STRONG) -> Solves:
    """Whether the plan (P, V_term) solves the problem (W, V_goal) (MODEL §2, §2.1).

    Parameters
    ----------
    world : PGraph
        W (state-determined in a planning problem; not required here).
    goal : iterable of vertices
        V_goal ⊆ V(W).
    plan : PGraph
        P (may be nondeterministic).
    terminal : iterable of vertices
        V_term ⊆ V(P).
    solution : str
        ``"strong"`` (default, MODEL §2) or ``"strong-cyclic"`` (MODEL §2.1).

    Returns
    -------
    Solves
        ``ok=True`` or the first failure found, with ``reason``:

        - ``"type-mismatch"``: an initial joint state pairs vertices of
          different types (witness ``()``);
        - ``"unsafe-action"``: at an ``act`` p, P may take an action that
          is not available at w;
        - ``"unhandled-observation"``: at a non-terminal ``obs`` p, W can
          emit an observation P has no edge for;
        - ``"terminal-not-goal"``: p ∈ V_term but w ∉ V_goal;
        - ``"dead-end"``: p ∉ V_term and (p, w) has no successor;
        - ``"cycle"``: (p, w) lies on a cycle of non-terminal joint states
          (strong plans only);
        - ``"goal-unreachable"``: no joint execution from (p, w) reaches a
          joint state with p ∈ V_term (strong-cyclic plans only).

        The first four are looked for in breadth-first order, in the order
        listed at each state, so the witness is a shortest joint execution
        to a violating state; a cycle is reported only when nothing else is
        wrong, with a shortest witness to a state on such a cycle; so is a
        state from which V_term is unreachable.

    Raises
    ------
    InputError
        If a goal vertex is not a world vertex or a terminal vertex not a
        plan vertex.

    Examples
    --------
    >>> from synth.model.pgraph import ACT, OBS, PGraph
    >>> w = PGraph.build({"s": ACT, "o": OBS, "g": ACT, "b": ACT}, ["s"],
    ...                  [("s", "o", "go"), ("o", "g", "ok"), ("o", "b", "bump")])
    >>> p = PGraph.build({"p0": ACT, "p1": OBS, "p2": ACT}, ["p0"],
    ...                  [("p0", "p1", "go"), ("p1", "p2", "ok")])
    >>> solves(w, ["g"], p, ["p2"])
    Solves(ok=False, reason='unhandled-observation', witness=('go',), state=('p1', 'o'), event='bump')

    Notes
    -----
    One breadth-first search over P ⊗ W (labels at a joint state in sorted
    order), then strongly connected components (networkx, iterative) of the
    sub-graph on the non-terminal joint states.  Time and space
    O(size of the reachable part of P ⊗ W).  When P or W is array-backed and
    both have at most one target per (vertex, label), the same verdict is
    decided on arrays (:func:`synth.model.fast_solves.joint_verdict`).
    """
    check_solution(solution)
    goal, terminal = _ends(world, goal, plan, terminal)
    if getattr(world, "arrays", None) is not None or getattr(plan, "arrays", None) is not None:
        found = _array_solves(world, goal, plan, terminal, solution)
        if found is not None:
            return found
    ptypes, wtypes = plan.types, world.types
    pout, wout = plan._out, world._out
    roots = [(p, w) for p in ordered_initial(plan) for w in ordered_initial(world)]
    for r in roots:
        if ptypes[r[0]] != wtypes[r[1]]:
            return Solves(False, "type-mismatch", (), r)
    parent: dict = dict.fromkeys(roots)
    order = list(roots)
    queue = deque(roots)
    succ: dict = {}
    while queue:
        state = queue.popleft()
        p, w = state
        prow, wrow = pout[p], wout[w]
        term = p in terminal
        if ptypes[p] == ACT:
            for x in sorted(prow):
                if x not in wrow:
                    return Solves(False, "unsafe-action", path_word(parent, state), state, x)
            labels = sorted(prow)
        else:
            labels = sorted(wrow)
            if not term:
                for x in labels:
                    if x not in prow:
                        return Solves(False, "unhandled-observation",
                                      path_word(parent, state), state, x)
        if term:
            if w not in goal:
                return Solves(False, "terminal-not-goal", path_word(parent, state), state)
        nxt = []
        for x in labels:
            ps = prow.get(x)
            ws = wrow.get(x)
            if not ps or not ws:
                continue
            for p2 in ps:
                for w2 in ws:
                    t = (p2, w2)
                    nxt.append(t)
                    if t not in parent:
                        parent[t] = (state, x)
                        order.append(t)
                        queue.append(t)
        if not nxt and not term:
            return Solves(False, "dead-end", path_word(parent, state), state)
        if not term:
            succ[state] = nxt
    if solution == STRONG_CYCLIC:
        return _reach_terminal(order, succ, parent)
    # cycles avoiding V_term: SCCs of the non-terminal joint states
    import networkx as nx       # deferred: ~70 ms that `import synth` (and `synth --help`) skip
    g = nx.DiGraph()
    g.add_nodes_from(succ)
    for s, ts in succ.items():
        for t in ts:
            if t in succ:
                g.add_edge(s, t)
    cyclic = set()
    for comp in nx.strongly_connected_components(g):
        if len(comp) > 1:
            cyclic.update(comp)
        else:
            (s,) = comp
            if g.has_edge(s, s):
                cyclic.add(s)
    if cyclic:
        for state in order:
            if state in cyclic:
                return Solves(False, "cycle", path_word(parent, state), state)
    return Solves(True)


def _array_solves(world: PGraph, goal: frozenset, plan: PGraph, terminal: frozenset,
                  solution: str) -> Solves | None:
    """:func:`solves` on the arrays of P ⊗ W (:func:`synth.model.fast_solves.joint_verdict`)
    when P and W have at most one target per (vertex, label) each; else None."""
    # deferred: numpy (about 0.1 s of start-up) is loaded only for an array-backed graph
    import numpy as np
    from synth.model.arrays import arrays_of
    from synth.model.fast_solves import joint_verdict
    P, W = arrays_of(plan), arrays_of(world)
    if not (P.single_targets and W.single_targets):
        return None
    goal_mask, term_mask = np.zeros(W.n, bool), np.zeros(P.n, bool)
    goal_mask[[W.positions[v] for v in goal]] = True
    term_mask[[P.positions[v] for v in terminal]] = True
    v = joint_verdict(P, W, goal_mask, term_mask, solution == STRONG_CYCLIC)
    if v is None:
        return Solves(True)
    p, w = v.state
    return Solves(False, v.reason, v.witness, (P.names[p], W.names[w]), v.event)


def _reach_terminal(order: list, succ: dict, parent: dict) -> Solves:
    """Strong-cyclic termination (MODEL §2.1): backward search from the terminal joint states.

    ``succ`` holds the successors of the non-terminal reachable joint
    states (the others are terminal).  The first state of ``order`` (the
    breadth-first order) that reaches no terminal one is the witness.
    """
    pred: dict = {}
    for s, ts in succ.items():
        for t in ts:
            pred.setdefault(t, []).append(s)
    good = {s for s in order if s not in succ}
    queue = deque(good)
    while queue:
        t = queue.popleft()
        for s in pred.get(t, ()):
            if s not in good:
                good.add(s)
                queue.append(s)
    for state in order:
        if state not in good:
            return Solves(False, "goal-unreachable", path_word(parent, state), state)
    return Solves(True)
