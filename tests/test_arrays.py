"""The array representation and the array algorithms agree with the reference (MODEL §1–2).

``ArrayPGraph(arrays_of(G))`` is G again, field by field; the closure of an
ArrayPGraph (:func:`synth.model.fast_ops.closure_colours`, numpy frontiers
and the small-frontier loop) equals the reference closure of the same world:
colours, policy π and P*.
"""

from __future__ import annotations

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import synth.model.fast_ops as fast_ops
from synth.model.arrays import ArrayPGraph, arrays_of, edge_count
from synth.model.closure import closure
from synth.model.ops import is_state_determined, state_determined_witness
from synth.model.pgraph import ACT, OBS, PGraph

from tests.strategies import pgraphs

SETTINGS = settings(max_examples=150, deadline=None,
                    suppress_health_check=[HealthCheck.too_slow])


def same_graph(a: PGraph, b: PGraph) -> None:
    assert a.vertices == b.vertices
    assert dict(a.types) == dict(b.types)
    assert a.initial == b.initial
    assert a.edges == b.edges
    assert a.actions == b.actions and a.observations == b.observations
    assert dict(a.groups) == dict(b.groups)


@st.composite
def grouped(draw):
    g = draw(pgraphs(max_vertices=8, actions=("a", "b", "c"), observations=("x", "y")))
    groups = {f"g{i}": draw(st.sets(st.sampled_from(g.vertices), max_size=3)) for i in range(2)}
    return g.replace(groups=groups)


@SETTINGS
@given(grouped())
def test_array_pgraph_is_the_graph(g):
    h = ArrayPGraph(arrays_of(g))
    assert edge_count(h) == len(g.edges)
    same_graph(h, g)
    assert state_determined_witness(h) == state_determined_witness(g)


@st.composite
def worlds(draw):
    w = draw(pgraphs(min_vertices=2, max_vertices=24, actions=("a", "b", "c"),
                     observations=("x", "y", "z"), state_determined=True))
    goal = frozenset(draw(st.sets(st.sampled_from(w.vertices), max_size=4)))
    return w, goal


@pytest.mark.parametrize("small", [0, 3, 10 ** 9])
@SETTINGS
@given(worlds())
def test_closure_on_arrays_is_the_closure(small, world):
    w, goal = world
    assert is_state_determined(w)
    kept = fast_ops._SMALL
    fast_ops._SMALL = small          # 0: numpy for every frontier; 10**9: the list loop
    try:
        fast = closure(ArrayPGraph(arrays_of(w)), goal)
    finally:
        fast_ops._SMALL = kept
    ref = closure(w, goal)
    assert fast.green == ref.green and fast.red == ref.red
    assert dict(fast.policy) == dict(ref.policy)
    assert fast.solvable == ref.solvable
    if ref.graph is None:
        assert fast.graph is None
    else:
        same_graph(fast.graph, ref.graph)


def test_closure_on_arrays_names_a_bad_goal():
    w = PGraph.build({"s": ACT, "o": OBS}, ["s"], [("s", "o", "go")])
    with pytest.raises(Exception) as fast:
        closure(ArrayPGraph(arrays_of(w)), ["nope"])
    with pytest.raises(Exception) as ref:
        closure(w, ["nope"])
    assert str(fast.value) == str(ref.value)


@SETTINGS
@given(pgraphs(max_vertices=9, actions=("a", "b", "c"), observations=("x", "y")))
def test_sde_on_arrays_is_the_sde(g):
    from synth.model.ops import sde
    same_graph(sde(ArrayPGraph(arrays_of(g))), sde(g))


@SETTINGS
@given(pgraphs(max_vertices=9, actions=("a", "b"), observations=("x", "y"), state_determined=True,
               initial_type=ACT),
       pgraphs(max_vertices=9, actions=("a", "c"), observations=("x", "z"), state_determined=True,
               initial_type=ACT))
def test_product_on_arrays_is_the_product(g, h):
    from synth.model.ops import product
    same_graph(product(ArrayPGraph(arrays_of(g)), ArrayPGraph(arrays_of(h))), product(g, h))


@SETTINGS
@given(pgraphs(max_vertices=8, actions=("a", "b", "c"), observations=("x", "y")))
def test_array_adjacency_is_the_adjacency(g):
    h = ArrayPGraph(arrays_of(g))
    assert h._out == g._out          # dict equality: the same targets, in the same order
    for v in g.vertices:
        assert {x: list(ts) for x, ts in h.out(v).items()} == \
            {x: list(ts) for x, ts in g.out(v).items()}


@SETTINGS
@given(pgraphs(max_vertices=8, actions=("a", "b", "c"), observations=("x", "y"),
               state_determined=True))
def test_array_rows_keep_the_label_order(g):
    """Rows list their labels in the reference's order, which the encodings' numbering
    follows: edges in order of first mention (within one edge the reference's order is
    a frozenset's, which the hash seed decides)."""
    def blocks(row):
        out = []
        for x, ts in row.items():
            if out and out[-1][0] == ts:
                out[-1][1].add(x)
            else:
                out.append((ts, {x}))
        return out

    h = ArrayPGraph(arrays_of(g))
    for v in g.vertices:
        assert blocks(h.out(v)) == blocks(g.out(v))


def test_repr_counts_vertices_and_distinct_edges():
    """s -go, wait-> o -ok-> g: three vertices, two edges (go and wait share s → o)."""
    g = PGraph.build({"s": ACT, "o": OBS, "g": ACT}, ["s"],
                     [("s", "o", ["go", "wait"]), ("o", "g", "ok")])
    h = ArrayPGraph(arrays_of(g))
    assert repr(h) == "PGraph(3 vertices, 2 edges, initial=['s'])"
    assert edge_count(h) == edge_count(g) == 2


@SETTINGS
@given(grouped())
def test_initial_type_is_read_off_the_arrays(g):
    h = ArrayPGraph(arrays_of(g))
    assert h.initial_type == g.initial_type
    assert "types" not in h.__dict__          # without building the type map


def test_product_arrays_pair_a_vertex_with_several():
    """A one-step cycle against a two-step one: each vertex of the first pairs with two of
    the second, so pairs beyond a vertex's first are numbered too (in the reference's
    order)."""
    from synth.model.ops import product
    g = PGraph.build({"a": ACT, "o": OBS}, ["a"], [("a", "o", "x"), ("o", "a", "y")])
    h = PGraph.build({"a1": ACT, "o1": OBS, "a2": ACT, "o2": OBS, "a3": ACT, "o3": OBS},
                     ["a1"], [("a1", "o1", "x"), ("o1", "a2", "y"), ("a2", "o2", "x"),
                              ("o2", "a3", "y"), ("a3", "o3", "x"), ("o3", "a1", "y")])
    for G, H in ((g, h), (h, g)):
        fast = product(ArrayPGraph(arrays_of(G)), ArrayPGraph(arrays_of(H)))
        same_graph(fast, product(G, H))
        assert isinstance(fast, ArrayPGraph) and len(fast.vertices) == 6
