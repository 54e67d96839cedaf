"""The data every encoding starts from (MODEL §4), computed once per problem.

An :class:`Instance` holds the fixed automata the encodings reason about:

- ``joint``: J, the reachable part of SDE(P) ⊗ W.  Every execution of
  L(P) ∩ L(W) follows J; its ``escapes`` are the (state, event) pairs where W
  allows an event that P does not: the first step of every execution of
  L(W) \\ L(P).
- ``model``: for an explicit or ``world`` observer, M, the reachable part of
  W ⊗ h⁻¹⟨SDE(I)⟩, whose states are (w, B); B is the observer state
  (``frozenset()`` once the stream has left L(I)).  ``None`` for ``perfect``.
- ``green``: the world vertices of the plan closure (for ``--plausible``).

All three are :class:`StateGraph` s: numbered states, numbered events, edges
as (source, event, target) integer triples.  W is state-determined, so every
graph here is deterministic.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass
from functools import cached_property

from synth.model.closure import closure
from synth.model.pgraph import ACT, Filter, PGraph
from synth.model.problem import EXECUTED, PERFECT, WORLD, Problem

__all__ = ["StateGraph", "Instance", "build_instance", "reached_pairs", "reached_within", "realise_reached_set"]


@dataclass(frozen=True)
class StateGraph:
    """A deterministic graph with numbered states and events."""

    states: tuple           # state labels (hashable)
    initial: int
    edges: tuple            # (source, event index, target)

    @cached_property
    def incoming(self) -> tuple:
        inc = [[] for _ in self.states]
        for k, (s, e, t) in enumerate(self.edges):
            inc[t].append(k)
        return tuple(tuple(x) for x in inc)

    @cached_property
    def outgoing(self) -> tuple:
        out = [[] for _ in self.states]
        for k, (s, e, t) in enumerate(self.edges):
            out[s].append(k)
        return tuple(tuple(x) for x in out)

    @cached_property
    def acyclic(self) -> bool:
        """True iff the graph has no cycle (then reachability needs no ranking)."""
        indeg = [0] * len(self.states)
        for _, _, t in self.edges:
            indeg[t] += 1
        queue = deque(i for i, d in enumerate(indeg) if d == 0)
        seen = 0
        while queue:
            s = queue.popleft()
            seen += 1
            for k in self.outgoing[s]:
                t = self.edges[k][2]
                indeg[t] -= 1
                if indeg[t] == 0:
                    queue.append(t)
        return seen == len(self.states)


def _explore(start, successors) -> tuple[StateGraph, list]:
    """Breadth-first reachable part: ``successors(state)`` yields (event, state|None)."""
    index = {start: 0}
    states = [start]
    edges = []
    misses = []
    queue = deque([start])
    while queue:
        s = queue.popleft()
        for e, t in successors(s):
            if t is None:
                misses.append((index[s], e))
                continue
            if t not in index:
                index[t] = len(states)
                states.append(t)
                queue.append(t)
            edges.append((index[s], e, index[t]))
    return StateGraph(tuple(states), 0, tuple(edges)), misses


@dataclass(frozen=True, eq=False)
class Instance:
    """Everything fixed about a synthesis problem (see the module docstring)."""

    problem: Problem
    events: tuple            # event names, sorted; index = event number
    is_action: tuple         # per event
    initial_act: bool        # type of W's (and so D's) initial vertex
    w0: object
    joint: StateGraph        # states (frozenset of plan vertices, world vertex)
    escapes: tuple           # (joint state, event) pairs leaving L(P)
    model: StateGraph | None  # states (world vertex, observer state B)
    model_escapes: frozenset  # M states reached first by an execution outside L(P)
    model_plan: frozenset     # M states reached by L(P) ∩ L(W)
    checked: frozenset | None  # observer states B checked (scope executed); None: all
    green: frozenset
    observer: object

    @property
    def world(self) -> PGraph:
        return self.problem.world

    def event_index(self, e: str) -> int:
        return self._event_index[e]

    @cached_property
    def world_graph(self) -> StateGraph:
        """W itself (its reachable part) as a StateGraph, breadth first."""
        W = self.world
        return _explore(self.w0, lambda w: ((self.event_index(e), W.succ(w, e)[0])
                                            for e in sorted(W.labels_at(w))))[0]

    @cached_property
    def _event_index(self) -> dict:
        return {e: i for i, e in enumerate(self.events)}


def reached_pairs(g: StateGraph, delta) -> set:
    """The pairs (state, D vertex) reached in g ⊗ D; ``delta[(d, e)]`` is D's successor."""
    seen = {(g.initial, 0)}
    queue = deque(seen)
    while queue:
        s, d = queue.popleft()
        for k in g.outgoing[s]:
            _, e, t = g.edges[k]
            d2 = delta.get((d, e))
            if d2 is not None and (t, d2) not in seen:
                seen.add((t, d2))
                queue.append((t, d2))
    return seen


def realise_reached_set(inst: Instance, R) -> PGraph:
    """The p-graph D_R: the sub-graph of M on the reached set ``R`` (MODEL §4).

    Vertex ids are the M states (w, B) of ``R``; each is typed like its world
    vertex w, the start is M's initial state, and the edges are M's edges
    with both ends in ``R``.  Shared by the reached-set encodings of every
    back end (``SatReachedSets``, ``CpSatReachedSets``, ``IlpReachedSets``).
    """
    g, W = inst.model, inst.world
    types = {g.states[m]: W.types[g.states[m][0]] for m in sorted(R)}
    edges = [(g.states[s], g.states[t], inst.events[e]) for s, e, t in g.edges
             if s in R and t in R]
    return PGraph.build(types, [g.states[g.initial]], edges)


def reached_within(g: StateGraph, R) -> set:
    """The states of ``R`` reached from g's start through states of ``R`` only."""
    seen = {g.initial} if g.initial in R else set()
    stack = list(seen)
    while stack:
        s = stack.pop()
        for k in g.outgoing[s]:
            t = g.edges[k][2]
            if t in R and t not in seen:
                seen.add(t)
                stack.append(t)
    return seen


def _world_succ(W: PGraph, w, e):
    ts = W.succ(w, e)
    return ts[0] if ts else None


def build_instance(problem: Problem) -> Instance:
    """Compute J, M, the escapes and the closure's green set for ``problem``."""
    W, P = problem.world, problem.plan
    events = tuple(sorted(W.events))
    eidx = {e: i for i, e in enumerate(events)}
    (w0,) = tuple(W.initial)

    def joint_succ(state):
        ps, w = state
        for e in sorted(W.labels_at(w)):
            w2 = _world_succ(W, w, e)
            ps2 = frozenset(q for p in ps for q in P.succ(p, e))
            yield eidx[e], ((ps2, w2) if ps2 else None)

    p0 = frozenset(P.initial)
    joint, escapes = _explore((p0, w0), joint_succ)

    observer = problem.observer
    model = None
    model_escapes: set = set()
    model_plan: set = set()
    checked = None
    if observer != PERFECT:
        inv: dict = {}
        for e in events:
            inv.setdefault(problem.h(e), []).append(e)

        if observer == WORLD:
            def b_next(B, e):
                x = problem.h(e)
                return frozenset(t for v in B for e2 in inv[x] for t in W.succ(v, e2))
            b0 = frozenset(W.initial)
        else:
            assert isinstance(observer, Filter)

            def b_next(B, e):
                x = problem.h(e)
                return frozenset(t for v in B for t in observer.succ(v, x))
            b0 = frozenset(observer.initial)

        def model_succ(state):
            w, B = state
            for e in sorted(W.labels_at(w)):
                yield eidx[e], (_world_succ(W, w, e), b_next(B, e) if B else frozenset())

        model, _ = _explore((w0, b0), model_succ)
        # SDE(P) ⊗ M: which M states L(P) ∩ L(W) reaches, and where it is left first.
        mindex = {s: i for i, s in enumerate(model.states)}
        start = (p0, 0)
        seen = {start}
        queue = deque([start])
        while queue:
            ps, m = queue.popleft()
            model_plan.add(m)
            for k in model.outgoing[m]:
                _, e, m2 = model.edges[k]
                ps2 = frozenset(q for p in ps for q in P.succ(p, events[e]))
                if not ps2:
                    model_escapes.add(m2)
                    continue
                if (ps2, m2) not in seen:
                    seen.add((ps2, m2))
                    queue.append((ps2, m2))
        del mindex
        if problem.scope == EXECUTED:
            checked = frozenset(model.states[m][1] for m in model_plan) - {frozenset()}

    c = closure(W, problem.goal)
    return Instance(problem, events, tuple(e in W.actions for e in events),
                    W.types[w0] == ACT, w0, joint, tuple(escapes), model,
                    frozenset(model_escapes), frozenset(model_plan), checked,
                    frozenset(c.green), observer)
