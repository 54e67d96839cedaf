"""Differential tests against libFAUDES (MODEL §1): determinisation, product and
language inclusion on random automata.

A faudes generator with every state marked has, as its marked language,
exactly our prefix-closed language L(G).  faudes' ``LanguageInclusion``
expects deterministic generators, so both sides are determinised with
``faudes.Deterministic`` first.
"""

from __future__ import annotations

import contextlib
import io

from hypothesis import given, settings

with contextlib.redirect_stdout(io.StringIO()):  # it prints warnings about matplotlib/pillow
    import faudes

from synth.model.ops import compare, inclusion_witness, is_state_determined, product, sde  # noqa: E402
from synth.model.pgraph import ACT  # noqa: E402
from tests.strategies import filters, pgraphs  # noqa: E402

SETTINGS = settings(max_examples=50, deadline=None)
EVENTS = ("a", "b", "c", "x", "y")


def to_faudes(G, alphabet=EVENTS) -> "faudes.Generator":
    """A faudes generator with G's states (all marked), V0 and transitions."""
    g = faudes.Generator()
    ev = {x: g.InsEvent(x) for x in sorted(set(alphabet) | set(G.alphabet))}
    idx = {v: g.InsState() for v in G.vertices}
    for v in G.initial:
        g.SetInitState(idx[v])
    for i in idx.values():
        g.SetMarkedState(i)
    for e in G.edges:
        for x in e.labels:
            g.SetTransition(idx[e.source], ev[x], idx[e.target])
    return g


def det(g):
    return faudes.Deterministic(g)


def same_language(g1, g2) -> bool:
    d1, d2 = det(g1), det(g2)
    return faudes.LanguageInclusion(d1, d2) and faudes.LanguageInclusion(d2, d1)


def accessible_size(g) -> int:
    a = faudes.Generator(g)
    a.Accessible()
    return a.Size()


@SETTINGS
@given(filters(alphabet=("a", "b", "c")))
def test_sde_vs_deterministic_filter(f):
    ours = sde(f)
    fg = to_faudes(f)
    theirs = det(fg)
    assert theirs.IsDeterministic() and is_state_determined(ours)
    assert same_language(to_faudes(ours), theirs)
    assert same_language(to_faudes(ours), fg)
    assert accessible_size(theirs) == len(ours)


@SETTINGS
@given(pgraphs(max_vertices=6))
def test_sde_vs_deterministic_pgraph(g):
    ours = sde(g)
    theirs = det(to_faudes(g))
    assert same_language(to_faudes(ours), theirs)
    assert accessible_size(theirs) == len(ours)


@SETTINGS
@given(filters(alphabet=("a", "b", "c")), filters(alphabet=("a", "b", "c")))
def test_product_vs_faudes(f, h):
    ours = product(f, h)
    theirs = faudes.Product(det(to_faudes(f)), det(to_faudes(h)))
    assert same_language(to_faudes(ours), theirs)


@SETTINGS
@given(filters(alphabet=("a", "b", "c"), deterministic=True),
       filters(alphabet=("a", "b", "c"), deterministic=True))
def test_product_size_vs_faudes_deterministic(f, h):
    ours = product(f, h)
    theirs = faudes.Product(to_faudes(f), to_faudes(h))
    assert same_language(to_faudes(ours), theirs)
    assert accessible_size(theirs) == len(ours)


@SETTINGS
@given(pgraphs(initial_type=ACT), pgraphs(initial_type=ACT))
def test_pgraph_product_vs_faudes(g, h):
    ours = product(g, h)
    theirs = faudes.Product(det(to_faudes(g)), det(to_faudes(h)))
    assert same_language(to_faudes(ours), theirs)


@SETTINGS
@given(filters(alphabet=("a", "b")), filters(alphabet=("a", "b")))
def test_inclusion_vs_faudes(f, h):
    fa, ha = det(to_faudes(f)), det(to_faudes(h))
    assert (inclusion_witness(f, h) is None) == faudes.LanguageInclusion(fa, ha)
    assert (inclusion_witness(h, f) is None) == faudes.LanguageInclusion(ha, fa)
    assert (compare(f, h).relation == "equal") == faudes.LanguageEquality(fa, ha)


@SETTINGS
@given(pgraphs(initial_type=ACT), pgraphs(initial_type=ACT))
def test_pgraph_inclusion_vs_faudes(g, h):
    ga, ha = det(to_faudes(g)), det(to_faudes(h))
    assert (inclusion_witness(g, h) is None) == faudes.LanguageInclusion(ga, ha)
    assert (compare(g, h).relation == "equal") == faudes.LanguageEquality(ga, ha)
