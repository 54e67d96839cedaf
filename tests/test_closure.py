"""Tests of synth.model.closure (MODEL §2, seed Algorithm 1): the colouring rules on
hand-made worlds, the closure lemma by brute force, and the policy π."""

from __future__ import annotations

from functools import lru_cache
from itertools import product as cartesian

import pytest
from hypothesis import given, settings, strategies as st

from synth.model.closure import Closure, closure
from synth.errors import InputError
from synth.model.ops import compare, is_execution, reached
from synth.model.pgraph import ACT, OBS, PGraph
from synth.model.solves import solves
from tests.strategies import language, pgraphs

SETTINGS = settings(max_examples=60, deadline=None)


def W(types, edges, initial=("s",), **kw):
    return PGraph.build(types, initial, edges, **kw)


# ---------------------------------------------------------------- the rules

def test_goal_green_dead_end_red():
    w = W({"s": ACT, "g": OBS, "d": OBS}, [("s", "g", "a"), ("s", "d", "b")])
    c = closure(w, ["g"])
    assert c.green == {"g", "s"} and c.red == {"d"}
    assert c.policy == {"s": "a"}
    assert c.solvable and c.graph.vertices == ("s", "g")
    assert [sorted(e.labels) for e in c.graph.edges] == [["a"]]


def test_act_needs_one_green_obs_needs_all():
    w = W({"s": OBS, "a1": ACT, "a2": ACT, "g": OBS, "d": OBS},
          [("s", "a1", "x"), ("s", "a2", "y"), ("a1", "g", "go"), ("a1", "d", "no"),
           ("a2", "d", "go")])
    c = closure(w, ["g"])
    assert c.green == {"g", "a1"}
    assert c.red == {"d", "a2", "s"}
    assert not c.solvable and c.graph is None
    assert c.policy == {"a1": "go"}


def test_grey_cycle():
    # s <-> o loop forever, never reaching g (unreachable); neither green nor red
    w = W({"s": ACT, "o": OBS, "g": ACT}, [("s", "o", "a"), ("o", "s", "x")])
    c = closure(w, ["g"])
    assert c.green == {"g"} and c.red == frozenset()
    assert not c.solvable


def test_obs_with_cycle_and_goal():
    # o may loop back to s (fine: s is green via the other action)
    w = W({"s": ACT, "o": OBS, "g": OBS, "h": ACT},
          [("s", "o", "a"), ("s", "g", "b"), ("o", "s", "x"), ("o", "h", "y")])
    c = closure(w, ["g"])
    assert c.green == {"g", "s"}
    assert c.red == {"h", "o"}
    assert c.policy == {"s": "b"}


def test_policy_smallest_action_at_turning_green():
    w = W({"s": ACT, "g": OBS}, [("s", "g", ["c", "b", "d"])])
    assert closure(w, ["g"]).policy == {"s": "b"}


def test_policy_action_that_reached_green_first():
    # "z" reaches the goal directly; "a" only after a longer route turns green later
    w = W({"s": ACT, "g": OBS, "o": OBS, "t": ACT},
          [("s", "g", "z"), ("s", "o", "a"), ("o", "t", "x"), ("t", "g", "go")])
    c = closure(w, ["g"])
    assert c.policy["s"] == "z"
    assert c.green == {"s", "g", "o", "t"}


def test_groups_and_alphabet_kept():
    w = W({"s": ACT, "g": OBS, "d": OBS}, [("s", "g", "a"), ("s", "d", "b")],
          groups={"all": ["s", "g", "d"]}, observations=["x"])
    c = closure(w, ["g"])
    assert c.graph.groups["all"] == {"s", "g"}
    assert c.graph.actions == {"a", "b"} and c.graph.observations == {"x"}


def test_errors():
    nd = W({"s": ACT, "o1": OBS, "o2": OBS}, [("s", "o1", "a"), ("s", "o2", "a")])
    with pytest.raises(InputError, match="state-determined"):
        closure(nd, ["o1"])
    with pytest.raises(InputError):
        closure(W({"s": ACT}, []), ["nope"])


def test_closure_dataclass():
    c = closure(W({"s": ACT}, []), ["s"])
    assert isinstance(c, Closure) and c.solvable and c.green == {"s"}
    with pytest.raises(Exception):
        c.solvable = False  # frozen


# ---------------------------------------------------------------- oracles

def oracle_colours(w: PGraph, goal: frozenset):
    """Independent recursive definition: sure(v, k) = a plan from v reaches the
    goal surely within k steps; doomed(v, k) = no plan can, for k rounds."""
    n = len(w.vertices)

    @lru_cache(maxsize=None)
    def sure(v, k):
        if v in goal:
            return True
        if k == 0:
            return False
        ts = [t for x in w.out(v) for t in w.succ(v, x)]
        if not ts:
            return False
        if w.types[v] == ACT:
            return any(sure(t, k - 1) for t in ts)
        return all(sure(t, k - 1) for t in ts)

    @lru_cache(maxsize=None)
    def doomed(v, k):
        if v in goal:
            return False
        ts = [t for x in w.out(v) for t in w.succ(v, x)]
        if not ts:
            return True
        if k == 0:
            return False
        if w.types[v] == ACT:
            return all(doomed(t, k - 1) for t in ts)
        return any(doomed(t, k - 1) for t in ts)

    green = frozenset(v for v in w.vertices if sure(v, n))
    red = frozenset(v for v in w.vertices if doomed(v, n))
    return green, red


def path_vertices(w, s):
    v = next(iter(w.initial))
    out = [v]
    for x in s:
        v = w.succ(v, x)[0]
        out.append(v)
    return out


def subgraph_plans(w: PGraph):
    """Every plan that is a sub-graph of W: at each vertex any subset of its labels."""
    choices = []
    for v in w.vertices:
        labels = sorted(w.out(v))
        subsets = [tuple(x for x, keep in zip(labels, bits) if keep)
                   for bits in cartesian((False, True), repeat=len(labels))]
        choices.append([(v, sub) for sub in subsets])
    for pick in cartesian(*choices):
        edges = [(v, t, x) for v, sub in pick for x in sub for t in w.succ(v, x)]
        yield PGraph.build(w.types, w.initial, edges, actions=w.actions,
                           observations=w.observations)


@st.composite
def problems(draw, acyclic: bool):
    w = draw(pgraphs(max_vertices=5, state_determined=True, acyclic=acyclic))
    goal = frozenset(draw(st.sets(st.sampled_from(w.vertices), max_size=2)))
    return w, goal


# ---------------------------------------------------------------- laws

@SETTINGS
@given(problems(acyclic=False))
def test_colours_match_oracle(prob):
    w, goal = prob
    c = closure(w, goal)
    green, red = oracle_colours(w, goal)
    assert c.green == green
    assert c.red == red
    assert not (c.green & c.red)
    assert c.solvable == bool(w.initial & c.green)


@SETTINGS
@given(problems(acyclic=False))
def test_language_is_paths_through_green(prob):
    """s ∈ L(P*) iff s ∈ L(W) and every world vertex on its path is green (by the oracle)."""
    w, goal = prob
    c = closure(w, goal)
    green, _ = oracle_colours(w, goal)
    expected = frozenset(s for s in language(w, 5)
                         if all(v in green for v in path_vertices(w, s)))
    got = language(c.graph, 5) if c.graph is not None else frozenset()
    assert got == expected


@settings(max_examples=40, deadline=None)
@given(problems(acyclic=True))
def test_closure_lemma_brute_force(prob):
    """Acyclic worlds: L(P*) = ⋃ L(P) over every solving sub-graph plan (V_term = V_goal,
    the most permissive choice), exactly, since all executions are short."""
    w, goal = prob
    c = closure(w, goal)
    union_lang = set()
    for p in subgraph_plans(w):
        if solves(w, goal, p, goal & set(p.vertices)).ok:
            union_lang |= language(p, 5)
    got = language(c.graph, 5) if c.graph is not None else frozenset()
    assert got == frozenset(union_lang)
    if c.graph is not None:
        # and P* lies inside W
        assert compare(c.graph, w).relation in ("equal", "subset")


@settings(max_examples=40, deadline=None)
@given(problems(acyclic=False))
def test_closure_contains_every_solving_subgraph_plan(prob):
    """Cyclic worlds: every solving sub-graph plan's language lies in L(P*)."""
    w, goal = prob
    c = closure(w, goal)
    for p in subgraph_plans(w):
        if solves(w, goal, p, goal).ok:
            assert c.graph is not None
            assert language(p, 5) <= language(c.graph, 5)


def policy_plan(w: PGraph, c: Closure, goal: frozenset) -> PGraph:
    """The plan that follows π from green act vertices, handles every observation
    at green obs vertices and stops at goal vertices."""
    edges = []
    for v in c.green:
        if v in goal:
            continue
        if w.types[v] == ACT:
            x = c.policy[v]
            edges.extend((v, t, x) for t in w.succ(v, x))
        else:
            edges.extend((v, t, x) for x in w.out(v) for t in w.succ(v, x))
    types = {v: w.types[v] for v in w.vertices if v in c.green}
    return PGraph.build(types, [v for v in w.initial if v in c.green], edges,
                        actions=w.actions, observations=w.observations)


@SETTINGS
@given(problems(acyclic=False))
def test_policy_solves_from_every_green_vertex(prob):
    w, goal = prob
    c = closure(w, goal)
    for v in c.green:
        if w.types[v] == ACT and v not in goal:
            x = c.policy[v]
            assert any(t in c.green for t in w.succ(v, x))
    for v in sorted(c.green, key=str):
        # re-root the world at v and check the π-plan solves from there
        wv = w.replace(initial=[v])
        cv = Closure(c.graph, c.policy, c.green, c.red, True)
        p = policy_plan(wv, cv, goal)
        r = solves(wv, goal, p, goal & c.green)
        assert r.ok, (v, r)
    if c.solvable:
        assert solves(w, goal, policy_plan(w, c, goal), goal & c.green).ok
        assert is_execution(c.graph, ())
        assert reached(c.graph, ()) == w.initial
