"""The pair game in hindsight (``later``; pair-game.md, theorem PH) against enumeration.

The oracle enumerates every typed, state-determined P and D with at most three
vertices over W's events (as ``test_pair_game``) and judges each pair by
``verify_pair`` and ``hindsight_violations`` (no code in common with the game or
its memory).  Theorem PH says the game with the observer's delayed knowledge
wins iff a pair of any size exists when every conjunct of every ``later``
formula is convex, and is a relaxation otherwise, so on every problem:

- a pair the oracle finds means the game answers ``found``;
- a game ``none`` means the oracle finds nothing (convex or not);
- the game's pair passes in hindsight too when the game is exact.

The problems that bite are those where the present-tense game's pair fails in
hindsight (:func:`active`): there the memory must steer the game to another
pair, or refute.  ``later`` formulas are those of ``test_hindsight_synthesis``
(increasing, decreasing, convex, and neither).
"""

from __future__ import annotations

import json
import random
from collections import Counter
from functools import lru_cache

import pytest
from typer.testing import CliRunner

from synth.bench.generators import random_problem
from synth.cli import app
from synth.deadline import NO_DEADLINE
from synth.errors import VerificationError
from synth.files.io import problem_to_json
from synth.inference.hindsight import hindsight_violations, present_tense
from synth.model.pgraph import ACT, OBS, PGraph
from synth.model.problem import Problem
from synth.status import Status
from synth.synthesis.delayed import NO_MEMORY
from synth.synthesis.pair_game import PairMemory, decide_pair, pair_bound
from synth.synthesis.pairs import find_pair, sinks, verify_pair

from .test_hindsight_synthesis import GAME_FORMS, stip
from .test_pairs import candidates, small_pairs

MODES = ("cover", "plan", "decoy")


def valid(problem: Problem, P: PGraph, D: PGraph, mode: str, allow_equal: bool) -> bool:
    """The pair passes MODEL §4.3, every stipulation in hindsight included (§3.1)."""
    return not verify_pair(problem, P, D, mode, allow_equal) and not hindsight_violations(
        problem.with_(plan=P, terminal=sinks(P)), D)


def later_text(rng: random.Random, ws) -> str:
    w, v = rng.choice(ws), rng.choice(ws)
    return f"later({rng.choice(['', '1, ', '2, '])}{rng.choice(GAME_FORMS).format(w=w, v=v)})"


def oracle(problem, cands, mode, allow_equal) -> dict:
    """{|D|: smallest |P|} over the valid pairs of at most three vertices each."""
    ds, plans = cands
    best: dict = {}
    for D in ds:
        for P in plans:
            if (mode != "plan" or P is D) and valid(problem, P, D, mode, allow_equal):
                best[len(D.vertices)] = min(best.get(len(D.vertices), 99), len(P.vertices))
    return best


@lru_cache(maxsize=None)
def active(seed: int, scope: str):
    """A random problem (4–6 world vertices, two actions and two observations, merged
    events) with one ``later`` stipulation on which the present-tense game's pair fails
    in hindsight for some mode: (problem, those modes, its small pairs), or None."""
    rng = random.Random(seed)
    base = random_problem(rng.randrange(10**6), world_vertices=rng.choice([4, 5, 6]),
                          actions=("a", "b"), observations=("x", "y"), disclosure="merge",
                          stipulations=0, branching=rng.choice([2, 3]), scope=scope,
                          observer="perfect")
    ws = sorted(map(str, set(base.world.vertices) - set(base.world.initial)))
    for _ in range(12):
        p = base.with_(stipulations=(stip(later_text(rng, ws)),))
        modes = []
        for mode in MODES:
            d = decide_pair(present_tense(p), mode)
            if d.status == Status.FOUND and not valid(p, d.plan, d.divulged, mode, False):
                modes.append(mode)
        if modes:
            cands = small_pairs(p)
            return None if cands is None else (p, tuple(modes), cands)
    return None


def active_cases(scope: str, seeds):
    """(seed, problem, modes, small pairs) of the seeds whose problem bites."""
    for seed in seeds:
        case = active(seed, scope)
        if case is not None:
            yield (seed, *case)


def judge(problem, cands, mode, allow_equal, seen: Counter, kw) -> None:
    d = decide_pair(problem, mode, allow_equal=allow_equal)
    assert d.status in (Status.FOUND, Status.NONE), (kw, d.reason)
    small = oracle(problem, cands, mode, allow_equal)
    if small:
        assert d.status == Status.FOUND, kw
    if d.status == Status.FOUND and not d.inexact:
        assert valid(problem, d.plan, d.divulged, mode, allow_equal), kw
    seen[mode, str(d.status), bool(small)] += 1
    seen["relaxed"] += bool(d.inexact)


@pytest.mark.parametrize("scope", ["divulged", "executed"])
def test_the_game_in_hindsight_agrees_with_enumeration(scope):
    """Problems where hindsight bites, every mode it bites in, strict and not."""
    seen: Counter = Counter()
    for seed, p, modes, cands in active_cases(scope, range(400)):
        for mode in modes:
            for allow_equal in ((False,) if mode == "plan" else (False, True)):
                judge(p, cands, mode, allow_equal, seen, dict(seed=seed, mode=mode,
                                                              text=p.stipulations[0].text))
    for mode in MODES:       # in every mode both verdicts occur, so the comparison bites
        assert seen[mode, "found", True] > 0 and seen[mode, "none", False] > 0, seen
    assert seen["relaxed"] > 0, seen


@pytest.mark.parametrize("scope", ["divulged", "executed"])
def test_the_game_in_hindsight_agrees_on_the_tiny_worlds(scope):
    """``test_pairs``'s worlds of 3–5 vertices, each with random ``later`` stipulations,
    every mode: hindsight rarely bites there, so this checks that it costs nothing."""
    seen: Counter = Counter()
    for seed in range(120):
        base, cands = candidates(seed % 40, "perfect", scope)
        ws = sorted(map(str, set(base.world.vertices) - set(base.world.initial)))
        if cands is None or not ws:
            continue
        p = base.with_(stipulations=(stip(later_text(random.Random(seed), ws)),))
        for mode in MODES:
            judge(p, cands, mode, False, seen, dict(seed=seed, mode=mode,
                                                     text=p.stipulations[0].text))
    assert sum(v for k, v in seen.items() if k[1:] == ("found", True)) > 0, seen
    assert sum(v for k, v in seen.items() if k[1:] == ("none", False)) > 0, seen


@pytest.mark.parametrize("scope", ["divulged", "executed"])
def test_find_pair_with_later_is_decided_at_any_size(scope):
    """find-pair with ``later``: ``none`` only at any size, and a found pair is the
    smallest D of the enumeration when that has one (every found pair is verified in
    hindsight by find_pair itself)."""
    seen: Counter = Counter()
    for seed, p, modes, cands in active_cases(scope, range(0, 400, 2)):
        for mode in modes:
            r = find_pair(p, divulge=mode)
            small = oracle(p, cands, mode, False)
            kw = dict(seed=seed, mode=mode, text=p.stipulations[0].text)
            if r.status == Status.NONE:
                assert r.within == "any" and not small, kw
            else:
                assert r.status == Status.FOUND and r.optimal, kw
                assert valid(p, r.plan, r.divulged, mode, False), kw
                if small:
                    assert r.states == min(small), kw
            seen[str(r.status)] += 1
    assert seen["found"] > 0 and seen["none"] > 0, seen


def _walk(text: str, z_ends: bool = False) -> Problem:
    """l1 walks (``a``) to an observation with two outcomes, both goals, or (``b``) to z,
    where only the observation ``c`` follows, to a goal (nothing if ``z_ends``); a and b
    look alike (``act``)."""
    W = PGraph.build({"l1": ACT, "o": OBS, "g1": ACT, "g2": ACT, "z": OBS}, ["l1"],
                     [("l1", "o", "a"), ("l1", "z", "b"), ("o", "g1", "x"), ("o", "g2", "y")]
                     + ([] if z_ends else [("z", "g1", "c")]))
    return Problem(world=W, goal=frozenset({"g1", "g2"}), plan=None, terminal=None,
                   disclosure={"a": "act", "b": "act"}, stipulations=(stip(text),))


def test_a_pair_failing_in_hindsight_is_a_bug_only_when_the_game_is_exact():
    """pair_bound: a failing pair of the exact game raises; of the relaxation (a conjunct
    that is not convex) it bounds nothing and the message names the theorem."""
    exact = _walk("later(not only(z))")
    assert decide_pair(exact, "plan").status == Status.FOUND
    with pytest.raises(VerificationError):
        pair_bound(exact, "plan", False, NO_DEADLINE, lambda P, D: False)
    relaxed = _walk("later(z -> g1)")
    d = decide_pair(relaxed, "plan")
    assert d.status == Status.FOUND and d.inexact == ("later(z -> g1)",)
    b = pair_bound(relaxed, "plan", False, NO_DEADLINE, lambda P, D: False)
    assert b.status == Status.UNKNOWN and b.pair is None
    assert "theorem PH" in b.message and "later(z -> g1)" in b.message
    assert pair_bound(relaxed, "plan", False, NO_DEADLINE, lambda P, D: True).status \
        == Status.FOUND


def test_hindsight_refutes_what_the_present_tense_allows():
    """With z a dead end every plan reaches o and then observes x or y; after ``act`` a
    cover may also hold z, but after x the observer knows it was at o:
    later(not only(o)) has no pair at any size, while its present tense has a cover.
    Where z goes on (``c``), a plan through z with o as the stopped decoy passes."""
    p = _walk("later(not only(o))", z_ends=True)
    assert decide_pair(present_tense(p), "cover").status == Status.FOUND
    for mode in MODES:
        assert decide_pair(p, mode).status == Status.NONE, mode
        r = find_pair(p, divulge=mode)
        assert (r.status, r.within) == (Status.NONE, "any"), mode
    q = _walk("later(not only(o))")
    d = decide_pair(q, "cover")
    assert d.status == Status.FOUND and valid(q, d.plan, d.divulged, "cover", False)
    assert "b" in d.plan.events and "a" not in d.plan.events


@pytest.mark.parametrize("scope", ["divulged", "executed"])
def test_the_cli_says_none_at_any_size_with_later(tmp_path, scope):
    """``synth find-pair --json`` with a later stipulation: ``none`` with ``within: "any"``
    (exit 1) where hindsight refutes, ``found`` and verified (exit 0) where it does not."""
    runner = CliRunner()
    for text, z_ends, status in (("later(not only(o))", True, "none"),
                                 ("later(not only(o))", False, "found")):
        path = tmp_path / "problem.json"
        path.write_text(json.dumps(problem_to_json(_walk(text, z_ends).with_(scope=scope))))
        r = runner.invoke(app, ["find-pair", str(path), "--divulge", "cover", "--json"])
        out = json.loads(r.stdout)
        assert out["status"] == status and r.exit_code == (status == "none"), r.stderr
        if status == "none":
            assert out["within"] == "any"
        else:
            assert out["verified"] and out["optimal"]


#: conjuncts that are not convex (the game is then a relaxation)
NOT_CONVEX = ("{w} -> {v}", "not exactly(1, {{{w}, {v}}})", "not exactly(2, {{{w}, {v}, {u}}})",
              "({w} -> {v}) & not only({u})")


def relaxed_problem(seed: int) -> Problem:
    """A random problem of 5–8 world vertices, merged events, and one ``later`` whose
    formula has a conjunct that is not convex."""
    rng = random.Random(seed)
    base = random_problem(rng.randrange(10**6), world_vertices=rng.choice([5, 6, 7, 8]),
                          actions=("a", "b"), observations=("x", "y"), disclosure="merge",
                          stipulations=0, branching=rng.choice([2, 3]),
                          scope=rng.choice(["divulged", "executed"]), observer="perfect")
    ws = sorted(map(str, set(base.world.vertices) - set(base.world.initial)))
    w, v, u = (rng.choice(ws) for _ in range(3))
    text = f"later({rng.choice(['', '1, ', '2, '])}" \
           f"{rng.choice(NOT_CONVEX).format(w=w, v=v, u=u)})"
    return base.with_(stipulations=(stip(text),))


@pytest.mark.parametrize("seed, status", [(7708, Status.FOUND), (33106, Status.NONE)])
def test_where_the_relaxation_fails_the_search_is_bounded(seed, status):
    """Two problems (found by a random search) where the game's pair fails a stipulation
    that is not convex: find-pair then searches by size alone, finding the smallest pair
    (7708) or none within 12, with a message naming the theorem (33106)."""
    p = relaxed_problem(seed)
    d = decide_pair(p, "cover")
    assert d.status == Status.FOUND and d.inexact == (p.stipulations[0].text,)
    assert not valid(p, d.plan, d.divulged, "cover", False)
    r = find_pair(p, divulge="cover")
    assert r.status == status
    if status == Status.FOUND:
        assert r.optimal and valid(p, r.plan, r.divulged, "cover", False)
    else:
        assert r.within == 12 and "theorem PH" in r.message and "not convex" in r.message


def test_the_memory_joins_the_origins_of_merging_executions():
    """s -go-> a and s -run-> b (image x), then a -see-> c and b -look-> c (image y).
    After x the estimate {s} behind {a, b} is one vertex: nothing is kept.  After y the
    observer knows c came from a or b: one group, c with origins {a, b}, age 1, and
    neither ``later(not only(a))`` nor ``later(not only(b))`` fails on it."""
    W = PGraph.build({"s": ACT, "a": OBS, "b": OBS, "c": ACT}, ["s"],
                     [("s", "a", "go"), ("s", "b", "run"), ("a", "c", "see"),
                      ("b", "c", "look")])
    steps = {"s": {"x": (("go", "a"), ("run", "b"))}, "a": {"y": (("see", "c"),)},
             "b": {"y": (("look", "c"),)}, "c": {}}
    m = PairMemory(W, steps, (stip("later(not only(a))"), stip("later(not only(b))")), {})
    M1 = m.step(NO_MEMORY, [(1, "s")], "x", frozenset({("s", "go"), ("s", "run")}))
    assert M1 == frozenset()
    M2 = m.step(M1, [(1, "a"), (1, "b")], "y", frozenset({("a", "see"), ("b", "look")}))
    assert M2 == frozenset({(frozenset({((1, "c"), frozenset({"a", "b"}))}), 1)})
