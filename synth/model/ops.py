"""Operations on p-graphs and filters (MODEL §1).

Reached sets and executions, state-determinacy and the subset construction
SDE, disjoint union, product, image and preimage under a label map, and
trimming.  Language inclusion with shortest witnesses and comparison live in
:mod:`synth.model.inclusion` (and are importable from here too), minimisation
in :mod:`synth.model.minimise`, the shared primitives in
:mod:`synth.model.primitives`.

Every function works on :class:`~synth.model.pgraph.PGraph` and on
:class:`~synth.model.pgraph.Filter` unless its docstring says otherwise; none
mutates its arguments.  Languages are prefix-closed: L(G) is the set of words
s with a non-empty reached set V_s.

Determinism
-----------
Searches are breadth-first, so witnesses are shortest.  Initial vertices are
visited in the graph's vertex order and the labels at a vertex in sorted
order, so results (witnesses, vertex orders of constructed graphs) repeat
from run to run, independently of ``PYTHONHASHSEED``.

Functions
---------
reached, is_execution, state_determined_witness, is_state_determined, sde,
union, product, joint_steps, image, preimage, trim; from synth.model.inclusion:
inclusion_witness, compare; for the other model modules: ordered_initial, path_word,
new_pgraph (from synth.model.primitives)

>>> from synth.model.pgraph import ACT, OBS, PGraph
>>> g = PGraph.build({"a": ACT, "o1": OBS, "o2": OBS}, ["a"],
...                  [("a", "o1", "go"), ("a", "o2", "go")])
>>> state_determined_witness(g)
('go',)
>>> d = sde(g)
>>> is_state_determined(d), compare(g, d).relation
(True, 'equal')
"""

from __future__ import annotations

import weakref
from collections import deque
from typing import Iterable, Iterator, Mapping

from synth.errors import InputError
from synth.model.inclusion import compare, inclusion_witness
from synth.model.pgraph import Edge, Filter, PGraph
from synth.model.primitives import (Word, check_graph, new_filter, new_pgraph, ordered_initial,
                                    path_word)

__all__ = ["reached", "is_execution", "state_determined_witness", "is_state_determined",
           "sde", "union", "product", "joint_steps", "image", "preimage", "inclusion_witness",
           "compare", "trim", "ordered_initial", "path_word", "new_pgraph"]


def _step(G, S: Iterable, x: str) -> frozenset:
    """V_{s·x} from S = V_s."""
    out = set()
    for v in S:
        ts = G.out(v).get(x)
        if ts:
            out.update(ts)
    return frozenset(out)


# ----------------------------------------------------------------------------
# reached sets, executions

def reached(G, word: Iterable[str]) -> frozenset:
    """The reached set V_s of ``word`` in ``G`` (MODEL §1).

    Parameters
    ----------
    G : PGraph or Filter
    word : iterable of str
        The word s, e.g. a tuple of event names.

    Returns
    -------
    frozenset
        V_s = the vertices some run on s ends at; empty iff s ∉ L(G).

    Examples
    --------
    >>> from synth.model.pgraph import ACT, OBS, PGraph
    >>> g = PGraph.build({"a": ACT, "o": OBS}, ["a"], [("a", "o", "go"), ("o", "a", "ok")])
    >>> sorted(reached(g, ("go",)))
    ['o']
    >>> reached(g, ("ok",))
    frozenset()
    >>> reached(g, ()) == g.initial
    True

    Notes
    -----
    V_ε = V0, V_{s·e} = ⋃_{v ∈ V_s} succ(v, e).  Time O(|s| · |V| · d) with
    d the largest number of e-successors of a vertex; it stops early once
    the set is empty.
    """
    S = frozenset(G.initial)
    for x in word:
        if not S:
            break
        S = _step(G, S, x)
    return S


def is_execution(G, word: Iterable[str]) -> bool:
    """Whether ``word`` is an execution of ``G``, i.e. s ∈ L(G) (MODEL §1).

    Parameters
    ----------
    G : PGraph or Filter
    word : iterable of str

    Returns
    -------
    bool
        True iff the reached set V_s is non-empty.

    Examples
    --------
    >>> from synth.model.pgraph import ACT, OBS, PGraph
    >>> g = PGraph.build({"a": ACT, "o": OBS}, ["a"], [("a", "o", "go"), ("o", "a", "ok")])
    >>> is_execution(g, ("go", "ok", "go")), is_execution(g, ("ok",)), is_execution(g, ())
    (True, False, True)

    Notes
    -----
    Same as ``bool(reached(G, word))``; O(|s| · |V| · d).
    """
    return bool(reached(G, word))


# ----------------------------------------------------------------------------
# state-determinacy and SDE

def state_determined_witness(G) -> Word | None:
    """A shortest execution reaching two or more vertices, or None (MODEL §1).

    Parameters
    ----------
    G : PGraph or Filter

    Returns
    -------
    tuple of str or None
        A shortest s with |V_s| ≥ 2 (``()`` when |V0| ≥ 2), ties broken by
        the sorted order of labels; None when G is state-determined.

    Examples
    --------
    >>> from synth.model.pgraph import ACT, OBS, PGraph
    >>> g = PGraph.build({"a": ACT, "o1": OBS, "o2": OBS, "b": ACT}, ["a"],
    ...                  [("a", "o1", "go"), ("o1", "b", "ok"), ("b", "o1", "go"),
    ...                   ("b", "o2", "go")])
    >>> state_determined_witness(g)
    ('go', 'ok', 'go')
    >>> state_determined_witness(PGraph.build({"a": ACT, "b": ACT}, ["a", "b"], []))
    ()
    >>> state_determined_witness(PGraph.build({"a": ACT}, ["a"], [])) is None
    True

    Notes
    -----
    Breadth-first search over reached sets.  Until a witness is found every
    reached set is a singleton, so the search visits each vertex at most
    once: O(|V| + |E|·log d) time (labels at a vertex are sorted once).  A
    graph with one initial vertex and at most one target per (vertex, label)
    anywhere is state-determined without the search, and the answer is
    remembered per graph (graphs are immutable), so checking a large world
    again costs nothing.
    """
    try:
        return _WITNESSES[G]
    except KeyError:
        found = _WITNESSES[G] = _witness(G)
        return found


_WITNESSES: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def _witness(G) -> Word | None:
    if getattr(G, "arrays", None) is not None:
        # deferred: numpy (about 0.1 s of start-up) is loaded only for an array-backed graph
        from synth.model.fast_ops import plainly_state_determined
        if plainly_state_determined(G.arrays):
            return None
    init = ordered_initial(G)
    if len(init) >= 2:
        return ()
    out = G._out
    if all(len(ts) == 1 for row in out.values() for ts in row.values()):
        return None
    root = init[0]
    parent: dict = {root: None}
    queue = deque([root])
    while queue:
        v = queue.popleft()
        row = G.out(v)
        for x in sorted(row):
            ts = row[x]
            if len(ts) >= 2:
                return path_word(parent, v) + (x,)
            t = ts[0]
            if t not in parent:
                parent[t] = (v, x)
                queue.append(t)
    return None


def is_state_determined(G) -> bool:
    """Whether |V_s| ≤ 1 for every word s (MODEL §1).

    Parameters
    ----------
    G : PGraph or Filter

    Returns
    -------
    bool

    Examples
    --------
    >>> from synth.model.pgraph import ACT, OBS, PGraph
    >>> is_state_determined(PGraph.build({"a": ACT, "o": OBS}, ["a"], [("a", "o", "go")]))
    True

    Notes
    -----
    ``state_determined_witness(G) is None``; O(|V| + |E|·log d).
    """
    return state_determined_witness(G) is None


def sde(G):
    """The state-determined expansion SDE(G): the subset construction (MODEL §1).

    Parameters
    ----------
    G : PGraph or Filter

    Returns
    -------
    PGraph or Filter
        Same class as ``G``.  Vertices are the non-empty reached sets V_s
        (as ``frozenset``s of G's vertices) reachable from V0, in
        breadth-first order; the initial vertex is ``frozenset(G.initial)``;
        an edge S → T carries x iff T = V_{s·x} for S = V_s.  For a p-graph
        the type of S is the common type of its members; the alphabets are
        kept; groups are dropped (they name G's vertices, not sets of them).
        L(SDE(G)) = L(G) and SDE(G) is state-determined.

    Raises
    ------
    InputError
        If a reached set of a p-graph mixes types (impossible in a valid
        p-graph, whose V0 has one type and whose edges alternate).

    Examples
    --------
    >>> from synth.model.pgraph import ACT, OBS, PGraph
    >>> g = PGraph.build({"a": ACT, "o1": OBS, "o2": OBS}, ["a"],
    ...                  [("a", "o1", "go"), ("a", "o2", ["go", "run"])])
    >>> d = sde(g)
    >>> [sorted(v) for v in d.vertices]
    [['a'], ['o1', 'o2'], ['o2']]
    >>> sorted(d.succ(frozenset({"a"}), "go")) == [frozenset({"o1", "o2"})]
    True

    Notes
    -----
    Breadth-first subset construction with the labels of each set sorted
    once.  Time O(Σ_S Σ_{v∈S} deg(v)) over the constructed sets S — at most
    exponential in |V|, linear when G is already state-determined.
    """
    check_graph(G)
    if getattr(G, "arrays", None) is not None:
        return _array_sde(G)
    is_pg = isinstance(G, PGraph)
    root = frozenset(G.initial)
    seen = {root: None}
    order = [root]
    queue = deque([root])
    edges = []
    out = G._out
    while queue:
        S = queue.popleft()
        if len(S) == 1:
            for v in S:
                rows = out[v]
        else:
            rows = {}
            for v in S:
                for x, ts in out[v].items():
                    acc = rows.get(x)
                    if acc is None:
                        rows[x] = set(ts)
                    else:
                        acc.update(ts)
        by: dict = {}
        for x in sorted(rows):
            T = frozenset(rows[x])
            if T not in seen:
                seen[T] = None
                order.append(T)
                queue.append(T)
            xs = by.get(T)
            if xs is None:
                by[T] = [x]
            else:
                xs.append(x)
        for T, xs in by.items():
            edges.append(Edge(S, T, frozenset(xs)))
    if is_pg:
        types = {}
        for S in order:
            ts = {G.types[v] for v in S}
            if len(ts) != 1:
                raise InputError("a reached set mixes act and obs vertices", key="vertices",
                                 value=sorted(map(str, S)))
            types[S] = ts.pop()
        return new_pgraph(types, [root], edges, G.actions, G.observations)
    return new_filter(order, [root], edges, G.alphabet)


def _array_sde(G):
    """:func:`sde` on arrays (:func:`synth.model.fast_ops.sde_sets`): the same graph."""
    # deferred: numpy (about 0.1 s of start-up) is loaded only for an array-backed graph
    import numpy as np
    from synth.model.arrays import ArrayPGraph, GraphArrays
    from synth.model.fast_ops import sde_sets
    A = G.arrays
    sets, src, lab, dst = sde_sets(A)
    names = A.names
    vertices = [frozenset(names[i] for i in S) for S in sets]
    act = A.act[np.array([S[0] for S in sets], dtype=np.int64)]
    return ArrayPGraph(GraphArrays(vertices, act, np.zeros(1, np.int64), A.labels, src, lab, dst,
                                   G.actions, G.observations))


def _array_product(G, H):
    """:func:`product` on arrays (:func:`synth.model.fast_ops.product_arrays`): the same
    graph for two plainly state-determined p-graphs, else None."""
    # deferred: numpy (about 0.1 s of start-up) is loaded only for an array-backed graph
    import numpy as np
    from synth.model.arrays import ArrayPGraph, GraphArrays
    from synth.model.fast_ops import plainly_state_determined, product_arrays
    if not (plainly_state_determined(G.arrays) and plainly_state_determined(H.arrays)):
        return None
    A, B = G.arrays, H.arrays
    (gs, hs), src, lab, dst, labels, _ = product_arrays(A, B)
    an, bn = A.names, B.names
    vertices = [(an[g], bn[h]) for g, h in zip(gs.tolist(), hs.tolist())]
    act = A.act[gs]
    roots = np.arange(len(A.initial) * len(B.initial), dtype=np.int64)
    return ArrayPGraph(GraphArrays(vertices, act, roots, labels, src, lab, dst,
                                   G.actions & H.actions, G.observations & H.observations))


def _array_union(graphs):
    """:func:`union` of p-graphs on arrays (:func:`synth.model.fast_union.union_arrays`):
    the same graph; None when the reference would refuse it (initial types that
    differ, an event both an action and an observation), so that it names the fault."""
    # deferred: numpy (about 0.1 s of start-up) is loaded only for an array-backed graph
    from synth.model.arrays import ArrayPGraph, arrays_of
    from synth.model.fast_union import union_arrays
    parts = [arrays_of(G) for G in graphs]
    itypes = {bool(A.act[A.initial].all()) for A in parts}
    acts = frozenset().union(*(A.actions for A in parts))
    if len(itypes) > 1 or acts & frozenset().union(*(A.observations for A in parts)):
        return None
    return ArrayPGraph(union_arrays(parts))


# ----------------------------------------------------------------------------
# union, product

def union(*graphs):
    """The disjoint union G_0 ⊎ G_1 ⊎ … (MODEL §1).

    Parameters
    ----------
    *graphs : PGraph or Filter
        At least one; all of one class.  P-graphs must share the type of
        their initial vertices.

    Returns
    -------
    PGraph or Filter
        Vertices ``(i, v)`` for v a vertex of ``graphs[i]``; V0 the union of
        the V0's; alphabets united; for p-graphs, groups of the same name are
        united (lifted to ``(i, v)``).  L = ⋃ L(G_i).

    Raises
    ------
    InputError
        With no graphs, mixed classes, initial types that differ, or an event
        that is an action in one operand and an observation in another.

    Examples
    --------
    >>> from synth.model.pgraph import ACT, OBS, PGraph
    >>> g = PGraph.build({"a": ACT, "o": OBS}, ["a"], [("a", "o", "go")])
    >>> h = PGraph.build({"a": ACT, "o": OBS}, ["a"], [("a", "o", "run")])
    >>> u = union(g, h)
    >>> sorted(u.initial), sorted(u.actions)
    ([(0, 'a'), (1, 'a')], ['go', 'run'])

    Notes
    -----
    O(Σ |V_i| + |E_i|).  When one operand is array-backed (an
    :class:`~synth.model.arrays.ArrayPGraph`), the same graph is built on arrays
    (:func:`synth.model.fast_union.union_arrays`).
    """
    if not graphs:
        raise InputError("union needs at least one graph", key="graphs", value=0)
    for i, G in enumerate(graphs):
        check_graph(G, f"graphs[{i}]")
    kinds = {PGraph if isinstance(G, PGraph) else Filter for G in graphs}   # ArrayPGraph too
    if len(kinds) > 1:
        raise InputError("union of p-graphs and filters", key="graphs",
                         value=sorted(k.__name__ for k in kinds))
    if isinstance(graphs[0], PGraph) and any(getattr(G, "arrays", None) is not None
                                             for G in graphs):
        found = _array_union(graphs)
        if found is not None:
            return found
    vertices = [(i, v) for i, G in enumerate(graphs) for v in G.vertices]
    initial = [(i, v) for i, G in enumerate(graphs) for v in ordered_initial(G)]
    edges = [Edge((i, e.source), (i, e.target), e.labels)
             for i, G in enumerate(graphs) for e in G.edges]
    if isinstance(graphs[0], PGraph):
        itypes = [G.initial_type for G in graphs]
        if len(set(itypes)) > 1:
            raise InputError("the operands of a union must have initial vertices of one type",
                             key="initial", value=itypes)
        types = {(i, v): t for i, G in enumerate(graphs) for v, t in G.types.items()}
        acts = frozenset().union(*(G.actions for G in graphs))
        obss = frozenset().union(*(G.observations for G in graphs))
        groups: dict = {}
        for i, G in enumerate(graphs):
            for name, members in G.groups.items():
                groups.setdefault(name, set()).update((i, v) for v in members)
        return new_pgraph(types, initial, edges, acts, obss, groups)
    alpha = frozenset().union(*(G.alphabet for G in graphs))
    return new_filter(vertices, initial, edges, alpha)


def joint_steps(G, H) -> Iterator[tuple[tuple, dict]]:
    """The reachable pairs of G ⊗ H, breadth first, each with its steps (MODEL §1).

    Yields ``((g, h), {(g', h'): [label, ...]})`` for every pair reachable from
    V0(G) × V0(H), in the order :func:`product` lists its vertices; the labels
    of each step are in sorted order.  Nothing is built: :func:`product` and
    :func:`synth.inference.verify.trim_to_world` read the same traversal.
    """
    roots = [(g, h) for g in ordered_initial(G) for h in ordered_initial(H)]
    seen = set(roots)
    queue = deque(roots)
    Gout, Hout = G._out, H._out
    while queue:
        pair = queue.popleft()
        g, h = pair
        rg, rh = Gout[g], Hout[h]
        if len(rg) <= len(rh):
            small, other = rg, rh
            swap = False
        else:
            small, other = rh, rg
            swap = True
        by: dict = {}
        for x in sorted(small):
            to = other.get(x)
            if to is None:
                continue
            ts = small[x]
            gs, hs = (to, ts) if swap else (ts, to)
            for g2 in gs:
                for h2 in hs:
                    t = (g2, h2)
                    if t not in seen:
                        seen.add(t)
                        queue.append(t)
                    xs = by.get(t)
                    if xs is None:
                        by[t] = [x]
                    else:
                        xs.append(x)
        yield pair, by


def product(G, H):
    """The product G ⊗ H, reachable part only (MODEL §1).

    Parameters
    ----------
    G, H : PGraph or Filter

    Returns
    -------
    PGraph or Filter
        Vertices are pairs ``(g, h)`` reachable from V0(G) × V0(H); an edge
        (g, h) → (g', h') carries L ∩ L' for edges g → g' (L) and h → h'
        (L'), kept only when non-empty.  L(G ⊗ H) = L(G) ∩ L(H).

        - PGraph ⊗ PGraph → PGraph; alphabets are intersected.
        - PGraph ⊗ Filter → PGraph with G's types and alphabets (and
          Filter ⊗ PGraph likewise with H's).
        - Filter ⊗ Filter → Filter over the intersected alphabet.

        Groups are dropped.

    Raises
    ------
    InputError
        When G and H are p-graphs whose initial types differ.

    Examples
    --------
    >>> from synth.model.pgraph import ACT, OBS, PGraph
    >>> g = PGraph.build({"a": ACT, "o": OBS}, ["a"], [("a", "o", ["go", "run"])])
    >>> h = PGraph.build({"b": ACT, "p": OBS}, ["b"], [("b", "p", ["go", "fly"])])
    >>> p = product(g, h)
    >>> p.vertices, [sorted(e.labels) for e in p.edges]
    ((('a', 'b'), ('o', 'p')), [['go']])

    Notes
    -----
    Breadth-first from V0(G) × V0(H); at each pair the smaller label row is
    scanned and looked up in the other.  Time O(Σ over reachable pairs of
    min(deg_G, deg_H) · branching), i.e. O(size of the reachable product).
    For p-graphs with equal initial types every reachable pair has equal
    types, since both sides alternate in step.
    """
    check_graph(G, "G")
    check_graph(H, "H")
    gp, hp = isinstance(G, PGraph), isinstance(H, PGraph)
    if gp and hp and G.initial_type != H.initial_type:
        raise InputError("the operands of a product must have initial vertices of one type",
                         key="initial", value=[G.initial_type, H.initial_type])
    if getattr(G, "arrays", None) is not None and getattr(H, "arrays", None) is not None:
        found = _array_product(G, H)
        if found is not None:
            return found
    roots = [(g, h) for g in ordered_initial(G) for h in ordered_initial(H)]
    order, edges = [], []
    for pair, by in joint_steps(G, H):
        order.append(pair)
        for t, xs in by.items():
            edges.append(Edge(pair, t, frozenset(xs)))
    if gp or hp:
        if gp:
            types = {p: G.types[p[0]] for p in order}
            acts, obss = G.actions, G.observations
            if hp:
                acts, obss = acts & H.actions, obss & H.observations
        else:
            types = {p: H.types[p[1]] for p in order}
            acts, obss = H.actions, H.observations
        return new_pgraph(types, roots, edges, acts, obss)
    return new_filter(order, roots, edges, G.alphabet & H.alphabet)


# ----------------------------------------------------------------------------
# label maps

def image(G, h: Mapping[str, str]) -> Filter:
    """The image h⟨G⟩ of G under the label map h (MODEL §1).

    Parameters
    ----------
    G : PGraph or Filter
    h : Mapping[str, str]
        The label map; events it does not list map to themselves.

    Returns
    -------
    Filter
        Same vertices (and order) and initial vertices; every label x
        replaced by ``h.get(x, x)``; the alphabet is the image of G's.
        L(h⟨G⟩) = h(L(G)).

    Examples
    --------
    >>> from synth.model.pgraph import ACT, OBS, PGraph
    >>> g = PGraph.build({"a": ACT, "o": OBS}, ["a"], [("a", "o", ["go", "run"]), ("o", "a", "ok")])
    >>> f = image(g, {"go": "act", "run": "act"})
    >>> sorted(f.alphabet), [sorted(e.labels) for e in f.edges]
    (['act', 'ok'], [['act'], ['ok']])

    Notes
    -----
    O(|V| + Σ|L|) over the edges.
    """
    check_graph(G)
    get = h.get
    edges = [Edge(e.source, e.target, frozenset(get(x, x) for x in e.labels)) for e in G.edges]
    alpha = frozenset(get(x, x) for x in G.alphabet)
    return new_filter(G.vertices, G.initial, edges, alpha)


def preimage(I: Filter, h: Mapping[str, str], events: Iterable[str]) -> Filter:
    """The preimage h⁻¹⟨I⟩ of a filter under the label map h (MODEL §1).

    Parameters
    ----------
    I : Filter (or PGraph, treated as a filter)
    h : Mapping[str, str]
        The label map; events it does not list map to themselves.
    events : iterable of str
        The domain of h (e.g. a world's actions and observations).

    Returns
    -------
    Filter
        Same vertices and initial vertices; every label x replaced by
        { e ∈ events : h.get(e, e) == x }; edges whose preimage is empty are
        dropped.  The alphabet is ``events``.  s ∈ L(h⁻¹⟨I⟩) iff s is a word
        over ``events`` with h(s) ∈ L(I).

    Examples
    --------
    >>> from synth.model.pgraph import Filter
    >>> i = Filter.build(["q", "r"], ["q"], [("q", "r", "act"), ("r", "q", "zz")])
    >>> p = preimage(i, {"go": "act", "run": "act"}, ["go", "run", "ok"])
    >>> [(e.source, e.target, sorted(e.labels)) for e in p.edges]
    [('q', 'r', ['go', 'run'])]

    Notes
    -----
    Builds the inverse map once: O(|events| + |V| + Σ|L|·|h⁻¹|).
    """
    check_graph(I, "I")
    events = frozenset(events)
    inv: dict = {}
    for e in events:
        inv.setdefault(h.get(e, e), set()).add(e)
    edges = []
    for e in I.edges:
        pre = set()
        for x in e.labels:
            s = inv.get(x)
            if s:
                pre.update(s)
        if pre:
            edges.append(Edge(e.source, e.target, frozenset(pre)))
    return new_filter(I.vertices, I.initial, edges, events)


# ----------------------------------------------------------------------------
# trim

def trim(G):
    """The sub-graph of G reachable from V0 (MODEL §1).

    Parameters
    ----------
    G : PGraph or Filter

    Returns
    -------
    PGraph or Filter
        Same class; the reachable vertices in G's vertex order, the edges
        leaving them, alphabets kept, groups restricted to the kept
        vertices.  L(trim(G)) = L(G).

    Examples
    --------
    >>> from synth.model.pgraph import ACT, OBS, PGraph
    >>> g = PGraph.build({"a": ACT, "o": OBS, "z": ACT}, ["a"], [("a", "o", "go"), ("z", "o", "go")])
    >>> trim(g).vertices
    ('a', 'o')

    Notes
    -----
    Breadth-first search, O(|V| + |E|).
    """
    check_graph(G)
    seen = set(G.initial)
    queue = deque(seen)
    out = G._out
    while queue:
        v = queue.popleft()
        for ts in out[v].values():
            for t in ts:
                if t not in seen:
                    seen.add(t)
                    queue.append(t)
    if len(seen) == len(G.vertices):
        return G
    vertices = [v for v in G.vertices if v in seen]
    edges = [e for e in G.edges if e.source in seen]
    if isinstance(G, PGraph):
        types = {v: G.types[v] for v in vertices}
        groups = {n: [v for v in m if v in seen] for n, m in G.groups.items()}
        return new_pgraph(types, G.initial, edges, G.actions, G.observations, groups)
    return new_filter(vertices, G.initial, edges, G.alphabet)
