"""The primitives the operations on p-graphs and filters share (MODEL §1).

The vertex order of V0, the word of a breadth-first path, the check that an
argument is a graph, and the constructors of a p-graph or a filter from
already merged edges.  :mod:`synth.model.ops`, :mod:`synth.model.inclusion`
and :mod:`synth.model.minimise` build on them.

>>> from synth.model.pgraph import ACT, OBS, PGraph
>>> g = PGraph.build({"a": ACT, "o": OBS, "b": ACT}, ["b", "a"], [("a", "o", "go")])
>>> ordered_initial(g)
['a', 'b']
>>> path_word({"a": None, "o": ("a", "go")}, "o")
('go',)
"""

from __future__ import annotations

from types import MappingProxyType
from typing import Iterable

from synth.errors import InputError
from synth.model.pgraph import Edge, Filter, PGraph

__all__ = ["Word", "ordered_initial", "path_word", "check_graph", "merged_edges", "new_pgraph",
           "new_filter"]

Word = tuple


def ordered_initial(G) -> list:
    """V0 in the graph's vertex order (deterministic, hash-seed independent)."""
    init = G.initial
    if len(init) == 1:
        return list(init)
    return [v for v in G.vertices if v in init]


def path_word(parent: dict, state) -> Word:
    """The word labelling the BFS-tree path from a root to ``state``."""
    out = []
    while True:
        p = parent[state]
        if p is None:
            break
        state, x = p
        out.append(x)
    out.reverse()
    return tuple(out)


def check_graph(G, name: str = "G") -> None:
    """Raise InputError unless ``G`` is a PGraph or a Filter (``name`` names it)."""
    if not isinstance(G, (PGraph, Filter)):
        raise InputError(f"{name} must be a PGraph or a Filter", key=name,
                         value=type(G).__name__)


def merged_edges(triples: Iterable) -> list:
    """Edges from (u, v, x) triples, one Edge per (u, v) with the united labels."""
    by: dict = {}
    for u, v, x in triples:
        key = (u, v)
        ls = by.get(key)
        if ls is None:
            by[key] = [x]
        else:
            ls.append(x)
    return [Edge(u, v, frozenset(xs)) for (u, v), xs in by.items()]


def new_pgraph(types: dict, initial, edges, actions, observations, groups=None) -> PGraph:
    """A PGraph from already merged edges (one Edge per (u, v)); still validated.

    Calls the dataclass constructor directly: ``PGraph.build`` would merge
    the edges again, which dominates the cost on large graphs.
    """
    groups = MappingProxyType({g: frozenset(vs) for g, vs in (groups or {}).items()})
    return PGraph(MappingProxyType(types), frozenset(initial), tuple(edges),
                  frozenset(actions), frozenset(observations), groups)


def new_filter(vertices, initial, edges, alphabet) -> Filter:
    """A Filter from already merged edges; the alphabet is extended by the labels."""
    edges = tuple(edges)
    alpha = set(alphabet)
    for e in edges:
        if not e.labels <= alpha:
            alpha.update(e.labels)
    return Filter(tuple(vertices), frozenset(initial), edges, frozenset(alpha))
