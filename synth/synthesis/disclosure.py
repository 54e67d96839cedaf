"""``find_disclosure``: the heaviest disclosure policy that keeps the stipulations (MODEL §4.4).

The problem's ``disclosure_options`` give each listed event the labels it
may be disclosed as, with weights; the other events keep ``disclosure``.
Find h (one option per listed event) of the largest total weight such that
the stipulations hold for a given D (``plan``, ``closure``, ``world``, a
file or a p-graph), or, with ``divulged="find"``, such that some D exists
(then the smallest D for that h, as :func:`find_divulged` finds it).

The search is a lazy-constraint loop (``encodings/disclosure.md``): an
optimiser (:mod:`synth.encodings.policy`: RC2 or CP-SAT) proposes the
heaviest h obeying the cuts so far; :func:`synth.inference.observers.check`
(or :func:`find_divulged`) tries it; a failing h yields sound cuts (they
never remove a policy that passes) and the loop goes on.  The first h that
passes is therefore optimal; a time limit leaves the weight of the last
relaxed optimum as the upper bound.

With ``find`` the cuts rest on :func:`find_divulged`'s ``none``, which is
proven for D of at most N vertices (``max_states``; with ``later(...)``
stipulations that are not convex possibly its own bound) or at any size.  Every cut below is
argued for one D at a time (a D that fails under h fails under every h'
the cut removes), so a ``none`` within N removes only policies with no D of
at most N vertices: the answer is optimal among the policies for which such
a D exists, N being the smallest bound met (``within``).

The cuts, for a failing h and the set R of *relevant* events (those whose
images can reach the observer, see :func:`relevant_events`):

- ``assignment``: some relevant listed event takes another label (sound
  for every observer: the check reads h only on R);
- ``kernel``: some pair of relevant events is merged by one of h, h' and
  split by the other (perfect and ``world`` observers: they depend on h
  only through which events it merges);
- ``finer`` / ``coarser`` (perfect observer): a violated stipulation that
  is *increasing* (true on E ⇒ true on every superset) stays violated under
  every refinement of h on R, when scope is ``divulged``; a *decreasing* one
  under every coarsening (any scope).  The cut then only asks h' not to be
  a refinement (some pair h splits is merged) or not a coarsening (some
  pair h merges is split);
- for a given D, local versions of these two, read off the violating
  stream (:func:`_local_finer_cut`, :func:`_witness_cut`): only the pairs
  that the executions behind it meet.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Callable, Mapping, Sequence

from synth.deadline import Deadline
from synth.status import Status
from synth.encodings.policy import Proposal, Space, Term, optimiser
from synth.synthesis.monotone import polarity
from synth.synthesis.options import CUTS, ENGINES, MODEL_ENGINE, DisclosureOptions, options_from
from synth.errors import InputError, Timeout, VerificationError
from synth.model.formula import Formula, Later
from synth.model.observer import FilterObserver, WorldObserver
from synth.model.pgraph import PGraph
from synth.model.problem import DIVULGED, Problem
from synth.text import plural

__all__ = ["DisclosureResult", "find_disclosure", "polarity", "relevant_events", "policy_map",
           "CUTS", "ENGINES"]



_EMPTY: Mapping = MappingProxyType({})


@dataclass(frozen=True)
class DisclosureResult:
    """The answer of :func:`find_disclosure` (MODEL §4.4, §6).

    ``status``: ``found`` (``disclosure`` is the chosen h as the problem file
    writes it, of total ``weight``; ``optimal``: no policy among the options
    is heavier), ``none`` (proven: no policy works) or ``unknown`` (time
    limit; ``bound`` is an upper bound on the best weight).  ``divulged`` is
    D: the given one, or the one found with ``divulged="find"`` (``states``
    vertices, ``states_optimal`` when minimal; only this D is in the JSON).  ``rounds`` counts the
    policies tried, ``cuts`` the cuts added.  ``within`` (``find`` only, for ``found`` and
    ``none``): the bound on D's size that ``optimal`` and ``none`` are proven for, or
    ``"any"``; with a bound N, ``optimal`` means no heavier policy has a D with at most N
    vertices, and ``none`` that no policy has one.
    """

    status: Status
    disclosure: Mapping[str, str] | None
    weight: int | None
    optimal: bool
    bound: int | None
    divulged: PGraph | None
    mode: str
    engine: str
    seconds: float
    verified: bool
    rounds: int = 0
    cuts: int = 0
    states: int | None = None
    states_optimal: bool | None = None
    choice: Mapping[str, str] = field(default_factory=lambda: _EMPTY)
    message: str = ""
    certified: bool | None = None
    certificate: Mapping | None = None
    within: int | str | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "status", Status(self.status))

    def to_json(self) -> dict:
        from synth.model.json_form import pgraph_to_json
        return {
            "status": self.status,
            "disclosure": None if self.disclosure is None else dict(self.disclosure),
            "weight": self.weight,
            "optimal": self.optimal,
            "bound": self.bound,
            "within": self.within,
            "divulged": (pgraph_to_json(self.divulged)
                         if self.mode == "find" and self.divulged is not None else None),
            "mode": self.mode,
            "states": self.states,
            "states_optimal": self.states_optimal,
            "engine": self.engine,
            "seconds": round(self.seconds, 4),
            "verified": self.verified,
            "rounds": self.rounds,
            "cuts": self.cuts,
            "message": self.message,
            "certified": self.certified,
            "certificate": None if self.certificate is None else dict(self.certificate),
        }


def relevant_events(problem: Problem, divulged: PGraph | None) -> frozenset[str]:
    """The events whose images the check can read (a superset is always safe).

    For a fixed D: the events on the reachable part of W ⊗ D, with those of
    W (``world`` observer) and of W ⊗ P (scope ``executed``).  With D to be
    found (``divulged`` None): the events of W's reachable part.
    """
    from synth.model.ops import product, trim
    W = problem.world
    if divulged is None:
        return trim(W).events
    out = set(product(W, divulged).events)
    if isinstance(problem.observer, WorldObserver):
        out |= trim(W).events
    if problem.scope != DIVULGED and problem.plan is not None:
        out |= product(W, problem.plan).events
    return frozenset(out)


def policy_map(problem: Problem, choice: Mapping[str, str]) -> dict[str, str]:
    """The whole h as the problem file writes it: ``disclosure`` with the listed events
    replaced by ``choice`` (an event disclosed as itself is left out)."""
    h = {e: x for e, x in problem.disclosure.items() if e not in choice}
    h.update({e: x for e, x in choice.items() if x != e})
    return dict(sorted(h.items()))


def _images(problem: Problem, choice: Mapping[str, str], events) -> dict[str, str]:
    return {e: choice.get(e, problem.h(e)) for e in events}


def _pair_terms(space: Space, problem: Problem, pairs, merged: bool) -> set[Term]:
    """Terms "h' merges e, f" (``merged`` False) or "h' splits e, f" (``merged`` True) for
    ``pairs``; a pair of unlisted events never changes, so it gives no term."""
    listed = set(space.events)
    terms: set[Term] = set()
    for e, f in pairs:
        if e in listed and f in listed:
            if set(space.labels(e)) & set(space.labels(f)):
                terms.add(Term("same", *sorted((e, f)), positive=not merged))
            continue
        if e not in listed and f not in listed:
            continue
        free, fixed = (e, f) if e in listed else (f, e)
        image = problem.h(fixed)
        if image in space.labels(free):
            terms.add(Term("pick", free, image, positive=not merged))
    return terms


def _pairs(events, h: Mapping[str, str], merged: bool):
    """The pairs of ``events`` that h merges (``merged``) or splits."""
    ordered = sorted(events)
    return [(e, f) for i, e in enumerate(ordered) for f in ordered[i + 1:]
            if (h[e] == h[f]) == merged]


def _sorted(terms) -> tuple[Term, ...]:
    return tuple(sorted(terms, key=lambda t: (t.kind, t.a, t.b, t.positive)))


def _cut(kind: str, space: Space, problem: Problem, events, choice) -> tuple[Term, ...]:
    """The cut of strength ``kind`` for the failing ``choice`` (a sorted disjunction)."""
    h = _images(problem, choice, events)
    if kind == "assignment":
        terms = {Term("pick", e, choice[e], positive=False) for e in space.events if e in events}
    elif kind == "finer":           # h' is not a refinement of h: it merges a pair h splits
        terms = _pair_terms(space, problem, _pairs(events, h, False), merged=False)
    elif kind == "coarser":         # h' is not a coarsening of h: it splits a pair h merges
        terms = _pair_terms(space, problem, _pairs(events, h, True), merged=True)
    else:                           # kernel: h' differs from h in which pairs it merges
        terms = (_pair_terms(space, problem, _pairs(events, h, False), merged=False)
                 | _pair_terms(space, problem, _pairs(events, h, True), merged=True))
    return _sorted(terms)


def _kinds(problem: Problem, formulas: Sequence[Formula], cuts: str) -> tuple[str, ...]:
    """The cut kinds sound when every one of ``formulas`` is the cause of failure."""
    if cuts == "assignment" or isinstance(problem.observer, FilterObserver):
        return ("assignment",)
    if cuts == "kernel" or not problem.observer.perfect:
        return ("kernel",)
    inc = all(polarity(f)[0] for f in formulas) and problem.scope == DIVULGED
    dec = all(polarity(f)[1] for f in formulas)
    kinds = (("finer",) if inc else ()) + (("coarser",) if dec else ())
    return kinds or ("kernel",)


def _witness(problem: Problem, D: PGraph, stream: tuple, at: int, world) -> tuple:
    """An execution of L(W) ∩ L(D) with disclosed stream ``stream`` whose prefix of length
    ``at`` reaches ``world`` (any world when None); () if there is none."""
    W = problem.world
    inv: dict = {}
    for e in sorted(W.events | D.events):
        inv.setdefault(problem.h(e), []).append(e)
    layer = {(w, d): None for w in W.initial for d in D.initial}
    for i in range(len(stream) + 1):
        if i == at and world is not None:
            layer = {k: v for k, v in layer.items() if k[0] == world}
        if i == len(stream):
            break
        nxt: dict = {}
        for (w, d), back in layer.items():
            for e in inv.get(stream[i], ()):
                for w2 in W.succ(w, e):
                    for d2 in D.succ(d, e):
                        nxt.setdefault((w2, d2), (back, e))
        layer = nxt
    if not layer:
        return ()
    back, word = min(layer.values(), key=str), []
    while back is not None:
        back, e = back
        word.append(e)
    return tuple(reversed(word))


def _witness_cut(candidate: Problem, space: Space, D: PGraph, violation) -> tuple[Term, ...]:
    """The cut of a violated *decreasing* stipulation φ at stream u (u·v for ``later``).

    Take a subset F of the estimate on which φ still fails, one execution behind the
    stream for each w ∈ F (its prefix of length |u| reaching w) and, for scope
    ``executed``, one of P.  Every h' that merges the events these executions take at
    each position gives them one stream, whose estimate (hindsight estimate) contains F,
    checked under the scope: φ fails.  Cut: h' splits one of these pairs.
    """
    from synth.model.formula import predicate
    formula = violation.stipulation.formula
    holds = predicate(formula.arg if isinstance(formula, Later) else formula, candidate.groups)
    F = sorted(violation.estimate, key=str)
    for w in list(F):
        rest = [v for v in F if v != w]
        if rest and not holds(frozenset(rest)):
            F = rest
    stream = violation.stream
    at = len(stream if violation.earlier_stream is None else violation.earlier_stream)
    runs = [_witness(candidate, D, stream, at, w) for w in F]
    if candidate.scope != DIVULGED:
        runs.append(_witness(candidate, candidate.plan, stream, len(stream), None))
    pairs = {(e, f) for i in range(len(stream)) for e in {r[i] for r in runs}
             for f in {r[i] for r in runs} if e < f}
    return _sorted(_pair_terms(space, candidate, sorted(pairs), merged=True))


def _find_cuts(problem: Problem, space: Space, events, choice,
               cuts: str) -> list[tuple[Term, ...]]:
    """The cuts for a ``choice`` under which no D exists: each D violates *some*
    stipulation, so the kinds sound for all of them at once; without stipulations,
    the empty cut (what rules D out does not depend on h)."""
    formulas = [stip.formula for stip in problem.stipulations]
    if not formulas:
        return [()]
    return [_cut(kind, space, problem, events, choice) for kind in _kinds(problem, formulas, cuts)]


def _local_finer_cut(candidate: Problem, space: Space, D: PGraph,
                     violation) -> tuple[Term, ...]:
    """The cut of a violated *increasing* stipulation φ at stream u (u·v for ``later``),
    scope ``divulged``.

    Take one execution s behind the stream and the observer's pair sets T_0, T_1, ...
    along it.  An h' that merges no s_i with an event f enabled at T_i that h tells
    apart from s_i gives every execution x with h'(x) = h'(s) the h-stream of s (by
    induction on i), so its estimate (hindsight estimate) is within the violating one:
    φ fails on it.  Cut: h' merges one of these pairs.
    """
    W, stream = candidate.world, violation.stream
    s = _witness(candidate, D, stream, len(stream), None)
    inv: dict = {}
    for e in sorted(W.events | D.events):
        inv.setdefault(candidate.h(e), []).append(e)
    T = {(w, d) for w in W.initial for d in D.initial}
    pairs = set()
    for i, x in enumerate(stream):
        enabled = {e for w, d in T for e in W.out(w) if D.succ(d, e)}
        pairs |= {(s[i], f) for f in enabled if candidate.h(f) != x}
        T = {(w2, d2) for w, d in T for e in inv.get(x, ()) for w2 in W.succ(w, e)
             for d2 in D.succ(d, e)}
    return _sorted(_pair_terms(space, candidate, sorted(pairs), merged=False))


def _check_cuts(problem: Problem, candidate: Problem, space: Space, events, choice,
                violations, D: PGraph, cuts: str) -> list[tuple[Term, ...]]:
    """The cuts for a ``choice`` whose check on the given D found ``violations``: per
    violated stipulation, the cuts of :func:`_kinds`, with the witness cuts in place of
    ``coarser`` and ``finer`` (each implies the cut it replaces)."""
    first = {}
    for v in violations:
        first.setdefault(v.stipulation.text, v)
    out = []
    for v in first.values():
        for kind in _kinds(problem, [v.stipulation.formula], cuts):
            if kind == "coarser":
                out.append(_witness_cut(candidate, space, D, v))
            elif kind == "finer":
                out.append(_local_finer_cut(candidate, space, D, v))
            else:
                out.append(_cut(kind, space, problem, events, choice))
    return out


def find_disclosure(problem: Problem, *, divulged: "PGraph | str | Sequence[str]" = "plan",
                    engine: str = "maxsat", cuts: str = "monotone",
                    timeout: float | None = None, max_states: int | None = None,
                    plausible: bool = False, allow_equal: bool = False,
                    certify: bool = False,
                    progress: Callable[[str], None] | None = None,
                    options: DisclosureOptions | None = None) -> DisclosureResult:
    """Choose the heaviest disclosure policy among ``problem.disclosure_options`` (MODEL §4.4).

    Parameters
    ----------
    problem : Problem
        Must list ``disclosure_options``.
    divulged : PGraph, str or sequence of str
        D: a p-graph, ``plan``, ``closure``, ``world`` (or several of these
        names: their union, as ``check --divulged``), or ``find``: D is
        found with h (the best h for which a D exists, then the smallest D
        for it).  A p-graph file is read first, by
        :func:`synth.files.io.divulged_from_spec`.
    engine : {"maxsat", "cpsat", "cpsat-model"}
        The optimiser proposing policies (:mod:`synth.encodings.policy`), or
        ``cpsat-model``: no cut loop, one CP-SAT model of the perfect observer
        under a symbolic h (:func:`_find_by_model`; a given D only).
    cuts : {"monotone", "kernel", "assignment"}
        The strongest cut kind allowed (module docstring); all are sound.
        Not used by ``cpsat-model``.
    timeout : float, optional
        Seconds; past it the answer is ``unknown`` with ``bound``.
    max_states, plausible, allow_equal
        With ``find``: passed to :func:`find_divulged` (``max_states`` bounds
        D, and then ``none`` and ``optimal`` hold within that bound).  With a
        ``later(...)`` stipulation that is not convex (``encodings/knowledge.md``,
        theorem H) and no ``max_states``, a ``none`` of :func:`find_divulged` may
        be bounded by its
        :data:`~synth.synthesis.divulged.DEFAULT_HINDSIGHT_STATES`; the
        answer's ``within`` is the smallest bound of the ``none`` answers its
        cuts rest on (``"any"`` when all were at any size).
    certify : bool
        ``maxsat`` with a given D only: the optimiser's last claim (no policy
        obeying the cuts is heavier than the answer; for ``none``: no policy
        obeys them) is refuted again as a CNF with a cardinality constraint by a
        proof-logging solver, and the DRAT proof checked
        (:mod:`synth.encodings.certify`).  The cuts themselves rest on ``check``.
    progress : callable, optional
        Called with one line of text per policy tried.
    options : DisclosureOptions, optional
        All of the above as one checked value (:mod:`synth.synthesis.options`);
        then give no other keyword.

    Returns
    -------
    DisclosureResult
        A ``found`` h has been checked with :func:`synth.inference.observers.check`
        on D under h (and, with ``find``, D verified by :func:`find_divulged`).

    Raises
    ------
    InputError
        For a problem without ``disclosure_options``, an unknown engine or
        cut kind, or a bad ``divulged``.
    VerificationError
        If D found for the best h fails the check under h (a bug).

    Examples
    --------
    >>> from synth.model.pgraph import PGraph
    >>> from synth.model.formula import parse
    >>> from synth.model.problem import Stipulation
    >>> W = PGraph.build({"s": "act", "a": "obs", "b": "obs", "t": "act"}, ["s"],
    ...                  [("s", "a", "left"), ("s", "b", "right"), ("a", "t", "ok"),
    ...                   ("b", "t", "ok")])
    >>> p = Problem(W, frozenset({"t"}), W, stipulations=(
    ...     Stipulation("not only(a)", parse("not only(a)")),),
    ...     disclosure_options={"left": (("left", 1), ("move", 0)),
    ...                         "right": (("right", 1), ("move", 0))})
    >>> r = find_disclosure(p, divulged="world")
    >>> r.status, r.disclosure, r.weight, r.optimal
    ('found', {'left': 'move', 'right': 'move'}, 0, True)
    """
    start = time.monotonic()
    if not problem.disclosure_options:
        raise InputError("the problem lists no disclosure_options, and find-disclosure needs "
                         "them (event → labels it may be disclosed as)", file=problem.source,
                         key="disclosure_options")
    o = options_from(DisclosureOptions, options, dict(
        divulged=divulged, engine=engine, cuts=cuts, timeout=timeout, max_states=max_states,
        plausible=plausible, allow_equal=allow_equal, certify=certify, progress=progress))
    deadline = Deadline(None if o.timeout is None else start + o.timeout)
    if o.engine == MODEL_ENGINE:
        _model_applies(problem, o.divulged)
    say = o.progress or (lambda _message: None)
    space = Space.of(problem.disclosure_options)
    D = _given_divulged(problem, o.divulged)
    if o.engine == MODEL_ENGINE:
        return _find_by_model(problem, D, space, start, deadline, say)
    loop = _CutLoop(problem, o, D, space, start, say)
    try:
        return loop.run(deadline)
    except Timeout as late:
        return loop.answer(Status.UNKNOWN, message=str(late))
    finally:
        loop.opt.close()


def _given_divulged(problem: Problem, divulged) -> PGraph | None:
    """The D of ``divulged``: None for ``"find"``, a p-graph as it is, names resolved
    (``plan``, ``closure``, ``world``, their union)."""
    if divulged == "find":
        return None
    if isinstance(divulged, PGraph):
        return divulged
    from synth.model.closure import named_divulged
    return named_divulged(problem, [divulged] if isinstance(divulged, str) else list(divulged))


class _CutLoop:
    """The lazy-cut loop of :func:`find_disclosure` (``encodings/disclosure.md``): the
    optimiser proposes the heaviest h obeying the cuts, the check (or, with ``find``,
    :func:`find_divulged`) tries it, a failing h adds its cuts.  ``within`` (``find``):
    the D size the cuts so far are proven for."""

    def __init__(self, problem: Problem, o: DisclosureOptions, D, space: Space,
                 start: float, say):
        self.problem, self.o, self.D, self.space, self.start, self.say = \
            problem, o, D, space, start, say
        self.find = o.divulged == "find"
        self.events = relevant_events(problem, D)
        self.opt = optimiser(o.engine, space)
        self.rounds = self.ncuts = 0
        self.bound = self.bound_said = space.best_weight
        self.within: int | str = "any"

    def answer(self, status, **kw) -> DisclosureResult:
        return DisclosureResult(status=status, mode="find" if self.find else "given",
                                engine=self.o.engine, seconds=time.monotonic() - self.start,
                                rounds=self.rounds, cuts=self.ncuts,
                                **{"disclosure": None, "weight": None, "optimal": False,
                                   "bound": self.bound, "divulged": self.D, "verified": False,
                                   "certified": False if self.o.certify else None, **kw})

    def run(self, deadline: Deadline) -> DisclosureResult:
        problem, o = self.problem, self.o
        while True:
            if deadline.expired():
                return self.answer(Status.UNKNOWN, message="time limit reached")
            proposal: Proposal = self.opt.best(deadline)
            if proposal.status == Status.NONE:
                bounded = self.find and self.within != "any"
                return self.answer(Status.NONE, optimal=True, bound=None,
                                   within=self.within if self.find else None,
                                   message="no policy among the options keeps the stipulations"
                                   + (f" with a D of at most {plural(self.within, 'vertex')}"
                                      if bounded else ""),
                                   **_certificate(o.certify, self.opt, -1))
            if proposal.status == Status.UNKNOWN:
                self.bound = min(self.bound, proposal.bound)
                return self.answer(Status.UNKNOWN, message="time limit reached")
            self.bound = min(self.bound, proposal.weight)
            choice = dict(proposal.choice)
            candidate = problem.with_(disclosure=MappingProxyType(policy_map(problem, choice)))
            if self.rounds == 0 or proposal.weight < self.bound_said:
                self.say(f"trying policies of weight {proposal.weight}")
                self.bound_said = proposal.weight
            self.rounds += 1
            tried = self.try_policy(candidate, choice, proposal.weight, deadline)
            if isinstance(tried, DisclosureResult):
                return tried
            for cut in tried:
                self.opt.add_cut(cut)
                self.ncuts += 1

    def try_policy(self, candidate: Problem, choice, weight: int, deadline):
        """The answer if the policy of ``candidate`` passes (or the search for its D gives
        none), else the cuts it yields."""
        o = self.o
        if not self.find:
            from synth.inference.observers import check
            result = check(candidate, self.D, witnesses=False)
            if result.ok:
                return self.answer(Status.FOUND, disclosure=policy_map(self.problem, choice),
                                   weight=weight, optimal=True, verified=True,
                                   choice=MappingProxyType(choice),
                                   **_certificate(o.certify, self.opt, weight))
            return _check_cuts(self.problem, candidate, self.space, self.events, choice,
                               result.violations, self.D, o.cuts)
        verdict = _try_find(candidate, deadline, o.max_states, o.plausible, o.allow_equal)
        if verdict.status == Status.UNKNOWN:
            return self.answer(Status.UNKNOWN, divulged=None, message=verdict.message or
                               "the search for D under a proposed policy gave no answer")
        if verdict.status == Status.FOUND:
            return _accept(self.answer, candidate, choice, weight, verdict, self.within)
        if verdict.within is None:
            return self.answer(Status.UNKNOWN, divulged=None, message="find-divulged's 'none' "
                               "under a proposed policy states no bound")
        self.within = _tighter(self.within, verdict.within)
        return _find_cuts(self.problem, self.space, self.events, choice, o.cuts)


def _certificate(certify: bool, opt, weight: int) -> dict:
    """``certified``/``certificate`` of an answer: no policy obeying the cuts weighs more
    than ``weight`` (−1: none obeys them), by a checked DRAT proof."""
    if not certify:
        return {}
    from synth.encodings.certify import certify_unsat
    cert = certify_unsat(opt.heavier_cnf(weight))
    return {"certified": True, "certificate": MappingProxyType(cert.to_json())}


def _try_find(candidate: Problem, deadline, max_states, plausible, allow_equal):
    from synth.synthesis.divulged import find_divulged
    left = deadline.remaining()
    left = None if left is None else max(left, 0.001)
    return find_divulged(candidate, max_states=max_states, timeout=left, plausible=plausible,
                         allow_equal=allow_equal, explain=False)


def _tighter(a: int | str, b: int | str) -> int | str:
    """The smaller of two D-size bounds ("any" is none)."""
    if a == "any":
        return b
    return a if b == "any" else min(a, b)


def _accept(answer, candidate: Problem, choice, weight: int, verdict,
            within: int | str) -> DisclosureResult:
    """``found`` for the policy of ``candidate``; every heavier one was cut on a
    find-divulged ``none`` proven for D of at most ``within`` vertices."""
    from synth.inference.observers import check
    D = verdict.divulged
    if not check(candidate, D, witnesses=False).ok:
        raise VerificationError("find-disclosure: the D found for the best policy fails the "
                                "check under that policy")
    message = "" if within == "any" else (
        f"optimal among the policies for which a D with at most "
        f"{plural(within, 'vertex')} exists")
    return answer(Status.FOUND, disclosure=dict(candidate.disclosure), weight=weight, optimal=True,
                  verified=True, divulged=D, states=verdict.states,
                  states_optimal=verdict.optimal, choice=MappingProxyType(choice),
                  within=within, message=message)


def _model_applies(problem: Problem, divulged) -> None:
    """Refuse what ``cpsat-model`` does not model: D found, other observers."""
    if divulged == "find":
        raise InputError(f"the {MODEL_ENGINE} engine needs a given D (plan, closure, world or "
                         "a file); use maxsat or cpsat with --divulged find", key="--engine",
                         value=MODEL_ENGINE)
    if not problem.observer.perfect:
        name = problem.observer.name
        raise InputError(f"the {MODEL_ENGINE} engine models the perfect observer only; use "
                         "maxsat or cpsat", key="observer", value=name)


def _find_by_model(problem: Problem, D: PGraph, space: Space, start: float, deadline,
                   say) -> DisclosureResult:
    """``cpsat-model``: the exact and the relaxed :class:`PolicyModel` with K = 1, 2, ...
    slots (``encodings/disclosure.md``, "An exact model under a symbolic h").

    Each relaxed optimum is an upper bound on the best weight; each policy of a solution
    that ``check`` passes (every exact one must) is a lower bound.  Each model asks for
    more than the heaviest verified policy so far, so an infeasible relaxation proves that
    policy optimal (``none`` when there is none yet).  A failing relaxed policy has more
    than K observer states: K grows to their number, at least by one, at most to 2K.  The
    bounds meet at the latest when K reaches the number of observer states of the relaxed
    optimum's policy; K never passes 2^|G|, which bounds that number.

    The models state ``later(k, φ)`` (MODEL §3.1) as φ (:func:`present_tense`, a
    relaxation).  A policy that passes φ but fails in hindsight is excluded from every
    later model by a no-good, and the relaxation is solved again with the same K.  Only
    failing policies are excluded, so each relaxed optimum still bounds the best weight;
    each round answers, grows K or excludes one of the finitely many policies.
    """
    from synth.encodings.instance import Clock
    from synth.encodings.policy_model import PolicyModel, knowledge_graph
    from synth.inference.hindsight import present_tense
    from synth.inference.observers import check

    graph = knowledge_graph(problem, D)
    flat = present_tense(problem)               # the problem the models state
    cap = 2 ** len(graph.states)
    best = None                                 # (weight, choice) of a verified policy
    bound, K, rounds, grow = space.best_weight, 1, 0, 2
    excluded: list = []                         # policies that fail only in hindsight

    def verdict(choice, of=problem):
        candidate = of.with_(disclosure=MappingProxyType(policy_map(of, choice)))
        return check(candidate, D, witnesses=False)

    def answer(status, message, **kw) -> DisclosureResult:
        found = {} if best is None else {
            "disclosure": policy_map(problem, best[1]), "weight": best[0], "verified": True,
            "choice": MappingProxyType(best[1])}
        return DisclosureResult(**{"status": status, "mode": "given", "engine": MODEL_ENGINE,
                                   "seconds": time.monotonic() - start, "rounds": rounds,
                                   "disclosure": None, "weight": None, "optimal": False,
                                   "bound": bound, "divulged": D, "verified": False,
                                   "message": message, **found, **kw})

    def judge(choice, relaxed) -> str:
        """``pass``; ``hindsight`` (it passes φ, fails only in hindsight); or ``wider``
        (it fails the models' own stipulations: more than K observer states)."""
        nonlocal grow
        checked = verdict(choice)
        if checked.ok:
            return "pass"
        if flat is not problem:
            checked = verdict(choice, flat)
            if checked.ok:
                excluded.append(dict(choice))
                return "hindsight"
        if not relaxed:
            raise VerificationError(f"find-disclosure: the {MODEL_ENGINE} policy fails the "
                                    "check")
        grow = len(checked.observer_states)
        return "wider"

    clock = Clock(deadline, "model building")
    try:
        while True:
            for relaxed in (True, False):
                say(f"{'relaxed' if relaxed else 'exact'} model, {K} knowledge slots "
                    f"(weight {'?' if best is None else best[0]} .. {bound})")
                above = None if best is None else best[0]
                solved = PolicyModel(flat, graph, space, K, relaxed, clock, above,
                                     tuple(excluded)).solve(deadline)
                rounds += 1
                if solved.status == "infeasible" and relaxed:
                    if best is None:
                        return answer(Status.NONE, "no policy among the options keeps the "
                                      "stipulations", optimal=True, bound=None)
                    bound = best[0]
                    return answer(Status.FOUND, f"proven with {K} knowledge slots", optimal=True)
                if relaxed and solved.bound is not None:
                    bound = min(bound, solved.bound)
                verdict_of = None if solved.choice is None else judge(solved.choice, relaxed)
                if verdict_of == "pass" and (best is None or solved.weight > best[0]):
                    best = (solved.weight, dict(solved.choice))
                if best is not None and best[0] >= bound:
                    return answer(Status.FOUND, f"proven with {K} knowledge slots", optimal=True)
                if solved.status in ("unknown", "feasible"):
                    return answer(Status.UNKNOWN, "time limit reached")
                if relaxed and verdict_of == "hindsight":
                    break                       # solve the relaxation again, without it
            else:
                if K >= cap:                    # pragma: no cover - the bounds met before
                    raise VerificationError(f"find-disclosure: {MODEL_ENGINE} bounds apart "
                                            "at 2^|G| slots")
                K = min(max(grow, K + 1), 2 * K, cap)
    except Timeout as late:
        return answer(Status.UNKNOWN, str(late))
