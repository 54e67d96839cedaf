"""Hypothesis strategies for p-graphs, filters and words (shared by the tests).

``pgraphs(...)`` draws valid, well-typed p-graphs; ``filters(...)`` untyped
filters; ``words(alphabet, max_len)`` words as tuples.  ``all_words`` and
``language`` enumerate bounded languages for brute-force oracles.
"""

from __future__ import annotations

from itertools import product as _cartesian

from hypothesis import strategies as st

from synth.model.pgraph import ACT, OBS, Filter, PGraph

__all__ = ["pgraphs", "filters", "words", "all_words", "language"]


@st.composite
def pgraphs(draw, max_vertices: int = 6, actions=("a", "b"), observations=("x", "y"),
            state_determined: bool = False, acyclic: bool = False, min_vertices: int = 1,
            initial_type: str | None = None):
    """A valid p-graph on ``v0 … v{n-1}`` with random types and well-typed edges.

    1–2 initial vertices of one type (exactly one when ``state_determined``);
    with ``state_determined`` every (vertex, label) has at most one target;
    with ``acyclic`` edges only go from ``vi`` to ``vj`` with i < j.
    ``initial_type`` forces the type of the initial vertices.
    """
    n = draw(st.integers(min_vertices, max_vertices))
    names = [f"v{i}" for i in range(n)]
    types = [draw(st.sampled_from((ACT, OBS))) for _ in range(n)]
    if initial_type is not None:
        types[0] = initial_type
    t0 = types[0]
    same = [i for i in range(n) if types[i] == t0]
    k = 1 if state_determined or len(same) == 1 else draw(st.integers(1, 2))
    initial = [0] if k == 1 else [0, draw(st.sampled_from(same[1:]))]
    edges = []
    for i in range(n):
        labels = actions if types[i] == ACT else observations
        targets = [j for j in range(n) if types[j] != types[i] and (not acyclic or j > i)]
        if not targets:
            continue
        for x in labels:
            if state_determined:
                j = draw(st.one_of(st.none(), st.sampled_from(targets)))
                if j is not None:
                    edges.append((names[i], names[j], x))
            else:
                js = draw(st.lists(st.sampled_from(targets), max_size=2, unique=True))
                edges.extend((names[i], names[j], x) for j in js)
    return PGraph.build(dict(zip(names, types)), [names[i] for i in initial], edges,
                        actions=actions, observations=observations)


@st.composite
def filters(draw, max_vertices: int = 5, alphabet=("a", "b", "c"), deterministic: bool = False):
    """A filter on ``q0 … q{n-1}`` over ``alphabet``; 1–2 initial vertices
    (exactly one and at most one target per label when ``deterministic``)."""
    n = draw(st.integers(1, max_vertices))
    names = [f"q{i}" for i in range(n)]
    k = 1 if deterministic or n == 1 else draw(st.integers(1, 2))
    initial = names[:1] if k == 1 else [names[0], names[draw(st.integers(1, n - 1))]]
    edges = []
    for i in range(n):
        for x in alphabet:
            if deterministic:
                j = draw(st.one_of(st.none(), st.integers(0, n - 1)))
                if j is not None:
                    edges.append((names[i], names[j], x))
            else:
                js = draw(st.lists(st.integers(0, n - 1), max_size=2, unique=True))
                edges.extend((names[i], names[j], x) for j in js)
    return Filter.build(names, initial, edges, alphabet=alphabet)


def words(alphabet, max_len: int = 5):
    """Words (tuples) over ``alphabet`` of length ≤ ``max_len``."""
    return st.lists(st.sampled_from(tuple(alphabet)), max_size=max_len).map(tuple)


def all_words(alphabet, max_len: int):
    """Every word over ``alphabet`` of length ≤ ``max_len``, shortest first."""
    alphabet = sorted(alphabet)
    for n in range(max_len + 1):
        yield from _cartesian(alphabet, repeat=n)


def language(G, max_len: int, alphabet=None) -> frozenset:
    """The words of L(G) of length ≤ ``max_len`` (by extension, not enumeration
    of all words, so it stays small)."""
    alphabet = sorted(alphabet if alphabet is not None else G.alphabet)
    out = {()}
    frontier = {(): frozenset(G.initial)}
    for _ in range(max_len):
        nxt = {}
        for w, S in frontier.items():
            for x in alphabet:
                T = frozenset(t for v in S for t in G.succ(v, x))
                if T:
                    nxt[w + (x,)] = T
        out.update(nxt)
        frontier = nxt
    return frozenset(out)
