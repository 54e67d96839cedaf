"""P-graphs as arrays: interned vertices and labels, transitions in numpy arrays (MODEL §1).

:class:`GraphArrays` holds a p-graph as numbers: vertex ``i`` is
``names[i]`` (its type in the boolean array ``act``), label ``k`` is
``labels[k]`` (labels sorted, so label order is index order), and each
transition (u, x, v) of an edge is one entry of the parallel arrays
``src``, ``lab``, ``dst`` in the order the edges were given (a transition
may repeat; the graph is the set).  :attr:`GraphArrays.out` is the CSR
adjacency by source, transitions sorted by (source, label, target), and
:attr:`GraphArrays.into` the reverse one, by target.

:class:`ArrayPGraph` is a :class:`~synth.model.pgraph.PGraph` backed by a
GraphArrays: the public fields (``types``, ``initial``, ``edges``, ...) are
built from the arrays on first use, with exactly the values
:meth:`PGraph.build` gives for the same data, so every algorithm that reads
a PGraph reads it unchanged, and the array algorithms of
:mod:`synth.model.fast_ops` read the arrays without building any of it.
:func:`arrays_of` gives the arrays of any p-graph.

>>> from synth.model.pgraph import ACT, OBS, PGraph
>>> g = PGraph.build({"a": ACT, "o": OBS}, ["a"], [("a", "o", ["go", "run"]), ("o", "a", "ok")])
>>> A = arrays_of(g)
>>> A.labels, A.act.tolist(), A.out.dst.tolist()
(['go', 'ok', 'run'], [True, False], [1, 1, 0])
>>> h = ArrayPGraph(A)
>>> h.edges == g.edges, dict(h.types) == dict(g.types), sorted(h.actions)
(True, True, ['go', 'run'])
"""

from __future__ import annotations

import weakref
from dataclasses import dataclass, field
from functools import cached_property
from types import MappingProxyType
from typing import Mapping, Sequence

import numpy as np

from synth.model.pgraph import ACT, OBS, Edge, PGraph

__all__ = ["GraphArrays", "Adjacency", "EdgeGroups", "ArrayPGraph", "arrays_of", "edge_count", "distinct",
           "INDEX"]

#: The integer type of vertex and label indices.
INDEX = np.int64


def distinct(a: np.ndarray) -> np.ndarray:
    """The distinct values of ``a``, sorted (``np.unique`` by sorting a copy)."""
    a = np.sort(a)
    if len(a) < 2:
        return a
    keep = np.empty(len(a), bool)
    keep[0] = True
    np.not_equal(a[1:], a[:-1], out=keep[1:])
    return a[keep]


@dataclass(frozen=True, eq=False)
class Adjacency:
    """CSR adjacency: the transitions of vertex ``v`` are ``ptr[v]:ptr[v+1]``, with the
    other end ``end`` and the label ``lab`` (sorted by (label, end) within a vertex)."""

    ptr: np.ndarray
    end: np.ndarray
    lab: np.ndarray

    @property
    def dst(self) -> np.ndarray:
        """The other end (the target, for the adjacency by source)."""
        return self.end

    def owner(self) -> np.ndarray:
        """The vertex each entry belongs to (the source, for the adjacency by source)."""
        return np.repeat(np.arange(len(self.ptr) - 1, dtype=INDEX), np.diff(self.ptr))


@dataclass(frozen=True, eq=False)
class GraphArrays:
    """A p-graph as arrays (module docstring); built by :func:`arrays_of` or a reader.

    ``initial`` holds vertex indices in increasing order; ``actions`` and
    ``observations`` are the alphabets (label strings); ``groups`` maps a
    name to the sorted indices of its members.
    """

    names: Sequence
    act: np.ndarray
    initial: np.ndarray
    labels: list
    src: np.ndarray
    lab: np.ndarray
    dst: np.ndarray
    actions: frozenset
    observations: frozenset
    groups: Mapping = field(default_factory=dict)

    @property
    def n(self) -> int:
        return len(self.names)

    @cached_property
    def out(self) -> Adjacency:
        """The set of transitions, CSR by source, sorted by (source, label, target)."""
        n, L = self.n, max(1, len(self.labels))
        if n * n * L < 2 ** 62:
            key = (self.src * L + self.lab) * n + self.dst
            key = distinct(key)
            src, rest = np.divmod(key, L * n)
            lab, dst = np.divmod(rest, n)
        else:                                   # pragma: no cover - astronomically large
            order = np.lexsort((self.dst, self.lab, self.src))
            trip = np.stack([self.src[order], self.lab[order], self.dst[order]])
            keep = np.ones(trip.shape[1], bool)
            keep[1:] = (np.diff(trip, axis=1) != 0).any(axis=0)
            src, lab, dst = trip[:, keep]
        ptr = np.zeros(n + 1, INDEX)
        np.cumsum(np.bincount(src, minlength=n), out=ptr[1:])
        return Adjacency(ptr, dst.astype(INDEX), lab.astype(INDEX))

    @cached_property
    def into(self) -> Adjacency:
        """The same transitions, CSR by target, sources in increasing order within a target."""
        o = self.out
        src = o.owner()
        n, L = self.n, max(1, len(self.labels))
        if n * n * L < 2 ** 62:     # (target, source, label) is one key, and no two alike
            order = np.argsort((o.end * n + src) * L + o.lab)
        else:                                   # pragma: no cover - astronomically large
            order = np.argsort(o.end, kind="stable")   # stable: sources stay increasing
        ptr = np.zeros(self.n + 1, INDEX)
        np.cumsum(np.bincount(o.end, minlength=self.n), out=ptr[1:])
        return Adjacency(ptr, src[order], o.lab[order])

    @cached_property
    def single_targets(self) -> bool:
        """At most one target per (vertex, label)."""
        o = self.out
        src = o.owner()
        return not bool(((src[1:] == src[:-1]) & (o.lab[1:] == o.lab[:-1])).any())

    @cached_property
    def positions(self) -> dict:
        """Vertex name → index."""
        return dict(zip(self.names, range(self.n)))

    def edge_groups(self) -> "EdgeGroups":
        """The edges :meth:`PGraph.build` makes: one per (source, target), in order of first
        mention, its label indices increasing."""
        if not len(self.src):
            z = np.zeros(0, INDEX)
            return EdgeGroups(z, z, np.zeros(1, INDEX), z)
        pair = self.src * self.n + self.dst
        _, first, inverse = np.unique(pair, return_index=True, return_inverse=True)
        rank = np.argsort(np.argsort(first, kind="stable"), kind="stable")[inverse.ravel()]
        order = np.lexsort((self.lab, rank))
        r, s, d, x = rank[order], self.src[order], self.dst[order], self.lab[order]
        keep = np.r_[True, (r[1:] != r[:-1]) | (x[1:] != x[:-1])]   # a label once per edge
        r, s, d, x = r[keep], s[keep], d[keep], x[keep]
        starts = np.flatnonzero(np.r_[True, r[1:] != r[:-1]])
        return EdgeGroups(s[starts], d[starts], np.r_[starts, len(r)], x)

    def subgraph(self, keep: np.ndarray, initial: np.ndarray) -> "GraphArrays":
        """The sub-graph on the vertices where the boolean ``keep`` holds: the transitions with
        both ends kept, in their order; ``initial`` (indices) as its initial vertices; the
        alphabets kept, the groups restricted."""
        new = np.cumsum(keep) - 1
        t = keep[self.src] & keep[self.dst]
        names = [v for v, k in zip(self.names, keep.tolist()) if k]
        groups = {g: new[m[keep[m]]] for g, m in self.groups.items()}
        return GraphArrays(names, self.act[keep], new[initial], self.labels, new[self.src[t]],
                           self.lab[t], new[self.dst[t]], self.actions, self.observations, groups)


@dataclass(frozen=True, eq=False)
class EdgeGroups:
    """Edges as arrays: edge ``i`` goes from ``source[i]`` to ``target[i]`` and carries the
    labels ``labels[ptr[i]:ptr[i+1]]``."""

    source: np.ndarray
    target: np.ndarray
    ptr: np.ndarray
    labels: np.ndarray

    def __len__(self) -> int:
        return len(self.source)

    def __getitem__(self, part: slice) -> list[tuple[int, int, list]]:
        """Edges ``part`` (a slice) as (source, target, label indices)."""
        k = range(len(self.source))[part]
        if not len(k):
            return []
        ptr = self.ptr[k.start:k.stop + 1].tolist()
        xs = self.labels[ptr[0]:ptr[-1]].tolist()
        base = ptr[0]
        return [(u, v, xs[a - base:b - base]) for u, v, a, b in
                zip(self.source[part].tolist(), self.target[part].tolist(), ptr, ptr[1:])]


class _Rows(Mapping):
    """Vertex → {label: (target,)}, each row made on first use (for graphs with at most one
    target per (vertex, label)), its labels in the order :class:`PGraph` has them: edges
    in order of first mention, labels increasing within an edge."""

    def __init__(self, A: GraphArrays):
        self.A, self.made = A, {}
        groups = A.edge_groups()
        order = np.argsort(groups.source, kind="stable")     # a vertex's edges, in order
        self.edges = order
        self.groups = groups
        self.ptr = np.zeros(A.n + 1, INDEX)
        np.cumsum(np.bincount(groups.source, minlength=A.n), out=self.ptr[1:])

    def __getitem__(self, v) -> dict:
        row = self.made.get(v)
        if row is None:
            A, g = self.A, self.groups
            i = A.positions[v]
            names, labels = A.names, A.labels
            row = {}
            for e in self.edges[self.ptr[i]:self.ptr[i + 1]].tolist():
                t = (names[int(g.target[e])],)
                for x in g.labels[g.ptr[e]:g.ptr[e + 1]].tolist():
                    row[labels[x]] = t
            self.made[v] = row
        return row

    def __iter__(self):
        return iter(self.A.names)

    def __len__(self) -> int:
        return self.A.n


def _type_names(act: np.ndarray) -> list:
    return [ACT if a else OBS for a in act.tolist()]


class ArrayPGraph(PGraph):
    """A :class:`PGraph` whose fields are built from a :class:`GraphArrays` on first use.

    ``arrays`` is the GraphArrays.  Valid by construction (the reader that
    made the arrays checked what ``PGraph.build`` checks), so it is not
    validated again.  Vertex ids are ``arrays.names``.
    """

    def __init__(self, arrays: GraphArrays):     # noqa: D107 - no dataclass __init__
        object.__setattr__(self, "arrays", arrays)

    @cached_property
    def types(self) -> Mapping:              # type: ignore[override]
        A = self.arrays
        return MappingProxyType(dict(zip(A.names, _type_names(A.act))))

    @cached_property
    def vertices(self) -> tuple:
        return tuple(self.arrays.names)

    @cached_property
    def initial(self) -> frozenset:          # type: ignore[override]
        names = self.arrays.names
        return frozenset(names[i] for i in self.arrays.initial.tolist())

    @property
    def initial_type(self) -> str | None:
        """The type of the initial vertices, read off the arrays (not the type map)."""
        A = self.arrays
        return (ACT if A.act[A.initial[0]] else OBS) if len(A.initial) else None

    @cached_property
    def edges(self) -> tuple:                # type: ignore[override]
        """One Edge per (source, target), in order of first mention, labels united (as
        :meth:`PGraph.build` merges them)."""
        names, labels = self.arrays.names, self.arrays.labels
        groups = self.arrays.edge_groups()
        return tuple(Edge(names[u], names[v], frozenset(labels[k] for k in xs))
                     for u, v, xs in groups[:])

    @cached_property
    def _out(self) -> Mapping:
        """The reference adjacency (label → targets, per vertex), from the arrays: targets
        in edge order, as :class:`PGraph` has them, without building the edges.  With
        at most one target per (vertex, label) (so no order to keep), each row is made
        when it is first asked for."""
        A = self.arrays
        return _Rows(A) if A.single_targets else self._all_rows()

    def _all_rows(self) -> dict:
        A = self.arrays
        names, labels = A.names, A.labels
        out: dict = {v: {} for v in names}
        groups = A.edge_groups()
        for k in range(0, len(groups), 1 << 16):
            for u, v, xs in groups[k:k + (1 << 16)]:
                row, t = out[names[u]], names[v]
                for x in xs:
                    ts = row.get(labels[x])
                    if ts is None:
                        row[labels[x]] = [t]
                    else:
                        ts.append(t)
        return {v: {x: tuple(ts) for x, ts in row.items()} for v, row in out.items()}

    @cached_property
    def events(self) -> frozenset:
        labels = self.arrays.labels
        return frozenset(labels[k] for k in distinct(self.arrays.lab).tolist())

    @cached_property
    def actions(self) -> frozenset:          # type: ignore[override]
        return self.arrays.actions

    @cached_property
    def observations(self) -> frozenset:     # type: ignore[override]
        return self.arrays.observations

    @cached_property
    def groups(self) -> Mapping:             # type: ignore[override]
        names = self.arrays.names
        return MappingProxyType({g: frozenset(names[i] for i in m.tolist())
                                 for g, m in self.arrays.groups.items()})

    def __repr__(self) -> str:
        return (f"PGraph({self.arrays.n} vertices, {edge_count(self)} edges, "
                f"initial={sorted(map(str, self.initial))})")


_ARRAYS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def arrays_of(G: PGraph) -> GraphArrays:
    """The :class:`GraphArrays` of the p-graph ``G`` (its own for an :class:`ArrayPGraph`,
    else built once and remembered: graphs are immutable)."""
    if isinstance(G, ArrayPGraph):
        return G.arrays
    found = _ARRAYS.get(G)
    if found is None:
        found = _ARRAYS[G] = _from_pgraph(G)
    return found


def _from_pgraph(G: PGraph) -> GraphArrays:
    names = list(G.vertices)
    index = dict(zip(names, range(len(names))))
    labels = sorted(G.alphabet | G.events)
    li = {x: k for k, x in enumerate(labels)}
    src, lab, dst = [], [], []
    for e in G.edges:
        u, v = index[e.source], index[e.target]
        for x in e.labels:
            src.append(u)
            lab.append(li[x])
            dst.append(v)
    act = np.array([G.types[v] == ACT for v in names], bool)
    initial = np.array(sorted(index[v] for v in G.initial), INDEX)
    groups = {g: np.array(sorted(index[v] for v in m), INDEX) for g, m in G.groups.items()}
    return GraphArrays(names, act, initial, labels, np.array(src, INDEX), np.array(lab, INDEX),
                       np.array(dst, INDEX), G.actions, G.observations, groups)


def edge_count(G) -> int:
    """``len(G.edges)`` (edges with distinct (source, target)), without building the edges
    of an :class:`ArrayPGraph`."""
    if isinstance(G, ArrayPGraph) and "edges" not in G.__dict__:
        A = G.arrays
        return len(distinct(A.src * A.n + A.dst))
    return len(G.edges)
