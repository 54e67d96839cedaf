"""The ``cpsat`` encoding: bounded divulged plans as a CP-SAT model (OR-Tools).

The write-up is ``encodings/cpsat.md``; the methods of
:class:`CpSatEncoding` follow its sections in order and carry their names.

It is modelled independently of the ``sat`` encoding (``sat.py``), so the
two can check each other:

- D's transitions are integer successor variables ``succ[d, e]`` in
  [-1, N-1] (-1: no edge), channelled to booleans ``b[d, e, d2]``;
- BFS symmetry breaking is one integer key per vertex,
  ``key[j] = E·parent[j] + label[j]``: the smallest (source, event) pair of an
  edge into j from an earlier vertex (an ``add_element`` over the successor
  array), strictly increasing in j;
- reachability in (graph ⊗ D) is exact by construction: closure, and every
  reached pair is founded on a reached predecessor of strictly smaller
  integer rank (``rank`` IntVars with enforcement literals), so no loop cuts
  are ever needed (:meth:`CpSatEncoding.cut_unfounded` returns 0).

:class:`CpSatReachedSets` is the any-size step (MODEL §4's facts) in CP-SAT:
a reached set R of M = W ⊗ h⁻¹⟨SDE(I)⟩ with integer ranks, independent of
``sat.SatReachedSets`` (which uses lazy loop formulas).

The gates and one solve are in :mod:`synth.encodings.cpsat_lits` (:class:`Lits`,
:func:`solve_cp`), the find-pair and decoy families (sections 13, 14) in
:mod:`synth.encodings.cpsat_plans` (:class:`PlanFamilies`, a mixin of
:class:`CpSatEncoding`), the knowledge slots (section 11) in
:mod:`synth.encodings.cpsat_slots` (:class:`KnowledgeSlots`, likewise).

CP-SAT is stateless: the model is kept, and each ``solve`` runs a fresh
:class:`CpSolver` on it with the size and selector literals as assumptions,
one worker and seed 0 (repeatable runs, minimised cores).

References
----------
[1] V. Ulyantsev, I. Zakirzyanov, A. Shalyto, "BFS-based symmetry breaking
    predicates for DFA identification", LATA 2015.
[2] L. Perron, F. Didier, "CP-SAT", Google OR-Tools (v9.15).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Mapping

from ortools.sat.python import cp_model

from synth.deadline import NO_DEADLINE, Deadline
from synth.encodings.bounded import (BoundedConfig, BoundedEncoding, Model, ReachedSets,
                                     configured)
from synth.encodings.cpsat_lits import Lits, solve_cp
from synth.encodings.cpsat_plans import PlanFamilies
from synth.encodings.cpsat_slots import KnowledgeSlots
from synth.encodings.instance import Clock, Instance, StateGraph

__all__ = ["CpSatEncoding", "CpSatConfig", "CpSatReachedSets", "Lits", "solve_cp"]


class _CpSatModel(Model):
    """What both cpsat models share: the gates, selectors, cores, size."""

    gates = property(lambda self: self.g, doc="The _Lits of this model.")

    def new_selector(self, key: tuple):
        return self.model.new_bool_var(f"sel{key[0]}")

    def core_selectors(self) -> list:
        """Keys whose selectors are in the infeasibility core of the last unsat solve."""
        if self._solver is None or self._status != cp_model.INFEASIBLE:
            return []
        core = set(self._solver.sufficient_assumptions_for_infeasibility())
        return [key for key, s in self.selectors.items() if s.index in core]

    @property
    def size(self) -> tuple[int, int]:
        p = self.model.proto
        return len(p.variables), len(p.constraints)

    def close(self) -> None:
        self._solver = None


@dataclass(frozen=True)
class CpSatConfig(BoundedConfig):
    """What a :class:`CpSatEncoding` is built with besides its instance and capacity
    (see its docstring for each); ``CpSatEncoding(inst, N, plausible=..., ...)`` builds
    one, and so does ``backend("cpsat").configure(...)``."""

    slots: Mapping | None = field(default=None, compare=False)
    pair: str | None = None
    strict_inside: bool = False
    decoy: bool = False


class CpSatEncoding(KnowledgeSlots, PlanFamilies, _CpSatModel, BoundedEncoding):
    """Bounded D with at most ``capacity`` vertices (see ``encodings/cpsat.md``).

    Parameters
    ----------
    inst : Instance
    capacity : int
        N, the number of vertex slots; ``solve(n)`` for n ≤ N.
    config : CpSatConfig, optional
        The options below as one value; or give them as keywords.
    plausible, allow_equal : bool
        MODEL §4 conditions 4 and 2.
    slots : mapping, optional
        Perfect observer only: the exact knowledge-slot model, ``slots[c]`` symbolic
        observer states for stream class c.
    """

    name = "cpsat"

    def __init__(self, inst: Instance, capacity: int, config: CpSatConfig | None = None,
                 **options):
        c = configured(CpSatConfig, config, options)
        if capacity < 1:
            raise ValueError("capacity must be at least 1")
        self.config = c
        self.pair, self.strict_inside, self.decoy = c.pair, c.strict_inside, c.decoy
        self.slots = None if c.slots is None or not inst.perfect else dict(c.slots)
        self.overflow = None
        self.inst = inst
        self.N = capacity
        self.E = len(inst.events)
        self.plausible = c.plausible
        self.allow_equal = c.allow_equal
        self.model = cp_model.CpModel()
        self.clock = Clock(c.deadline, "building the cpsat model")
        self.g = Lits(self.model, self.clock)
        self.selectors: dict = {}
        self.streams: list = []
        self.hindsight_cuts: list = []  # (stipulation index, u, u·v) of add_hindsight
        self.exact: list = []           # (tag, StateGraph) with exact reachability
        self._reach: dict = {}          # tag -> {(s, d): literal}
        self._solver = None
        self._status = None
        self._world = None
        self._layers: dict = {(): {(inst.w0, 0): True}}   # stream prefix -> {(w, d): literal}
        self.anchors = None if c.anchors is None else tuple(map(tuple, c.anchors))
        self.clock.check()
        self.build()

    def d_families(self):
        """Families 1–4, D itself: vertex slots, successors, typing, its numbering."""
        self.vertex_slots()
        self.successors()
        self.typing()
        if self.anchors is None:
            self.bfs_canonical_form()
        else:
            self.anchored_executions()

    # -- D: vertex slots, successors, types --------------------------------
    def vertex_slots(self):
        """u[d]: slot d is a vertex of D; a prefix of the slots, u[0] true."""
        m, N = self.model, self.N
        self.u = [m.new_bool_var(f"u{d}") for d in range(N)]
        m.add(self.u[0] == 1)
        for d in range(N - 1):
            m.add_implication(self.u[d + 1], self.u[d])
        self.nv = m.new_int_var(1, N, "n")          # the number of vertices
        m.add(self.nv == sum(self.u))

    def successors(self):
        """succ[d, e] ∈ [-1, N-1] (-1: no e-edge), channelled to b[d, e, d2] ⇔ succ = d2."""
        m, N, E = self.model, self.N, self.E
        self.succ = {}
        self.b = {}
        for d in range(N):
            for e in range(E):
                self.clock.tick()
                x = self.succ[d, e] = m.new_int_var(-1, N - 1, f"succ{d},{e}")
                row = []
                for d2 in range(-1, N):
                    lit = self.b[d, e, d2] = m.new_bool_var(f"b{d},{e},{d2}")
                    m.add(x == d2).only_enforce_if(lit)
                    m.add(x != d2).only_enforce_if(~lit)
                    row.append(lit)
                m.add_exactly_one(row)
                # edges only between used slots: target < n, and none from an unused slot
                m.add(x < self.nv)
                m.add(x == -1).only_enforce_if(~self.u[d])

    def has(self, d, e):
        """The literal "d has an e-edge" (succ[d, e] ≠ -1)."""
        return ~self.b[d, e, -1]

    # -- the literal operations of synth.encodings.bounded ---------------------
    edge = has
    joint_always_exact = True

    def slot(self, d):
        return self.u[d]

    def act_lit(self, d):
        return self.act[d]

    def step(self, d, e, d2):
        return self.b[d, e, d2]

    def reached(self, tag, s, d):
        return self._reach[tag][s, d]

    def policy(self, s, d, e):
        return self.pol[s, d, e]

    def green_of(self, s, d):
        return self.green[s, d]

    def plan_reaches(self, s, d):
        return self.S[s, d]

    def implies(self, a, b) -> None:
        self.model.add_implication(a, b)

    def forbid(self, a) -> None:
        self.model.add(a == 0)

    def value(self, lit) -> bool:
        return bool(self._solver.boolean_value(lit))

    @staticmethod
    def estimate_order(per_w: dict):
        return sorted(per_w.items(), key=lambda kv: str(kv[0]))

    def typing(self):
        """act[d]: an action edge goes act → obs, an observation edge obs → act."""
        m, N, inst = self.model, self.N, self.inst
        self.act = [m.new_bool_var(f"act{d}") for d in range(N)]
        m.add(self.act[0] == int(inst.initial_act))
        for d in range(1, N):
            m.add(self.act[d] == 0).only_enforce_if(~self.u[d])
        for e, is_act in enumerate(inst.is_action):
            for d in range(N):
                src = self.act[d] if is_act else ~self.act[d]
                m.add_implication(self.has(d, e), src)
                for d2 in range(N):
                    dst = ~self.act[d2] if is_act else self.act[d2]
                    m.add_implication(self.b[d, e, d2], dst)

    def bfs_canonical_form(self):
        """Vertices numbered in BFS order from 0, events in index order [1].

        For each slot j ≥ 1: parent[j] ∈ [0, j] (j: unused), label[j] ∈ [0, E-1],
        key[j] = E·parent[j] + label[j] = min { E·i + e : i < j, succ[i, e] = j }
        (an element constraint says succ[parent, label] = j; enforced bounds say
        it is the minimum), and key is strictly increasing over the used slots.
        """
        m, N, E = self.model, self.N, self.E
        self.parent, self.label, self.key = {}, {}, {}
        for j in range(1, N):
            p = self.parent[j] = m.new_int_var(0, j, f"parent{j}")
            lab = self.label[j] = m.new_int_var(0, max(E - 1, 0), f"label{j}")
            k = self.key[j] = m.new_int_var(0, E * (j + 1) - 1 if E else 0, f"key{j}")
            m.add(k == E * p + lab)
            m.add(p == j).only_enforce_if(~self.u[j])
            m.add(lab == 0).only_enforce_if(~self.u[j])
            m.add(p <= j - 1).only_enforce_if(self.u[j])
            if E == 0:
                continue
            # element: succ[i, e] at index E·i + e for i < j; E dummies (-2) for "unused"
            arr = [self.succ[i, e] for i in range(j) for e in range(E)] + [-2] * E
            target = m.new_int_var(-2, j, f"tgt{j}")
            m.add(target == j).only_enforce_if(self.u[j])
            m.add(target == -2).only_enforce_if(~self.u[j])
            m.add_element(k, arr, target)
            for i in range(j):
                for e in range(E):
                    m.add(k <= E * i + e).only_enforce_if(self.b[i, e, j])
        for j in range(1, N - 1):
            m.add(self.key[j] < self.key[j + 1]).only_enforce_if(self.u[j + 1])

    def anchored_executions(self):
        """Anchor i of ``anchors`` ends at its own vertex, instead of the BFS form.

        As family 3 of ``encodings/sat.md`` (*anchored numbering*): the run of
        D on anchor i is ``pos[i][t]`` (an element constraint on ``succ`` per
        event; D covers P, so the run never leaves the slots), ``zero`` is the
        anchor at vertex 0 (−1: none; the empty word, if it is an anchor),
        and anchor i ends at 0 if it is ``zero``, at i if ``zero`` comes
        before it, at i + 1 otherwise.
        """
        m, N, k = self.model, self.N, len(self.anchors)
        zero = m.new_int_var(-1, max(k - 1, 0), "anchor0")
        for i, word in enumerate(self.anchors):
            if not word:
                m.add(zero == i)
            pos = m.new_constant(0)
            for t, e in enumerate(word):
                nxt = m.new_int_var(0, N - 1, f"run{i},{t + 1}")
                m.add_element(pos, [self.succ[d, e] for d in range(N)], nxt)
                pos = nxt
            here = m.new_bool_var(f"anchor0={i}")
            before = m.new_bool_var(f"anchor0<{i}")
            m.add(zero == i).only_enforce_if(here)
            m.add(zero != i).only_enforce_if(~here)
            if i:
                m.add_linear_constraint(zero, 0, i - 1).only_enforce_if(before)
                m.add_linear_expression_in_domain(
                    zero, cp_model.Domain.from_values([-1, *range(i, k)])
                ).only_enforce_if(~before)
            else:
                m.add(before == 0)
            m.add(pos == 0).only_enforce_if(here)
            m.add(pos == i).only_enforce_if(before)
            m.add(pos == i + 1).only_enforce_if(~here, ~before)

    # -- reachability in (graph ⊗ D) ---------------------------------------
    def reachability(self, tag: str, g: StateGraph, state_act, exact: bool) -> dict:
        """reached(s, d) for (s, d) ∈ g × slots: closure; foundedness with ranks if ``exact``."""
        m, N = self.model, self.N
        r = {}
        for s, st in enumerate(g.states):
            act = state_act(st)
            for d in range(N):
                self.clock.tick()
                x = r[s, d] = m.new_bool_var(f"{tag}r{s},{d}")
                m.add_implication(x, self.u[d])
                m.add_implication(x, self.act[d] if act else ~self.act[d])
        m.add(r[g.initial, 0] == 1)
        self._reach[tag] = r
        # closure: reached(s, d) ∧ succ[d, e] = d2 → reached(t, d2)
        for s, e, t in g.edges:
            self.clock.tick()
            for d in range(N):
                for d2 in range(N):
                    m.add_bool_or([~r[s, d], ~self.b[d, e, d2], r[t, d2]])
        if not exact:
            return r
        self.exact.append((tag, g))
        # foundedness: reached(t, d2) → some reached predecessor of smaller rank.
        # An acyclic g makes g ⊗ D acyclic: supports alone are founded then.
        ranked = not g.acyclic
        rank = {}
        if ranked:
            top = len(g.states) * N - 1
            for s in range(len(g.states)):
                for d in range(N):
                    rank[s, d] = m.new_int_var(0, top, f"{tag}rank{s},{d}")
            m.add(rank[g.initial, 0] == 0)
        for t in range(len(g.states)):
            for d2 in range(N):
                if t == g.initial and d2 == 0:
                    continue
                support = []
                for k in g.incoming[t]:
                    s, e, _ = g.edges[k]
                    for d in range(N):
                        self.clock.tick()
                        p = m.new_bool_var("")
                        m.add_bool_and([r[s, d], self.b[d, e, d2]]).only_enforce_if(p)
                        if ranked:
                            m.add(rank[s, d] < rank[t, d2]).only_enforce_if(p)
                        support.append(p)
                m.add_bool_or(support).only_enforce_if(r[t, d2])
        return r

    # -- solving ---------------------------------------------------------------
    def _fixed_size(self, n: int | None) -> cp_model.CpModel:
        """The stored model, with u[d] fixed to d < n in a copy (None: the model itself).

        The size is fixed in the domains rather than assumed, so that presolve
        removes the unused slots; it never appears in a core.
        """
        if n is None:
            return self.model
        if not 1 <= n <= self.N:
            raise ValueError(f"n must be in 1..{self.N}, not {n}")
        m = self.model.clone()
        for d, x in enumerate(self.u):
            v = int(d < n)
            dom = m.proto.variables[x.index].domain
            dom[0] = v
            dom[1] = v
        return m

    def _run(self, n: int | None, assumptions: list, deadline: Deadline | None) -> bool | None:
        if Deadline.of(deadline).expired():
            self._solver, self._status = None, None
            return None
        r, self._solver, self._status = solve_cp(self._fixed_size(n), assumptions, deadline)
        return r

    def solve(self, n: int | None = None, keys=None, deadline: Deadline = NO_DEADLINE,
              relax: bool = False) -> bool | None:
        """Is there a D with exactly n vertices (at most N if ``n`` is None)?

        ``keys``: the stipulation selectors switched on (None: all).  With
        knowledge slots, ``relax`` allows observer states without a slot.
        """
        sels = self.selectors.values() if keys is None else [self.selectors[k] for k in keys]
        extra = [] if self.overflow is None or relax else [self.overflow.Not()]
        return self._run(n, extra + list(sels), deadline)


class CpSatReachedSets(_CpSatModel, ReachedSets):
    """Existence at any size (explicit or ``world`` observer) as a CP-SAT model.

    r[m] for each state m = (w, B) of M = W ⊗ h⁻¹⟨SDE(I)⟩: m ∈ R.  R holds
    M's start and the states L(P) ∩ L(W) reaches; every other m ∈ R has a
    support edge (s → m) with s ∈ R and rank[s] < rank[m] (integer ranks
    under enforcement literals: R is exactly reachable through R, no cuts);
    R meets the escapes (strictness) unless ``allow_equal``, stays green if
    ``plausible``, and sel ∧ active_B → Φ(E_B) with E_B(w) = r[(w, B)] for
    every observer state B ≠ ∅ (only the checked ones, scope ``executed``).
    See ``encodings/cpsat.md``, *Existence at any size*.  Same interface as
    :class:`synth.encodings.sat.SatReachedSets`.
    """

    name = "cpsat"

    def __init__(self, inst: Instance, *, plausible: bool = False, allow_equal: bool = False,
                 deadline: Deadline = NO_DEADLINE):
        assert not inst.perfect
        self.inst = inst
        self.model = m = cp_model.CpModel()
        self.clock = Clock(deadline, "building the cpsat model")
        self.g = Lits(m, self.clock)
        self.selectors: dict = {}
        self._solver = None
        self._status = None
        self.R = None
        g = self.graph = inst.model
        size = len(g.states)
        r = self.r = [m.new_bool_var(f"r{s}") for s in range(size)]
        self.clock.check()
        m.add(r[g.initial] == 1)
        for s in inst.model_plan:
            m.add(r[s] == 1)
        # foundedness: r[t] → some support (s → t) with r[s] and rank[s] < rank[t].
        # An acyclic M needs no ranks: supports alone are founded.
        ranked = not g.acyclic
        if ranked:
            self.rank = [m.new_int_var(0, max(size - 1, 0), f"rank{s}") for s in range(size)]
            m.add(self.rank[g.initial] == 0)
        for t in range(size):
            if t == g.initial:
                continue
            support = []
            for k in g.incoming[t]:
                s = g.edges[k][0]
                if s == t:          # a self-loop never founds its own target
                    continue
                self.clock.tick()
                p = m.new_bool_var(f"par{k}")
                m.add_implication(p, r[s])
                if ranked:
                    m.add(self.rank[s] < self.rank[t]).only_enforce_if(p)
                support.append(p)
            m.add_bool_or(support).only_enforce_if(r[t])     # empty: r[t] false
        if not allow_equal:
            m.add_bool_or([r[s] for s in sorted(inst.model_escapes)])   # empty: infeasible
        if plausible:
            for s in inst.off_green(g):
                m.add(r[s] == 0)
        self.observer_stipulations()

    def member(self, m):
        return self.r[m]

    def solve(self, n=None, keys=None, deadline: Deadline = NO_DEADLINE) -> bool | None:
        """Is there such an R, with the selectors ``keys`` on (None: all)?  ``n`` is ignored."""
        sels = list(self.selectors.values()) if keys is None else \
            [self.selectors[k] for k in keys]
        self.R = None
        if Deadline.of(deadline).expired():
            self._solver, self._status = None, None
            return None
        r, solver, self._status = solve_cp(self.model, sels, deadline)
        self._solver = solver
        if r:
            self.R = {s for s, x in enumerate(self.r) if solver.boolean_value(x)}
            self._check_founded()
        return r
