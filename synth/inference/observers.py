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

The search itself is :func:`synth.inference.streams.stream_search`, shared
with the hindsight construction; ``Violation`` lives there too.

Functions
---------
check, observer_states, executions_behind
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from functools import cached_property
from typing import Mapping

from synth.deadline import NO_DEADLINE, Deadline
from synth.errors import InputError, Timeout
from synth.inference.hindsight import hindsight_violations, is_hindsight
from synth.inference.streams import (Violation, events_by_image, materialise, resolve_observer,
                                     step_pairs, stream_search)
from synth.model.formula import predicate
from synth.model.json_form import vertex_names
from synth.model.observer import PERFECT, WORLD
from synth.model.pgraph import PGraph
from synth.model.problem import DIVULGED, EXECUTED, Problem

__all__ = ["ObserverState", "Violation", "CheckResult", "observer_states", "check",
           "executions_behind"]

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
        return materialise(self._node)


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

    def _describe(self, v):
        if isinstance(v, tuple) and len(v) == 2:   # perfect observer: (world, D) pair
            w, d = v
            return [str(w), self._names.get(d, str(d))]
        return self._names.get(v, str(v))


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
    s = stream_search(problem, divulged, observer, scope)
    return tuple(ObserverState(b, s.estimate[b], b in s.checked_stream, s.stream[b])
                 for b in s.order)


def executions_behind(problem: Problem, divulged: PGraph, stream: tuple,
                      limit: int = MAX_EXECUTIONS) -> tuple[tuple, ...]:
    """Executions s ∈ L(W) ∩ L(D) with h(s) = ``stream`` (at most ``limit``, sorted)."""
    W, D = problem.world, divulged
    inv = events_by_image(problem, W.events | D.events)
    layers = [frozenset((w, d) for w in W.initial for d in D.initial)]
    for x in stream:
        layers.append(step_pairs(W, D, layers[-1], inv.get(x, ())))
    found: list[tuple] = []
    # Depth-first from the start, pruned to pairs that can still complete the stream.
    alive = [set() for _ in layers]
    alive[-1] = set(layers[-1])
    for i in range(len(stream) - 1, -1, -1):
        es = inv.get(stream[i], ())
        for pair in layers[i]:
            if step_pairs(W, D, frozenset([pair]), es) & alive[i + 1]:
                alive[i].add(pair)

    # Depth first, with an explicit stack of (position, pair, node of the execution so far).
    stack = [(0, pair, None) for pair in sorted(alive[0], key=str, reverse=True)]
    while stack and len(found) < limit:
        i, (w, d), prefix = stack.pop()
        if i == len(stream):
            found.append(materialise(prefix))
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
    observer = problem.observer if observer is None else resolve_observer(observer)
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
    tried = observer.name in (PERFECT.name, WORLD.name) and scope != EXECUTED and not later
    if tried:
        found = _pair_check(problem, divulged, tests, witnesses,
                            first if observer.perfect else None, scope, observer.perfect,
                            deadline)
        if found is not None:
            return found
    s = stream_search(problem, divulged, observer, scope, deadline, stop, pairs=not tried)
    states = tuple(ObserverState(b, s.estimate[b], b in s.checked_stream, s.stream[b])
                   for b in s.order)
    violations = []
    for o in states:
        if not o.checked:
            continue
        for stip, holds in tests:
            if not holds(o.estimate):
                word = materialise(s.checked_stream[o.state])
                behind = executions_behind(problem, divulged, word) if witnesses else ()
                violations.append(Violation(stip, o.state, word, o.estimate, behind))
    for v in hindsight_violations(problem, divulged, scope=scope, search=s) if later else ():
        behind = executions_behind(problem, divulged, v.stream) if witnesses else ()
        violations.append(replace(v, executions=behind))
    outside_exec = None
    if s.outside is not None and witnesses:
        ex = executions_behind(problem, divulged, s.outside, limit=1)
        outside_exec = ex[0] if ex else None
    return CheckResult(not violations, states, tuple(violations), s.outside, outside_exec,
                       obs_name, scope, vertex_names(divulged))


def _pair_check(problem: Problem, divulged: PGraph, tests: list, witnesses: bool,
                first: int | None, scope: str, perfect: bool,
                deadline: Deadline) -> CheckResult | None:
    """:func:`check` when every stream state is one (world, D) pair, on arrays
    (:mod:`synth.inference.pair_states`), for the perfect observer (``perfect``) or the
    world observer: the same result, its observer states made when read; None when
    that does not apply (then the search over stream states decides).  The search
    is linear: ``deadline`` is looked at once, after it."""
    if getattr(problem.world, "arrays", None) is None or getattr(divulged, "arrays", None) is None:
        return None
    # deferred: numpy (about 0.1 s of start-up) is loaded only for an array-backed graph
    import numpy as np
    from synth.inference.pair_states import (Deferred, Lazy, failing, observer_pairs,
                                             pair_search)
    s = pair_search(problem, divulged)
    at = None if s is None else observer_pairs(s, problem, perfect)
    if at is None:
        return None
    if deadline.limited and deadline.expired():
        raise Timeout(f"checking a D ({len(at)} observer states so far)")
    fails = failing(s, tests, problem.groups)[at]
    n = len(at)
    if first is not None:               # stop at the first-th failing state, as the search does
        bad = np.flatnonzero(fails.any(axis=1))
        if first <= 0:
            n = min(n, 1)
        elif len(bad) >= first:
            n = int(bad[first - 1]) + 1
    pair, test = np.nonzero(fails[:n])  # by state, then by stipulation
    named = s.state if perfect else s.estimate     # B = {(w, d)}, or {w}
    violations = []
    for t, j in zip(at[pair].tolist(), test.tolist()):
        word, execution = s.path(t)
        violations.append(Violation(tests[j][0], named(t), word, s.estimate(t),
                                    (execution,) if witnesses else ()))

    def state(i: int) -> ObserverState:
        t = int(at[i])
        return ObserverState(named(t), s.estimate(t), True, s.node(t))

    return CheckResult(not violations, Lazy(n, state), tuple(violations), None, None,
                       PERFECT.name if perfect else WORLD.name, scope,
                       Deferred(lambda: vertex_names(divulged)))   # only --json reads it
