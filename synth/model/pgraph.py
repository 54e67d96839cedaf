"""P-graphs and filters: the data model of MODEL §1.

A *p-graph* G = (V, type, E, V0) has vertices typed ``act`` or ``obs``;
an edge (u, v, L) carries a non-empty label set L, of actions when u is
``act`` (then v is ``obs``) and of observations when u is ``obs`` (then v is
``act``).  A *filter* is the same structure, untyped, over an image alphabet.

Both are immutable.  Vertex ids are any hashable values: strings when read
from a file, pairs after a product, frozensets after SDE.  Edges between the
same two vertices are merged into one edge with the union of the labels.

Classes
-------
Edge, PGraph, Filter

References
----------
F. Z. Saberifar, S. Ghasemlou, D. A. Shell, J. M. O'Kane, "Toward a
language-theoretic foundation for planning and filtering", IJRR 2018.

>>> g = PGraph.build({"a": ACT, "o": OBS}, ["a"], [("a", "o", "go"), ("o", "a", ["ok"])])
>>> sorted(g.succ("a", "go"))
['o']
>>> g.actions, g.observations
(frozenset({'go'}), frozenset({'ok'}))
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from types import MappingProxyType
from typing import Hashable, Iterable, Iterator, Mapping, NamedTuple

from synth.errors import InputError

__all__ = ["ACT", "OBS", "Edge", "PGraph", "Filter", "Vertex"]

ACT = "act"
OBS = "obs"
Vertex = Hashable
_EMPTY: frozenset = frozenset()


class Edge(NamedTuple):
    """An edge ``source → target`` carrying the non-empty label set ``labels``."""

    source: Vertex
    target: Vertex
    labels: frozenset[str]


def _merge_edges(edges: Iterable) -> tuple[Edge, ...]:
    merged: dict[tuple, set] = {}
    for u, v, labels in edges:             # an Edge unpacks like a triple
        if isinstance(labels, str):
            labels = (labels,)
        merged.setdefault((u, v), set()).update(labels)
    return tuple(Edge(u, v, frozenset(ls)) for (u, v), ls in merged.items())


class _Graph:
    """Adjacency shared by p-graphs and filters (built once, lazily)."""

    vertices: tuple
    initial: frozenset
    edges: tuple[Edge, ...]

    @cached_property
    def _out(self) -> dict[Vertex, dict[str, tuple]]:
        out: dict[Vertex, dict[str, list]] = {v: {} for v in self.vertices}
        for e in self.edges:
            row = out[e.source]
            for x in e.labels:
                row.setdefault(x, []).append(e.target)
        return {v: {x: tuple(ts) for x, ts in row.items()} for v, row in out.items()}

    @cached_property
    def vertex_set(self) -> frozenset:
        return frozenset(self.vertices)

    def out(self, v: Vertex) -> Mapping[str, tuple]:
        """Label → targets of the edges leaving ``v``."""
        return self._out[v]

    def succ(self, v: Vertex, label: str) -> tuple:
        """The vertices that ``label`` leads to from ``v`` (empty if none)."""
        return self._out[v].get(label, ())

    def labels_at(self, v: Vertex) -> Iterable[str]:
        """The labels on the edges leaving ``v``."""
        return self._out[v].keys()

    def out_edges(self, v: Vertex) -> Iterator[Edge]:
        return (e for e in self._edges_by_source.get(v, ()))

    @cached_property
    def _edges_by_source(self) -> dict[Vertex, list[Edge]]:
        by: dict[Vertex, list[Edge]] = {}
        for e in self.edges:
            by.setdefault(e.source, []).append(e)
        return by

    @cached_property
    def events(self) -> frozenset[str]:
        """Every label that occurs on an edge."""
        return frozenset(x for e in self.edges for x in e.labels)

    def __len__(self) -> int:
        return len(self.vertices)


@dataclass(frozen=True, eq=False)
class PGraph(_Graph):
    """A p-graph (MODEL §1).  Build it with :meth:`PGraph.build`.

    ``types`` maps each vertex to ``ACT`` or ``OBS`` (its key order is the
    vertex order); ``actions`` and ``observations`` are the alphabets (at
    least the labels used on edges); ``groups`` names sets of vertices.
    """

    types: Mapping[Vertex, str]
    initial: frozenset
    edges: tuple[Edge, ...]
    actions: frozenset[str] = _EMPTY
    observations: frozenset[str] = _EMPTY
    groups: Mapping[str, frozenset] = field(default_factory=lambda: MappingProxyType({}))

    def __post_init__(self) -> None:
        problems = list(pgraph_problems(self))
        if problems:
            key, value, message = problems[0]
            raise InputError(message, key=key, value=value)

    @classmethod
    def build(cls, types: Mapping[Vertex, str], initial: Iterable[Vertex], edges: Iterable,
              *, actions: Iterable[str] = (), observations: Iterable[str] = (),
              groups: Mapping[str, Iterable[Vertex]] | None = None) -> "PGraph":
        """A p-graph from plain data; edge labels may be a string or an iterable.

        Alphabets not given are taken from the edges: an edge leaving an
        ``act`` vertex carries actions, one leaving an ``obs`` vertex
        observations.  Raises :class:`InputError` when the result is not a
        well-typed p-graph.
        """
        types = dict(types)
        es = _merge_edges(edges)
        acts, obss = set(actions), set(observations)
        for e in es:
            (acts if types.get(e.source) == ACT else obss).update(e.labels)
        return cls(MappingProxyType(types), frozenset(initial), es, frozenset(acts),
                   frozenset(obss),
                   MappingProxyType({g: frozenset(vs) for g, vs in (groups or {}).items()}))

    @cached_property
    def vertices(self) -> tuple:  # type: ignore[override]
        return tuple(self.types)

    @property
    def alphabet(self) -> frozenset[str]:
        return self.actions | self.observations

    def type_of(self, v: Vertex) -> str:
        return self.types[v]

    @property
    def initial_type(self) -> str | None:
        for v in self.initial:
            return self.types[v]
        return None

    def replace(self, **changes) -> "PGraph":
        """A copy with some fields changed (validated again)."""
        fields = dict(types=self.types, initial=self.initial, edges=self.edges,
                      actions=self.actions, observations=self.observations,
                      groups=self.groups)
        fields.update(changes)
        return PGraph.build(fields["types"], fields["initial"], fields["edges"],
                            actions=fields["actions"], observations=fields["observations"],
                            groups=fields["groups"])

    def __repr__(self) -> str:
        return (f"PGraph({len(self.vertices)} vertices, {len(self.edges)} edges, "
                f"initial={sorted(map(str, self.initial))})")


@dataclass(frozen=True, eq=False)
class Filter(_Graph):
    """A filter (MODEL §1): an untyped graph over the image alphabet X."""

    vertices: tuple
    initial: frozenset
    edges: tuple[Edge, ...]
    alphabet: frozenset[str] = _EMPTY

    def __post_init__(self) -> None:
        vs = set(self.vertices)
        if len(vs) != len(self.vertices):
            raise InputError("a vertex is listed twice", key="vertices")
        if not self.initial:
            raise InputError("a filter needs at least one initial vertex", key="initial", value=[])
        for v in self.initial:
            if v not in vs:
                raise InputError("initial vertex is not a vertex", key="initial", value=v)
        for i, e in enumerate(self.edges):
            for end in (e.source, e.target):
                if end not in vs:
                    raise InputError("edge names an unknown vertex", key=f"edges[{i}]", value=end)
            if not e.labels:
                raise InputError("edge has an empty label set", key=f"edges[{i}]", value=[])

    @classmethod
    def build(cls, vertices: Iterable[Vertex], initial: Iterable[Vertex], edges: Iterable,
              *, alphabet: Iterable[str] = ()) -> "Filter":
        es = _merge_edges(edges)
        alpha = set(alphabet) | {x for e in es for x in e.labels}
        return cls(tuple(vertices), frozenset(initial), es, frozenset(alpha))

    def __repr__(self) -> str:
        return f"Filter({len(self.vertices)} vertices, {len(self.edges)} edges)"


def pgraph_problems(g: PGraph) -> Iterator[tuple[str, object, str]]:
    """Every way ``g`` is not a well-typed p-graph, as (key, value, message).

    Checks MODEL §1: vertex types, non-empty V0 of one type, edges between
    known vertices with non-empty label sets, act→obs edges carrying actions
    and obs→act edges carrying observations, disjoint alphabets, groups of
    known vertices.
    """
    types = g.types
    for v, t in types.items():
        if t not in (ACT, OBS):
            yield f"vertices.{v}", t, "a vertex type must be 'act' or 'obs'"
    if not g.initial:
        yield "initial", [], "a p-graph needs at least one initial vertex"
    init_types = set()
    for v in sorted(g.initial, key=str):
        if v not in types:
            yield "initial", v, "initial vertex is not a vertex"
        else:
            init_types.add(types[v])
    if len(init_types) > 1:
        yield "initial", sorted(map(str, g.initial)), "initial vertices must all have one type"
    both = g.actions & g.observations
    if both:
        yield "actions", sorted(both)[0], "an event cannot be both an action and an observation"
    for i, e in enumerate(g.edges):
        ts, tt = types.get(e.source), types.get(e.target)
        if ts is None or tt is None:
            yield f"edges[{i}]", e.source if ts is None else e.target, "edge names an unknown vertex"
            continue
        if not e.labels:
            yield f"edges[{i}]", [], "edge has an empty label set"
            continue
        if ts == tt:
            yield f"edges[{i}]", [e.source, e.target], f"an edge must join an act and an obs vertex, both are '{ts}'"
            continue
        alphabet, kind = (g.actions, "action") if ts == ACT else (g.observations, "observation")
        if not e.labels <= alphabet:
            x = min(e.labels - alphabet)
            yield f"edges[{i}]", x, f"an edge leaving a '{ts}' vertex must carry {kind}s only"
    for name, members in g.groups.items():
        for v in members:
            if v not in types:
                yield f"groups.{name}", v, "group names an unknown vertex"
