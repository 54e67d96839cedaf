"""Tests of synth.model.solves (MODEL §2): every failure reason with its witness, success,
and the wheelchair example."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from hypothesis import given, settings, strategies as st

from synth.model.closure import closure
from synth.errors import InputError
from synth.model.pgraph import ACT, OBS, PGraph
from synth.model.solves import REASONS, Solves, solves
from tests.strategies import pgraphs

WHEELCHAIR = Path(__file__).resolve().parent.parent / "examples" / "wheelchair"
GOAL = ["at_B_M", "at_B_S", "at_B_u"]


def load(path: Path) -> PGraph:
    """A p-graph from the MODEL §5 JSON (a tiny local reader, not synth.files.io)."""
    d = json.loads(path.read_text())
    return PGraph.build(d["vertices"], d["initial"], [tuple(e) for e in d["edges"]],
                        actions=d.get("actions", ()), observations=d.get("observations", ()),
                        groups=d.get("groups"))


def sinks(p: PGraph):
    return [v for v in p.vertices if not p.out(v)]


#  world:  s --go--> o --ok--> g ;  o --bump--> b ;  s --jump--> d (dead obs) ; g --go--> o2 (obs)
def world():
    return PGraph.build({"s": ACT, "o": OBS, "g": ACT, "b": ACT, "d": OBS, "o2": OBS}, ["s"],
                        [("s", "o", "go"), ("o", "g", "ok"), ("o", "b", "bump"),
                         ("s", "d", "jump"), ("b", "o", "go"), ("g", "o2", "go")])


def plan(edges, types=None, initial=("p0",)):
    types = types or {}
    return PGraph.build(types, initial, edges)


GOOD = {"p0": ACT, "p1": OBS, "p2": ACT, "p3": ACT}
GOOD_EDGES = [("p0", "p1", "go"), ("p1", "p2", "ok"), ("p1", "p3", "bump"), ("p3", "p1", "go")]


def test_success():
    # retrying after a bump is a cycle through non-terminal states ...
    r = solves(world(), ["g"], plan(GOOD_EDGES, GOOD), ["p2"])
    assert r == Solves(False, "cycle", ("go",), ("p1", "o"))
    # ... but a plan that gives up after one bump at a goal b solves (W, {g, b})
    p = plan([("p0", "p1", "go"), ("p1", "p2", "ok"), ("p1", "p3", "bump")],
             {"p0": ACT, "p1": OBS, "p2": ACT, "p3": ACT})
    assert solves(world(), ["g", "b"], p, ["p2", "p3"]) == Solves(True)


def test_unsafe_action():
    p = plan([("p0", "p1", ["go", "fly"])], {"p0": ACT, "p1": OBS})
    r = solves(world(), ["g"], p, ["p1"])
    assert (r.ok, r.reason, r.witness, r.state, r.event) == (
        False, "unsafe-action", (), ("p0", "s"), "fly")


def test_unhandled_observation():
    p = plan([("p0", "p1", "go"), ("p1", "p2", "ok")], {"p0": ACT, "p1": OBS, "p2": ACT})
    r = solves(world(), ["g"], p, ["p2"])
    assert (r.reason, r.witness, r.state, r.event) == (
        "unhandled-observation", ("go",), ("p1", "o"), "bump")


def test_terminal_not_goal():
    p = plan([("p0", "p1", "go"), ("p1", "p2", "ok"), ("p1", "p3", "bump")],
             {"p0": ACT, "p1": OBS, "p2": ACT, "p3": ACT})
    r = solves(world(), ["g"], p, ["p2", "p3"])
    assert (r.reason, r.witness, r.state) == ("terminal-not-goal", ("go", "bump"), ("p3", "b"))


def test_dead_end():
    # the plan jumps into d, which emits nothing
    p = plan([("p0", "p1", "jump")], {"p0": ACT, "p1": OBS})
    r = solves(world(), ["g"], p, [])
    assert (r.reason, r.witness, r.state) == ("dead-end", ("jump",), ("p1", "d"))
    # a non-terminal act vertex without actions
    r = solves(world(), ["g"], plan([], {"p0": ACT}), [])
    assert (r.reason, r.witness, r.state) == ("dead-end", (), ("p0", "s"))


def test_cycle_through_terminal_is_fine():
    w = PGraph.build({"s": ACT, "o": OBS}, ["s"], [("s", "o", "go"), ("o", "s", "back")])
    p = PGraph.build({"p0": ACT, "p1": OBS}, ["p0"], [("p0", "p1", "go"), ("p1", "p0", "back")])
    assert solves(w, ["s"], p, ["p0"]).ok
    r = solves(w, ["s"], p, [])
    assert (r.reason, r.witness, r.state) == ("cycle", (), ("p0", "s"))


def test_terminal_may_stop_and_may_continue():
    # at a terminal obs vertex the plan may stop without handling observations
    w = PGraph.build({"s": ACT, "o": OBS, "t": ACT, "u": ACT}, ["s"],
                     [("s", "o", "go"), ("o", "t", "x"), ("o", "u", "y")])
    p = PGraph.build({"p0": ACT, "p1": OBS, "p2": ACT}, ["p0"],
                     [("p0", "p1", "go"), ("p1", "p2", "x")])
    assert solves(w, ["o", "t"], p, ["p1", "p2"]).ok
    # ... but what it handles continues and is checked
    r = solves(w, ["o"], p, ["p1", "p2"])
    assert (r.reason, r.witness, r.state) == ("terminal-not-goal", ("go", "x"), ("p2", "t"))


def test_type_mismatch():
    p = plan([], {"p0": OBS})
    r = solves(world(), ["g"], p, ["p0"])
    assert (r.reason, r.witness, r.state) == ("type-mismatch", (), ("p0", "s"))


def test_nondeterministic_plan():
    # the plan may "go" to either p1 (fine) or q1 (which mishandles the bump)
    p = PGraph.build({"p0": ACT, "p1": OBS, "q1": OBS, "p2": ACT, "p3": ACT}, ["p0"],
                     [("p0", "p1", "go"), ("p0", "q1", "go"), ("p1", "p2", "ok"),
                      ("p1", "p3", "bump"), ("q1", "p2", "ok")])
    r = solves(world(), ["g", "b"], p, ["p2", "p3"])
    assert (r.reason, r.witness, r.state, r.event) == (
        "unhandled-observation", ("go",), ("q1", "o"), "bump")


def test_errors():
    with pytest.raises(InputError):
        solves(world(), ["nope"], plan([], {"p0": ACT}), [])
    with pytest.raises(InputError):
        solves(world(), ["g"], plan([], {"p0": ACT}), ["nope"])


def test_reasons_listed():
    assert set(REASONS) == {"unsafe-action", "unhandled-observation", "terminal-not-goal",
                            "cycle", "dead-end", "type-mismatch", "goal-unreachable"}


# ---------------------------------------------------------------- wheelchair

def test_wheelchair_plan_solves():
    w = load(WHEELCHAIR / "world.json")
    p = load(WHEELCHAIR / "plan.json")
    assert solves(w, GOAL, p, ["p7"]) == Solves(True)
    assert closure(w, GOAL).solvable


@pytest.mark.parametrize("plan_file", ["plan-quiet-yard.json", "decoy-quiet-yard.json"])
def test_wheelchair_quiet_yard_solves(plan_file):
    w = load(WHEELCHAIR / "world-quiet-yard.json")
    p = load(WHEELCHAIR / plan_file)
    term = ["p7"] if plan_file.startswith("plan") else sinks(p)
    assert solves(w, GOAL, p, term).ok
    assert solves(w, GOAL, p, sinks(p)).ok


def test_wheelchair_problem_files():
    for name in ("problem.json", "problem-quiet-yard.json"):
        d = json.loads((WHEELCHAIR / name).read_text())
        w = load(WHEELCHAIR / d["world"])
        p = load(WHEELCHAIR / d["plan"])
        assert solves(w, d["goal"], p, d["terminal"]).ok
        # a wrong goal is noticed
        r = solves(w, ["at_B_u"], p, d["terminal"])
        assert not r.ok and r.reason == "terminal-not-goal"


# ---------------------------------------------------------------- laws

@settings(max_examples=60, deadline=None)
@given(pgraphs(max_vertices=5, state_determined=True), st.data())
def test_witness_reaches_state(w, data):
    p = data.draw(pgraphs(max_vertices=4, initial_type=w.initial_type))
    goal = data.draw(st.sets(st.sampled_from(w.vertices), max_size=2))
    term = data.draw(st.sets(st.sampled_from(p.vertices), max_size=2))
    r = solves(w, goal, p, term)
    if r.ok:
        return
    assert r.reason in REASONS
    from synth.model.ops import product, reached
    joint = product(p, w)
    assert r.state in reached(joint, r.witness)
