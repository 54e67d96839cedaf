"""Observers, estimates and ``check`` (MODEL §3, §7).

The oracle enumerates every execution of L(W) ∩ L(D) on acyclic worlds and
computes each observer state with ``ops.reached`` on the observer's filter
(h⟨W ⊗ D⟩, h⟨W⟩ or an explicit one): no code shared with ``observers``.
"""

from __future__ import annotations

from synth.deadline import Deadline

import random
from collections import Counter

import pytest
from hypothesis import given, settings, strategies as st

from synth.model.formula import parse
from synth.files.io import divulged_from_spec, load_problem
from synth.inference.observers import check, executions_behind, observer_states
from synth.model.ops import image, product, reached
from synth.model.pgraph import ACT, OBS, Filter, PGraph
from synth.errors import InputError
from synth.model.problem import DIVULGED, EXECUTED, PERFECT, WORLD, Problem, Stipulation
from tests.strategies import pgraphs

from .conftest import WHEELCHAIR


# -- MODEL §7's table --------------------------------------------------------

@pytest.mark.parametrize("problem, divulged, ok", [
    ("problem.json", ["plan"], False),
    ("problem.json", ["closure"], True),
    ("problem.json", ["world"], True),
    ("problem-quiet-yard.json", ["plan"], False),
    ("problem-quiet-yard.json", ["closure"], False),
    ("problem-quiet-yard.json", ["world"], False),
    ("problem-quiet-yard.json", ["plan", str(WHEELCHAIR / "decoy-quiet-yard.json")], True),
])
def test_wheelchair_table(problem, divulged, ok):
    prob = load_problem(WHEELCHAIR / problem)
    D = divulged_from_spec(prob, divulged)
    assert check(prob, D).ok is ok


def test_plan_reveals_the_guest_room():
    prob = load_problem(WHEELCHAIR / "problem.json")
    res = check(prob, prob.plan)
    texts = {v.stipulation.text for v in res.violations}
    assert texts == {"not only(guest_M)", "not only(guest_S)"}
    v = next(v for v in res.violations if v.stipulation.text == "not only(guest_M)")
    # checking M and seeing it occupied tells the guest is in M
    assert v.stream == ("act", "occ")
    assert v.estimate == frozenset({"at_L_M"})
    assert v.executions == (("check_M", "occ"),)


def test_quiet_yard_closure_violates_the_yard_stipulation():
    prob = load_problem(WHEELCHAIR / "problem-quiet-yard.json")
    res = check(prob, divulged_from_spec(prob, ["closure"]))
    assert {v.stipulation.text for v in res.violations} == {"any(yard) -> only(yard)"}
    for v in res.violations:
        assert v.estimate & prob.groups["yard"] and not v.estimate <= prob.groups["yard"]


def test_a_check_past_its_deadline_stops_with_timeout(monkeypatch):
    """The search over stream states (exponential when h merges events) honours a
    deadline: past it, Timeout; before it, the same result as without one."""
    import time
    from synth.errors import Timeout
    import synth.deadline as deadline_mod
    from synth.inference import streams
    from synth.inference.verify import verify
    prob = load_problem(WHEELCHAIR / "problem-quiet-yard.json")
    D = divulged_from_spec(prob, ["world"])
    assert check(prob, D, deadline=Deadline(time.monotonic() + 600)) == check(prob, D)
    for run in (lambda dl: check(prob, D, deadline=dl), lambda dl: verify(prob, D, deadline=dl)):
        with pytest.raises(Timeout, match="checking a D"):
            run(Deadline(time.monotonic() - 1))
    # the clock is read every few observer states: a deadline passed during the search
    assert len(observer_states(prob, D)) > 8
    monkeypatch.setattr(streams, "_CLOCK_EVERY", 4)
    ticks = iter(range(10 ** 6))
    monkeypatch.setattr(deadline_mod.time, "monotonic", lambda: next(ticks))  # Deadline's clock
    with pytest.raises(Timeout, match=r"\(8 observer states so far\)"):
        check(prob, D, deadline=Deadline(1.5))


def test_a_check_may_stop_at_the_first_failing_states():
    """``first=k`` (perfect observer): the same verdict; a D that passes is searched
    whole; one that fails gets at least min(k, all) failing observer states, each a
    failing state of the full check, and in scope ``divulged`` exactly the first k
    breadth first (the streams the size search cuts).  Other observers, and
    ``later`` stipulations, ignore ``first``."""
    from tests.test_general_plans import general_problem
    from tests.test_synthesis import _as_pgraph, all_small_d, tiny_problem

    def failing(result):
        return list(dict.fromkeys(v.stream for v in result.violations))
    seen = Counter()
    for seed in range(40):
        scope = (DIVULGED, EXECUTED)[seed % 2]
        problem = tiny_problem(seed, PERFECT, scope)
        for raw in list(all_small_d(problem) or ())[:: 97][:12]:
            types, delta = raw
            D = _as_pgraph(types, [(d, e, d2) for (d, e), d2 in delta.items()])
            full = check(problem, D, witnesses=False)
            for k in (1, 2, 4):
                part = check(problem, D, witnesses=False, first=k)
                assert part.ok == full.ok
                if full.ok:
                    assert part == full
                    seen["passes"] += 1
                    continue
                got, every = failing(part), failing(full)
                assert set(got) <= set(every) and len(got) >= min(k, len(every))
                if scope == DIVULGED:
                    assert got[:k] == every[:k]
                else:
                    seen["executed"] += 1
                if len(part.observer_states) < len(full.observer_states):
                    assert len({v.state for v in part.violations}) == k   # stopped at the k-th
                    seen["stopped early"] += 1
                    seen[f"stopped early at {k}"] += 1
        other = problem.with_(observer=WORLD)
        D = divulged_from_spec(other, ["world"])
        assert check(other, D, first=1) == check(other, D)
        seen["ignored"] += 1
    assert seen["passes"] >= 20 and seen["stopped early"] >= 10 and seen["executed"] >= 20, seen
    assert seen["stopped early at 1"] >= 3 and seen["stopped early at 2"] >= 3, seen
    hind = general_problem(3, PERFECT, DIVULGED, later=True)
    D = divulged_from_spec(hind, ["world"])
    assert check(hind, D, first=1) == check(hind, D)


def test_json_shape():
    prob = load_problem(WHEELCHAIR / "problem.json")
    js = check(prob, prob.plan).to_json()
    assert js["ok"] is False
    assert {"stipulation", "stream", "estimate", "executions", "state"} <= set(js["violations"][0])
    assert all({"state", "estimate", "stream", "checked"} <= set(o) for o in js["observer_states"])


def test_outside_the_filter_is_reported():
    # a filter that only knows the image 'a': the stream 'a x' leaves L(I)
    W = PGraph.build({"w0": ACT, "w1": OBS, "w2": ACT}, ["w0"], [("w0", "w1", "a"), ("w1", "w2", "x")])
    I = Filter.build(["i0", "i1"], ["i0"], [("i0", "i1", "a")])
    prob = Problem(W, frozenset({"w2"}), W, frozenset({"w2"}), observer=I,
                   stipulations=(Stipulation("false", parse("false")),))
    res = check(prob, W)
    assert res.outside == ("a", "x")
    assert res.outside_execution == ("a", "x")
    # the states inside the model are still checked (and 'false' fails there)
    assert len(res.violations) == 2


def test_unknown_divulged_spec_is_a_file_error(tmp_path):
    prob = load_problem(WHEELCHAIR / "problem.json")
    from synth.errors import InputError
    with pytest.raises(InputError):
        divulged_from_spec(prob, [str(tmp_path / "nope.json")])
    with pytest.raises(InputError):
        divulged_from_spec(prob, [])


# -- brute force oracle --------------------------------------------------------

def _executions(G: PGraph, max_len: int):
    """Every execution of an acyclic p-graph (ε included)."""
    out = [()]
    frontier = [((), frozenset(G.initial))]
    for _ in range(max_len):
        nxt = []
        for word, vs in frontier:
            for x in sorted({x for v in vs for x in G.out(v)}):
                vs2 = frozenset(t for v in vs for t in G.succ(v, x))
                if vs2:
                    nxt.append((word + (x,), vs2))
        out.extend(w for w, _ in nxt)
        frontier = nxt
    return out


def _oracle(prob: Problem, D: PGraph, observer, scope):
    """{B: estimate} and the set of checked B, by enumeration."""
    W, P = prob.world, prob.plan
    h = dict(prob.disclosure)
    if observer == PERFECT:
        I = image(product(W, D), h)
    elif observer == WORLD:
        I = image(W, h)
    else:
        I = observer
    WD = product(W, D)
    est: dict = {}
    checked = set()
    n = len(W.vertices) + 1
    p_streams = {tuple(h.get(e, e) for e in s) for s in _executions(product(W, P), n)}
    for s in _executions(WD, n):
        x = tuple(h.get(e, e) for e in s)
        B = reached(I, x)
        if not B:
            continue
        est.setdefault(B, set()).update(reached(W, s))
        if scope == DIVULGED or x in p_streams:
            checked.add(B)
    return {B: frozenset(e) for B, e in est.items()}, checked


def _random_filter(rng: random.Random, alphabet) -> Filter:
    n = rng.randint(1, 3)
    vs = [f"i{k}" for k in range(n)]
    edges = [(a, rng.choice(vs), x) for a in vs for x in alphabet if rng.random() < 0.7]
    return Filter.build(vs, ["i0"], edges, alphabet=alphabet)


@settings(max_examples=60, deadline=None)
@given(W=pgraphs(max_vertices=6, state_determined=True, acyclic=True, initial_type=ACT),
       D=pgraphs(max_vertices=4, acyclic=True, initial_type=ACT),
       kind=st.sampled_from([PERFECT, WORLD, "filter"]),
       scope=st.sampled_from([DIVULGED, EXECUTED]),
       merge=st.booleans(), seed=st.integers(0, 10_000))
def test_estimates_match_enumeration(W, D, kind, scope, merge, seed):
    rng = random.Random(seed)
    h = {"b": "a", "y": "x"} if merge else {}
    images = sorted({h.get(e, e) for e in ("a", "b", "x", "y")})
    observer = _random_filter(rng, images) if kind == "filter" else kind
    prob = Problem(W, frozenset(), D, frozenset(), disclosure=h, observer=observer, scope=scope)
    expected, checked = _oracle(prob, D, observer, scope)
    got = observer_states(prob, D)
    assert {o.state: o.estimate for o in got} == expected
    assert {o.state for o in got if o.checked} == checked
    for o in got:   # the shortest stream reaches the state
        x = o.stream
        execs = executions_behind(prob, D, x, limit=1000)
        assert execs, "a stream of an observer state has executions behind it"
        for s in execs:
            assert tuple(h.get(e, e) for e in s) == x
            assert reached(W, s) and reached(D, s)


@settings(max_examples=40, deadline=None)
@given(W=pgraphs(max_vertices=6, state_determined=True, acyclic=True, initial_type=ACT),
       names=st.lists(st.sampled_from([f"v{i}" for i in range(6)]), min_size=1, max_size=3))
def test_violations_are_exactly_the_failing_estimates(W, names):
    names = [n for n in names if n in W.types] or [W.vertices[0]]
    text = f"not only({{{', '.join(names)}}})"
    prob = Problem(W, frozenset(), W, frozenset(), stipulations=(Stipulation(text, parse(text)),))
    res = check(prob, W)
    bad = {o.state for o in res.observer_states if o.estimate <= set(names)}
    assert {v.state for v in res.violations} == bad
    assert res.ok is (not bad)


# -- overrides, JSON and divulged plans ------------------------------------------

def test_check_json_in_full():
    prob = load_problem(WHEELCHAIR / "problem.json")
    res = check(prob, prob.plan)
    js = res.to_json()
    assert set(js) == {"ok", "observer", "scope", "observer_states", "violations", "outside"}
    assert (js["ok"], js["observer"], js["scope"], js["outside"]) == (False, "perfect",
                                                                     "divulged", None)
    names = {v: v for v in prob.plan.vertices}
    for o, j in zip(res.observer_states, js["observer_states"]):
        assert j == {"state": sorted(([str(w), names[d]] for w, d in o.state), key=str),
                     "estimate": sorted(map(str, o.estimate)), "stream": list(o.stream),
                     "checked": o.checked}
    for v, j in zip(res.violations, js["violations"]):
        assert j == {"stipulation": v.stipulation.text,
                     "state": sorted(([str(w), str(d)] for w, d in v.state), key=str),
                     "stream": list(v.stream), "estimate": sorted(map(str, v.estimate)),
                     "executions": [list(s) for s in v.executions], "earlier_stream": None}


def _filter_problem():
    W = PGraph.build({"w0": ACT, "w1": OBS, "w2": ACT}, ["w0"], [("w0", "w1", "a"),
                                                              ("w1", "w2", "x")])
    I = Filter.build(["i0", "i1"], ["i0"], [("i0", "i1", "a")])
    return W, Problem(W, frozenset({"w2"}), W, frozenset({"w2"}), observer=I,
                      stipulations=(Stipulation("not w1", parse("not w1")),))


def test_check_json_names_the_filter_and_the_outside_stream():
    W, prob = _filter_problem()
    js = check(prob, W).to_json()
    assert js["observer"] == "filter" and js["outside"] == ["a", "x"]
    assert [o["state"] for o in js["observer_states"]] == [["i0"], ["i1"]]
    assert check(prob, W, observer=WORLD).to_json()["observer"] == "world"


def test_check_overrides_observer_and_scope():
    W, prob = _filter_problem()
    perfect = check(prob, W, observer=PERFECT)
    assert [o.state for o in perfect.observer_states] == [
        frozenset({("w0", "w0")}), frozenset({("w1", "w1")}), frozenset({("w2", "w2")})]
    assert perfect.outside is None and perfect.observer == "perfect"
    world = check(prob, W, observer=WORLD)
    assert [o.state for o in world.observer_states] == [frozenset({"w0"}), frozenset({"w1"}),
                                                        frozenset({"w2"})]
    assert [o.stream for o in world.observer_states] == [(), ("a",), ("a", "x")]
    assert [o.stream for o in world.observer_states] == \
        [o.stream for o in observer_states(prob, W, observer=WORLD)]
    # scope executed with a plan that stops at once: only the start is checked
    stop = prob.with_(plan=PGraph.build({"p": ACT}, ["p"], []), observer=PERFECT)
    assert [o.checked for o in check(stop, W, scope=EXECUTED).observer_states] == \
        [True, False, False]
    assert [o.checked for o in observer_states(stop, W, scope=EXECUTED)] == [True, False, False]
    assert check(stop, W, scope=EXECUTED).scope == "executed"
    assert check(stop, W).ok is False and check(stop, W, scope=EXECUTED).ok is True


def test_check_without_witnesses():
    prob = load_problem(WHEELCHAIR / "problem.json")
    res = check(prob, prob.plan, witnesses=False)
    assert res.violations and all(v.executions == () for v in res.violations)
    W, fprob = _filter_problem()
    assert check(fprob, W, witnesses=False).outside_execution is None


def test_executions_behind_an_unknown_image():
    prob = load_problem(WHEELCHAIR / "problem.json")
    assert executions_behind(prob, prob.plan, ("no such image",)) == ()
    assert executions_behind(prob, prob.plan, ("act", "no such image")) == ()
    assert executions_behind(prob, prob.plan, ()) == ((),)


def test_divulged_from_spec(tmp_path):
    prob = load_problem(WHEELCHAIR / "problem.json")
    assert divulged_from_spec(prob, ["plan"]) is prob.plan
    assert divulged_from_spec(prob, ["world"]) is prob.world
    from synth.model.closure import closure
    from synth.model.ops import compare
    c = divulged_from_spec(prob, ["closure"])
    assert compare(c, closure(prob.world, prob.goal).graph).relation == "equal"
    both = divulged_from_spec(prob, ["plan", "world"])
    assert len(both.vertices) == len(prob.plan.vertices) + len(prob.world.vertices)
    # a file name is read relative to the current directory, else to base_dir
    d = divulged_from_spec(prob, ["plan.json"], base_dir=WHEELCHAIR)
    assert compare(d, prob.plan).relation == "equal"
    d = divulged_from_spec(prob, [str(WHEELCHAIR / "plan.json")], base_dir=tmp_path)
    assert compare(d, prob.plan).relation == "equal"
    with pytest.raises(InputError) as info:
        divulged_from_spec(prob, ["plan.json"], base_dir=tmp_path)
    stuck = prob.with_(goal=frozenset())
    with pytest.raises(InputError) as info:
        divulged_from_spec(stuck, ["closure"])
    assert info.value.key == "--divulged" and info.value.value == "closure"
    with pytest.raises(InputError) as info:
        divulged_from_spec(prob, [])
    assert info.value.key == "--divulged" and info.value.value == []
