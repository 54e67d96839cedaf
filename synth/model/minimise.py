"""Minimisation of p-graphs and filters (MODEL §1).

The smallest state-determined graph with the language of G: trim (or SDE),
then Moore partition refinement, states of different types kept apart in a
p-graph.
"""

from __future__ import annotations

from synth.model.ops import is_state_determined, sde, trim
from synth.model.pgraph import ACT, PGraph
from synth.model.primitives import check_graph, merged_edges, new_filter, new_pgraph

__all__ = ["minimise"]


def minimise(G):
    """The smallest state-determined graph with the language of G (MODEL §1).

    Parameters
    ----------
    G : PGraph or Filter
        Normally state-determined; if not, SDE(G) is minimised.

    Returns
    -------
    PGraph or Filter
        Same class.  Vertices are representatives (the first member, in the
        vertex order of trim(G) or SDE(G)) of the classes of equivalent
        states; alphabets kept; groups dropped.  For a p-graph, states of
        different types are never merged (a p-graph must stay well-typed),
        and the result is the smallest state-determined p-graph with
        language L(G).

    Examples
    --------
    >>> from synth.model.inclusion import compare
    >>> from synth.model.pgraph import ACT, OBS, PGraph
    >>> g = PGraph.build({"a": ACT, "o1": OBS, "b": ACT, "o2": OBS}, ["a"],
    ...                  [("a", "o1", "go"), ("o1", "b", "ok"), ("b", "o2", "go"),
    ...                   ("o2", "a", "ok")])
    >>> m = minimise(g)
    >>> m.vertices, compare(m, g).relation
    (('a', 'o1'), 'equal')

    Notes
    -----
    Trim (or SDE), then Moore partition refinement for a partial DFA whose
    states are all accepting (the language is prefix-closed; the missing
    transitions go to an implicit rejecting sink).  The initial partition is
    by type (p-graphs) or trivial (filters); a round splits every block by
    the signature (block, ((x, block(succ(v, x))) for x in sorted labels)).
    Each round costs O(|V| + |E|); at most |V| rounds, typically few.
    """
    check_graph(G)
    G = trim(G) if is_state_determined(G) else sde(G)
    verts = G.vertices
    index = {v: i for i, v in enumerate(verts)}
    n = len(verts)
    out = G._out
    rows = []
    for v in verts:
        r = out[v]
        rows.append([(x, index[r[x][0]]) for x in sorted(r)])
    if isinstance(G, PGraph):
        block = [0 if G.types[v] == ACT else 1 for v in verts]
    else:
        block = [0] * n
    nblocks = len(set(block))
    while True:
        sigs: dict = {}
        new = [0] * n
        for i in range(n):
            sig = (block[i], tuple((x, block[j]) for x, j in rows[i]))
            b = sigs.get(sig)
            if b is None:
                b = sigs[sig] = len(sigs)
            new[i] = b
        block = new
        if len(sigs) == nblocks:
            break
        nblocks = len(sigs)
    rep: dict = {}
    for i in range(n):
        rep.setdefault(block[i], verts[i])
    reps = list(rep.values())
    edges = []
    for i in range(n):
        if verts[i] == rep[block[i]]:  # one representative per block
            u = verts[i]
            for x, j in rows[i]:
                edges.append((u, rep[block[j]], x))
    edges = merged_edges(edges)
    initial = [rep[block[index[v]]] for v in G.initial]
    if isinstance(G, PGraph):
        types = {v: G.types[v] for v in reps}
        return new_pgraph(types, initial, edges, G.actions, G.observations)
    return new_filter(reps, initial, edges, G.alphabet)
