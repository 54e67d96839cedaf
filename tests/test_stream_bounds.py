"""Stream cuts compiled by polarity (``encodings/sat.md``, family 10).

A stream cut (sel ∧ active) → Φ(E_x) reads each vertex's membership of E_x
from an upper bound where Φ needs it out of E_x, and from a lower bound (a
witness run, or the exact layers) where Φ needs it in.  Checked here:

1. the law of :func:`compile_formula` with bounds: for every L ⊆ E ⊆ U the
   literal implies Φ(E), and with L = E = U it is Φ(E) (random formulas of the
   whole grammar);
2. on enumerated D of random small problems, with D fixed by assumptions:
   a witness literal can be true iff W ⊗ D has a run of the stream ending in
   the targets, and each stream cut is satisfiable iff the stream is no stream
   of W ⊗ D or the stipulation holds on the estimate computed here by brute
   force (the layered pairs (w, d), no code of the encoding).
"""

from __future__ import annotations

import itertools
import random

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from synth.bench.families import corridor_problem, grid_problem, home_problem
from synth.bench.generators import _formula_text, random_problem
from synth.encodings.gates import BOOLEANS, compile_formula
from synth.encodings.instance import build_instance
from synth.encodings.sat import SatEncoding
from synth.model.formula import parse
from synth.model.problem import Stipulation

VERTICES = ["v0", "v1", "v2", "v3", "v4"]
GROUPS = {"g1": frozenset({"v0", "v1"}), "g2": frozenset({"v1", "v2", "v3"})}


class Below:
    """Lower bounds of an estimate, from the set ``L``."""

    def __init__(self, L):
        self.L, self.calls = L, []

    def any(self, ws):
        self.calls.append(("any", tuple(ws)))
        return any(w in self.L for w in ws)

    def each(self, ws):
        self.calls.append(("each", tuple(ws)))
        return [w in self.L for w in ws]


subsets = st.sets(st.sampled_from(VERTICES))


@settings(max_examples=400, deadline=None)
@given(seed=st.integers(0, 10**6), depth=st.integers(0, 3), domain=subsets, E=subsets,
       up=subsets, down=subsets)
def test_bounds_imply_the_formula_and_are_exact_when_tight(seed, depth, domain, E, up, down):
    f = parse(_formula_text(random.Random(seed), VERTICES + sorted(GROUPS), depth))
    E = E & domain
    U = (E | up) & domain                  # E ⊆ U
    L = E - down                           # L ⊆ E
    truth = f.evaluate(frozenset(E), GROUPS)
    exact = compile_formula(BOOLEANS, f, {w: w in E for w in domain}, GROUPS)
    assert exact == truth
    tight = compile_formula(BOOLEANS, f, {w: w in E for w in domain}, GROUPS, Below(E))
    assert tight == truth
    loose = compile_formula(BOOLEANS, f, {w: w in U for w in domain}, GROUPS, Below(L))
    assert not loose or truth, (str(f), E, U, L)


def test_polarity_reads_each_bound_where_it_belongs():
    domain = {w: True for w in VERTICES}      # every upper literal true
    below = Below(set())                      # every lower literal false
    # needs v0 in E: read from below, false
    assert compile_formula(BOOLEANS, parse("any(g1)"), domain, GROUPS, below) is False
    assert below.calls == [("any", ("v0", "v1"))]
    # needs vertices out of E: read from above, false; "not only" needs some in: below
    assert compile_formula(BOOLEANS, parse("only(g1)"), domain, GROUPS, Below(VERTICES)) is False
    assert compile_formula(BOOLEANS, parse("not only(g1)"), domain, GROUPS, Below(set())) is False
    assert compile_formula(BOOLEANS, parse("not only(g1)"), domain, GROUPS, Below({"v4"})) is True
    # a vertex needed in, one at a time (all, at least 2): "each"
    below = Below({"v0", "v1"})
    assert compile_formula(BOOLEANS, parse("all(g1)"), domain, GROUPS, below) is True
    assert compile_formula(BOOLEANS, parse("atleast(2, g2)"), domain, GROUPS, below) is False
    assert ("each", ("v1", "v2", "v3")) in below.calls
    # "atmost" needs vertices out: the upper bound, all true here
    assert compile_formula(BOOLEANS, parse("atmost(4, g2)"), domain, GROUPS, Below(set())) is True
    assert compile_formula(BOOLEANS, parse("atmost(2, g2)"), domain, GROUPS, Below(set())) is False
    # an iff reads its sides at both polarities
    assert compile_formula(BOOLEANS, parse("any(g1) <-> v3"), {"v0": True, "v3": False},
                           GROUPS, Below(set())) is False
    assert compile_formula(BOOLEANS, parse("any(g1) <-> v3"), {"v0": False, "v3": False},
                           GROUPS, Below(set())) is True
    # a vertex in E read from above though v3 may not be: the iff cannot be promised
    assert compile_formula(BOOLEANS, parse("any(g1) <-> v3"), {"v0": False, "v3": True},
                           GROUPS, Below(set())) is False
    # under a negation, all(S) is read from above
    assert compile_formula(BOOLEANS, parse("not all(g1)"), domain, GROUPS, Below(set())) is False
    # exactly: its "at least" from below, its "at most" from above
    assert compile_formula(BOOLEANS, parse("exactly(1, g1)"), {"v0": True, "v1": False},
                           GROUPS, Below(set())) is False
    assert compile_formula(BOOLEANS, parse("exactly(1, g1)"), {"v0": True, "v1": False},
                           GROUPS, Below({"v0"})) is True
    # a negated implication needs its left side in E (below) and its right side out (above)
    assert compile_formula(BOOLEANS, parse("not (any(g1) -> v3)"),
                           {"v0": True, "v1": True, "v3": False}, GROUPS, Below(set())) is False
    assert compile_formula(BOOLEANS, parse("not (any(g1) -> v3)"),
                           {"v0": True, "v1": True, "v3": False}, GROUPS, Below({"v0"})) is True


# ------------------------------------------------- stream cuts on fixed D's


def _real_pairs(inst, D: dict, stream) -> set:
    """The pairs (w, d) that runs of W ⊗ D with image ``stream`` reach (brute force)."""
    W, h = inst.world, inst.problem.h
    reach = {(inst.w0, 0)}
    for x in stream:
        reach = {(W.succ(w, e)[0], D["delta"][d, inst.event_index(e)])
                 for w, d in reach for e in W.labels_at(w)
                 if h(e) == x and (d, inst.event_index(e)) in D["delta"]}
    return reach


def _fixing(enc: SatEncoding, D: dict) -> list:
    """Assumptions that fix the model's D to ``D``."""
    N, k = enc.N, len(enc.inst.events)
    lits = enc.size_assumptions(D["n"])
    for d in range(D["n"]):
        lits.append(enc.a(d) if D["act"][d] else -enc.a(d))
        for e in range(k):
            for d2 in range(N):
                lits.append(enc.delta(d, e, d2) if D["delta"].get((d, e)) == d2
                            else -enc.delta(d, e, d2))
    return lits


def _enumerate(enc: SatEncoding, limit: int) -> list:
    """Up to ``limit`` distinct D's that the model (without stream cuts) accepts."""
    out = []
    while len(out) < limit and enc.solve(None) is True:
        D = enc.decode()
        out.append(D)
        enc.cnf.add([-l for l in _fixing(enc, D)[len(enc.size_assumptions(D["n"])):]])
    return out


@pytest.mark.parametrize("lower", ["cost", "witnesses", "exact"])
def test_stream_cuts_are_exact_on_fixed_d(lower, monkeypatch):
    """Each way of reading the lower bounds: as the cost rule picks, always by
    witnesses (vertices needed on their own still read the exact layers), or
    always by the exact layers."""
    if lower != "cost":
        monkeypatch.setattr(SatEncoding, "_cheaper_by_witnesses",
                            lambda self, stream, est: lower == "witnesses")
    checked = {"witness": 0, "holds": 0, "fails": 0, "inactive": 0}
    for seed in range(40):
        problem = random_problem(seed, world_vertices=4 + seed % 4, observer="perfect",
                                 stipulations=2, actions=("a", "b"),
                                 observations=("x", "y")[:1 + seed % 2],
                                 disclosure="merge" if seed % 2 else "identity",
                                 scope="executed" if seed % 3 == 0 else "divulged")
        inst = build_instance(problem)
        N = 3
        Ds = _enumerate(SatEncoding(inst, N), limit=6)
        if not Ds:
            continue
        streams = [s for n in range(4) for s in itertools.product(inst.images, repeat=n)]
        enc = SatEncoding(inst, N)
        for s in streams:
            enc.add_stream(s)
        rng = random.Random(seed)
        worlds = sorted(inst.world.vertices)
        for D in Ds:
            fix = _fixing(enc, D)
            for k, s in enumerate(streams):
                pairs = _real_pairs(inst, D, s)
                targets = frozenset(rng.sample(worlds, rng.randint(1, len(worlds))))
                lit = enc.witness(s, targets)
                want = any(w in targets for w, _ in pairs)
                assert enc.cnf.solve(fix + [lit], None) is want, (seed, D, s, targets)
                checked["witness"] += 1
                E = frozenset(w for w, _ in pairs)
                for i, stip in enumerate(problem.stipulations):
                    sel = enc.selectors.get((i, ("stream", k)))
                    holds = not E or stip.formula.evaluate(E, problem.groups)
                    if sel is None:            # the stipulation holds on every estimate
                        assert holds, (seed, D, s, stip.text)
                        continue
                    assert enc.cnf.solve(fix + [sel], None) is holds, (seed, D, s, stip.text)
                    checked["inactive" if not E else "holds" if holds else "fails"] += 1
    assert checked["witness"] >= 500, checked
    assert min(checked.values()) >= 20, checked


# ------------------------------------------------- which lower bound


def _longest(problem, N: int, stipulations=None):
    """(encoding, the plan's longest stream, its estimate's vertices)."""
    if stipulations is not None:
        problem = problem.with_(stipulations=tuple(Stipulation(t, parse(t)) for t in stipulations))
    inst = build_instance(problem)
    enc = SatEncoding(inst, N)
    s = max((tuple(inst.images[x] for x in st) for st in inst.plan_observer.stream), key=len)
    return enc, s, dict.fromkeys(enc._closure(s), 0)


def test_cost_rule_takes_witnesses_for_one_disjunction_on_many_slots():
    # a grid, one "not only(guarded)", N = 8: a witness is far smaller than the gates
    enc, s, est = _longest(grid_problem(4, 4, seed=0), 8)
    assert len(s) >= 6 and enc._cheaper_by_witnesses(s, est)


def _extra(problem, N: int, stream, witnesses: bool, monkeypatch) -> int:
    """Variables plus clauses that the stream cut adds beyond its closure layers,
    with the lower bounds read from witnesses or from the exact layers."""
    monkeypatch.setattr(SatEncoding, "_cheaper_by_witnesses", lambda *a: witnesses)
    enc = SatEncoding(build_instance(problem), N)
    enc._closure(stream)
    before = sum(enc.size)
    enc.add_stream(stream)
    monkeypatch.undo()
    return sum(enc.size) - before


def test_cost_rule_picks_the_smaller_model(monkeypatch):
    """Wherever building both ways differs by more than 2×, the rule picks the smaller."""
    cases = [(grid_problem(4, 4, seed=0), 8), (grid_problem(3, 3, seed=1), 4),
             (home_problem(4), 2), (home_problem(3), 6), (home_problem(6), 1),
             (home_problem(5, 2), 1), (corridor_problem(4, 2), 1)]
    cases += [(random_problem(seed, world_vertices=8, observer="perfect", stipulations=2,
                              disclosure="merge"), 3) for seed in range(12)]
    sides = {True: 0, False: 0}
    for problem, N in cases:
        inst = build_instance(problem)
        for st in inst.plan_observer.stream:
            stream = tuple(inst.images[x] for x in st)
            if not stream:
                continue
            w = _extra(problem, N, stream, True, monkeypatch)
            e = _extra(problem, N, stream, False, monkeypatch)
            enc = SatEncoding(inst, N)
            est = dict.fromkeys(enc._closure(stream), 0)
            choice = enc._cheaper_by_witnesses(stream, est)
            if w > 2 * e or e > 2 * w:
                assert choice == (w < e), (problem.stipulations, N, stream, w, e)
                sides[w < e] += 1
    assert min(sides.values()) >= 3, sides


def test_cost_rule_takes_exact_layers_when_they_are_needed_or_built():
    enc, s, est = _longest(grid_problem(4, 4, seed=0), 8)
    cell = sorted(est, key=str)[0]
    enc2, s2, est2 = _longest(grid_problem(4, 4, seed=0), 8, [f"all({{{cell}}}) | only({{{cell}}})"])
    assert not enc2._cheaper_by_witnesses(s2, est2)        # a vertex needed on its own
    enc2, s2, est2 = _longest(grid_problem(4, 4, seed=0), 8, ["only({%s})" % cell])
    assert enc2._cheaper_by_witnesses(s2, est2)            # nothing needed in E: no cost
    enc._exact(s)
    assert not enc._cheaper_by_witnesses(s, est)           # already exact: free


def _two_paths(stipulation: str):
    """W with a·o·a and b·o·b, both disclosed as x·o·x, and a plan b·o."""
    from synth.model.pgraph import PGraph
    from synth.model.problem import Problem
    W = PGraph.build({"w0": "act", "w1": "obs", "w2": "act", "w3": "obs", "w4": "obs",
                      "w5": "act", "w6": "obs"}, ["w0"],
                     [("w0", "w1", "a"), ("w1", "w2", "o"), ("w2", "w3", "a"),
                      ("w0", "w4", "b"), ("w4", "w5", "o"), ("w5", "w6", "b")])
    P = PGraph.build({"p0": "act", "p4": "obs", "p5": "act"}, ["p0"],
                     [("p0", "p4", "b"), ("p4", "p5", "o")])
    return Problem(world=W, goal=frozenset({"w5"}), plan=P, terminal=frozenset({"p5"}),
                   disclosure={"a": "x", "b": "x"},
                   stipulations=(Stipulation(stipulation, parse(stipulation)),))


def _chain(inst, last: str) -> dict:
    """D = b·o·``last``, a chain of four vertices."""
    ev = inst.event_index
    return {"n": 4, "act": [True, False, True, False],
            "delta": {(0, ev("b")): 1, (1, ev("o")): 2, (2, ev(last)): 3}}


@pytest.mark.parametrize("lower", ["witnesses", "exact"])
def test_vertices_needed_on_their_own(lower, monkeypatch):
    """all(S) needs each vertex of S in E: with witnesses forced, from the exact layers."""
    monkeypatch.setattr(SatEncoding, "_cheaper_by_witnesses",
                        lambda self, stream, est: lower == "witnesses")
    inst = build_instance(_two_paths("all({w6}) | atleast(2, {w3, w6, w1})"))
    enc = SatEncoding(inst, 4, allow_equal=True)
    enc.add_stream(("x", "o", "x"))
    enc.add_stream(("x", "o", "x"))                      # twice is once
    assert enc.streams == [("x", "o", "x")]
    sel = enc.selectors[0, ("stream", 0)]
    for last, holds in (("b", True), ("a", True)):       # E = {w6}; E = ∅ (inactive)
        assert enc.cnf.solve(_fixing(enc, _chain(inst, last)) + [sel], None) is holds
    enc.add_stream(("x",))                               # E = {w4}: all({w6}) fails
    sel = enc.selectors[0, ("stream", 1)]
    assert enc.cnf.solve(_fixing(enc, _chain(inst, "b")) + [sel], None) is False


def test_witness_follows_one_world_path():
    """A D whose only run is b·o·a shares no execution with W on x·o·x, so no
    witness may exist, though each of its events is a W step with the right image
    at its position."""
    problem = _two_paths("not only({w6})")
    inst = build_instance(problem)
    enc = SatEncoding(inst, 4, allow_equal=True)
    stream = ("x", "o", "x")
    for last, reach in (("a", set()), ("b", {"w6"})):
        D = _chain(inst, last)
        fix = _fixing(enc, D)
        assert enc.cnf.solve(fix, None) is True
        assert {w for w, _ in _real_pairs(inst, D, stream)} == reach
        for targets in ({"w3"}, {"w6"}, {"w3", "w6"}):
            assert enc.cnf.solve(fix + [enc.witness(stream, targets)], None) is \
                bool(reach & targets), (last, targets)


def test_sizes_the_cost_rule_counts_are_the_sizes_built():
    """``_witness_size`` and ``_exact_size`` are exactly what ``witness`` and ``_exact``
    add (variables plus clauses), on the plan streams of several problems."""
    cases = [(grid_problem(3, 3, seed=1), 4), (home_problem(3), 2), (corridor_problem(3, 1), 3)]
    cases += [(random_problem(seed, world_vertices=7, observer="perfect", disclosure="merge"), 3)
              for seed in range(6)]
    checked = 0
    for problem, N in cases:
        inst = build_instance(problem)
        enc = SatEncoding(inst, N)
        worlds = sorted(inst.world.vertices)
        rng = random.Random(N)
        for st in inst.plan_observer.stream:
            stream = tuple(inst.images[x] for x in st)
            enc._closure(stream)
            targets = frozenset(rng.sample(worlds, rng.randint(1, len(worlds))))
            expected, before = enc._witness_size(stream, targets), sum(enc.size)
            enc.witness(stream, targets)
            assert sum(enc.size) - before == expected, (stream, targets)
            assert enc._witness_size(stream, targets) == 0        # built: free
            expected, before = enc._exact_size(stream), sum(enc.size)
            enc._exact(stream)
            assert sum(enc.size) - before == expected, stream
            assert enc._exact_size(stream) == 0
            checked += 1
    assert checked >= 20, checked
