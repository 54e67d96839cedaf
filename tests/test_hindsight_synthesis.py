"""Stipulations in hindsight (MODEL §3.1) in find-divulged and find-pair.

The oracle is enumeration: ``exhaustive_divulged`` (every D with at most
three vertices, each judged by ``verify``, whose ``check`` computes the
hindsight estimates by the forward construction that tests/test_hindsight.py
checks against the definition) and, for pairs, the enumerator of
tests/test_pairs.py.  The encodings and the knowledge game never see a
``later``: they get the present-tense problem and every candidate is checked
in hindsight, so:

- a found D is verified and has no hindsight violation;
- within a bound of three vertices the answer (status, size) is the
  enumeration's, at any size a D of at most three vertices found by
  enumeration is the answer's size, and ``none`` agrees;
- ``later(0, φ)`` is φ; relaxing ``later(φ)`` to φ never makes D larger.
"""

from __future__ import annotations

import json
import random

import pytest
from hypothesis import given, settings, strategies as st
from typer.testing import CliRunner

from synth.bench.generators import random_problem
from synth.cli import app
from synth.encodings.gates import compile_formula
from synth.errors import InputError
from synth.files.io import problem_from_json, problem_to_json
from synth.inference.hindsight import hindsight_violations, present_tense
from synth.inference.verify import verify
from synth.model.formula import Later, parse
from synth.model.pgraph import PGraph
from synth.model.problem import EXECUTED, Problem, Stipulation
from synth.synthesis.baseline import exhaustive_divulged
from synth.synthesis.divulged import DEFAULT_HINDSIGHT_STATES, NO_STIPULATION, find_divulged
from synth.synthesis.pairs import find_pair, verify_pair
from synth.synthesis.strategy import SafeSubsets

from .test_pairs import candidates, oracle
from .test_synthesis import reproducer


def stip(text: str) -> Stipulation:
    return Stipulation(text, parse(text))


def later_problem(seed: int, world_vertices: int, branching: int, k=None) -> Problem:
    """A random problem (merged events) whose one stipulation is later(k, not only(w))."""
    p = random_problem(seed, world_vertices=world_vertices, disclosure="merge", stipulations=1,
                       branching=branching)
    w = random.Random(seed).choice(sorted(map(str, p.world.vertices)))
    bound = "" if k is None else f"{k}, "
    return p.with_(stipulations=(stip(f"later({bound}not only({w}))"),))


#: (seed, world vertices, branching): small and quick; (8, 6, 3) and (23, 7, 2)
#: have candidates that pass in the present tense and fail in hindsight.
CASES = [(s, 5, 2) for s in range(0, 24)] + [(s, 6, 3) for s in range(0, 24) if s not in (17, 24)] + \
    [(s, 7, 2) for s in range(18, 30)]


def revealing() -> Problem:
    """h merges ``a`` and ``b``; only w1 emits ``x``: once ``a x`` is seen, the observer
    knows it was at w1.  The plan takes ``a x``, so later(not only(w1)) fails for every
    D, while not only(w1) holds for any D that also takes ``b``."""
    W = PGraph.build({"w0": "act", "w1": "obs", "w2": "obs", "w3": "act"}, ["w0"],
                     [("w0", "w1", "a"), ("w0", "w2", "b"), ("w1", "w3", "x"),
                      ("w2", "w3", "y")])
    P = PGraph.build({"p0": "act", "p1": "obs", "p2": "act"}, ["p0"],
                     [("p0", "p1", "a"), ("p1", "p2", "x")])
    return Problem(W, frozenset({"w3"}), P, frozenset({"p2"}), disclosure={"b": "a"},
                   stipulations=(stip("later(not only(w1))"),))


def _cuts(messages) -> int:
    """Candidates that failed in hindsight: cut exactly (sat) or excluded one by one."""
    return sum("in hindsight;" in m for m in messages)


def _check_found(problem, r):
    assert r.verified and verify(problem, r.divulged).ok, reproducer(problem)
    assert not hindsight_violations(problem, r.divulged)


# -- the pieces ----------------------------------------------------------------

def test_verify_rejects_a_hindsight_violation():
    p = revealing()
    assert verify(p, p.world).failures == ("stipulations",)
    assert verify(present_tense(p), p.world).ok
    assert [v.earlier_stream for v in verify(p, p.world).check.violations] == [("a",)]


def test_the_encodings_and_the_game_refuse_later():
    later = stip("later(not only(w1))")
    with pytest.raises(ValueError, match="present-tense"):
        compile_formula(None, later.formula, {}, {})
    with pytest.raises(ValueError, match="present-tense"):
        SafeSubsets([later], {})
    relaxed = present_tense(revealing()).stipulations
    assert [(s.text, type(s.formula).__name__) for s in relaxed] == \
        [("later(not only(w1))", "Not")]


# -- find_divulged ---------------------------------------------------------------

@pytest.mark.parametrize("budget", [None, 0])
def test_bounded_answers_agree_with_enumeration(budget):
    """With the knowledge game (budget None), and without it (budget 0: the size search
    alone, whose candidates that fail in hindsight are cut)."""
    seen = {"found": 0, "none": 0, "cuts": 0, "none after cuts": 0, "explained in hindsight": 0}
    for case in CASES:
        p = later_problem(*case)
        messages: list = []
        r = find_divulged(p, max_states=3, progress=messages.append, node_budget=budget)
        b = exhaustive_divulged(p, max_states=3)
        assert (r.status, r.states) == (b.status, b.states), reproducer(p, case=case)
        if r.status == "found":
            _check_found(p, r)
            assert r.optimal and "verified in hindsight" in r.message
        elif _cuts(messages):
            # sat's hindsight cuts are switched off with their stipulation: the
            # explanation names stipulations that rule D out on their own, and no
            # claim that cover and strictness alone do
            assert r.explanation and NO_STIPULATION not in r.message, reproducer(p, case=case)
            texts = {x["stipulation"] for x in r.explanation}
            alone = p.with_(stipulations=tuple(st for st in p.stipulations if st.text in texts))
            assert find_divulged(alone, max_states=3).status == "none", reproducer(p, case=case)
            seen["none after cuts"] += 1
            seen["explained in hindsight"] += any("earlier_stream" in x for x in r.explanation)
        seen[r.status] += 1
        seen["cuts"] += _cuts(messages) > 0
    assert seen["found"] >= 15 and seen["none"] >= 20, seen
    if budget == 0:
        assert seen["cuts"] >= 2, seen
        assert seen["none after cuts"] >= 1 and seen["explained in hindsight"] >= 1, seen


def test_any_size_answers_agree_with_enumeration():
    """later(k, not only(w)) is increasing, so the game in hindsight is exact: every
    none holds at any size, and a D of at most three vertices is the answer's size."""
    seen = {"found": 0, "none": 0}
    for case in CASES:
        p = later_problem(*case)
        r = find_divulged(p)
        b = exhaustive_divulged(p, max_states=3)
        if b.status == "found":
            assert r.status == "found" and r.states == b.states and r.optimal, \
                reproducer(p, case=case)
        elif r.status == "found":
            assert r.states > 3
        else:
            assert r.status == "none" and r.within == "any", reproducer(p, case=case)
        if r.status == "found":
            _check_found(p, r)
        seen[r.status] += 1
    assert seen["found"] >= 15 and seen["none"] >= 20, seen


def test_the_game_decides_later_at_any_size():
    """revealing(): the game's D in the present tense takes b and fails later(not only(w1))
    once x is seen; the game in hindsight sees that every strategy fails (formerly a
    none within 12)."""
    p = revealing()
    assert find_divulged(present_tense(p)).status == "found"
    r = find_divulged(p)
    assert (r.status, r.within) == ("none", "any") and "fails in hindsight" not in r.message
    assert [s["step"] for s in r.steps] == ["any size"]
    assert exhaustive_divulged(p, max_states=3).status == "none"
    assert find_divulged(p, max_states=2).within == "any"


#: later formulas of the random problems: increasing, decreasing, convex and neither
#: (``w -> v``, ``not exactly(1, …)``: the game is then a relaxation)
GAME_FORMS = ("not only({w})", "not only({{{w}, {v}}})", "any({w}) -> only({w})", "not {w}",
              "{w} -> {v}", "not exactly(1, {{{w}, {v}}})", "not only({w}) & not {v}",
              "not only({w}) & (any({v}) -> only({v}))")


def game_problem(seed: int, scope: str) -> Problem:
    """A random problem with escapes (4–7 world vertices, merged events) and one
    stipulation later(φ) or later(k, φ), k ∈ {1, 2}, over vertices other than the start."""
    from synth.encodings.instance import build_instance
    rng = random.Random(seed)
    while True:
        p = random_problem(rng.randrange(10**6), world_vertices=rng.choice([5, 6, 7]),
                           disclosure="merge", stipulations=0, branching=rng.choice([2, 3]),
                           scope=scope)
        if build_instance(p).escapes:
            break
    ws = sorted(map(str, set(p.world.vertices) - set(p.world.initial)))
    w, v = rng.choice(ws), rng.choice(ws)
    text = f"later({rng.choice(['', '1, ', '2, '])}{rng.choice(GAME_FORMS).format(w=w, v=v)})"
    return p.with_(stipulations=(stip(text),))


@pytest.mark.parametrize("scope", ["divulged", EXECUTED])
def test_the_game_in_hindsight_agrees_with_enumeration(scope):
    """The knowledge game with delayed knowledge (``decide``, ``delayed=``) against every D
    of at most three vertices (``exhaustive_divulged``, judged by ``verify`` in
    hindsight): a D found by enumeration means the game wins; an exact game that wins
    gives a D that verifies, and find_divulged's answer is the enumeration's size or
    larger than three; a game that loses means enumeration finds nothing."""
    from synth.encodings.instance import build_instance
    from synth.synthesis.delayed import DelayedKnowledge
    from synth.synthesis.strategy import decide, strategy_divulged
    seen = {"found": 0, "none": 0, "later bites": 0, "relaxed": 0}
    for seed in range(150):
        p = game_problem(seed, scope)
        inst = build_instance(present_tense(p))
        delayed = DelayedKnowledge(inst, p.stipulations, p.groups)
        d = decide(inst, delayed=delayed)
        b = exhaustive_divulged(p, max_states=3)
        kw = dict(seed=seed, scope=scope)
        if b.status == "found":
            assert d.status == "found", reproducer(p, **kw)
        if d.status == "found" and delayed.exact:
            D = strategy_divulged(inst, d.strategy)
            assert verify(p, D).ok, reproducer(p, **kw)
        r = find_divulged(p)
        if b.status == "found":
            assert (r.status, r.states) == ("found", b.states), reproducer(p, **kw)
        elif r.status == "found":
            assert r.states > 3, reproducer(p, **kw)
        if r.status == "found":
            _check_found(p, r)
        else:
            assert r.within == "any" and d.status == "none", reproducer(p, **kw)
        seen[d.status] += 1
        seen["relaxed"] += not delayed.exact
        seen["later bites"] += d.status == "none" and decide(inst).status == "found"
    assert seen["found"] >= 40 and seen["none"] >= 40 and seen["later bites"] >= 3, seen
    assert seen["relaxed"] >= 10, seen


def distinguishing() -> Problem:
    """A D exists, and none whose executions with equal streams and equal (world, plan)
    pairs continue alike (encodings/knowledge.md, *Why convex*): h merges the first
    actions (to c and d, which P takes, and to the decoys a and b), then the
    observations, then the actions to w1, w2 (from w, which a and b both lead to), wc1
    and wd1.  later(not exactly(3, {a, b, c, d})) is not convex; the other
    stipulations force both decoys at the first step and a decoy on both of P's streams
    through wc1."""
    types = {"w0": "act", **{v: "obs" for v in "cabd"}, "wc": "act", "w": "act", "wd": "act",
             "wc1": "obs", "w1": "obs", "w2": "obs", "wd1": "obs",
             "cY": "act", "cZ": "act", "w1Y": "act", "w2Z": "act", "wdR": "act"}
    edges = [("w0", "c", "al"), ("w0", "a", "be"), ("w0", "b", "ga"), ("w0", "d", "de"),
             ("c", "wc", "oc"), ("a", "w", "oa"), ("b", "w", "ob"), ("d", "wd", "od"),
             ("wc", "wc1", "xc"), ("w", "w1", "f"), ("w", "w2", "g"), ("wd", "wd1", "xd"),
             ("wc1", "cY", "Y"), ("wc1", "cZ", "Z"), ("w1", "w1Y", "Y"), ("w2", "w2Z", "Z"),
             ("wd1", "wdR", "R")]
    P = PGraph.build({"p0": "act", "p1": "obs", "p2": "act", "p3": "obs", "p4": "act",
                      "p5": "act", "q1": "obs", "q2": "act", "q3": "obs", "q4": "act"}, ["p0"],
                     [("p0", "p1", "al"), ("p1", "p2", "oc"), ("p2", "p3", "xc"),
                      ("p3", "p4", "Y"), ("p3", "p5", "Z"), ("p0", "q1", "de"),
                      ("q1", "q2", "od"), ("q2", "q3", "xd"), ("q3", "q4", "R")])
    h = {**{e: "A" for e in ("al", "be", "ga", "de")}, **{e: "B" for e in ("oc", "oa", "ob", "od")},
         **{e: "X" for e in ("xc", "f", "g", "xd")}}
    return Problem(PGraph.build(types, ["w0"], edges), frozenset({"cY", "cZ", "w1Y", "w2Z", "wdR"}),
                   P, frozenset({"p4", "p5", "q4"}), disclosure=h,
                   stipulations=(stip("later(not exactly(3, {a, b, c, d}))"),
                                 stip("not only({cY, cZ})"),
                                 stip("any({a, b, c, d}) -> all({a, b, c, d})")))


def test_a_stipulation_that_is_not_convex_needs_more_than_positional_strategies():
    """The one case left bounded (theorem H of encodings/knowledge.md asks convex
    conjuncts): the game is then a relaxation, its D fails in hindsight, and the size
    search finds a D that sends the executions through a and through b, which reach
    the same pair (w, ⊥) on one stream, to different vertices; giving both the union of
    their continuations (what a positional strategy does) breaks the stipulation."""
    from synth.encodings.instance import build_instance
    from synth.model.ops import reached
    from synth.synthesis.delayed import DelayedKnowledge
    p = distinguishing()
    inst = build_instance(present_tense(p))
    assert DelayedKnowledge(inst, p.stipulations, p.groups).inexact == \
        ("later(not exactly(3, {a, b, c, d}))",)
    messages: list = []
    r = find_divulged(p, progress=messages.append)
    assert any("not convex" in m for m in messages), messages
    assert (r.status, r.states, r.optimal) == ("found", 3, True)
    _check_found(p, r)
    D = r.divulged
    via_a, via_b = reached(D, ("be", "oa")), reached(D, ("ga", "ob"))
    assert via_a and via_b and via_a != via_b
    merged = PGraph.build(dict(D.types), list(D.initial), [
        (e.source, e.target, sorted(e.labels)) for e in D.edges] + [
        (v, t, [lab]) for v in via_a | via_b for u in via_a | via_b
        for lab, targets in D.out(u).items() for t in targets])
    assert not verify(p, merged).ok


@pytest.mark.parametrize("encoding", ["cpsat", "ilp"])
def test_other_encodings_agree(encoding):
    for case in [(8, 6, 3), (23, 7, 2), (3, 5, 2), (5, 6, 3)]:
        p = later_problem(*case)
        a = find_divulged(p, max_states=3)
        b = find_divulged(p, max_states=3, encoding=encoding)
        assert (a.status, a.states) == (b.status, b.states), reproducer(p, case=case)
        if b.status == "found":
            _check_found(p, b)


def test_decoy_and_exact_observer_encoding_honour_later():
    for case in [(8, 6, 3), (23, 7, 2)]:
        p = later_problem(*case)
        for kw in ({"decoy": True}, {"observer_encoding": "exact"}):
            r = find_divulged(p, max_states=3, **kw)
            if r.status == "found":
                _check_found(p, r)
            base = find_divulged(p, max_states=3)
            if not kw.get("decoy"):
                assert (r.status, r.states) == (base.status, base.states)


@settings(max_examples=15, deadline=None)
@given(seed=st.integers(0, 10_000), k=st.sampled_from([None, 1, 2]))
def test_relaxing_later_never_needs_a_larger_D(seed, k):
    p = later_problem(seed, 5, 2, k)
    r = find_divulged(p, max_states=3)
    relaxed = find_divulged(present_tense(p), max_states=3)
    if relaxed.status == "none":
        assert r.status == "none"
    if r.status == "found":
        _check_found(p, r)
        assert relaxed.status == "found" and relaxed.states <= r.states


@settings(max_examples=10, deadline=None)
@given(seed=st.integers(0, 10_000))
def test_later_zero_is_the_present_tense(seed):
    p = later_problem(seed, 5, 2, 0)
    a, b = find_divulged(p, max_states=3), find_divulged(present_tense(p), max_states=3)
    assert (a.status, a.states) == (b.status, b.states)


def test_certify_with_later_checks_a_proof_for_every_size_below():
    """The cuts in hindsight are clauses of the model: every unsat step is certified (the
    size search alone, node budget 0: the game's none is no SAT call)."""
    r = find_divulged(revealing(), certify=True, max_states=3, node_budget=0)
    assert (r.status, r.within, r.certified) == ("none", 3, True)
    refuted = [s for s in r.steps if s.get("result") == "unsat"]
    assert [s["step"] for s in refuted] == ["n=1", "n=2", "n=3"]
    assert all(s["certificate"]["checked"] for s in refuted)


def test_cli(tmp_path):
    path = tmp_path / "problem.json"
    path.write_text(json.dumps(problem_to_json(revealing())))
    runner = CliRunner()
    r = runner.invoke(app, ["find-divulged", str(path), "--json"])
    out = json.loads(r.stdout)
    assert r.exit_code == 1 and (out["status"], out["within"]) == ("none", "any")
    r = runner.invoke(app, ["find-divulged", str(path), "--certify", "--max-states", "2",
                            "--node-budget", "1", "--json"])
    out = json.loads(r.stdout)
    assert r.exit_code == 1 and (out["status"], out["within"], out["certified"]) == \
        ("none", 2, True)
    path.write_text(json.dumps(problem_to_json(revealing().with_(scope=EXECUTED))))
    r = runner.invoke(app, ["find-pair", str(path), "--certify"])
    assert r.exit_code == 2 and "--certify" in r.stderr and "Traceback" not in r.stderr
    assert "scope executed" in r.stderr


def test_find_pair_certifies_with_later_where_its_cuts_are_exact():
    """Scope divulged (and mode plan): the cuts in hindsight are clauses, so every unsat
    step of the D search carries a checked DRAT proof."""
    for mode in ("cover", "plan"):
        r = find_pair(revealing(), divulge=mode, max_states=3, certify=True)
        assert r.certified is True, mode
        if r.status == "found":
            assert not verify_pair(revealing(), r.plan, r.divulged, mode)
        certified = [s for s in r.steps if s.get("result") == "unsat"]
        assert certified and all(s["certificate"]["checked"] for s in certified), r.steps


# -- find_pair -------------------------------------------------------------------

def _later(p: Problem) -> Problem:
    return p.with_(stipulations=tuple(stip(f"later({s.text})") for s in p.stipulations))


def test_pairs_agree_with_enumeration():
    seen = {"found": 0, "none": 0}
    for seed in range(0, 24):
        base, cands = candidates(seed, "perfect", "divulged")
        if cands is None:
            continue
        problem = _later(base)
        ds, plans = cands
        for mode in ("cover", "plan"):
            r = find_pair(problem, divulge=mode, max_states=3)
            best = oracle(problem, ds, plans, mode)
            if r.status == "found":
                assert not verify_pair(problem, r.plan, r.divulged, mode)
                assert not hindsight_violations(problem.with_(plan=r.plan), r.divulged)
                if r.plan_states <= 3:
                    assert r.states in best, reproducer(problem, seed=seed, mode=mode)
            else:
                assert r.status == "none"
            if best:
                assert r.status == "found" and r.states == min(best), \
                    reproducer(problem, seed=seed, mode=mode, oracle=best)
            seen[r.status] += 1
    assert seen["found"] >= 8 and seen["none"] >= 2, seen


def test_pairs_cut_candidates_that_fail_in_hindsight():
    p = revealing()
    messages: list = []
    r = find_pair(p, divulge="cover", max_states=3, progress=messages.append)
    assert r.status == "found" and _cuts(messages) >= 1
    assert "of streams cut for failing in hindsight" in r.message
    assert not verify_pair(p, r.plan, r.divulged, "cover")
    assert not hindsight_violations(p.with_(plan=r.plan), r.divulged)


def executed_problem(seed: int, k=None) -> Problem:
    """A random problem, perfect observer, scope executed, merged events, whose one
    stipulation is later(k, not only(w))."""
    p = random_problem(seed, world_vertices=4 + seed % 3, actions=("a", "b"),
                       observations=("x", "y"), branching=2, observer="perfect",
                       scope=EXECUTED, stipulations=1, disclosure="merge")
    w = random.Random(seed).choice(sorted(map(str, p.world.vertices)))
    bound = "" if k is None else f"{k}, "
    return p.with_(stipulations=(stip(f"later({bound}not only({w}))"),))


def _pairs_of(problem: Problem):
    """Every D and every solving P with at most three vertices (tests/test_pairs.py)."""
    from synth.model.solves import solves
    from synth.synthesis.pairs import sinks

    from .test_synthesis import _as_pgraph, _trimmed, all_small_d
    raw = all_small_d(problem)
    if raw is None:
        return None
    W = problem.world
    graphs: dict = {}
    for types, delta in raw:
        key = _trimmed(W, types, delta)
        graphs.setdefault(key, _as_pgraph(*key))
    ds = list(graphs.values())
    return ds, [g for g in ds if solves(W, problem.goal, g, sinks(g)).ok]


#: seeds of executed_problem with pairs (|D|, |P| ≤ 3) valid in the present tense and
#: not in hindsight (52, 73, 100, 254, 343, 375, 380 among them), and their neighbours
EXECUTED_SEEDS = list(range(40, 110)) + list(range(240, 260)) + list(range(340, 385))


@pytest.mark.parametrize("k", [None, 1])
def test_pairs_in_scope_executed_agree_with_enumeration(k):
    """Scope executed, modes cover and decoy (formerly refused): which hindsight estimates
    are checked depends on P.  Against every pair with |D|, |P| ≤ 3 (``verify_pair``,
    hindsight included), as the enumeration of tests/test_pairs.py."""
    from synth.inference.decoy import is_decoy
    seen = {"found": 0, "none": 0, "later bites": 0}
    for seed in EXECUTED_SEEDS:
        problem = executed_problem(seed, k)
        cands = _pairs_of(problem)
        if cands is None:
            continue
        ds, plans = cands
        for mode in ("cover", "decoy"):
            r = find_pair(problem, divulge=mode, max_states=3)
            best = oracle(problem, ds, plans, mode)
            kw = dict(seed=seed, mode=mode, k=k)
            if r.status == "found":
                assert not verify_pair(problem, r.plan, r.divulged, mode), reproducer(problem, **kw)
                assert not hindsight_violations(problem.with_(plan=r.plan), r.divulged)
                assert r.optimal and "verified in hindsight" in r.message
                if mode == "decoy":
                    assert is_decoy(problem.world, r.divulged, problem.goal)
                if r.plan_states <= 3:
                    assert r.states in best, reproducer(problem, **kw, got=r.states)
                    assert r.plan_states == best[r.states], reproducer(problem, **kw)
            else:
                assert r.status == "none" and r.within in (3, "any"), reproducer(problem, **kw)
            if best:
                assert r.status == "found" and r.states == min(best), \
                    reproducer(problem, **kw, oracle=best, got=r.states)
            seen[r.status] += 1
            present = present_tense(problem)
            seen["later bites"] += any(
                not verify_pair(present, P, D, mode) and verify_pair(problem, P, D, mode)
                for D in ds for P in plans)
    assert seen["found"] >= 20 and seen["none"] >= 20 and seen["later bites"] >= 5, seen


@pytest.mark.parametrize("k", [None, 0, 1, 2])
def test_the_tracker_judges_a_plan_as_check_does(k):
    """The derived world of find-pair (W ⊗ D ⊗ observer with hindsight maps): a plan
    inside D avoids its dead ends iff ``check`` (scope executed, the construction of
    hindsight.py) passes it, for every P, D with at most three vertices."""
    from synth.inference.decoy import inside_world
    from synth.inference.observers import check
    from synth.model.ops import inclusion_witness, product
    from synth.model.solves import solves
    from synth.synthesis.pairs import _observer_tracker, sinks
    seen = {"pass": 0, "fail": 0}
    for seed in EXECUTED_SEEDS[::4]:
        base = executed_problem(seed, k)
        extra = [t for t, needs in (("later(3, any(g0) -> only(g0))", "g0" in base.groups),
                                    ("not w2", "w2" in base.world.vertices)) if needs]
        problem = base.with_(stipulations=base.stipulations + tuple(map(stip, extra)))
        cands = _pairs_of(problem)
        if cands is None:
            continue
        ds, plans = cands
        W = problem.world
        for D in ds:
            G, goals = inside_world(W, D, problem.goal, **dict(zip(
                ("label", "bad"), _observer_tracker(problem, D))))
            for P in plans:
                if inclusion_witness(product(P, W), D) is not None:
                    continue            # P is not inside D
                sub = problem.with_(plan=P, terminal=sinks(P))
                avoids = solves(G, goals, P, sinks(P)).ok
                ok = check(sub, D, witnesses=False).ok
                first = all(s.formula.evaluate(frozenset(W.initial), problem.groups)
                            for s in problem.stipulations)
                assert avoids == ok or (avoids and not first), reproducer(sub, seed=seed, k=k)
                seen["pass" if ok else "fail"] += 1
    assert seen["pass"] >= 20 and seen["fail"] >= 20, seen


def delayed(m: int, k=None) -> Problem:
    """Two branches that look alike (h merges a and b; the steps between are shared
    names) until the m-th observation after the branch, where branch a emits ``x`` and
    branch b ``y``: taking a, the observer learns 2m − 1 images late that it was at a1."""
    types, edges = {"w0": "act", "g": "act"}, []
    for side, last in (("a", "x"), ("b", "y")):
        prev = "w0"
        for i in range(1, m + 1):
            o, n = f"{side}{i}", f"{side}{i}n"
            types[o], types[n] = "obs", "act"
            edges += [(prev, o, side if i == 1 else "go"), (o, n, "z")]
            prev = n
        edges[-1] = (f"{side}{m}", "g", last)
    del types[f"a{m}n"], types[f"b{m}n"]
    W = PGraph.build(types, ["w0"], edges)
    bound = "" if k is None else f"{k}, "
    return Problem(W, frozenset({"g"}), None, None, disclosure={"b": "a"}, scope=EXECUTED,
                   stipulations=(stip(f"later({bound}not only(a1))"),))


@pytest.mark.parametrize("m", [1, 2, 3])
@pytest.mark.parametrize("k", [None, 0, 1, 2, 3, 4, 5])
def test_a_late_reveal_counts_iff_within_k(m, k):
    """delayed(m): the plan through a fails later(k, not only(a1)) iff k ≥ 2m − 1, the
    images after a up to x (or no k),
    for ``check``, for the tracker's derived world, and for find-pair's choice of P."""
    from synth.inference.decoy import inside_world
    from synth.inference.observers import check
    from synth.model.solves import solves
    from synth.synthesis.pairs import _observer_tracker, sinks
    p = delayed(m, k)
    W = p.world
    side_a = PGraph.build({v: W.types[v] for v in W.vertices if not v.startswith("b")},
                          ["w0"], [(e.source, e.target, sorted(e.labels)) for e in W.edges
                                   if not (e.target.startswith("b") or e.source.startswith("b"))])
    fails = k is None or k >= 2 * m - 1
    sub = p.with_(plan=side_a, terminal=sinks(side_a))
    assert check(sub, W, witnesses=False).ok is not fails
    G, goals = inside_world(W, W, p.goal, **dict(zip(("label", "bad"),
                                                    _observer_tracker(p, W))))
    assert solves(G, goals, side_a, sinks(side_a)).ok is not fails
    r = find_pair(p, divulge="cover", max_states=3)
    assert r.status == "found" and not verify_pair(p, r.plan, r.divulged, "cover")
    if fails:
        assert "a" not in r.plan.events and "b" in r.plan.events


@settings(max_examples=15, deadline=None)
@given(seed=st.integers(0, 10_000), k=st.sampled_from([None, 1, 2]),
       mode=st.sampled_from(["cover", "decoy"]))
def test_relaxing_later_never_needs_a_larger_pair_in_scope_executed(seed, k, mode):
    p = executed_problem(seed, k)
    r = find_pair(p, divulge=mode, max_states=3)
    relaxed = find_pair(present_tense(p), divulge=mode, max_states=3)
    if relaxed.status == "none":
        assert r.status == "none"
    if r.status == "found":
        assert not verify_pair(p, r.plan, r.divulged, mode)
        assert relaxed.status == "found" and relaxed.states <= r.states


def test_pairs_in_scope_executed_search_another_plan_inside_D():
    """revealing() in scope executed: a D that takes b as well passes in hindsight only
    with a plan that takes b (a then x reveals w1 once x is seen)."""
    p = revealing().with_(scope=EXECUTED)
    for mode in ("cover", "decoy"):
        r = find_pair(p, divulge=mode, max_states=3)
        assert r.status == "found", mode
        assert not verify_pair(p, r.plan, r.divulged, mode)
        assert "b" in r.plan.events and "x" not in r.plan.events
    assert find_pair(p, divulge="plan", max_states=3).status in ("found", "none")


def test_pairs_in_scope_executed_the_smallest_plan_passes_in_hindsight():
    """The b branch of revealing() made longer: the smallest plan inside D (a x) passes
    in the present tense and fails in hindsight, so P is the longer b y c z."""
    W = PGraph.build({"w0": "act", "w1": "obs", "w2": "obs", "w3": "act", "w4": "act",
                      "w5": "obs"}, ["w0"],
                     [("w0", "w1", "a"), ("w0", "w2", "b"), ("w1", "w3", "x"),
                      ("w2", "w4", "y"), ("w4", "w5", "c"), ("w5", "w3", "z")])
    p = Problem(W, frozenset({"w3"}), None, None, disclosure={"b": "a"}, scope=EXECUTED,
                stipulations=(stip("later(not only(w1))"),))
    present = find_pair(present_tense(p), divulge="cover", max_states=3)
    assert present.status == "found" and present.plan.events == {"a", "x"}
    for encoding in ("sat", "cpsat"):
        r = find_pair(p, divulge="cover", max_states=3, encoding=encoding)
        assert r.status == "found" and r.plan.events == {"b", "y", "c", "z"}, encoding
        assert r.states == present.states and r.plan_states == 4   # b and c share a vertex
        assert not verify_pair(p, r.plan, r.divulged, "cover")


def test_the_tracker_steps_every_map_of_a_tag_and_keeps_the_least_age():
    """One step of the tracker on a tag holding many hindsight maps at once: maps whose
    estimate is one world state are dropped, maps past the largest bound too, every
    other map is advanced (only pairs with an x step survive, into (g, g)) one age
    older, and two maps that advance to the same map keep the younger age."""
    from synth.synthesis.pairs import _observer_tracker
    m = 24
    types = {"w0": "act", "g": "act", **{f"o{i}": "obs" for i in range(m)}}
    edges = [("w0", f"o{i}", f"a{i}") for i in range(m)]
    edges += [(f"o{i}", "g", "x" if i % 2 == 0 else "y") for i in range(m)]
    W = PGraph.build(types, ["w0"], edges)
    p = Problem(W, frozenset({"g"}), None, None, disclosure={f"a{i}": "a" for i in range(m)},
                scope=EXECUTED, stipulations=(stip("later(5, not g)"),))   # cap: ages < 6
    label, _ = _observer_tracker(p, W)
    pair = {i: (f"o{i}", f"o{i}") for i in range(m)}      # x survives at even i only

    def group(*entries):
        return frozenset((pair[i], frozenset(ws)) for i, ws in entries)

    groups, expected = {}, {}
    for i in range(0, m, 2):
        groups[group((i, {"s"}), (i + 1, {"s"}))] = 1         # one world state: dropped
        groups[group((i, {f"old{i}", "q"}), (i + 1, {"r"}))] = 5   # age 6: dropped
        young = group((i, {f"y{i}", "q"}), (i + 1, {"z"}))
        groups[young] = i % 4 + 1
        expected[frozenset({(("g", "g"), frozenset({f"y{i}", "q"}))})] = i % 4 + 2
    for i in range(0, m - 2, 4):                 # both advance to {(g, g): {c_i, q}}
        groups[group((i, {f"c{i}", "q"}), (i + 1, {"u"}))] = 1
        groups[group((i + 2, {f"c{i}", "q"}), (i + 3, {"v"}))] = 4
        expected[frozenset({(("g", "g"), frozenset({f"c{i}", "q"}))})] = 2
    expected[frozenset({(("g", "g"), frozenset({"g"}))})] = 0     # the new moment
    tag = (frozenset(pair.values()), frozenset(groups.items()))
    X2, groups2 = label(tag, "x")
    assert X2 == {("g", "g")}
    assert dict(groups2) == expected


def test_a_plan_that_leaves_out_only_failing_steps_is_strictly_inside():
    """Step 2's derived world: a step of D into a failing observer state leads to a sink
    of its own, so the plan a x, which leaves out only c (into the failing w3), counts
    as strictly inside D = W for the plan models' ``strict_inside``."""
    from synth.encodings.cpsat import CpSatEncoding
    from synth.encodings.instance import build_instance
    from synth.encodings.sat import SatEncoding
    from synth.inference.decoy import BOTTOM, inside_world
    from synth.synthesis.pairs import _observer_tracker
    W = PGraph.build({"w0": "act", "w1": "obs", "w3": "obs", "g": "act"}, ["w0"],
                     [("w0", "w1", "a"), ("w0", "w3", "c"), ("w1", "g", "x"), ("w3", "g", "x")])
    p = Problem(W, frozenset({"g"}), None, None, scope=EXECUTED,
                stipulations=(stip("later(1, not w3)"),))
    G, goals = inside_world(W, W, p.goal, **dict(zip(("label", "bad"),
                                                    _observer_tracker(p, W))))
    assert (BOTTOM, "obs", "bad") in G.vertices and (BOTTOM, "obs") not in G.vertices
    inst = build_instance(Problem(G, goals, None, None))
    for cls in (SatEncoding, CpSatEncoding):
        enc = cls(inst, 3, pair="plan", strict_inside=True)
        assert enc.solve(2) is False and enc.solve(3) is True, cls.__name__
        enc.close()
    r = find_pair(p, divulge="cover")
    assert (r.status, r.states, r.plan_states) == ("found", 2, 3)


def test_find_pair_cli_in_scope_executed(tmp_path):
    """Formerly exit 2; now an answer, with the bound of a none in 'within'."""
    path = tmp_path / "problem.json"
    obj = problem_to_json(revealing().with_(scope=EXECUTED, plan=None, terminal=None))
    path.write_text(json.dumps(obj))
    runner = CliRunner()
    for mode in ("cover", "decoy"):
        r = runner.invoke(app, ["find-pair", str(path), "--divulge", mode, "--json"])
        out = json.loads(r.stdout)
        assert r.exit_code == 0 and out["status"] == "found" and out["verified"], r.stderr
        r = runner.invoke(app, ["find-pair", str(path), "--divulge", mode, "--max-states", "1"])
        assert r.exit_code == 1 and "Traceback" not in r.stderr
        assert "within" in r.stdout and "at most 1 vertex" in r.stdout


@pytest.mark.parametrize("encoding", ["cpsat", "ilp"])
def test_block_excludes_exactly_the_same_D_in_every_encoding(encoding):
    """Solve, block by the used transitions, repeat: every encoding lists the same D's."""
    from synth.encodings.instance import build_instance, used_transitions
    from synth.encodings.registry import backend

    from .test_synthesis import _trimmed

    inst = build_instance(present_tense(revealing()))

    def listed(name):
        enc = backend(name).bounded(inst, 3)
        keys = []
        for n in (1, 2, 3):
            while enc.solve(n) is True:
                D = enc.decode()
                if enc.cut_unfounded(D):
                    continue
                types = tuple("act" if a else "obs" for a in D["act"])
                delta = {(d, inst.events[e]): d2 for (d, e), d2 in D["delta"].items()}
                keys.append(_trimmed(inst.world, types, delta))
                enc.block(D, used_transitions(inst.world_graph, D["delta"]))
        enc.close()
        return keys

    sat = listed("sat")
    assert len(sat) >= 3 and len(set(sat)) == len(sat)
    assert set(listed(encoding)) == set(sat)


# -- the exact cut in hindsight (gates.hindsight_estimate) -------------------------

class _Truth:
    """The Gates interface over Python booleans: literals are their own values."""

    const = staticmethod(bool)
    value_of = staticmethod(lambda x: x)
    neg = staticmethod(lambda x: not x)
    or_ = staticmethod(lambda lits: any(lits))
    and_ = staticmethod(lambda lits: all(lits))


def _streams_of(W, h, D_delta, w0, length):
    """Every (execution's world path, D path, stream) of W ⊗ D with at most ``length``
    events, by brute force (D_delta: (d, e) -> d2, vertex 0 initial)."""
    out, todo = [], [((w0,), (0,), ())]
    while todo:
        ws, ds, x = todo.pop()
        out.append((ws, ds, x))
        if len(x) == length:
            continue
        for e in sorted(W.labels_at(ws[-1])):
            d2 = D_delta.get((ds[-1], e))
            if d2 is not None:
                todo.append((ws + (W.succ(ws[-1], e)[0],), ds + (d2,), x + (h(e),)))
    return out


def _everything(W, events, n):
    """A D-less walk: every event from one vertex to itself (so W alone moves)."""
    return {(0, e): 0 for e in events}


def test_the_hindsight_estimate_is_the_definition_on_every_small_D():
    """For concrete D's, the literals of ``hindsight_estimate`` evaluate to H(u, u·v) of
    MODEL §3.1 (from every execution, by brute force), and to the estimate that
    ``hindsight_violations`` reports for a violated pair."""
    from synth.encodings.gates import hindsight_estimate
    from synth.encodings.instance import build_instance

    from .test_synthesis import all_small_d

    compared = nonempty = reported = 0
    for seed in range(12):
        p = later_problem(seed, 4 + seed % 3, 2)
        inst = build_instance(present_tense(p))
        W, events = p.world, inst.events
        cands = all_small_d(p, 3) or all_small_d(p, 2) or []
        for types, delta in cands[:: max(1, len(cands) // 25)]:
            runs = _streams_of(W, p.h, delta, inst.w0, 4)
            world_runs = _streams_of(W, p.h, _everything(W, events, len(types)), inst.w0, 4)

            def world_reach(prefix):
                return {ws[-1] for ws, _, x in world_runs if x == prefix}
            streams = {x for _, _, x in runs}

            def layer(prefix):
                # as in the encodings: a literal for every pair whose world vertex W
                # reaches with the stream, true iff W ⊗ D reaches the pair
                wanted = {w: False for w in world_reach(prefix)}
                out = {(w, d): False for w in wanted for d in range(len(types))}
                out.update({(ws[-1], ds[-1]): True for ws, ds, x in runs if x == prefix})
                return out

            def edge(d, e, d2):
                return delta.get((d, events[e])) == d2

            for x in sorted(streams, key=lambda s: (len(s), s)):
                for m in range(len(x) + 1):
                    H, active = hindsight_estimate(_Truth, inst, layer, edge, len(types),
                                                   x[:m], x)
                    want = {ws[m] for ws, _, y in runs if y == x}
                    assert {w for w, v in H.items() if v} == want and active == bool(want)
                    compared += 1
                    nonempty += bool(want)
            D = PGraph.build({f"d{i}": t for i, t in enumerate(types)}, ["d0"],
                             [(f"d{d}", f"d{d2}", e) for (d, e), d2 in delta.items()])
            for v in hindsight_violations(p, D):
                if len(v.stream) <= 4:
                    H, _ = hindsight_estimate(_Truth, inst, layer, edge, len(types),
                                              v.earlier_stream, v.stream)
                    assert {w for w, val in H.items() if val} == set(v.estimate)
                    reported += 1
    assert compared >= 500 and nonempty >= 200 and reported >= 5, (compared, nonempty, reported)


def _three_options() -> Problem:
    """h merges a, b and c; w1 emits x, w2 x or y, w5 only y; P takes a x.  On the
    stream a·x the hindsight estimate drops w5, so not only({w1, w2}), true of every
    present estimate of the D taking a, b and c, fails on H(a, a·x)."""
    W = PGraph.build({"w0": "act", "w1": "obs", "w2": "obs", "w5": "obs", "w3": "act",
                      "w4": "act"}, ["w0"],
                     [("w0", "w1", "a"), ("w0", "w2", "b"), ("w0", "w5", "c"),
                      ("w1", "w3", "x"), ("w2", "w3", "x"), ("w2", "w4", "y"),
                      ("w5", "w4", "y")])
    P = PGraph.build({"p0": "act", "p1": "obs", "p2": "act"}, ["p0"],
                     [("p0", "p1", "a"), ("p1", "p2", "x")])
    return Problem(W, frozenset({"w3", "w4"}), P, frozenset({"p2"}),
                   disclosure={"b": "a", "c": "a"},
                   stipulations=(stip("later(not only(w1))"), stip("not only({w1, w2})")))


@pytest.mark.parametrize("encoding", ["sat", "cpsat", "ilp"])
def test_a_cut_in_hindsight_constrains_its_own_stipulation_once(encoding):
    from synth.encodings.instance import build_instance
    from synth.encodings.registry import backend

    p = _three_options()
    inst = build_instance(present_tense(p))
    enc = backend(encoding).bounded(inst, 4)
    before = enc.size
    enc.add_hindsight(0, ("a",), ("a", "x"))
    once = enc.size
    enc.add_hindsight(0, ("a",), ("a", "x"))
    assert enc.size == once != before                 # the same pair adds nothing twice
    assert [k for k in enc.selectors if k[1] and k[1][0] == "hindsight"] == \
        [(0, ("hindsight", ("a",), ("a", "x")))]      # the other stipulation is not cut
    assert enc.solve(None) is True                    # D = a, b, c passes both
    enc.close()
    r = find_divulged(p, max_states=4, encoding=encoding)
    assert r.status == "found" and not hindsight_violations(p, r.divulged)
    assert verify(p, r.divulged).ok


def test_cuts_in_hindsight_keep_the_problem_numbering_in_explanations():
    """The stipulation in hindsight second: the trials of the explanation switch
    stipulations off by their index in the problem, and so must its cuts (the size
    search alone, node budget 0, as in every test of the cuts here)."""
    base = revealing()
    p = base.with_(stipulations=(stip("not all({w1, w2, w3})"),) + base.stipulations)
    messages: list = []
    r = find_divulged(p, max_states=2, progress=messages.append, node_budget=0)
    assert (r.status, r.within) == ("none", 2) and _cuts(messages) >= 1
    assert {x["stipulation"] for x in r.explanation} == {"later(not only(w1))"}
    assert any("earlier_stream" in x for x in r.explanation)


def test_a_trial_of_the_explanation_cuts_a_new_pair_under_its_own_stipulation():
    """The trial with the stipulation in hindsight alone (second in the problem) meets a
    candidate that fails on a pair the main search never cut: its cut must sit under
    that stipulation's selector, or the trial keeps meeting the same candidate.
    (random_problem(271, world_vertices=6, disclosure="merge", branching=3) with
    these stipulations, found by searching for such a trial.)"""
    doc = {"world": {"vertices": {"w0": "obs", "w1": "act", "w2": "act", "w3": "obs",
                                  "w4": "act", "w5": "obs"},
                     "initial": ["w0"],
                     "edges": [["w0", "w1", "x"], ["w0", "w2", "y"], ["w2", "w3", "a"],
                               ["w2", "w5", "b"], ["w3", "w4", "x"], ["w3", "w2", "y"],
                               ["w5", "w1", "x"]]},
           "goal": ["w3"],
           "plan": {"vertices": {"p_w0": "obs", "p_w1": "act", "p_w2": "act"},
                    "initial": ["p_w0"],
                    "edges": [["p_w0", "p_w1", "x"], ["p_w0", "p_w2", "y"]]},
           "terminal": ["p_w1", "p_w2"], "disclosure": {"x": "h0", "y": "h0"},
           "observer": "perfect", "scope": "divulged",
           "stipulations": ["not only({w1, w3})", "later(not only(w2))"]}
    p = problem_from_json(doc)
    messages: list = []
    r = find_divulged(p, max_states=3, timeout=20, progress=messages.append, node_budget=0)
    assert (r.status, r.within) == ("none", 3)
    trial_cuts = [m for m in messages if m.startswith("n≤3") and "in hindsight;" in m]
    assert trial_cuts and "2 hindsight cuts" in trial_cuts[-1]
    assert r.explanation == (
        {"stipulation": "later(not only(w2))", "earlier_stream": ["h0"], "stream": ["h0", "b"]},
        {"stipulation": "later(not only(w2))", "earlier_stream": ["h0"], "stream": ["h0", "a"]})


def test_convexity_is_the_brute_force_one():
    """``is_convex`` (one SAT call) against every E₁ ⊆ E₂ ⊆ E₃ (E₁ ≠ ∅) of the world
    vertices, on the random formulas of random_problem; and up(χ) ("some non-empty
    subset satisfies χ") is implied by χ and increasing."""
    from itertools import combinations
    from synth.model.formula import predicate
    from synth.synthesis.delayed import Upward, is_convex
    seen = {True: 0, False: 0}
    for seed in range(60):
        p = random_problem(seed, world_vertices=4 + seed % 3, stipulations=2)
        V = sorted(map(str, p.world.vertices))
        subsets = [frozenset(c) for n in range(len(V) + 1) for c in combinations(V, n)]
        for s in p.stipulations:
            holds = predicate(s.formula, p.groups)
            truth = {E: holds(E) for E in subsets}
            convex = not any(truth[E1] and not truth[E2] and truth[E3]
                             for E3 in subsets for E2 in subsets if E2 <= E3
                             for E1 in subsets if E1 and E1 <= E2)
            assert is_convex(s.formula, V, p.groups) is convex, (seed, s.text)
            seen[convex] += 1
            up = Upward(s.formula, p.groups)
            ups = {E: up(E) for E in subsets if E}
            assert all(ups[E] for E in ups if truth[E]), (seed, s.text)
            assert all(ups[F] for E in ups for F in ups if ups[E] and E <= F), (seed, s.text)
    assert seen[True] >= 20 and seen[False] >= 10, seen
