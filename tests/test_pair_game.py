"""The pair game (``synth.synthesis.pair_game``, encodings/pair-game.md) against enumeration.

The oracle is that of ``test_pairs``: every typed, state-determined P and D
with at most three vertices over W's events, each pair judged by
``verify_pair`` (``solves``, ``verify``, ``is_decoy``: no code in common with
the game).  The theorem of pair-game.md says the game wins iff a pair of any
size exists, so on every problem:

- a pair the oracle finds means the game answers ``found``;
- a game ``none`` means the oracle finds nothing;
- the game's own pair passes ``verify_pair`` (it is built from the strategy,
  and its estimates are the positions').

And ``find_pair`` with the perfect observer answers ``none`` only with
``within: "any"``; a ``found`` below the game's bound is optimal.
"""

from __future__ import annotations

import time
from collections import Counter

import pytest

from synth.bench.generators import pair_problem, random_problem
from synth.model.pgraph import ACT, OBS, PGraph
from synth.model.problem import Problem, Stipulation
from synth.model.formula import parse
from synth.status import Status
from synth.deadline import NO_DEADLINE
from synth.synthesis.pair_game import decide_pair, pair_bound
from synth.synthesis.pairs import find_pair, verify_pair

from .test_pairs import candidates

MODES = ("cover", "plan", "decoy")


def _oracle_has_pair(problem, ds, plans, mode, allow_equal) -> bool:
    return any(not verify_pair(problem, P, D, mode, allow_equal)
               for D in ds for P in plans if mode != "plan" or P is D)


@pytest.mark.parametrize("scope", ["divulged", "executed"])
@pytest.mark.parametrize("mode", MODES)
def test_the_game_agrees_with_enumeration(mode, scope):
    seen: Counter = Counter()
    for seed in range(40):
        problem, cands = candidates(seed, "perfect", scope)
        if cands is None:
            continue
        ds, plans = cands
        for allow_equal in ((False,) if mode == "plan" else (False, True)):
            d = decide_pair(problem, mode, allow_equal=allow_equal)
            assert d.status in (Status.FOUND, Status.NONE), (seed, d.reason)
            small = _oracle_has_pair(problem, ds, plans, mode, allow_equal)
            if small:
                assert d.status == Status.FOUND, (seed, allow_equal, d.reason)
            if d.status == Status.FOUND:
                assert not verify_pair(problem, d.plan, d.divulged, mode, allow_equal), seed
            seen[d.status, small] += 1
    # both verdicts occur, so the comparison bites either way
    assert seen[Status.FOUND, True] > 0 and seen[Status.NONE, False] > 0, seen


def _tiny(seed: int, scope: str):
    """Worlds of 4–8 vertices, two actions, two observations (the issue's family)."""
    return random_problem(seed, world_vertices=4 + seed % 5, actions=("a", "b"),
                          observations=("x", "y"), branching=2, observer="perfect",
                          scope=scope, stipulations=1 + seed % 2,
                          disclosure="merge" if seed % 3 == 0 else "identity")


@pytest.mark.parametrize("scope", ["divulged", "executed"])
def test_every_strategy_pair_is_valid(scope):
    seen: Counter = Counter()
    for seed in range(60):
        problem = _tiny(seed, scope)
        for mode in MODES:
            d = decide_pair(problem, mode)
            seen[d.status] += 1
            if d.status == Status.FOUND:
                assert not verify_pair(problem, d.plan, d.divulged, mode), (seed, mode)
    assert seen[Status.FOUND] > 0 and seen[Status.NONE] > 0, seen


@pytest.mark.parametrize("scope", ["divulged", "executed"])
def test_find_pair_is_decided_at_any_size(scope):
    """The perfect observer's none is at any size, and a pair below the game's bound is
    optimal (every smaller D refuted, the game's D bounding the search)."""
    seen: Counter = Counter()
    for seed in range(0, 60, 3):
        problem = _tiny(seed, scope)
        for mode in MODES:
            r = find_pair(problem, divulge=mode)
            game = decide_pair(problem, mode)
            assert r.status == game.status, (seed, mode)
            if r.status == Status.NONE:
                assert r.within == "any", (seed, mode)
            else:
                assert r.optimal and r.states <= len(game.divulged.vertices), (seed, mode)
            seen[r.status] += 1
    assert seen[Status.FOUND] > 0 and seen[Status.NONE] > 0, seen


def _islands(stipulation: str) -> Problem:
    """A person starts at ``l1``, may walk to ``l2`` or stay; the goal is to have walked."""
    W = PGraph.build({"l1": ACT, "o": OBS, "l2": ACT}, ["l1"],
                     [("l1", "o", ["walk", "wait"]), ("o", "l2", "seen")])
    return Problem(world=W, goal=frozenset({"l2"}), plan=None, terminal=None,
                   disclosure={"walk": "act", "wait": "act"},
                   stipulations=(Stipulation(stipulation, parse(stipulation)),))


@pytest.mark.parametrize("mode", MODES)
def test_a_refutation_names_the_stipulation(mode):
    """The estimate before any event is {start} for every P and D: if a stipulation
    fails there, the answer is none at any size and names it."""
    r = find_pair(_islands("not only(l1)"), divulge=mode)
    assert r.status == Status.NONE and r.within == "any"
    assert "before any event" in r.message and "not only(l1)" in r.message
    d = decide_pair(_islands("not only(l1)"), mode)
    assert d.status == Status.NONE and d.stipulations == (0,)
    assert d.reason == "the estimate before any event fails whatever P and D are"
    # the same world with a stipulation the start satisfies has a pair
    assert find_pair(_islands("not all({l1, l2})"), divulge=mode).status == Status.FOUND


@pytest.mark.parametrize("scope", ["divulged", "executed"])
def test_the_game_agrees_with_the_plan_enumeration(scope):
    """A second oracle, with D of any size: every plan with at most four vertices, each
    with find-divulged's own any-size decision for its D (``enumerate_pair``; mode
    ``plan``: D = P checked).  A pair it finds means the game finds one."""
    from synth.synthesis.pair_baselines import enumerate_pair
    seen: Counter = Counter()
    for seed in range(0, 60, 5):
        problem = _tiny(seed, scope)
        for mode in MODES:
            d = decide_pair(problem, mode)
            e = enumerate_pair(problem, divulge=mode, max_plan_states=4)
            if e.status == Status.FOUND:
                assert d.status == Status.FOUND, (seed, mode, d.reason)
            if e.status == Status.NONE:        # no plan at all
                assert d.status == Status.NONE, (seed, mode)
            seen[d.status, e.status] += 1
    assert seen[Status.FOUND, Status.FOUND] > 0 and seen[Status.NONE, Status.UNKNOWN] > 0, seen


@pytest.mark.parametrize("mode", MODES)
def test_a_time_limit_keeps_the_games_pair(mode, monkeypatch):
    """When the size search runs out of time below the game's pair, the answer is
    unknown, not optimal, and carries that pair, which is valid."""
    import synth.synthesis.pairs as pairs
    from synth.synthesis.search import Outcome, SizeAnswer
    problem = _islands("not all({l1, l2})")
    # the size search of D answers unknown at once, as on a time limit
    monkeypatch.setattr(pairs, "size_search", lambda lo, *a, **k: SizeAnswer(Outcome.UNKNOWN, lo))
    r = find_pair(problem, divulge=mode)
    assert r.status == Status.UNKNOWN and not r.optimal and r.plan is not None
    assert not verify_pair(problem, r.plan, r.divulged, mode)
    assert "not proven minimal" in r.message


@pytest.mark.parametrize("scope", ["divulged", "executed"])
def test_the_verdicts_respect_the_modes_order(scope):
    """Laws of MODEL §4.3: a decoy pair is a cover pair, a strict pair is a pair under
    --allow-equal, and a plan published as it is (D = P) is a cover pair under
    --allow-equal; so found in the stronger question means found in the weaker."""
    seen: Counter = Counter()
    for seed in range(80):
        problem = _tiny(seed, scope)
        found = {(m, ae): decide_pair(problem, m, allow_equal=ae).status == Status.FOUND
                 for m in MODES for ae in (False, True)}
        assert found["decoy", False] <= found["cover", False], seed
        assert found["decoy", True] <= found["cover", True], seed
        assert found["cover", False] <= found["cover", True], seed
        assert found["plan", False] <= found["cover", True], seed
        seen[found["cover", True], found["decoy", False]] += 1
    assert seen[True, True] > 0 and seen[False, False] > 0, seen


# ------------------------------------------------------- answers' reasons, budget, clock

@pytest.mark.parametrize("mode", MODES)
def test_a_lost_game_says_why_in_the_modes_words(mode):
    """Both events lead to the observation of ``l2``, where every estimate is {l2}:
    ``not only(l2)`` fails for every P and D (not at the start), so the game is lost;
    the reason names what fails, and in mode ``decoy`` also the owing executions."""
    d = decide_pair(_islands("not only(l2)"), mode)
    assert d.status == Status.NONE and d.stipulations == () and d.positions > 0
    base = "every plan and D reach an estimate that fails, or a plan that does not end"
    assert d.reason == base + (", or an execution outside the plan that cannot reach "
                               "the goal" if mode == "decoy" else "")


def _one_way() -> Problem:
    """s -a-> o -ok-> g: the only plan is the whole world, so D cannot divulge more."""
    W = PGraph.build({"s": ACT, "o": OBS, "g": ACT}, ["s"], [("s", "o", "a"), ("o", "g", "ok")])
    return Problem(W, frozenset({"g"}))


def test_no_strict_pair_is_none_with_the_positions_explored():
    """The game is won (a pair with L(D) = L(P) exists) but no D divulges more: none,
    after exploring the three positions {s}, {o}, {g}."""
    d = decide_pair(_one_way(), "cover")
    assert d.status == Status.NONE and d.positions == 3
    assert d.reason.startswith("no pair lets D divulge more than P")
    assert decide_pair(_one_way(), "cover", allow_equal=True).status == Status.FOUND


def test_the_budget_counts_every_position_and_option():
    """Past ``budget`` explored positions and options the answer is unknown, saying so,
    although the game would be won (three positions, more moves and options)."""
    problem = _islands("not all({l1, l2})")
    assert decide_pair(problem, "cover").status == Status.FOUND
    d = decide_pair(problem, "cover", budget=2)
    assert d.status == Status.UNKNOWN
    assert d.reason == "more than 2 positions and options explored"


def _fan(k: int) -> Problem:
    """s has k actions, all disclosed as ``x``, each to its own observation and goal."""
    V = {"s": ACT, **{f"o{i}": OBS for i in range(k)}, **{f"g{i}": ACT for i in range(k)}}
    W = PGraph.build(V, ["s"], [("s", f"o{i}", f"a{i}") for i in range(k)]
                     + [(f"o{i}", f"g{i}", "ok") for i in range(k)])
    return Problem(W, frozenset(f"g{i}" for i in range(k)),
                   disclosure={f"a{i}": "x" for i in range(k)})


def test_a_decoy_move_refuses_more_than_fourteen_free_vertices():
    """Mode ``decoy`` enumerates the subsets of the free vertices of a next estimate:
    with 16 actions of one image, P takes one and 15 targets are free, past the limit
    of 14, so the answer is unknown and says why."""
    d = decide_pair(_fan(16), "decoy")
    assert d.status == Status.UNKNOWN and d.reason == "too many decoy subsets"
    assert decide_pair(_fan(3), "decoy").status == Status.FOUND


def test_the_seconds_reported_are_those_of_the_call():
    """``seconds`` is the time the call took: within the wall time around it."""
    problem = _islands("not all({l1, l2})")
    t0 = time.monotonic()
    d = decide_pair(problem, "cover")
    b = pair_bound(problem, "cover", False, NO_DEADLINE, lambda P, D: True)
    t1 = time.monotonic()
    assert 0 <= d.seconds <= t1 - t0
    assert b.status == Status.FOUND and 0 <= b.step["seconds"] <= round(t1 - t0, 4) + 1e-4


def test_a_losing_move_does_not_hide_a_later_strict_one():
    """At the start, action ``a`` (tried first) leads to ``z``, where the estimate {z}
    fails ``not only(z)`` for every D: a losing move.  Action ``b``, disclosed alike,
    wins, and D may divulge ``a`` too (the estimate {o1, o2}, D stopping at ``o1``): a
    strict pair exists, found past the losing move and valid by ``verify_pair``."""
    W = PGraph.build({"s": ACT, "o1": OBS, "o2": OBS, "z": ACT, "g": ACT}, ["s"],
                     [("s", "o1", "a"), ("s", "o2", "b"), ("o1", "z", "seen"),
                      ("o2", "g", "ok")])
    problem = Problem(world=W, goal=frozenset({"z", "g"}), plan=None, terminal=None,
                      disclosure={"a": "x", "b": "x"},
                      stipulations=(Stipulation("not only(z)", parse("not only(z)")),))
    d = decide_pair(problem, "cover")
    assert d.status == Status.FOUND, d.reason
    assert not verify_pair(problem, d.plan, d.divulged, "cover", False)
    assert "a" in d.divulged.events and "a" not in d.plan.events


def test_a_strict_move_found_late_in_a_pass_is_still_found():
    """A world (found by comparing the game with a variant of ``strict_moves`` that stops
    a pass at the first position already found) on which that variant loses the strict
    move of the start.  The answer is found, and the pair passes ``verify_pair``: a
    valid pair exists, so ``none`` would be wrong."""
    problem = random_problem(56, world_vertices=6, actions=("a", "b", "c"),
                             observations=("x", "y"), branching=2, observer="perfect",
                             scope="divulged", stipulations=1, disclosure="identity")
    d = decide_pair(problem, "decoy")
    assert d.status == Status.FOUND, d.reason
    assert not verify_pair(problem, d.plan, d.divulged, "decoy", False)
