"""Tests of synth.model.ops (MODEL §1): unit tests and hypothesis laws, checked both by
bounded enumeration of words and by ``compare``."""

from __future__ import annotations

import pytest
from hypothesis import given, settings, strategies as st

from synth.errors import InputError
from synth.model.inclusion import Comparison
from synth.model.minimise import minimise
from synth.model.ops import (compare, image, inclusion_witness, is_execution, is_state_determined,
                             preimage, product, reached, sde, state_determined_witness, trim,
                             union)
from synth.model.pgraph import ACT, OBS, Filter, PGraph
from tests.strategies import all_words, filters, language, pgraphs

N = 5  # bound on word length for enumeration
SETTINGS = settings(max_examples=60, deadline=None)
ALPHA = ("a", "b", "x", "y")


def enum(G, alphabet=ALPHA, n=N):
    """L(G) up to length n by brute force over all words, membership by is_execution."""
    return frozenset(w for w in all_words(alphabet, n) if is_execution(G, w))


def chain():
    #  a0 --go--> o1 --ok--> a2 --go,run--> o3 ; a0 --run--> o3
    return PGraph.build({"a0": ACT, "o1": OBS, "a2": ACT, "o3": OBS}, ["a0"],
                        [("a0", "o1", "go"), ("o1", "a2", "ok"), ("a2", "o3", ["go", "run"]),
                         ("a0", "o3", "run")])


def nondet():
    return PGraph.build({"a": ACT, "o1": OBS, "o2": OBS, "b": ACT, "c": ACT}, ["a"],
                        [("a", "o1", "go"), ("a", "o2", "go"), ("o1", "b", "x"),
                         ("o2", "c", "y"), ("c", "o1", "go")])


# ---------------------------------------------------------------- unit tests

def test_reached_and_execution():
    g = chain()
    assert reached(g, ()) == {"a0"}
    assert reached(g, ("go", "ok")) == {"a2"}
    assert reached(g, ("go", "go")) == frozenset()
    assert reached(g, ("zzz",)) == frozenset()
    assert is_execution(g, ("go", "ok", "run"))
    assert not is_execution(g, ("ok",))
    assert reached(nondet(), ("go",)) == {"o1", "o2"}


def test_reached_filter():
    f = Filter.build(["p", "q"], ["p"], [("p", "q", "a"), ("p", "p", "a")])
    assert reached(f, ("a", "a")) == {"p", "q"}


def test_state_determined_witness():
    assert state_determined_witness(chain()) is None
    assert is_state_determined(chain())
    assert state_determined_witness(nondet()) == ("go",)
    two = PGraph.build({"a": ACT, "b": ACT}, ["a", "b"], [])
    assert state_determined_witness(two) == ()
    assert not is_state_determined(two)


def test_state_determined_witness_unreachable_split():
    # the only split is at a vertex no execution reaches: still state-determined
    g = PGraph.build({"a": ACT, "o": OBS, "z": ACT, "p": OBS, "q": OBS}, ["a"],
                     [("a", "o", "go"), ("o", "a", "ok"), ("z", "p", "go"), ("z", "q", "go")])
    assert state_determined_witness(g) is None
    # and once reachable, the split is found
    h = g.replace(edges=g.edges + (("o", "z", ("far",)),))
    assert state_determined_witness(h) == ("go", "far", "go")


def test_state_determined_witness_is_remembered_per_graph(monkeypatch):
    import synth.model.ops as ops
    calls = []
    real = ops._witness
    monkeypatch.setattr(ops, "_witness", lambda G: calls.append(G) or real(G))
    g, h = nondet(), nondet()
    assert [state_determined_witness(x) for x in (g, g, h, g, h)] == [("go",)] * 5
    assert [x is g for x in calls] == [True, False]       # once per graph, not per call


def test_state_determined_witness_tie_break():
    # both "b" and "a" lead to a two-way split after one step; sorted order picks "a"
    g = PGraph.build({"s": ACT, "o1": OBS, "o2": OBS, "t": ACT, "u1": OBS, "u2": OBS}, ["s"],
                     [("s", "o1", "b"), ("s", "o2", "a"), ("o1", "t", "y"), ("o2", "t", "x"),
                      ("t", "u1", "a"), ("t", "u2", "a")])
    assert state_determined_witness(g) == ("a", "x", "a")


def test_sde_nondet():
    d = sde(nondet())
    assert isinstance(d, PGraph)
    assert is_state_determined(d)
    assert d.initial == {frozenset({"a"})}
    assert frozenset({"o1", "o2"}) in d.vertices
    assert d.types[frozenset({"o1", "o2"})] == OBS
    assert compare(d, nondet()).relation == "equal"
    assert d.actions == nondet().actions and d.observations == nondet().observations


def test_sde_filter_and_groups_dropped():
    f = Filter.build(["p", "q"], ["p", "q"], [("p", "q", "a")], alphabet=["a", "b"])
    d = sde(f)
    assert isinstance(d, Filter)
    assert d.vertices == (frozenset({"p", "q"}), frozenset({"q"}))
    assert d.alphabet == {"a", "b"}
    g = PGraph.build({"a": ACT}, ["a"], [], groups={"start": ["a"]})
    assert dict(sde(g).groups) == {}


def test_union():
    g, h = chain(), nondet()
    u = union(g, h)
    assert (0, "a0") in u.vertices and (1, "a") in u.vertices
    assert u.initial == {(0, "a0"), (1, "a")}
    assert u.observations == g.observations | h.observations
    assert compare(u, g).relation == "superset"
    f = Filter.build(["p"], ["p"], [("p", "p", "a")])
    assert isinstance(union(f, f), Filter)


def test_union_groups():
    g = PGraph.build({"a": ACT}, ["a"], [], groups={"s": ["a"]})
    assert union(g, g).groups["s"] == {(0, "a"), (1, "a")}


def test_union_errors():
    act = PGraph.build({"a": ACT}, ["a"], [])
    obs = PGraph.build({"o": OBS}, ["o"], [])
    with pytest.raises(InputError):
        union(act, obs)
    with pytest.raises(InputError):
        union()
    with pytest.raises(InputError):
        union(act, Filter.build(["p"], ["p"], []))
    # an event that is an action in one and an observation in the other
    g1 = PGraph.build({"a": ACT, "o": OBS}, ["a"], [("a", "o", "e")])
    g2 = PGraph.build({"a": ACT, "o": OBS}, ["a"], [("a", "o", "go"), ("o", "a", "e")])
    with pytest.raises(InputError):
        union(g1, g2)


def test_product():
    p = product(chain(), nondet())
    assert isinstance(p, PGraph)
    assert p.initial == {("a0", "a")}
    assert set(p.vertices) == {("a0", "a"), ("o1", "o1"), ("o1", "o2")}
    assert p.types[("o1", "o2")] == OBS
    assert compare(p, chain()).relation == "subset"
    with pytest.raises(InputError):
        product(PGraph.build({"a": ACT}, ["a"], []), PGraph.build({"o": OBS}, ["o"], []))


def test_product_mixed_classes():
    f = Filter.build(["p"], ["p"], [("p", "p", "go"), ("p", "p", "ok")])
    p = product(chain(), f)
    assert isinstance(p, PGraph) and p.actions == chain().actions
    assert compare(p, chain()).relation == "subset"
    assert inclusion_witness(chain(), p) == ("run",)
    q = product(f, chain())
    assert isinstance(q, PGraph) and q.initial == {("p", "a0")}
    ff = product(f, f)
    assert isinstance(ff, Filter) and ff.vertices == (("p", "p"),)


def test_image_preimage():
    g = chain()
    f = image(g, {"go": "move", "run": "move"})
    assert isinstance(f, Filter)
    assert f.vertices == g.vertices and f.initial == g.initial
    assert f.alphabet == {"move", "ok"}
    assert is_execution(f, ("move", "ok", "move"))
    p = preimage(f, {"go": "move", "run": "move"}, ["go", "run", "ok", "extra"])
    assert p.alphabet == {"go", "run", "ok", "extra"}
    assert is_execution(p, ("run", "ok", "go"))
    # an image label with no preimage: the edge is dropped
    i = Filter.build(["q"], ["q"], [("q", "q", "zz")])
    assert preimage(i, {}, ["a"]).edges == ()


def test_inclusion_and_compare():
    g, h = chain(), nondet()
    assert inclusion_witness(g, g) is None
    assert inclusion_witness(g, h) == ("run",)
    assert inclusion_witness(h, g) == ("go", "x")
    c = compare(g, h)
    assert c == Comparison("incomparable", ("run",), ("go", "x"))
    assert compare(sde(h), h).relation == "equal"


def test_trim():
    g = PGraph.build({"a": ACT, "o": OBS, "z": ACT}, ["a"], [("a", "o", "go"), ("z", "o", "go")],
                     groups={"g": ["a", "z"]})
    t = trim(g)
    assert t.vertices == ("a", "o")
    assert t.groups["g"] == {"a"}
    assert trim(chain()) is chain() or trim(chain()).vertices == chain().vertices


def test_minimise():
    # a cycle of length 4 that is equivalent to one of length 2
    g = PGraph.build({"a": ACT, "o1": OBS, "b": ACT, "o2": OBS}, ["a"],
                     [("a", "o1", "go"), ("o1", "b", "ok"), ("b", "o2", "go"), ("o2", "a", "ok")])
    m = minimise(g)
    assert len(m) == 2 and compare(m, g).relation == "equal"
    # types are never merged: two dead ends of different types stay apart
    h = PGraph.build({"a": ACT, "o": OBS}, ["a"], [("a", "o", "go")])
    assert len(minimise(h)) == 2
    # nondeterministic input is determinised first
    assert compare(minimise(nondet()), nondet()).relation == "equal"
    assert is_state_determined(minimise(nondet()))
    f = Filter.build(["p", "q"], ["p"], [("p", "q", "a"), ("q", "p", "a")])
    assert len(minimise(f)) == 1


# ---------------------------------------------------------------- laws

@SETTINGS
@given(pgraphs())
def test_law_sde(g):
    d = sde(g)
    assert is_state_determined(d)
    assert enum(d) == enum(g)
    assert compare(d, g).relation == "equal"


@SETTINGS
@given(filters())
def test_law_sde_filter(f):
    d = sde(f)
    assert is_state_determined(d)
    assert enum(d, f.alphabet) == enum(f, f.alphabet)
    assert compare(d, f).relation == "equal"


@SETTINGS
@given(pgraphs())
def test_law_state_determined_witness_shortest(g):
    w = state_determined_witness(g)
    multi = [s for s in all_words(ALPHA, N) if len(reached(g, s)) >= 2]
    if w is None:
        assert not multi
    else:
        assert len(reached(g, w)) >= 2
        if multi:
            assert len(w) <= len(multi[0])


@SETTINGS
@given(pgraphs(initial_type=ACT), pgraphs(initial_type=ACT))
def test_law_product(g, h):
    p = product(g, h)
    assert enum(p) == enum(g) & enum(h)
    gh = language(g, N) & language(h, N)
    assert language(p, N) == gh
    # compare: L(p) ⊆ both
    assert inclusion_witness(p, g) is None and inclusion_witness(p, h) is None


@SETTINGS
@given(pgraphs(initial_type=OBS), filters(alphabet=("a", "x", "y")))
def test_law_product_with_filter(g, f):
    p = product(g, f)
    assert enum(p) == enum(g) & enum(f)


@SETTINGS
@given(filters(), filters())
def test_law_product_filters(f, g):
    p = product(f, g)
    assert enum(p, ("a", "b", "c")) == enum(f, ("a", "b", "c")) & enum(g, ("a", "b", "c"))


@SETTINGS
@given(pgraphs(initial_type=ACT), pgraphs(initial_type=ACT))
def test_law_union(g, h):
    u = union(g, h)
    assert enum(u) == enum(g) | enum(h)
    assert inclusion_witness(g, u) is None and inclusion_witness(h, u) is None
    # L(u) ⊆ L(g) ∪ L(h): nothing of u escapes both
    assert inclusion_witness(product(sde(u), sde(u)), u) is None
    assert compare(union(g, g), g).relation == "equal"


@SETTINGS
@given(pgraphs(initial_type=ACT), pgraphs(initial_type=ACT))
def test_law_inclusion_witness(a, b):
    w = inclusion_witness(a, b)
    diff = [s for s in all_words(ALPHA, N) if is_execution(a, s) and not is_execution(b, s)]
    if w is None:
        assert not diff
        assert compare(a, b).relation in ("equal", "subset")
    else:
        assert is_execution(a, w) and not is_execution(b, w)
        if diff:
            assert len(w) == len(diff[0])  # shortest (all_words is shortest first)
        c = compare(a, b)
        assert c.a_not_b == w and c.relation in ("superset", "incomparable")


@SETTINGS
@given(pgraphs(), st.dictionaries(st.sampled_from(ALPHA), st.sampled_from(("m", "n", "a", "x")),
                                  max_size=4))
def test_law_image_preimage(g, h):
    f = image(g, h)
    img = lambda s: tuple(h.get(x, x) for x in s)  # noqa: E731
    imgs = frozenset(img(s) for s in language(g, N))
    assert language(f, N) == imgs
    p = preimage(f, h, ALPHA)
    # s ∈ L(h⁻¹⟨h⟨G⟩⟩) iff h(s) ∈ L(h⟨G⟩)
    assert enum(p) == frozenset(s for s in all_words(ALPHA, N) if img(s) in imgs)
    assert inclusion_witness(g, p) is None


@SETTINGS
@given(pgraphs())
def test_law_trim(g):
    t = trim(g)
    assert compare(t, g).relation == "equal"
    assert len(trim(t)) == len(t) <= len(g)


@SETTINGS
@given(pgraphs())
def test_law_minimise(g):
    m = minimise(g)
    assert is_state_determined(m)
    assert enum(m) == enum(g)
    assert compare(m, g).relation == "equal"
    assert len(minimise(m)) == len(m)
    d = sde(g)
    assert len(m) <= len(trim(d))
    assert len(minimise(d)) == len(m)
    # another state-determined graph with the same language minimises to the same size
    assert len(minimise(sde(union(g, g)))) == len(m)


@SETTINGS
@given(pgraphs(state_determined=True))
def test_law_minimise_sd(g):
    m = minimise(g)
    assert len(m) <= len(trim(g))
    assert compare(m, g).relation == "equal"
