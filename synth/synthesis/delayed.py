"""The observer's delayed knowledge in the knowledge game: ``later(φ)`` and ``later(k, φ)``.

MODEL §3.1 and §4.1; the argument is ``encodings/knowledge.md``, *Stipulations
in hindsight*.  After a stream u the observer knows the node X(u) (pairs
(w, p) of world vertex and plan state or ⊥); what it will later conclude
about an earlier moment u' ≤ u depends, besides X(u), on the triples
T_{u'}(u) = {(w at u', w now, p now)} of the executions behind u.  A node of
the game in hindsight is (q, F, M): the plan and decoy parts of X, and its
*memory* M, a set of (G, age) where G maps each pair of X to the world
vertices it was at |u| − |u'| = age steps ago (the triple set T_{u'}(u),
grouped by its last two components); H(u', u) is the union of G's values.

Each ``later(k, φ)`` is split into the conjuncts of φ: a *decreasing* one
(true on E implies true on its subsets) needs no memory, since every
hindsight estimate is a subset of an estimate the present tense already
checks; an *increasing* one is tested as it is on the hindsight estimates
of age 1 … k; any other conjunct χ is tested as up(χ), "some non-empty
subset satisfies χ", which χ implies.  For convex χ (true on E₁ ⊆ E₃ implies
true on every E between them, :func:`is_convex`) that test is exact: with
χ true on the present estimate E ⊇ H, χ(H) ⇔ up(χ)(H).  Every test is then
increasing, which is what keeps the game's maximal candidates enough
(knowledge.md, facts H1–H3).

Functions
---------
is_convex (polarity and conjuncts are :mod:`synth.synthesis.monotone`'s)

Classes
-------
DelayedKnowledge, Upward
"""

from __future__ import annotations

from synth.encodings.cnf import CnfBuilder
from synth.encodings.gates import compile_formula
from synth.model.formula import Formula, Later, predicate
from synth.model.problem import Stipulation
from synth.synthesis.monotone import conjuncts, polarity
from synth.synthesis.safe_subsets import SafeSubsets

__all__ = ["DelayedKnowledge", "Upward", "is_convex", "NO_MEMORY"]

#: The memory of a node without stipulations in hindsight (and of the root).
NO_MEMORY: frozenset = frozenset()
_CONVEXITY_SOLVER = "minisat22"


def is_convex(formula: Formula, vertices, groups) -> bool:
    """Whether no E₁ ⊆ E₂ ⊆ E₃ ⊆ ``vertices`` with E₁ ≠ ∅ has φ true on E₁ and E₃, false on E₂.

    Decided by one SAT call over three copies of the vertices.

    >>> from synth.model.formula import parse
    >>> V = ["a", "b", "c"]
    >>> [is_convex(parse(t), V, {}) for t in ("not only(a)", "a -> b", "not exactly(2, {a, b, c})",
    ...                                       "(any({a,b}) -> only({a, b})) & not only(a)")]
    [True, False, False, True]
    """
    vertices = sorted(vertices, key=str)
    cnf = CnfBuilder(_CONVEXITY_SOLVER)
    try:
        copies = [{w: cnf.new() for w in vertices} for _ in range(3)]
        for w in vertices:
            cnf.clause([-copies[0][w], copies[1][w]])
            cnf.clause([-copies[1][w], copies[2][w]])
        cnf.clause([copies[0][w] for w in vertices])
        lits = [compile_formula(cnf, formula, E, groups) for E in copies]
        cnf.clause([lits[0]])
        cnf.clause([cnf.neg(lits[1])])
        cnf.clause([lits[2]])
        return not cnf.solver.solve()
    finally:
        cnf.close()


class Upward:
    """up(χ)(E): some non-empty C ⊆ E satisfies χ (the increasing test χ implies)."""

    def __init__(self, formula: Formula, groups):
        self.oracle = SafeSubsets([Stipulation("up", formula)], groups)

    def __call__(self, estimate: frozenset) -> bool:
        return any(self.oracle.maximal(frozenset(), estimate))


class DelayedKnowledge:
    """The memory part of the knowledge nodes, for the ``later`` stipulations of a problem.

    ``tests`` are the increasing tests (bound k or None, predicate) read on the
    hindsight estimates of age 1 … k (age 0 is the present tense, which the
    game's oracle checks); ``inexact`` the texts of the stipulations with a
    conjunct that is not convex, for which the test is only implied by the
    stipulation (the game is then a relaxation).  ``active``: some test.

    A memory is a frozenset of (G, age), G a frozenset of (pair, origins):
    pair ``(0, j)`` for a J state j of the plan part, ``(1, w)`` for a world
    vertex w of the decoy part, origins a frozenset of world vertices.
    Memories are kept small without losing anything: a group whose estimate
    is one vertex is dropped once tested (it can only stay that vertex), a
    group past every bound too, ages past the largest finite bound are one,
    the younger of two equal groups is kept, and so is the smaller of two
    groups one contains pair by pair at an age no greater (every test is
    increasing, so its constraints are implied).
    """

    def __init__(self, inst, stipulations, groups):
        self.inst = inst
        tests, inexact = [], []
        vertices = inst.world.vertices
        for stip in stipulations:
            if not isinstance(stip.formula, Later) or stip.formula.k == 0:
                continue            # later(0, φ) is φ: the present tense checks it
            for c in conjuncts(stip.formula.arg):
                inc, dec = polarity(c)
                if dec:
                    continue
                if inc:
                    tests.append((stip.formula.k, predicate(c, groups)))
                    continue
                tests.append((stip.formula.k, Upward(c, groups)))
                if not is_convex(c, vertices, groups) and stip.text not in inexact:
                    inexact.append(stip.text)
        self.tests = tuple(tests)
        self.inexact = tuple(inexact)
        self.active = bool(tests)
        self.unbounded = any(k is None for k, _ in tests)
        self.horizon = max((k for k, _ in tests if k is not None), default=0)
        self._moves: dict = {}
        self._memo: dict = {}
        self._escape = {}
        for j, e in inst.escapes:
            self._escape.setdefault(j, set()).add(e)

    @property
    def exact(self) -> bool:
        """Whether the tests are exactly the stipulations (every conjunct convex)."""
        return not self.inexact

    def _world(self, pair):
        kind, v = pair
        return self.inst.joint.states[v][1] if kind == 0 else v

    def moves(self, pair, x: int) -> tuple:
        """((pair', w' or None), ...): where one event with image x leads from ``pair``;
        w' is the decoy world vertex the move needs in the next decoy part (None: a
        step of P, always taken)."""
        key = (pair, x)
        got = self._moves.get(key)
        if got is None:
            inst = self.inst
            J, img = inst.joint, inst.image_of
            kind, v = pair
            out = []
            if kind == 0:
                out += [((0, j2), None) for k in J.outgoing[v] for _, e, j2 in (J.edges[k],)
                        if img[e] == x]
                escapes = self._escape.get(v, ())
                out += [((1, w2), w2) for e, xe, w2 in inst.world_steps[self._world(pair)]
                        if xe == x and e in escapes]
            else:
                out += [((1, w2), w2) for e, xe, w2 in inst.world_steps[v] if xe == x]
            got = self._moves[key] = tuple(out)
        return got

    def holds(self, age: int, estimate: frozenset) -> bool:
        """Every test whose bound reaches ``age`` holds on ``estimate``."""
        key = (min(age, self.horizon + 1), estimate)
        got = self._memo.get(key)
        if got is None:
            got = self._memo[key] = all(t(estimate) for k, t in self.tests
                                        if k is None or age <= k)
        return got

    def step(self, memory: frozenset, pairs, x: int, C: frozenset):
        """The memory after image x from a node with ``pairs`` and ``memory``, the next
        decoy part being C (every move into C taken: the maximal choice); ``None``
        when a hindsight estimate then fails a test."""
        present = frozenset((pair, frozenset((self._world(pair),))) for pair in pairs)
        kept: dict = {}
        for G, age in list(memory) + [(present, 0)]:
            nxt: dict = {}
            for pair, origins in G:
                for pair2, need in self.moves(pair, x):
                    if need is None or need in C:
                        acc = nxt.get(pair2)
                        nxt[pair2] = origins if acc is None else acc | origins
            age += 1
            estimate = frozenset().union(*nxt.values())
            if not self.holds(age, estimate):
                return None
            if len(estimate) <= 1 or not (self.unbounded or age < self.horizon):
                continue
            G2 = frozenset(nxt.items())
            age = min(age, self.horizon + 1)
            kept[G2] = min(age, kept.get(G2, age))
        return _antichain(kept)

    @staticmethod
    def covers(lost: frozenset, memory: frozenset) -> bool:
        """Whether every group of ``lost`` contains, pair by pair, some group of ``memory``
        of an age no greater: then a node with ``memory`` wins only if the lost one would
        (knowledge.md, fact H3), for decoy parts F ⊆ F_lost at one plan part."""
        if not lost:
            return True
        mine = [(dict(G), a) for G, a in memory]
        for G2, a2 in lost:
            d2 = dict(G2)
            if not any(a1 <= a2 and all(o <= d2.get(p, frozenset()) for p, o in d1.items())
                       for d1, a1 in mine):
                return False
        return True


def _antichain(kept: dict) -> frozenset:
    """(G, age) of ``kept`` without those another one implies (smaller pair by pair, age no
    greater)."""
    items = sorted(kept.items(), key=lambda it: (it[1], sum(len(o) for _, o in it[0])))
    out: list = []
    for G, a in items:
        d = dict(G)
        if not any(a1 <= a and all(o <= d.get(p, frozenset()) for p, o in d1.items())
                   for d1, a1, _ in out):
            out.append((d, a, G))
    return frozenset((G, a) for _, a, G in out)
