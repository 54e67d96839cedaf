"""find_divulged on plans of every shape, against enumeration of every D (MODEL §2, §4).

The random problems of tests/test_synthesis.py take their plan as a sub-graph of W,
so their plans are state-determined, follow W's own structure and have one initial
vertex.  A plan is any p-graph (MODEL §2): here it is drawn on its own (``random_plan``), over W's
events, with one to six vertices, edges to one or two targets per label (so not
state-determined), cycles, and sometimes several initial vertices; it need not
solve the problem.  The oracle is ``brute_force`` of tests/test_synthesis.py:
every D with at most three vertices, each judged by ``verify`` (the §3 algorithms).

- Bounded (``max_states`` 3): every encoding and observer encoding gives the
  enumeration's status and size, and every D found verifies.
- At any size: a D of at most three vertices found by enumeration is the
  answer's size; when there is none, the answer is ``none`` within ``"any"`` or
  a D larger than three vertices, which verifies.
- Stipulations in hindsight (``later``) the same way, with the perfect observer.
- ``find_divulged --decoy`` (MODEL §4.2) against the smallest enumerated D that
  verifies and is a decoy cover.
- ``find_disclosure`` (MODEL §4.4) against enumeration of every policy, for a
  fixed D (the plan, W, the closure) with every engine and cut, and with D found
  (at most two vertices), as tests/test_disclosure.py does for sub-graph plans.

Each test counts the problems whose plan really is general (not state-determined,
cyclic, several initial vertices) and the outcomes, so that none passes vacuously.
"""

from __future__ import annotations

import random
from collections import Counter

import pytest

from synth.bench.generators import random_plan, random_problem
from synth.errors import InputError
from synth.files.io import divulged_from_spec
from synth.inference.observers import check
from synth.inference.verify import verify
from synth.model.formula import parse
from synth.model.ops import is_state_determined
from synth.model.pgraph import PGraph
from synth.model.problem import Problem, Stipulation
from synth.synthesis.baseline import exhaustive_divulged
from synth.synthesis.disclosure import find_disclosure
from synth.synthesis.divulged import find_divulged

from .test_disclosure import FIND_STATES, assert_answer, best_by_enumeration, with_options
from .test_synthesis import MAX_D, brute_force, reproducer

#: (encoding, observer encoding) pairs run on every bounded question
BOUNDED = (("sat", "cegar"), ("sat", "exact"), ("cpsat", "exact"), ("ilp", "cegar"))


def _cyclic(P: PGraph) -> bool:
    succ = {v: {t for (s, t, _l) in _edges(P) if s == v} for v in P.vertices}
    state = {}

    def visit(v) -> bool:
        state[v] = 1
        for t in succ[v]:
            if state.get(t) == 1 or (t not in state and visit(t)):
                return True
        state[v] = 2
        return False
    return any(v not in state and visit(v) for v in P.vertices)


def _edges(P: PGraph):
    return [(v, t, e) for v in P.vertices for e in P.labels_at(v) for t in P.succ(v, e)]


def shapes(P: PGraph) -> set:
    out = set()
    if not is_state_determined(P):
        out.add("not state-determined")
    if _cyclic(P):
        out.add("cyclic")
    if len(P.initial) > 1:
        out.add("several initial")
    return out


def general_problem(seed: int, observer: str, scope: str, *, later: bool = False) -> Problem:
    """The world, disclosure and stipulations of ``random_problem``, a ``random_plan``;
    with ``later``, a stipulation in hindsight first."""
    rng = random.Random(seed)
    base = random_problem(seed, world_vertices=3 + seed % 4,
                          actions=("a", "b", "c")[:1 + seed % 3],
                          observations=("x", "y")[:1 + (seed // 2) % 2], branching=2,
                          observer=observer, scope=scope, stipulations=1 + (seed // 3) % 2,
                          disclosure="merge" if seed % 4 == 3 else "identity")
    problem = base.with_(plan=random_plan(rng, base.world))
    if later:
        ws = sorted(map(str, base.world.vertices))
        k = rng.choice(["", "0, ", "1, ", "2, "])
        text = f"later({k}not only({{{rng.choice(ws)}, {rng.choice(ws)}}}))"
        problem = problem.with_(stipulations=(Stipulation(text, parse(text)),)
                                + base.stipulations[:seed % 2])
    return problem


def _assert_agrees(problem, best, kw, outcomes, *, bounded=BOUNDED) -> None:
    """Every bounded answer and the any-size answer against ``best`` (enumeration)."""
    for (plausible, allow_equal), bf in best.items():
        flags = dict(plausible=plausible, allow_equal=allow_equal)
        for encoding, how in bounded:
            r = find_divulged(problem, max_states=MAX_D, encoding=encoding,
                              observer_encoding=how, explain=False, **flags)
            got = (r.status, r.states if r.status == "found" else None)
            assert got == (("found", bf) if bf is not None else ("none", None)), \
                reproducer(problem, **kw, **flags, encoding=encoding, how=how, brute_force=bf)
            if r.status == "found":
                assert verify(problem, r.divulged, **flags).ok, reproducer(problem, **kw, **flags)
        r = find_divulged(problem, explain=False, **flags)
        if bf is not None:
            assert (r.status, r.states) == ("found", bf), \
                reproducer(problem, **kw, **flags, brute_force=bf, got=[r.status, r.states])
        elif r.status == "found":
            assert r.states > MAX_D, reproducer(problem, **kw, **flags)
        else:
            assert (r.status, r.within) == ("none", "any"), \
                reproducer(problem, **kw, **flags, got=[r.status, r.within])
        if r.status == "found":
            assert r.optimal and verify(problem, r.divulged, **flags).ok, \
                reproducer(problem, **kw, **flags)
        outcomes["found" if bf is not None else "none"] += 1


@pytest.mark.parametrize("scope", ("divulged", "executed"))
@pytest.mark.parametrize("observer", ("perfect", "world", "filter"))
def test_general_plans_agree_with_enumeration(observer, scope):
    outcomes, seen = Counter(), Counter()
    for seed in range(40):
        problem = general_problem(seed, observer, scope)
        best = brute_force(problem)
        if best is None:
            continue
        seen.update(shapes(problem.plan) | {"exercised"})
        _assert_agrees(problem, best, dict(seed=seed, observer=observer, scope=scope),
                       outcomes, bounded=BOUNDED if seed % 2 == 0 else BOUNDED[:1])
    assert seen["exercised"] >= 30, seen
    assert min(seen[s] for s in ("not state-determined", "cyclic", "several initial")) >= 3, seen
    assert outcomes["found"] >= 10 and outcomes["none"] >= 10, outcomes


@pytest.mark.parametrize("scope", ("divulged", "executed"))
def test_general_plans_in_hindsight_agree_with_enumeration(scope):
    outcomes, seen = Counter(), Counter()
    for seed in range(40):
        problem = general_problem(seed, "perfect", scope, later=True)
        best = brute_force(problem)
        if best is None:
            continue
        seen.update(shapes(problem.plan) | {"exercised"})
        _assert_agrees(problem, best, dict(seed=seed, scope=scope, later=True), outcomes,
                       bounded=(("sat", "cegar"), ("cpsat", "cegar")))
    assert seen["exercised"] >= 30, seen
    assert min(seen[s] for s in ("not state-determined", "cyclic", "several initial")) >= 3, seen
    assert outcomes["found"] >= 10 and outcomes["none"] >= 10, outcomes


@pytest.mark.parametrize("observer", ("perfect", "world", "filter"))
def test_general_plans_best_disclosure_agrees_with_enumeration(observer):
    seen, outcomes = Counter(), Counter()
    for seed in range(24):
        problem = with_options(general_problem(seed, observer, ("divulged", "executed")[seed % 2]),
                               seed, events=3)
        seen.update(shapes(problem.plan))
        for spec in ("plan", "world", "closure"):
            try:
                D = divulged_from_spec(problem, [spec])
            except InputError:
                continue                     # an empty closure
            best = best_by_enumeration(problem, lambda p: check(p, D, witnesses=False).ok)
            outcomes["found" if best is not None else "none"] += 1
            for engine, cuts in (("maxsat", "monotone"), ("cpsat", "monotone"),
                                 ("maxsat", "kernel"), ("cpsat", "assignment")):
                assert_answer(problem, D, find_disclosure(problem, divulged=D, engine=engine,
                                                          cuts=cuts), best)
        if observer != "filter" and seed % 2 == 0:
            best = best_by_enumeration(problem, lambda p: exhaustive_divulged(
                p, max_states=FIND_STATES).status == "found")
            r = find_disclosure(problem, divulged="find", max_states=FIND_STATES)
            if best is None:
                assert r.status == "none", reproducer(problem, seed=seed)
            else:
                assert (r.status, r.weight, r.optimal, r.verified) == ("found", best, True, True), \
                    reproducer(problem, seed=seed, best=best)
                assert find_disclosure(problem, divulged="find", max_states=FIND_STATES,
                                       engine="cpsat").weight == best
    assert min(seen[s] for s in ("not state-determined", "cyclic", "several initial")) >= 2, seen
    assert outcomes["found"] >= 10 and outcomes["none"] >= 3, outcomes


@pytest.mark.parametrize("observer", ("perfect", "world"))
def test_general_plans_decoy_cover_agrees_with_enumeration(observer):
    """find-divulged --decoy (MODEL §4.2): the smallest D that passes ``verify`` and is a
    decoy cover (``is_decoy``), against every D with at most three vertices."""
    from synth.inference.decoy import is_decoy

    from .test_synthesis import _as_pgraph, _trimmed, all_small_d
    outcomes, seen = Counter(), Counter()
    for seed in range(30):
        problem = general_problem(seed, observer, ("divulged", "executed")[seed % 2])
        raw = all_small_d(problem)
        if raw is None:
            continue
        seen.update(shapes(problem.plan))
        W = problem.world
        sizes = {len(D.vertices) for D in {_as_pgraph(*_trimmed(W, t, d)) for t, d in raw}
                 if verify(problem, D).ok and is_decoy(W, D, problem.goal)}
        for encoding in ("sat", "cpsat"):
            r = find_divulged(problem, decoy=True, max_states=MAX_D, encoding=encoding,
                              explain=False)
            if sizes:
                assert (r.status, r.states) == ("found", min(sizes)), \
                    reproducer(problem, seed=seed, encoding=encoding, sizes=sorted(sizes))
                assert is_decoy(W, r.divulged, problem.goal) and verify(problem, r.divulged).ok
            else:
                assert r.status == "none", reproducer(problem, seed=seed, encoding=encoding)
            outcomes["found" if sizes else "none"] += 1
    assert min(seen[s] for s in ("not state-determined", "cyclic", "several initial")) >= 2, seen
    assert outcomes["found"] >= 10 and outcomes["none"] >= 10, outcomes
