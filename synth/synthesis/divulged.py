"""``find_divulged``: the synthesis problem of MODEL §4, end to end.

Given (W, V_goal, P, V_term, h, observer, scope, stipulations), find a
p-graph D with L(P) ∩ L(W) ⊆ L(D), L(D) ∩ L(W) ⊋ L(P) ∩ L(W) (unless
``allow_equal``), the stipulations holding on every checked estimate, and
optionally L(D) ∩ L(W) ⊆ L(P*) (``plausible``); with as few vertices as
possible.

The search:

1. Existence at any size is decided first.  With an explicit or ``world``
   observer, by the encoding's reached-set model (``SatReachedSets``,
   ``CpSatReachedSets`` or ``IlpReachedSets``, MODEL §4); with the
   ``perfect`` observer, by the knowledge game
   (:mod:`synth.synthesis.strategy`, MODEL §4.1), after its early
   refutation.  ``none`` there is ``none`` within ``"any"``; a D found there
   (minimised) bounds the size search.
2. Bounded D is searched for n = 1, 2, … below that bound on one solver per
   capacity N (N = 1, 2, 4, 8, 9, 10, …; assumptions on the vertex-slot literals), so
   the first n found is the minimum; if every n below the bound is
   impossible, the any-size D is the minimum.  Either way the answer is
   ``optimal``.  With the ``perfect`` observer the bounded model is exact
   (knowledge slots, ``observer_encoding="exact"``) or refined by stream
   cuts (``"cegar"``).
3. Each model is decoded, checked for unfounded reachability (loop cuts),
   trimmed to the executions of L(W), and verified by
   :func:`synth.inference.verify.verify` before it is returned; a D failing
   verification is a :class:`VerificationError` (a bug), never an answer.

Stipulations in hindsight (``later``, MODEL §3.1): the encodings get the
present-tense problem (:func:`synth.inference.hindsight.present_tense`) and
each candidate that fails in hindsight is cut out by the exact constraint of
each violated pair of streams (family 10 *in hindsight* of
``encodings/sat.md``; :func:`synth.synthesis.candidates.add_hindsight_cuts`),
so ``optimal`` still means every smaller n was refuted.  The knowledge game
carries the observer's delayed knowledge in its nodes
(:mod:`synth.synthesis.delayed`): exact when every conjunct of every
``later`` formula is convex (``encodings/knowledge.md``, theorem H), so its
``none`` holds at any size and its D bounds the size search; otherwise a
relaxation, whose ``none`` still holds, but whose D, if it fails in
hindsight, leaves a size search bounded by ``max_states`` or
:data:`DEFAULT_HINDSIGHT_STATES` (stated in ``within``).
"""

from __future__ import annotations

import os
import time
from typing import Callable

from synth.deadline import Deadline
from synth.status import Status
from synth.encodings import DEFAULT_SOLVER
from synth.encodings.registry import NAMES, Capability, solver_names
from synth.synthesis.candidates import CandidateSearch
from synth.synthesis.collector import rare_collections
from synth.synthesis.result import Result
from synth.synthesis.search import Outcome, size_search
from synth.synthesis.options import (DEFAULT_OBSERVER_ENCODING, OBSERVER_ENCODINGS,
                                     DivulgedOptions, options_from)
from synth.errors import Timeout, VerificationError
from synth.inference.hindsight import hindsight_violations, present_tense
from synth.inference.verify import trim_to_world, verify
from synth.model.minimise import minimise
from synth.model.pgraph import PGraph
from synth.model.problem import Problem

__all__ = ["Result", "find_divulged", "divulged_search", "DivulgedOptions", "ENCODINGS",
           "DEFAULT_SOLVER", "OBSERVER_ENCODINGS",
           "DEFAULT_OBSERVER_ENCODING", "DEFAULT_HINDSIGHT_STATES", "solver_names"]

ENCODINGS = NAMES
INITIAL_CAPACITY = 1   # vertex slots of the first solver; grown while no D is found
#: Without anchors the capacity doubles up to DOUBLING_LIMIT slots, then grows by one
#: (``encodings/sat.md``, *Searching n*): past it, each size is solved on a model
#: of exactly its own width.
DOUBLING_LIMIT = 8
#: Every encoding: a lower-bound clique of k ≥ MIN_ANCHORS executions numbers D's
#: vertices instead of BFS (``encodings/sat.md``, family 3), on models of
#: capacity k + ANCHOR_SLACK, then k + 2·ANCHOR_SLACK, k + 4·ANCHOR_SLACK, …
MIN_ANCHORS = 3
ANCHOR_SLACK = 2
#: The bound on D's size for ``decoy=True`` without ``max_states``.
DEFAULT_DECOY_STATES = 12
#: The bound on D's size when a stipulation in hindsight that is not convex fails on the
#: game's D (``encodings/knowledge.md``, theorem H).
DEFAULT_HINDSIGHT_STATES = 12
NO_STIPULATION = (": cover and strictness (and plausibility, if asked) rule it out "
                  "whatever the stipulations")
#: Seconds past the deadline that an ``unknown`` may spend verifying the best D known.
UNKNOWN_VERIFY_GRACE = 5.0
#: ``sat`` without anchors numbers D along the plan's longest execution first
#: (``Instance.spine``; ``encodings/sat.md``, family 3, *Spine numbering*), not
#: breadth first alone.
SPINE = True


def _plural(k: int, word: str, words: str | None = None) -> str:
    """``1 vertex``, ``2 vertices``: ``k`` and the word in the right number."""
    return f"{k} {word if k == 1 else (words or word + 's')}"


def _describe(inst, key, streams=()) -> dict:
    i, where = key
    stip = inst.problem.stipulations[i].text
    if where is None:
        return {"stipulation": stip}
    if isinstance(where, tuple) and where and where[0] == "stream":
        return {"stipulation": stip, "stream": list(streams[where[1]])}
    if isinstance(where, tuple) and where and where[0] == "hindsight":
        return {"stipulation": stip, "earlier_stream": list(where[1]),
                "stream": list(where[2])}
    if isinstance(where, tuple) and where and where[0] == "slot":
        sc = inst.stream_classes
        return {"stipulation": stip,
                "stream": [inst.images[x] for x in sc.stream[where[1]]]}
    return {"stipulation": stip, "observer_state": sorted(map(str, where))}


def _explain(sat_with, enc, count: int, deadline) -> list:
    """A smallest unsatisfiable set of stipulations, and where each bites.

    ``sat_with(indices, deadline)`` decides the problem exactly with only
    those stipulations (True, False, None on time-out).  First the set of
    stipulations is shrunk by deletion (exact: each trial is a full
    decision), then, within it, the (stipulation, place) selectors of the
    solver's core are shrunk by deletion (each trial an unsat proof of the
    encoding with fewer constraints, so every set kept is unsatisfiable).
    ``enc`` is None when there is no solver core to shrink.
    """
    keep = list(range(count))
    if sat_with([], deadline) is not False:
        for i in range(count):
            trial = [j for j in keep if j != i]
            if sat_with(trial, deadline) is False:
                keep = trial
    else:
        keep = []
    if not keep:
        return []
    if enc is None or enc.solve(None, [k for k in enc.selectors if k[0] in keep],
                                deadline) is not False:
        return [(i, None) for i in keep]
    keys = [k for k in enc.core_selectors() if k[0] in keep]
    i = 0
    while i < len(keys):
        trial = keys[:i] + keys[i + 1:]
        if {k[0] for k in trial} == set(keep) and enc.solve(None, trial, deadline) is False:
            keys = trial
        else:
            i += 1
    return keys


def find_divulged(problem: Problem, *, max_states: int | None = None, encoding: str = "sat",
                  solver: str | None = None, timeout: float | None = None,
                  plausible: bool = False, allow_equal: bool = False,
                  explain: bool = True, observer_encoding: str = DEFAULT_OBSERVER_ENCODING,
                  node_budget: int | None = None, certify: bool = False,
                  dimacs: str | os.PathLike | None = None, decoy: bool = False,
                  progress: Callable[[str], None] | None = None,
                  options: DivulgedOptions | None = None) -> Result:
    """Find a divulged plan D for ``problem`` (MODEL §4).

    Parameters
    ----------
    problem : Problem
    max_states : int, optional
        Search D with at most this many vertices.  Without it, the search is
        complete: existence at any size is decided first (MODEL §4, §4.1).
    encoding : {"sat", "cpsat", "ilp"}
    solver : str, optional
        A python-sat solver name for ``sat`` (default ``glucose4``, :data:`DEFAULT_SOLVER`).
    timeout : float, optional
        Seconds; past it the answer is ``unknown`` with the best bounds known.
    plausible, allow_equal : bool
        MODEL §4 conditions 4 and 2.
    explain : bool
        For ``none``, compute the explanation (a smallest unsatisfiable set
        of stipulations); benchmarks switch it off to time the decision alone.
    observer_encoding : {"exact", "cegar"}
        Perfect observer, bounded search: the exact knowledge-slot model
        (``sat``, ``cpsat``) or refinement by stream cuts (always for ``ilp``).
    node_budget : int, optional
        Knowledge nodes the perfect observer's any-size decision may explore
        (default :data:`synth.synthesis.strategy.DEFAULT_NODE_BUDGET`); past
        it, the bounded search goes on alone (``unknown`` unless it finds D
        or ``max_states`` bounds it).
    certify : bool
        ``sat`` only: re-solve every unsat step the answer rests on with a
        proof-logging solver and check the DRAT proof
        (:mod:`synth.encodings.certify`); ``Result.certified`` says whether
        the whole answer rests on checked proofs.
    dimacs : path, optional
        ``sat`` only: write every SAT call of the encoding to this directory
        as a DIMACS file with a comment header (created if missing).
    decoy : bool
        ``sat`` and ``cpsat``: D must also be a decoy cover of P, for the problem's
        solution concept (MODEL §4.2, §2.1).  The
        any-size decisions do not know decoys, so only their ``none`` is
        used: without ``max_states`` the size search is bounded by
        :data:`DEFAULT_DECOY_STATES` (stated in ``within``).  Likewise a
        stipulation in hindsight that is not convex and fails on the game's D
        (see the module docstring): :data:`DEFAULT_HINDSIGHT_STATES`.
    progress : callable, optional
        Called with one line of text per step.
    options : DivulgedOptions, optional
        All of the above as one checked value (:mod:`synth.synthesis.options`);
        then give no other keyword.

    Returns
    -------
    Result
        Every ``found`` D has been verified by :func:`synth.inference.verify.verify`.

    Raises
    ------
    InputError
        For an unknown encoding, solver or observer encoding, or
        ``max_states`` < 1.
    VerificationError
        If a decoded D fails verification: a bug in an encoding.
    """
    options = options_from(DivulgedOptions, options, dict(
        max_states=max_states, encoding=encoding, solver=solver, timeout=timeout,
        plausible=plausible, allow_equal=allow_equal, explain=explain,
        observer_encoding=observer_encoding, node_budget=node_budget, certify=certify,
        dimacs=dimacs, decoy=decoy, progress=progress))
    return divulged_search(problem, options)


def divulged_search(problem: Problem, options: DivulgedOptions) -> Result:
    """:func:`find_divulged` with its options checked already (MODEL §4), the
    collector's collections made rare meanwhile (:func:`rare_collections`)."""
    with rare_collections():
        return _search(problem, options)


def _search(problem: Problem, options: DivulgedOptions) -> Result:
    t0 = time.monotonic()
    deadline = Deadline(None if options.timeout is None else t0 + options.timeout)
    if options.dimacs is not None:
        options.dimacs.mkdir(parents=True, exist_ok=True)
    from synth.encodings.instance import build_instance

    say = options.progress or (lambda _msg: None)
    try:
        inst = build_instance(present_tense(problem), deadline)
    except Timeout as e:
        say(str(e))
        return Result(status=Status.UNKNOWN, states=None, optimal=False, divulged=None,
                      within=None, encoding=options.encoding, seconds=time.monotonic() - t0,
                      verified=False, message=str(e))
    run = _Run(problem, inst, options, deadline, t0)
    try:
        return run.go(options.max_states)
    except Timeout as e:
        return run.unknown(run.proven_below, str(e))


class _Run:
    """One call of :func:`find_divulged`: its settings, its steps and its best D."""

    def __init__(self, problem: Problem, inst, options: DivulgedOptions, deadline: Deadline,
                 t0: float):
        from synth.synthesis.strategy import DEFAULT_NODE_BUDGET
        o = options
        self.problem, self.inst, self.options = problem, inst, o
        self.backend = o.backend
        self.cls, self.encoding, self.solver_name = self.backend.bounded, o.encoding, o.solver_name
        self.plausible, self.allow_equal, self.explain = o.plausible, o.allow_equal, o.explain
        self.deadline, self.t0 = deadline, t0
        self.say = o.progress or (lambda _msg: None)
        # the exact knowledge slots: perfect observer, and an encoding that has them
        self.exact = (o.observer_encoding == "exact" and problem.observer.perfect
                      and self.backend.can(Capability.EXACT_OBSERVER))
        self.node_budget = DEFAULT_NODE_BUDGET if o.node_budget is None else o.node_budget
        self.certify, self.dimacs, self.decoy = o.certify, o.dimacs, o.decoy
        self.steps: list = []
        self.best: PGraph | None = None
        self.proven_below = 1          # no D with fewer vertices exists
        self.uncertified = False       # the answer rests on a step that is no SAT call
        self.calls = 0                 # SAT calls written as DIMACS
        self.label = ""                # what the current SAT call decides
        self.present = inst.problem    # the stipulations in hindsight relaxed (MODEL §3.1)
        self.hindsight = self.present is not problem
        self.hindsight_cuts: list = []  # (stipulation, u, u·v): the cuts in hindsight
        self.bound_note = ""           # why the size search is bounded, when it is
        self.anchors = None            # the lower bound's clique, numbering D
        self.best_from = ""            # where the best D came from (reached-set, game)

    # -- answers -------------------------------------------------------------
    def result(self, status, **kw) -> Result:
        D = kw.get("divulged")
        kw.setdefault("states", None if D is None else len(D.vertices))
        certified = None
        if self.certify:
            certified = status != Status.UNKNOWN and not self.uncertified
        if self.hindsight and status == Status.FOUND and not kw.get("message"):
            kw["message"] = ("verified in hindsight" + (
                f"; {_plural(len(self.hindsight_cuts), 'pair')} of streams cut for failing "
                f"in hindsight" if self.hindsight_cuts else ""))
        return Result(status=status, encoding=self.encoding,
                      seconds=time.monotonic() - self.t0, steps=tuple(self.steps),
                      certified=certified, **kw)

    # -- checkable answers ----------------------------------------------------
    def watch(self, enc) -> None:
        """Write every SAT call of ``enc`` as DIMACS (``--dimacs``)."""
        if self.dimacs is None or getattr(enc, "cnf", None) is None:
            return
        from synth.encodings.certify import dimacs

        def write(assumptions, result):
            self.calls += 1
            path = self.dimacs / f"call-{self.calls:04d}.cnf"
            comments = [f"synth find-divulged, sat encoding, SAT call {self.calls}: {self.label}",
                        "sat: the constraints written so far have a model (a candidate, "
                        "verified next); unsat: they have none",
                        f"this solver answered: {_word(result)}"]
            path.write_text(dimacs(enc.cnf.formula, assumptions, comments), encoding="utf-8")
        enc.cnf.observer = write

    def certificate(self, enc, step: dict) -> None:
        """Certify the last unsat answer of ``enc`` (``--certify``) into ``step``."""
        if not self.certify:
            return
        from synth.encodings.certify import certify_unsat
        t = time.monotonic()
        cert = certify_unsat(enc.cnf.formula, enc.cnf.refutation())
        step["certificate"] = cert.to_json()
        self.say(f"{step['step']}: unsat certified (DRAT proof of "
                 f"{_plural(cert.proof_lines, 'line')}, checked in "
                 f"{time.monotonic() - t:.2f} s)")

    def unknown(self, impossible_below: int, why: str = "time limit reached") -> Result:
        """``unknown``, with the best D known if it can be verified within
        :data:`UNKNOWN_VERIFY_GRACE` seconds (the deadline may have passed already)."""
        best = self.best
        if best is not None:
            try:
                best = self.verified_best(grace=UNKNOWN_VERIFY_GRACE)
            except Timeout:
                why += (f" (the best D known, with {len(best.vertices)} vertices, could not "
                        f"be verified in time: not shown)")
                best = None
        self.say(f"{why}: no D below {_plural(impossible_below, 'vertex', 'vertices')}"
                 + (f", best D found has {len(best.vertices)}" if best is not None else ""))
        return self.result(Status.UNKNOWN, optimal=False, divulged=best,
                           within=None, verified=best is not None,
                           impossible_below=impossible_below, message=why)

    def none_any(self, message: str, explanation=(), game: bool = False) -> Result:
        """``none`` within "any"; ``game``: it rests on the knowledge game (no SAT call,
        so ``--certify`` cannot certify it)."""
        if game:
            self.uncertified = True
        return self.result(Status.NONE, optimal=False, divulged=None, within="any", verified=False,
                           explanation=tuple(explanation), message=message)

    def timed_out(self) -> bool:
        return self.deadline.expired()

    # -- the search ----------------------------------------------------------
    def go(self, max_states: int | None) -> Result:
        inst = self.inst
        if not self.allow_equal and not inst.escapes:
            return self.none_any("P already takes every execution W allows from where it goes: "
                                 "no D dilutes it (use --allow-equal to admit "
                                 "L(D) ∩ L(W) = L(P) ∩ L(W))")
        if not inst.perfect:
            early = self.reached_sets()
        else:
            early = self.knowledge_game()
        if isinstance(early, Result):
            return early
        if self.decoy:            # the any-size D need not be a decoy: no bound from it
            self.best = None
            if max_states is None:
                max_states = DEFAULT_DECOY_STATES
        if self.bound_note and max_states is None:
            max_states = DEFAULT_HINDSIGHT_STATES
        upper = None if self.best is None else len(self.best.vertices)
        hi = upper - 1 if upper is not None else None
        if max_states is not None:
            hi = max_states if hi is None else min(hi, max_states)
        if hi is None:      # the any-size decision ran out of budget: search without a bound
            hi = max(len(inst.world.vertices) * len(inst.joint.states), INITIAL_CAPACITY)
        if hi < 1:      # the any-size D has one vertex: nothing smaller to look for
            return self.result(Status.FOUND, optimal=True, divulged=self.verified_best(),
                               within=None, verified=True, impossible_below=upper)
        lo = self.lower_bound()
        if lo > hi:
            if upper is not None and upper <= (max_states if max_states is not None else upper):
                return self.result(Status.FOUND, optimal=True, divulged=self.verified_best(),
                                   within=None, verified=True, impossible_below=upper)
            keys = self.explain_bound(hi) if self.explain else []
            return self.result(Status.NONE, optimal=False, divulged=None, within=max_states,
                               verified=False, impossible_below=lo,
                               explanation=tuple(_describe(inst, k) for k in keys),
                               message=f"every D needs at least "
                                       f"{_plural(lo, 'vertex', 'vertices')}"
                                       + ("" if keys or not self.explain else NO_STIPULATION))
        status, D, n, enc_info = self.bounded(hi, lo)
        if status is Status.FOUND:
            return self.result(Status.FOUND, optimal=True, divulged=D, within=None, verified=True,
                               impossible_below=n)
        if status is Status.UNKNOWN:
            return self.unknown(n)
        # every n ≤ hi is impossible
        if upper is not None and upper <= (max_states if max_states is not None else upper):
            self.say(f"no D below {_plural(upper, 'vertex', 'vertices')}: the any-size D is "
                     f"the minimum")
            return self.result(Status.FOUND, optimal=True, divulged=self.verified_best(),
                               within=None, verified=True, impossible_below=upper)
        if max_states is None:
            return self.unknown(hi + 1, "no D within the search's own bound and the "
                                "any-size decision ran out of budget")
        enc, search = enc_info
        if self.explain and enc.anchors is not None:
            # the anchors rest on every stipulation, and the trials drop some
            enc.close()
            search = self.model(enc.N, search.streams, search.slots)
            enc = search.enc
        self.label = "explaining none: a trial with fewer stipulations"
        keys = _explain(search.run_with, enc, len(self.problem.stipulations),
                        self.deadline) if self.explain else []
        enc.close()
        return self.result(Status.NONE, optimal=False, divulged=None, within=max_states,
                           verified=False, impossible_below=max_states + 1,
                           explanation=tuple(_describe(inst, k, enc.streams) for k in keys),
                           message=f"no D with at most {_plural(max_states, 'vertex', 'vertices')}"
                           + ("" if keys or not self.explain else NO_STIPULATION)
                           + (f" ({self.bound_note})" if self.bound_note else ""))

    def reached_sets(self):
        """Explicit or world observer: the reached-set model decides any size (MODEL §4)."""
        be = self.backend
        RS = be.reached_sets
        kw = dict(plausible=self.plausible, allow_equal=self.allow_equal, deadline=self.deadline)
        if be.can(Capability.SOLVERS):
            kw["solver"] = self.solver_name
            kw["record"] = self.certify or self.dimacs is not None
        t = time.monotonic()
        rs = RS(self.inst, **kw)
        self.watch(rs)
        build = time.monotonic() - t
        v, c = rs.size
        t = time.monotonic()
        self.label = "any size: is there a reached set R (a D of any size)?"
        r = rs.solve(None, None, self.deadline)
        step = {"step": "any size", "variables": v, "clauses": c,
                "build_seconds": round(build, 4),
                "seconds": round(time.monotonic() - t, 4), "result": _word(r)}
        self.steps.append(step)
        if r is False:
            self.certificate(rs, step)
        self.say(f"any size: {v} variables, {c} clauses, {_word(r)} in "
                 f"{time.monotonic() - t:.2f} s")
        if r is None:
            rs.close()
            return self.unknown(1)
        if r is False:
            self.label = "explaining none: a trial with fewer stipulations"
            keys = _explain(lambda idx, dl: rs.solve(None, [k for k in rs.selectors
                                                           if k[0] in idx], dl),
                            rs, len(self.problem.stipulations), self.deadline) \
                if self.explain else []
            rs.close()
            return self.none_any("no D of any size satisfies the stipulations"
                                 + ("" if keys or not self.explain else NO_STIPULATION),
                                 [_describe(self.inst, k) for k in keys])
        D_R = trim_to_world(self.problem.world, rs.realise())
        rs.close()
        self.adopt(D_R, "reached-set")
        return None

    def knowledge_game(self):
        """Perfect observer: early refutation, then the knowledge game (MODEL §4.1)."""
        from synth.synthesis.delayed import DelayedKnowledge
        from synth.synthesis.strategy import (SafeSubsets, decide, early_refutation,
                                              strategy_divulged)
        inst, problem = self.inst, self.present
        oracle = SafeSubsets(problem.stipulations, problem.groups)

        def delayed_for(stips):
            return DelayedKnowledge(inst, stips, problem.groups) if self.hindsight else None
        delayed = delayed_for(self.problem.stipulations)
        t = time.monotonic()
        refuted = early_refutation(inst, oracle, plausible=self.plausible,
                                   deadline=self.deadline, budget=self.node_budget)
        if refuted is not None:
            stream, reason, bad = refuted
            self.steps.append({"step": "early refutation", "seconds":
                               round(time.monotonic() - t, 4), "result": "none"})
            self.say(f"early refutation: {reason} (stream {' '.join(stream) or 'ε'})")
            return self.none_any(f"no D of any size: {reason}",
                                 [{"stipulation": problem.stipulations[i].text,
                                   "stream": list(stream)} for i in bad], game=True)
        t = time.monotonic()
        d = decide(inst, oracle, plausible=self.plausible, allow_equal=self.allow_equal,
                   deadline=self.deadline, budget=self.node_budget, delayed=delayed)
        self.steps.append({"step": "any size", "nodes": d.explored, "lost": d.lost,
                           "seconds": round(time.monotonic() - t, 4),
                           "result": {"found": "sat", "none": "unsat"}.get(d.status, "unknown")})
        self.say(f"any size: {_plural(d.explored, 'knowledge node')} explored, {d.status} in "
                 f"{time.monotonic() - t:.2f} s")
        if d.status == Status.NONE:
            keys = []
            if self.explain:
                def none_with(idx, dl):
                    sub = SafeSubsets([problem.stipulations[i] for i in idx], problem.groups)
                    r = decide(inst, sub, plausible=self.plausible,
                               allow_equal=self.allow_equal, deadline=dl,
                               budget=self.node_budget, delayed=delayed_for(
                                   [self.problem.stipulations[i] for i in idx])).status
                    return {"found": True, "none": False}.get(r)
                keys = _explain(none_with, None, len(problem.stipulations), self.deadline)
            message = f"no D of any size: {d.reason}"
            if not keys and self.explain:
                message += NO_STIPULATION
            explanation = [{"stipulation": problem.stipulations[i].text} for i, _ in keys]
            if d.stream is not None:
                explanation = [{"stipulation": problem.stipulations[i].text,
                                "stream": [inst.images[x] for x in d.stream]}
                               for i in d.stipulations]
            return self.none_any(message, explanation, game=True)
        if d.status == Status.UNKNOWN:
            if self.timed_out():
                return self.unknown(1)
            self.say(f"the any-size decision stopped ({d.reason}); searching by size alone")
            return None
        D = trim_to_world(problem.world, strategy_divulged(inst, d.strategy))
        if self.hindsight and hindsight_violations(self.problem, D):
            if delayed.exact:
                raise VerificationError("the knowledge game's D fails a stipulation in "
                                        "hindsight although the game is exact for them")
            self.bound_note = (f"the knowledge game's D fails in hindsight, and "
                               f"{', '.join(delayed.inexact)} is not convex: the game is "
                               f"exact only for convex ones (encodings/knowledge.md, theorem H)")
            self.say("any size: the game's D fails a stipulation in hindsight that is not "
                     "convex; the search is bounded")
            return None
        self.adopt(D, "strategy")
        return None

    def adopt(self, D: PGraph, what: str) -> None:
        """Keep an any-size D, minimised, as the bound of the size search.

        It is verified when it is returned (:meth:`verified_best`); as a bound
        it needs no check: a smaller D found instead is verified itself.
        """
        self.best = minimise(D)
        self.best_from = what
        self.say(f"a D with {_plural(len(self.best.vertices), 'vertex', 'vertices')} exists "
                 f"(minimised {what} D)")

    def verified_best(self, grace: float = 0.0) -> PGraph:
        """The any-size D, verified now that it is the answer (a bug if it fails);
        ``Timeout`` past the search's deadline, or ``grace`` seconds past it (or past
        now, if it has passed).  The answer is then ``unknown``."""
        deadline = self.deadline.extended(grace) if grace else self.deadline
        check = verify(self.problem, self.best, plausible=self.plausible,
                       allow_equal=self.allow_equal, witnesses=False, deadline=deadline)
        if not check.ok:
            raise VerificationError(f"the {self.best_from} D fails verification: "
                                    f"{check.failures}")
        return self.best

    def lower_bound(self) -> int:
        """Perfect observer: plan executions no D can merge (a clique); 1 otherwise.
        A clique of at least MIN_ANCHORS executions becomes ``self.anchors``.

        Not with ``--certify`` or ``--dimacs``: every size below the minimum is
        then refuted by a SAT call, certified or written for re-checking.
        """
        if not self.inst.perfect or self.certify or self.dimacs is not None or self.decoy:
            return 1
        from synth.synthesis.strategy import plan_clique
        t = time.monotonic()
        clique = plan_clique(self.inst, plausible=self.plausible, deadline=self.deadline)
        lo = max(1, len(clique))
        if len(clique) >= MIN_ANCHORS:
            self.anchors = clique
        self.steps.append({"step": "lower bound", "states": lo,
                           "seconds": round(time.monotonic() - t, 4)})
        if lo > 1:
            self.say(f"every D needs at least {_plural(lo, 'vertex', 'vertices')} (plan "
                     f"executions no D can merge)")
        self.proven_below = max(self.proven_below, lo)
        return lo

    def explain_bound(self, hi: int) -> list:
        """Keys (i, None) of a set of stipulations whose lower bound alone exceeds ``hi``.

        Shrunk by deletion, each trial a new clique (:meth:`lower_bound`) with
        fewer stipulations: every set kept has no D within ``hi`` vertices,
        though a smaller one may have none either.
        """
        from synth.synthesis.strategy import SafeSubsets, plan_clique
        problem = self.inst.problem
        keep = list(range(len(problem.stipulations)))
        for i in range(len(problem.stipulations)):
            trial = [j for j in keep if j != i]
            oracle = SafeSubsets([problem.stipulations[j] for j in trial], problem.groups)
            if len(plan_clique(self.inst, oracle, plausible=self.plausible,
                               deadline=self.deadline)) > hi:
                keep = trial
        return [(i, None) for i in keep]

    def bounded(self, hi: int, lo: int = 1):
        """n = lo … hi by :func:`~synth.synthesis.search.size_search`: (FOUND, D, n, _) |
        (NONE, None, hi, (enc, search)) | (UNKNOWN, None, n, _)."""
        capacity = min(hi, max(INITIAL_CAPACITY, lo))
        streams: list = []
        if self.inst.perfect and not self.exact:
            # the plan's own streams: whatever D is, the observer sees them, so
            # their exact constraints are needed anyway (perfect observer, CEGAR)
            po, images = self.inst.plan_observer, self.inst.images
            streams += [tuple(images[x] for x in st) for st in po.stream if st]
        slots: dict = {}
        anchors, slack = self.anchors, max(1, ANCHOR_SLACK)
        if anchors is not None:
            capacity = min(hi, len(anchors) + slack)

        def build(capacity: int) -> "CandidateSearch":
            return self.model(capacity, streams, slots, anchors)

        def attempt(search: "CandidateSearch", n: int):
            t = time.monotonic()
            self.label = f"n={n}: is there a D with exactly {_plural(n, 'vertex', 'vertices')}?"
            r, G = search.run(n)
            v, c = search.enc.size
            step = {"step": f"n={n}", "variables": v, "clauses": c,
                    "seconds": round(time.monotonic() - t, 4), "result": r.word,
                    "cuts": len(search.enc.streams),
                    "slots": sum(slots.values()) if self.exact else None}
            self.steps.append(step)
            if r is Outcome.GROW:         # more knowledge slots: rebuild at this capacity
                self.say(f"n={n}: the observer needs more states than the model has slots "
                         f"({sum(slots.values())} now)")
                return r, None
            self.say(f"n={n}: {v} variables, {c} clauses, {r.word} in "
                     f"{time.monotonic() - t:.2f} s" + (" — verified" if r is Outcome.FOUND
                                                         else ""))
            if r is Outcome.NONE:
                self.certificate(search.enc, step)
                self.proven_below = n + 1
            if r is Outcome.FOUND and len(G.vertices) != n:
                raise VerificationError(f"decoded D has {len(G.vertices)} vertices "
                                        f"after trimming, expected {n}")
            return r, G

        def grow(capacity: int) -> int:
            nonlocal slack
            if anchors is not None:
                slack *= 2
                return len(anchors) + slack
            return next_capacity(capacity)

        answer = size_search(lo, hi, capacity, build, attempt, grow, keep=True)
        status = {Outcome.FOUND: Status.FOUND, Outcome.NONE: Status.NONE,
                  Outcome.UNKNOWN: Status.UNKNOWN}[answer.outcome]
        search = answer.model
        return status, answer.found, answer.n, None if search is None else (search.enc, search)

    def model(self, capacity: int, streams: list, slots: dict, anchors=None) -> "CandidateSearch":
        kw = dict(plausible=self.plausible, allow_equal=self.allow_equal, deadline=self.deadline)
        if anchors is not None:
            kw["anchors"] = anchors
        be = self.backend
        if be.can(Capability.SOLVERS):
            kw["solver"] = self.solver_name
            kw["record"] = self.certify or self.dimacs is not None
        if be.can(Capability.SPINE):
            if anchors is None and SPINE:
                kw["spine"] = self.inst.spine
        if self.decoy:
            kw["decoy"] = True
        if self.exact:
            if not slots:
                slots.update({c: 1 for c in range(len(self.inst.stream_classes.states))})
            kw["slots"] = slots
        t = time.monotonic()
        enc = self.cls(self.inst, capacity, **kw)
        self.watch(enc)
        for s in streams:
            enc.add_stream(s)
        for cut in self.hindsight_cuts:
            enc.add_hindsight(*cut)
        v, c = enc.size
        self.steps.append({"step": "build", "capacity": capacity, "variables": v, "clauses": c,
                           "anchors": 0 if anchors is None else len(anchors),
                           "seconds": round(time.monotonic() - t, 4)})
        self.say(f"model of D with at most {_plural(capacity, 'vertex', 'vertices')}: "
                 f"{v} variables, {c} clauses, built in {time.monotonic() - t:.2f} s")
        return CandidateSearch(self, enc, streams, slots)


def next_capacity(capacity: int) -> int:
    """The capacity after ``capacity`` without anchors: doubled up to
    ``DOUBLING_LIMIT``, one more slot beyond it."""
    return 2 * capacity if capacity < DOUBLING_LIMIT else capacity + 1


def _word(r) -> str:
    return {True: "sat", False: "unsat", None: "unknown"}.get(r, str(r))
