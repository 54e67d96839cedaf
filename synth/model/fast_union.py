"""The disjoint union of p-graphs (MODEL §1) on :class:`~synth.model.arrays.GraphArrays`.

The graph :func:`synth.model.ops.union` builds, as arrays: vertex ``(i, v)``
for each vertex v of the i-th operand, in order; the transitions of each
operand in turn, their vertex indices shifted and their labels renumbered
into the united (sorted) label list; groups of one name united.  Nothing is
made per vertex but the ``(i, v)`` names.

Functions
---------
union_arrays

>>> from synth.model.arrays import ArrayPGraph, arrays_of
>>> from synth.model.pgraph import ACT, OBS, PGraph
>>> g = PGraph.build({"a": ACT, "o": OBS}, ["a"], [("a", "o", "go")])
>>> h = PGraph.build({"a": ACT, "p": OBS}, ["a"], [("a", "p", "run")])
>>> u = ArrayPGraph(union_arrays([arrays_of(g), arrays_of(h)]))
>>> u.vertices, sorted(u.initial), [sorted(e.labels) for e in u.edges]
(((0, 'a'), (0, 'o'), (1, 'a'), (1, 'p')), [(0, 'a'), (1, 'a')], [['go'], ['run']])
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

from synth.model.arrays import INDEX, GraphArrays

__all__ = ["union_arrays"]


def union_arrays(parts: Sequence[GraphArrays]) -> GraphArrays:
    """G_0 ⊎ G_1 ⊎ … of the p-graphs ``parts`` (at least one), as arrays (MODEL §1).

    The alphabets are united; the caller checks what the reference checks
    (one initial type, no event both an action and an observation).
    """
    labels = sorted(set().union(*(A.labels for A in parts)))
    number = {x: k for k, x in enumerate(labels)}
    offsets = np.cumsum([0] + [A.n for A in parts])
    names = [(i, v) for i, A in enumerate(parts) for v in A.names]
    groups: dict = {}
    src, lab, dst, initial = [], [], [], []
    for i, A in enumerate(parts):
        shift = offsets[i]
        renumber = np.array([number[x] for x in A.labels] or [0], INDEX)
        src.append(A.src + shift)
        lab.append(renumber[A.lab])
        dst.append(A.dst + shift)
        initial.append(A.initial + shift)
        for g, members in A.groups.items():
            groups.setdefault(g, []).append(members + shift)
    joined = [np.concatenate(a).astype(INDEX) for a in (src, lab, dst, initial)]
    return GraphArrays(names, np.concatenate([A.act for A in parts]), joined[3], labels,
                       joined[0], joined[1], joined[2],
                       frozenset().union(*(A.actions for A in parts)),
                       frozenset().union(*(A.observations for A in parts)),
                       {g: np.concatenate(ms).astype(INDEX) for g, ms in groups.items()})
