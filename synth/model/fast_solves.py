"""Does a plan solve a problem (MODEL §2, §2.1), decided on the arrays of P ⊗ W.

The verdict of the reference :func:`synth.model.solves.solves` for a plan P
and a world W with at most one target per (vertex, label) each: the
reachable joint states are the pairs of
:func:`synth.model.fast_ops.product_arrays`, in the reference's
breadth-first order, and each check of the reference is one vectorised test
over all of them.  The reference stops at the first violating joint state
in that order; so does the answer here (the same state, reason, event and
witness), and a cycle or a state that reaches no terminal one is looked for
only when nothing else is wrong, as there.

Functions
---------
joint_verdict, Verdict, first_parents, path_labels
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from synth.model.arrays import INDEX, Adjacency, GraphArrays
from synth.model.fast_cyclic import backward_levels
from synth.model.fast_ops import incident, product_arrays

__all__ = ["joint_verdict", "Verdict", "first_parents", "path_labels", "missing_labels"]


@dataclass(frozen=True)
class Verdict:
    """A failure of :func:`joint_verdict`: ``reason`` (one of
    :data:`synth.model.solves.REASONS`), ``witness`` (label names), ``state`` = (p, w)
    vertex indices, ``event`` a label name or None."""

    reason: str
    witness: tuple
    state: tuple
    event: str | None = None


def first_parents(n: int, dst: np.ndarray, roots: int) -> np.ndarray:
    """For each of ``n`` states, the transition (an index into ``dst``) that found it first;
    -1 for the ``roots`` first states (found by none: the search started there)."""
    parent = np.full(n, -1, INDEX)
    found, at = np.unique(dst, return_index=True)
    parent[found] = at
    parent[:roots] = -1
    return parent


def path_labels(parent: np.ndarray, src: np.ndarray, lab: np.ndarray, labels: list,
                state: int) -> tuple:
    """The labels (names) of the path of first transitions from a root to ``state``."""
    out = []
    k = int(parent[state])
    while k >= 0:
        out.append(labels[int(lab[k])])
        k = int(parent[int(src[k])])
    out.reverse()
    return tuple(out)


def missing_labels(G: GraphArrays, H: GraphArrays, gs: np.ndarray,
                   hs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The transitions of G at ``gs[i]`` whose label H lacks at ``hs[i]``, for every i:
    ``(i, label index of G)`` arrays, i increasing, labels increasing within an i (H has
    at most one target per (vertex, label))."""
    go, ho = G.out, H.out
    idx = incident(go.ptr, gs)
    i = np.repeat(np.arange(len(gs), dtype=INDEX), go.ptr[gs + 1] - go.ptr[gs])
    x = go.lab[idx]
    of_h = {y: k for k, y in enumerate(H.labels)}
    to_h = np.array([of_h.get(y, -1) for y in G.labels] or [-1], INDEX)
    LH = max(1, len(H.labels))
    keys = ho.owner() * LH + ho.lab                 # increasing: by (source, label)
    want = hs[i] * LH + to_h[x]
    if len(keys):
        at = np.minimum(np.searchsorted(keys, want), len(keys) - 1)
        has = (to_h[x] >= 0) & (keys[at] == want)
    else:
        has = np.zeros(len(want), bool)
    return i[~has], x[~has]


def _first(mask: np.ndarray) -> int:
    hit = np.flatnonzero(mask)
    return int(hit[0]) if len(hit) else -1


def joint_verdict(P: GraphArrays, W: GraphArrays, goal: np.ndarray, terminal: np.ndarray,
                  strong_cyclic: bool) -> Verdict | None:
    """The first failure of the plan P on the world W (MODEL §2, §2.1), or None when P
    solves (W, V_goal); ``goal`` and ``terminal`` are boolean arrays over W's and P's
    vertices.  Both must have at most one target per (vertex, label)."""
    for p in P.initial.tolist():
        for w in W.initial.tolist():
            if P.act[p] != W.act[w]:
                return Verdict("type-mismatch", (), (p, w))
    (pg, pw), src, lab, dst, labels, _ = product_arrays(P, W)
    n = len(pg)
    term, act = terminal[pg], P.act[pg]
    # at an act p, an action of P the world lacks; at a non-terminal obs p, an
    # observation of W the plan lacks: the smallest of the first such state
    bad_p, bad_x = missing_labels(P, W, pg, pw)
    keep = act[bad_p]
    unsafe_at, unsafe_x = bad_p[keep], bad_x[keep]
    bad_w, bad_y = missing_labels(W, P, pw, pg)
    keep = ~act[bad_w] & ~term[bad_w]
    unhandled_at, unhandled_x = bad_w[keep], bad_y[keep]
    local = np.zeros(n, bool)
    local[unsafe_at] = local[unhandled_at] = True
    stuck = ~term & (np.bincount(src, minlength=n) == 0)
    wrong = local | (term & ~goal[pw]) | stuck
    parent = first_parents(n, dst, len(P.initial) * len(W.initial))
    s = _first(wrong)
    if s >= 0:
        state, path = (int(pg[s]), int(pw[s])), path_labels(parent, src, lab, labels, s)
        if local[s]:
            if act[s]:
                return Verdict("unsafe-action", path, state,
                               P.labels[int(unsafe_x[np.searchsorted(unsafe_at, s)])])
            return Verdict("unhandled-observation", path, state,
                           W.labels[int(unhandled_x[np.searchsorted(unhandled_at, s)])])
        return Verdict("terminal-not-goal" if term[s] else "dead-end", path, state)
    inner = ~term[src]                              # the steps of non-terminal states
    if strong_cyclic:
        s = _first(_reaches_none(n, src[inner], dst[inner], term))
        reason = "goal-unreachable"
    else:
        on = inner & ~term[dst]
        s = _first(_on_cycle(n, src[on], dst[on]))
        reason = "cycle"
    if s < 0:
        return None
    return Verdict(reason, path_labels(parent, src, lab, labels, s), (int(pg[s]), int(pw[s])))


def _reaches_none(n: int, src: np.ndarray, dst: np.ndarray, term: np.ndarray) -> np.ndarray:
    """The states from which no terminal state is reachable along (src → dst)."""
    order = np.argsort(dst, kind="stable")
    ptr = np.zeros(n + 1, INDEX)
    np.cumsum(np.bincount(dst, minlength=n), out=ptr[1:])
    back = Adjacency(ptr, src[order], np.zeros(len(order), INDEX))
    return backward_levels(back, np.flatnonzero(term).astype(INDEX), ~term) < 0


def _on_cycle(n: int, src: np.ndarray, dst: np.ndarray) -> np.ndarray:
    """The states on a cycle of the graph (src → dst): in a strongly connected component of
    two or more states, or with a step to themselves (scipy's linear-time components)."""
    # deferred: scipy is loaded only for a plan checked on arrays
    from scipy.sparse import csr_matrix
    from scipy.sparse.csgraph import connected_components
    on = np.zeros(n, bool)
    on[src[src == dst]] = True
    if len(src):
        g = csr_matrix((np.ones(len(src), np.int32), (src, dst)), shape=(n, n))
        _, comp = connected_components(g, directed=True, connection="strong")
        on |= np.bincount(comp)[comp] > 1
    return on
