"""Language inclusion and comparison of p-graphs and filters (MODEL §1, §6).

A shortest word of L(A) \\ L(B) by a breadth-first search on the fly over
A and the reached sets of B (:func:`inclusion_witness`), and the relation
of two languages with both witnesses (:func:`compare`, :class:`Comparison`).
Both are part of :mod:`synth.model.ops` too.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass

from synth.model.pgraph import PGraph
from synth.model.primitives import Word, check_graph, ordered_initial, path_word

__all__ = ["inclusion_witness", "compare", "Comparison"]


def inclusion_witness(A, B) -> Word | None:
    """A shortest word of L(A) \\ L(B), or None when L(A) ⊆ L(B) (MODEL §1).

    Parameters
    ----------
    A, B : PGraph or Filter
        Either may be nondeterministic.

    Returns
    -------
    tuple of str or None
        A shortest s ∈ L(A) with V^B_s = ∅, ties broken by sorted label
        order; None if there is none.

    Examples
    --------
    >>> from synth.model.pgraph import ACT, OBS, PGraph
    >>> a = PGraph.build({"a": ACT, "o": OBS}, ["a"], [("a", "o", ["go", "run"]), ("o", "a", "ok")])
    >>> b = PGraph.build({"a": ACT, "o": OBS}, ["a"], [("a", "o", ["go", "run"])])
    >>> inclusion_witness(a, b)
    ('go', 'ok')
    >>> inclusion_witness(b, a) is None
    True

    Notes
    -----
    Breadth-first search on the fly over pairs (a, V^B_s) with a ∈ V^A_s,
    never building SDE(B) in full; B's subset steps are memoised per
    (set, label).  Time O(|V_A| · k · d) where k is the number of reached
    sets of B that are visited (k ≤ |V_B| when B is state-determined).
    """
    check_graph(A, "A")
    check_graph(B, "B")
    b0 = frozenset(B.initial)
    roots = [(a, b0) for a in ordered_initial(A)]
    parent: dict = dict.fromkeys(roots)
    queue = deque(roots)
    memo: dict = {}
    Aout = A._out
    Bout = B._out
    sorted_labels: dict = {}
    while queue:
        state = queue.popleft()
        a, S = state
        row = Aout[a]
        labs = sorted_labels.get(a)
        if labs is None:
            labs = sorted_labels[a] = sorted(row)
        for x in labs:
            key = (S, x)
            T = memo.get(key)
            if T is None:
                if len(S) == 1:
                    for v in S:
                        T = frozenset(Bout[v].get(x, ()))
                else:
                    acc = set()
                    for v in S:
                        ts = Bout[v].get(x)
                        if ts:
                            acc.update(ts)
                    T = frozenset(acc)
                memo[key] = T
            if not T:
                return path_word(parent, state) + (x,)
            for a2 in row[x]:
                t = (a2, T)
                if t not in parent:
                    parent[t] = (state, x)
                    queue.append(t)
    return None


def _array_witnesses(A, B) -> tuple | None:
    """Both witnesses of :func:`compare` from arrays, or None when that does not apply."""
    if not (isinstance(A, PGraph) and isinstance(B, PGraph)):
        return None
    if getattr(A, "arrays", None) is None and getattr(B, "arrays", None) is None:
        return None
    # deferred: numpy (about 0.1 s of start-up) is loaded only for an array-backed graph
    from synth.model.arrays import arrays_of
    from synth.model.fast_inclusion import both_witnesses
    from synth.model.fast_ops import plainly_state_determined
    GA, GB = arrays_of(A), arrays_of(B)
    if not (plainly_state_determined(GA) and plainly_state_determined(GB)):
        return None
    return both_witnesses(GA, GB)


@dataclass(frozen=True)
class Comparison:
    """The result of :func:`compare` (MODEL §6 ``synth compare``).

    ``relation`` is ``"equal"`` (L(A) = L(B)), ``"subset"`` (L(A) ⊂ L(B)),
    ``"superset"`` (L(A) ⊃ L(B)) or ``"incomparable"``; ``a_not_b`` and
    ``b_not_a`` are shortest witnesses of L(A) \\ L(B) and L(B) \\ L(A), or None.
    """

    relation: str
    a_not_b: Word | None
    b_not_a: Word | None


def compare(A, B) -> Comparison:
    """Compare the languages of A and B (MODEL §1, §6).

    Parameters
    ----------
    A, B : PGraph or Filter

    Returns
    -------
    Comparison
        ``relation`` ∈ {"equal", "subset", "superset", "incomparable"} and
        the two shortest witnesses (or None).

    Examples
    --------
    >>> from synth.model.pgraph import ACT, OBS, PGraph
    >>> a = PGraph.build({"a": ACT, "o": OBS}, ["a"], [("a", "o", "go")])
    >>> b = PGraph.build({"a": ACT, "o": OBS}, ["a"], [("a", "o", ["go", "run"])])
    >>> compare(a, b)
    Comparison(relation='subset', a_not_b=None, b_not_a=('run',))
    >>> compare(a, a).relation
    'equal'

    Notes
    -----
    Two calls of :func:`inclusion_witness`; for two p-graphs, one of them read into
    arrays, each with one initial vertex and at most one target per (vertex, label),
    one product on arrays instead, with the same witnesses
    (:func:`synth.model.fast_inclusion.both_witnesses`).
    """
    found = _array_witnesses(A, B)
    if found is not None:
        ab, ba = found
    else:
        ab = inclusion_witness(A, B)
        ba = inclusion_witness(B, A)
    if ab is None and ba is None:
        rel = "equal"
    elif ab is None:
        rel = "subset"
    elif ba is None:
        rel = "superset"
    else:
        rel = "incomparable"
    return Comparison(rel, ab, ba)
