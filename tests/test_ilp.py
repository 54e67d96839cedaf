"""Tests of the ``ilp`` encoding (synth/encodings/ilp.py): tiny problems, agreement with sat."""

from __future__ import annotations

from synth.deadline import Deadline

import itertools
import time
from collections import deque
from types import SimpleNamespace

import pytest
from ortools.linear_solver import pywraplp

from synth.encodings.ilp import BACKENDS, IlpEncoding, _Mip, backend
from synth.encodings.gates import compile_formula
from synth.encodings.instance import build_instance
from synth.encodings.sat import SatEncoding
from synth.model.formula import parse
from synth.bench.generators import random_problem
from synth.model.pgraph import ACT, OBS, Filter, PGraph
from synth.model.problem import PERFECT, WORLD, Problem, Stipulation
from synth.encodings.instance import to_pgraph as _to_pgraph
from synth.synthesis.divulged import ENCODINGS, find_divulged
from synth.inference.verify import trim_to_world, verify

# ---------------------------------------------------------------------------
# tiny worlds


def _stips(*texts):
    return tuple(Stipulation(t, parse(t)) for t in texts)


def fork_problem(*stips, observer=PERFECT) -> Problem:
    """w0 --a--> o1 --y--> g1,  w0 --b--> o2 --y--> g2; P takes a, then stops."""
    W = PGraph.build({"w0": ACT, "o1": OBS, "o2": OBS, "g1": ACT, "g2": ACT}, ["w0"],
                     [("w0", "o1", "a"), ("w0", "o2", "b"),
                      ("o1", "g1", "y"), ("o2", "g2", "y")])
    P = PGraph.build({"p0": ACT, "p1": OBS, "p2": ACT}, ["p0"],
                     [("p0", "p1", "a"), ("p1", "p2", "y")])
    return Problem(W, frozenset({"g1", "g2"}), P, frozenset({"p2"}), observer=observer,
                   stipulations=_stips(*stips))


def loop_problem(*stips) -> Problem:
    """w0 --a--> o1 --y--> w1 --c--> o3 --y--> w1,  w0 --b--> o2 --y--> g; P takes b.

    The observer is a one-state filter conflating every stream, so E is the
    set of all world vertices reached; o3 is reachable only through o1.
    """
    W = PGraph.build({"w0": ACT, "o1": OBS, "w1": ACT, "o3": OBS, "o2": OBS, "g": ACT}, ["w0"],
                     [("w0", "o1", "a"), ("o1", "w1", "y"), ("w1", "o3", "c"),
                      ("o3", "w1", "y"), ("w0", "o2", "b"), ("o2", "g", "y")])
    P = PGraph.build({"p0": ACT, "p1": OBS, "p2": ACT}, ["p0"],
                     [("p0", "p1", "b"), ("p1", "p2", "y")])
    I = Filter.build(["q"], ["q"], [("q", "q", ["a", "b", "c", "y"])])
    return Problem(W, frozenset({"g"}), P, frozenset({"p2"}), observer=I,
                   stipulations=_stips(*stips))


def real_reach(inst, D) -> set:
    """World vertices reached by L(W) ∩ L(D)."""
    W = inst.world
    seen = {(inst.w0, 0)}
    queue = deque(seen)
    while queue:
        w, d = queue.popleft()
        for ename in W.labels_at(w):
            d2 = D["delta"].get((d, inst.event_index(ename)))
            if d2 is not None and (W.succ(w, ename)[0], d2) not in seen:
                seen.add((W.succ(w, ename)[0], d2))
                queue.append((W.succ(w, ename)[0], d2))
    return {w for w, _ in seen}


def test_backend_is_a_mip_solver():
    assert backend() in BACKENDS
    assert pywraplp.Solver.CreateSolver("SCIP") is None or backend() == "SCIP"
    assert "ilp" in ENCODINGS


def test_other_action_added_with_minimal_n():
    inst = build_instance(fork_problem())
    enc = IlpEncoding(inst, 3)
    assert enc.name == "ilp" and enc.streams == [] and enc.selectors == {}
    assert enc.solve(1) is False
    assert enc.solve(2) is True
    D = enc.decode()
    a, b, y = (inst.event_index(e) for e in "aby")
    assert D == {"n": 2, "act": [True, False], "delta": {(0, a): 1, (0, b): 1, (1, y): 0}}
    assert enc.cut_unfounded(D) == 0
    assert real_reach(inst, D) == {"w0", "o1", "o2", "g1", "g2"}
    assert enc.solve(3) is True and enc.decode()["n"] == 3
    assert enc.solve(None) is True
    v, c = enc.size
    assert v > 0 and c > 0
    with pytest.raises(ValueError):
        enc.solve(4)
    enc.close()


def test_allow_equal_admits_the_plan_itself():
    inst = build_instance(fork_problem())
    enc = IlpEncoding(inst, 3, allow_equal=True)
    assert enc.solve(2) is True
    assert (0, inst.event_index("a")) in enc.decode()["delta"]


def test_plausible_perfect_observer():
    # g2 is not a goal: b leads to a dead end, so only a is goal-directed
    prob = fork_problem().with_(goal=frozenset({"g1"}))
    inst = build_instance(prob)
    enc = IlpEncoding(inst, 3, plausible=True)
    assert [enc.solve(n) for n in (1, 2, 3)] == [False] * 3
    assert IlpEncoding(inst, 3).solve(2) is True


def test_no_dilution_is_unsat_and_selectors_switch():
    # with the world observer the stream b gives E = {o2}: every dilution shows o2
    inst = build_instance(fork_problem("not o2", "true", observer=WORLD))
    enc = IlpEncoding(inst, 3)
    assert [enc.solve(n) for n in (1, 2, 3)] == [False] * 3
    assert enc.solve(None) is False
    keys = enc.core_selectors()
    assert (0, frozenset({"o2"})) in keys and set(keys) == set(enc.selectors)
    assert enc.solve(None, []) is True
    assert enc.solve(None, [(0, frozenset({"o2"}))]) is False
    assert enc.solve(2) is False           # every selector on again


def test_no_dilution_perfect_stream_cut():
    inst = build_instance(fork_problem("not o2"))
    enc = IlpEncoding(inst, 3)
    assert enc.solve(2) is True            # no cut yet: the perfect observer is lazy
    enc.add_stream(("b",))
    enc.add_stream(("b",))                 # twice is once
    assert enc.streams == [("b",)]
    assert set(enc.selectors) == {(0, ("stream", 0))}
    assert [enc.solve(n) for n in (1, 2, 3)] == [False] * 3
    assert enc.solve(2, []) is True


def test_stream_cut_on_a_longer_stream():
    # "b y" reaches g2; forbidding g2 still allows D to take b and stop before y
    inst = build_instance(fork_problem("not g2"))
    enc = IlpEncoding(inst, 3)
    enc.add_stream(("b", "y"))
    assert enc.solve(None) is True
    D = enc.decode()
    assert "g2" not in real_reach(inst, D) and "o2" in real_reach(inst, D)
    enc2 = IlpEncoding(build_instance(fork_problem("not g2 & not o2")), 3)
    enc2.add_stream(("b", "y"))
    enc2.add_stream(("b",))
    assert enc2.solve(None) is False


def test_no_escape_is_infeasible():
    # P takes both actions: W allows nothing P does not, so no D dilutes it
    prob = fork_problem()
    inst = build_instance(prob.with_(plan=PGraph.build(
        {"p0": ACT, "p1": OBS, "p2": OBS, "p3": ACT, "p4": ACT}, ["p0"],
        [("p0", "p1", "a"), ("p0", "p2", "b"), ("p1", "p3", "y"), ("p2", "p4", "y")])))
    assert not inst.escapes
    assert IlpEncoding(inst, 3).solve(None) is False
    assert IlpEncoding(inst, 3, allow_equal=True).solve(None) is True


def test_exact_reachability_rejects_an_unreachable_cycle():
    # o3 can only be reached through a and o1; forbidding o1 leaves the cycle
    # w1 <-> o3 as the only "support" for o3, and it is not reachable.
    inst = build_instance(loop_problem("not o1", "o2 -> o3"))
    assert not inst.model.acyclic
    enc = IlpEncoding(inst, 4, allow_equal=True)
    assert [enc.solve(n) for n in (1, 2, 3, 4)] == [False] * 4
    # without "not o1" D goes round through a, really reaching o3
    inst = build_instance(loop_problem("o2 -> o3"))
    enc = IlpEncoding(inst, 4)
    assert enc.solve(None) is True
    D = enc.decode()
    assert enc.cut_unfounded(D) == 0
    assert "o3" in real_reach(inst, D)


def test_deadline_in_the_past_is_unknown():
    enc = IlpEncoding(build_instance(fork_problem()), 3)
    assert enc.solve(2, deadline=Deadline(time.monotonic() - 1)) is None
    assert enc.solve(2, deadline=Deadline(time.monotonic() + 30)) is True
    assert enc.solve(1, deadline=Deadline(time.monotonic() + 30)) is False


def test_repeatable():
    inst = build_instance(loop_problem("o2 -> o3"))
    runs = []
    for _ in range(2):
        enc = IlpEncoding(inst, 4)
        assert enc.solve(None) is True
        runs.append(enc.decode())
    assert runs[0] == runs[1]


# ---------------------------------------------------------------------------
# BFS canonical form: every D has exactly one numbering satisfying it


def _canonical(n, E, delta):
    """BFS renumbering from 0, events in index order; None if not all reachable."""
    order = {0: 0}
    queue = deque([0])
    while queue:
        d = queue.popleft()
        for e in range(E):
            d2 = delta.get((d, e))
            if d2 is not None and d2 not in order:
                order[d2] = len(order)
                queue.append(d2)
    if len(order) < n:
        return None
    return frozenset(((order[d], e), order[d2]) for (d, e), d2 in delta.items())


def _typed(is_action, delta):
    act = {0: True}
    changed = True
    while changed:
        changed = False
        for (d, e), d2 in delta.items():
            if d not in act:
                continue
            if act[d] != is_action[e]:
                return False
            want = not is_action[e]
            if d2 in act and act[d2] != want:
                return False
            if d2 not in act:
                act[d2] = want
                changed = True
    return True


@pytest.mark.parametrize("n,is_action", [(3, (True, True, False)), (3, (True, False, False)),
                                         (4, (True, False)), (2, (True, True, False, False))])
def test_bfs_canonical_form_counts_each_d_once(n, is_action):
    E = len(is_action)
    inst = SimpleNamespace(events=tuple(f"e{i}" for i in range(E)), is_action=is_action,
                           initial_act=True)
    enc = IlpEncoding.__new__(IlpEncoding)
    enc.inst, enc.N, enc.E = inst, n, E
    enc.solver = pywraplp.Solver.CreateSolver(backend())
    enc.m = _Mip(enc.solver)
    enc.vertex_slots()
    enc.transitions()
    enc.bfs_symmetry_breaking()
    for x in enc.u:
        x.SetBounds(1, 1)
    found = []
    while enc.solver.Solve() == pywraplp.Solver.OPTIMAL:      # enumerate with no-goods
        on = [x for x in enc.delta.values() if x.solution_value() > 0.5]
        off = [x for x in enc.delta.values() if x.solution_value() <= 0.5]
        found.append(frozenset((d, e, d2) for (d, e, d2), x in enc.delta.items()
                               if x.solution_value() > 0.5))
        enc.m.ge([(-1, x) for x in on] + [(1, x) for x in off], 1 - len(on))
        assert len(found) < 500
    got = {frozenset(((d, e), d2) for d, e, d2 in f) for f in found}
    assert len(got) == len(found)
    classes = set()
    pairs = [(d, e) for d in range(n) for e in range(E)]
    for targets in itertools.product(range(-1, n), repeat=len(pairs)):
        delta = {p: t for p, t in zip(pairs, targets) if t >= 0}
        if _typed(is_action, delta):
            c = _canonical(n, E, delta)
            if c is not None:
                classes.add(c)
    assert got == classes          # every solution canonical, every class once


# ---------------------------------------------------------------------------
# formulas: the same semantics as Formula.evaluate


FORMULAS = ["A", "G", "not G", "A & B | C", "A -> B", "A <-> C", "(A <-> B) <-> C", "any(G)",
            "all(G)", "only(G)", "only({A, C})", "all({A, C})", "atleast(2, {A, B, C})",
            "atmost(1, G)", "exactly(1, {A, C})", "exactly(0, G)", "atleast(0, G)",
            "atmost(5, G)", "exactly(3, {A, B, C})", "exactly(2, {A, B, C})", "true", "false",
            "not false & D", "any(D)", "only(D)", "atleast(1, {A, D})"]


@pytest.mark.parametrize("text", FORMULAS)
def test_formula_semantics(text):
    groups = {"G": frozenset({"A", "B"})}
    f = parse(text)
    universe = ["A", "B", "C"]        # D is a vertex that is never in the estimate
    for bits in itertools.product((0, 1), repeat=len(universe)):
        solver = pywraplp.Solver.CreateSolver(backend())
        m = _Mip(solver)
        est = {}
        for w, v in zip(universe, bits):
            x = est[w] = m.bool(w)
            x.SetBounds(v, v)
        lit = compile_formula(m, f, est, groups)
        assert solver.Solve() == pywraplp.Solver.OPTIMAL
        if isinstance(lit, bool):
            got = lit
        elif hasattr(lit, "v"):
            got = lit.v.solution_value() < 0.5
        else:
            got = lit.solution_value() > 0.5
        E = frozenset(w for w, v in zip(universe, bits) if v)
        assert got == f.evaluate(E, groups), (text, sorted(E))


# ---------------------------------------------------------------------------
# agreement with the sat encoding


def _sat_solve(enc, n):
    """SatEncoding.solve with the lazy loop cuts, until the model is founded."""
    while True:
        r = enc.solve(n)
        if not r:
            return r
        if not enc.cut_unfounded(enc.decode()):
            return True


@pytest.mark.parametrize("observer", ["world", "filter"])
def test_bounded_feasibility_agrees_with_sat(observer):
    """Per n, the two encodings agree, and every ilp D at the minimum verifies."""
    seen = set()
    for seed in range(15):
        prob = random_problem(100 + seed, observer=observer, world_vertices=7,
                              disclosure="merge" if seed % 3 == 0 else "identity")
        inst = build_instance(prob)
        for plausible in (False, True):
            sat = SatEncoding(inst, 3, plausible=plausible)
            ilp = IlpEncoding(inst, 3, plausible=plausible)
            a = [_sat_solve(sat, n) for n in (1, 2, 3)]
            b = [ilp.solve(n) for n in (1, 2, 3)]
            assert a == b, (seed, plausible)
            seen.add(tuple(b))
            if True in b:
                n = b.index(True) + 1
                assert ilp.solve(n) is True
                D = ilp.decode()
                assert ilp.cut_unfounded(D) == 0
                G = trim_to_world(prob.world, _to_pgraph(inst, D))
                assert len(G.vertices) == n
                assert verify(prob, G, plausible=plausible).ok, (seed, plausible)
            sat.close()
            ilp.close()
    assert len(seen) > 1      # some found, some not


@pytest.mark.parametrize("observer", ["perfect", "world", "filter"])
def test_driver_agrees_with_sat(observer):
    for seed in range(15):
        prob = random_problem(seed, observer=observer, stipulations=1 + seed % 2,
                              disclosure="merge" if seed % 3 == 0 else "identity")
        r_sat = find_divulged(prob, encoding="sat", max_states=4)
        r_ilp = find_divulged(prob, encoding="ilp", max_states=4)
        assert (r_ilp.status, r_ilp.states, r_ilp.within) == \
            (r_sat.status, r_sat.states, r_sat.within), seed
        assert r_ilp.encoding == "ilp"
        if r_ilp.status == "found":
            assert r_ilp.verified and r_ilp.optimal


def test_driver_tiny():
    for stips, want in [((), ("found", 2)), (("not o2",), ("none", None)),
                        (("not g2",), ("found", 3))]:   # o1 needs y, o2 must not have it
        r = find_divulged(fork_problem(*stips), encoding="ilp")
        assert (r.status, r.states) == want, stips
        r = find_divulged(fork_problem(*stips), encoding="sat")
        assert (r.status, r.states) == want, stips


# ---------------------------------------------------------------------------
# the reference example


def test_quiet_yard_found_like_sat(wheelchair):
    from synth.files.io import load_problem
    prob = load_problem(wheelchair / "problem-quiet-yard.json")
    r_sat = find_divulged(prob, encoding="sat")
    r_ilp = find_divulged(prob, encoding="ilp")
    assert r_ilp.status == "found" and r_ilp.verified and r_ilp.optimal
    assert r_ilp.states == r_sat.states == 2
    assert verify(prob, r_ilp.divulged).ok


# ---------------------------------------------------------------------------
# --plausible when the plan closure is empty (no plan solves the problem)


@pytest.mark.parametrize("observer", ["perfect", "world"])
def test_ilp_plausible_with_an_empty_closure(observer):
    """Every D fails plausibility when P* is empty: each back end must say unsat,
    and the driver none; the MIP once accepted such a D (a bound overrode the
    start's bound)."""
    from synth.bench.generators import random_problem
    from synth.encodings.cpsat import CpSatEncoding
    from synth.encodings.sat import SatEncoding
    from synth.synthesis.divulged import find_divulged
    checked = 0
    for seed in range(30):
        problem = random_problem(seed, world_vertices=4 + seed % 4, observer=observer)
        problem = problem.with_(goal=frozenset())        # nothing is green
        inst = build_instance(problem)
        assert not inst.green
        for cls in (IlpEncoding, SatEncoding, CpSatEncoding):
            enc = cls(inst, 3, plausible=True, allow_equal=True)
            assert all(enc.solve(n) is False for n in (1, 2, 3)), (cls.__name__, seed)
        for encoding in ("sat", "cpsat", "ilp"):
            r = find_divulged(problem, encoding=encoding, plausible=True, max_states=3)
            assert r.status == "none", (encoding, seed, r.status)
        checked += 1
    assert checked == 30
