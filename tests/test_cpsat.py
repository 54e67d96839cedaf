"""Direct tests of the ``cpsat`` encoding (synth/encodings/cpsat.py) on tiny problems."""

from __future__ import annotations

from synth.deadline import Deadline

import itertools
import time
from collections import deque
from types import SimpleNamespace

import pytest
from ortools.sat.python import cp_model

from synth.encodings.cpsat import CpSatEncoding, Lits
from synth.encodings.gates import compile_formula
from synth.encodings.instance import build_instance
from synth.model.formula import parse
from synth.model.pgraph import ACT, OBS, Filter, PGraph
from synth.model.problem import WORLD, Problem, Stipulation

# ---------------------------------------------------------------------------
# tiny worlds


def _stips(*texts):
    return tuple(Stipulation(t, parse(t)) for t in texts)


def fork_world() -> PGraph:
    """w0 --a--> o1 --y--> g1,  w0 --b--> o2 --y--> g2 (g1, g2 goals, no out-edges)."""
    return PGraph.build({"w0": ACT, "o1": OBS, "o2": OBS, "g1": ACT, "g2": ACT}, ["w0"],
                        [("w0", "o1", "a"), ("w0", "o2", "b"),
                         ("o1", "g1", "y"), ("o2", "g2", "y")])


def fork_plan() -> PGraph:
    """P takes a, then stops."""
    return PGraph.build({"p0": ACT, "p1": OBS, "p2": ACT}, ["p0"],
                        [("p0", "p1", "a"), ("p1", "p2", "y")])


def fork_problem(*stips, observer="perfect") -> Problem:
    return Problem(fork_world(), frozenset({"g1", "g2"}), fork_plan(), frozenset({"p2"}),
                   observer=observer, stipulations=_stips(*stips))


def loop_problem(*stips) -> Problem:
    """A world whose only way to o3 is a → o1 → w1; w1 and o3 form a cycle.

    w0 --a--> o1 --y--> w1 --c--> o3 --y--> w1,   w0 --b--> o2 --y--> g.
    P takes b.  The observer is a one-state filter that conflates every
    stream, so E is the set of all world states reached.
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
            if d2 is None:
                continue
            nxt = (W.succ(w, ename)[0], d2)
            if nxt not in seen:
                seen.add(nxt)
                queue.append(nxt)
    return {w for w, _ in seen}


# ---------------------------------------------------------------------------
# D must add the other action


def test_other_action_added_with_minimal_n():
    inst = build_instance(fork_problem())
    enc = CpSatEncoding(inst, 3)
    assert enc.name == "cpsat"
    assert enc.solve(1) is False
    assert enc.solve(2) is True
    D = enc.decode()
    assert D["n"] == 2 and D["act"] == [True, False]
    a, b, y = (inst.event_index(e) for e in "aby")
    assert D["delta"][0, a] == D["delta"][0, b] == 1
    assert D["delta"][1, y] == 0          # the only 2-vertex D: a cycle back to 0
    assert enc.cut_unfounded(D) == 0
    assert real_reach(inst, D) == {"w0", "o1", "o2", "g1", "g2"}
    assert enc.solve(3) is True and enc.decode()["n"] == 3
    assert enc.solve(None) is True
    v, c = enc.size
    assert v > 0 and c > 0
    enc.close()


def test_allow_equal_admits_the_plan_itself():
    inst = build_instance(fork_problem())
    enc = CpSatEncoding(inst, 3, allow_equal=True)
    assert enc.solve(2) is True
    D = enc.decode()
    assert (0, inst.event_index("a")) in D["delta"]


def test_plausible_perfect_observer():
    # g2 is not a goal: b leads to a dead end, so b is not goal-directed (P* has only a)
    prob = fork_problem().with_(goal=frozenset({"g1"}))
    inst = build_instance(prob)
    assert "g2" not in inst.green
    for n in (1, 2, 3):
        assert CpSatEncoding(inst, 3, plausible=True).solve(n) is False
    assert CpSatEncoding(inst, 3).solve(2) is True


def test_no_dilution_is_unsat_with_a_core():
    # with the world observer the stream b gives E = {o2}: every dilution shows o2
    inst = build_instance(fork_problem("not o2", "true", observer=WORLD))
    enc = CpSatEncoding(inst, 3)
    for n in (1, 2, 3):
        assert enc.solve(n) is False
    assert enc.solve(None) is False
    core = enc.core_selectors()
    assert core == [(0, frozenset({"o2"}))]
    assert enc.solve(None, []) is True
    assert enc.solve(None, core) is False


def test_no_dilution_perfect_stream_cut():
    inst = build_instance(fork_problem("not o2"))
    enc = CpSatEncoding(inst, 3)
    assert enc.solve(2) is True           # no cut yet: the perfect observer is lazy
    enc.add_stream(("b",))
    enc.add_stream(("b",))                # twice is once
    assert enc.streams == [("b",)]
    assert set(enc.selectors) == {(0, ("stream", 0))}
    for n in (1, 2, 3):
        assert enc.solve(n) is False
    assert enc.core_selectors() == [(0, ("stream", 0))]


def test_stream_cut_on_a_longer_stream():
    # "b y" reaches g2; forbidding g2 still allows D to take b and stop before y
    inst = build_instance(fork_problem("not g2"))
    enc = CpSatEncoding(inst, 3)
    enc.add_stream(("b", "y"))
    assert enc.solve(None) is True
    D = enc.decode()
    assert "g2" not in real_reach(inst, D) and "o2" in real_reach(inst, D)
    # "b" alone shows o2; with "not o2" on it too nothing dilutes
    enc2 = CpSatEncoding(build_instance(fork_problem("not g2 & not o2")), 3)
    enc2.add_stream(("b", "y"))
    enc2.add_stream(("b",))
    assert enc2.solve(None) is False


def test_exact_reachability_rejects_an_unreachable_cycle():
    # o3 can only be reached through a and o1; forbidding o1 leaves the cycle
    # w1 <-> o3 as the only "support" for o3, and it is not reachable.
    inst = build_instance(loop_problem("not o1", "o2 -> o3"))
    assert not inst.model.acyclic
    for n in (1, 2, 3, 4):
        assert CpSatEncoding(inst, 4, allow_equal=True).solve(n) is False
    # without "not o1" D goes round through a, really reaching o3
    inst = build_instance(loop_problem("o2 -> o3"))
    enc = CpSatEncoding(inst, 4)
    assert enc.solve(None) is True
    D = enc.decode()
    assert enc.cut_unfounded(D) == 0
    assert "o3" in real_reach(inst, D)


def test_deadline_in_the_past_is_unknown():
    enc = CpSatEncoding(build_instance(fork_problem()), 3)
    assert enc.solve(2, deadline=Deadline(time.monotonic() - 1)) is None
    assert enc.solve(2, deadline=Deadline(time.monotonic() + 30)) is True


def test_repeatable():
    inst = build_instance(loop_problem("o2 -> o3"))
    runs = []
    for _ in range(2):
        enc = CpSatEncoding(inst, 4)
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


def _typed(n, is_action, initial_act, delta):
    act = {0: initial_act}
    changed = True
    while changed:                       # propagate types along edges, check consistency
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
    enc = CpSatEncoding.__new__(CpSatEncoding)
    enc.inst, enc.N, enc.E = inst, n, E
    enc.model = cp_model.CpModel()
    enc.g = Lits(enc.model)
    enc.clock = enc.g.clock
    enc.vertex_slots()
    enc.successors()
    enc.typing()
    enc.bfs_canonical_form()
    enc.model.add(enc.nv == n)

    class Collect(cp_model.CpSolverSolutionCallback):
        def __init__(self):
            super().__init__()
            self.found = []

        def on_solution_callback(self):
            delta = {}
            for (d, e), x in enc.succ.items():
                v = self.value(x)
                if v >= 0:
                    delta[d, e] = v
            self.found.append(frozenset(delta.items()))

    solver = cp_model.CpSolver()
    solver.parameters.enumerate_all_solutions = True
    solver.parameters.num_workers = 1
    cb = Collect()
    solver.solve(enc.model, cb)
    found = cb.found
    assert len(found) == len(set(found))
    # brute force: all deterministic typed D on n vertices, all reachable from 0
    classes = set()
    pairs = [(d, e) for d in range(n) for e in range(E)]
    for targets in itertools.product(range(-1, n), repeat=len(pairs)):
        delta = {p: t for p, t in zip(pairs, targets) if t >= 0}
        if not _typed(n, is_action, True, delta):
            continue
        c = _canonical(n, E, delta)
        if c is not None:
            classes.add(c)
    assert set(found) == classes    # every solution canonical, every class once


# ---------------------------------------------------------------------------
# formulas: the same semantics as Formula.evaluate


FORMULAS = ["A", "G", "not G", "A & B | C", "A -> B", "A <-> C", "any(G)", "all(G)",
            "only(G)", "only({A, C})", "all({A, C})", "atleast(2, {A, B, C})",
            "atmost(1, G)", "exactly(1, {A, C})", "exactly(0, G)", "atleast(0, G)",
            "atmost(5, G)", "exactly(3, {A, B, C})", "true", "false", "not false & D",
            "any(D)", "only(D)"]


@pytest.mark.parametrize("text", FORMULAS)
def test_formula_semantics(text):
    groups = {"G": frozenset({"A", "B"})}
    f = parse(text)
    universe = ["A", "B", "C"]        # D is a vertex that is never in the estimate
    for bits in itertools.product((0, 1), repeat=len(universe)):
        model = cp_model.CpModel()
        est = {}
        for w, v in zip(universe, bits):
            x = est[w] = model.new_bool_var(w)
            model.add(x == v)
        lit = compile_formula(Lits(model), f, est, groups)
        solver = cp_model.CpSolver()
        assert solver.solve(model) == cp_model.OPTIMAL
        got = lit if isinstance(lit, bool) else bool(solver.boolean_value(lit))
        E = frozenset(w for w, v in zip(universe, bits) if v)
        assert got == f.evaluate(E, groups), (text, sorted(E))


# ---------------------------------------------------------------------------
# end to end through the driver


def test_driver_tiny_agrees_with_sat():
    from synth.synthesis.divulged import find_divulged
    for stips in [(), ("not o2",), ("not g2",)]:
        prob = fork_problem(*stips)
        r_sat = find_divulged(prob, encoding="sat")
        r_cp = find_divulged(prob, encoding="cpsat")
        assert (r_cp.status, r_cp.states) == (r_sat.status, r_sat.states), stips
        assert r_cp.encoding == "cpsat"


def test_quiet_yard_found_like_sat(wheelchair):
    from synth.files.io import load_problem
    from synth.synthesis.divulged import find_divulged
    prob = load_problem(wheelchair / "problem-quiet-yard.json")
    r_sat = find_divulged(prob, encoding="sat")
    r_cp = find_divulged(prob, encoding="cpsat")
    assert r_cp.status == "found" and r_cp.verified and r_cp.optimal
    assert r_cp.states == r_sat.states
