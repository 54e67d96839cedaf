"""A solver-free baseline for ``find_divulged`` (MODEL §4): exhaustive search.

:func:`exhaustive_divulged` enumerates typed, state-determined p-graphs D with
n = 1, 2, … vertices and returns the first one that
:func:`synth.inference.verify.verify` accepts, so its answers carry the same meaning
as :func:`synth.synthesis.divulged.find_divulged`'s (same :class:`~synth.synthesis.divulged.Result`
type, encoding ``"baseline"``) without any SAT, CP or MIP solver.  It is the
yardstick of ``synth bench``: correct, and exponential.

How the candidates are enumerated
---------------------------------
Only L(D) ∩ L(W) matters (every condition of MODEL §4 depends on D only
through the executions it shares with W, and with the ``perfect`` observer
through the reachable part of W ⊗ D), so D is grown *lazily* along the
product W ⊗ D, explored breadth first from (w0, 0) in a fixed order (world
states in W's vertex order, events sorted).  The first time the
exploration meets a pair (d, e) that W enables and D has not decided yet,
the search branches: no edge, an edge to an existing vertex of the opposite
type, or an edge to the next new vertex (while fewer than n exist).  Hence

- vertex 0 is initial and has W's initial type, every edge goes to the
  opposite type, every (vertex, event) has at most one target;
- vertices are numbered in the order the exploration creates them (a BFS
  numbering), so no two isomorphic numberings of one D are both tried;
- every candidate is already *trimmed to the world*: D's edges are exactly
  the (d, e) pairs the product uses, so no two candidates share L(D) ∩ L(W)
  through irrelevant edges;
- the plan is tracked alongside (states (p, w, d), p = ``None`` once the
  execution has left L(P)): where P ∩ W takes e, D must take it too
  (condition 1, cover, is forced instead of tested), and with ``plausible``
  D may not take e where W leaves the plan closure P* (condition 4).

Each complete candidate with exactly n vertices that dilutes P (some
product state has p = ``None``, unless ``allow_equal``) is trimmed by
:func:`synth.inference.verify.trim_to_world` and verified by
:func:`synth.inference.verify.verify`; the first that passes is returned.  Because
every n' < n was exhausted first, its size is the minimum (``optimal``).

Complexity
----------
With Σ_t the events of W of type t and k = max |Σ_t|, a D with n vertices
has at most n·k decision slots with at most n + 1 choices each, so the
search visits O((n + 1)^(n·k)) candidates per n (far fewer in practice: only
slots the product reaches are decided, and cover fixes many).  Each search
node re-explores the product (P + 1) × W × D in O((|P| + 1)·|W|·n·k), and
each candidate pays one ``verify``: polynomial in |W|·n for an explicit or
``world`` observer, and exponential in the worst case for the ``perfect``
observer (the SDE of W ⊗ D).  Memory is O(n·k) for the search path plus one
exploration.  Use it for small worlds and n ≤ 3; the deadline makes it
answer ``unknown`` instead of running on.

>>> from synth.bench.families import grid_problem
>>> r = exhaustive_divulged(grid_problem(1, 2), max_states=3)
>>> r.status, r.states, r.optimal, r.encoding
('found', 2, True, 'baseline')
>>> exhaustive_divulged(grid_problem(2, 2), max_states=2).within    # none within the bound
2
"""

from __future__ import annotations

import time
from collections import deque

from synth.deadline import NO_DEADLINE, Deadline
from synth.status import Status
from synth.text import plural
from synth.model.closure import closure
from synth.model.pgraph import ACT, OBS, PGraph
from synth.model.problem import Problem
from synth.synthesis.divulged import Result
from synth.inference.verify import trim_to_world, verify

__all__ = ["exhaustive_divulged"]

_NONE = -1        # the decision "no edge" for a (vertex, event) slot


def exhaustive_divulged(problem: Problem, *, max_states: int = 3, plausible: bool = False,
                        allow_equal: bool = False, deadline: Deadline = NO_DEADLINE) -> Result:
    """The smallest D of MODEL §4 with at most ``max_states`` vertices, by enumeration.

    Parameters
    ----------
    problem : Problem
    max_states : int, optional (default 3)
        Largest n tried (≥ 1).
    plausible, allow_equal : bool
        MODEL §4 conditions 4 and 2, as for :func:`~synth.synthesis.divulged.find_divulged`.
    deadline : Deadline, optional
        A :func:`time.monotonic` instant; past it the answer is ``unknown``.

    Returns
    -------
    Result
        ``found`` (the first verified D at the smallest n, ``optimal=True``),
        ``none`` (``within=max_states``: no D with at most that many
        vertices) or ``unknown`` (deadline; ``impossible_below`` is the n
        being searched).  ``encoding`` is ``"baseline"``; ``steps`` has one
        entry per n with the number of ``candidates`` verified (``variables``
        and ``clauses`` are ``None``: there is no solver).

    Raises
    ------
    ValueError
        If ``max_states`` < 1.
    """
    if max_states < 1:
        raise ValueError(f"max_states must be at least 1 (got {max_states})")
    t0 = time.monotonic()
    W = problem.world
    steps: list = []

    def result(status, **kw) -> Result:
        D = kw.get("divulged")
        return Result(status=status, states=None if D is None else len(D.vertices),
                      encoding="baseline", seconds=time.monotonic() - t0, steps=tuple(steps),
                      **kw)

    if len(W.initial) != 1:
        return result(Status.NONE, optimal=False, divulged=None, within=max_states, verified=False,
                      message="the world has no initial vertex")
    green = None
    if plausible:
        c = closure(W, problem.goal, problem.solution)
        green = c.graph if c.solvable and c.graph is not None else None
        if green is None:
            return result(Status.NONE, optimal=False, divulged=None, within="any", verified=False,
                          message="no plan solves the problem: P* is empty")
    search = _Enumeration(problem, green, plausible, allow_equal, deadline)
    for n in range(1, max_states + 1):
        t_n = time.monotonic()
        search.tried = 0
        try:
            D = search.search({}, [search.t_init], n)
        except _Timeout:
            steps.append({"step": f"n={n}", "variables": None, "clauses": None,
                          "candidates": search.tried, "seconds": round(time.monotonic() - t_n, 4),
                          "result": "unknown"})
            return result(Status.UNKNOWN, optimal=False, divulged=None, within=None, verified=False,
                          impossible_below=n, message="time limit reached")
        steps.append({"step": f"n={n}", "variables": None, "clauses": None,
                      "candidates": search.tried, "seconds": round(time.monotonic() - t_n, 4),
                      "result": "unsat" if D is None else "sat"})
        if D is not None:
            return result(Status.FOUND, optimal=True, divulged=D, within=None, verified=True,
                          impossible_below=n)
    return result(Status.NONE, optimal=False, divulged=None, within=max_states, verified=False,
                  impossible_below=max_states + 1,
                  message=f"no D with at most {plural(max_states, 'vertex')}")


class _Timeout(Exception):
    """The deadline passed during the enumeration."""


class _Enumeration:
    """The search of :func:`exhaustive_divulged` over the partial D's of one problem
    (the module docstring, *How the candidates are enumerated*).

    ``green`` is P* with ``plausible``, else None; ``nodes`` counts the search
    nodes (the clock is read every 16), ``tried`` the candidates verified.
    """

    def __init__(self, problem: Problem, green, plausible: bool, allow_equal: bool,
                 deadline: Deadline):
        W, P = problem.world, problem.plan
        self.problem, self.W, self.P, self.green = problem, W, P, green
        self.plausible, self.allow_equal, self.deadline = plausible, allow_equal, deadline
        (self.w0,) = W.initial      # W is state-determined: one initial vertex
        self.t_init = W.types[self.w0]
        # events W enables at each world state, sorted; and its (unique) successor
        self.enabled = {w: sorted(e for e in W.out(w) if W.succ(w, e)) for w in W.vertices}
        self.p_init = tuple(sorted(P.initial, key=str)) or (None,)
        self.nodes = 0
        self.tried = 0

    def p_next(self, p, e):
        if p is None:
            return (None,)
        ts = self.P.succ(p, e)
        return tuple(ts) if ts else (None,)

    def explore(self, delta: dict, types: list):
        """BFS of (P+1) ⊗ W ⊗ D under the partial D ``delta``.

        Returns ``("open", d, e, forced, banned)`` for the first undecided slot
        met, ``("bad",)`` if a decided slot breaks cover (no edge where P ∩ W
        goes on) or plausibility (an edge where W leaves P*), else
        ``("done", escapes)``.
        """
        W, P, green, enabled, p_next = self.W, self.P, self.green, self.enabled, self.p_next
        start = [(p, self.w0, 0) for p in self.p_init]
        seen = set(start)
        queue = deque(start)
        escapes = False
        while queue:
            p, w, d = queue.popleft()
            if p is None:
                escapes = True
            for e in enabled[w]:
                (w2,) = W.succ(w, e)[:1]
                key = (d, e)
                in_plan = p is not None and bool(P.succ(p, e))
                banned = green is not None and not (w in green.types
                                                    and w2 in green.succ(w, e))
                if key not in delta:
                    return ("open", d, e, in_plan, banned)
                d2 = delta[key]
                if d2 == _NONE:
                    if in_plan:
                        return ("bad",)
                    continue
                if banned:
                    return ("bad",)
                for p2 in p_next(p, e):
                    s = (p2, w2, d2)
                    if s not in seen:
                        seen.add(s)
                        queue.append(s)
        return ("done", escapes)

    def search(self, delta: dict, types: list, n: int):
        """The first verified D with exactly ``n`` vertices that extends the partial
        D (``delta``, ``types``), or None; raises :class:`_Timeout` at the deadline."""
        deadline = self.deadline
        self.nodes += 1
        if deadline.limited and self.nodes % 16 == 0 and deadline.expired():
            raise _Timeout
        r = self.explore(delta, types)
        if r[0] == "bad":
            return None
        if r[0] == "done":
            if len(types) != n or not (r[1] or self.allow_equal):
                return None
            if deadline.expired():
                raise _Timeout
            self.tried += 1
            D = trim_to_world(self.W, _to_pgraph(delta, types))
            if verify(self.problem, D, plausible=self.plausible, allow_equal=self.allow_equal).ok:
                return D
            return None
        _, d, e, forced, banned = r
        if forced and banned:
            return None
        want = OBS if types[d] == ACT else ACT
        choices = [] if forced else [_NONE]
        if not banned:
            choices += [j for j in range(len(types)) if types[j] == want]
            if len(types) < n:
                choices.append(len(types))
        for d2 in choices:
            delta[(d, e)] = d2
            grown = d2 == len(types)
            if grown:
                types.append(want)
            found = self.search(delta, types, n)
            if grown:
                types.pop()
            del delta[(d, e)]
            if found is not None:
                return found
        return None


def _to_pgraph(delta: dict, types: list) -> PGraph:
    names = [f"d{i}" for i in range(len(types))]
    edges = [(names[d], names[d2], e) for (d, e), d2 in sorted(delta.items())
             if d2 != _NONE]
    return PGraph.build({names[i]: types[i] for i in range(len(types))}, [names[0]], edges)
