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


from ortools.sat.python import cp_model

from synth.deadline import NO_DEADLINE, Deadline
from synth.encodings.bounded import BoundedEncoding, Model, ReachedSets
from synth.encodings.cyclic import rank_distance_to_terminal, rank_plan_support
from synth.encodings.gates import decided
from synth.model.problem import EXECUTED, STRONG_CYCLIC
from synth.encodings.instance import Clock, Instance, StateGraph

__all__ = ["CpSatEncoding", "CpSatReachedSets", "Lits", "solve_cp"]

#: A fixed seed: runs repeat exactly.
SEED = 0


class Lits:
    """Boolean gates over CP-SAT literals; Python ``True``/``False`` are constants."""

    def __init__(self, model: cp_model.CpModel, clock: Clock | None = None):
        self.m = model
        self.clock = clock or Clock(None, "")

    def new(self):
        self.clock.tick()
        return self.m.new_bool_var("")

    @staticmethod
    def neg(x):
        return (not x) if isinstance(x, bool) else ~x

    def or_(self, lits):
        lits, known = decided(lits, False)
        if known is not None:
            return known
        g = self.new()
        self.m.add_bool_or(lits).only_enforce_if(g)
        for x in lits:
            self.m.add_implication(x, g)
        return g

    def and_(self, lits):
        lits, known = decided(lits, True)
        if known is not None:
            return known
        g = self.new()
        self.m.add_bool_and(lits).only_enforce_if(g)
        self.m.add_bool_or([self.neg(x) for x in lits]).only_enforce_if(~g)
        return g

    def iff(self, a, b):
        if isinstance(a, bool):
            return b if a else self.neg(b)
        if isinstance(b, bool):
            return a if b else self.neg(a)
        g = self.new()
        self.m.add(a == b).only_enforce_if(g)
        self.m.add(a != b).only_enforce_if(~g)
        return g

    def or_of_ands(self, pairs):
        """A literal ⇔ ∨ (q ∧ b) over ``pairs`` (q a literal or True, b a literal): the
        clauses q ∧ b → g, and g → ∨ p with p → q ∧ b."""
        m = self.m
        if len(pairs) == 1 and pairs[0][0] is True:
            return pairs[0][1]
        g = m.new_bool_var("")
        support = []
        for q, b in pairs:
            if q is True:
                m.add_implication(b, g)
                support.append(b)
                continue
            m.add_bool_or([~q, ~b, g])
            p = m.new_bool_var("")
            m.add_bool_and([q, b]).only_enforce_if(p)
            support.append(p)
        m.add_bool_or(support).only_enforce_if(g)
        return g

    @staticmethod
    def const(value: bool):
        return bool(value)

    @staticmethod
    def value_of(x):
        return x if isinstance(x, bool) else None

    def clause(self, lits) -> None:
        lits = [x for x in lits if x is not False]
        if not any(x is True for x in lits):
            self.m.add_bool_or(lits)        # empty: infeasible

    def at_least(self, lits, k: int):
        return self.count(lits, k, "ge")

    def count(self, lits, k: int, kind: str):
        """A literal true iff |{true lits}| ≥ k (``ge``), ≤ k (``le``) or = k (``eq``)."""
        fixed = sum(1 for x in lits if x is True)
        var = [x for x in lits if not isinstance(x, bool)]
        k -= fixed
        lo, hi = 0, len(var)
        if kind == "ge":
            if k <= lo:
                return True
            if k > hi:
                return False
        elif kind == "le":
            if k >= hi:
                return True
            if k < lo:
                return False
        else:
            if k < lo or k > hi:
                return False
        g = self.new()
        s = sum(var)
        if kind == "ge":
            self.m.add(s >= k).only_enforce_if(g)
            self.m.add(s <= k - 1).only_enforce_if(~g)
        elif kind == "le":
            self.m.add(s <= k).only_enforce_if(g)
            self.m.add(s >= k + 1).only_enforce_if(~g)
        else:
            self.m.add(s == k).only_enforce_if(g)
            self.m.add(s != k).only_enforce_if(~g)
        return g



def solve_cp(model, assumptions: list, deadline: Deadline | None):
    """Solve ``model`` under ``assumptions`` with one worker and seed ``SEED``.

    Returns (True | False | None, the solver, its status); None: time limit.
    """
    solver = cp_model.CpSolver()
    solver.parameters.random_seed = SEED
    solver.parameters.num_workers = 1
    left = Deadline.of(deadline).remaining()
    if left is not None:
        solver.parameters.max_time_in_seconds = max(left, 0.001)
    model.clear_assumptions()
    model.add_assumptions(assumptions)
    status = solver.solve(model)
    model.clear_assumptions()
    if status in (cp_model.OPTIMAL, cp_model.FEASIBLE):
        return True, solver, status
    if status == cp_model.INFEASIBLE:
        return False, solver, status
    if status == cp_model.UNKNOWN:
        return None, solver, status
    raise RuntimeError(f"CP-SAT: {solver.status_name(status)}: {model.validate()}")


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


class CpSatEncoding(_CpSatModel, BoundedEncoding):
    """Bounded D with at most ``capacity`` vertices (see ``encodings/cpsat.md``).

    Parameters
    ----------
    inst : Instance
    capacity : int
        N, the number of vertex slots; ``solve(n)`` for n ≤ N.
    plausible, allow_equal : bool
        MODEL §4 conditions 4 and 2.
    """

    name = "cpsat"

    def __init__(self, inst: Instance, capacity: int, *, plausible: bool = False,
                 allow_equal: bool = False, slots=None, deadline: Deadline = NO_DEADLINE,
                 pair: str | None = None, strict_inside: bool = False, decoy: bool = False,
                 anchors=None):
        if capacity < 1:
            raise ValueError("capacity must be at least 1")
        self.pair, self.strict_inside, self.decoy = pair, strict_inside, decoy
        self.slots = None if slots is None or not inst.perfect else dict(slots)
        self.overflow = None
        self.inst = inst
        self.N = capacity
        self.E = len(inst.events)
        self.plausible = plausible
        self.allow_equal = allow_equal
        self.model = cp_model.CpModel()
        self.clock = Clock(deadline, "building the cpsat model")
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
        self.anchors = None if anchors is None else tuple(map(tuple, anchors))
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

    # -- find-pair and decoys: plans inside D, D a plan (sections 13, 14) ------
    def green_policy(self):
        """green[s, d] with an integer rank: the plan closure of W ⊗ D (section 13).

        A green non-goal act pair picks an action ``pol[s, d, e]`` that D has,
        whose successor is green with a smaller rank; a green non-goal obs pair
        needs every observation of W in D, each successor green with a smaller
        rank.  Ranks make it exact: no cycle of green pairs supports itself.
        For strong-cyclic plans (MODEL §2.1) the rank is a distance to the
        goal instead: every chosen successor is green, and one of them has a
        smaller rank (:meth:`_green_cyclic`).
        """
        if self.inst.problem.solution == STRONG_CYCLIC:
            return self._green_cyclic()
        m, N = self.model, self.N
        act = self._pair_graph()[2]
        for s, d, G, out in self._green_pairs():
            if act[s]:
                choices = []
                for _, e, t in out:
                    p = self.pol[s, d, e] = m.new_bool_var("")
                    choices.append(p)
                    m.add_implication(p, self.has(d, e))
                    for d2 in range(N):
                        both = [p, self.b[d, e, d2]]
                        m.add_implication(self.g.and_(both), self.green[t, d2])
                        m.add(self.grank[t, d2] < self.grank[s, d]).only_enforce_if(both)
                m.add_bool_or(choices).only_enforce_if(G)
            else:
                for _, e, t in out:
                    m.add_implication(G, self.has(d, e))
                    for d2 in range(N):
                        both = [G, self.b[d, e, d2]]
                        m.add_implication(self.g.and_(both), self.green[t, d2])
                        m.add(self.grank[t, d2] < self.grank[s, d]).only_enforce_if(both)

    def _green_vars(self):
        """green[s, d] (implying x[s, d]) and its rank, for every pair; the pair graph."""
        m, N = self.model, self.N
        g, goal, act = self._pair_graph()
        top = len(g.states) * N
        self.green, self.pol, self.grank = {}, {}, {}
        for s in range(len(g.states)):
            for d in range(N):
                self.green[s, d] = G = m.new_bool_var("")
                m.add_implication(G, self.x[s, d])
                self.grank[s, d] = m.new_int_var(0, top, "")
        return g, goal, act

    def _green_pairs(self):
        """The non-goal pairs to constrain, as (s, d, green[s, d], out-edges of s).

        Creates the green variables (:meth:`_green_vars`); a non-goal pair
        without out-edges is not green, and is not yielded.
        """
        m, N = self.model, self.N
        g, goal, _ = self._green_vars()
        for s in range(len(g.states)):
            out = [g.edges[k] for k in g.outgoing[s]]
            for d in range(N):
                self.clock.tick()
                G = self.green[s, d]
                if goal[s]:
                    continue
                if not out:
                    m.add(G == 0)
                    continue
                yield s, d, G, out

    def _green_cyclic(self):
        """green[s, d]: the strong-cyclic closure of W ⊗ D (MODEL §2.1), ranked by distance.

        As :meth:`green_policy`, but a chosen successor need not have a
        smaller rank: it is enough that one does (``near``), so a green pair
        reaches a goal pair along chosen edges, and cycles are allowed.
        """
        m, N = self.model, self.N
        act = self._pair_graph()[2]
        for s, d, G, out in self._green_pairs():
            near = []
            for _, e, t in out:
                if act[s]:
                    p = self.pol[s, d, e] = m.new_bool_var("")
                    m.add_implication(p, self.has(d, e))
                else:
                    p = G
                    m.add_implication(G, self.has(d, e))
                for d2 in range(N):
                    both = [p, self.b[d, e, d2]]
                    m.add_implication(self.g.and_(both), self.green[t, d2])
                    step = m.new_bool_var("")
                    m.add_implication(step, p)
                    m.add_implication(step, self.b[d, e, d2])
                    m.add_implication(step, self.green[t, d2])
                    m.add(self.grank[t, d2] < self.grank[s, d]).only_enforce_if(step)
                    near.append(step)
            m.add_bool_or(near).only_enforce_if(G)

    def plan_inside(self):
        """A solving plan inside D from the start (section 13): S, its reached pairs.

        S[root] and S closed under the policy (non-goal act pairs) and every
        observation (non-goal obs pairs), S → green; exact by supports from a
        pair of smaller rank (the green ranks decrease along the plan; for
        strong-cyclic problems, whose plans may cycle, a rank of S's own,
        :func:`synth.encodings.cyclic.rank_plan_support`).
        Strictness: at a pair S reaches, D has an event the plan does not
        take (an unchosen action, or any event after a goal).
        """
        m, N = self.model, self.N
        g, goal, act = self._pair_graph()
        self.green_policy()
        self.S = S = {(s, d): m.new_bool_var("") for s in range(len(g.states)) for d in range(N)}
        for key, v in S.items():
            m.add_implication(v, self.green[key])
        m.add(S[g.initial, 0] == 1)
        if self.pair == "decoy":
            self.decoy_cover()
        support: dict = {}
        cyclic = self.inst.problem.solution == STRONG_CYCLIC   # the plan may cycle
        srank = {key: m.new_int_var(0, len(S), "") for key in S} if cyclic else None
        for s, e, t in g.edges:
            if goal[s]:
                continue
            for d in range(N):
                for d2 in range(N):
                    via = [S[s, d], self.b[d, e, d2]] + ([self.pol[s, d, e]] if act[s] else [])
                    sup = self.g.and_(via)
                    m.add_implication(sup, S[t, d2])
                    if cyclic:
                        sup = rank_plan_support(m, srank, via, (s, d), (t, d2))
                    support.setdefault((t, d2), []).append(sup)
        for key, v in S.items():
            if key != (g.initial, 0):
                m.add_bool_or(support.get(key, [])).only_enforce_if(v)
        if not self.allow_equal:
            beyond = []
            for s in range(len(g.states)):
                for _, e, _t in (g.edges[k] for k in g.outgoing[s]):
                    for d in range(N):
                        if goal[s]:
                            beyond.append(self.g.and_([S[s, d], self.has(d, e)]))
                        elif act[s]:
                            beyond.append(self.g.and_([S[s, d], self.has(d, e),
                                                       ~self.pol[s, d, e]]))
            m.add_bool_or(beyond)

    def solves_itself(self):
        """D is itself a plan that solves the problem (section 14): at every reached pair,
        only actions W allows, every observation at a non-terminal obs pair, terminal only
        at the goal; the reached part is acyclic by integer ranks (strong-cyclic problems:
        the ranks are distances to a goal-terminal pair instead,
        :func:`synth.encodings.cyclic.rank_distance_to_terminal`).  ``strict_inside``: some
        reached pair leaves out an event that does not lead to ``⊥``."""
        from synth.inference.decoy import BOTTOM
        m, N, inst = self.model, self.N, self.inst
        g, goal, act = self._pair_graph()
        terminal = [self.g.and_([self.b[d, e, -1] for e in range(self.E)]) for d in range(N)]
        top = len(g.states) * N
        rank = {(s, d): m.new_int_var(0, top, "") for s in range(len(g.states)) for d in range(N)}
        cyclic = inst.problem.solution == STRONG_CYCLIC
        leave_out = []
        for s in range(len(g.states)):
            events = {e: t for _, e, t in (g.edges[k] for k in g.outgoing[s])}
            for d in range(N):
                self.clock.tick()
                x = self.x[s, d]
                if act[s]:
                    for e in range(self.E):
                        if inst.is_action[e] and e not in events:
                            m.add_implication(x, self.b[d, e, -1])
                else:
                    for e in events:
                        m.add_bool_or([terminal[d], self.has(d, e)]).only_enforce_if(x)
                    if not events:
                        m.add_implication(x, terminal[d])
                if not goal[s]:
                    m.add_implication(x, self.g.neg(terminal[d]))
                steps = [((t, d2), self.b[d, e, d2]) for e, t in events.items()
                         for d2 in range(N)]
                if cyclic:          # a distance to a goal-terminal pair, not acyclicity
                    rank_distance_to_terminal(m, self.g, rank, (s, d), x, steps,
                                              terminal[d] if goal[s] else False)
                else:
                    for (t, d2), b in steps:
                        m.add(rank[t, d2] < rank[s, d]).only_enforce_if([x, b])
                for e, t in events.items():
                    st = g.states[t]
                    bottom = isinstance(st, tuple) and len(st) == 2 and st[0] is BOTTOM
                    if self.strict_inside and not bottom:
                        leave_out.append(self.g.and_([x, self.b[d, e, -1]]))
        if self.strict_inside:
            m.add_bool_or(leave_out)

    # -- stipulations --------------------------------------------------------
    def knowledge_slots(self):
        """Symbolic observer states per stream class, with integer successors (section 11).

        Slot s = (c, i) (``slots[c]`` of them for class c) holds T[s, w, d]
        for w ∈ B_c: the pairs of W ⊗ D in its observer state; the root slot
        holds {(w0, 0)}.  For a used slot and each image x leading to class
        c', ``nxt[s, x]`` ∈ {-2, -1, 0, …} is the slot of the next observer
        state (-1: the stream stops, i.e. the post is empty; -2: overflow, no
        slot holds it); ``nxt[s, x] = j`` enforces T[(c', j), ·] = post(s, x)
        with post(w', d') = max over the steps w –e→ w', h(e) = x, of
        T[s, w, d] ∧ b[d, e, d'].  The stipulations hold on every used slot
        of a checked class.  ``overflow`` is true iff some ``nxt`` is -2: the
        exact model assumes it false, the relaxation does not.
        """
        m, N, inst, g = self.model, self.N, self.inst, self.g
        sc = inst.stream_classes
        checked_all = inst.problem.scope != EXECUTED
        self.overflow = m.new_bool_var("overflow")
        self._nxt = {}
        K = {c: self.slots.get(c, 1) for c in range(len(sc.states))}
        use, T = {}, {}
        for c, (B, _) in enumerate(sc.states):
            for i in range(K[c]):
                use[c, i] = u = m.new_bool_var(f"use{c},{i}")
                if i > 0:
                    m.add_implication(u, use[c, i - 1])
                for w in B:
                    for d in range(N):
                        T[c, i, w, d] = t = m.new_bool_var("")
                        m.add_implication(t, u)
                        m.add_implication(t, self.u[d])
        m.add(use[0, 0] == 1)
        for (c, i, w, d), t in T.items():
            if c == 0 and i == 0:
                m.add(t == int(w == inst.w0 and d == 0))
        overflows = []
        for c, (B, q) in enumerate(sc.states):
            succ = sorted((x, c2) for (c0, x), c2 in sc.delta.items() if c0 == c)
            for i in range(K[c]):
                for x, c2 in succ:
                    step = inst.stream_step([(w, d) for w in B for d in range(N)], x)
                    post = {}
                    for w2, srcs in step.items():
                        for d2 in range(N):
                            post[w2, d2] = g.or_([g.and_([T[c, i, w, d], self.b[d, e, d2]])
                                                  for w, d, e in srcs])
                    nonempty = g.or_(list(post.values()))
                    if nonempty is False:
                        continue
                    nxt = self._nxt[c, i, x] = m.new_int_var(-2, K[c2] - 1, f"nxt{c},{i},{x}")
                    m.add(nxt == -1).only_enforce_if(g.neg(nonempty))
                    if nonempty is not True:
                        m.add(nxt != -1).only_enforce_if(nonempty)
                    else:
                        m.add(nxt != -1)
                    over = m.new_bool_var("")
                    m.add(nxt == -2).only_enforce_if(over)
                    m.add(nxt != -2).only_enforce_if(~over)
                    overflows.append(over)
                    B2 = sc.states[c2][0]
                    for j in range(K[c2]):
                        eq = m.new_bool_var("")
                        m.add(nxt == j).only_enforce_if(eq)
                        m.add(nxt != j).only_enforce_if(~eq)
                        m.add_implication(eq, use[c2, j])
                        for w2 in B2:
                            for d2 in range(N):
                                p = post.get((w2, d2), False)
                                t = T[c2, j, w2, d2]
                                if isinstance(p, bool):
                                    m.add(t == int(p)).only_enforce_if(eq)
                                else:
                                    m.add(t == p).only_enforce_if(eq)
                if checked_all or q is not None:
                    est = {w: g.or_([T[c, i, w, d] for d in range(N)]) for w in B}
                    self.stipulation_constraints(est, use[c, i], ("slot", c, i))
        m.add_max_equality(self.overflow, overflows) if overflows else m.add(self.overflow == 0)
        self._T, self._use = T, use

    def overflow_in_core(self) -> bool:
        """Whether the last infeasible answer needed the assumption "no overflow"."""
        if self.overflow is None or self._solver is None or self._status != cp_model.INFEASIBLE:
            return False
        core = set(self._solver.sufficient_assumptions_for_infeasibility())
        return self.overflow.Not().index in core

    def overflowing(self) -> list:
        """The (class, slot, image, next class) whose post overflowed in the last solution."""
        sc, s = self.inst.stream_classes, self._solver
        return [(c, i, x, sc.delta[c, x]) for (c, i, x), v in self._nxt.items()
                if s.value(v) == -2]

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
