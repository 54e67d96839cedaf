"""Language comparison (MODEL §1, §6) of two p-graphs on arrays, one product for both ways.

For A and B each with one initial vertex and at most one target per
(vertex, label), the reference search of
:func:`synth.model.inclusion.inclusion_witness` for L(A) \\ L(B) visits the
pairs (a, {b}) of A ⊗ B in breadth-first order and stops at the first pair
where A has a label that B lacks; the search for L(B) \\ L(A) visits the same
pairs in the same order (the labels at a pair are the shared ones, in sorted
order, either way).  So one product (:func:`synth.model.fast_ops.product_arrays`)
answers both: the first pair, in its order, where one side has a label the
other lacks, the smallest such label, and the path that found the pair.

Functions
---------
both_witnesses
"""

from __future__ import annotations

import numpy as np

from synth.model.arrays import GraphArrays
from synth.model.fast_ops import plainly_state_determined, product_arrays
from synth.model.fast_solves import first_parents, missing_labels, path_labels

__all__ = ["both_witnesses"]


def both_witnesses(A: GraphArrays, B: GraphArrays) -> tuple[tuple | None, tuple | None]:
    """Shortest words of L(A) \\ L(B) and of L(B) \\ L(A) (label names), each None when
    there is none, as the reference finds them; A and B plainly state-determined
    (:func:`synth.model.fast_ops.plainly_state_determined`)."""
    if not (plainly_state_determined(A) and plainly_state_determined(B)):
        raise ValueError("both_witnesses needs two plainly state-determined graphs")
    (ga, gb), src, lab, dst, labels, _ = product_arrays(A, B)
    n = len(ga)
    parent = first_parents(n, dst, 1)

    def witness(G: GraphArrays, H: GraphArrays, gs: np.ndarray, hs: np.ndarray):
        at, x = missing_labels(G, H, gs, hs)
        if not len(at):
            return None
        return path_labels(parent, src, lab, labels, int(at[0])) + (G.labels[int(x[0])],)

    return witness(A, B, ga, gb), witness(B, A, gb, ga)
