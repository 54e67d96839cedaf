"""The search over stream states, shared by ``check`` and hindsight (MODEL §3, §3.1).

A stream state after a disclosed stream x is the triple (T, B, Q) of
:mod:`synth.inference.observers`: the (world, D) pairs behind x, the observer
state, the (world, P) pairs behind x.  :func:`stream_search` visits them
breadth first; :mod:`synth.inference.observers` reads estimates off it and
:mod:`synth.inference.hindsight` starts its construction from its states.  A
search node is ``None`` (ε) or ``(parent node, image)``; :func:`materialise`
turns one into its stream.

Functions
---------
stream_search, materialise, events_by_image, pair_successors, step_pairs, images_at

Classes
-------
StreamSearch, Violation
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass
from itertools import repeat
from typing import Iterable, Mapping

from synth.deadline import NO_DEADLINE, Deadline
from synth.errors import InputError, Timeout
from synth.model.observer import Observer, as_observer
from synth.model.pgraph import PGraph
from synth.model.problem import EXECUTED, Problem, Stipulation

__all__ = ["StreamSearch", "Violation", "stream_search", "materialise", "events_by_image",
           "pair_successors", "step_pairs", "images_at", "resolve_observer"]


def materialise(node) -> tuple:
    """The stream of a search node: nodes are ``None`` (ε) or ``(parent node, image)``."""
    word = []
    while node is not None:
        node, x = node
        word.append(x)
    return tuple(reversed(word))


@dataclass(frozen=True)
class Violation:
    """Stipulation ``stipulation`` fails on the estimate of observer state ``state``.

    ``stream`` is a shortest checked disclosed stream reaching ``state``;
    ``executions`` are executions of L(W) ∩ L(D) behind it (at most
    ``MAX_EXECUTIONS``).  For a ``later`` stipulation (MODEL §3.1)
    ``earlier_stream`` is the prefix u and ``stream`` the later stream u·v:
    ``estimate`` is the hindsight estimate H(u, u·v), ``state`` the
    observer state after u·v; ``earlier_stream`` is None otherwise.
    """

    stipulation: Stipulation
    state: frozenset
    stream: tuple
    estimate: frozenset
    executions: tuple
    earlier_stream: tuple | None = None


def events_by_image(problem: Problem, events: Iterable[str]) -> dict[str, tuple[str, ...]]:
    """Image x → the ``events`` e with h(e) = x, sorted."""
    inv: dict[str, list[str]] = {}
    for e in sorted(events):
        inv.setdefault(problem.h(e), []).append(e)
    return {x: tuple(es) for x, es in inv.items()}


def pair_successors(G: PGraph, H, g, k, events: tuple, out: set) -> set:
    """Add to ``out`` the pairs (g', h') reached from (g, k) by one of ``events`` in G ⊗ H."""
    og, oh = G.out(g), H.out(k)
    for e in events:
        tg = og.get(e)
        if tg:
            th = oh.get(e)
            if th:
                out.update((a, b) for a in tg for b in th)
    return out


def step_pairs(G: PGraph, H, pairs: frozenset, events: tuple) -> frozenset:
    """Pairs (g', h') reached from ``pairs`` by one of ``events`` in G ⊗ H."""
    out: set = set()
    for g, k in pairs:
        pair_successors(G, H, g, k, events, out)
    return frozenset(out)


def _posts_by_image(W: PGraph, D: PGraph, T: frozenset, image: Mapping[str, str],
                    memo: dict) -> dict:
    """image x → the pairs of W ⊗ D reached from ``T`` by one event e with h(e) = x.

    ``memo`` keeps each pair's own successors by image across calls.
    """
    out: dict = {}
    for pair in T:
        row = memo.get(pair)
        if row is None:
            w, d = pair
            ow, od = W.out(w), D.out(d)
            small, big = (ow, od) if len(ow) <= len(od) else (od, ow)
            by: dict = {}
            for e in small:
                if e in big:
                    by.setdefault(image[e], []).extend((a, b) for a in ow[e] for b in od[e])
            row = memo[pair] = tuple(by.items())
        for x, targets in row:
            s = out.get(x)
            if s is None:
                s = out[x] = set()
            s.update(targets)
    return out


def images_at(problem: Problem, W: PGraph, D: PGraph, T: frozenset) -> list[str]:
    xs = set()
    for w, d in T:
        ow, od = W.out(w), D.out(d)
        small, big = (ow, od) if len(ow) <= len(od) else (od, ow)
        xs.update(problem.h(e) for e in small if e in big)
    return sorted(xs)


@dataclass(frozen=True)
class StreamSearch:
    """The raw stream-state search: states, parents, estimates (what ``check`` and
    the hindsight construction read)."""

    order: tuple            # observer states B in the order first reached
    estimate: Mapping       # B -> frozenset of world vertices
    stream: Mapping         # B -> node of a shortest stream reaching B
    checked_stream: Mapping  # B -> node of a shortest checked stream (checked states only)
    outside: tuple | None
    states: tuple = ()      # every stream state (T, B, Q) with the node of its shortest stream


_CLOCK_EVERY = 512      # observer states between two looks at the clock


def resolve_observer(observer) -> Observer:
    """An override of the problem's observer (``"perfect"``, ``"world"``, a ``Filter`` or an
    observer type) as an observer type; ``InputError`` if it names none."""
    try:
        return as_observer(observer)
    except ValueError:
        raise InputError("unknown observer", key="observer", value=observer) from None


def _singleton_search(problem: Problem, D: PGraph) -> StreamSearch | None:
    """:func:`stream_search` for the perfect observer and scope ``divulged`` when every
    stream state is one (world, D) pair: W and D array-backed with at most one target
    per (vertex, event), and no two events of one image at a reachable pair.  Then
    the stream states are the pairs of W ⊗ D, reached breadth first with the
    images in order (:func:`synth.model.fast_ops.product_arrays`); None otherwise.
    """
    if getattr(problem.world, "arrays", None) is None or getattr(D, "arrays", None) is None:
        return None
    # deferred: numpy (about 0.1 s of start-up) is loaded only for an array-backed graph
    from synth.inference.pair_states import pair_search
    found = pair_search(problem, D)
    if found is None:
        return None
    nodes = [found.node(t) for t in range(len(found))]
    ws = [found.world[g] for g in found.g.tolist()]
    ds = [found.divulged[h] for h in found.h.tolist()]
    states = list(map(frozenset, zip(zip(ws, ds))))                 # {(w, d)}
    estimate = dict(zip(states, map(frozenset, zip(ws))))           # {w}
    stream = dict(zip(states, nodes))
    return StreamSearch(tuple(states), estimate, stream, stream, None,
                        tuple(zip(zip(states, states, repeat(frozenset())), nodes)))


def stream_search(problem: Problem, D: PGraph, observer=None, scope=None,
                  deadline: Deadline = NO_DEADLINE, stop=None, *,
                  pairs: bool = True) -> StreamSearch:
    """Breadth first over the stream states (T, B, Q) of ``problem`` and D (module docstring).

    ``observer`` and ``scope`` override the problem's; past ``deadline`` it raises
    :class:`~synth.errors.Timeout`; ``stop(estimate)`` true on a newly checked state
    ends it early.  ``pairs`` False skips the one-pair search on arrays (a caller
    that tried :func:`synth.inference.pair_states.pair_search` already).
    """
    W, P = problem.world, problem.plan
    observer = problem.observer if observer is None else resolve_observer(observer)
    scope = problem.scope if scope is None else scope
    if pairs and observer.perfect and scope != EXECUTED and stop is None:
        found = _singleton_search(problem, D)
        if found is not None:
            return found
    track_q = scope == EXECUTED
    if track_q:
        P = problem.require_plan("scope 'executed' (it checks the streams of the plan)")
    inv = events_by_image(problem,
                          W.events | D.events | (P.events if P is not None else frozenset()))
    image = {e: x for x, es in inv.items() for e in es}
    memo: dict = {}

    T0 = frozenset((w, d) for w in W.initial for d in D.initial)
    if observer.perfect:
        def b_of(T, B, x):
            return T
        B0 = T0
    else:
        def b_of(T, B, x):
            return observer.step(W, B, x, inv)
        B0 = observer.initial(W)
    Q0 = frozenset((w, p) for w in W.initial for p in P.initial) if track_q else frozenset()

    start = (T0, B0, Q0)
    node: dict = {start: None}      # stream state -> node of its shortest stream
    queue = deque([start])
    estimate: dict = {}
    stream: dict = {}
    checked_stream: dict = {}
    order: list = []
    outside = None
    states: list = []

    if not T0:
        return StreamSearch((), {}, {}, {}, None)
    while queue:
        if deadline.limited and len(states) % _CLOCK_EVERY == 0 and deadline.expired():
            raise Timeout(f"checking a D ({len(states)} observer states so far)")
        m = queue.popleft()
        states.append((m, node[m]))
        T, B, Q = m
        if B not in estimate:
            estimate[B] = set()
            order.append(B)
            stream[B] = node[m]
        estimate[B].update(w for w, _ in T)
        if (not track_q or Q) and B not in checked_stream:
            checked_stream[B] = node[m]
            if stop is not None and stop(estimate[B]):
                break
        posts = _posts_by_image(W, D, T, image, memo)
        for x in sorted(posts):
            T2 = frozenset(posts[x])
            B2 = b_of(T2, B, x)
            Q2 = step_pairs(W, P, Q, inv[x]) if track_q and Q else frozenset()
            m2 = (T2, B2, Q2)
            if m2 in node:
                continue
            if not B2:
                if outside is None:
                    outside = materialise((node[m], x))
                continue
            node[m2] = (node[m], x)
            queue.append(m2)
    return StreamSearch(tuple(order), {b: frozenset(e) for b, e in estimate.items()}, stream,
                        checked_stream, outside, tuple(states))
