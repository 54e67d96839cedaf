"""``union`` and ``compare`` on arrays are the reference's (MODEL §1).

The union of p-graphs, one or more of them array-backed
(:func:`synth.model.fast_union.union_arrays`), is the reference union field
by field, its language the union of the languages, and it refuses what the
reference refuses with the same message.  ``compare`` of two plainly
state-determined p-graphs, one array-backed
(:func:`synth.model.fast_inclusion.both_witnesses`), gives the reference's
relation and witnesses; each witness is a shortest word of the one language
not in the other (checked by enumerating the bounded languages).
"""

from __future__ import annotations

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from synth.errors import InputError
from synth.model.arrays import ArrayPGraph, arrays_of
from synth.model.ops import compare, is_execution, union
from synth.model.pgraph import ACT, OBS, PGraph

from tests.strategies import language, pgraphs
import tests.test_arrays_cli as arrays_cli
from tests.test_arrays import same_graph

SETTINGS = settings(max_examples=150, deadline=None,
                    suppress_health_check=[HealthCheck.too_slow])


def backed(g: PGraph) -> ArrayPGraph:
    return ArrayPGraph(arrays_of(g))


@st.composite
def operands(draw):
    """1–3 p-graphs of one initial type, with groups, label sets that may differ."""
    k = draw(st.integers(1, 3))
    out = []
    for i in range(k):
        labels = draw(st.sampled_from([dict(actions=("a", "b"), observations=("x", "y")),
                                       dict(actions=("c",), observations=("z",))]))
        g = draw(pgraphs(max_vertices=6, initial_type=ACT, **labels))
        groups = {f"g{j}": draw(st.sets(st.sampled_from(g.vertices), max_size=2))
                  for j in range(draw(st.integers(0, 2)))}
        out.append(g.replace(groups=groups))
    return out


@SETTINGS
@given(operands(), st.data())
def test_union_on_arrays_is_the_union(graphs, data):
    arrays = [backed(g) if data.draw(st.booleans()) or i == 0 else g
              for i, g in enumerate(graphs)]
    fast = union(*arrays)
    assert isinstance(fast, ArrayPGraph)
    same_graph(fast, union(*graphs))
    alphabet = frozenset().union(*(g.alphabet for g in graphs))
    assert language(fast, 4, alphabet) == frozenset().union(
        *(language(g, 4, alphabet) for g in graphs))


def test_union_refuses_what_the_reference_refuses():
    g = PGraph.build({"a": ACT, "o": OBS}, ["a"], [("a", "o", "go")])
    h = PGraph.build({"o": OBS, "a": ACT}, ["o"], [("o", "a", "ok")])
    k = PGraph.build({"o": OBS, "a": ACT}, ["a"], [("a", "o", "ok")], observations=["go"])
    for bad in ((g, h), (g, k)):
        with pytest.raises(InputError) as ref:
            union(*bad)
        with pytest.raises(InputError) as fast:
            union(backed(bad[0]), backed(bad[1]))
        assert str(fast.value) == str(ref.value)


def test_union_of_one_graph_without_edges():
    g = PGraph.build({"a": ACT, "b": ACT}, ["a", "b"], [])
    fast = union(backed(g))
    same_graph(fast, union(g))
    assert fast.initial == {(0, "a"), (0, "b")}


@st.composite
def pairs(draw):
    labels = dict(actions=("a", "b", "c"), observations=("x", "y"))
    g = draw(pgraphs(max_vertices=8, state_determined=True, initial_type=ACT, **labels))
    kind = draw(st.sampled_from(["free", "inside", "same", "disjoint"]))
    if kind == "free":
        h = draw(pgraphs(max_vertices=8, state_determined=True, initial_type=ACT, **labels))
    elif kind == "disjoint":
        h = draw(pgraphs(max_vertices=4, state_determined=True, initial_type=ACT,
                         actions=("d",), observations=("w",)))
    else:
        keep = [(e.source, e.target, x) for e in g.edges for x in sorted(e.labels)
                if kind == "same" or draw(st.integers(0, 3))]
        h = PGraph.build(dict(g.types), g.initial, keep, actions=g.actions,
                         observations=g.observations)
    return g, h


def check_witness(word, A, B) -> None:
    """``word`` is in L(A) \\ L(B) and no shorter word is."""
    assert is_execution(A, word) and not is_execution(B, word)
    alphabet = A.alphabet | B.alphabet
    shorter = language(A, len(word) - 1, alphabet) - language(B, len(word) - 1, alphabet)
    assert not shorter


@SETTINGS
@given(pairs(), st.sampled_from(["both", "first", "second"]))
def test_compare_on_arrays_is_the_reference(pair, which):
    g, h = pair
    A = backed(g) if which in ("both", "first") else g
    B = backed(h) if which in ("both", "second") else h
    fast = compare(A, B)
    assert fast == compare(g, h)
    if fast.a_not_b is not None:
        check_witness(fast.a_not_b, g, h)
    if fast.b_not_a is not None:
        check_witness(fast.b_not_a, h, g)
    assert (fast.relation in ("equal", "subset")) == (fast.a_not_b is None)


def test_compare_disjoint_labels_and_no_edges():
    g = PGraph.build({"a": ACT, "o": OBS}, ["a"], [("a", "o", "go")])
    h = PGraph.build({"b": ACT, "p": OBS}, ["b"], [("b", "p", "fly")])
    e = PGraph.build({"a": ACT}, ["a"], [])
    assert compare(backed(g), backed(h)) == compare(g, h)
    assert compare(backed(g), h).relation == "incomparable"
    assert compare(backed(e), backed(e)).relation == "equal"
    assert compare(backed(e), g) == compare(e, g)
    assert compare(backed(e), g).b_not_a == ("go",)


def test_compare_with_two_initial_vertices_uses_the_reference():
    """Two initial vertices: the reached sets of B are not single pairs; still the
    reference's answer."""
    g = PGraph.build({"a": ACT, "b": ACT, "o": OBS}, ["a", "b"],
                     [("a", "o", "go"), ("b", "o", "run")])
    h = PGraph.build({"a": ACT, "o": OBS}, ["a"], [("a", "o", "go")])
    assert compare(backed(g), backed(h)) == compare(g, h)
    assert compare(backed(h), backed(g)) == compare(h, g)


UNION_COMMANDS = [["union", "world.json", "plan.json", "nondet.json"],
                  ["union", "plan.json", "world.json", "--json", "-o", "OUT"],
                  ["check", "problem.json", "--divulged", "plan", "--divulged", "world",
                   "--json"],
                  ["check", "problem.json", "--divulged", "closure", "--divulged", "plan"],
                  ["compare", "nondet.json", "world.json", "--json"],
                  ["compare", "plan.json", "plan.json"]]


@pytest.mark.parametrize("seed", [3, 5])
def test_commands_answer_alike_with_and_without_arrays(tmp_path, monkeypatch, seed):
    """A union of divulged plans (``check`` with two ``--divulged``) is an array union
    too; every answer as with the reference reader."""
    arrays_cli.world_files(tmp_path, seed)
    monkeypatch.setattr(arrays_cli, "COMMANDS", UNION_COMMANDS)
    fast = arrays_cli.run_all(tmp_path, monkeypatch, 0)
    assert fast == arrays_cli.run_all(tmp_path, monkeypatch, 1 << 60)


def test_both_witnesses_refuses_graphs_that_are_not_state_determined():
    """``both_witnesses`` needs plainly state-determined graphs and says so."""
    from synth.model.fast_inclusion import both_witnesses
    two = arrays_of(PGraph.build({"s": ACT, "o": OBS, "t": OBS}, ["s"],
                                 [("s", "o", "a"), ("s", "t", "a")]))
    one = arrays_of(PGraph.build({"s": ACT, "o": OBS}, ["s"], [("s", "o", "a")]))
    assert both_witnesses(one, one) == (None, None)
    for A, B in ((two, one), (one, two)):
        with pytest.raises(ValueError, match="^both_witnesses needs two plainly "
                                             "state-determined graphs$"):
            both_witnesses(A, B)
