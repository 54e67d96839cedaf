"""The ``sat`` encoding: bounded divulged plans in CNF, solved with python-sat.

The write-up is ``encodings/sat.md``; the functions below follow its
sections in order and carry their names.  The stream cuts of family 10 are
in :mod:`synth.encodings.sat_streams` (:class:`StreamCuts`, a mixin of
:class:`SatEncoding`), the loop and cycle cuts in :mod:`synth.encodings.sat_loops`
(:class:`LoopCuts`), the exact knowledge slots of family 11 in
:mod:`synth.encodings.sat_slots` (:class:`KnowledgeSlots`), the find-pair
families 13 and 14 in :mod:`synth.encodings.sat_plans` (:class:`PlanFamilies`),
the solver and its gates in :mod:`synth.encodings.cnf`.

Classes
-------
SatEncoding
    D with at most N vertices (state-determined, typed, BFS-numbered) on one
    incremental solver; ``solve(n)`` asks for exactly n vertices under
    assumptions.
SatReachedSets
    The polynomial encoding of MODEL §4's facts for an explicit or ``world``
    observer: a reached set R of W ⊗ h⁻¹⟨SDE(I)⟩, existence at any size.

Reachability that feeds a positive literal is made exact by Clark
completion plus loop formulas added lazily [1]: after each model the driver
compares the model's reached pairs with the real ones of the decoded D and
calls :meth:`SatEncoding.cut_unfounded`.

References
----------
[1] F. Lin, Y. Zhao, "ASSAT: computing answer sets of a logic program by SAT
    solvers", Artificial Intelligence 157, 2004.
[2] V. Ulyantsev, I. Zakirzyanov, A. Shalyto, "BFS-based symmetry breaking
    predicates for DFA identification", LATA 2015.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Mapping

from pysat.card import CardEnc, EncType

from synth.deadline import NO_DEADLINE, Deadline
from synth.encodings import DEFAULT_SOLVER
from synth.encodings.bounded import (BoundedEncoding, Model, ReachedSets, configured,
                                     every_observer_state)
from synth.encodings.cnf import CnfBuilder
from synth.encodings.cyclic import CyclicCuts, CyclicReachedCuts
from synth.model.problem import EXECUTED, STRONG_CYCLIC
from synth.encodings.instance import Clock, Instance, StateGraph, reached_within
from synth.encodings.sat_loops import LoopCuts, find_cycle
from synth.encodings.sat_plans import PlanFamilies
from synth.encodings.sat_slots import KnowledgeSlots
from synth.encodings.sat_streams import StreamCuts

__all__ = ["SatEncoding", "SatConfig", "SatReachedSets", "DEFAULT_SOLVER"]


class _SatModel(Model):
    """What both sat models share: the gates, selectors, cores, size."""

    gates = property(lambda self: self.cnf, doc="The CnfBuilder of this model.")

    def new_selector(self, key: tuple) -> int:
        return self.cnf.selector(key)

    def core_selectors(self) -> list:
        core = set(self.cnf.solver.get_core() or ())
        return [key for key, s in self.selectors.items() if s in core]

    @property
    def size(self) -> tuple[int, int]:
        return self.cnf.variables, self.cnf.clauses

    def close(self) -> None:
        self.cnf.close()


@dataclass(frozen=True)
class SatConfig:
    """What a :class:`SatEncoding` is built with besides its instance and capacity
    (see its docstring for each); ``SatEncoding(inst, N, solver=..., ...)`` builds one,
    and so does ``backend("sat").configure(...)``."""

    solver: str = DEFAULT_SOLVER
    plausible: bool = False
    allow_equal: bool = False
    slots: Mapping | None = field(default=None, compare=False)
    deadline: Deadline = NO_DEADLINE
    record: bool = False
    pair: str | None = None
    strict_inside: bool = False
    decoy: bool = False
    anchors: tuple | None = None
    spine: tuple | None = None


class SatEncoding(StreamCuts, KnowledgeSlots, LoopCuts, CyclicCuts, PlanFamilies, _SatModel,
                  BoundedEncoding):
    """Bounded D with at most ``capacity`` vertices (see ``encodings/sat.md``).

    Parameters
    ----------
    inst : Instance
    capacity : int
        N, the number of vertex slots; ``solve(n)`` for n ≤ N.
    config : SatConfig, optional
        The options below as one value; or give them as keywords.
    solver : str
        Any python-sat solver name (default Glucose 4.1, :data:`DEFAULT_SOLVER`).
    plausible, allow_equal : bool
        MODEL §4 conditions 4 and 2.
    slots : mapping, optional
        Perfect observer only: the exact knowledge-slot model (family 11 of
        the write-up), with ``slots[c]`` symbolic observer states for stream
        class c (classes not listed get one).  Without it, the perfect
        observer is refined by stream cuts (:meth:`add_stream`).
    """

    name = "sat"

    def __init__(self, inst: Instance, capacity: int, config: "SatConfig | None" = None,
                 **options):
        c = configured(SatConfig, config, options)
        slots, anchors, spine, pair = c.slots, c.anchors, c.spine, c.pair
        self.config = c
        self.inst = inst
        self.N = capacity
        self.plausible = c.plausible
        self.allow_equal = c.allow_equal
        self.pair = pair                # find-pair: "cover", "decoy" or "plan" (no P given)
        self.strict_inside = c.strict_inside
        self.decoy = c.decoy            # find-divulged --decoy: D a decoy cover of P
        self.cnf = CnfBuilder(c.solver, Clock(c.deadline, "building the sat model"), c.record)
        self.selectors: dict = {}       # (stipulation index, where) -> literal
        self.exact: list = []           # (tag, StateGraph) with exact reachability
        self.streams: list = []
        self.hindsight_cuts: list = []  # (stipulation index, u, u·v) of add_hindsight
        self._layers: dict = {(): {inst.w0: {0: self.cnf.TRUE}}}   # stream prefix -> q layer
        self._complete: set = {()}      # prefixes whose q layer is exact (completion added)
        self._steps: dict = {}          # stream prefix x[:i+1] -> W steps from layer i with image x[i]
        self._witnesses: dict = {}      # (stream, targets) -> witness literal
        self._negated: dict = {}        # event -> [[-delta(d, e, d2) for d2] for d] (stream cuts)
        self.slots = None if slots is None or not inst.perfect else dict(slots)
        self.overflow = None            # the literal "some observer state has no slot"
        self.anchors = None if anchors is None else tuple(map(tuple, anchors))
        self.spine = None if spine is None or anchors is not None else tuple(spine)
        # set by the families that need them (observer_reachability, green_policy, …)
        self._world = None              # W as a StateGraph (perfect observer)
        self._green = self._pol = None  # decoys: the green pairs and the policy literals
        self._pair_cuts = None          # find-pair: which cuts block a D ("policy", "cycles")
        self._S = None                  # find-pair, modes cover/decoy: the plan-inside literals
        self._terminal = None           # find-pair, mode plan: the terminal literals
        self._slot_overflow: dict = {}  # knowledge slots: the overflow literal per class
        self._use = self._T = None      # knowledge slots: use and transition literals
        self._val = None                # the last model, decoded
        self.build()

    # -- D: vertices, types, transitions -----------------------------------
    def u(self, d):      # vertex slot d is used
        return self.cnf.var("u", d)

    def a(self, d):      # vertex d is an act vertex
        return self.cnf.var("a", d)

    def delta(self, d, e, d2):
        return self.cnf.var("delta", d, e, d2)

    def t(self, d, e):   # d has an e-edge
        return self.cnf.var("t", d, e)

    # -- the literal operations of synth.encodings.bounded ---------------------
    slot, act_lit, step, edge = u, a, delta, t

    def policy(self, s, d, e):
        return self._pol(s, d, e)

    def green_of(self, s, d):
        return self._green(s, d)

    def plan_reaches(self, s, d):
        return self._S(s, d)

    def implies(self, a, b) -> None:
        self.cnf.add([-a, b])

    def forbid(self, a) -> None:
        self.cnf.add([-a])

    def read_model(self) -> None:
        self._val = set(l for l in self.cnf.solver.get_model() if l > 0)

    def value(self, lit) -> bool:
        return lit in self._val

    def vertex_slots(self):
        cnf, N = self.cnf, self.N
        cnf.add([self.u(0)])
        cnf.add([self.a(0) if self.inst.initial_act else -self.a(0)])
        for d in range(N - 1):
            cnf.add([-self.u(d + 1), self.u(d)])

    def transitions(self):
        cnf, N, inst = self.cnf, self.N, self.inst
        for e, is_act in enumerate(inst.is_action):
            for d in range(N):
                row = [self.delta(d, e, d2) for d2 in range(N)]
                for d2, x in enumerate(row):
                    cnf.add([-x, self.u(d)]); cnf.add([-x, self.u(d2)])
                    if is_act:
                        cnf.add([-x, self.a(d)]); cnf.add([-x, -self.a(d2)])
                    else:
                        cnf.add([-x, -self.a(d)]); cnf.add([-x, self.a(d2)])
                if N > 1:   # state-determined: at most one target per (d, e)
                    amo = CardEnc.atmost(row, bound=1, vpool=cnf.pool,
                                         encoding=EncType.seqcounter if N > 6 else EncType.pairwise)
                    for c in amo.clauses:
                        cnf.add(c)
                t = self.t(d, e)
                cnf.add([-t] + row)
                for x in row:
                    cnf.add([t, -x])

    def bfs_symmetry_breaking(self):
        """Vertices numbered in BFS order from vertex 0, events in index order [2].

        With ``spine`` (an execution of L(P) ∩ L(W), event indices): the vertices
        D's run on it visits come first, numbered in the order of their first
        visit, and only the others (off the spine) in BFS order, discovered from
        every vertex in number order.  ``spine(t, d)``: the run is at d after t
        events (forced true along the true run: D covers P; at most one per t);
        ``on(d)``: the run visits d.  Every D with all its vertices reachable has
        exactly one such numbering.
        """
        cnf, N, E = self.cnf, self.N, len(self.inst.events)
        if N <= 1:
            return
        on = {j: [] for j in range(N)}      # clause prefix: [on(j)] on the spine, else []
        if self.spine is not None:
            run = [[cnf.var("spine", t, d) for d in range(N)] for t in range(len(self.spine) + 1)]
            cnf.add([run[0][0]])
            for t, e in enumerate(self.spine):
                for d in range(N):
                    for d2 in range(N):
                        cnf.add([-run[t][d], -self.delta(d, e, d2), run[t + 1][d2]])
            for t in range(len(run)):
                for d in range(N):
                    for d2 in range(d):
                        cnf.add([-run[t][d], -run[t][d2]])
                    if d >= 1:      # d's first visit comes after d - 1's
                        cnf.add([-run[t][d]] + [run[t2][d - 1] for t2 in range(t)])
            for j in range(N):
                on[j] = [cnf.or_([run[t][j] for t in range(len(run))])]
        edge = {}   # (i, j): some transition i -> j
        for i in range(N):
            for j in range(1, N):
                edge[i, j] = cnf.or_([self.delta(i, e, j) for e in range(E)])
        par = {}
        for j in range(1, N):
            for i in range(j):
                p = par[j, i] = cnf.var("par", j, i)
                earlier = [edge[k, j] for k in range(i)]
                # p <-> edge(i, j) and no edge(k, j) for k < i
                cnf.add([-p, edge[i, j]])
                for x in earlier:
                    cnf.add([-p, -x])
                cnf.add([p, -edge[i, j]] + earlier)
            cnf.add([-self.u(j)] + on[j] + [par[j, i] for i in range(j)])
        for j in range(1, N - 1):
            for i in range(j):
                for k in range(i):
                    cnf.add(on[j] + [-par[j, i], -par[j + 1, k]])
        # minimal event from i to j
        mins = {}
        for i in range(N):
            for j in range(i + 1, N):
                for e in range(E):
                    m = mins[i, e, j] = cnf.var("min", i, e, j)
                    prior = [self.delta(i, f, j) for f in range(e)]
                    cnf.add([-m, self.delta(i, e, j)])
                    for x in prior:
                        cnf.add([-m, -x])
                    cnf.add([m, -self.delta(i, e, j)] + prior)
        for j in range(1, N - 1):
            for i in range(j):
                for e in range(E):
                    for f in range(e):
                        cnf.add(on[j] + [-par[j, i], -par[j + 1, i], -mins[i, e, j],
                                         -mins[i, f, j + 1]])

    def anchored_executions(self):
        """Anchor i of ``anchors`` ends at its own vertex (instead of the BFS numbering).

        ``anchors`` are executions of L(P) ∩ L(W) (words of event indices) that
        every D maps to pairwise distinct vertices
        (:func:`synth.synthesis.strategy.plan_clique`).  Vertex 0 is D's
        initial vertex; it holds at most one anchor (the empty word, if it is
        one): ``z(i)`` says anchor i is there, and the others take 1, 2, …
        in list order.  Every D with at most N vertices has such a
        numbering.  ``run(i, t, d)``: D's run on anchor i is at d after t
        events (D is state-determined and covers P, so the run exists and
        is unique); the forward closure makes the true run's literals true,
        and the placement forbids every other end.
        """
        cnf, N = self.cnf, self.N
        below = -cnf.TRUE           # g(i): the anchor at vertex 0 comes before i
        for i, word in enumerate(self.anchors):
            run = [[cnf.var("run", i, t, d) for d in range(N)] for t in range(len(word) + 1)]
            cnf.add([run[0][0]])
            for t, e in enumerate(word):
                for d in range(N):
                    for d2 in range(N):
                        cnf.add([-run[t][d], -self.delta(d, e, d2), run[t + 1][d2]])
            end = run[-1]
            z = cnf.var("anchor0", i)
            if not word:
                cnf.add([z])
            cnf.add([-z, -below])
            places = ((z, 0), (below, i), (None, i + 1))
            for d in range(N):
                if d not in (0, i, i + 1):
                    cnf.add([-end[d]])
            for cond, d in places:
                lits = [-cond] if cond is not None else [z, below]
                for _, d2 in places:
                    if d2 != d and d2 < N:
                        cnf.add(lits + [-end[d2]])
                cnf.add(lits + ([end[d]] if d < N else []))
            nxt = cnf.new()
            cnf.add([-nxt, below, z]); cnf.add([nxt, -below]); cnf.add([nxt, -z])
            below = nxt

    # -- reachability in (graph ⊗ D) -----------------------------------------
    def r(self, tag, s, d):
        return self.cnf.var(tag, s, d)

    reached = r

    def _par(self, tag, k, d, d2):
        return self.cnf.var(tag + "/par", k, d, d2)

    def reachability(self, tag: str, g: StateGraph, state_act, exact: bool):
        """r(s, d): (s, d) is reached in g ⊗ D.  Closure always; completion if ``exact``."""
        cnf, N = self.cnf, self.N
        cnf.add([self.r(tag, g.initial, 0)])
        for s, st in enumerate(g.states):
            act = state_act(st)
            for d in range(N):
                x = self.r(tag, s, d)
                cnf.add([-x, self.u(d)])
                cnf.add([-x, self.a(d) if act else -self.a(d)])
        for k, (s, e, t) in enumerate(g.edges):
            for d in range(N):
                rs = self.r(tag, s, d)
                for d2 in range(N):
                    cnf.add([-rs, -self.delta(d, e, d2), self.r(tag, t, d2)])
        if not exact:
            return
        self.exact.append((tag, g))
        for t in range(len(g.states)):
            for d2 in range(N):
                if t == g.initial and d2 == 0:
                    continue
                support = []
                for k in g.incoming[t]:
                    s, e, _ = g.edges[k]
                    for d in range(N):
                        p = self._par(tag, k, d, d2)
                        cnf.add([-p, self.r(tag, s, d)])
                        cnf.add([-p, self.delta(d, e, d2)])
                        support.append(p)
                cnf.add([-self.r(tag, t, d2)] + support)

    # -- solving ------------------------------------------------------------
    def size_assumptions(self, n: int | None) -> list[int]:
        if n is None:
            return []
        lits = [self.u(n - 1)]
        if n < self.N:
            lits.append(-self.u(n))
        return lits

    def solve(self, n: int | None = None, keys=None, deadline: Deadline = NO_DEADLINE,
              relax: bool = False) -> bool | None:
        """Is there a D with exactly n vertices (at most N if ``n`` is None)?

        ``keys``: the stipulation selectors switched on (None: all).  With
        knowledge slots, ``relax`` allows observer states without a slot
        (the relaxation); otherwise none may overflow (exact).
        """
        sels = self.selectors.values() if keys is None else [self.selectors[k] for k in keys]
        extra = [] if self.overflow is None or relax else [-self.overflow]
        return self.cnf.solve(self.size_assumptions(n) + extra + list(sels), deadline)

    def overflow_in_core(self) -> bool:
        """Whether the last unsat answer needed the assumption "no overflow"."""
        return self.overflow is not None and -self.overflow in set(self.cnf.solver.get_core() or ())


class SatReachedSets(CyclicReachedCuts, _SatModel, ReachedSets):
    """Existence at any size (explicit or ``world`` observer), MODEL §4's facts.

    r(m) for each state m = (w, B) of M = W ⊗ h⁻¹⟨SDE(I)⟩: m ∈ R.  R contains
    the states L(P) ∩ L(W) reaches, every state of R is reached from the
    start through R (completion + lazy loop formulas), R meets the escapes
    (strictness), R stays green (plausible), and Φ holds on every estimate
    E_B = { w : (w, B) ∈ R }.  R is realised by the sub-graph of M on R.
    """

    name = "sat"

    def __init__(self, inst: Instance, *, solver: str = DEFAULT_SOLVER,
                 plausible: bool = False, allow_equal: bool = False,
                 deadline: Deadline = NO_DEADLINE, record: bool = False,
                 pair: str | None = None):
        assert not inst.perfect
        self.inst = inst
        self.pair = pair
        self.cnf = cnf = CnfBuilder(solver, Clock(deadline, "building the sat model"), record)
        self.selectors: dict = {}
        self.R = None                   # the last model's reached set
        self._val = None                # the last model, decoded
        # find-pair (pair_families): green pairs, policy, plan-inside, goal and act literals
        self._green = self._pol = self._S = self._goal = self._act = None
        g = inst.model
        self.g = g
        r = self.r
        cnf.add([r(g.initial)])
        for m in inst.model_plan:
            cnf.add([r(m)])
        for t in range(len(g.states)):
            if t == g.initial:
                continue
            support = []
            for k in g.incoming[t]:
                p = cnf.var("par", k)
                cnf.add([-p, r(g.edges[k][0])])
                support.append(p)
            cnf.add([-r(t)] + support)
        if plausible:
            for m in inst.off_green(g):
                cnf.add([-r(m)])
        if pair is not None:
            self.pair_families(allow_equal)
            return
        if not allow_equal:
            cnf.add([r(m) for m in inst.model_escapes] or [-cnf.TRUE])
        self.observer_stipulations()

    def pair_families(self, allow_equal: bool) -> None:
        """find-pair at any size (``pair.md``): a plan inside R (modes cover and decoy).

        green(m): the plan closure computed inside R (an act state picks an
        action ``pol(m, e)`` into a green state of R; an obs state needs every
        successor in R and green); S(m): the states the policy plan reaches
        from the start (exact: completion); decoy: every state of R green.
        Strictness and the stipulations (on R, or in scope ``executed`` on the
        states S reaches) as in the bounded model.  Policy cycles are cut
        lazily (strong-cyclic problems: green states that reach no goal, and
        unfounded S states, :mod:`synth.encodings.cyclic`).
        """
        cnf, inst, g = self.cnf, self.inst, self.g
        r = self.r
        goal = [w in inst.problem.goal for w, _ in g.states]
        act = [inst.world.types[w] == "act" for w, _ in g.states]
        green = lambda m: cnf.var("green", m)       # noqa: E731
        pol = lambda m, e: cnf.var("pol", m, e)     # noqa: E731
        S = lambda m: cnf.var("S", m)               # noqa: E731
        self._green, self._pol, self._S, self._goal, self._act = green, pol, S, goal, act
        out = [[g.edges[k] for k in g.outgoing[m]] for m in range(len(g.states))]
        if self.pair not in ("cover", "decoy"):
            # D = P is no reached-set property: D_R may add edges between reached
            # states that make it loop, so mode "plan" has no any-size model
            raise ValueError(f"no reached-set model for mode {self.pair!r}")
        for m in range(len(g.states)):
            G = green(m)
            cnf.add([-G, r(m)])
            cnf.add([-S(m), G])
            if self.pair == "decoy":
                cnf.add([-r(m), G])
            if goal[m]:
                continue
            if not out[m]:
                cnf.add([-G])
            elif act[m]:
                for _, e, t in out[m]:
                    cnf.add([-pol(m, e), r(t)])
                    cnf.add([-pol(m, e), green(t)])
                cnf.add([-G] + [pol(m, e) for _, e, _ in out[m]])
            else:
                for _, e, t in out[m]:
                    cnf.add([-G, r(t)])
                    cnf.add([-G, green(t)])
        cnf.add([S(g.initial)])
        support: dict = {}
        for k, (m, e, t) in enumerate(g.edges):
            if goal[m]:
                continue
            via = [S(m)] + ([pol(m, e)] if act[m] else [])
            cnf.add([-x for x in via] + [S(t)])
            sup = cnf.var("S/par", k)
            for x in via:
                cnf.add([-sup, x])
            support.setdefault(t, []).append(sup)
        for t in range(len(g.states)):
            if t != g.initial:
                cnf.add([-S(t)] + support.get(t, []))
        if not allow_equal:
            beyond = []
            for m in range(len(g.states)):
                for _, e, t in out[m]:
                    if goal[m]:
                        beyond.append(cnf.and_([S(m), r(t)]))
                    elif act[m]:
                        beyond.append(cnf.and_([S(m), r(t), -pol(m, e)]))
            cnf.add(beyond or [-cnf.TRUE])
        seen_by = S if inst.problem.scope == EXECUTED else r
        for B, ms in every_observer_state(inst):
            est = {w: r(m) for m, w in ms}
            active = cnf.and_([cnf.or_(list(est.values())), cnf.or_([seen_by(m) for m, _ in ms])])
            self.stipulation_constraints(est, active, B)

    def r(self, m):
        return self.cnf.var("r", m)

    member = r

    def solve(self, n=None, keys=None, deadline: Deadline = NO_DEADLINE) -> bool | None:
        """Is there such an R, with the selectors ``keys`` on (None: all)?  ``n`` is ignored."""
        sels = self.selectors if keys is None else {k: self.selectors[k] for k in keys}
        while True:
            res = self.cnf.solve(list(sels.values()), deadline)
            if not res:
                return res
            if not self._cut():
                return True

    def _cut(self) -> bool:
        val = set(l for l in self.cnf.solver.get_model() if l > 0)
        self._val = val
        g = self.g
        R = {m for m in range(len(g.states)) if self.r(m) in val}
        unfounded = R - reached_within(g, R)
        if not unfounded:
            self.R = R
            if self.pair is not None and self.inst.problem.solution == STRONG_CYCLIC:
                return self.cut_cyclic_pair()
            return self.pair is not None and self._cut_pair_cycle(R)
        external = [self.cnf.var("par", k) for t in unfounded for k in g.incoming[t]
                    if g.edges[k][0] not in unfounded]
        for t in unfounded:
            self.cnf.add([-self.r(t)] + external)
        return True

    def _cut_pair_cycle(self, R: set) -> bool:
        """A cycle of the policy among green states (a plan that never ends): cut it."""
        g, val = self.g, self._val
        nodes = {m for m in range(len(g.states)) if self._green(m) in val}

        def succ(m):
            if self._goal[m]:
                return []
            return [(e, t) for _, e, t in (g.edges[k] for k in g.outgoing[m])
                    if t in nodes and (not self._act[m] or self._pol(m, e) in val)]
        cycle = find_cycle(nodes, succ)
        if cycle is None:
            return False
        self.cnf.add([l for m, e, _ in cycle
                      for l in [-self._green(m)] + ([-self._pol(m, e)] if self._act[m] else [])])
        return True

    def policy_plan(self):
        """find-pair: the policy plan from the start inside R (vertex ids are M states)."""
        from synth.model.pgraph import PGraph
        g, val, inst = self.g, self._val, self.inst
        start = g.initial
        types, edges, stack, seen = {}, [], [start], {start}
        while stack:
            m = stack.pop()
            types[g.states[m]] = inst.world.types[g.states[m][0]]
            if self._goal[m]:
                continue
            for _, e, t in (g.edges[k] for k in g.outgoing[m]):
                if self._act[m] and self._pol(m, e) not in val:
                    continue
                edges.append((g.states[m], g.states[t], inst.events[e]))
                if t not in seen:
                    seen.add(t)
                    stack.append(t)
        return PGraph.build(types, [g.states[start]], edges)
