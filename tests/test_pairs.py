"""find_pair (MODEL §4.3) against exhaustive enumeration of plans and divulged plans.

The oracle enumerates every typed, state-determined P and D with at most three
vertices over W's events (the candidates of ``test_synthesis.all_small_d``),
keeps the P that solve the problem (``synth.model.solves``) and judges each
pair by ``verify_pair`` (``solves``, ``verify``, ``is_decoy``: the §2–§4
algorithms, no encoding).  find_pair's D is the smallest of any size within
its bound, its P the smallest for that D, so:

- when the oracle finds a pair, find_pair finds one, with |D| no larger;
- when find_pair's pair has |D| ≤ 3 and |P| ≤ 3, the oracle has a pair with
  that |D|, and no P smaller than find_pair's works with its D;
- every found pair is valid, a plan-mode answer is a cover-mode answer with
  ``allow_equal``, and a decoy answer passes the closure test.
"""

from __future__ import annotations

from collections import Counter
from functools import lru_cache

import pytest

from synth.bench.generators import pair_problem
from synth.files.io import load_problem
from synth.inference.decoy import is_decoy
from synth.model.solves import solves
from synth.synthesis.pairs import find_pair, sinks, verify_pair

from .conftest import WHEELCHAIR
from .test_synthesis import _as_pgraph, _trimmed, all_small_d, reproducer

MODES = ("cover", "plan", "decoy")


def small_pairs(problem):
    """(every D, the D that solve the problem as plans), all with at most three vertices,
    trimmed to the part W uses; "solve" follows the problem's concept (MODEL §2.1).
    None when there are too many candidates."""
    raw = all_small_d(problem)
    if raw is None:
        return None
    W, graphs = problem.world, {}
    for types, delta in raw:
        key = _trimmed(W, types, delta)
        graphs.setdefault(key, _as_pgraph(*key))
    ds = list(graphs.values())
    return ds, [g for g in ds if solves(W, problem.goal, g, sinks(g), problem.solution).ok]


@lru_cache(maxsize=None)
def candidates(seed: int, observer: str, scope: str):
    problem = pair_problem(seed, observer, scope)
    return problem, small_pairs(problem)


def oracle(problem, ds, plans, mode):
    """{|D|: smallest |P|} over valid pairs, from every (P, D) with ≤ 3 vertices each."""
    best: dict = {}
    for D in ds:
        for P in plans:
            if mode == "plan" and P is not D:
                continue
            if not verify_pair(problem, P, D, mode):
                n = len(D.vertices)
                best[n] = min(best.get(n, 99), len(P.vertices))
    return best


@pytest.mark.parametrize("scope", ["divulged", "executed"])
@pytest.mark.parametrize("observer", ["perfect", "world"])
def test_pairs_agree_with_enumeration(observer, scope):
    seen: Counter = Counter()
    for seed in range(40):
        problem, cands = candidates(seed, observer, scope)
        if cands is None:
            continue
        ds, plans = cands
        for mode in MODES:
            kw = dict(seed=seed, mode=mode)
            r = find_pair(problem, divulge=mode, max_states=3)
            best = oracle(problem, ds, plans, mode)
            if r.status == "found":
                assert not verify_pair(problem, r.plan, r.divulged, mode), reproducer(problem, **kw)
                assert r.optimal
                if mode == "decoy":
                    assert is_decoy(problem.world, r.divulged, problem.goal)
                if mode == "plan":
                    assert not verify_pair(problem, r.plan, r.divulged, "cover", allow_equal=True)
                if r.plan_states <= 3:
                    assert r.states in best, reproducer(problem, **kw, got=r.states)
                # no smaller P works with this D (every candidate P of ≤ 3 vertices)
                for P in plans:
                    if len(P.vertices) < r.plan_states and (mode != "plan"):
                        assert verify_pair(problem, P, r.divulged, mode), \
                            reproducer(problem, **kw, smaller=len(P.vertices))
                seen["found"] += 1
            else:
                assert r.status == "none", reproducer(problem, **kw)
                seen["none"] += 1
            if best:
                assert r.status == "found" and r.states <= min(best), \
                    reproducer(problem, **kw, oracle=best, got=r.states)
                seen["oracle"] += 1
    assert seen["found"] >= 15 and seen["none"] >= 5 and seen["oracle"] >= 10, seen


def test_plan_answers_are_cover_answers_with_allow_equal():
    checked = 0
    for seed in range(40):
        problem = pair_problem(seed, "perfect", "divulged")
        r = find_pair(problem, divulge="plan", max_states=4)
        if r.status != "found":
            continue
        assert not verify_pair(problem, r.plan, r.plan, "cover", allow_equal=True)
        c = find_pair(problem, divulge="cover", allow_equal=True, max_states=4)
        assert c.status == "found" and c.states <= r.states
        checked += 1
    assert checked >= 10, checked


@pytest.mark.parametrize("mode", MODES)
def test_sat_and_cpsat_pairs_agree(mode):
    compared = 0
    for seed in range(60, 80):
        for observer, scope in (("perfect", "divulged"), ("world", "executed"),
                                ("perfect", "executed")):
            problem = pair_problem(seed, observer, scope)
            a = find_pair(problem, divulge=mode, max_states=3)
            b = find_pair(problem, divulge=mode, max_states=3, encoding="cpsat")
            assert (a.status, a.states, a.plan_states) == (b.status, b.states, b.plan_states), \
                reproducer(problem, seed=seed, mode=mode)
            compared += a.status == "found"
    assert compared >= 10, compared


def test_decoy_divulged_agrees_with_enumeration():
    """find-divulged --decoy: the smallest D that is a decoy cover, against all D ≤ 3."""
    from synth.synthesis.divulged import find_divulged

    from .test_synthesis import tiny_problem
    seen: Counter = Counter()
    for seed in range(120):
        problem = tiny_problem(seed, "perfect", ("divulged", "executed")[seed % 2])
        raw = all_small_d(problem)
        if raw is None:
            continue
        W = problem.world
        sizes = set()
        for types, delta in raw:
            D = _as_pgraph(*_trimmed(W, types, delta))
            from synth.inference.verify import verify
            if verify(problem, D).ok and is_decoy(W, D, problem.goal):
                sizes.add(len(D.vertices))
        for encoding in ("sat", "cpsat"):
            r = find_divulged(problem, decoy=True, max_states=3, encoding=encoding)
            if sizes:
                assert r.status == "found" and r.states == min(sizes), reproducer(problem, seed=seed)
                assert is_decoy(W, r.divulged, problem.goal)
                seen["found"] += 1
            else:
                assert r.status == "none", reproducer(problem, seed=seed)
                seen["none"] += 1
    assert seen["found"] >= 10 and seen["none"] >= 10, seen


@pytest.mark.parametrize("name", ["problem-pair.json", "problem-pair-quiet-yard.json"])
def test_wheelchair_without_a_plan(name):
    """examples/wheelchair: find-pair answers found in every mode, verified; the plan
    found consults no sensor (no check_M, check_S), so it can be published as is."""
    problem = load_problem(WHEELCHAIR / name)
    assert problem.plan is None
    sizes = {}
    for mode in MODES:
        r = find_pair(problem, divulge=mode)
        assert r.status == "found" and r.optimal, (name, mode)
        assert not verify_pair(problem, r.plan, r.divulged, mode)
        assert not {"check_M", "check_S"} & r.plan.events
        sizes[mode] = r.states
    assert sizes["cover"] < sizes["plan"]


@pytest.mark.parametrize("observer", ["perfect", "world"])
def test_certified_pairs(observer):
    """--certify: every unsat step of a pair answer carries a checked DRAT proof, and the
    answer is the same as without it."""
    from synth.errors import InputError
    seen = Counter()
    for seed in range(10):
        problem = pair_problem(seed, observer, "divulged")
        for mode in MODES:
            plain = find_pair(problem, divulge=mode, max_states=3)
            r = find_pair(problem, divulge=mode, max_states=3, certify=True)
            assert (r.status, r.states, r.plan_states) == \
                (plain.status, plain.states, plain.plan_states), (seed, mode)
            assert plain.certified is None and r.to_json()["certified"] == r.certified
            unsat = [s for s in r.steps if s.get("result") == "unsat"]
            assert all(s["certificate"]["checked"] for s in unsat), (seed, mode)
            # a none of the plan closure (Algorithm 1) or of the pair game is no SAT call
            game_none = r.status == "none" and (
                "closure is empty" in r.message
                or any(s.get("step") == "any size" and s.get("result") == "none"
                       for s in r.steps))
            assert r.certified is (not game_none), (seed, mode, r.message)
            seen[bool(unsat)] += 1
    assert seen[True] > 0
    with pytest.raises(InputError, match="sat encoding"):
        find_pair(pair_problem(0, observer, "divulged"), encoding="cpsat", certify=True)


def test_find_pair_certify_on_the_command_line(wheelchair):
    import json
    from typer.testing import CliRunner
    from synth.cli import app
    r = CliRunner().invoke(app, ["find-pair", str(wheelchair / "problem-pair.json"),
                                 "--certify", "--json"])
    out = json.loads(r.stdout)
    assert r.exit_code == 0 and out["certified"] is True and out["status"] == "found"
    assert all("certificate" in s for s in out["steps"] if s.get("result") == "unsat")
    r = CliRunner().invoke(app, ["find-pair", str(wheelchair / "problem-pair.json"),
                                 "--certify", "--encoding", "cpsat"])
    assert r.exit_code == 2 and "--certify" in r.stderr
