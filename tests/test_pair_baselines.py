"""The solver-free pair baselines (MODEL §4.3) against enumeration and against find_pair.

Oracles, none sharing code with ``synth.synthesis.pair_baselines``:

- every typed, state-determined graph with at most three vertices over W's
  events (``test_synthesis.all_small_d``), reduced to the part L(W) uses and
  judged by ``solves``: exactly the plans ``small_plans`` generates;
- every pair (P, D) of those graphs judged by ``verify_pair`` (``solves``,
  ``verify``, ``is_decoy``): the smallest D the enumeration baseline can find
  with k = 3 and at most three D vertices, and the smallest D for the policy
  plan;
- ``find_pair`` (optimal): no baseline's D is smaller, and find_pair answers
  whenever a baseline does.
"""

from __future__ import annotations

import itertools
from collections import Counter

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from synth.bench.families import home_problem
from synth.bench.generators import pair_problem, random_problem
from synth.errors import InputError
from synth.inference.decoy import is_decoy
from synth.model.closure import closure
from synth.model.minimise import minimise
from synth.model.ops import compare, product
from synth.model.pgraph import ACT, OBS, PGraph
from synth.model.problem import Problem
from synth.model.solves import solves
from synth.synthesis.pair_baselines import (BASELINES, enumerate_pair, policy_pair,
                                            policy_plan, small_plans)
from synth.synthesis.pairs import find_pair, sinks, verify_pair

from .test_pairs import candidates
from .test_synthesis import _as_pgraph, _trimmed, reproducer

MODES = ("cover", "plan", "decoy")


def key(W, P: PGraph):
    """The canonical form (``_trimmed``) of a plan on vertices p0, p1, …"""
    index = {v: int(str(v)[1:]) for v in P.vertices}
    types = tuple(P.types[v] for v in sorted(P.vertices, key=index.get))
    delta = {(index[e.source], x): index[e.target] for e in P.edges for x in e.labels}
    return _trimmed(W, types, delta)


def one_action(P: PGraph) -> bool:
    return all(len(P.out(v)) <= 1 for v in P.vertices if P.types[v] == ACT)


# ------------------------------------------------------------------ the plans


@pytest.mark.parametrize("only_one", [False, True])
def test_small_plans_are_every_solving_plan_of_three_vertices(only_one):
    seen = Counter()
    for seed in range(40):
        problem, cands = candidates(seed, "perfect", "divulged")
        if cands is None:
            continue
        W = problem.world
        expected = {key(W, P) for P in cands[1] if not only_one or one_action(P)}
        got = [key(W, P) for P in small_plans(problem, 3, one_action=only_one)]
        assert len(got) == len(set(got)), reproducer(problem, seed=seed)   # each once
        assert set(got) == expected, reproducer(problem, seed=seed)
        sizes = [len(k[0]) for k in got]
        assert sizes == sorted(sizes)
        seen["plans"] += len(got)
        seen["problems with a plan"] += bool(got)
        seen["several actions"] += any(not one_action(P) for P in cands[1])
    assert seen["problems with a plan"] >= 10 and seen["plans"] >= 30, seen
    assert seen["several actions"] >= 3, seen


def one_action_plans(problem: Problem, k: int) -> set:
    """The canonical forms of every plan with at most ``k`` vertices, at most one action
    at each ``act`` vertex, that solves the problem: by enumeration of every choice."""
    W = problem.world
    acts = sorted(W.events & W.actions)
    obss = sorted(W.events & W.observations)
    found: set = set()
    for n in range(1, k + 1):
        for rest in itertools.product((ACT, OBS), repeat=n - 1):
            types = (W.initial_type,) + rest
            slots = []
            for d, t in enumerate(types):
                targets = [j for j in range(n) if types[j] != t]
                if t == ACT:
                    slots.append([None] + [((d, a), j) for a in acts for j in targets])
                else:
                    slots += [[None] + [((d, e), j) for j in targets] for e in obss]
            for pick in itertools.product(*slots):
                form = _trimmed(W, types, dict(x for x in pick if x is not None))
                if form not in found:
                    g = _as_pgraph(*form)
                    if solves(W, problem.goal, g, sinks(g)).ok:
                        found.add(form)
    return found


def test_small_plans_with_one_action_are_every_such_plan_of_four_vertices():
    """Four vertices, one action per ``act`` vertex: against enumeration.  (Random
    problem 1 has a plan that stops at a goal ``act`` vertex before its other
    decisions are made: the search must go on past it.)"""
    seen = Counter()
    for seed in range(12):
        problem = random_problem(seed, world_vertices=5, branching=2)
        W = problem.world
        got = [key(W, P) for P in small_plans(problem, 4, one_action=True)]
        assert len(got) == len(set(got)), reproducer(problem, seed=seed)
        assert set(got) == one_action_plans(problem, 4), reproducer(problem, seed=seed)
        seen["plans"] += len(got)
        seen["four vertices"] += sum(len(k[0]) == 4 for k in got)
    assert seen["plans"] >= 10 and seen["four vertices"] >= 2, seen


def test_small_plans_respects_k_and_solves():
    problem = home_problem(2, 2)
    plans = list(small_plans(problem, 5, one_action=True))
    assert plans and all(len(P.vertices) <= 5 for P in plans)
    assert all(solves(problem.world, problem.goal, P, sinks(P)).ok for P in plans)
    assert list(small_plans(problem, 4, one_action=True)) == []


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 10 ** 6), st.integers(3, 12))
def test_policy_plan_solves_iff_the_closure_is_solvable(seed, n):
    problem = random_problem(seed, world_vertices=n, actions=("a", "b", "c"))
    W = problem.world
    c = closure(W, problem.goal)
    P = policy_plan(problem)
    if not c.solvable:
        assert P is None
        return
    assert solves(W, problem.goal, P, sinks(P)).ok
    # a sub-graph of W on green vertices, one action (π's) at each non-goal act vertex
    assert set(P.vertices) <= set(c.green)
    for e in P.edges:
        assert e.target in {t for x in e.labels for t in W.succ(e.source, x)}
    for v in P.vertices:
        if v in problem.goal:
            assert not P.out(v)
        elif P.types[v] == ACT:
            assert set(P.out(v)) == {c.policy[v]}
        else:
            assert set(P.out(v)) == set(W.labels_at(v))


# ------------------------------------------------------------------ the pairs


def smallest_d(problem, ds, P, mode, allow_equal=False):
    """The fewest vertices of a D with ≤ 3 vertices that makes (P, D) valid (mode plan:
    D = P, so P's minimal size if its stipulations hold)."""
    if mode == "plan":
        m = minimise(P)
        ok = not verify_pair(problem, m, m, mode) and len(m.vertices) <= 3
        return len(m.vertices) if ok else None
    return min((len(D.vertices) for D in ds
                if not verify_pair(problem, P, D, mode, allow_equal)), default=None)


def check_pair(problem, r, mode, allow_equal=False):
    """A found pair is valid, judged again here."""
    assert r.verified and not verify_pair(problem, r.plan, r.divulged, mode, allow_equal)
    assert (r.states, r.plan_states) == (len(r.divulged.vertices), len(r.plan.vertices))
    if mode == "decoy":
        assert is_decoy(problem.world, r.divulged, problem.goal)
    if mode == "plan":
        assert compare(r.plan, r.divulged).relation == "equal"


@pytest.mark.parametrize("observer,scope", [("perfect", "divulged"), ("world", "executed"),
                                            ("perfect", "executed")])
def test_baselines_against_enumeration_of_pairs(observer, scope):
    seen = Counter()
    for seed in range(40):
        problem, cands = candidates(seed, observer, scope)
        if cands is None:
            continue
        ds, plans = cands
        for mode in MODES:
            kw = dict(seed=seed, mode=mode)
            best = min((n for P in plans for n in [smallest_d(problem, ds, P, mode)]
                        if n is not None), default=None)
            e = enumerate_pair(problem, divulge=mode, max_states=3)
            assert e.encoding == "baseline-enumerate"
            if best is None:
                assert e.status in ("unknown", "none"), reproducer(problem, **kw)
                seen["no pair"] += 1
            else:
                assert e.status == "found" and e.states == best, \
                    reproducer(problem, **kw, oracle=best, got=e.states)
                check_pair(problem, e, mode)
                seen["enumerate"] += 1
            p = policy_pair(problem, divulge=mode, max_states=3)
            P = policy_plan(problem)
            if P is None:
                assert p.status == "none" and p.within == "any"
                continue
            want = smallest_d(problem, ds, P, mode)
            assert p.optimal is False
            if want is None:
                assert p.status == "unknown", reproducer(problem, **kw)
            else:
                assert p.status == "found" and p.states == want, \
                    reproducer(problem, **kw, oracle=want, got=p.states)
                check_pair(problem, p, mode)
                assert compare(product(p.plan, problem.world),
                               product(P, problem.world)).relation == "equal"
                seen["policy"] += 1
    assert seen["enumerate"] >= 10 and seen["policy"] >= 10 and seen["no pair"] >= 5, seen


def compared_problem(seed: int):
    return random_problem(seed, world_vertices=4 + seed % 4, actions=("a", "b", "c")[:2 + seed % 2],
                          observer=("perfect", "world")[seed % 2],
                          scope=("divulged", "executed")[(seed // 2) % 2],
                          stipulations=1 + (seed // 3) % 2,
                          disclosure="merge" if seed % 4 == 3 else "identity")


@pytest.mark.parametrize("mode", MODES)
def test_find_pair_is_never_worse_than_a_baseline(mode):
    seen = Counter()
    for seed in range(60):
        problem = compared_problem(seed)
        fp = find_pair(problem, divulge=mode, max_states=4)
        assert fp.status in ("found", "none")
        for r in (policy_pair(problem, divulge=mode, max_states=4),
                  enumerate_pair(problem, divulge=mode, max_states=4)):
            assert r.encoding in BASELINES and r.mode == mode
            if r.status == "found":
                check_pair(problem, r, mode)
                assert fp.status == "found" and fp.states <= r.states, \
                    reproducer(problem, seed=seed, mode=mode, baseline=r.encoding)
                seen[r.encoding] += 1
            seen["only find_pair"] += fp.status == "found" and r.status != "found"
            if r.optimal:
                assert r.encoding == "baseline-enumerate"
                assert r.states == fp.states and r.plan_states <= fp.plan_states, \
                    reproducer(problem, seed=seed, mode=mode)
                seen["optimal"] += 1
            if r.status == "none":
                assert fp.status == "none" and r.within == fp.within == "any"
                seen["none"] += 1
    assert seen["baseline-policy"] >= 8 and seen["baseline-enumerate"] >= 8, seen
    assert seen["only find_pair"] >= 1 and seen["none"] >= 4, seen
    if mode == "plan":
        assert seen["optimal"] >= 8, seen


def test_allow_equal_admits_the_one_vertex_d():
    from synth.model.formula import parse
    from synth.model.problem import Stipulation
    W = PGraph.build({"s": ACT, "o": OBS, "g": ACT}, ["s"], [("s", "o", "go"), ("o", "g", "ok")])
    problem = Problem(W, frozenset({"s", "g"}),
                      stipulations=(Stipulation("true", parse("true")),))
    r = enumerate_pair(problem, allow_equal=True)
    assert (r.status, r.states, r.plan_states, r.optimal) == ("found", 1, 1, True)
    assert r.message == "the smallest pair: D has one vertex, the fewest any D can have"
    check_pair(problem, r, "cover", allow_equal=True)
    s = enumerate_pair(problem)
    assert (s.status, s.states, s.optimal) == ("found", 2, True)
    assert s.message == ("the smallest pair: no D has fewer than 2 vertices, and every "
                         "smaller plan was tried")


def test_allow_equal_proves_a_two_vertex_d_optimal_past_the_one_vertex_plan():
    """With --allow-equal a D of one vertex is possible only for the plan of one vertex
    (it divulges only the empty execution), which is tried first: a D of two is then
    the smallest, as find_pair proves too."""
    from synth.model.formula import parse
    from synth.model.problem import Stipulation
    W = PGraph.build({"s": ACT, "o": OBS, "g": ACT}, ["s"], [("s", "o", "go"), ("o", "g", "ok")])
    problem = Problem(W, frozenset({"g"}), stipulations=(Stipulation("true", parse("true")),))
    r = enumerate_pair(problem, allow_equal=True)
    assert (r.status, r.states, r.plan_states, r.optimal) == ("found", 2, 3, True)
    assert r.message == ("the smallest pair: no D has fewer than 2 vertices but for the "
                         "one-vertex plan, tried first (one vertex divulges only the empty "
                         "execution), and every smaller plan was tried")
    check_pair(problem, r, "cover", allow_equal=True)
    f = find_pair(problem, allow_equal=True)
    assert (f.status, f.states, f.plan_states, f.optimal) == ("found", 2, 3, True)
    # a plan of two vertices: its D has two as well
    W2 = PGraph.build({"s": ACT, "g": OBS}, ["s"], [("s", "g", "go")])
    two = Problem(W2, frozenset({"g"}), stipulations=problem.stipulations)
    r = enumerate_pair(two, allow_equal=True)
    assert (r.status, r.states, r.plan_states, r.optimal) == ("found", 2, 2, True)


def test_unsolvable_problem_is_none_for_both():
    W = PGraph.build({"s": ACT, "o": OBS, "g": ACT, "b": ACT}, ["s"],
                     [("s", "o", "go"), ("o", "g", "ok"), ("o", "b", "bump")])
    problem = Problem(W, frozenset({"g"}))
    for f in (policy_pair, enumerate_pair):
        r = f(problem)
        assert (r.status, r.within, r.plan, r.optimal) == ("none", "any", None, False)
        assert r.message == "no plan solves the problem (the plan closure is empty)"
    assert list(small_plans(problem, 3)) == [] and policy_plan(problem) is None


def test_no_small_plan_is_unknown_not_none():
    problem = home_problem(2, 2)
    r = enumerate_pair(problem)                 # no plan of ≤ 3 vertices reaches the yard
    assert (r.status, r.message) == (
        "unknown", "no plan with at most 3 vertices solves the problem; a larger plan may "
                   "(this baseline is complete only among the plans with at most 3 vertices)")
    f = enumerate_pair(problem, max_plan_states=5)       # D has 2 vertices: optimal
    fp = find_pair(problem)
    assert (f.status, f.optimal) == ("found", True) and "smallest pair" in f.message
    assert (f.states, f.plan_states) == (fp.states, fp.plan_states) == (2, 5)
    check_pair(problem, f, "cover")


def test_time_limit_is_unknown():
    """The message names the phase the limit stopped: the enumeration of plans, before
    the first one is generated, or the D search of the policy plan."""
    problem = home_problem(2, 2)
    messages = {"policy_pair": "time limit reached while plans were tried",
                "enumerate_pair": "time limit reached while plans were enumerated "
                                  "(0 plans tried)"}
    for f in (policy_pair, enumerate_pair):
        r = f(problem, timeout=0)
        assert (r.status, r.message, r.plan) == ("unknown", messages[f.__name__], None)


def scripted(monkeypatch, script, bounds=None):
    """Replace the D search of each plan by the next entry of ``script``: "real" (the
    search), "real, unanswered" (its D, reported as if some search did not answer),
    "padded" (its D with one more, unreachable vertex: the same language), "padded2"
    (two more), "unanswered" (no D, no answer) or "time" (the deadline passes).  The
    bound each search is given is appended to ``bounds``."""
    import synth.synthesis.pair_baselines as pb
    real = pb._Search.divulged_for
    script = list(script)

    def step(self, P, max_states):
        if bounds is not None:
            bounds.append(max_states)
        what = script.pop(0)
        if what == "time":
            raise pb.Timeout("plans were tried")
        if what == "unanswered":
            return None, False
        D, answered = real(self, P, max_states)
        pads = {"padded": 1, "padded2": 2}.get(what, 0)
        if pads:
            D = PGraph.build({**D.types, **{f"pad{i}": OBS for i in range(pads)}},
                             list(D.initial),
                             [(e.source, e.target, sorted(e.labels)) for e in D.edges])
        return D, answered and what != "real, unanswered"
    monkeypatch.setattr(pb._Search, "divulged_for", step)


@pytest.mark.parametrize("max_states, script, bounds", [
    (None, ["padded", "real"], [None, 2]),        # below the best D so far: 3 − 1
    (2, ["padded2", "real"], [2, 2]),            # and never above --max-states
    (5, ["padded2", "real"], [5, 3]),
])
def test_each_plan_is_searched_below_the_best_d_so_far(monkeypatch, max_states, script,
                                                       bounds):
    problem = home_problem(2, 2)              # two plans of 5 vertices, both with D = 2
    seen: list = []
    scripted(monkeypatch, script, seen)
    r = enumerate_pair(problem, max_plan_states=5, max_states=max_states)
    assert seen == bounds
    assert (r.status, r.states, r.optimal) == ("found", 2, True)
    assert "no D has fewer than 2 vertices" in r.message


def test_time_limit_after_a_pair_keeps_it_not_optimal(monkeypatch):
    problem = home_problem(2, 2)
    scripted(monkeypatch, ["padded", "time"])
    r = enumerate_pair(problem, max_plan_states=5)
    assert (r.status, r.optimal, r.states) == ("found", False, 3)
    assert "time limit" in r.message and "1 plans tried" in r.message
    check_pair(problem, r, "cover")


def test_an_unanswered_smaller_plan_forbids_optimal(monkeypatch):
    problem = home_problem(2, 2)              # two plans of 5 vertices, both with D = 2
    scripted(monkeypatch, ["unanswered", "real"])
    r = enumerate_pair(problem, max_plan_states=5)
    assert (r.status, r.optimal, r.states) == ("found", False, 2)
    assert "not optimal" in r.message and "2 tried" in r.message
    assert "the best pair among the plans with at most 5 vertices" in r.message
    scripted(monkeypatch, ["unanswered", "unanswered"])
    r = enumerate_pair(problem, max_plan_states=5)
    assert r.status == "unknown"
    assert r.message.startswith("none of the 2 plans among the plans with at most 5 vertices "
                                "that solve the problem has a D (some searches did not "
                                "answer); ")


@pytest.mark.parametrize("kw,needle", [
    (dict(divulge="all"), "all"),
    (dict(encoding="ilp", divulge="decoy"), "ilp"),
    (dict(encoding="smt"), "smt"),
    (dict(solver="nosuch"), "nosuch"),
])
def test_bad_arguments(kw, needle):
    for f in (policy_pair, enumerate_pair):
        with pytest.raises(InputError, match=needle):
            f(home_problem(2, 2), **kw)


@pytest.mark.parametrize("k", [0, -1, True, 2.5])
def test_bad_plan_bound(k):
    with pytest.raises(InputError, match="max_plan_states"):
        enumerate_pair(home_problem(2, 2), max_plan_states=k)
    with pytest.raises(InputError):
        small_plans(home_problem(2, 2), k)


def test_a_d_found_before_the_time_limit_is_kept_not_proven(monkeypatch):
    """find-divulged's ``unknown`` with a verified D (its time limit struck during the
    size search): the pair is valid, kept, and neither optimal nor conclusive."""
    from dataclasses import replace

    import synth.synthesis.divulged as dv
    real = dv.find_divulged
    problem = home_problem(2, 2)
    monkeypatch.setattr(dv, "find_divulged", lambda *a, **kw: replace(
        real(*a, **kw), status="unknown", optimal=False))
    p = policy_pair(problem)
    assert (p.status, p.optimal, p.states) == ("found", False, 2)
    check_pair(problem, p, "cover")
    e = enumerate_pair(problem, max_plan_states=5)
    assert (e.status, e.optimal, e.states) == ("found", False, 2)
    assert "not optimal" in e.message
    check_pair(problem, e, "cover")
    monkeypatch.setattr(dv, "find_divulged", lambda *a, **kw: replace(
        real(*a, **kw), status="unknown", optimal=False, states=None, divulged=None))
    p = policy_pair(problem)
    assert p.status == "unknown" and "did not answer" in p.message


def test_a_d_above_the_bound_is_no_answer(monkeypatch):
    """A D larger than ``max_states`` (as the best D of an ``unknown`` might be) is
    never returned: here find-divulged ignores the bound and says ``unknown``."""
    from dataclasses import replace

    import synth.synthesis.divulged as dv
    real = dv.find_divulged
    problem = home_problem(2, 2)                # the policy plan's smallest D: 2 vertices
    bounds = []

    def unbounded(sub, **kw):
        bounds.append(kw["max_states"])
        return replace(real(sub, **{**kw, "max_states": None}), status="unknown",
                       optimal=False)
    monkeypatch.setattr(dv, "find_divulged", unbounded)
    assert policy_pair(problem, max_states=1).status == "unknown"
    r = policy_pair(problem, max_states=2)
    assert (r.status, r.states) == ("found", 2)
    assert bounds == [1, 2]


def test_policy_pair_reports_what_it_did():
    """The encoding name, the progress lines, allow_equal passed on, and a message that
    claims no optimality."""
    from synth.model.formula import parse
    from synth.model.problem import Stipulation
    lines = []
    r = policy_pair(home_problem(2, 2), progress=lines.append)
    assert (r.encoding, r.status, r.optimal) == ("baseline-policy", "found", False)
    assert lines == ["P with 5 vertices: D found with 2 vertices"]
    assert {str(v)[0] for v in r.plan.vertices} == {"p"}       # renamed p0 …, d0 …
    assert {str(v)[0] for v in r.divulged.vertices} == {"d"}
    assert r.message == ("P = the policy plan π, D the smallest for it; not optimal: another "
                         "plan may admit a smaller D")
    W = PGraph.build({"s": ACT, "o": OBS, "g": ACT}, ["s"], [("s", "o", "go"), ("o", "g", "ok")])
    problem = Problem(W, frozenset({"s", "g"}), stipulations=(Stipulation("true", parse("true")),))
    equal = policy_pair(problem, allow_equal=True)     # π stops at the goal s: P = {s}
    assert (equal.status, equal.states, equal.plan_states) == ("found", 1, 1)
    strict = policy_pair(problem)
    assert (strict.status, strict.states, strict.plan_states) == ("found", 2, 1)


def test_policy_pair_says_why_it_has_no_answer(monkeypatch):
    import synth.synthesis.pair_baselines as pb
    problem = home_problem(2, 2)
    tail = "; another plan may have a D (this baseline is incomplete)"
    for answer, why in [((None, True), "find-divulged found no D for it"),
                        ((None, False), "find-divulged did not answer for it (time limit)")]:
        monkeypatch.setattr(pb._Search, "divulged_for", lambda self, P, n, a=answer: a)
        r = policy_pair(problem)
        assert (r.status, r.message) == ("unknown", "P = the policy plan π: " + why + tail)
    monkeypatch.setattr(pb._Search, "divulged_for", lambda self, P, n: (None, True))
    r = policy_pair(problem, divulge="plan")
    assert r.message == "P = the policy plan π: the stipulations fail on D = P" + tail


def test_plan_mode_bound_on_d_is_a_conclusive_no():
    """Mode plan, D = P: a plan above ``max_states`` is ruled out, not left unanswered;
    each check is a step."""
    W = PGraph.build({"s": ACT, "o": OBS, "g": ACT}, ["s"], [("s", "o", "go"), ("o", "g", "ok")])
    problem = Problem(W, frozenset({"g"}))
    r = enumerate_pair(problem, divulge="plan", max_states=2)
    assert r.status == "unknown" and "has a D" in r.message and "did not answer" not in r.message
    r = enumerate_pair(problem, divulge="plan")
    assert (r.status, r.states, r.optimal) == ("found", 3, True)
    assert [s["step"] for s in r.steps] == ["check D = P"]
    assert (r.steps[0]["plan_states"], r.steps[0]["result"]) == (3, "holds")
    lines = []
    p = policy_pair(problem, divulge="cover", progress=lines.append)   # nothing dilutes P
    assert p.status == "unknown" and "found no D" in p.message
    assert lines == ["P with 3 vertices: D none"]
    assert [(s["step"], s["result"]) for s in p.steps] == [("find-divulged", "none")]
    assert {k: v for k, v in p.steps[0].items() if k != "seconds"} == \
        {"step": "find-divulged", "plan_states": 3, "result": "none", "states": None,
         "within": "any"}


def test_a_pair_that_fails_verification_is_an_error_not_an_answer(monkeypatch):
    """Every pair a baseline returns is verified (``verify_pair``): a D search that
    returned a D missing P's executions is a bug, raised, with what the pair fails."""
    import time

    import synth.synthesis.pair_baselines as pb
    from synth.errors import VerificationError
    W = PGraph.build({"s": ACT, "o": OBS, "g": ACT, "x": ACT}, ["s"],
                     [("s", "o", "go"), ("o", "g", "ok"), ("o", "x", "no")])
    problem = Problem(W, frozenset({"g", "x"}))
    wrong = PGraph.build({"d0": ACT}, ["d0"], [])          # not even P's first action
    monkeypatch.setattr(pb._Search, "divulged_for", lambda self, P, bound: (wrong, True))
    for f, name in ((policy_pair, "baseline-policy"), (enumerate_pair, "baseline-enumerate")):
        with pytest.raises(VerificationError) as e:
            f(problem)
        assert str(e.value) == f"{name} produced a pair that fails cover, strict"
    monkeypatch.undo()
    start = time.monotonic()
    r = enumerate_pair(problem)                 # no D dilutes P here: unknown
    assert r.status == "unknown" and not r.verified
    assert 0 < r.seconds <= time.monotonic() - start       # the call's own time


def test_plan_mode_tries_plans_with_several_actions_at_a_vertex():
    """Mode plan divulges P itself, so P must hide its own choice: here only a plan
    that may take a or b at the start (h merges them) leaves the observer unsure
    whether it is at o1 or at o2; the other modes' one-action plans cannot."""
    from synth.model.formula import parse
    from synth.model.problem import Stipulation
    W = PGraph.build({"s": ACT, "o1": OBS, "o2": OBS, "g": ACT}, ["s"],
                     [("s", "o1", "a"), ("s", "o2", "b"), ("o1", "g", "ok"),
                      ("o2", "g", "ok")])
    stipulations = tuple(Stipulation(t, parse(t)) for t in ("not only(o1)", "not only(o2)"))
    problem = Problem(W, frozenset({"g"}), disclosure={"a": "m", "b": "m"},
                      stipulations=stipulations)
    r = enumerate_pair(problem, divulge="plan")
    assert (r.status, r.plan_states, r.optimal) == ("found", 3, True)
    assert sorted(sorted(e.labels) for e in r.plan.edges) == [["a", "b"], ["ok"]]
    assert r.message == ("the smallest pair: D = P is the smallest plan whose stipulations "
                         "hold, and a smaller one would have been tried first")


def test_plan_mode_violations_are_conclusive_and_recorded():
    from synth.model.formula import parse
    from synth.model.problem import Stipulation
    W = PGraph.build({"s": ACT, "o": OBS, "g": ACT}, ["s"], [("s", "o", "go"), ("o", "g", "ok")])
    problem = Problem(W, frozenset({"g"}), stipulations=(Stipulation("false", parse("false")),))
    r = enumerate_pair(problem, divulge="plan")
    assert (r.status, r.message) == (
        "unknown", "none of the 1 plans among the plans with at most 3 vertices that solve "
                   "the problem has a D; a larger plan may (this baseline is complete only "
                   "among the plans with at most 3 vertices)")
    assert [(s["step"], s["result"]) for s in r.steps] == [("check D = P", "violated")]
    p = policy_pair(problem)
    for result in (r, p):                   # a step's time (rounded) is part of the call's
        assert all(isinstance(s["seconds"], float) and 0 <= s["seconds"] <= result.seconds + 1e-4
                   for s in result.steps)


def test_enumerate_pair_reports_progress_per_plan():
    lines: list = []
    r = enumerate_pair(home_problem(2, 2), max_plan_states=5, progress=lines.append)
    assert r.status == "found"
    assert any(line.startswith("P with 5 vertices: D found with 2 vertices") for line in lines), lines


@pytest.mark.parametrize("kw, key, says", [
    (dict(divulge="all"), "--divulge", "--divulge: unknown mode; choose one of cover, plan, "
                                       "decoy (got 'all')"),
    (dict(encoding="ilp", divulge="decoy"), "--encoding",
     "--encoding: decoy covers need the sat or cpsat encoding (got 'ilp')"),
    (dict(encoding="smt"), "--encoding", "--encoding: unknown encoding; choose one of sat, "
                                         "cpsat, ilp (got 'smt')"),
    (dict(encoding="cpsat", solver="glucose4"), "--solver",
     "--solver: the cpsat encoding has one solver"),
])
def test_bad_arguments_name_the_option_and_say_why(kw, key, says):
    for f in (policy_pair, enumerate_pair):
        with pytest.raises(InputError) as e:
            f(home_problem(2, 2), **kw)
        assert e.value.key == key and str(e.value).startswith(says), str(e.value)


def test_small_plans_bound_and_defaults():
    from synth.synthesis.pair_baselines import small_plans
    W = PGraph.build({"g": ACT}, ["g"], [])
    one = Problem(W, frozenset({"g"}), None, None)
    assert [len(P.vertices) for P in small_plans(one, 1)] == [1]   # k = 1 is allowed
    with pytest.raises(InputError) as e:
        list(small_plans(one, 0))
    assert (e.value.key, e.value.value) == ("max_plan_states", 0)
    assert str(e.value).startswith("max_plan_states: must be an integer of at least 1")
    more = 0                                    # by default, every action of a vertex
    for seed in range(20):
        problem = random_problem(seed, world_vertices=4)
        every = [key(problem.world, P) for P in small_plans(problem, 3)]
        assert every == [key(problem.world, P) for P in small_plans(problem, 3,
                                                                    one_action=False)]
        more += len(every) > len(list(small_plans(problem, 3, one_action=True)))
    assert more >= 1


def test_the_d_search_gets_the_callers_settings(monkeypatch):
    """Each plan's D search is find_divulged with the caller's encoding, solver, bound and
    mode, without explanations; a time limit that has not passed leaves the answer."""
    import synth.synthesis.divulged as dv
    calls: list = []
    real = dv.find_divulged

    def spy(problem, **kw):
        calls.append(kw)
        return real(problem, **kw)
    monkeypatch.setattr(dv, "find_divulged", spy)
    for mode in ("cover", "decoy"):
        calls.clear()
        r = enumerate_pair(home_problem(2, 2), divulge=mode, max_plan_states=5, max_states=4,
                           solver="minisat22", timeout=600)
        assert r.status == "found" and calls
        assert all(c["solver"] == "minisat22" and c["encoding"] == "sat"
                   and c["explain"] is False and c["decoy"] is (mode == "decoy")
                   and c["max_states"] <= 4 and 0 < c["timeout"] <= 600 for c in calls), calls


def test_a_time_limit_not_yet_reached_is_no_timeout(monkeypatch):
    """``timeout`` is a deadline: with the clock stopped half a second before it, mode
    plan (no D search, only the check of D = P) answers; a clock that reaches it at the
    first look is unknown."""
    import types

    import synth.deadline as deadline_mod
    import synth.synthesis.pair_baselines as pb

    def clock(monotonic) -> None:        # the baseline's clock and its Deadline's
        for module in (pb, deadline_mod):
            monkeypatch.setattr(module, "time", types.SimpleNamespace(monotonic=monotonic))
    problem = home_problem(2, 2)
    now = [100.0]
    clock(lambda: now[0])
    r = policy_pair(problem, divulge="plan", timeout=0.5)
    assert (r.status, r.states, r.plan_states) == ("found", 5, 5)      # D = P = π
    clock(lambda: now.append(now[-1] + 0.5) or now[-1])
    r = policy_pair(problem, divulge="plan", timeout=0.5)
    assert (r.status, r.message) == ("unknown", "time limit reached while plans were tried")


@pytest.mark.parametrize("divulge, step", [
    ("plan", {"step": "check D = P", "plan_states": 5, "result": "holds"}),
    ("cover", {"step": "find-divulged", "plan_states": 5, "result": "found", "states": 2,
               "within": None}),
])
def test_each_step_records_its_seconds_to_four_places(monkeypatch, divulge, step):
    """A clock that moves 0.123456 s at every look: the one step of the policy plan took
    one tick, recorded as 0.1235."""
    import types

    import synth.synthesis.pair_baselines as pb
    now = [0.0]

    def tick() -> float:
        now[0] += 0.123456
        return now[0]
    monkeypatch.setattr(pb, "time", types.SimpleNamespace(monotonic=tick))
    r = policy_pair(home_problem(2, 2), divulge=divulge)
    assert r.status == "found"
    assert r.steps == ({**step, "seconds": 0.1235},)
