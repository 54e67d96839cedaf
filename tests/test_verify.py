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
