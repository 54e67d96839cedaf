"""``find_pair``: a plan to execute and a plan to divulge, found together (MODEL §4.3).

Given (W, V_goal, h, observer, scope, stipulations) and no plan, find P that
solves (W, V_goal) and D for it, in one of three modes:

- ``cover``: D satisfies MODEL §4 for P (cover, strictness, stipulations);
- ``plan``: D = P, published as it is;
- ``decoy``: D is a decoy cover of P (MODEL §4.2) and satisfies §4.

Minimality is lexicographic: the fewest D vertices, then the fewest P
vertices for that D.  The search (written up in ``encodings/pair.md``):

1. **D first.**  In modes ``cover`` and ``decoy``, any plan that solves the
   problem inside D (strictly, unless ``allow_equal``) does, when the scope
   is ``divulged``: the stipulations only look at D.  Such a plan exists iff
   one exists that is positional in the pairs (world state, D vertex) (the
   plan closure's policy on W ⊗ D), so D with n vertices is searched
   together with such a policy, in one solver model (family 13 of
   ``sat.md``); for an explicit or ``world`` observer the pairs carry the
   observer's state, which keeps the argument valid in scope ``executed``
   too.  With the perfect observer and scope ``executed``, the model finds D
   with a plan inside and then asks exactly whether some plan inside D
   avoids every observer state that fails (a closure on W ⊗ D ⊗ observer);
   a D for which none does is excluded and the search goes on.  In mode
   ``plan`` D must solve the problem itself (family 14).  n = 1, 2, …: the
   first n found is the minimum.
2. **Then P.**  For the D found, the smallest P: a plan that solves the
   derived world W ⊗ D in which the events D lacks (and, in scope
   ``executed``, the steps into a failing observer state) lead to a dead end
   ``⊥`` (:func:`synth.inference.decoy.inside_world`) is exactly a plan
   inside D; it is searched by size like D in mode ``plan``, below the size
   of the policy plan of step 1, which bounds it.
3. Every answer is verified: P by :func:`synth.model.solves.solves`, D by
   :func:`synth.inference.verify.verify` for P, and in mode ``decoy`` by
   :func:`synth.inference.decoy.is_decoy`.

Existence at any size is decided first (``within: "any"``), by a reached-set
model (explicit or ``world`` observer, modes ``cover``, ``decoy``) or the pair
game (:mod:`synth.synthesis.pair_game`, perfect observer; for strong-cyclic
problems in mode ``plan`` with the copies of pair-game.md, theorem SP, and
with a stipulation in hindsight there only its pairs count, its ``none`` is
not a proof); its pair bounds step 1.  Where nothing
decides, ``none`` holds within ``max_states`` or :data:`DEFAULT_MAX_STATES`,
stated in ``within``.

Strong-cyclic problems (MODEL §2.1): "solves" is strong-cyclic throughout (the
closure, the plans inside D, the decoy test, the verification), and the
encodings' families 13 and 14 ask reachability of the goal instead of
acyclicity (:mod:`synth.encodings.cyclic`); the pair game decides them in
modes ``cover`` and ``decoy`` (theorem SC) and, with the copies of theorem SP,
in mode ``plan``; there a ``none`` with a stipulation in hindsight is bounded
(``PairBound.exact``).

Stipulations in hindsight (``later``, MODEL §3.1; perfect observer only; the
game carries the observer's delayed knowledge, so its ``none`` holds at any
size and its pair bounds the search; exact when every conjunct is convex, else
a pair that fails bounds nothing: pair-game.md, theorem PH): the model gets the
present-tense problem (:func:`synth.inference.hindsight.present_tense`) and
every candidate D is checked in hindsight; one that fails is cut by the exact constraint of each
pair of streams where it fails (``encodings/sat.md``, family 10, *in
hindsight*: in scope ``divulged``, and in mode ``plan`` where D = P, the
checked streams are D's, so the constraint holds for every D) and the solve
at the same n repeats.  In scope ``executed`` (modes ``cover`` and ``decoy``) the
hindsight estimates still depend on D alone, but which of them are checked
depends on the plan: a candidate D is kept iff some plan inside it produces
only streams that pass, present tense and hindsight alike.  That is decided
exactly, by the closure of W ⊗ D ⊗ tracker whose tag after a stream is the
observer's state with the hindsight maps of its earlier moments
(:func:`_observer_tracker`); a D with no such plan is excluded with every D of
the same joint executions with W (they have the same plans inside, estimates
and hindsight estimates), so no good pair is lost and ``none`` stays a proof
within the bound.  Step 2 searches P in the same derived world.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from functools import lru_cache
from typing import Callable

from synth.deadline import Deadline
from synth.status import Status
from synth.text import plural
from synth.errors import InputError, Timeout, VerificationError
from synth.encodings import DEFAULT_SOLVER
from synth.encodings.instance import to_pgraph, used_transitions
from synth.encodings.registry import Capability, require
from synth.synthesis.options import MODES, PairOptions, options_from
from synth.synthesis.search import Outcome, size_search
from synth.model.json_form import pgraph_to_json, vertex_names
from synth.inference.hindsight import hindsight_violations, is_hindsight, present_tense
from synth.inference.decoy import inside_world, is_decoy, plan_inside
from synth.inference.verify import trim_to_world, verify
from synth.model.closure import closure
from synth.model.minimise import minimise
from synth.model.pgraph import PGraph
from synth.model.problem import DIVULGED, EXECUTED, PERFECT, STRONG_CYCLIC, Problem
from synth.model.solves import solves

__all__ = ["PairResult", "find_pair", "pair_search", "PairOptions", "MODES", "renamed",
           "DEFAULT_MAX_STATES", "sinks"]

#: The bound on D's size when nothing decides existence at any size.
DEFAULT_MAX_STATES = 12
_INITIAL_CAPACITY = 1


def sinks(P: PGraph) -> frozenset:
    """P's vertices without out-edges: its terminal vertices (MODEL §4.3)."""
    out = {e.source for e in P.edges}
    return frozenset(v for v in P.vertices if v not in out)


@dataclass(frozen=True)
class PairResult:
    """The answer of :func:`find_pair` (MODEL §4.3, §6).

    ``plan`` (P, terminal vertices: those without out-edges) and
    ``divulged`` (D) for ``found``; ``states`` and ``plan_states`` their
    sizes; ``optimal``: no pair with a smaller D exists, and no smaller P for
    this D; ``within``: for ``none``, the bound on D's size it was proven for,
    or ``"any"``.
    """

    status: Status
    mode: str
    plan: PGraph | None
    divulged: PGraph | None
    states: int | None
    plan_states: int | None
    optimal: bool
    within: int | str | None
    encoding: str
    seconds: float
    verified: bool
    steps: tuple = ()
    message: str = ""
    certified: bool | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "status", Status(self.status))

    def to_json(self) -> dict:
        return {
            "status": self.status, "mode": self.mode,
            "plan": None if self.plan is None else pgraph_to_json(self.plan),
            "terminal": None if self.plan is None else
            sorted(vertex_names(self.plan)[v] for v in sinks(self.plan)),
            "divulged": None if self.divulged is None else pgraph_to_json(self.divulged),
            "plan_states": self.plan_states, "states": self.states, "optimal": self.optimal,
            "within": self.within, "encoding": self.encoding,
            "seconds": round(self.seconds, 4), "verified": self.verified,
            "steps": [dict(s) for s in self.steps], "message": self.message,
            "certified": self.certified,
        }


def renamed(G: PGraph, prefix: str) -> PGraph:
    """G with vertices p0, p1, … (breadth-first from the start, edges sorted)."""
    order, seen = [], set()
    queue = sorted(G.initial, key=str)
    seen.update(queue)
    while queue:
        v = queue.pop(0)
        order.append(v)
        for e in sorted(G.out_edges(v), key=lambda e: (sorted(e.labels), str(e.target))):
            if e.target not in seen:
                seen.add(e.target)
                queue.append(e.target)
    order += [v for v in G.vertices if v not in seen]
    name = {v: f"{prefix}{i}" for i, v in enumerate(order)}
    return PGraph.build({name[v]: G.types[v] for v in order}, [name[v] for v in G.initial],
                        [(name[e.source], name[e.target], sorted(e.labels)) for e in G.edges])


def _with_plan(problem: Problem, P: PGraph) -> Problem:
    return problem.with_(plan=P, terminal=sinks(P))


def verify_pair(problem: Problem, P: PGraph, D: PGraph, mode: str,
                allow_equal: bool = False) -> tuple[str, ...]:
    """The conditions of MODEL §4.3 that (P, D) fails (empty: a valid pair); "solves" and
    "decoy" for the problem's solution concept (MODEL §2.1)."""
    failures = []
    s = solves(problem.world, problem.goal, P, sinks(P), problem.solution)
    if not s.ok:
        failures.append("solves")
    v = verify(_with_plan(problem, P), D, allow_equal=allow_equal or mode == "plan",
               witnesses=False)
    failures += list(v.failures)
    if mode == "decoy" and not is_decoy(problem.world, D, problem.goal, problem.solution):
        failures.append("decoy")
    return tuple(failures)


def _observer_tracker(problem: Problem, D: PGraph):
    """(label, bad) for :func:`inside_world`: the perfect observer's state, with what it
    will learn about earlier moments, and whether a checked estimate fails (MODEL §3, §3.1).

    The tag after a stream z is (X(z), groups): X(z) the (world, D) pairs behind z, and
    for each prefix u of z whose hindsight estimate can still fail a stipulation, the
    map from each pair of X(z) to the world states at the end of u behind it
    (:func:`synth.inference.hindsight.advance`), with |z| − |u| (kept only up to the
    largest bound k + 1, the least age kept when two prefixes give one map).  The tag
    is a function of z, so a plan avoids the bad tags iff every stream it produces
    passes.  ``bad``: a present-tense stipulation fails on X's estimate, or some
    ``later(k, φ)`` fails on H(u, z) with |z| − |u| ≤ k.  A map whose estimate is one
    world state is dropped once its tag has been judged: H(u, ·) only shrinks and is
    never empty, so its later verdicts repeat that one.  The start's tag is not judged
    by :func:`inside_world`; the verification of the pair judges the empty stream.
    """
    from synth.inference.hindsight import advance as _advance
    from synth.inference.streams import events_by_image as _inverse, step_pairs as _step_pairs
    from synth.model.formula import predicate
    W = problem.world
    (w0,) = W.initial
    (d0,) = D.initial
    inv = _inverse(problem, W.events | D.events)
    tests = [(s.formula.k if is_hindsight(s) else 0, predicate(s.formula, problem.groups))
             for s in problem.stipulations]
    bounds = [k for k, _ in tests]
    cap = max((k for k in bounds if k is not None), default=-1) + 1   # ages ≥ cap: past every k
    keep_old = None in bounds                   # an unbounded later(φ) reads every age

    memo: dict = {}

    def label(tag, e):
        if tag is None:
            X = frozenset({(w0, d0)})
            return X, frozenset({(frozenset({((w0, d0), frozenset({w0}))}), 0)})
        key = (tag, problem.h(e))
        out = memo.get(key)
        if out is None:
            out = memo[key] = step(tag, inv.get(key[1], ()))
        return out

    def step(tag, es):
        X, groups = tag
        X2 = _step_pairs(W, D, X, es)
        ages: dict = {}
        for group, age in groups:
            if len(frozenset().union(*(ws for _, ws in group))) == 1:
                continue
            if age + 1 >= cap and not keep_old:
                continue
            g2 = frozenset(_advance(W, D, dict(group), es).items())
            ages[g2] = min(ages.get(g2, cap), min(age + 1, cap))
        start = frozenset((pair, frozenset({pair[0]})) for pair in X2)
        ages[start] = 0
        return X2, frozenset(ages.items())

    @lru_cache(maxsize=None)
    def bad(tag):
        for group, age in tag[1]:
            E = frozenset().union(*(ws for _, ws in group))
            if any((k is None or age <= k) and not holds(E) for k, holds in tests):
                return True
        return False

    return label, bad


def find_pair(problem: Problem, *, divulge: str = "cover", max_states: int | None = None,
              encoding: str = "sat", solver: str | None = None, timeout: float | None = None,
              allow_equal: bool = False, observer_encoding: str = "cegar",
              certify: bool = False,
              progress: Callable[[str], None] | None = None,
              options: PairOptions | None = None) -> PairResult:
    """Find a plan P and a plan D to divulge for it (MODEL §4.3).

    Parameters
    ----------
    problem : Problem
        Its ``plan``, if any, is ignored: P is searched.
    divulge : {"cover", "plan", "decoy"}
    max_states : int, optional
        At most this many D vertices (default: decided at any size, else
        :data:`DEFAULT_MAX_STATES`).
    encoding : {"sat", "cpsat"}
    solver, timeout, allow_equal, observer_encoding, progress
        As for :func:`synth.synthesis.divulged.find_divulged` (``allow_equal``
        in mode ``cover`` admits L(D) ∩ L(W) = L(P) ∩ L(W)).
    certify : bool
        ``sat`` only: every unsat step (each size of D below the minimum, each
        size of P below its minimum, the any-size decision) is re-solved with
        proof logging and its DRAT proof checked (:mod:`synth.encodings.certify`);
        ``PairResult.certified`` is False when the answer rests on a step that
        is no SAT call (an unsolvable closure).
    options : PairOptions, optional
        All of the above as one checked value (:mod:`synth.synthesis.options`);
        then give no other keyword.

    Returns
    -------
    PairResult
        Every ``found`` pair has been verified by :func:`verify_pair`.

    Raises
    ------
    InputError
        For an unknown mode or encoding, ``max_states`` < 1, a strong-cyclic
        problem with an encoding that lacks it, or ``certify`` with ``cpsat``, or with a stipulation in hindsight in scope ``executed``
        (modes ``cover`` and ``decoy``).
    """
    options = options_from(PairOptions, options, dict(
        divulge=divulge, max_states=max_states, encoding=encoding, solver=solver,
        timeout=timeout, allow_equal=allow_equal, observer_encoding=observer_encoding,
        certify=certify, progress=progress))
    return pair_search(problem, options)


def pair_search(problem: Problem, options: PairOptions) -> PairResult:
    """:func:`find_pair` with its options checked already (MODEL §4.3)."""
    t0 = time.monotonic()
    deadline = Deadline(None if options.timeout is None else t0 + options.timeout)
    if problem.solution == STRONG_CYCLIC:       # the P encodings of synth.encodings.cyclic
        require(options.encoding, Capability.CYCLIC_PAIRS)
    problem = problem.with_(plan=None, terminal=None)
    later = next((st for st in problem.stipulations if is_hindsight(st)), None)
    if options.certify and later is not None and problem.scope == EXECUTED \
            and options.divulge != "plan":
        raise InputError(f"no certified answers with stipulations in hindsight in scope "
                         f"executed (a candidate D is excluded when the check finds no plan "
                         f"inside it, not by a proof): "
                         f"{later.text!r}", key="--certify", value=True)
    run = _PairRun(problem, options, deadline, t0)
    try:
        return run.go(options.max_states)
    except Timeout as e:
        return run.result(Status.UNKNOWN, message=str(e))


class _PairRun:
    def __init__(self, problem: Problem, options: PairOptions, deadline: Deadline, t0: float):
        o = options
        self.problem, self.options, self.mode, self.encoding = problem, o, o.divulge, o.encoding
        self.backend = o.backend
        self.solver_name, self.allow_equal = o.solver_name, o.allow_equal
        self.exact = o.observer_encoding == "exact" and problem.observer.perfect
        self.deadline, self.t0 = deadline, t0
        self.say = o.progress or (lambda _m: None)
        self.steps: list = []
        self.present = present_tense(problem)   # what the encodings get (MODEL §3.1)
        self.cuts = 0                           # candidates excluded in hindsight
        self.hindsight_cuts: list = []          # (stipulation, u, u·v) cut exactly
        self.certify = o.certify
        self.uncertified = False                # the answer rests on a step no SAT call

    def result(self, status, *, plan=None, divulged=None, optimal=False, within=None,
               message="") -> PairResult:
        return PairResult(status, self.mode, plan, divulged,
                          None if divulged is None else len(divulged.vertices),
                          None if plan is None else len(plan.vertices), optimal, within,
                          self.encoding, time.monotonic() - self.t0,
                          plan is not None, tuple(self.steps), message,
                          certified=(status != Status.UNKNOWN and not self.uncertified)
                          if self.certify else None)

    def certificate(self, enc, step: dict) -> None:
        """Certify the last unsat answer of ``enc`` into ``step`` (``certify``)."""
        if not self.certify:
            return
        from synth.encodings.certify import certify_unsat
        cert = certify_unsat(enc.cnf.formula, enc.cnf.refutation())
        step["certificate"] = cert.to_json()
        self.say(f"{step['step']}: unsat certified (DRAT proof of "
                 f"{plural(cert.proof_lines, 'line')})")

    def timed_out(self) -> bool:
        return self.deadline.expired()

    def model(self, inst, capacity: int, mode: str, strict_inside: bool = False,
              streams=()):
        be = self.backend
        cls = be.bounded
        kw = dict(allow_equal=self.allow_equal, deadline=self.deadline, pair=mode,
                  strict_inside=strict_inside)
        if be.can(Capability.SOLVERS):
            kw["solver"] = self.solver_name
            kw["record"] = self.certify
        t = time.monotonic()
        enc = cls(inst, capacity, **kw)
        for s in streams:
            enc.add_stream(s)
        self.steps.append({"step": "build", "capacity": capacity, "mode": mode,
                           "variables": enc.size[0], "clauses": enc.size[1],
                           "seconds": round(time.monotonic() - t, 4)})
        return enc

    # -- the search ------------------------------------------------------------
    def go(self, max_states):
        from synth.encodings.instance import build_instance
        problem = self.problem
        if not closure(problem.world, problem.goal, problem.solution).solvable:
            self.uncertified = True     # Algorithm 1, no SAT call
            return self.result(Status.NONE, within="any",
                               message="no plan solves the problem (the plan closure is empty)")
        inst = build_instance(self.present, self.deadline)
        hi = max_states if max_states is not None else DEFAULT_MAX_STATES
        best, why = None, ""    # (D, a plan inside it) of any size; why none is known
        if not inst.perfect and self.mode in ("cover", "decoy"):
            early = self.any_size(inst)
            if early is None:
                return self.result(Status.UNKNOWN, message="time limit reached")
            if early is False:
                return self.result(Status.NONE, within="any",
                                   message="no pair of any size: no reached set holds a plan "
                                           "and satisfies the stipulations")
            best = early
        elif inst.perfect:
            from synth.synthesis.pair_game import pair_bound    # deferred: it loads pysat
            game = pair_bound(problem, self.mode, self.allow_equal, self.deadline,
                              self.passes)
            self.steps.append(game.step)
            self.say(f"any size: {game.step['positions']} positions explored, "
                     f"{game.status} in {game.step['seconds']:.2f} s")
            if game.status == Status.NONE and game.exact:
                self.uncertified = True     # the game, no SAT call
                return self.result(Status.NONE, within="any", message=game.message)
            if game.status == Status.UNKNOWN and self.timed_out():
                return self.result(Status.UNKNOWN, message="time limit reached")
            best = game.pair
            if best is None:
                undecided = game.message if game.status != Status.NONE else (
                    "in mode plan on a strong-cyclic problem its none is a proof without "
                    "stipulations in hindsight only, encodings/pair-game.md, theorem SP")
                self.say(f"any size: undecided ({undecided}); searching by size alone")
                why = f" (the pair game did not decide: {undecided})"
        if best is not None:
            upper = len(best[0].vertices)
            hi = upper - 1 if max_states is None else min(max_states, upper - 1)
        D, P0, n = self.divulged_first(inst, hi) if hi >= 1 else (None, None, 0)
        if D is None and n is None and best is not None:
            return self.unknown_with(*best)
        if D is None and best is not None and n is not None and \
                (max_states is None or len(best[0].vertices) <= max_states):
            D, P0 = best
        if D is None:
            if n is None:
                return self.result(Status.UNKNOWN, message="time limit reached")
            bound = hi if best is None else max_states
            return self.result(Status.NONE, within=bound,
                               message=f"no pair with a D of at most {plural(bound, 'vertex')}"
                                       f"{why}")
        if self.mode == "plan":
            P = D
        else:
            P = self.plan_for(D, P0)
            if P is None:
                return self.result(Status.UNKNOWN, divulged=D, message="time limit reached "
                                   "while the smallest plan for D was searched")
        P, D = renamed(P, "p"), renamed(D, "d")
        failures = verify_pair(problem, P, D, self.mode, self.allow_equal)
        if failures:
            raise VerificationError(f"find-pair produced a pair that fails "
                                    f"{', '.join(failures)}")
        message = "" if self.present is problem else "verified in hindsight" + (
            f"; {plural(self.cuts, 'smaller candidate')} excluded (no plan inside them "
            f"keeps the stipulations in hindsight)" if self.cuts else "") + (
            f"; {plural(len(self.hindsight_cuts), 'pair')} of streams cut for failing in "
            f"hindsight" if self.hindsight_cuts else "")
        return self.result(Status.FOUND, plan=P, divulged=D, optimal=True, message=message)

    def unknown_with(self, D: PGraph, P: PGraph) -> PairResult:
        """Time limit, a pair of any size known: ``unknown`` with it (verified, not minimal)."""
        P, D = renamed(D if self.mode == "plan" else P, "p"), renamed(D, "d")
        if verify_pair(self.problem, P, D, self.mode, self.allow_equal):
            raise VerificationError("find-pair: the pair of any size fails once minimised")
        below = 1 + max((int(s["step"][2:]) for s in self.steps if s["step"].startswith("n=")
                         and s.get("result") == "unsat"), default=0)
        return self.result(Status.UNKNOWN, plan=P, divulged=D, message=(
            f"time limit reached: a pair of any size (D with {len(D.vertices)}) is known, "
            f"not proven minimal; every D has at least {plural(below, 'vertex')}"))

    def passes(self, P: PGraph, D: PGraph) -> bool:
        """Whether the game's (P, D) passes in hindsight too; it must pass
        :func:`verify_pair` in the present tense (else a bug: :class:`VerificationError`)."""
        failures = verify_pair(self.present, P, D, self.mode, self.allow_equal)
        if failures:
            raise VerificationError(f"find-pair: the pair game's pair fails "
                                    f"{', '.join(failures)}")
        return self.present is self.problem or not (
            verify_pair(self.problem, P, D, self.mode, self.allow_equal)
            or hindsight_violations(_with_plan(self.problem, P), D))

    def any_size(self, inst):
        """Explicit or world observer, modes cover and decoy: a reached set R of
        W ⊗ h⁻¹⟨SDE(I)⟩ holding a plan (``pair.md``).  (D_R minimised, its policy
        plan), False (no pair of any size) or None (time limit)."""
        t = time.monotonic()
        model = require("sat", Capability.PAIRS).reached_sets   # sat's has the pair families
        rs = model(inst, allow_equal=self.allow_equal, deadline=self.deadline, pair=self.mode,
                   solver=self.solver_name or DEFAULT_SOLVER, record=self.certify)
        try:
            r = rs.solve(None, None, self.deadline)
            self.steps.append({"step": "any size", "variables": rs.size[0],
                               "clauses": rs.size[1], "seconds": round(time.monotonic() - t, 4),
                               "result": {True: "sat", False: "unsat"}.get(r, "unknown")})
            if r is False:
                self.certificate(rs, self.steps[-1])
            self.say(f"any size: {'a pair exists' if r else 'none' if r is False else 'unknown'}"
                     f" in {time.monotonic() - t:.2f} s")
            if not r:
                return r
            D = minimise(trim_to_world(self.problem.world, rs.realise()))
            return D, rs.policy_plan()
        finally:
            rs.close()

    def divulged_first(self, inst, hi: int):
        """Step 1: (D, a plan inside it, n) for the smallest n ≤ hi; (None, None, hi) for
        none; (None, None, None) on the time limit."""
        problem, mode = self.problem, self.mode
        perfect = problem.observer.perfect
        executed = problem.scope == EXECUTED
        streams: list = []

        def build(capacity: int):
            enc = self.model(inst, capacity, mode, streams=streams)
            for cut in self.hindsight_cuts:
                enc.add_hindsight(*cut)
            return enc

        def attempt(enc, n: int):
            t = time.monotonic()
            found = self.solve_at(enc, inst, n, streams, perfect and executed and mode != "plan")
            outcome = Outcome.of(None if found is None else bool(found))
            self.steps.append({"step": f"n={n}", "seconds": round(time.monotonic() - t, 4),
                               "result": outcome.word, "cuts": len(enc.streams)})
            if outcome is Outcome.NONE:
                self.certificate(enc, self.steps[-1])
            self.say(f"D with n={n}: {'found' if found else 'unknown' if found is None else 'none'}"
                     f" in {time.monotonic() - t:.2f} s")
            return outcome, found

        answer = size_search(1, hi, min(_INITIAL_CAPACITY, hi), build, attempt,
                             lambda capacity: 2 * capacity)
        if answer.outcome is Outcome.FOUND:
            return answer.found[0], answer.found[1], answer.n
        if answer.outcome is Outcome.UNKNOWN:
            return None, None, None
        return None, None, hi

    def solve_at(self, enc, inst, n, streams, blocking):
        """(D, P) with exactly n D vertices, False, or None (time limit)."""
        from synth.synthesis.candidates import add_hindsight_cuts
        problem, mode = self.present, self.mode
        W = problem.world
        while True:
            if self.timed_out():
                return None
            r = enc.solve(n, None, self.deadline)
            if r is not True:
                return r
            raw = enc.decode()
            if enc.cut_unfounded(raw):
                continue
            D = trim_to_world(W, to_pgraph(inst, raw))
            P = D if mode == "plan" else enc.policy_plan(raw)
            sub = _with_plan(problem, P)
            if blocking:
                # perfect observer, scope executed: is there a plan inside D whose
                # streams avoid every failing observer state, in hindsight too?  The
                # present tense first (a smaller closure; its plan may pass anyway)
                P = self.plan_passing(D)
                if P is not None:
                    return D, P
                self.block(enc, raw)
                if problem is not self.problem:
                    self.cuts += 1
                    self.say(f"D with n={n}: no plan inside the candidate keeps the "
                             f"stipulations, in hindsight included; "
                             f"{plural(self.cuts, 'candidate')} excluded")
                continue
            ver = verify(sub, D, allow_equal=self.allow_equal or mode == "plan",
                         witnesses=False)
            late = hindsight_violations(_with_plan(self.problem, P), D) \
                if ver.ok and problem is not self.problem else ()
            if late:
                # the checked streams are D's here (scope divulged, or D = P): the
                # exact constraint of each failing pair of streams holds for every D
                add_hindsight_cuts(enc, late, self.problem.stipulations, self.hindsight_cuts)
                self.say(f"D with n={n}: candidate fails {plural(len(late), 'estimate')} in "
                         f"hindsight; {plural(len(self.hindsight_cuts), 'hindsight cut')}")
                continue
            if ver.ok:
                failures = verify_pair(self.problem, P, D, mode, self.allow_equal)
                if failures:
                    raise VerificationError(f"find-pair: the model's pair fails "
                                            f"{', '.join(failures)}")
                return D, P
            if ver.failures == ("stipulations",) and problem.observer.perfect:
                new = list(dict.fromkeys(x.stream for x in ver.check.violations))
                for s in new[:64]:
                    if s not in streams:
                        streams.append(s)
                    enc.add_stream(s)
                continue
            raise VerificationError(f"find-pair: encoding {enc.name} produced a D that fails "
                                    f"{', '.join(ver.failures)}")

    def plan_passing(self, D: PGraph):
        """A plan inside D whose pair with D passes :func:`verify_pair`, or None when no
        plan inside D produces only streams that pass (perfect observer, scope
        ``executed``; see ``_observer_tracker``).  With stipulations in hindsight the
        closure of the present tense is tried first: its plan, if it passes, will do."""
        W, goal = self.problem.world, self.problem.goal
        problems = (self.present, self.problem) if self.present is not self.problem \
            else (self.problem,)
        for problem in problems:
            label, bad = _observer_tracker(problem, D)
            P = plan_inside(W, D, goal, problem.solution, label=label, bad=bad)
            if P is None:
                return None         # the relaxation has none: nor has the problem
            if not verify_pair(self.problem, P, D, self.mode, self.allow_equal):
                return P
        return None

    def block(self, enc, raw: dict) -> None:
        """Exclude this D (its transitions on the pairs W ⊗ D uses) from the model."""
        enc.block(raw, used_transitions(enc.inst.world_graph, raw["delta"]))

    def plan_for(self, D: PGraph, P0: PGraph):
        """Step 2: the smallest plan inside D (below the policy plan P0's size); None on
        the time limit.

        In scope ``executed`` the plan must avoid the failing observer states too.  With
        stipulations in hindsight (perfect observer) the search runs first in the
        derived world of the present tense, which is smaller and admits every plan the
        full one admits: if its smallest plan passes in hindsight, it is the smallest;
        else the full derived world is searched from that size on.
        """
        best = minimise(P0)
        hi = len(best.vertices) - 1
        problem = self.present
        if problem.scope != EXECUTED:
            found = self.smallest_inside(D, None, 1, hi)
        elif not problem.observer.perfect:
            found = self.smallest_inside(D, _filter_tracker(problem, D), 1, hi)
        else:
            found = self.smallest_inside(D, _observer_tracker(problem, D), 1, hi)
            if problem is not self.problem and found and \
                    verify_pair(self.problem, found[0], D, self.mode, self.allow_equal):
                self.say(f"P with {plural(found[1], 'vertex')} inside D fails in hindsight; "
                         f"searching again among the plans that pass")
                found = self.smallest_inside(D, _observer_tracker(self.problem, D),
                                             found[1], hi)
        if found is None:
            return None
        return found[0] if found else best

    def smallest_inside(self, D: PGraph, tracker, lo: int, hi: int):
        """(P, n): a plan with the least n in lo..hi vertices that solves the derived
        world (:func:`inside_world` with ``tracker``, a (label, bad) pair, or None);
        False when there is none; None on the time limit."""
        from synth.encodings.instance import build_instance
        if lo > hi:
            return False
        problem = self.present
        kw = {} if tracker is None else dict(zip(("label", "bad"), tracker))
        G, goals = inside_world(problem.world, D, problem.goal, **kw)
        derived = Problem(world=G, goal=goals, plan=None, terminal=None,
                          observer=PERFECT, scope=DIVULGED, solution=problem.solution)
        dinst = build_instance(derived, self.deadline)

        def attempt(enc, n: int):
            if self.timed_out():
                return Outcome.UNKNOWN, None
            while True:
                r = enc.solve(n, None, self.deadline)
                if r is None:
                    return Outcome.UNKNOWN, None
                if not r:
                    break
                raw = enc.decode()
                if not enc.cut_unfounded(raw):
                    break
            self.steps.append({"step": f"plan n={n}", "result": "sat" if r else "unsat"})
            if not r:
                self.certificate(enc, self.steps[-1])
            self.say(f"P with {plural(n, 'vertex')} inside D: {'found' if r else 'none'}")
            if not r:
                return Outcome.NONE, None
            # a plan of the derived world is a plan of W: its events are W's
            return Outcome.FOUND, trim_to_world(problem.world, to_pgraph(dinst, raw))

        answer = size_search(
            lo, hi, min(max(_INITIAL_CAPACITY, lo), hi),
            lambda capacity: self.model(dinst, capacity, "plan",
                                        strict_inside=not self.allow_equal),
            attempt, lambda capacity: 2 * capacity)
        if answer.outcome is Outcome.FOUND:
            return answer.found, answer.n
        return None if answer.outcome is Outcome.UNKNOWN else False


def _filter_tracker(problem: Problem, D: PGraph):
    """(label, bad) for an explicit or ``world`` observer: its state B, and whether the
    stipulations fail on D's estimate of B (MODEL §3)."""
    from synth.inference.observers import observer_states
    W, obs = problem.world, problem.observer
    groups, tests = problem.groups, [s.formula for s in problem.stipulations]
    inv: dict = {}
    for e in W.events:
        inv.setdefault(problem.h(e), []).append(e)
    failing = {o.state for o in observer_states(problem.with_(plan=D), D, scope=DIVULGED)
               if not all(f.evaluate(o.estimate, groups) for f in tests)}

    def label(B, e):
        if B is None:
            return obs.initial(W)
        return obs.step(W, B, problem.h(e), inv)

    return label, failing.__contains__
