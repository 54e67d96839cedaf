"""The ``ilp`` encoding: bounded divulged plans as a mixed-integer program.

The write-up is ``encodings/ilp.md``; the methods of :class:`IlpEncoding`
follow its sections in order and carry their names.

The same model as the ``sat`` and ``cpsat`` encodings, written as a
feasibility MIP over binaries with linear constraints and solved by SCIP
through OR-Tools' ``pywraplp`` (HiGHS or CBC when the wheel lacks SCIP):

- D's transitions are binaries ``delta[d, e, d2]`` with at most one target
  per (d, e); typing and slot use are linear implications;
- BFS symmetry breaking: parent binaries ``p[j, i]`` (the smallest vertex
  with an edge into j), non-decreasing in j, siblings ordered by their
  smallest label (a big-M comparison of the label sums);
- reachability in (graph ⊗ D) is exact by construction: closure rows, a
  support binary per (graph edge, d, d2), and continuous Miller–Tucker–Zemlin
  ranks that increase along every support, so no loop cuts are needed
  (:meth:`IlpEncoding.cut_unfounded` returns 0);
- formulas are linearised gate by gate (a binary per compound sub-formula),
  cardinalities with the indicator big-M rows.

:class:`IlpReachedSets` is the any-size step (MODEL §4's facts) as a MIP: a
reached set R of M = W ⊗ h⁻¹⟨SDE(I)⟩ with MTZ ranks, independent of
``sat.SatReachedSets`` (lazy loop formulas) and ``cpsat.CpSatReachedSets``.

The model is built once per capacity; each ``solve`` only changes bounds
(the vertex slots for the size n, the selector binaries) and re-runs the
solver, which restarts from scratch (MIP solvers keep no learnt state
across bound changes here).

References
----------
[1] V. Ulyantsev, I. Zakirzyanov, A. Shalyto, "BFS-based symmetry breaking
    predicates for DFA identification", LATA 2015.
[2] C. E. Miller, A. W. Tucker, R. A. Zemlin, "Integer programming
    formulation of traveling salesman problems", J. ACM 7, 1960.
"""

from __future__ import annotations

from dataclasses import dataclass

from ortools.linear_solver import pywraplp

from synth.deadline import NO_DEADLINE, Deadline
from synth.encodings.bounded import (BoundedConfig, BoundedEncoding, Model, ReachedSets,
                                     configured)
from synth.encodings.gates import PythonConstants, decided
from synth.encodings.instance import Clock, Instance, StateGraph

__all__ = ["IlpEncoding", "IlpConfig", "IlpReachedSets", "BACKENDS", "backend"]

#: MIP backends of pywraplp, in order of preference.
BACKENDS = ("SCIP", "HIGHS", "CBC")

_BACKEND: list = []


def backend() -> str:
    """The first backend of :data:`BACKENDS` that this OR-Tools wheel provides."""
    if not _BACKEND:
        for name in BACKENDS:
            if pywraplp.Solver.CreateSolver(name) is not None:
                _BACKEND.append(name)
                break
        else:   # pragma: no cover - every ortools wheel has one of them
            raise RuntimeError(f"OR-Tools provides none of the MIP backends {BACKENDS}")
    return _BACKEND[0]


class _Neg:
    """The negation 1 − v of a binary variable v."""

    __slots__ = ("v",)

    def __init__(self, v):
        self.v = v


def neg(x):
    """¬x for a literal: a Python bool, a binary variable or a :class:`_Neg`."""
    if isinstance(x, bool):
        return not x
    if isinstance(x, _Neg):
        return x.v
    return _Neg(x)


class _Mip(PythonConstants):
    """Binaries, linear rows and the gates of the formula linearisation.

    A *literal* is ``True``/``False``, a binary variable, or ``_Neg(v)``.  A
    row is a list of (coefficient, literal-or-variable) terms with bounds.
    """

    def __init__(self, solver: pywraplp.Solver, clock: Clock | None = None):
        self.s = solver
        self.inf = solver.infinity()
        self.clock = clock or Clock(None, "")

    def bool(self, name: str = ""):
        self.clock.tick()
        return self.s.BoolVar(name)

    def num(self, lo: float, hi: float, name: str = ""):
        return self.s.NumVar(lo, hi, name)

    def row(self, terms, lo=None, hi=None) -> None:
        """lo ≤ Σ coef·term ≤ hi (None: unbounded on that side)."""
        const = 0.0
        coefs: dict = {}
        for c, x in terms:
            if x.__class__ is _Neg:
                const += c
                c, x = -c, x.v
            elif x is True or x is False:
                const += c * x
                continue
            k = id(x)
            if k in coefs:
                coefs[k][1] += c
            else:
                coefs[k] = [x, c]
        self.clock.tick()
        lo = -self.inf if lo is None else lo - const
        hi = self.inf if hi is None else hi - const
        ct = self.s.Constraint(lo, hi)
        set_coef = ct.SetCoefficient
        for x, c in coefs.values():
            if c:
                set_coef(x, c)

    def le(self, terms, hi) -> None:
        self.row(terms, hi=hi)

    def ge(self, terms, lo) -> None:
        self.row(terms, lo=lo)

    def implies(self, a, b) -> None:
        """a → b, i.e. a ≤ b."""
        if a is False or b is True:
            return
        self.le([(1, a), (-1, b)], 0)

    # -- gates (the Gates interface of synth.encodings.gates) ----------------
    @staticmethod
    def neg(x):
        return neg(x)

    def clause(self, lits) -> None:
        """Σ lits ≥ 1 (empty: an infeasible row)."""
        lits = [x for x in lits if x is not False]
        if not any(x is True for x in lits):
            self.ge([(1, x) for x in lits], 1)

    def or_(self, lits):
        lits, known = decided(lits, False)
        if known is not None:
            return known
        g = self.bool()
        for x in lits:                                   # x → g
            self.le([(1, x), (-1, g)], 0)
        self.le([(1, g)] + [(-1, x) for x in lits], 0)   # g → ∨ x
        return g

    def and_(self, lits):
        return neg(self.or_([neg(x) for x in lits]))

    def or_of_ands(self, pairs):
        """A binary ⇔ ∨ (q ∧ x) over ``pairs`` (q a literal or True, x a binary).

        Per pair: q + x − 1 ≤ g (one row), and g ≤ Σ over pairs of
        (q ∧ x) with an AND binary bounded above by q and x (two rows) —
        one row per pair fewer than AND gates fed into an OR gate.
        """
        if len(pairs) == 1 and pairs[0][0] is True:
            return pairs[0][1]
        g = self.bool()
        support = []
        for q, x in pairs:
            if q is True:
                self.le([(1, x), (-1, g)], 0)
                support.append((-1, x))
                continue
            z = self.bool()
            self.le([(1, z), (-1, q)], 0)
            self.le([(1, z), (-1, x)], 0)
            self.le([(1, q), (1, x), (-1, g)], 1)
            support.append((-1, z))
        self.le([(1, g)] + support, 0)
        return g

    def iff(self, a, b):
        if isinstance(a, bool):
            return b if a else neg(b)
        if isinstance(b, bool):
            return a if b else neg(a)
        g = self.bool()
        # g ↔ (a ↔ b): g ≥ 1 − a − b, g ≥ a + b − 1, g ≤ 1 − a + b, g ≤ 1 + a − b
        self.ge([(1, g), (1, a), (1, b)], 1)
        self.ge([(1, g), (-1, a), (-1, b)], -1)
        self.le([(1, g), (1, a), (-1, b)], 1)
        self.le([(1, g), (-1, a), (1, b)], 1)
        return g

    def at_least(self, lits, k: int):
        """A literal true iff at least ``k`` of ``lits`` are true (indicator big-M)."""
        k -= sum(1 for x in lits if x is True)
        var = [x for x in lits if not isinstance(x, bool)]
        if k <= 0:
            return True
        if k > len(var):
            return False
        if k == 1:
            return self.or_(var)
        if k == len(var):
            return self.and_(var)
        g = self.bool()
        n = len(var)
        # g → Σ ≥ k:    Σ − k·g ≥ 0
        self.ge([(1, x) for x in var] + [(-k, g)], 0)
        # ¬g → Σ ≤ k−1: Σ − (n − k + 1)·g ≤ k − 1
        self.le([(1, x) for x in var] + [(-(n - k + 1), g)], k - 1)
        return g



def _solve_mip(solver, selectors: dict, on: set, deadline: Deadline | None):
    """Fix the selectors (``on`` to 1, the rest to 0), solve within the deadline.

    Returns (True | False | None, the solver's status); None: time limit.
    """
    for key, sel in selectors.items():
        sel.SetBounds(*((1, 1) if key in on else (0, 0)))
    left = Deadline.of(deadline).remaining()
    if left is not None:
        if left <= 0:
            return None, None
        solver.SetTimeLimit(max(1, int(left * 1000)))
    else:
        solver.SetTimeLimit(0)   # no limit
    status = solver.Solve()
    if status in (pywraplp.Solver.OPTIMAL, pywraplp.Solver.FEASIBLE):
        return True, status
    if status == pywraplp.Solver.INFEASIBLE:
        return False, status
    if status == pywraplp.Solver.MODEL_INVALID:   # pragma: no cover - a bug
        raise RuntimeError("ilp: the MIP model is invalid")
    return None, status


class _IlpModel(Model):
    """What both ilp models share: the gates, selectors, cores, size."""

    gates = property(lambda self: self.m, doc="The _Mip of this model.")

    def new_selector(self, key: tuple):
        return self.m.bool(f"sel{key[0]}")

    def core_selectors(self) -> list:
        """A MIP solver gives no core: every selector key (the driver minimises by deletion)."""
        return list(self.selectors)

    @property
    def size(self) -> tuple[int, int]:
        return self.solver.NumVariables(), self.solver.NumConstraints()

    def close(self) -> None:
        self.solver = None
        self.m = None


@dataclass(frozen=True)
class IlpConfig(BoundedConfig):
    """What an :class:`IlpEncoding` is built with besides its instance and capacity
    (see its docstring for each; nothing beyond :class:`BoundedConfig`);
    ``IlpEncoding(inst, N, plausible=..., ...)`` builds one, and so does
    ``backend("ilp").configure(...)``."""


class IlpEncoding(_IlpModel, BoundedEncoding):
    """Bounded D with at most ``capacity`` vertices (see ``encodings/ilp.md``).

    Parameters
    ----------
    inst : Instance
    capacity : int
        N, the number of vertex slots; ``solve(n)`` for n ≤ N.
    config : IlpConfig, optional
        The options below as one value; or give them as keywords.
    plausible, allow_equal : bool
        MODEL §4 conditions 4 and 2.
    """

    name = "ilp"

    def __init__(self, inst: Instance, capacity: int, config: IlpConfig | None = None,
                 **options):
        c = configured(IlpConfig, config, options)
        if capacity < 1:
            raise ValueError("capacity must be at least 1")
        self.config = c
        self.inst = inst
        self.N = capacity
        self.E = len(inst.events)
        self.plausible = c.plausible
        self.allow_equal = c.allow_equal
        self.backend = backend()
        self.solver = pywraplp.Solver.CreateSolver(self.backend)
        self.m = _Mip(self.solver, Clock(c.deadline, "building the ilp model"))
        self.selectors: dict = {}       # (stipulation index, where) -> binary
        self.streams: list = []
        self.hindsight_cuts: list = []  # (stipulation index, u, u·v) of add_hindsight
        self._layers: dict = {(): {(inst.w0, 0): True}}   # stream prefix -> {(w, d): q}
        self.exact: list = []           # (tag, StateGraph) with exact reachability
        self._reach: dict = {}          # tag -> {(s, d): binary}
        self._infeasible = False        # strictness with no escape at all
        self._status = None
        self._world = None
        self.anchors = None if c.anchors is None else tuple(map(tuple, c.anchors))
        self.build()

    # -- D: vertex slots, transitions ------------------------------------------
    def vertex_slots(self):
        """u[d] (slot used), a[d] (act vertex): u[0] = 1, u[d+1] ≤ u[d], a[d] ≤ u[d]."""
        m, N = self.m, self.N
        self.u = [m.bool(f"u{d}") for d in range(N)]
        self.a = [m.bool(f"a{d}") for d in range(N)]
        self.u[0].SetBounds(1, 1)
        v = int(self.inst.initial_act)
        self.a[0].SetBounds(v, v)
        for d in range(N - 1):
            m.implies(self.u[d + 1], self.u[d])
        for d in range(1, N):
            m.implies(self.a[d], self.u[d])

    def transitions(self):
        """delta[d, e, d2]; Σ_d2 delta ≤ [d used and of e's source type]; target typed.

        Action e: Σ_d2 delta[d,e,d2] ≤ a[d] and delta[d,e,d2] ≤ u[d2] − a[d2];
        observation e: Σ_d2 delta[d,e,d2] ≤ u[d] − a[d] and delta[d,e,d2] ≤ a[d2].
        """
        m, N = self.m, self.N
        self.delta = {}
        for e, is_act in enumerate(self.inst.is_action):
            for d in range(N):
                row = []
                for d2 in range(N):
                    x = self.delta[d, e, d2] = m.bool(f"delta{d},{e},{d2}")
                    row.append((1, x))
                    if is_act:
                        m.le([(1, x), (-1, self.u[d2]), (1, self.a[d2])], 0)
                    else:
                        m.le([(1, x), (-1, self.a[d2])], 0)
                if is_act:
                    m.le(row + [(-1, self.a[d])], 0)
                else:
                    m.le(row + [(-1, self.u[d]), (1, self.a[d])], 0)

    def has(self, d, e):
        """The linear terms of "d has an e-edge" (Σ_d2 delta[d, e, d2] ∈ {0, 1})."""
        return [(1, self.delta[d, e, d2]) for d2 in range(self.N)]

    # -- the literal operations of synth.encodings.bounded ---------------------
    def slot(self, d):
        return self.u[d]

    def act_lit(self, d):
        return self.a[d]

    def step(self, d, e, d2):
        return self.delta[d, e, d2]

    def edge(self, d, e):
        """No literal: "d has an e-edge" is the sum :meth:`has`; the families that read
        it (:meth:`implies_edge`, :meth:`escape`, :meth:`block`) are rows here."""
        raise NotImplementedError("ilp: d has an e-edge is a sum, not a literal")  # pragma: no mutate

    def reached(self, tag, s, d):
        return self._reach[tag][s, d]

    def implies(self, a, b) -> None:
        self.m.implies(a, b)

    def forbid(self, a) -> None:
        # a row, not a bound: a bound would override the start's bound 1
        # (an empty closure makes the problem infeasible, as it must)
        self.m.le([(1, a)], 0)

    def value(self, lit) -> bool:
        return lit.solution_value() > 0.5

    def implies_edge(self, a, d, e) -> None:
        """a ≤ Σ_d2 delta[d, e, d2]."""
        self.m.le([(1, a)] + [(-c, x) for c, x in self.has(d, e)], 0)

    def escape(self, s, e, d):
        """w[s, e, d] ≤ y[s, d] and w ≤ Σ_d2 delta[d, e, d2] (strictness: Σ w ≥ 1)."""
        m = self.m
        w = m.bool(f"w{s},{e},{d}")
        m.implies(w, self.y[s, d])
        m.le([(1, w)] + [(-c, x) for c, x in self.has(d, e)], 0)
        return w

    def some(self, lits) -> None:
        """Σ lits ≥ 1; none at all: infeasible without a solve."""
        if not lits:
            self._infeasible = True
            return
        self.m.ge([(1, w) for w in lits], 1)

    def bfs_symmetry_breaking(self):
        """Vertices numbered in BFS order from 0, events in index order [1].

        eps[i, j] (i < j) ⇔ some edge i → j; p[j, i]: i is the smallest vertex
        with an edge into j, Σ_i p[j, i] = u[j]; parents non-decreasing in j;
        min[i, e, j]: e is the smallest label from i to j, and two consecutive
        siblings j, j+1 of i have increasing smallest labels.
        """
        m, N, E = self.m, self.N, self.E
        if N <= 1 or E == 0:
            return
        eps, p, mins = {}, {}, {}
        for j in range(1, N):
            for i in range(j):
                x = eps[i, j] = m.bool(f"eps{i},{j}")
                ds = [self.delta[i, e, j] for e in range(E)]
                for y in ds:
                    m.implies(y, x)
                m.le([(1, x)] + [(-1, y) for y in ds], 0)
                # smallest label from i to j
                for e in range(E):
                    z = mins[i, e, j] = m.bool(f"min{i},{e},{j}")
                    m.implies(z, ds[e])
                    if e:
                        m.le([(1, y) for y in ds[:e]] + [(e, z)], e)
                m.row([(1, mins[i, e, j]) for e in range(E)] + [(-1, x)], 0, 0)
        for j in range(1, N):
            for i in range(j):
                q = p[j, i] = m.bool(f"par{j},{i}")
                m.implies(q, eps[i, j])
                for k in range(i):
                    m.le([(1, q), (1, eps[k, j])], 1)
            m.row([(1, p[j, i]) for i in range(j)] + [(-1, self.u[j])], 0, 0)
        for j in range(1, N - 1):
            for i in range(1, j):
                # p[j, i] → p[j+1, k] = 0 for k < i
                m.le([(1, p[j, i])] + [(1, p[j + 1, k]) for k in range(i)], 1)
            for i in range(j):
                # p[j,i] ∧ p[j+1,i] → label(i, j) < label(i, j+1), labels Σ e·min
                terms = [(e, mins[i, e, j + 1]) for e in range(E)] + \
                        [(-e, mins[i, e, j]) for e in range(E)] + \
                        [(-E, p[j, i]), (-E, p[j + 1, i])]
                m.ge(terms, 1 - 2 * E)
        self.eps, self.par, self.mins = eps, p, mins

    def anchored_executions(self):
        """Anchor i of ``anchors`` ends at its own vertex, instead of the BFS numbering.

        As family 3 of ``encodings/sat.md`` (*anchored numbering*), in rows:
        ``run[i, t, d]`` is D's run on anchor i after t events, exactly one d
        per t (D is state-determined and covers P, so the run exists and is
        unique), ``run[i, 0, d] = [d = 0]`` and the closure ``run[i, t, d] +
        delta[d, e, d2] − 1 ≤ run[i, t+1, d2]``; ``z[i]``: anchor i is at
        vertex 0, Σ_i z[i] ≤ 1 (z[i] = 1 for the empty word), and with
        g[i] = Σ_{j<i} z[j] the end is at 0 with weight z[i], at i with
        weight g[i] and at i + 1 with weight 1 − z[i] − g[i], nowhere else.
        With one end per run, each of these rows (and Σ z ≤ 1) follows from
        the others; all are kept for the relaxation.
        """
        m, N = self.m, self.N
        z = [m.bool(f"anchor0,{i}") for i in range(len(self.anchors))]
        m.le([(1, x) for x in z], 1)
        for i, word in enumerate(self.anchors):
            run = [[m.bool(f"run{i},{t},{d}") for d in range(N)] for t in range(len(word) + 1)]
            for d, x in enumerate(run[0]):
                x.SetBounds(int(d == 0), int(d == 0))
            for t, e in enumerate(word):
                m.row([(1, x) for x in run[t + 1]], 1, 1)
                for d in range(N):
                    for d2 in range(N):
                        m.le([(1, run[t][d]), (1, self.delta[d, e, d2]),
                              (-1, run[t + 1][d2])], 1)
            if not word:
                z[i].SetBounds(1, 1)
            end, before = run[-1], [(1, x) for x in z[:i]]
            m.row([(1, end[0]), (-1, z[i])], 0, 0)
            if i:           # g[i], or no anchor before i at 0 when slot i does not exist
                m.row(([(1, end[i])] if i < N else []) + [(-c, x) for c, x in before], 0, 0)
            # the rest, 1 − z[i] − g[i], at i + 1 (none left when slot i + 1 does not exist)
            m.row(([(1, end[i + 1])] if i + 1 < N else []) + [(1, z[i])] + before, 1, 1)
            for d in range(N):
                if d not in (0, i, i + 1):
                    end[d].SetBounds(0, 0)

    # -- reachability in (graph ⊗ D) -----------------------------------------
    def reachability(self, tag: str, g: StateGraph, state_act, exact: bool) -> dict:
        """r[s, d]: (s, d) is reached in g ⊗ D.  Closure always; support + ranks if ``exact``."""
        m, N = self.m, self.N
        r = {}
        for s, st in enumerate(g.states):
            act = state_act(st)
            for d in range(N):
                x = r[s, d] = m.bool(f"{tag}{s},{d}")
                if act:
                    m.implies(x, self.a[d])
                else:
                    m.le([(1, x), (-1, self.u[d]), (1, self.a[d])], 0)
        r[g.initial, 0].SetBounds(1, 1)
        self._reach[tag] = r
        # closure: r[s,d] + delta[d,e,d2] − 1 ≤ r[t,d2]
        for s, e, t in g.edges:
            for d in range(N):
                for d2 in range(N):
                    m.le([(1, r[s, d]), (1, self.delta[d, e, d2]), (-1, r[t, d2])], 1)
        if not exact:
            return r
        self.exact.append((tag, g))
        ranked = not g.acyclic
        rank = {}
        big = len(g.states) * N
        if ranked:
            for s in range(len(g.states)):
                for d in range(N):
                    rank[s, d] = m.num(0, big - 1, f"{tag}rank{s},{d}")
            rank[g.initial, 0].SetBounds(0, 0)
        for t in range(len(g.states)):
            for d2 in range(N):
                if t == g.initial and d2 == 0:
                    continue
                support = []
                for k in g.incoming[t]:
                    s, e, _ = g.edges[k]
                    for d in range(N):
                        z = m.bool()
                        m.implies(z, r[s, d])
                        m.implies(z, self.delta[d, e, d2])
                        if ranked:
                            # z → rank[t,d2] ≥ rank[s,d] + 1
                            m.ge([(1, rank[t, d2]), (-1, rank[s, d]), (-big, z)], 1 - big)
                        support.append((1, z))
                m.le([(1, r[t, d2])] + [(-c, z) for c, z in support], 0)
        return r

    # -- stipulations ----------------------------------------------------------
    # -- solving ---------------------------------------------------------------
    def _run(self, n: int | None, on: set, deadline: Deadline) -> bool | None:
        if n is not None and not 1 <= n <= self.N:
            raise ValueError(f"n must be in 1..{self.N}, not {n}")
        self._status = None
        if self._infeasible:
            return False
        for d in range(1, self.N):
            if n is None:
                self.u[d].SetBounds(0, 1)
            else:
                v = int(d < n)
                self.u[d].SetBounds(v, v)
        r, self._status = _solve_mip(self.solver, self.selectors, on, deadline)
        return r

    def solve(self, n: int | None = None, keys=None,
              deadline: Deadline = NO_DEADLINE) -> bool | None:
        """Is there a D with exactly n vertices (at most N if ``n`` is None)?

        ``keys``: the stipulation selectors switched on, the others off (None: all).
        """
        return self._run(n, set(self.selectors if keys is None else keys), deadline)

    def block(self, D: dict, used) -> None:
        """Exclude the decoded D: some transition among ``used`` (d, e) must differ."""
        terms = []
        for d, e in used:
            d2 = D["delta"].get((d, e))
            terms += self.has(d, e) if d2 is None else [(1, neg(self.delta[d, e, d2]))]
        self.m.ge(terms, 1)


class IlpReachedSets(_IlpModel, ReachedSets):
    """Existence at any size (explicit or ``world`` observer) as a feasibility MIP.

    Binaries r[m] for each state m = (w, B) of M = W ⊗ h⁻¹⟨SDE(I)⟩: m ∈ R.
    R holds M's start and the states L(P) ∩ L(W) reaches; every other m ∈ R
    has a support z_k for an edge k = (s → m) with z_k ≤ r[s] and, on a
    cyclic M, the MTZ row rank[m] ≥ rank[s] + 1 − |M|·(1 − z_k) over
    continuous ranks in [0, |M| − 1] (exact, no cuts); strictness
    Σ r[escape] ≥ 1 unless ``allow_equal``; r[m] = 0 off green if
    ``plausible``; sel + active_B − 1 ≤ Φ(E_B) with E_B(w) = r[(w, B)] for
    every observer state B ≠ ∅ (only the checked ones, scope ``executed``).
    See ``encodings/ilp.md``, *Existence at any size*.  Same interface as
    :class:`synth.encodings.sat.SatReachedSets`.
    """

    name = "ilp"

    def __init__(self, inst: Instance, *, plausible: bool = False, allow_equal: bool = False,
                 deadline: Deadline = NO_DEADLINE):
        assert not inst.perfect
        self.inst = inst
        self.backend = backend()
        self.solver = pywraplp.Solver.CreateSolver(self.backend)
        self.m = m = _Mip(self.solver, Clock(deadline, "building the ilp model"))
        self.selectors: dict = {}
        self._infeasible = False
        self._status = None
        self.R = None
        g = self.graph = inst.model
        size = len(g.states)
        r = self.r = [m.bool(f"r{s}") for s in range(size)]
        r[g.initial].SetBounds(1, 1)
        for s in inst.model_plan:
            r[s].SetBounds(1, 1)
        ranked = not g.acyclic
        big = size
        if ranked:
            self.rank = [m.num(0, big - 1, f"rank{s}") for s in range(size)]
            self.rank[g.initial].SetBounds(0, 0)
        for t in range(size):
            if t == g.initial:
                continue
            support = []
            for k in g.incoming[t]:
                s = g.edges[k][0]
                if s == t:          # a self-loop never founds its own target
                    continue
                z = m.bool(f"par{k}")
                m.implies(z, r[s])
                if ranked:
                    # z → rank[t] ≥ rank[s] + 1
                    m.ge([(1, self.rank[t]), (-1, self.rank[s]), (-big, z)], 1 - big)
                support.append((-1, z))
            m.le([(1, r[t])] + support, 0)                    # r[t] ≤ Σ z
        if not allow_equal:
            if inst.model_escapes:
                m.ge([(1, r[s]) for s in sorted(inst.model_escapes)], 1)
            else:
                self._infeasible = True
        if plausible:
            for s in inst.off_green(g):
                if s == g.initial or s in inst.model_plan:
                    self._infeasible = True
                else:
                    r[s].SetBounds(0, 0)
        self.observer_stipulations()

    def member(self, m):
        return self.r[m]

    def solve(self, n=None, keys=None, deadline: Deadline = NO_DEADLINE) -> bool | None:
        """Is there such an R, with the selectors ``keys`` fixed to 1 (the others 0; None: all)?

        ``n`` is ignored (any size).
        """
        on = set(self.selectors) if keys is None else set(keys)
        self.R = None
        self._status = None
        if self._infeasible:
            return False
        r, self._status = _solve_mip(self.solver, self.selectors, on, deadline)
        if r:
            self.R = {s for s, x in enumerate(self.r) if x.solution_value() > 0.5}
            self._check_founded()
        return r
