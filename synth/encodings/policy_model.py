"""The perfect observer under a symbolic disclosure policy, as one CP-SAT model (MODEL §3, §4.4).

For a given D, :func:`knowledge_graph` builds G: the reachable part of
W ⊗ D (states ``("d", w, d)``) and, for scope ``executed``, of W ⊗ P
(states ``("p", w, p)``), with their event-labelled edges.  After a
stream u the perfect observer holds the set of G-states that the
executions with stream u reach (the stream state (T, T, Q) of ``check``).

:class:`PolicyModel` makes h a variable and the observer's states
symbolic (``encodings/disclosure.md``, "An exact model under a symbolic h"):

- ``h[e, x]`` for every event e on G's edges and every label x it may take
  (exactly one; an unlisted event's image is a constant); the objective is
  Σ w(e, x)·h[e, x];
- K slots, each a set ``T[i, s]`` of G-states; slot 0 is the initial set;
  ``use[i] → use[i-1]``; W alternates and has one initial vertex, so the
  states of a slot share their world vertices' type (``act[i]``, flipped by
  every step: redundant, it helps propagation);
- for a slot i and a label x, post(i, x)[t] = ∨ T[i, s] ∧ h[e, x] over the
  edges s –e→ t; when its W ⊗ D part is empty the stream stops, else
  exactly one of ``goto[i, x, j]`` (slot j is used and its T equals the post
  state by state) and ``over[i, x]`` (*overflow*: relaxation only, and only
  when all K slots are used) holds;
- every used slot j > 0 is entered from a smaller slot, and used slots are
  pairwise distinct: so each holds a reachable observer state, and an
  overflow proves K distinct ones; slots are numbered in BFS order
  (``key[j]``, the first transition (i, x) into j, strictly increases), so
  each h has one slot assignment;
- the stipulations hold on the estimate {w : ("d", w, d) ∈ T[i]} of every
  used slot (for ``executed``: of every slot holding a W ⊗ P state) and, in
  the relaxation, of every post, overflowed or not (it is an observer state),
  compiled by :func:`synth.encodings.gates.compile_formula` over the
  gates of :mod:`synth.encodings.cpsat_lits`.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass
from types import MappingProxyType
from typing import Mapping

from ortools.sat.python import cp_model

from synth.deadline import NO_DEADLINE, Deadline
from synth.encodings.cpsat_lits import Lits, solve_cp
from synth.encodings.gates import require_stipulations
from synth.encodings.instance import Clock
from synth.encodings.policy import Space
from synth.model.pgraph import PGraph
from synth.model.problem import EXECUTED, Problem

__all__ = ["KnowledgeGraph", "knowledge_graph", "PolicyModel", "ModelAnswer"]


@dataclass(frozen=True)
class KnowledgeGraph:
    """G: ``states`` (sorted), the ``initial`` ones, ``edges`` (s, e, t), the ``kind``
    (``act``/``obs``: the type of the world vertex) of each state and that of the
    initial ones, ``first``."""

    states: tuple
    initial: frozenset
    edges: tuple
    kind: Mapping
    first: str

    @property
    def events(self) -> frozenset:
        return frozenset(e for _, e, _ in self.edges)


def knowledge_graph(problem: Problem, D: PGraph) -> KnowledgeGraph:
    """The reachable part of W ⊗ D, with that of W ⊗ P for scope ``executed`` (MODEL §3).

    >>> W = PGraph.build({"s": "act", "t": "obs"}, ["s"], [("s", "t", "go")])
    >>> from synth.model.problem import Problem
    >>> G = knowledge_graph(Problem(W, frozenset({"t"}), W), W)
    >>> G.edges
    ((('d', 's', 's'), 'go', ('d', 't', 't')),)
    """
    W = problem.world
    parts = [("d", D)]
    if problem.scope == EXECUTED:
        parts.append(("p", problem.require_plan("scope 'executed' (it checks the plan's "
                                                "streams)")))
    initial, seen, edges = set(), set(), set()
    for tag, H in parts:
        start = {(tag, w, v) for w in W.initial for v in H.initial}
        initial |= start
        seen |= start
        queue = deque(sorted(start, key=str))
        while queue:
            s = queue.popleft()
            _, w, v = s
            out = H.out(v)
            for e, ws in W.out(w).items():
                for w2 in ws:
                    for v2 in out.get(e, ()):
                        t = (tag, w2, v2)
                        edges.add((s, e, t))
                        if t not in seen:
                            seen.add(t)
                            queue.append(t)
    w0 = sorted(W.initial, key=str)
    return KnowledgeGraph(tuple(sorted(seen, key=str)), frozenset(initial),
                          tuple(sorted(edges, key=str)),
                          MappingProxyType({s: W.type_of(s[1]) for s in seen}),
                          W.type_of(w0[0]) if w0 else "act")


@dataclass(frozen=True)
class ModelAnswer:
    """One solve of :class:`PolicyModel`: ``status`` ``optimal``, ``feasible`` (time
    limit, a solution), ``infeasible`` or ``unknown`` (time limit, none, no bound); ``choice`` is
    the listed events' labels, ``weight`` its weight, ``bound`` an upper bound on the
    model's optimum, ``overflow`` whether the solution overflowed, ``slots`` the used
    slots."""

    status: str
    choice: Mapping[str, str] | None = None
    weight: int | None = None
    bound: int | None = None
    overflow: bool = False
    slots: int = 0


class PolicyModel:
    """The observer under a symbolic h with ``K`` slots (module docstring).

    ``relaxed``: overflow allowed (when every slot is used) and stipulations unenforced
    past it.  Exact (``relaxed`` False): every h of a solution passes ``check``, and every
    passing h with at most K observer states is a solution.  Relaxed: every passing h is a
    solution, so its optimum bounds the best weight from above.  ``excluded``: policies
    (event → label) that no solution may equal on the listed events of G (no-goods).
    ``problem`` has no ``later(...)``: give its present tense (MODEL §3.1).
    """

    def __init__(self, problem: Problem, graph: KnowledgeGraph, space: Space, K: int,
                 relaxed: bool, clock: Clock | None = None, above: int | None = None,
                 excluded: tuple = ()):
        self.model = m = cp_model.CpModel()
        self.g = Lits(m, clock)
        self.space, self.K, self.relaxed = space, K, relaxed
        self._policy(problem, graph, above)
        for choice in excluded:
            self._exclude(choice)
        into = self._into(graph)
        labels = sorted({x for x, _ in into})
        use, T, act = self._slots(graph)
        entered = self._transitions(problem, graph, into, labels, use, T, act)
        self._bfs_order(graph, entered, len(labels), use, T)
        for i in range(K):
            self._stipulate(problem, T[i], use[i], ("slot", i))
        self._use = use

    def _policy(self, problem: Problem, graph: KnowledgeGraph, above: int | None) -> None:
        """h[e, x]: event e shows label x, one label per listed event; the weight of h is
        the objective (with ``above``: heavier than it).  Sets ``h``, ``free``, ``offset``."""
        m, space = self.model, self.space
        listed = dict(space.options)
        events = sorted(graph.events)
        self.h: dict = {}
        for e in events:
            if e in listed:
                xs = [m.new_bool_var(f"h[{e},{x}]") for x, _ in listed[e]]
                m.add_exactly_one(xs)
                self.h.update(((e, x), v) for (x, _), v in zip(listed[e], xs))
            else:
                self.h[e, problem.h(e)] = True
        # the listed events G never meets take their best label: a constant of the objective
        self.free = {e: max(opts, key=lambda o: o[1])[0] for e, opts in space.options
                     if e not in graph.events}
        self.offset = sum(dict(listed[e])[x] for e, x in self.free.items())
        objective = sum(w * self.h[e, x] for e in events if e in listed for x, w in listed[e])
        m.maximize(objective)
        if above is not None:               # only solutions heavier than ``above``
            m.add(objective + self.offset >= above + 1)

    def _exclude(self, choice: Mapping[str, str]) -> None:
        """A no-good: h differs from ``choice`` on some listed event of G (when ``choice``
        fixes no such event, no h remains)."""
        differ = [~v for (e, x), v in self.h.items()
                  if not isinstance(v, bool) and choice.get(e) == x]
        self.model.add_bool_or(differ)

    def _into(self, graph: KnowledgeGraph) -> dict:
        """(x, t) → [(s, h-literal)]: the G edges s → t whose event may show label x."""
        by_event: dict = {}
        for (e, x), lit in self.h.items():
            by_event.setdefault(e, []).append((x, lit))
        into: dict = {}
        for s, e, t in graph.edges:
            for x, lit in by_event[e]:
                into.setdefault((x, t), []).append((s, lit))
        return into

    def _slots(self, graph: KnowledgeGraph) -> tuple[list, list, list]:
        """The K slots: use[i] (used slots come first; slot 0, the initial observer state,
        always), T[i][s] (G-state s is in slot i) and act[i] (the slot's type)."""
        m, g, K, states = self.model, self.g, self.K, graph.states
        use = [True] + [m.new_bool_var(f"use{i}") for i in range(1, K)]
        for i in range(2, K):
            m.add_implication(use[i], use[i - 1])
        T = [{s: s in graph.initial for s in states}]
        act = [graph.first == "act"]        # a slot's states share their type (W alternates)
        for i in range(1, K):
            T.append({})
            act.append(m.new_bool_var(f"act{i}"))
            for s in states:
                T[i][s] = t = g.new()
                m.add_implication(t, use[i])
                g.clause([g.neg(t), act[i] if graph.kind[s] == "act" else g.neg(act[i])])
        return use, T, act

    def _transitions(self, problem: Problem, graph: KnowledgeGraph, into: dict, labels: list,
                     use: list, T: list, act: list) -> list:
        """For each slot i and label x, the post of T[i] goes to one slot j (``goto``), whose
        content it is; relaxed, or to overflow (stipulated on the post itself).  Returns
        ``entered[j]``: the (transition index i·L + x, goto literal) into slot j, i < j."""
        m, g, K, relaxed, states = self.model, self.g, self.K, self.relaxed, graph.states
        L = len(labels)
        entered: list = [[] for _ in range(K)]
        self._over = []
        for i in range(K):
            for xi, x in enumerate(labels):
                post = {t: g.or_([g.and_([T[i][s], lit]) for s, lit in into.get((x, t), ())])
                        for t in states}
                on = g.or_([p for t, p in post.items() if t[0] == "d"])
                if on is False:
                    continue                # the stream stops: no successor
                goto = [m.new_bool_var(f"goto{i},{x},{j}") for j in range(K)]
                if relaxed:
                    over = m.new_bool_var(f"over{i},{x}")
                    g.clause([~over, use[K - 1]])
                    self._over.append(over)
                    goto.append(over)
                m.add_exactly_one(goto + ([] if on is True else [~on]))
                if relaxed:                 # the post is an observer state: look one step on
                    self._stipulate(problem, post, on, ("post", i, x))
                for j in range(K):
                    eq = goto[j]
                    g.clause([~eq, use[j]])
                    g.clause([~eq, act[i], act[j]])
                    g.clause([~eq, g.neg(act[i]), g.neg(act[j])])
                    if i < j:
                        entered[j].append((i * L + xi, eq))
                    for t, p in post.items():
                        g.clause([~eq, g.neg(p), T[j][t]])
                        g.clause([~eq, p, g.neg(T[j][t])])
        return entered

    def _bfs_order(self, graph: KnowledgeGraph, entered: list, L: int, use: list,
                   T: list) -> None:
        """BFS order: key[j] is the first transition (i, x), i < j, into slot j, increasing
        in j; used slots are distinct."""
        m, g = self.model, self.g
        key = {}
        for j in range(1, self.K):
            key[j] = m.new_int_var(0, max(j * L - 1, 0), f"key{j}")
            firsts = []
            for idx, eq in entered[j]:
                m.add(key[j] <= idx).only_enforce_if(eq)
                f = m.new_bool_var("")
                g.clause([~f, eq])
                m.add(key[j] == idx).only_enforce_if(f)
                firsts.append(f)
            g.clause([g.neg(use[j])] + firsts)
            if j > 1:
                m.add(key[j - 1] < key[j]).only_enforce_if(use[j])
            for i in range(j):              # used slots are distinct
                g.clause([g.neg(use[j])] + [g.neg(g.iff(T[i][s], T[j][s])) for s in graph.states])

    def _stipulate(self, problem: Problem, content: dict, active, where) -> None:
        """The stipulations on the estimate of ``content`` (G-state → literal) when
        ``active`` and, for scope ``executed``, when it holds a W ⊗ P state."""
        g, est = self.g, {}
        for s, lit in content.items():
            if s[0] == "d":
                est.setdefault(s[1], []).append(lit)
        est = {w: g.or_(lits) for w, lits in est.items()}
        active = g.and_([active, g.or_(list(est.values()))]
                        + ([g.or_([lit for s, lit in content.items() if s[0] == "p"])]
                           if problem.scope == EXECUTED else []))
        require_stipulations(g, problem.stipulations, problem.groups, est, active, where, {},
                             lambda key: True)

    def solve(self, deadline: Deadline = NO_DEADLINE) -> ModelAnswer:
        """Maximise the weight (one worker, fixed seed) until ``deadline``."""
        ok, solver, status = solve_cp(self.model, [], deadline)
        if ok is False:
            return ModelAnswer("infeasible")
        if ok is None:                      # no solution: CP-SAT's bound may be a default 0
            return ModelAnswer("unknown")
        bound = solver.best_objective_bound
        bound = self.offset + math.floor(bound + 1e-6) if math.isfinite(bound) else None
        choice = {e: x for (e, x), v in self.h.items()
                  if not isinstance(v, bool) and solver.value(v)}
        choice.update(self.free)
        weight = self.offset + int(round(solver.objective_value))
        return ModelAnswer("optimal" if status == cp_model.OPTIMAL else "feasible", choice,
                           weight, weight if status == cp_model.OPTIMAL else bound,
                           any(solver.value(v) for v in self._over),
                           sum(1 for u in self._use if u is True or solver.value(u)))
