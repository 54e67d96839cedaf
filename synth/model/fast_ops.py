"""The section 1–2 algorithms on :class:`~synth.model.arrays.GraphArrays` (MODEL §1, §2).

The same answers as the reference algorithms of :mod:`synth.model.ops`
and :mod:`synth.model.closure`, which read the dict-of-dicts adjacency of a
:class:`~synth.model.pgraph.PGraph`, computed on the arrays with numpy: one
step handles a whole frontier of vertices at once.

Functions
---------
plainly_state_determined, closure_colours, sde_sets, product_arrays

>>> from synth.model.arrays import arrays_of
>>> from synth.model.pgraph import ACT, OBS, PGraph
>>> w = PGraph.build({"s": ACT, "o": OBS, "g": ACT, "d": OBS}, ["s"],
...                  [("s", "o", "go"), ("s", "d", "jump"), ("o", "g", "ok")])
>>> A = arrays_of(w)
>>> colour, policy = closure_colours(A, np.array([False, False, True, False]))
>>> colour.tolist(), [A.labels[x] if x >= 0 else None for x in policy.tolist()]
([1, 1, 1, 2], ['go', None, None, None])
"""

from __future__ import annotations

import numpy as np

from synth.model.arrays import INDEX, GraphArrays

__all__ = ["incident", "plainly_state_determined", "closure_colours", "sde_sets",
           "product_arrays", "GREY", "GREEN", "RED"]

GREY, GREEN, RED = 0, 1, 2

#: Frontiers smaller than this are stepped vertex by vertex in Python (a numpy call
#: costs microseconds whatever its size: a long chain of tiny frontiers would pay it
#: once per vertex).
_SMALL = 48


def plainly_state_determined(A: GraphArrays) -> bool:
    """One initial vertex and at most one target per (vertex, label): then G is
    state-determined (MODEL §1) without a search (the converse needs
    :func:`synth.model.ops.state_determined_witness`)."""
    return len(A.initial) == 1 and A.single_targets


def incident(ptr: np.ndarray, vs: np.ndarray) -> np.ndarray:
    """The CSR entry indices ``ptr[v]:ptr[v+1]`` of each v of ``vs``, concatenated in the
    order of ``vs``."""
    starts = ptr[vs]
    lens = ptr[vs + 1] - starts
    total = int(lens.sum())
    if total == 0:
        return np.zeros(0, INDEX)
    offs = np.repeat(starts - np.cumsum(lens) + lens, lens)
    return offs + np.arange(total, dtype=INDEX)


def closure_colours(A: GraphArrays, goal: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The colours of MODEL §2 and the policy π, as :func:`synth.model.closure.closure` gives
    them for a state-determined world.

    Returns ``(colour, policy)``: ``colour[v]`` is GREY, GREEN or RED;
    ``policy[v]`` the label index π chose for a green non-goal ``act`` vertex
    (else -1).  ``goal`` is a boolean array over the vertices.

    The reference runs a FIFO queue; here the queue is taken a generation
    at a time (the vertices coloured while the previous generation was
    processed, in the order they were coloured), with the same result: within
    a generation the events (t, u) for u a predecessor of t come in queue
    order of t, then increasing u; an uncoloured u takes the colour of its
    first decisive event (an ``act`` u with a green t, an ``obs`` u with a red
    t) or of the event that brings its counter to zero, whichever comes first.
    Queue positions follow, and π[u] is the smallest label of u leading to a
    vertex green before u (what the reference's ``min`` sees at that moment).
    Time O(|V| + |E|) plus a constant number of numpy calls per generation;
    generations smaller than ``_SMALL`` run the reference's loop on lists.
    """
    n = A.n
    o, r = A.out, A.into
    act = A.act
    count = np.diff(o.ptr)
    colour = np.zeros(n, np.int8)
    qpos = np.full(n, -1, INDEX)
    frontier = np.flatnonzero(goal | (count == 0)).astype(INDEX)
    colour[frontier] = np.where(goal[frontier], GREEN, RED)
    qpos[frontier] = np.arange(len(frontier))
    placed = len(frontier)
    remaining = count.astype(INDEX)
    lists = None
    while len(frontier):
        if len(frontier) < _SMALL:
            if lists is None:
                lists = (r.ptr.tolist(), r.end.tolist(), act.tolist())
            frontier, placed = _python_generation(frontier, lists, colour, remaining, qpos,
                                                  placed)
        else:
            frontier, placed = _numpy_generation(frontier, r, act, colour, remaining, qpos,
                                                 placed)
    src = o.owner()
    t = o.end
    cand = act[src] & (colour[src] == GREEN) & ~goal[src] & (colour[t] == GREEN) \
        & (qpos[t] < qpos[src])
    policy = np.full(n, -1, INDEX)
    us, first = np.unique(src[cand], return_index=True)   # sorted by (source, label)
    policy[us] = o.lab[cand][first]
    return colour, policy


def _numpy_generation(frontier, r, act, colour, remaining, qpos, placed):
    """One generation with numpy: the work is O(the frontier's in-transitions)."""
    idx = incident(r.ptr, frontier)
    u = r.end[idx]
    c = np.repeat(colour[frontier], r.ptr[frontier + 1] - r.ptr[frontier])
    live = colour[u] == GREY
    pos = np.flatnonzero(live)                         # event positions, in queue order
    u, c = u[live], c[live]
    touched, inv = np.unique(u, return_inverse=True)
    inv = inv.ravel()
    m = len(touched)
    big = np.iinfo(INDEX).max
    decisive = np.where(act[u], c == GREEN, c == RED)
    first = np.full(m, big, INDEX)
    vs, at = np.unique(inv[decisive], return_index=True)   # positions increase
    first[vs] = pos[decisive][at]
    ci, cp = inv[~decisive], pos[~decisive]
    order = np.argsort(ci * len(ci) + np.arange(len(ci)))   # by vertex, queue order within
    ci, cp = ci[order], cp[order]
    done = np.full(m, big, INDEX)
    if len(ci):
        starts = np.flatnonzero(np.r_[True, ci[1:] != ci[:-1]])
        sizes = np.diff(np.r_[starts, len(ci)])
        vs = ci[starts]
        need = remaining[touched[vs]]
        hit = need <= sizes
        done[vs[hit]] = cp[starts[hit] + need[hit] - 1]
        remaining[touched[vs]] -= sizes                # matters only for the uncoloured
    when = np.minimum(first, done)
    got = when < big
    new, when, by_first = touched[got], when[got], (first <= done)[got]
    colour[new] = np.where(by_first == act[new], GREEN, RED)
    new = new[np.argsort(when, kind="stable")]
    qpos[new] = placed + np.arange(len(new))
    return new, placed + len(new)


def _python_generation(frontier, lists, colour, remaining, qpos, placed):
    """One generation as the reference's queue loop does it, on lists.  An ``act`` u
    turns green with its first green t and red with its last red one, an ``obs`` u
    red with its first red t and green with its last green one: u always takes the
    colour of the t that decides it."""
    ptr, src, act = lists
    new = []
    for t in frontier.tolist():
        ct = colour[t]
        for k in range(ptr[t], ptr[t + 1]):
            u = src[k]
            if colour[u]:
                continue
            if (ct == GREEN) != act[u]:        # a counter event: wait for the last one
                remaining[u] -= 1
                if remaining[u]:
                    continue
            colour[u] = ct                     # u takes the colour of t, either way
            new.append(u)
    new = np.array(new, INDEX)
    qpos[new] = placed + np.arange(len(new))
    return new, placed + len(new)


def sde_sets(A: GraphArrays) -> tuple[list, np.ndarray, np.ndarray, np.ndarray]:
    """The subset construction of MODEL §1 on arrays, as :func:`synth.model.ops.sde` builds it.

    Returns ``(sets, src, lab, dst)``: ``sets[i]`` is the i-th reached set
    (a tuple of vertex indices, increasing), in the reference's breadth-first
    order; each transition S → T on label x is ``(src, lab, dst)`` = set
    indices and label index, in the order the reference finds them (sets in
    order, labels increasing within a set).  A generation of sets is expanded
    with numpy; the new sets are interned in a dict, one lookup per
    (set, label) of the generation.
    """
    o, n, L = A.out, A.n, max(1, len(A.labels))
    first = tuple(A.initial.tolist())
    sets = [first]
    seen = {first[0] if len(first) == 1 else first: 0}
    frontier = [0]
    out_s, out_x, out_t = [], [], []
    while frontier:
        members = [sets[s] for s in frontier]
        sizes = np.fromiter(map(len, members), INDEX, len(members))
        flat = np.fromiter((v for m in members for v in m), INDEX, int(sizes.sum()))
        rank = np.repeat(np.arange(len(members), dtype=INDEX), sizes)
        idx = incident(o.ptr, flat)
        r = np.repeat(rank, o.ptr[flat + 1] - o.ptr[flat])
        key = np.unique((r * L + o.lab[idx]) * n + o.end[idx])
        if not len(key):
            break
        rx, t = np.divmod(key, n)
        r, x = np.divmod(rx, L)
        cut = np.flatnonzero(np.r_[True, rx[1:] != rx[:-1]]).tolist() + [len(rx)]
        t, r, x = t.tolist(), r.tolist(), x.tolist()
        new = []
        for a, b in zip(cut, cut[1:]):
            k = t[a] if b - a == 1 else tuple(t[a:b])
            i = seen.get(k)
            if i is None:
                i = seen[k] = len(sets)
                sets.append((k,) if b - a == 1 else k)
                new.append(i)
            out_s.append(frontier[r[a]])
            out_x.append(x[a])
            out_t.append(i)
        frontier = new
    return sets, np.array(out_s, INDEX), np.array(out_x, INDEX), np.array(out_t, INDEX)


def product_arrays(G: GraphArrays, H: GraphArrays, rank=None) -> tuple:
    """The reachable part of G ⊗ H (MODEL §1) for G, H plainly state-determined, as
    :func:`synth.model.ops.product` builds it.

    Returns ``((g, h), src, lab, dst, labels, found)``: pair i is the vertex
    indices ``(g[i], h[i])``, in the reference's breadth-first order, numbered
    by :class:`_PairIndex` (no Python object per pair); transitions between
    pair indices on ``labels[lab]`` (the labels both have, sorted); ``found``
    the transition that first reached each pair (-1 for the initial pairs),
    the edges of the breadth-first tree.  Requires at most one target per
    (vertex, label) in each (see :func:`plainly_state_determined`), so each
    pair has one successor per shared label.  ``rank`` (an array over the
    shared labels) orders the labels at a pair instead of their names (the
    stream search orders them by image).
    """
    go, ho = G.out, H.out
    shared = sorted(set(G.labels) & set(H.labels))
    g_of = {x: k for k, x in enumerate(G.labels)}
    h_of = {x: k for k, x in enumerate(H.labels)}
    to_h = np.full(max(1, len(G.labels)), -1, INDEX)
    to_s = np.full(max(1, len(G.labels)), -1, INDEX)
    for k, x in enumerate(shared):
        to_h[g_of[x]], to_s[g_of[x]] = h_of[x], k
    succ = _Successors(ho, max(1, len(H.labels)))
    fg = np.repeat(G.initial, len(H.initial)).astype(INDEX)
    fh = np.tile(H.initial, len(G.initial)).astype(INDEX)
    index = _PairIndex(G.n, H.n)
    index.ids(fg, fh)
    pairs_g, pairs_h = [fg], [fh]
    out_s, out_x, out_t, found = [], [], [], [np.full(len(fg), -1, INDEX)]
    base = done = 0
    while len(fg):
        idx = incident(go.ptr, fg)
        r = np.repeat(np.arange(len(fg), dtype=INDEX), go.ptr[fg + 1] - go.ptr[fg])
        x, g2 = go.lab[idx], go.end[idx]
        hx = to_h[x]
        h2 = succ(fh[r], hx)
        ok = h2 >= 0
        r, x, g2, h2 = r[ok], to_s[x[ok]], g2[ok], h2[ok]
        order = np.lexsort((x if rank is None else rank[x], r))   # labels in order at a pair
        r, x, g2, h2 = r[order], x[order], g2[order], h2[order]
        ids, at = index.ids(g2, h2)                # at: where each new pair was found first
        found.append(done + at)
        done += len(ids)
        pairs_g.append(g2[at])
        pairs_h.append(h2[at])
        out_s.append(base + r)
        out_x.append(x)
        out_t.append(ids)
        base += len(fg)
        fg, fh = g2[at], h2[at]
    pairs = (np.concatenate(pairs_g), np.concatenate(pairs_h))
    return pairs, _joined(out_s), _joined(out_x), _joined(out_t), shared, np.concatenate(found)


class _Successors:
    """The target of (vertex, label) in a graph with at most one (-1 for none): a dense
    table when vertices × labels is at most a few times the transitions, else a
    binary search over the sorted (vertex, label) keys."""

    def __init__(self, o, labels: int):
        n = len(o.ptr) - 1
        self.labels, self.end = labels, o.end
        self.keys = o.owner() * labels + o.lab        # increasing: sorted by (source, label)
        self.table = None
        if n * labels <= 8 * (len(o.end) + n):
            small = np.int32 if n < 2 ** 31 - 1 else INDEX
            self.table = np.full(n * labels + 1, -1, small)   # the last: for label -1
            self.table[self.keys] = o.end

    def __call__(self, v: np.ndarray, x: np.ndarray) -> np.ndarray:
        want = v * self.labels + x
        if self.table is not None:
            want[x < 0] = len(self.table) - 1
            return self.table[want].astype(INDEX)
        out = np.full(len(want), -1, INDEX)
        if not len(self.keys):
            return out
        at = np.minimum(np.searchsorted(self.keys, want), len(self.keys) - 1)
        hit = (x >= 0) & (self.keys[at] == want)
        out[hit] = self.end[at[hit]]
        return out


class _PairIndex:
    """Numbers for vertex pairs (g, h), 0, 1, 2, ... in order of first mention, without
    a Python object per pair: each g keeps its first pair's h and number in two
    arrays; the pairs of a g after its first (rare when D lies inside W) go to a dict."""

    def __init__(self, n_g: int, n_h: int):
        self.n_h = n_h
        self.h = np.full(n_g, -1, INDEX)
        self.id = np.full(n_g, -1, INDEX)
        self.more: dict = {}
        self.count = 0

    def ids(self, g: np.ndarray, h: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The number of each pair (g[i], h[i]), new pairs numbered in order of first index;
        and the first index of each new pair, in number order.  Only the pairs not
        found in the arrays are sorted (to number them)."""
        home = self.h[g]
        found = np.where(home == h, self.id[g], -1)
        other = np.flatnonzero((found < 0) & (home >= 0))
        if len(other):
            get = self.more.get
            found[other] = [get(k, -1) for k in (g[other] * self.n_h + h[other]).tolist()]
        miss = np.flatnonzero(found < 0)
        if not len(miss):
            return found, miss
        uk, first, inverse = np.unique(g[miss] * self.n_h + h[miss], return_index=True,
                                       return_inverse=True)
        order = np.argsort(first)                  # the new pairs, in order of first mention
        number = np.empty(len(uk), INDEX)
        number[order] = self.count + np.arange(len(uk), dtype=INDEX)
        self.count += len(uk)
        found[miss] = number[inverse.ravel()]
        ug, uh = np.divmod(uk, self.n_h)
        claim = np.flatnonzero(self.h[ug] < 0)
        gs, at = np.unique(ug[claim], return_index=True)   # one pair per g: the array
        self.h[gs], self.id[gs] = uh[claim[at]], number[claim[at]]
        rest = np.setdiff1d(np.arange(len(uk)), claim[at], assume_unique=True)
        if len(rest):
            self.more.update(zip(uk[rest].tolist(), number[rest].tolist()))
        return found, miss[first[order]]


def _joined(parts: list) -> np.ndarray:
    return np.concatenate(parts) if parts else np.zeros(0, INDEX)

