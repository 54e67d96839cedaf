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
from synth.files.io import problem_to_json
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
    return sum("fails a stipulation in hindsight" in m for m in messages)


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

def test_bounded_answers_agree_with_enumeration():
    seen = {"found": 0, "none": 0, "cuts": 0, "none after cuts": 0}
    for case in CASES:
        p = later_problem(*case)
        messages: list = []
        r = find_divulged(p, max_states=3, progress=messages.append)
        b = exhaustive_divulged(p, max_states=3)
        assert (r.status, r.states) == (b.status, b.states), reproducer(p, case=case)
        if r.status == "found":
            _check_found(p, r)
            assert r.optimal and "verified in hindsight" in r.message
        elif _cuts(messages):
            # the cuts are not switched off with the stipulations: no explanation, and
            # no claim that cover and strictness alone rule D out
            assert r.explanation == () and NO_STIPULATION not in r.message
            seen["none after cuts"] += 1
        seen[r.status] += 1
        seen["cuts"] += _cuts(messages) > 0
    assert seen["found"] >= 15 and seen["none"] >= 20 and seen["cuts"] >= 2, seen
    assert seen["none after cuts"] >= 1, seen


def test_any_size_answers_agree_with_enumeration():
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
            assert r.status == "none" and r.within in ("any", DEFAULT_HINDSIGHT_STATES)
        if r.status == "found":
            _check_found(p, r)


def test_a_game_D_failing_in_hindsight_leaves_a_bounded_search():
    p = revealing()
    present = find_divulged(present_tense(p))
    assert present.status == "found"
    r = find_divulged(p)
    assert (r.status, r.within) == ("none", DEFAULT_HINDSIGHT_STATES)
    assert "fails in hindsight" in r.message and "at most 12 vertices" in r.message
    assert exhaustive_divulged(p, max_states=3).status == "none"
    assert find_divulged(p, max_states=2).within == 2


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


def test_certify_is_refused_with_later():
    with pytest.raises(InputError, match="hindsight"):
        find_divulged(revealing(), certify=True)


def test_cli(tmp_path):
    path = tmp_path / "problem.json"
    path.write_text(json.dumps(problem_to_json(revealing())))
    runner = CliRunner()
    r = runner.invoke(app, ["find-divulged", str(path), "--json"])
    out = json.loads(r.stdout)
    assert r.exit_code == 1 and (out["status"], out["within"]) == ("none", 12)
    r = runner.invoke(app, ["find-divulged", str(path), "--certify"])
    assert r.exit_code == 2 and "--certify" in r.stderr and "Traceback" not in r.stderr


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
    assert r.status == "found" and _cuts(messages) >= 1 and "excluded" in r.message
    assert not verify_pair(p, r.plan, r.divulged, "cover")
    assert not hindsight_violations(p.with_(plan=r.plan), r.divulged)


def test_pairs_refuse_later_in_scope_executed():
    p = revealing().with_(scope=EXECUTED)
    with pytest.raises(InputError, match="hindsight"):
        find_pair(p, divulge="cover")
    assert find_pair(p, divulge="plan", max_states=3).status in ("found", "none")


@pytest.mark.parametrize("encoding", ["cpsat", "ilp"])
def test_block_excludes_exactly_the_same_D_in_every_encoding(encoding):
    """Solve, block by the used transitions, repeat: every encoding lists the same D's."""
    from synth.encodings.instance import build_instance, used_transitions
    from synth.synthesis.divulged import _encoding_class

    from .test_synthesis import _trimmed

    inst = build_instance(present_tense(revealing()))

    def listed(name):
        enc = _encoding_class(name)(inst, 3)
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
