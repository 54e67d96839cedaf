"""Stream states that are single (world, D) pairs, on arrays (MODEL §3).

For the perfect observer and scope ``divulged``, when W and D are
array-backed with one initial vertex and at most one target per (vertex,
event), and no reachable pair of W ⊗ D offers two events of one image, every
stream state of :func:`synth.inference.streams.stream_search` is one pair
(w, d): the observer state is {(w, d)}, its estimate {w}, and the stream
states are the pairs of W ⊗ D in breadth-first order, images in order at a
pair (:func:`synth.model.fast_ops.product_arrays`).  Behind each stream there
is then exactly one execution: the events on the path of the search tree.
For the ``world`` observer, when moreover no vertex of W offers two events of
one image, the stream states are the same and the observer state is {w}: one
observer state per world vertex, first reached with its first pair
(:func:`observer_pairs`).

:func:`pair_search` finds that search as arrays (a :class:`PairSearch`),
without a Python object per pair; :func:`failing` tells which pairs fail
which stipulations, evaluating each formula once per *kind* of world vertex
(its memberships in the sets the formula names) rather than once per pair;
:class:`Lazy` is a sequence whose items are made when read, so that ``check``
on 10⁶ pairs builds only the observer states it prints.

>>> from synth.model.arrays import ArrayPGraph, arrays_of
>>> from synth.model.pgraph import ACT, OBS, PGraph
>>> W = ArrayPGraph(arrays_of(PGraph.build({"s": ACT, "o": OBS, "t": ACT}, ["s"],
...                                        [("s", "o", "go"), ("o", "t", "ok")])))
>>> s = pair_search(Problem(world=W, goal=frozenset(), plan=W, disclosure={"go": "moved"}), W)
>>> len(s), s.path(2), s.state(2)
(3, (('moved', 'ok'), ('go', 'ok')), frozenset({('t', 't')}))

Functions
---------
pair_search, observer_pairs, failing

Classes
-------
PairSearch, Lazy, Deferred
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from functools import cached_property
from typing import Callable

import numpy as np

from synth.model.fast_ops import plainly_state_determined, product_arrays
from synth.model.formula import Atom, Const, Count, SetTest, fold, members
from synth.model.problem import Problem

__all__ = ["PairSearch", "pair_search", "observer_pairs", "failing", "Lazy", "Deferred"]

_UNSET = object()


@dataclass(frozen=True, eq=False)
class PairSearch:
    """The search over single-pair stream states (module docstring), as arrays.

    Pair ``t`` is (``world[g[t]]``, ``divulged[h[t]]``); it was reached from
    pair ``parent[t]`` (-1 for the start, pair 0) by the event
    ``events[step[t]]``, whose image is ``images[step[t]]``.
    """

    world: Sequence
    divulged: Sequence
    g: np.ndarray
    h: np.ndarray
    parent: np.ndarray
    step: np.ndarray
    events: list
    images: list
    _nodes: list = field(default_factory=list, repr=False)

    def __len__(self) -> int:
        return len(self.g)

    def state(self, t: int) -> frozenset:
        """The observer state {(w, d)} of pair ``t``."""
        return frozenset(((self.world[int(self.g[t])], self.divulged[int(self.h[t])]),))

    def estimate(self, t: int) -> frozenset:
        """Its estimate {w}."""
        return frozenset((self.world[int(self.g[t])],))

    def node(self, t: int):
        """The search node of pair ``t``'s stream (``None`` or ``(parent node, image)``, as
        :func:`synth.inference.streams.materialise` reads it), shared with its ancestors'."""
        nodes = self._nodes
        parent, step = self._lists
        if not nodes:
            nodes.extend([_UNSET] * len(self.g))
            nodes[0] = None
        path = []
        while nodes[t] is _UNSET:
            path.append(t)
            t = parent[t]
        node = nodes[t]
        for t in reversed(path):
            node = nodes[t] = (node, self.images[step[t]])
        return node

    @cached_property
    def _lists(self) -> tuple[list, list]:
        return self.parent.tolist(), self.step.tolist()

    def path(self, t: int) -> tuple[tuple, tuple]:
        """(the shortest disclosed stream reaching pair ``t``, the one execution of
        L(W) ∩ L(D) behind it)."""
        parent, step = self._lists
        steps = []
        while t > 0:
            steps.append(step[t])
            t = parent[t]
        steps.reverse()
        return tuple(self.images[x] for x in steps), tuple(self.events[x] for x in steps)


def pair_search(problem: Problem, D) -> PairSearch | None:
    """The search of the module docstring for ``problem``'s W and the divulged ``D``, or
    None when a stream state may be more than one pair (or a graph is not
    array-backed).  The caller checks the observer (perfect) and scope
    (``divulged``)."""
    W = problem.world
    A, B = getattr(W, "arrays", None), getattr(D, "arrays", None)
    if A is None or B is None or not (plainly_state_determined(A)
                                      and plainly_state_determined(B)):
        return None
    shared = sorted(set(A.labels) & set(B.labels))
    images = [problem.h(e) for e in shared]
    order = {x: k for k, x in enumerate(sorted(set(images)))}
    rank = np.array([order[x] for x in images], np.int64)
    (g, h), src, lab, dst, _, found = product_arrays(A, B, rank)
    key = src * max(1, len(order)) + rank[lab]
    if len(key) and (np.diff(np.sort(key)) == 0).any():
        return None                           # two events of one image at a pair
    parent = np.full(len(g), -1, np.int64)
    step = np.full(len(g), -1, np.int64)
    tree = found >= 0                         # the start is found by none
    parent[tree], step[tree] = src[found[tree]], lab[found[tree]]
    return PairSearch(A.names, B.names, g, h, parent, step, shared, images)


def observer_pairs(search: PairSearch, problem: Problem, perfect: bool) -> np.ndarray | None:
    """The pair behind each observer state, in the search's order: every pair for the
    perfect observer (B = {(w, d)}); for the world observer, when no vertex of W
    offers two events of one image (then B = {w}, the one vertex of W the stream
    reaches), the first pair of each world vertex w; None otherwise."""
    if perfect:
        return np.arange(len(search), dtype=np.int64)
    A = problem.world.arrays
    o = A.out
    images = sorted({problem.h(x) for x in A.labels})
    rank = {x: k for k, x in enumerate(images)}
    image = np.array([rank[problem.h(x)] for x in A.labels], np.int64)
    key = np.sort(o.owner() * max(1, len(images)) + image[o.lab]) if len(o.lab) else o.lab
    if (key[1:] == key[:-1]).any():
        return None                           # a vertex of W with two events of one image
    _, first = np.unique(search.g, return_index=True)
    return np.sort(first)


def _leaf_sets(formula, groups) -> list[frozenset]:
    """The vertex set each leaf of ``formula`` tests (MODEL §3): a group, a vertex name,
    or the set of ``any``/``all``/``only``/``atleast``/... (none for a constant)."""
    sets: list[frozenset] = []

    def leaf(f):
        if isinstance(f, Atom):
            sets.append(frozenset(groups[f.name]) if f.name in groups else frozenset([f.name]))
        elif isinstance(f, (SetTest, Count)):
            sets.append(frozenset(members(f.names, groups)))
        elif not isinstance(f, Const):
            raise TypeError(f"not a leaf: {f!r}")

    fold(formula, leaf, lambda f, values: None)
    return sets


def failing(search: PairSearch, tests: list, groups) -> np.ndarray:
    """A boolean array (pairs × tests): pair ``t`` fails test ``j`` = (stipulation,
    ``holds``) on its estimate {w}.

    On a one-vertex estimate {w} each leaf of a formula is decided by whether w
    is in the leaf's set (``any``, ``only``, a name or group, a count: w ∈ S;
    ``all``: S ⊆ {w}, a function of w ∈ S for a given S), so world vertices with
    the same memberships get the same value: ``holds`` runs once per such
    kind of vertex that a pair reaches.
    """
    names = search.world
    out = np.zeros((len(search), len(tests)), bool)
    for j, (stip, holds) in enumerate(tests):
        sets = _leaf_sets(stip.formula, groups)
        kind = np.zeros(len(names), np.int64)
        if len(sets) <= 62:
            for k, S in enumerate(sets):
                kind |= np.fromiter(map(S.__contains__, names), np.int64, len(names)) << k
        else:
            bits = np.stack([np.fromiter(map(S.__contains__, names), bool, len(names))
                             for S in sets], axis=1)
            kind = np.unique(bits, axis=0, return_inverse=True)[1].ravel()
        _, first, inverse = np.unique(kind, return_index=True, return_inverse=True)
        value = np.array([holds(frozenset((names[w],))) for w in first.tolist()], bool)
        out[:, j] = ~value[inverse.ravel()][search.g]
    return out


class Lazy(Sequence):
    """A read-only sequence of ``n`` items, item ``i`` being ``make(i)``, made when read
    (not kept).  Equal to any sequence with equal items; pickled as a tuple."""

    def __init__(self, n: int, make: Callable[[int], object]):
        self.n, self.make = n, make

    def __len__(self) -> int:
        return self.n

    def __getitem__(self, i):
        if isinstance(i, slice):
            return tuple(map(self.make, range(self.n)[i]))
        return self.make(range(self.n)[i])

    def __iter__(self):
        return map(self.make, range(self.n))

    def __eq__(self, other) -> bool:
        if not isinstance(other, Sequence) or isinstance(other, (str, bytes)):
            return NotImplemented
        return len(other) == self.n and all(a == b for a, b in zip(self, other))

    def __hash__(self) -> int:
        return hash(tuple(self))

    def __reduce__(self):
        return tuple, (tuple(self),)

    def __repr__(self) -> str:
        return f"Lazy({self.n} items)"


class Deferred(Mapping):
    """A read-only mapping, ``make()``, made when first read; pickled as a dict."""

    def __init__(self, make: Callable[[], Mapping]):
        self.make, self.made = make, None

    def _value(self) -> Mapping:
        if self.made is None:
            self.made = self.make()
        return self.made

    def __getitem__(self, key):
        return self._value()[key]

    def __iter__(self):
        return iter(self._value())

    def __len__(self) -> int:
        return len(self._value())

    def __reduce__(self):
        return dict, (dict(self._value()),)
