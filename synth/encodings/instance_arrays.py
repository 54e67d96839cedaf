"""The instance views of an array-backed world, computed on its arrays (MODEL §4).

:func:`synth.encodings.instance.build_instance` uses this module when W is
an :class:`~synth.model.arrays.ArrayPGraph` with one initial vertex and at
most one target per (vertex, label) (a large world read from a file): W's
steps are read from its CSR adjacency (:class:`WorldIndex`), and the
reachable parts of W (``world_graph``) and of M = W ⊗ h⁻¹⟨SDE(I)⟩
(``model``) are explored breadth first a generation at a time with numpy,
the observer's beliefs B interned as integers.  The results are exactly the
reference's: the same states in the same order, the same edges in the same
order, rows with the same tuples (``tests/test_instance_arrays.py``).

Breadth first by generations numbers states as the reference's FIFO queue
does: a generation's successors are listed by state (in queue order), then
by event (W's adjacency is sorted by label, and event order is label
order), and each new state is numbered at its first mention.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from synth.model.arrays import INDEX, GraphArrays, distinct
from synth.model.fast_ops import plainly_state_determined
from synth.model.observer import WorldObserver

__all__ = ["WorldIndex", "world_index", "explore_world", "explore_model", "model_moves"]


def world_index(W, events: tuple, images: tuple, image_of: tuple) -> "WorldIndex | None":
    """The :class:`WorldIndex` of W, or None when W is not array-backed or not plainly
    state-determined (then the reference views are computed)."""
    A = getattr(W, "arrays", None)
    if A is None or not plainly_state_determined(A):
        return None
    pos = {e: i for i, e in enumerate(events)}
    event = np.array([pos.get(x, -1) for x in A.labels], INDEX).reshape(-1)
    image = np.array([image_of[i] if i >= 0 else -1 for i in event.tolist()], INDEX).reshape(-1)
    return WorldIndex(A, event, image, images)


@dataclass(frozen=True, eq=False)
class WorldIndex:
    """W's transitions numbered as the instance numbers them.

    ``event[k]`` and ``image[k]`` are the event and image numbers of W's
    label ``k`` (-1 for a label of the alphabet that no edge carries);
    ``images`` the image names.  :attr:`steps` and :attr:`posts` are
    ``Instance.world_steps`` and ``Instance.world_posts``, rows made on
    first use.
    """

    A: GraphArrays
    event: np.ndarray
    image: np.ndarray
    images: tuple

    @cached_property
    def rows(self) -> tuple:
        """(ptr, event, image, target) of W's CSR adjacency as lists."""
        o = self.A.out
        return o.ptr.tolist(), self.event[o.lab].tolist(), self.image[o.lab].tolist(), \
            o.end.tolist()

    @cached_property
    def steps(self) -> Mapping:
        """w → ((event, image, w'), ...), as ``Instance.world_steps`` (events increasing)."""
        return _Rows(self, self._step_row)

    @cached_property
    def posts(self) -> Mapping:
        """w → {image: (w', ...)}, as ``Instance.world_posts``."""
        return _Rows(self, self._post_row)

    def _step_row(self, w) -> tuple:
        i = self.A.positions[w]
        ptr, ev, img, dst = self.rows
        a, b = ptr[i], ptr[i + 1]
        names = self.A.names
        return tuple(zip(ev[a:b], img[a:b], [names[t] for t in dst[a:b]]))

    def _post_row(self, w) -> dict:
        out: dict = {}
        for _, x, w2 in self.steps[w]:
            out.setdefault(x, []).append(w2)
        return {x: tuple(ts) for x, ts in out.items()}

    def successors(self, ws: np.ndarray) -> tuple:
        """For the vertex indices ``ws``: (row, event, image, target) of each transition,
        rows in the order of ``ws``, events increasing within a row."""
        o = self.A.out
        counts = o.ptr[ws + 1] - o.ptr[ws]
        row = np.repeat(np.arange(len(ws), dtype=INDEX), counts)
        starts = np.repeat(o.ptr[ws] - np.cumsum(counts) + counts, counts)
        k = starts + np.arange(len(row), dtype=INDEX)
        lab = o.lab[k]
        return row, self.event[lab], self.image[lab], o.end[k]


class _Rows(Mapping):
    """w → row(w) over W's vertices, each row made on first use."""

    def __init__(self, X: WorldIndex, row):
        self.X, self.row, self.made = X, row, {}

    def __getitem__(self, w):
        row = self.made.get(w)
        if row is None:
            row = self.made[w] = self.row(w)
        return row

    def __iter__(self):
        return iter(self.X.A.names)

    def __len__(self) -> int:
        return self.X.A.n


def _explore(X: WorldIndex, b0: int, next_belief, clock) -> tuple:
    """The reachable pairs (w, b) from (W's start, ``b0``), breadth first by generations
    (module docstring).  ``next_belief(b, x)`` (arrays) gives the belief after image x.

    Returns (w, b, src, event, dst): the pairs' world vertices and beliefs in
    state order, and the edges in the reference's order.
    """
    n = X.A.n
    w0 = int(X.A.initial[0])
    seen = {b0 * n + w0: 0}
    fw, fb = np.array([w0], INDEX), np.array([b0], INDEX)
    all_w, all_b, out_s, out_e, out_t = [fw], [fb], [], [], []
    base = 0
    while len(fw):
        clock.ticks(len(fw))
        row, e, x, w2 = X.successors(fw)
        b2 = next_belief(fb[row], x)
        known = len(seen)
        put = seen.setdefault                   # a new pair gets the next number
        ids = np.fromiter((put(k, len(seen)) for k in (b2 * n + w2).tolist()), INDEX, len(w2))
        fresh = np.flatnonzero(ids >= known)
        _, first = np.unique(ids[fresh], return_index=True)
        at = fresh[first]                       # where each new pair is first met
        fw, fb = w2[at], b2[at]
        all_w.append(fw)
        all_b.append(fb)
        out_s.append(base + row)
        out_e.append(e)
        out_t.append(ids)
        base = known                            # the new frontier's first number
    return (np.concatenate(all_w), np.concatenate(all_b), _joined(out_s), _joined(out_e),
            _joined(out_t))


def _joined(parts: list) -> np.ndarray:
    return np.concatenate(parts) if parts else np.zeros(0, INDEX)


def explore_world(X: WorldIndex, clock) -> tuple:
    """``Instance.world_graph``'s (states, edges): W's reachable part, breadth first."""
    ws, _, s, e, t = _explore(X, 0, lambda b, x: np.zeros(len(b), INDEX), clock)
    names = X.A.names
    return tuple(names[w] for w in ws.tolist()), tuple(zip(s.tolist(), e.tolist(), t.tolist()))


def explore_model(X: WorldIndex, W, observer, preimage: dict, clock) -> tuple:
    """The (states, edges) of M = W ⊗ h⁻¹⟨SDE(I)⟩'s reachable part, as the reference's
    ``_explore`` gives them: states (w, B) with B a frozenset (``frozenset()`` once the
    stream has left L(I)), edges (source, event, target) in breadth-first order."""
    beliefs = _Beliefs(X, W, observer, preimage)
    ws, bs, s, e, t = _explore(X, beliefs.b0, beliefs.after, clock)
    names, sets = X.A.names, beliefs.sets()
    states = tuple(zip([names[w] for w in ws.tolist()], [sets[b] for b in bs.tolist()]))
    return states, tuple(zip(s.tolist(), e.tolist(), t.tolist()))


def model_moves(edges: tuple, n: int):
    """``moves(m)``: the (event, target) pairs of M's state m, for edges whose sources
    do not decrease (as :func:`explore_model` lists them)."""
    src = np.fromiter((s for s, _, _ in edges), INDEX, len(edges))
    ptr = np.searchsorted(src, np.arange(n + 1, dtype=INDEX)).tolist()
    pairs = [(e, t) for _, e, t in edges]
    return lambda m: pairs[ptr[m]:ptr[m + 1]]


class _Beliefs:
    """The observer's beliefs B, numbered in order of first use; B = ∅ is number 0.

    The world observer's B are sorted arrays of W's vertex indices, stepped
    on W's arrays; another observer's B are what its ``step`` returns.
    """

    def __init__(self, X: WorldIndex, W, observer, preimage: dict):
        self.X, self.W, self.observer, self.preimage = X, W, observer, preimage
        self.on_arrays = isinstance(observer, WorldObserver)
        self.width = max(1, len(X.images))
        self.index: dict = {}
        self.members: list = []
        self.memo: dict = {}
        if self.on_arrays:
            self._intern(np.zeros(0, INDEX))
            self.b0 = self._intern(np.array(X.A.initial, INDEX))
        else:
            self._intern(frozenset())
            self.b0 = self._intern(frozenset(observer.initial(W)))

    def _intern(self, B) -> int:
        key = B.tobytes() if self.on_arrays else B
        i = self.index.get(key)
        if i is None:
            i = self.index[key] = len(self.members)
            self.members.append(B)
        return i

    def _step(self, key: int) -> int:
        b, x = divmod(key, self.width)
        if b == 0:                              # outside L(I) for good
            return 0
        B = self.members[b]
        if self.on_arrays:
            _, _, img, t = self.X.successors(B)
            return self._intern(distinct(t[img == x]))
        return self._intern(frozenset(self.observer.step(self.W, B, self.X.images[x],
                                                         self.preimage)))

    def after(self, b: np.ndarray, x: np.ndarray) -> np.ndarray:
        """The belief after image ``x`` from belief ``b``, element by element."""
        keys, inverse = np.unique(b * self.width + x, return_inverse=True)
        memo = self.memo
        out = []
        for k in keys.tolist():
            v = memo.get(k)
            if v is None:
                v = memo[k] = self._step(k)
            out.append(v)
        return np.array(out, INDEX)[inverse.reshape(-1)]

    def sets(self) -> list:
        """Each belief as a frozenset (of world vertices for the world observer)."""
        if not self.on_arrays:
            return self.members
        names = self.X.A.names
        return [frozenset(names[i] for i in B.tolist()) for B in self.members]
