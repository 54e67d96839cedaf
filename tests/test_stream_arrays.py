"""The stream search on arrays agrees with the reference search (MODEL §3).

For the perfect observer and scope ``divulged``, W and D array-backed and
state-determined: the same observer states in the same order, estimates,
shortest streams and stream states as the reference search over the same
graphs as plain p-graphs; and ``check`` gives the same verdict and
violations.
"""

from __future__ import annotations

import pickle

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from synth.deadline import Deadline
from synth.errors import Timeout
from synth.inference.observers import check
from synth.inference.streams import materialise, stream_search
from synth.model.arrays import ArrayPGraph, arrays_of
from synth.model.formula import parse
from synth.model.pgraph import ACT, OBS, PGraph
from synth.model.problem import Problem, Stipulation

from tests.strategies import pgraphs

SETTINGS = settings(max_examples=150, deadline=None,
                    suppress_health_check=[HealthCheck.too_slow])


@st.composite
def problems(draw):
    W = draw(pgraphs(min_vertices=2, max_vertices=10, actions=("a", "b", "c"),
                     observations=("x", "y"), state_determined=True, initial_type=ACT))
    keep = [e for e in W.edges if draw(st.booleans())]
    D = W.replace(edges=keep, groups={})
    h = draw(st.sampled_from([{}, {"a": "ab", "b": "ab"}, {"x": "xy", "y": "xy"},
                              {"c": "a"}]))
    watched = sorted(draw(st.sets(st.sampled_from(W.vertices), min_size=1, max_size=3)))
    text = draw(st.sampled_from(["not only(watched)", "atmost(1, watched)",
                                 "any(watched) -> all(watched)"]))
    problem = Problem(world=W, goal=frozenset(), plan=D, terminal=frozenset(), disclosure=h,
                      observer="perfect", groups={"watched": frozenset(watched)},
                      stipulations=(Stipulation(text, parse(text)),))
    return problem, D


@SETTINGS
@given(problems())
def test_stream_search_on_arrays_is_the_search(case):
    problem, D = case
    fast_problem = problem.with_(world=ArrayPGraph(arrays_of(problem.world)))
    fast_D = ArrayPGraph(arrays_of(D))
    fast = stream_search(fast_problem, fast_D)
    ref = stream_search(problem, D)
    assert fast.order == ref.order
    assert fast.estimate == ref.estimate
    assert {b: materialise(n) for b, n in fast.stream.items()} == \
        {b: materialise(n) for b, n in ref.stream.items()}
    assert {b: materialise(n) for b, n in fast.checked_stream.items()} == \
        {b: materialise(n) for b, n in ref.checked_stream.items()}
    assert fast.outside == ref.outside
    assert [(m, materialise(n)) for m, n in fast.states] == \
        [(m, materialise(n)) for m, n in ref.states]
    a, b = check(fast_problem, fast_D), check(problem, D)
    assert a.ok == b.ok and a.to_json() == b.to_json()


@st.composite
def checks(draw):
    """A problem with one to three stipulations, and how to check it: the observer, the
    scope, witnesses or not, and ``first``."""
    problem, D = draw(problems())
    texts = draw(st.lists(st.sampled_from(["not only(watched)", "atmost(1, watched)",
                                           "any(watched) -> all(watched)", "all(watched)",
                                           "not a0", "true", "exactly(0, {a0, o1})"]),
                          min_size=1, max_size=3))
    problem = problem.with_(stipulations=tuple(Stipulation(t, parse(t)) for t in texts))
    how = dict(observer=draw(st.sampled_from(["perfect", "world"])),
               scope=draw(st.sampled_from(["divulged", "executed"])),
               witnesses=draw(st.booleans()), first=draw(st.sampled_from([None, 0, 1, 2, 5])))
    return problem, D, how


@SETTINGS
@given(checks())
def test_check_on_arrays_is_the_check(case):
    """``check`` on array-backed W and D (the single-pair search of
    synth.inference.pair_states, or the reference search where it does not apply) gives
    the reference's result: states, violations with their witnesses, JSON."""
    problem, D, how = case
    fast_problem = problem.with_(world=ArrayPGraph(arrays_of(problem.world)))
    fast = check(fast_problem, ArrayPGraph(arrays_of(D)), **how)
    ref = check(problem, D, **how)
    assert fast.ok == ref.ok
    assert tuple(fast.observer_states) == ref.observer_states
    assert [o.stream for o in fast.observer_states] == [o.stream for o in ref.observer_states]
    assert fast.violations == ref.violations
    assert fast.to_json() == ref.to_json()
    assert fast == ref
    again = pickle.loads(pickle.dumps(fast))        # as a child process sends it back
    assert again == ref and again.to_json() == ref.to_json()


def test_check_on_arrays_keeps_the_deadline():
    """Past its deadline, ``check`` on arrays ends in Timeout, as the search does."""
    W = ArrayPGraph(arrays_of(PGraph.build({"s": ACT, "o": OBS}, ["s"],
                                           [("s", "o", "go"), ("o", "s", "ok")])))
    text = "not only({s})"
    problem = Problem(world=W, goal=frozenset(), plan=W, terminal=frozenset(),
                      stipulations=(Stipulation(text, parse(text)),))
    assert not check(problem, W).ok
    with pytest.raises(Timeout):
        check(problem, W, deadline=Deadline(0.0))


# ------------------------------------------------ pair_states' parts, one by one

def _line(n: int) -> PGraph:
    """v0 -e0-> v1 -e1-> ... v(n-1), act and obs alternating, every label its own."""
    types = {f"v{i}": (ACT if i % 2 == 0 else OBS) for i in range(n)}
    return PGraph.build(types, ["v0"], [(f"v{i}", f"v{i + 1}", f"e{i}") for i in range(n - 1)])


def test_pair_search_runs_on_state_determined_arrays():
    """``pair_search`` gives the search for array-backed, state-determined W and D (None
    for plain graphs); its pairs are W ⊗ D's in breadth-first order."""
    from synth.inference.pair_states import pair_search
    W = _line(4)
    problem = Problem(world=ArrayPGraph(arrays_of(W)), goal=frozenset(), plan=W)
    assert pair_search(problem.with_(world=W), W) is None
    s = pair_search(problem, problem.world)
    assert s is not None and len(s) == 4
    assert s.parent.tolist() == [-1, 0, 1, 2]           # -1 for the start
    assert [s.state(t) for t in range(4)] == [frozenset({(f"v{i}", f"v{i}")})
                                              for i in range(4)]


def test_a_later_vertex_with_two_events_of_one_image_has_no_observer_pairs():
    """``observer_pairs`` (world observer): None when any vertex of W, not only the first
    in order, offers two events of one image, even when D takes only one of them."""
    from synth.inference.pair_states import observer_pairs, pair_search
    W = PGraph.build({"s": ACT, "o": OBS, "t": ACT, "u": OBS}, ["s"],
                     [("s", "o", "a"), ("o", "t", "x"), ("t", "u", "b"), ("t", "u", "c"),
                      ("u", "t", "y")])
    D = PGraph.build({"s": ACT, "o": OBS, "t": ACT, "u": OBS}, ["s"],
                     [("s", "o", "a"), ("o", "t", "x"), ("t", "u", "b"), ("u", "t", "y")])
    problem = Problem(world=ArrayPGraph(arrays_of(W)), goal=frozenset(), plan=D,
                      disclosure={"b": "bc", "c": "bc"})
    s = pair_search(problem, ArrayPGraph(arrays_of(D)))
    assert s is not None and observer_pairs(s, problem, perfect=True) is not None
    assert observer_pairs(s, problem, perfect=False) is None
    plain = problem.with_(disclosure={})
    assert observer_pairs(pair_search(plain, ArrayPGraph(arrays_of(D))), plain,
                          perfect=False) is not None


@pytest.mark.parametrize("names", [2, 3, 70])
def test_failing_is_the_formula_on_each_pair(names):
    """``failing`` against the formula evaluated on each pair's estimate {w}, for formulas
    naming several vertices (kinds made of bit masks, and of rows past 62 sets)."""
    from synth.inference.pair_states import failing, pair_search
    W = _line(72)
    problem = Problem(world=ArrayPGraph(arrays_of(W)), goal=frozenset(), plan=W)
    s = pair_search(problem, problem.world)
    texts = [" or ".join(f"v{i}" for i in range(0, 2 * names, 2)),
             f"not (v1 or v{names})", "any({v3, v5}) and not only(v5)"]
    stips = [Stipulation(t, parse(t)) for t in texts]
    tests = [(st_, (lambda E, f=st_.formula: f.evaluate(E))) for st_ in stips]
    out = failing(s, tests, {})
    for t in range(len(s)):
        (w,) = s.estimate(t)
        assert out[t].tolist() == [not f.formula.evaluate(frozenset({w})) for f in stips]
    assert out.any() and not out.all()


def test_lazy_and_deferred_are_their_values():
    """``Lazy`` slices, hashes and compares as the tuple of its items (never equal to a
    string or a number); ``Deferred`` iterates as the mapping it makes."""
    from synth.inference.pair_states import Deferred, Lazy
    lazy = Lazy(5, lambda i: i * i)
    assert lazy[1:4] == (1, 4, 9) and lazy[::-2] == (16, 4, 0)
    assert hash(lazy) == hash((0, 1, 4, 9, 16)) and lazy == [0, 1, 4, 9, 16]
    assert Lazy(0, str) != "" and (Lazy(1, str) == 3) is False
    d = Deferred(lambda: {"a": 1, "b": 2})
    assert list(d) == ["a", "b"] and dict(d) == {"a": 1, "b": 2}


def test_a_declined_pair_search_runs_once(monkeypatch):
    """Two events of one image at a pair: ``check`` asks ``pair_search`` once, and the
    search over stream states it falls back to gives the reference verdict."""
    import synth.inference.pair_states as pair_states
    W = PGraph.build({"s": ACT, "o": OBS, "p": OBS, "t": ACT}, ["s"],
                     [("s", "o", "a"), ("s", "p", "b"), ("o", "t", "x"), ("p", "t", "x")])
    stip = (Stipulation("not only(o)", parse("not only(o)")),)
    problem = Problem(world=W, goal=frozenset({"t"}), plan=W, stipulations=stip,
                      disclosure={"a": "ab", "b": "ab"})
    fast_W = ArrayPGraph(arrays_of(W))
    calls = []
    real = pair_states.pair_search
    monkeypatch.setattr(pair_states, "pair_search",
                        lambda *args: calls.append(1) or real(*args))
    fast = check(problem.with_(world=fast_W), fast_W)
    assert len(calls) == 1 and real(problem.with_(world=fast_W), fast_W) is None
    reference = check(problem, W)
    assert (fast.ok, fast.violations) == (reference.ok, reference.violations)
    assert [s.estimate for s in fast.observer_states] == \
        [s.estimate for s in reference.observer_states]
