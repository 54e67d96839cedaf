"""``synth.inference.verify.verify`` (MODEL §4): its witnesses and its flags."""

from __future__ import annotations

from synth.files.io import load_problem
from synth.inference.verify import verify

from .conftest import WHEELCHAIR


def test_violations_carry_executions_with_allow_equal():
    problem = load_problem(WHEELCHAIR / "problem.json")
    v = verify(problem, problem.plan, allow_equal=True)
    assert v.failures == ("stipulations",)
    assert v.check.violations and all(x.executions for x in v.check.violations)


def test_no_witnesses_means_no_executions():
    problem = load_problem(WHEELCHAIR / "problem-quiet-yard.json")
    v = verify(problem, problem.world, witnesses=False)     # strict holds: a witness exists
    assert "stipulations" in v.failures and "strict" in v.witnesses
    assert v.check.violations and not any(x.executions for x in v.check.violations)
    assert v.check.outside_execution is None


def test_witnesses_name_each_condition():
    problem = load_problem(WHEELCHAIR / "problem.json")
    v = verify(problem, problem.world, plausible=True)
    assert set(v.witnesses) == {"strict", "plausible"}
    assert problem.world.types and v.witnesses["strict"]      # an execution beyond P
    w = verify(problem, problem.plan)
    assert "strict" in w.failures and "strict" not in w.witnesses


# ------------------------------------------- a hand-built world, every D over it
#
# W: w0 (act) -a-> g1, -b-> g2 (goal obs vertices), -c-> r (obs, no way on: red).
# P takes a.  h sends a and b to the same image m, so after m the observer knows
# {g1} when D takes a alone and {g1, g2} when D also takes b; the stipulation
# "not only(g1)" asks for that dilution.  For the D that takes the set A of
# actions from its start, derived by hand from MODEL §4:
#   cover (L(P) ∩ L(W) ⊆ L(D))           fails iff a ∉ A;
#   strict (L(D) ∩ L(W) ⊋ L(P) ∩ L(W))    fails iff A ⊆ {a};
#   plausible (L(D) ∩ L(W) ⊆ L(P*))      fails iff c ∈ A  (P* takes a or b);
#   stipulations                         fail iff a ∈ A and b ∉ A;
#   size                                 D has 1 vertex if A = ∅, else 2.

import itertools  # noqa: E402
import time  # noqa: E402

import pytest  # noqa: E402

from synth.deadline import Deadline  # noqa: E402
from synth.errors import Timeout  # noqa: E402
from synth.model.formula import parse  # noqa: E402
from synth.model.pgraph import ACT, OBS, PGraph  # noqa: E402
from synth.model.problem import Problem, Stipulation  # noqa: E402

_W = PGraph.build({"w0": ACT, "g1": OBS, "g2": OBS, "r": OBS}, ["w0"],
                  [("w0", "g1", "a"), ("w0", "g2", "b"), ("w0", "r", "c")])


def _d(*actions: str) -> PGraph:
    if not actions:
        return PGraph.build({"d0": ACT}, ["d0"], [])
    return PGraph.build({"d0": ACT, "d1": OBS}, ["d0"], [("d0", "d1", list(actions))])


def _stipulations(*texts: str) -> tuple:
    return tuple(Stipulation(t, parse(t)) for t in texts)


_PROBLEM = Problem(_W, frozenset({"g1", "g2"}), _d("a"), frozenset({"d1"}),
                   disclosure={"a": "m", "b": "m"}, stipulations=_stipulations("not only(g1)"))


def _expected(A: set, plausible: bool, allow_equal: bool, max_states) -> tuple:
    failures = []
    if "a" not in A:
        failures.append("cover")
    if not allow_equal and A <= {"a"}:
        failures.append("strict")
    if plausible and "c" in A:
        failures.append("plausible")
    if "a" in A and "b" not in A:
        failures.append("stipulations")
    if max_states is not None and (2 if A else 1) > max_states:
        failures.append("size")
    return tuple(failures)


_SUBSETS = [A for n in range(4) for A in itertools.combinations("abc", n)]


@pytest.mark.parametrize("A", _SUBSETS, ids=lambda A: "".join(A) or "none")
@pytest.mark.parametrize("plausible,allow_equal", [(False, False), (True, False), (False, True)])
@pytest.mark.parametrize("max_states", [None, 1, 2])
def test_every_d_over_a_hand_built_world(A, plausible, allow_equal, max_states):
    v = verify(_PROBLEM, _d(*A), plausible=plausible, allow_equal=allow_equal,
               max_states=max_states)
    want = _expected(set(A), plausible, allow_equal, max_states)
    assert v.failures == want
    assert v.ok is (want == ())
    assert v.check.ok is ("stipulations" not in want)


@pytest.mark.parametrize("A,plausible,witnesses", [
    (("a", "b"), False, {"strict": ("b",)}),                        # passes everything
    (("a", "b"), True, {"strict": ("b",)}),
    (("b",), False, {"cover": ("a",), "strict": ("b",)}),           # misses P's a
    (("c",), True, {"cover": ("a",), "strict": ("c",), "plausible": ("c",)}),
    (("a", "c"), True, {"strict": ("c",), "plausible": ("c",)}),    # c leads to red r
    (("a",), True, {}),                                             # D = P: nothing beyond P
])
def test_witnesses_of_the_hand_built_world(A, plausible, witnesses):
    assert verify(_PROBLEM, _d(*A), plausible=plausible).witnesses == witnesses


def test_the_default_is_not_plausible():
    """c leads nowhere good, yet without ``plausible`` D may show it."""
    v = verify(_PROBLEM, _d("a", "b", "c"))
    assert (v.ok, v.failures) == (True, ())
    assert verify(_PROBLEM, _d("a", "b", "c"), plausible=True).failures == ("plausible",)


def test_stipulation_failure_names_the_stream_and_estimate():
    v = verify(_PROBLEM, _d("a"), allow_equal=True)
    assert (v.ok, v.failures) == (False, ("stipulations",))
    assert [(x.stream, sorted(x.estimate)) for x in v.check.violations] == [(("m",), ["g1"])]


def test_unsolvable_world_makes_every_d_implausible():
    """No goal: P* is empty, so no D is plausible; its witness is the empty execution."""
    v = verify(_PROBLEM.with_(goal=frozenset()), _d("a", "b"), plausible=True)
    assert (v.ok, v.failures) == (False, ("plausible",))
    assert v.witnesses == {"strict": ("b",), "plausible": ()}


def test_first_stops_at_the_first_failing_observer_states():
    """Two failing observer states: the start ({w0}) and after m ({g1})."""
    problem = _PROBLEM.with_(stipulations=_stipulations("not only(g1)", "not only(w0)"))
    whole = verify(problem, _d("a"), allow_equal=True)
    cut = verify(problem, _d("a"), allow_equal=True, first=1)
    assert [x.stream for x in whole.check.violations] == [(), ("m",)]
    assert [x.stream for x in cut.check.violations] == [()]
    assert whole.failures == cut.failures == ("stipulations",)


def test_a_deadline_passed_stops_the_check():
    with pytest.raises(Timeout):
        verify(_PROBLEM, _d("a", "b"), deadline=Deadline(time.monotonic() - 1))


# ---------------------------------------------------------------- trim_to_world

from hypothesis import given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from synth.files.io import pgraph_to_json  # noqa: E402
from synth.inference.verify import trim_to_world  # noqa: E402
from synth.model.ops import product, trim  # noqa: E402
from synth.model.pgraph import ACT, OBS, PGraph  # noqa: E402

from .strategies import all_words, pgraphs  # noqa: E402


def _by_product(W: PGraph, D: PGraph) -> PGraph:
    """trim_to_world's definition: D's part that the trimmed product W ⊗ D uses."""
    joint = trim(product(W, D))
    used_vertices = {d for (_, d) in joint.vertices}
    used: dict = {}
    for e in joint.edges:
        (_, d), (_, d2) = e.source, e.target
        used.setdefault((d, d2), set()).update(e.labels)
    types = {d: D.types[d] for d in D.vertices if d in used_vertices}
    return PGraph.build(types, [d for d in D.initial if d in used_vertices],
                        [(d, d2, sorted(ls)) for (d, d2), ls in used.items()])


@settings(max_examples=300, deadline=None)
@given(st.sampled_from((ACT, OBS)).flatmap(
    lambda t: st.tuples(pgraphs(initial_type=t, actions=("a", "b", "c")),
                        pgraphs(initial_type=t, actions=("a", "b", "c")))))
def test_trim_to_world_is_the_part_of_d_the_product_uses(graphs):
    W, D = graphs
    got = trim_to_world(W, D)
    assert pgraph_to_json(got) == pgraph_to_json(_by_product(W, D))
    # and the law it stands for: L(D') ∩ L(W) = L(D) ∩ L(W), up to length 4
    from synth.model.ops import is_execution
    for word in all_words(sorted(W.events | D.events), 4):
        assert (is_execution(W, word) and is_execution(D, word)) == \
            (is_execution(W, word) and is_execution(got, word))


def test_trim_to_world_refuses_initial_vertices_of_different_types():
    import pytest

    from synth.errors import InputError
    W = PGraph.build({"w": ACT, "v": OBS}, ["w"], [("w", "v", "a")])
    D = PGraph.build({"d": OBS, "e": ACT}, ["d"], [("d", "e", "x")])
    with pytest.raises(InputError, match="initial"):
        trim_to_world(W, D)
    assert pgraph_to_json(trim_to_world(W, W)) == pgraph_to_json(W)
