"""What the observer infers: observer states, estimates and ``check`` (MODEL §3).

The observer holds a filter I and the divulged plan D and sees the disclosed
stream h(s) of each execution s.  For a set B of filter states, the estimate
is W^D_B = { w : s ∈ L(W) ∩ L(D), V^I_{h(s)} = B, s reaches w }, the seed's
product W ⊗ D ⊗ h⁻¹⟨I⟩ read state by state.

One breadth-first search over *stream states* does it all.  A stream state
after a disclosed stream x is the triple (T, B, Q):

- T, the (world, D) vertex pairs reached by the executions s ∈ L(W) ∩ L(D)
  with h(s) = x (the search only follows streams with T ≠ ∅);
- B = V^I_x, the observer state: T itself for the ``perfect`` observer
  (I = h⟨W ⊗ D⟩), the world vertices reached by any s ∈ L(W) with h(s) = x for
  the ``world`` observer (I = h⟨W⟩), I's reached set for an explicit filter;
- Q, the (world, P) vertex pairs reached by L(W) ∩ L(P), which decides
  whether B is checked under scope ``executed``.

The estimate of B is the union of the world parts of the T of every stream
state with that B.  Streams whose image leaves L(I) (B = ∅) are outside the
model: they impose nothing, and the shortest one is reported.

Functions
---------
check, observer_states, divulged_from_spec
"""

from __future__ import annotations

import time
from collections import deque
from dataclasses import dataclass, field, replace
from functools import cached_property
from pathlib import Path
from typing import Iterable, Mapping

from synth.deadline import NO_DEADLINE, Deadline
from synth.errors import InputError, Timeout
from synth.model.formula import predicate
from synth.model.pgraph import PGraph
from synth.model.observer import PERFECT, Observer, as_observer
from synth.model.problem import DIVULGED, EXECUTED, Problem, Stipulation

__all__ = ["ObserverState", "Violation", "CheckResult", "observer_states", "check",
           "divulged_from_spec", "executions_behind"]

MAX_EXECUTIONS = 10


@dataclass(frozen=True)
class ObserverState:
    """An observer state B, its estimate W^D_B, whether the scope checks it,
    and (``stream``) the shortest stream reaching it."""

    state: frozenset
    estimate: frozenset
    checked: bool
    _node: tuple | None = field(default=None, repr=False, compare=False)

    @cached_property
    def stream(self) -> tuple:
        """A shortest disclosed stream reaching this state (built on demand)."""
        return _materialise(self._node)


def _materialise(node) -> tuple:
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


@dataclass(frozen=True)
class CheckResult:
    """The outcome of :func:`check`: ``ok`` iff there are no violations."""

    ok: bool
    observer_states: tuple[ObserverState, ...]
    violations: tuple[Violation, ...]
    outside: tuple | None = None
    outside_execution: tuple | None = None
    observer: str = PERFECT.name
    scope: str = DIVULGED
    _names: Mapping = field(default_factory=dict, repr=False, compare=False)

    def to_json(self) -> dict:
        """The JSON object of MODEL §6 (``ok``, ``observer_states``, ``violations``, ...)."""
        def name_state(b):
            return sorted((self._describe(v) for v in b), key=str)

        return {
            "ok": self.ok,
            "observer": self.observer,
            "scope": self.scope,
            "observer_states": [
                {"state": name_state(o.state), "estimate": sorted(map(str, o.estimate)),
                 "stream": list(o.stream), "checked": o.checked}
                for o in self.observer_states],
            "violations": [
                {"stipulation": v.stipulation.text, "state": name_state(v.state),
                 "stream": list(v.stream), "estimate": sorted(map(str, v.estimate)),
                 "executions": [list(s) for s in v.executions],
                 "earlier_stream": None if v.earlier_stream is None else list(v.earlier_stream)}
                for v in self.violations],
            "outside": None if self.outside is None else list(self.outside),
        }

    def _repr_html_(self) -> str:
        from synth.files.display import check_html
        return check_html(self)

    def _describe(self, v):
        if isinstance(v, tuple) and len(v) == 2:   # perfect observer: (world, D) pair
            w, d = v
            return [str(w), self._names.get(d, str(d))]
        return self._names.get(v, str(v))


def _inverse(problem: Problem, events: Iterable[str]) -> dict[str, tuple[str, ...]]:
    inv: dict[str, list[str]] = {}
    for e in sorted(events):
        inv.setdefault(problem.h(e), []).append(e)
    return {x: tuple(es) for x, es in inv.items()}


def _successors(G: PGraph, H, g, k, events: tuple, out: set) -> set:
    """Add to ``out`` the pairs (g', h') reached from (g, k) by one of ``events`` in G ⊗ H."""
    og, oh = G.out(g), H.out(k)
    for e in events:
        tg = og.get(e)
        if tg:
            th = oh.get(e)
            if th:
                out.update((a, b) for a in tg for b in th)
    return out


def _step_pairs(G: PGraph, H, pairs: frozenset, events: tuple) -> frozenset:
    """Pairs (g', h') reached from ``pairs`` by one of ``events`` in G ⊗ H."""
    out: set = set()
    for g, k in pairs:
        _successors(G, H, g, k, events, out)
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


def _images_at(problem: Problem, W: PGraph, D: PGraph, T: frozenset) -> list[str]:
    xs = set()
    for w, d in T:
        ow, od = W.out(w), D.out(d)
        small, big = (ow, od) if len(ow) <= len(od) else (od, ow)
        xs.update(problem.h(e) for e in small if e in big)
    return sorted(xs)


@dataclass(frozen=True)
class _Search:
    """The raw stream-state search (internal): states, parents, estimates."""

    order: tuple            # observer states B in the order first reached
    estimate: Mapping       # B -> frozenset of world vertices
    stream: Mapping         # B -> node of a shortest stream reaching B
    checked_stream: Mapping  # B -> node of a shortest checked stream (checked states only)
    outside: tuple | None
    states: tuple = ()      # every stream state (T, B, Q) with the node of its shortest stream


_CLOCK_EVERY = 512      # observer states between two looks at the clock


def _observer(observer) -> Observer:
    """An override of the problem's observer as an observer type; ``InputError`` if it
    names none."""
    try:
        return as_observer(observer)
    except ValueError:
        raise InputError("unknown observer", key="observer", value=observer) from None


def _search(problem: Problem, D: PGraph, observer=None, scope=None,
            deadline: Deadline = NO_DEADLINE, stop=None) -> _Search:
    W, P = problem.world, problem.plan
    observer = problem.observer if observer is None else _observer(observer)
    scope = problem.scope if scope is None else scope
    track_q = scope == EXECUTED
    if track_q:
        P = problem.require_plan("scope 'executed' (it checks the streams of the plan)")
    inv = _inverse(problem, W.events | D.events | (P.events if P is not None else frozenset()))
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
        return _Search((), {}, {}, {}, None)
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
            Q2 = _step_pairs(W, P, Q, inv[x]) if track_q and Q else frozenset()
            m2 = (T2, B2, Q2)
            if m2 in node:
                continue
            if not B2:
                if outside is None:
                    outside = _materialise((node[m], x))
                continue
            node[m2] = (node[m], x)
            queue.append(m2)
    return _Search(tuple(order), {b: frozenset(e) for b, e in estimate.items()}, stream,
                   checked_stream, outside, tuple(states))


def observer_states(problem: Problem, divulged: PGraph, *, observer=None,
                    scope=None) -> tuple[ObserverState, ...]:
    """Every observer state reached by a stream of L(W) ∩ L(D), with its estimate.

    Parameters
    ----------
    problem : Problem
        Supplies W, P, h, and (unless overridden) the observer and scope.
    divulged : PGraph
        The divulged plan D.

    Returns
    -------
    tuple of ObserverState
        In breadth-first order of their shortest streams.
    """
    s = _search(problem, divulged, observer, scope)
    return tuple(ObserverState(b, s.estimate[b], b in s.checked_stream, s.stream[b])
                 for b in s.order)


def executions_behind(problem: Problem, divulged: PGraph, stream: tuple,
                      limit: int = MAX_EXECUTIONS) -> tuple[tuple, ...]:
    """Executions s ∈ L(W) ∩ L(D) with h(s) = ``stream`` (at most ``limit``, sorted)."""
    W, D = problem.world, divulged
    inv = _inverse(problem, W.events | D.events)
    layers = [frozenset((w, d) for w in W.initial for d in D.initial)]
    for x in stream:
        layers.append(_step_pairs(W, D, layers[-1], inv.get(x, ())))
    found: list[tuple] = []
    # Depth-first from the start, pruned to pairs that can still complete the stream.
    alive = [set() for _ in layers]
    alive[-1] = set(layers[-1])
    for i in range(len(stream) - 1, -1, -1):
        es = inv.get(stream[i], ())
        for pair in layers[i]:
            if _step_pairs(W, D, frozenset([pair]), es) & alive[i + 1]:
                alive[i].add(pair)

    # Depth first, with an explicit stack of (position, pair, node of the execution so far).
    stack = [(0, pair, None) for pair in sorted(alive[0], key=str, reverse=True)]
    while stack and len(found) < limit:
        i, (w, d), prefix = stack.pop()
        if i == len(stream):
            found.append(_materialise(prefix))
            continue
        nexts = []
        for e in inv.get(stream[i], ()):
            for w2 in W.succ(w, e):
                for d2 in D.succ(d, e):
                    if (w2, d2) in alive[i + 1]:
                        nexts.append((i + 1, (w2, d2), (prefix, e)))
        stack.extend(reversed(nexts))
    return tuple(sorted(set(found)))


def check(problem: Problem, divulged: PGraph, *, observer=None, scope=None,
          witnesses: bool = True, deadline: Deadline = NO_DEADLINE,
          first: int | None = None) -> CheckResult:
    """Check the stipulations on every checked estimate (MODEL §3).

    Parameters
    ----------
    problem : Problem
        W, P, h, observer, scope and stipulations.
    divulged : PGraph
        The divulged plan D.
    observer, scope : optional
        Override the problem's observer (``"perfect"``, ``"world"`` or a
        Filter) and scope (``"divulged"`` or ``"executed"``).
    witnesses : bool
        Compute the executions behind each violation's stream (default).
    deadline : Deadline, optional
        A :class:`~synth.deadline.Deadline`: past it the search over stream states
        (exponential in the worst case, when h merges events) stops with
        :class:`~synth.errors.Timeout`.
    first : int, optional
        With the perfect observer and no ``later`` stipulation: stop the search
        once ``first`` checked observer states have failed a stipulation (the
        first ones breadth first, so with shortest streams).  ``ok`` is then False and
        ``violations`` and ``observer_states`` hold what was found so far; a
        D that passes is still searched whole.

    Returns
    -------
    CheckResult
        ``ok`` is true iff every stipulation holds on every checked estimate
        (every hindsight estimate, for ``later``);
        ``violations`` lists every violated (stipulation, observer state) with
        a shortest checked stream, the estimate and executions behind the
        stream, then every violated ``later`` stipulation with its two
        streams (``earlier_stream`` u, ``stream`` u·v) and the hindsight
        estimate H(u, u·v) (see :func:`synth.inference.hindsight.hindsight_violations`);
        ``outside`` is a shortest stream whose image leaves L(I).

    Raises
    ------
    InputError
        For a ``later`` stipulation with an observer other than ``perfect``.

    Notes
    -----
    Breadth-first search over stream states (T, B, Q) (see the module
    docstring): linear in their number, which for a state-determined W and
    D and an injective h is at most |W ⊗ D|.  ``later`` stipulations add one
    forward construction over sets of triples (MODEL §3.1), linear in the
    number of triple sets it explores.
    """
    from synth.inference.hindsight import _violations, is_hindsight

    observer = problem.observer if observer is None else _observer(observer)
    scope = problem.scope if scope is None else scope
    obs_name = observer.name
    later = [stip for stip in problem.stipulations if is_hindsight(stip)]
    if later and not observer.perfect:
        raise InputError(f"later(...) needs the perfect observer, not '{obs_name}' "
                         f"(stipulation {later[0].text!r})", key="observer", value=obs_name)
    tests = [(stip, predicate(stip.formula, problem.groups)) for stip in problem.stipulations
             if not is_hindsight(stip)]
    stop = None
    if first is not None and observer.perfect and not later:
        failed = [0]                    # checked observer states that fail, so far

        def stop(estimate) -> bool:     # the perfect observer's estimate is complete here
            estimate = frozenset(estimate)
            failed[0] += any(not holds(estimate) for _, holds in tests)
            return failed[0] >= first
    s = _search(problem, divulged, observer, scope, deadline, stop)
    states = tuple(ObserverState(b, s.estimate[b], b in s.checked_stream, s.stream[b])
                   for b in s.order)
    violations = []
    for o in states:
        if not o.checked:
            continue
        for stip, holds in tests:
            if not holds(o.estimate):
                word = _materialise(s.checked_stream[o.state])
                behind = executions_behind(problem, divulged, word) if witnesses else ()
                violations.append(Violation(stip, o.state, word, o.estimate, behind))
    for v in _violations(problem, divulged, scope, s) if later else ():
        behind = executions_behind(problem, divulged, v.stream) if witnesses else ()
        violations.append(replace(v, executions=behind))
    outside_exec = None
    if s.outside is not None and witnesses:
        ex = executions_behind(problem, divulged, s.outside, limit=1)
        outside_exec = ex[0] if ex else None
    try:
        from synth.files.io import vertex_names
        names = vertex_names(divulged)
    except Exception:   # pragma: no cover - io not importable only while bootstrapping
        names = {}
    return CheckResult(not violations, states, tuple(violations), s.outside, outside_exec,
                       obs_name, scope, names)


def divulged_from_spec(problem: Problem, specs: Iterable[str],
                       base_dir: str | Path | None = None) -> PGraph:
    """The D named by ``--divulged`` values: ``plan``, ``closure``, ``world`` or files.

    Several values give their union (seed case II).  Raises InputError for a
    closure that is empty (no plan solves the problem) or a bad file.
    """
    from synth.files.io import load_pgraph
    from synth.model.ops import union

    graphs = []
    for spec in specs:
        if spec == "plan":
            graphs.append(problem.require_plan("divulging the plan"))
        elif spec == "world":
            graphs.append(problem.world)
        elif spec == "closure":
            from synth.model.closure import closure
            c = closure(problem.world, problem.goal)
            if not c.solvable:
                raise InputError("the plan closure is empty: no plan solves the problem",
                                 key="--divulged", value=spec)
            graphs.append(c.graph)
        else:
            path = Path(spec)
            if base_dir is not None and not path.is_absolute() and not path.exists():
                path = Path(base_dir) / path
            graphs.append(load_pgraph(path))
    if not graphs:
        raise InputError("name at least one divulged plan", key="--divulged", value=[])
    return graphs[0] if len(graphs) == 1 else union(*graphs)
