"""Solver-free baselines for ``find_pair`` (MODEL §4.3): a plan first, then its D.

:func:`synth.synthesis.pairs.find_pair` searches P and D together.  The two
baselines here choose P without a solver and then ask
:func:`synth.synthesis.divulged.find_divulged` for the smallest D for that P
(mode ``cover``; ``decoy=True`` in mode ``decoy``), or check D = P with
:func:`synth.inference.observers.check` (mode ``plan``):

- :func:`policy_pair` (encoding ``"baseline-policy"``): P is the plan that
  follows the plan closure's policy π (MODEL §2), :func:`policy_plan`.  One
  plan, one D search.  Another plan may admit a smaller D, or a D where π
  admits none: the answer is never ``optimal``, and "no D for π" is
  ``unknown``, not ``none``.
- :func:`enumerate_pair` (encoding ``"baseline-enumerate"``): every plan of
  :func:`small_plans` (the state-determined plans inside P* with at most k
  vertices that solve the problem, k = 3 by default), each followed by a D
  search; the pair with the fewest D vertices, then the fewest P vertices.
  Complete only among plans of at most k vertices, so its answer is
  ``optimal`` only where that suffices (see :func:`enumerate_pair`).

Both return :class:`~synth.synthesis.pairs.PairResult`, every ``found`` pair
checked by :func:`~synth.synthesis.pairs.verify_pair`; ``none`` only when no
plan solves the problem at all (the plan closure is empty).

>>> from synth.bench.families import home_problem
>>> r = policy_pair(home_problem(2, 2))
>>> r.status, r.encoding, r.optimal, r.states
('found', 'baseline-policy', False, 2)
"""

from __future__ import annotations

import time
from collections import deque
from typing import Callable, Iterator

from synth.deadline import NO_DEADLINE, Deadline
from synth.status import Status
from synth.errors import InputError, Timeout, VerificationError
from synth.inference.observers import check
from synth.model.closure import closure
from synth.model.minimise import minimise
from synth.model.pgraph import ACT, OBS, PGraph
from synth.model.problem import Problem
from synth.model.solves import solves
from synth.synthesis.pairs import MODES, PairResult, renamed, sinks, verify_pair

__all__ = ["BASELINES", "DEFAULT_PLAN_STATES", "policy_plan", "small_plans", "policy_pair",
           "enumerate_pair"]

#: The baselines, by the name ``synth bench --task pair`` gives them.
BASELINES = ("baseline-policy", "baseline-enumerate")
#: The largest plan :func:`enumerate_pair` tries when not told.
DEFAULT_PLAN_STATES = 3
_NONE = -1          # the decision "no edge" for a (plan vertex, event) slot


def policy_plan(problem: Problem) -> PGraph | None:
    """The plan that follows the plan closure's policy π from the start (MODEL §2, §2.1).

    Parameters
    ----------
    problem : Problem
        W and V_goal; its plan is ignored.

    Returns
    -------
    PGraph or None
        The sub-graph of W reached from the start by taking π(w) at every
        non-goal ``act`` vertex and every observation W emits at every
        non-goal ``obs`` vertex, stopping at goal vertices (its vertices are
        W's, its terminal vertices those without out-edges: the goals
        reached).  It solves (W, V_goal): π leads to vertices that turned
        green earlier, so every execution ends at a goal.  None when no plan
        solves the problem.

    Examples
    --------
    >>> from synth.model.pgraph import ACT, OBS, PGraph
    >>> W = PGraph.build({"s": ACT, "o": OBS, "g": ACT, "d": OBS}, ["s"],
    ...                  [("s", "o", "go"), ("s", "d", "jump"), ("o", "g", "ok")])
    >>> P = policy_plan(Problem(W, frozenset({"g"})))
    >>> P.vertices, sorted((e.source, e.target, sorted(e.labels)) for e in P.edges)
    (('s', 'o', 'g'), [('o', 'g', ['ok']), ('s', 'o', ['go'])])
    """
    W, goal = problem.world, problem.goal
    c = closure(W, goal, problem.solution)
    if not c.solvable:
        return None
    (start,) = W.initial
    types, edges = {start: W.types[start]}, []
    queue = deque([start])
    while queue:
        v = queue.popleft()
        if v in goal:
            continue
        labels = [c.policy[v]] if W.types[v] == ACT else sorted(W.labels_at(v))
        for e in labels:
            for v2 in W.succ(v, e):
                edges.append((v, v2, e))
                if v2 not in types:
                    types[v2] = W.types[v2]
                    queue.append(v2)
    return PGraph.build(types, [start], edges)


def small_plans(problem: Problem, max_plan_states: int = DEFAULT_PLAN_STATES, *,
                one_action: bool = False, deadline: Deadline = NO_DEADLINE) -> Iterator[PGraph]:
    """The state-determined plans with at most ``max_plan_states`` vertices that solve
    (W, V_goal), inside P*, fewest vertices first (MODEL §2; §2.1: the problem's concept).

    Parameters
    ----------
    problem : Problem
        W and V_goal; its plan is ignored.
    max_plan_states : int
        k ≥ 1: the largest plan generated.
    one_action : bool
        Only plans that take at most one action at each ``act`` vertex.
    deadline : Deadline, optional
        A :class:`~synth.deadline.Deadline`; past it :class:`~synth.errors.Timeout`
        is raised while the plans are generated.

    Returns
    -------
    iterator of PGraph
        Plans on ``p0 …`` (``p0`` initial, numbered in the order a breadth-first
        search of P ⊗ W meets them), each solving (W, V_goal) with its
        vertices without out-edges as terminal ones.  Every plan P with at
        most k vertices that solves the problem (and takes at most one action
        at each vertex, with ``one_action``) has exactly one plan among them
        with the same L(P) ∩ L(W) up to the numbering: the part of P that
        L(P) ∩ L(W) uses, which solves whenever P does and has no more
        vertices.

    Raises
    ------
    InputError
        If ``max_plan_states`` is not an integer ≥ 1 (at once, not when iterated).

    Notes
    -----
    P is grown lazily along P ⊗ W, like D in
    :func:`synth.synthesis.baseline.exhaustive_divulged`: the first time the
    breadth-first search meets a decision P has not made, it branches.  At an
    ``obs`` plan vertex the decision is per observation: no edge, or an edge
    to an existing ``act`` vertex or a new one (while fewer than n exist).
    At an ``act`` vertex it is per action likewise, or, with ``one_action``,
    one decision: no action, or one action and its target.  A solving plan
    stays inside P* (MODEL §2, lemma), so an edge whose world target is not
    green is never taken; a non-goal ``obs`` joint state handles every
    observation (its plan vertex cannot be terminal); a non-goal ``act``
    joint state needs an action (with ``one_action``); an ``act`` vertex
    takes only actions available at every world state it meets.  Each
    complete candidate is then judged by :func:`synth.model.solves.solves`.
    Exponential in k, and in the number of actions without ``one_action``.

    Examples
    --------
    >>> from synth.model.pgraph import ACT, OBS, PGraph
    >>> W = PGraph.build({"s": ACT, "o": OBS, "g": ACT, "d": OBS}, ["s"],
    ...                  [("s", "o", "go"), ("s", "d", "jump"), ("o", "g", "ok")])
    >>> [sorted(e.labels)[0] for P in small_plans(Problem(W, frozenset({"g"})))
    ...  for e in P.edges]
    ['go', 'ok']
    """
    if isinstance(max_plan_states, bool) or not isinstance(max_plan_states, int) \
            or max_plan_states < 1:
        raise InputError("must be an integer of at least 1", key="max_plan_states",
                         value=max_plan_states)
    return _PlanGrower(problem, one_action, deadline).plans(max_plan_states)


class _PlanGrower:
    """The search of :func:`small_plans`: decisions ``delta`` keyed by (p, event), or by
    (p, None) for the one decision of an ``act`` vertex with ``one_action``; a value is
    a target, ``_NONE``, or (action, target) for the latter."""

    def __init__(self, problem: Problem, one_action: bool, deadline: Deadline):
        self.W, self.goal, self.solution = problem.world, problem.goal, problem.solution
        self.green = closure(self.W, self.goal, self.solution).green
        self.one_action, self.deadline = one_action, deadline
        self.enabled = {w: sorted(e for e in self.W.labels_at(w) if self.W.succ(w, e))
                        for w in self.W.vertices}

    def plans(self, k: int) -> Iterator[PGraph]:
        W = self.W
        (w0,) = W.initial
        if w0 not in self.green:
            return
        for n in range(1, k + 1):
            yield from self.grow({}, [W.types[w0]], n)

    def target(self, w, e):
        (w2,) = self.W.succ(w, e)
        return w2

    def explore(self, delta: dict):
        """BFS of P ⊗ W under the partial plan ``delta``: ("open", p, e, w) for the first
        undecided slot (e None: an ``act`` vertex's one decision), ("bad",) when a
        decision rules P out, ("done",)."""
        W, goal, green = self.W, self.goal, self.green
        (w0,) = W.initial
        seen = {(0, w0)}
        queue = deque(seen)
        while queue:
            p, w = queue.popleft()
            acting = W.types[w] == ACT
            if acting and self.one_action:
                pick = delta.get((p, None))
                if pick is None:
                    return ("open", p, None, w)
                if pick == _NONE:
                    if w not in goal:
                        return ("bad",)         # a dead end outside the goal
                    continue
                steps = [pick]
            else:
                steps = []
                for e in self.enabled[w]:
                    if (p, e) not in delta:
                        return ("open", p, e, w)
                    if delta[(p, e)] != _NONE:
                        steps.append((e, delta[(p, e)]))
                    elif not acting and w not in goal:
                        return ("bad",)         # an observation a non-terminal p ignores
                if acting and any(e not in W.out(w) for e in self.actions_of(delta, p)):
                    return ("bad",)             # an action w does not offer
                if acting and not steps and w not in goal:
                    return ("bad",)             # a dead end outside the goal
            for e, p2 in steps:
                if e not in W.out(w) or self.target(w, e) not in green:
                    return ("bad",)
                nxt = (p2, self.target(w, e))
                if nxt not in seen:
                    seen.add(nxt)
                    queue.append(nxt)
        return ("done",)

    @staticmethod
    def actions_of(delta: dict, p) -> list:
        return [e for (q, e), v in delta.items() if q == p and v != _NONE]

    def choices(self, types: list, n: int, p, e, w) -> list:
        """The values the slot (p, e) met at world state w may take."""
        W, green = self.W, self.green
        want = OBS if types[p] == ACT else ACT
        targets = [j for j in range(len(types)) if types[j] == want]
        if len(types) < n:
            targets.append(len(types))
        if e is None:
            out = [_NONE] if w in self.goal else []
            return out + [(a, j) for a in self.enabled[w] if self.target(w, a) in green
                          for j in targets]
        out = [] if W.types[w] == OBS and w not in self.goal else [_NONE]
        return out + (targets if self.target(w, e) in green else [])

    def grow(self, delta: dict, types: list, n: int) -> Iterator[PGraph]:
        self.deadline.check("plans were enumerated")
        r = self.explore(delta)
        if r[0] == "bad":
            return
        if r[0] == "done":
            if len(types) == n:
                P = self.as_plan(delta, types)
                if solves(self.W, self.goal, P, sinks(P), self.solution).ok:
                    yield P
            return
        _, p, e, w = r
        for value in self.choices(types, n, p, e, w):
            delta[(p, e)] = value
            j = value if e is not None else (value[1] if value != _NONE else _NONE)
            grown = j == len(types)
            if grown:
                types.append(OBS if types[p] == ACT else ACT)
            yield from self.grow(delta, types, n)
            if grown:
                types.pop()
            del delta[(p, e)]

    @staticmethod
    def as_plan(delta: dict, types: list) -> PGraph:
        names = [f"p{i}" for i in range(len(types))]
        edges = []
        for (p, e), v in delta.items():
            if v == _NONE:
                continue
            label, j = v if e is None else (e, v)
            edges.append((names[p], names[j], label))
        return PGraph.build({names[i]: t for i, t in enumerate(types)}, [names[0]],
                            sorted(edges))


# ------------------------------------------------------------------ the pair of one plan

class _Search:
    """One baseline call: its settings, clock and steps; the D of one plan at a time."""

    def __init__(self, problem, mode, encoding, solver, timeout, allow_equal, say, name):
        from synth.encodings.registry import Capability, backend, check_solver, require
        if mode not in MODES:
            raise InputError(f"unknown mode; choose one of {', '.join(MODES)}",
                             key="--divulge", value=mode)
        backend(encoding)
        if mode == "decoy":
            require(encoding, Capability.DECOYS, key="--encoding")
        solver = check_solver(encoding, solver)
        self.t0 = time.monotonic()
        self.deadline = Deadline(None if timeout is None else self.t0 + timeout)
        self.problem = problem.with_(plan=None)
        self.mode, self.encoding, self.solver = mode, encoding, solver
        self.allow_equal, self.say, self.name = allow_equal, say or (lambda _m: None), name
        self.steps: list = []

    def left(self) -> float | None:
        """Seconds until the deadline (raises Timeout once it has passed)."""
        rest = self.deadline.remaining()
        if rest is not None and rest <= 0:
            raise Timeout("plans were tried")
        return rest

    def divulged_for(self, P: PGraph, max_states: int | None):
        """(D or None, conclusive): the smallest D for P (mode plan: P itself, if the
        stipulations hold); ``conclusive`` is False when the search for P ran out of
        time or of its budget."""
        sub = self.problem.with_(plan=P)
        t = time.monotonic()
        if self.mode == "plan":
            self.left()
            if max_states is not None and len(P.vertices) > max_states:
                return None, True
            ok = check(sub, P, witnesses=False).ok
            self.steps.append({"step": "check D = P", "plan_states": len(P.vertices),
                               "result": "holds" if ok else "violated",
                               "seconds": round(time.monotonic() - t, 4)})
            return (P if ok else None), True
        from synth.synthesis.divulged import find_divulged
        r = find_divulged(sub, max_states=max_states, encoding=self.encoding,
                          solver=self.solver, timeout=self.left(), allow_equal=self.allow_equal,
                          explain=False, decoy=self.mode == "decoy")
        self.steps.append({"step": "find-divulged", "plan_states": len(P.vertices),
                           "result": r.status, "states": r.states, "within": r.within,
                           "seconds": round(time.monotonic() - t, 4)})
        self.say(f"P with {len(P.vertices)} vertices: D {r.status}"
                 + (f" with {r.states} vertices" if r.status == Status.FOUND else ""))
        D = r.divulged        # with ``unknown``: the best D found before the time limit
        if D is not None and max_states is not None and len(D.vertices) > max_states:
            D = None
        return D, r.status in (Status.FOUND, Status.NONE)

    def result(self, status, *, plan=None, divulged=None, optimal=False, within=None,
               message: str) -> PairResult:
        if plan is not None:
            plan, divulged = renamed(plan, "p"), renamed(divulged, "d")
            failures = verify_pair(self.problem, plan, divulged, self.mode, self.allow_equal)
            if failures:
                raise VerificationError(f"{self.name} produced a pair that fails "
                                        f"{', '.join(failures)}")
        return PairResult(status, self.mode, plan, divulged,
                          None if divulged is None else len(divulged.vertices),
                          None if plan is None else len(plan.vertices), optimal, within,
                          self.name, time.monotonic() - self.t0, plan is not None,
                          tuple(self.steps), message)

    def unsolvable(self) -> PairResult:
        return self.result(Status.NONE, within="any",
                           message="no plan solves the problem (the plan closure is empty)")


def policy_pair(problem: Problem, *, divulge: str = "cover", max_states: int | None = None,
                encoding: str = "sat", solver: str | None = None, timeout: float | None = None,
                allow_equal: bool = False,
                progress: Callable[[str], None] | None = None) -> PairResult:
    """Baseline 1: P = the plan of the closure's policy π, then its smallest D (MODEL §4.3).

    Parameters
    ----------
    problem : Problem
        Its ``plan``, if any, is ignored.
    divulge : {"cover", "plan", "decoy"}
    max_states : int, optional
        At most this many D vertices (default: ``find_divulged``'s).
    encoding, solver, timeout, allow_equal, progress
        As for :func:`synth.synthesis.pairs.find_pair`; ``encoding`` and
        ``solver`` are those of the D search.

    Returns
    -------
    PairResult
        ``encoding="baseline-policy"``.  ``found``: P is :func:`policy_plan`
        minimised (the same L(P) ∩ L(W)) and D the smallest for it (mode
        ``plan``: D = P); never ``optimal``, since another plan may admit a
        smaller D.  ``none`` (``within="any"``) only when no plan solves the
        problem; ``unknown`` when π admits no D (another plan may) or on the
        time limit, the message says which.

    Raises
    ------
    InputError
        For an unknown mode, encoding or solver.
    VerificationError
        If a pair fails :func:`~synth.synthesis.pairs.verify_pair`: a bug.
    """
    run = _Search(problem, divulge, encoding, solver, timeout, allow_equal, progress,
                  "baseline-policy")
    P = policy_plan(run.problem)
    if P is None:
        return run.unsolvable()
    P = minimise(P)
    try:
        D, conclusive = run.divulged_for(P, max_states)
    except Timeout as e:
        return run.result(Status.UNKNOWN, message=str(e))
    if D is None:
        why = ("the stipulations fail on D = P" if divulge == "plan" else
               "find-divulged found no D for it" if conclusive else
               "find-divulged did not answer for it (time limit)")
        return run.result(Status.UNKNOWN, message=f"P = the policy plan π: {why}; another "
                                                  f"plan may have a D (this baseline is "
                                                  f"incomplete)")
    return run.result(Status.FOUND, plan=P, divulged=D,
                      message="P = the policy plan π, D the smallest for it; not optimal: "
                              "another plan may admit a smaller D")


def _smallest(states: int, allow_equal: bool) -> str:
    """Why a pair whose D has ``states`` (1 or 2) vertices is the smallest
    (:func:`enumerate_pair`)."""
    if states == 1:
        return "the smallest pair: D has one vertex, the fewest any D can have"
    why = (" but for the one-vertex plan, tried first (one vertex divulges only the empty "
           "execution)" if allow_equal else "")
    return (f"the smallest pair: no D has fewer than 2 vertices{why}, and every smaller "
            f"plan was tried")


def enumerate_pair(problem: Problem, *, divulge: str = "cover",
                   max_plan_states: int = DEFAULT_PLAN_STATES, max_states: int | None = None,
                   encoding: str = "sat", solver: str | None = None,
                   timeout: float | None = None, allow_equal: bool = False,
                   progress: Callable[[str], None] | None = None) -> PairResult:
    """Baseline 2: every plan of :func:`small_plans`, each with its smallest D (MODEL §4.3).

    Parameters
    ----------
    problem : Problem
        Its ``plan``, if any, is ignored.
    divulge : {"cover", "plan", "decoy"}
    max_plan_states : int
        k: plans with at most k vertices are tried (default 3).
    max_states, encoding, solver, timeout, allow_equal, progress
        As for :func:`policy_pair`.

    Returns
    -------
    PairResult
        ``encoding="baseline-enumerate"``.  ``found``: of the pairs (P, the
        smallest D for P), the one with the fewest D vertices, then the
        fewest P vertices; P is tried by increasing size, and once a pair
        is known each D search is bounded below its D.  ``optimal`` only
        when that is a proof: in mode ``plan`` (the first P, by size, whose
        stipulations hold: a pair with a smaller D = P would have been
        tried), and in the other modes when D has at most 2 vertices and
        every smaller plan's search answered: no D has fewer than 2 but, with
        ``allow_equal``, that of the one-vertex plan, which is tried first (a
        one-vertex D divulges only the empty execution).
        Otherwise a larger plan may admit a smaller D; the message says so.
        ``none`` (``within="any"``) only when no plan solves the problem;
        ``unknown`` when no plan of at most k vertices has a D, or on the
        time limit with no pair yet (with a pair, ``found``, not optimal).

    Raises
    ------
    InputError
        For an unknown mode, encoding or solver, or ``max_plan_states`` < 1.
    VerificationError
        If a pair fails :func:`~synth.synthesis.pairs.verify_pair`: a bug.
    """
    run = _Search(problem, divulge, encoding, solver, timeout, allow_equal, progress,
                  "baseline-enumerate")
    plans = small_plans(run.problem, max_plan_states, one_action=divulge != "plan",
                        deadline=run.deadline)
    if not closure(run.problem.world, run.problem.goal, run.problem.solution).solvable:
        return run.unsolvable()
    # A D has two vertices at least, but with allow_equal: one vertex divulges only the
    # empty execution, which only the one-vertex plan has, and plans come by size.
    least = 2
    best = None                 # (D, P) with the fewest D vertices so far
    tried, conclusive = 0, True
    scope = f"among the plans with at most {max_plan_states} vertices"
    try:
        for P in plans:
            bound = max_states if best is None else len(best[0].vertices) - 1
            if best is not None and max_states is not None:
                bound = min(bound, max_states)
            if bound is not None and bound < least:
                break
            D, answered = run.divulged_for(P, bound)
            tried += 1
            conclusive = conclusive and answered
            if D is None:
                continue
            best = (D, P)
            if divulge == "plan":
                return run.result(Status.FOUND, plan=P, divulged=D, optimal=True,
                                  message=f"the smallest pair: D = P is the smallest plan "
                                          f"whose stipulations hold, and a smaller one would "
                                          f"have been tried first")
            if conclusive and len(D.vertices) <= least:
                return run.result(Status.FOUND, plan=P, divulged=D, optimal=True,
                                  message=_smallest(len(D.vertices), allow_equal))
    except Timeout as e:
        if best is None:
            return run.result(Status.UNKNOWN, message=f"{e} ({tried} plans tried)")
        return run.result(Status.FOUND, plan=best[1], divulged=best[0],
                          message=f"{e}: the best pair of the {tried} plans tried; "
                                  f"not optimal")
    if best is None:
        what = (f"no plan with at most {max_plan_states} vertices solves the problem"
                if tried == 0 else f"none of the {tried} plans {scope} that solve the "
                                   f"problem has a D" + ("" if conclusive else
                                                         " (some searches did not answer)"))
        return run.result(Status.UNKNOWN, message=f"{what}; a larger plan may (this baseline is "
                                             f"complete only {scope})")
    return run.result(Status.FOUND, plan=best[1], divulged=best[0],
                      message=f"the best pair {scope} ({tried} tried); not optimal: a larger "
                              f"plan may admit a smaller D")
