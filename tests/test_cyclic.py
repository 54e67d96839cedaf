"""Strong-cyclic plans (MODEL §2.1) against brute force on tiny random FOND worlds.

The worlds are state-determined p-graphs with up to 5 vertices, two actions
and two observations, and random goals (``tests.strategies.pgraphs``).  The
oracles below are written from the definitions, sharing no code with
:mod:`synth.model.closure`, :mod:`synth.model.solves` or
:mod:`synth.inference.decoy`:

- ``_oracle_solves``: the joint states by a depth-first search, then the
  four conditions of MODEL §2.1, reachability of V_term by a naive fixpoint;
- ``_oracle_set``: the greatest set S of MODEL §2.1 by naive iteration of
  its conditions;
- ``_policies``: every memoryless plan (a sub-graph of W: a set of labels at
  each world state, terminal at its goals), enough for the union of the
  lemma because P* itself is one (MODEL §2.1);
- the decoy definition of MODEL §4.2 over the memoryless plans inside D.
"""

from __future__ import annotations

from itertools import combinations, product as cartesian

import pytest
from hypothesis import given, settings, strategies as st

from synth.bench.generators import cyclic_pair_problem
from synth.inference.decoy import is_decoy, plan_inside
from synth.model.closure import closure
from synth.model.ops import product
from synth.model.pgraph import ACT, OBS, PGraph
from synth.model.problem import STRONG, STRONG_CYCLIC, Problem
from synth.model.solves import solves
from tests.strategies import language, pgraphs

SETTINGS = settings(max_examples=80, deadline=None)
BOUND = 6


@st.composite
def fond(draw, max_vertices: int = 5):
    """(W, V_goal): a tiny state-determined world and random goals."""
    W = draw(pgraphs(max_vertices=max_vertices, state_determined=True, min_vertices=2,
                     initial_type=ACT))
    goal = frozenset(draw(st.lists(st.sampled_from(W.vertices), max_size=2)))
    return W, goal


@st.composite
def fond_plans(draw):
    """(W, V_goal, P, V_term): a tiny world and a random plan with memory."""
    W, goal = draw(fond())
    P = draw(pgraphs(max_vertices=4, initial_type=ACT))
    return W, goal, P, frozenset(draw(st.lists(st.sampled_from(P.vertices), max_size=2)))


def _oracle_solves(W, goal, P, term) -> bool:
    start = [(p, w) for p in P.initial for w in W.initial]
    seen, stack, edges = set(), list(start), {}
    while stack:
        s = stack.pop()
        if s in seen:
            continue
        seen.add(s)
        p, w = s
        if P.types[p] != W.types[w]:
            return False
        edges[s] = [(p2, w2) for x in P.out(p) for p2 in P.succ(p, x) for w2 in W.succ(w, x)]
        stack.extend(edges[s])
    for p, w in seen:
        if P.types[p] == ACT and any(not W.succ(w, x) for x in P.out(p)):
            return False
        if P.types[p] == OBS and p not in term and any(not P.succ(p, x) for x in W.out(w)):
            return False
        if p in term and w not in goal:
            return False
        if p not in term and not edges[(p, w)]:
            return False
    good = {s for s in seen if s[0] in term}
    changed = True
    while changed:
        changed = False
        for s in seen:
            if s not in good and s[0] not in term and any(t in good for t in edges[s]):
                good.add(s)
                changed = True
    return good == seen


def _oracle_set(W, goal) -> frozenset:
    S = set(W.vertices)
    while True:
        def local(v):
            if v in goal:
                return True
            ts = [t for x in W.out(v) for t in W.succ(v, x)]
            if W.types[v] == OBS:
                return bool(ts) and all(t in S for t in ts)
            return any(t in S for t in ts)
        reach = set(goal) & S
        changed = True
        while changed:
            changed = False
            for v in S:
                if v not in reach and any(t in reach for x in W.out(v) for t in W.succ(v, x)):
                    reach.add(v)
                    changed = True
        T = {v for v in S if local(v) and v in reach}
        if T == S:
            return frozenset(S)
        S = T


def _subplan(W, goal, choice) -> tuple[PGraph, frozenset]:
    """The memoryless plan taking ``choice[v]`` (a set of labels) at each world state."""
    edges = [(v, t, x) for v in W.vertices for x in choice[v] for t in W.succ(v, x)]
    P = PGraph.build(dict(W.types), list(W.initial), edges, actions=W.actions,
                     observations=W.observations)
    return P, frozenset(goal)


def _policies(W, goal, within=None):
    """Every memoryless plan inside ``within`` (a sub-graph of W; W by default)."""
    G = W if within is None else within
    per = []
    for v in W.vertices:
        labels = sorted(G.out(v)) if v in G.types else []
        per.append([frozenset(c) for k in range(len(labels) + 1)
                    for c in combinations(labels, k)])
    for pick in cartesian(*per):
        yield _subplan(W, goal, dict(zip(W.vertices, pick)))


def _joint(W, P):
    return language(product(P, W), BOUND)


@SETTINGS
@given(fond_plans())
def test_cyclic_solves_agrees_with_oracle(case):
    W, goal, P, term = case
    got = solves(W, goal, P, term, STRONG_CYCLIC)
    assert got.ok == _oracle_solves(W, goal, P, term)
    if solves(W, goal, P, term).ok:                      # strong implies strong-cyclic
        assert got.ok
    if not got.ok and got.reason not in ("type-mismatch",):
        # the witness reaches the offending joint state
        from synth.model.ops import reached
        assert got.state[0] in reached(P, got.witness) and got.state[1] in reached(W, got.witness)


@SETTINGS
@given(fond())
def test_cyclic_closure_is_the_greatest_set(wg):
    W, goal = wg
    c = closure(W, goal, STRONG_CYCLIC)
    assert c.green == _oracle_set(W, goal)
    assert c.red == frozenset(W.vertices) - c.green
    assert c.solvable == (next(iter(W.initial)) in c.green)
    assert closure(W, goal).green <= c.green             # strong implies strong-cyclic
    if c.solvable:
        assert solves(W, goal, c.graph, goal & c.green, STRONG_CYCLIC).ok   # P* is a plan
        for v, x in c.policy.items():
            assert v in c.green and v not in goal and W.succ(v, x)[0] in c.green


@settings(max_examples=40, deadline=None)
@given(fond(max_vertices=4))
def test_cyclic_closure_language_is_the_union_over_plans(wg):
    W, goal = wg
    c = closure(W, goal, STRONG_CYCLIC)
    union = set()
    for P, term in _policies(W, goal):
        ok = _oracle_solves(W, goal, P, term)
        assert solves(W, goal, P, term, STRONG_CYCLIC).ok == ok
        if ok:
            union |= _joint(W, P)
    want = language(c.graph, BOUND) if c.solvable else frozenset()
    assert frozenset(union) == want


@SETTINGS
@given(fond_plans())
def test_plans_with_memory_stay_inside_the_cyclic_closure(case):
    W, goal, P, term = case
    if _oracle_solves(W, goal, P, term):
        c = closure(W, goal, STRONG_CYCLIC)
        assert c.solvable and _joint(W, P) <= language(c.graph, BOUND)


@settings(max_examples=40, deadline=None)
@given(fond(max_vertices=4), st.data())
def test_cyclic_decoy_agrees_with_its_definition(wg, data):
    W, goal = wg
    choice = {v: frozenset(data.draw(st.lists(st.sampled_from(sorted(W.out(v)) or ["-"]),
                                              unique=True))) & set(W.out(v))
              for v in W.vertices}
    D, _ = _subplan(W, goal, choice)
    if not D.out(next(iter(D.initial))):
        return
    inside = set()
    for Q, term in _policies(W, goal, within=D):
        if _oracle_solves(W, goal, Q, term):
            inside |= _joint(W, Q)
    assert is_decoy(W, D, goal, STRONG_CYCLIC) == (frozenset(inside) == _joint(W, D))
    P = plan_inside(W, D, goal, STRONG_CYCLIC)
    assert (P is None) == (not inside)
    if P is not None:
        sinks = frozenset(v for v in P.vertices if v[0] in goal)
        assert solves(W, goal, P, sinks, STRONG_CYCLIC).ok
        assert _joint(W, P) <= _joint(W, D)


def test_strong_cyclic_differs_from_strong():
    # the tireworld in miniature: "try" may slip back to the start
    W = PGraph.build({"s": ACT, "o": OBS, "g": ACT}, ["s"],
                     [("s", "o", "try"), ("o", "g", "ok"), ("o", "s", "slip")])
    assert not closure(W, {"g"}).solvable
    c = closure(W, {"g"}, STRONG_CYCLIC)
    assert c.solvable and dict(c.policy) == {"s": "try"}
    assert not solves(W, {"g"}, W, {"g"}).ok
    assert solves(W, {"g"}, W, {"g"}, STRONG_CYCLIC).ok
    assert is_decoy(W, W, {"g"}, STRONG_CYCLIC) and not is_decoy(W, W, {"g"})


def test_goal_unreachable_witness():
    W = PGraph.build({"s": ACT, "o": OBS, "g": ACT, "t": ACT, "u": OBS}, ["s"],
                     [("s", "o", "try"), ("o", "g", "ok"), ("o", "t", "slip"),
                      ("t", "u", "spin"), ("u", "t", "again")])
    s = solves(W, {"g"}, W, {"g"}, STRONG_CYCLIC)
    assert (s.ok, s.reason, s.witness, s.state) == (False, "goal-unreachable", ("try", "slip"),
                                                    ("t", "t"))
    assert closure(W, {"g"}, STRONG_CYCLIC).green == {"g"}


def test_problem_refuses_an_unknown_concept():
    W = PGraph.build({"w0": ACT}, ["w0"], [])
    assert Problem(W, frozenset({"w0"})).solution == STRONG
    try:
        Problem(W, frozenset(), solution="weak")
    except ValueError as e:
        assert "weak" in str(e)
    else:
        raise AssertionError("accepted")


# ---------------------------------------------------------------- the problem key

def test_solution_key_is_read_written_and_checked(tmp_path):
    import json

    import pytest

    from synth.errors import InputError
    from synth.files.io import load_problem, problem_to_json

    world = {"vertices": {"s": "act", "o": "obs", "g": "act"}, "initial": ["s"],
             "edges": [["s", "o", "try"], ["o", "g", "ok"], ["o", "s", "slip"]]}
    base = {"world": world, "goal": ["g"]}
    (tmp_path / "p.json").write_text(json.dumps(base))
    p = load_problem(tmp_path / "p.json")
    assert p.solution == STRONG and "solution" not in problem_to_json(p)
    (tmp_path / "c.json").write_text(json.dumps({**base, "solution": "strong-cyclic"}))
    c = load_problem(tmp_path / "c.json")
    assert c.solution == STRONG_CYCLIC and problem_to_json(c)["solution"] == STRONG_CYCLIC
    (tmp_path / "bad.json").write_text(json.dumps({**base, "solution": "weak"}))
    with pytest.raises(InputError) as info:
        load_problem(tmp_path / "bad.json")
    assert info.value.file == str(tmp_path / "bad.json") and info.value.key == "solution"
    assert "weak" in str(info.value)


# ---------------------------------------------------------------- the command line

TRY_WORLD = {"vertices": {"s": "act", "o": "obs", "g": "act"}, "initial": ["s"],
             "edges": [["s", "o", "try"], ["o", "g", "ok"], ["o", "s", "slip"]]}


def _cli(tmp_path, *args, **extra):
    import json

    from typer.testing import CliRunner

    from synth.cli import app

    (tmp_path / "p.json").write_text(json.dumps({"world": TRY_WORLD, "goal": ["g"],
                                                 "plan": TRY_WORLD, **extra}))
    r = CliRunner().invoke(app, [args[0], str(tmp_path / "p.json"), *args[1:]],
                           catch_exceptions=False)
    return r.exit_code, r.stdout


def test_cli_solution_option_and_key(tmp_path):
    import json
    assert _cli(tmp_path, "solves")[0] == 1
    assert _cli(tmp_path, "solves", "--solution", "strong-cyclic")[0] == 0
    assert _cli(tmp_path, "solves", solution="strong-cyclic")[0] == 0
    assert _cli(tmp_path, "solves", "--solution", "strong", solution="strong-cyclic")[0] == 1
    code, text = _cli(tmp_path, "closure", "--json", "--solution", "strong-cyclic")
    assert code == 0 and json.loads(text)["solvable"] and json.loads(text)["policy"] == {"s": "try"}
    assert not json.loads(_cli(tmp_path, "closure", "--json")[1])["solvable"]
    assert _cli(tmp_path, "check", "-d", "closure", "--solution", "strong-cyclic")[0] == 0
    assert _cli(tmp_path, "check", "-d", "closure")[0] == 2          # P* is empty
    assert _cli(tmp_path, "solves", "--solution", "weak")[0] == 2
    code, _ = _cli(tmp_path, "find-divulged", "--plausible", "--allow-equal", "--json",
                   "--solution", "strong-cyclic")
    assert code == 0
    assert _cli(tmp_path, "find-divulged", "--plausible", "--allow-equal", "--json")[0] == 1


def test_cli_pairs_follow_the_concept(tmp_path):
    import json
    code, text = _cli(tmp_path, "find-pair", "--divulge", "plan", "--json",
                      "--solution", "strong-cyclic")
    out = json.loads(text)
    assert code == 0 and out["status"] == "found" and out["verified"]
    assert {e[2] for e in out["plan"]["edges"]} == {"try", "ok", "slip"}  # it retries
    assert _cli(tmp_path, "find-pair", "--divulge", "plan", solution="strong-cyclic")[0] == 0
    assert _cli(tmp_path, "find-pair", "--divulge", "plan")[0] == 1       # no strong plan
    # one action only: no D strictly dilutes the plan
    assert _cli(tmp_path, "find-pair", "--solution", "strong-cyclic")[0] == 1
    for enc in ("sat", "cpsat"):                  # decoys follow the concept (MODEL §4.2)
        assert _cli(tmp_path, "find-divulged", "--decoy", "--allow-equal", "--encoding", enc,
                    "--solution", "strong-cyclic")[0] == 0
        assert _cli(tmp_path, "find-divulged", "--decoy", "--allow-equal", "--encoding",
                    enc)[0] == 1


# ---------------------------------------------------------------- find-divulged --decoy

@settings(max_examples=15, deadline=None)
@given(fond(max_vertices=4), st.data(), st.sampled_from(["sat", "cpsat"]))
def test_strong_cyclic_decoys_exist_exactly_when_the_closure_says_more(wg, data, encoding):
    # Without stipulations a strict decoy cover of a solving P exists iff P* says more
    # than P inside W: every decoy lies in P*, and P* is itself a decoy (MODEL §2.1, §4.2).
    from synth.model.ops import inclusion_witness
    from synth.synthesis.divulged import find_divulged

    W, goal = wg
    plans = [(P, term) for P, term in _policies(W, goal) if _oracle_solves(W, goal, P, term)]
    if not plans:
        return
    P, term = data.draw(st.sampled_from(plans))
    c = closure(W, goal, STRONG_CYCLIC)
    more = inclusion_witness(product(c.graph, W), P) is not None
    prob = Problem(W, goal, P, term, solution=STRONG_CYCLIC)
    r = find_divulged(prob, decoy=True, encoding=encoding, max_states=len(W.vertices))
    assert r.status == ("found" if more else "none")
    if r.status == "found":
        assert is_decoy(W, r.divulged, goal, STRONG_CYCLIC)


@pytest.mark.parametrize("encoding", ["sat", "cpsat"])
def test_strong_cyclic_decoy_where_no_strong_one_exists(encoding):
    from synth.synthesis.divulged import find_divulged

    W = PGraph.build({"s": ACT, "o": OBS, "g": ACT}, ["s"],
                     [("s", "o", "try"), ("s", "o", "push"), ("o", "g", "ok"),
                      ("o", "s", "slip")])
    P = PGraph.build({"s": ACT, "o": OBS, "g": ACT}, ["s"],
                     [("s", "o", "try"), ("o", "g", "ok"), ("o", "s", "slip")])
    prob = Problem(W, frozenset({"g"}), P, frozenset({"g"}), solution=STRONG_CYCLIC)
    r = find_divulged(prob, decoy=True, encoding=encoding, max_states=3)
    assert r.status == "found" and is_decoy(W, r.divulged, {"g"}, STRONG_CYCLIC)
    strong = find_divulged(prob.with_(solution=STRONG), decoy=True, encoding=encoding,
                           max_states=3)
    assert strong.status == "none"


# ---------------------------------------------------------------- find-pair (MODEL §4.3)

def _enumerated(seeds: int, observer: str, scope: str):
    """(seed, problem, every small D, those that solve, whether a strong plan exists) for
    the problems of :func:`cyclic_pair_problem` small enough to enumerate."""
    from tests.test_pairs import small_pairs
    for seed in range(seeds):
        problem = cyclic_pair_problem(seed, observer, scope)
        cands = small_pairs(problem)
        if cands is not None:
            yield (seed, problem, *cands, closure(problem.world, problem.goal).solvable)


@pytest.mark.parametrize("encoding", ["sat", "cpsat"])
@pytest.mark.parametrize("observer,scope", [("perfect", "divulged"), ("world", "divulged"),
                                            ("perfect", "executed"), ("world", "executed")])
def test_cyclic_pairs_agree_with_enumeration(observer, scope, encoding):
    """find-pair on strong-cyclic problems, every mode, against every (P, D) of at most
    three vertices each judged by verify_pair (strong-cyclic solves, verify, the
    strong-cyclic decoy test): the same smallest D; no smaller P for its D; every pair
    found valid; and strong-cyclic answers where no strong plan exists."""
    from collections import Counter

    from synth.synthesis.pairs import find_pair, verify_pair
    from tests.test_pairs import MODES, oracle
    from tests.test_synthesis import reproducer
    seen: Counter = Counter()
    for seed, problem, ds, plans, strong in _enumerated(60, observer, scope):
        for mode in MODES:
            kw = dict(seed=seed, mode=mode, encoding=encoding)
            r = find_pair(problem, divulge=mode, max_states=3, encoding=encoding)
            best = oracle(problem, ds, plans, mode)
            if r.status == "found":
                assert not verify_pair(problem, r.plan, r.divulged, mode), reproducer(problem, **kw)
                assert r.optimal
                if r.plan_states <= 3:
                    assert r.states in best, reproducer(problem, **kw, got=r.states)
                if mode != "plan":
                    for P in plans:
                        if len(P.vertices) < r.plan_states:
                            assert verify_pair(problem, P, r.divulged, mode), \
                                reproducer(problem, **kw, smaller=len(P.vertices))
                seen["found"] += 1
                seen["cyclic only"] += not strong
            else:
                assert r.status == "none", reproducer(problem, **kw)
                seen["none"] += 1
            if best:
                assert r.status == "found" and r.states == min(best), \
                    reproducer(problem, **kw, oracle=best, got=r.states)
    assert seen["found"] >= 30 and seen["none"] >= 30 and seen["cyclic only"] >= 5, seen


def test_cyclic_pairs_against_the_baselines():
    """The solver-free baselines follow the concept too (a plan, then its smallest D):
    every pair they find is verified, and find-pair's D is never larger."""
    from synth.synthesis.pair_baselines import enumerate_pair, policy_pair
    from synth.synthesis.pairs import find_pair
    compared = 0
    for seed in range(0, 60, 2):
        problem = cyclic_pair_problem(seed, "perfect", "divulged")
        for mode in ("cover", "decoy"):
            r = find_pair(problem, divulge=mode, max_states=3)
            for base in (policy_pair(problem, divulge=mode, max_states=3),
                         enumerate_pair(problem, divulge=mode, max_states=3)):
                assert base.status != "none" or r.status == "none", (seed, mode)
                if base.status == "found":
                    assert base.verified and r.status == "found" and r.states <= base.states
                    compared += 1
    assert compared >= 10, compared


def test_registry_names_the_encodings_of_cyclic_pairs():
    from synth.encodings.registry import Capability, require, supporting
    from synth.errors import InputError
    assert supporting(Capability.CYCLIC_PAIRS) == ("sat", "cpsat")
    with pytest.raises(InputError, match="sat or cpsat"):
        require("ilp", Capability.CYCLIC_PAIRS)


@pytest.mark.parametrize("scope", ["divulged", "executed"])
def test_the_pair_game_agrees_with_enumeration(scope):
    """The pair game on strong-cyclic problems (encodings/pair-game.md, *Strong-cyclic
    plans*), perfect observer, every mode, with and without strictness: a pair of at
    most three vertices each means ``found`` (every mode: theorem SC, and SP for mode
    ``plan``), and every strategy pair passes verify_pair."""
    from collections import Counter

    from synth.synthesis.pair_game import decide_pair
    from synth.synthesis.pairs import verify_pair
    from tests.test_pairs import MODES
    seen: Counter = Counter()
    for seed, problem, ds, plans, strong in _enumerated(80, "perfect", scope):
        for mode in MODES:
            for allow_equal in ((False,) if mode == "plan" else (False, True)):
                d = decide_pair(problem, mode, allow_equal=allow_equal)
                assert d.status in ("found", "none"), (seed, mode, d.reason)
                small = any(not verify_pair(problem, P, D, mode, allow_equal)
                            for D in ds for P in plans if mode != "plan" or P is D)
                if small:                   # every mode: theorems SC and SP
                    assert d.status == "found", (seed, mode, allow_equal, d.reason)
                if d.status == "found":
                    assert not verify_pair(problem, d.plan, d.divulged, mode, allow_equal), \
                        (seed, mode, allow_equal)
                    seen["cyclic only"] += not strong
                seen[d.status, small] += 1
    assert seen["found", True] >= 20 and seen["none", False] >= 20, seen
    assert seen["cyclic only"] >= 5, seen


def _stipulations(*texts) -> tuple:
    """The stipulations of these formula texts."""
    from synth.inference.hindsight import Stipulation
    from synth.model.formula import parse
    return tuple(Stipulation(t, parse(t)) for t in texts)


def _plan_mode_gap() -> tuple[Problem, PGraph]:
    """A strong-cyclic problem whose only plans publishable as they are (mode ``plan``)
    keep, at one stream and world vertex g, a copy that stops and one that goes on (to
    keep n in the estimate): the game's P, one vertex per position and world vertex,
    cannot; and the plan P that can."""
    types = {"s": ACT, "g": ACT, "n": ACT, **{f"o{i}": OBS for i in range(1, 7)}}
    W = PGraph.build(types, ["s"], [
        ("s", "o1", "a"), ("o1", "g", "o"), ("s", "o2", "b"), ("o2", "n", "o"),
        ("g", "o3", "a"), ("o3", "g", "o"), ("g", "o4", "c"), ("o4", "g", "o"),
        ("g", "o5", "b"), ("o5", "n", "o"), ("n", "o6", "a"), ("o6", "g", "o")])
    stips = _stipulations("not only(g)", "not only(n)")
    problem = Problem(W, frozenset({"g"}), stipulations=stips,
                      disclosure={"a": "x", "b": "x", "c": "x"}, solution=STRONG_CYCLIC)
    ptypes = {"S": ACT, "G": ACT, "T": ACT, "N": ACT, **{f"p{i}": OBS for i in range(1, 7)}}
    P = PGraph.build(ptypes, ["S"], [
        ("S", "p1", "a"), ("p1", "G", "o"), ("S", "p2", "b"), ("p2", "N", "o"),
        ("G", "p3", "a"), ("p3", "T", "o"), ("G", "p4", "c"), ("p4", "G", "o"),
        ("G", "p5", "b"), ("p5", "N", "o"), ("N", "p6", "a"), ("p6", "G", "o")])
    return problem, P


def _two_going_copies() -> tuple[Problem, PGraph]:
    """A strong-cyclic problem whose plans need, at one stream and the non-goal vertex m,
    two copies that go on: one (T) whose e reaches a copy of the goal t that stops, one
    (S) whose e reaches a copy of t that goes on (t alone feeds m, and m alone t).  A stop
    and one going copy per stream and vertex do not suffice; the plan that does."""
    types = {"s": ACT, "m": ACT, "t": ACT, **{f"o{i}": OBS for i in range(1, 7)}}
    W = PGraph.build(types, ["s"], [
        ("s", "o1", "a"), ("o1", "m", "o"), ("s", "o2", "b"), ("o2", "m", "o"),
        ("s", "o3", "c"), ("o3", "t", "o"), ("m", "o4", "e"), ("o4", "t", "o"),
        ("t", "o5", "f"), ("o5", "m", "o"), ("t", "o6", "g"), ("o6", "m", "o")])
    stips = _stipulations("not only(m)", "not only(t)")
    problem = Problem(W, frozenset({"t"}), stipulations=stips, solution=STRONG_CYCLIC,
                      disclosure={e: "x" for e in "abcefg"})
    ptypes = {"S": ACT, "M1": ACT, "M2": ACT, "T0": ACT, "T1": ACT,
              **{f"p{i}": OBS for i in range(1, 8)}}
    P = PGraph.build(ptypes, ["S"], [
        ("S", "p1", "a"), ("p1", "M1", "o"), ("S", "p2", "b"), ("p2", "M2", "o"),
        ("S", "p3", "c"), ("p3", "T1", "o"), ("M1", "p4", "e"), ("p4", "T0", "o"),
        ("M2", "p5", "e"), ("p5", "T1", "o"), ("T1", "p6", "f"), ("p6", "M1", "o"),
        ("T1", "p7", "g"), ("p7", "M2", "o")])
    return problem, P


@pytest.mark.parametrize("example", [_plan_mode_gap, _two_going_copies])
def test_mode_plan_is_decided_by_the_game_with_copies(example):
    """Mode ``plan`` on strong-cyclic problems (pair-game.md, theorem SP): where a plan
    needs a stopping and a going copy at one stream and vertex, or two going ones, the
    game with copies (S, w), (T, w) finds a pair, verified, and find-pair answers at
    once; modes ``cover`` and ``decoy`` are decided by the game too."""
    from synth.synthesis.pair_game import decide_pair
    from synth.synthesis.pairs import find_pair, verify_pair
    problem, P = example()
    assert not verify_pair(problem, P, P, "plan")
    d = decide_pair(problem, "plan")
    assert d.status == "found" and not verify_pair(problem, d.plan, d.divulged, "plan")
    r = find_pair(problem, divulge="plan")
    assert r.status == "found" and r.optimal and r.states <= len(d.divulged.vertices)
    assert not verify_pair(problem, r.plan, r.divulged, "plan")
    for mode in ("cover", "decoy"):
        d = decide_pair(problem, mode)
        assert d.status == "found" and not verify_pair(problem, d.plan, d.divulged, mode)


@pytest.mark.parametrize("example,vertex", [(_plan_mode_gap, "n"), (_two_going_copies, "m")])
def test_mode_plan_with_a_stipulation_in_hindsight_is_searched_by_size(example, vertex):
    """With a ``later`` stipulation only the one-copy game of theorem SC runs in mode
    ``plan`` (theorem SP covers the present tense): its ``none`` is no proof, so find-pair
    searches by size, says so within a bound, and finds the pair past it."""
    from synth.synthesis.pair_game import decide_pair
    from synth.synthesis.pairs import find_pair, verify_pair
    problem, P = example()
    later = problem.with_(stipulations=problem.stipulations + _stipulations(
        f"later(not only({vertex}))"))
    assert not verify_pair(later, P, P, "plan")
    game = decide_pair(later, "plan")
    assert game.status == "none" and not game.exact
    r = find_pair(later, divulge="plan", max_states=4)
    assert r.status == "none" and r.within == 4 and "theorem SP" in r.message
    r = find_pair(later, divulge="plan")
    assert r.status == "found" and r.optimal and not verify_pair(later, r.plan, r.divulged,
                                                                  "plan")


def plan_mode_problem(seed: int, scope: str) -> Problem:
    """A tiny world made for mode ``plan``: two or three act vertices whose events (a, b, c,
    mostly all disclosed as x) pass a one-observation obs vertex (sometimes one with two
    observations), one or two goals, stipulations "not only(v)" (and some "not (u and v)")
    that make vertices go on at goals."""
    import random
    rng = random.Random(seed)
    acts = [f"w{i}" for i in range(2 + seed % 2)]
    types, edges = {a: ACT for a in acts}, []
    for a in acts:
        for e in rng.sample(["a", "b", "c"], rng.randint(1, 3)):
            o = f"o{len(types) - len(acts)}"
            types[o] = OBS
            edges.append((a, o, e))
            if rng.random() < 0.25:
                edges += [(o, rng.choice(acts), "o"), (o, rng.choice(acts), "p")]
            else:
                edges.append((o, rng.choice(acts), "o"))
    W = PGraph.build(types, ["w0"], edges)
    goal = frozenset(rng.sample(acts[1:], 1) + ([acts[0]] if rng.random() < 0.2 else []))
    texts = [f"not only({v})" for v in rng.sample(acts, rng.randint(1, 2))]
    if rng.random() < 0.3:
        texts.append("not ({} and {})".format(*rng.sample(acts, 2)))
    disclosure = {"a": "x", "b": "x", "c": "x" if rng.random() < 0.7 else "y"}
    return Problem(W, goal, stipulations=_stipulations(*texts),
                   solution=STRONG_CYCLIC, scope=scope,
                   disclosure=disclosure if rng.random() < 0.7 else {})


def _plans_inside(W, goal, n):
    """Every P of at most n vertices each at one world vertex (its events W's there), up to
    renaming: each P vertex in creation order chooses its events (at an ``obs`` vertex all
    or none, none only at a goal) and for each event an earlier vertex at its target or a
    new one.  Every P whose joint states with W number at most n is one of them."""
    (w0,) = W.initial

    def grow(ws, edges, i, pending):
        if pending:
            (src, e), rest = pending[0], pending[1:]
            (t,) = W.succ(ws[src], e)
            for j, wj in enumerate(ws):
                if wj == t:
                    yield from grow(ws, edges + [(src, j, e)], i, rest)
            if len(ws) < n:
                yield from grow(ws + [t], edges + [(src, len(ws), e)], i, rest)
        elif i == len(ws):
            yield ws, edges
        else:
            events = sorted(W.out(ws[i]))
            sets = ([c for k in range(len(events) + 1) for c in combinations(events, k)]
                    if W.types[ws[i]] == ACT else [(), tuple(events)])
            for B in sets:
                if B or ws[i] in goal:
                    yield from grow(ws, edges, i + 1, [(i, e) for e in B])

    for ws, edges in grow([w0], [], 0, []):
        yield PGraph.build({f"p{k}": W.types[w] for k, w in enumerate(ws)}, ["p0"],
                           [(f"p{a}", f"p{b}", e) for a, b, e in edges])


@pytest.mark.parametrize("scope", ["divulged", "executed"])
def test_mode_plan_game_agrees_with_enumeration(scope):
    """Theorem SP against every plan of at most six joint states (D = P, judged by
    verify_pair): a small plan means ``found``, every game pair is verified, and a game
    ``none`` is find-pair's ``none`` at any size."""
    from collections import Counter

    from synth.synthesis.pair_game import decide_pair
    from synth.synthesis.pairs import find_pair, verify_pair
    seen: Counter = Counter()
    for seed in range(40):
        problem = plan_mode_problem(seed, scope)
        small = any(not verify_pair(problem, P, P, "plan")
                    for P in _plans_inside(problem.world, problem.goal, 6))
        d = decide_pair(problem, "plan")
        if d.status == "found":
            assert not verify_pair(problem, d.plan, d.divulged, "plan"), seed
        elif d.status == "none":
            assert not small, seed
            r = find_pair(problem, divulge="plan")
            assert r.status == "none" and r.within == "any", seed
        if small:
            assert d.status in ("found", "unknown"), seed
        seen[str(d.status), small] += 1
    assert seen["found", True] >= 5 and seen["none", False] >= 10, seen
    assert seen["unknown", True] + seen["unknown", False] <= 4, seen


def test_find_pair_on_strong_cyclic_problems_is_decided_at_any_size():
    """Without a bound, every mode (theorems SC and SP): a ``none`` is at any size and a
    pair is optimal, below the game's D."""
    from synth.synthesis.pair_game import decide_pair
    from synth.synthesis.pairs import find_pair
    seen = {"found": 0, "none": 0}
    for seed in range(0, 60, 3):
        problem = cyclic_pair_problem(seed, "perfect", "divulged")
        for mode in ("cover", "decoy", "plan"):
            r = find_pair(problem, divulge=mode)
            game = decide_pair(problem, mode)
            assert r.status == game.status, (seed, mode)
            if r.status == "none":
                assert r.within == "any", (seed, mode)
            else:
                assert r.optimal and r.states <= len(game.divulged.vertices), (seed, mode)
            seen[str(r.status)] += 1
    assert seen["found"] >= 5 and seen["none"] >= 5, seen


# ---------------------------------------------------- the S loop formulas, on one graph
#
# State 0 (the start, act) has a -> 1 (a goal) and b -> 2; 2 (obs) has o -> 3; 3 (act)
# has c -> 2; the goal 1 has d -> 2.  The policy takes a at 0, so the plan reaches
# {0, 1}.  A model that also claims S at 2 and 3 (each supporting the other) claims an
# unfounded set U = {2, 3}: its only support from outside U that is not a goal is the
# edge b (number 1), so each of 2 and 3 gets the clause "not S, or b supports".

class _Graph:
    states = [0, 1, 2, 3]
    initial = 0
    edges = [(0, "a", 1), (0, "b", 2), (2, "o", 3), (3, "c", 2), (1, "d", 2)]
    outgoing = {0: [0, 1], 1: [4], 2: [2], 3: [3]}
    incoming = {0: [], 1: [0], 2: [1, 3, 4], 3: [2]}


class _Recorded:
    """Variables by key and the clauses added (the part of CnfBuilder the cuts use)."""

    def __init__(self):
        self.keys, self.added = {}, []

    def var(self, *key) -> int:
        return self.keys.setdefault(key, len(self.keys) + 1)

    def and_(self, lits) -> int:
        return self.var("and", *lits)

    def add(self, clause) -> None:
        self.added.append(list(clause))


def test_reached_sets_cut_the_s_states_the_policy_does_not_reach():
    from synth.encodings.cyclic import CyclicReachedCuts
    rs = CyclicReachedCuts()
    rs.g, rs.cnf = _Graph(), _Recorded()
    rs._green = lambda m: rs.cnf.var("green", m)
    rs._pol = lambda m, e: rs.cnf.var("pol", m, e)
    rs._S = lambda m: rs.cnf.var("S", m)
    rs._goal = {0: False, 1: True, 2: False, 3: False}
    rs._act = {0: True, 1: True, 2: False, 3: True}
    rs._val = {rs._green(0), rs._green(1), rs._pol(0, "a")} | {rs._S(m) for m in range(4)}
    assert rs.cut_cyclic_pair()
    b = rs.cnf.var("S/par", 1)
    assert rs.cnf.added == [[-rs._S(2), b], [-rs._S(3), b]]


def test_pairs_cut_the_s_pairs_the_plan_does_not_reach():
    from synth.encodings.cyclic import CyclicCuts
    cuts = CyclicCuts()
    g, goal = _Graph(), {0: False, 1: True, 2: False, 3: False}
    act = {0: True, 1: True, 2: False, 3: True}
    cuts.N, cuts.cnf = 1, _Recorded()
    cuts._pair_graph = lambda: (g, goal, act)
    cuts._S = lambda s, d: cuts.cnf.var("S", s, d)
    cuts._pol = lambda s, d, e: cuts.cnf.var("pol", s, d, e)
    cuts._val = {cuts._pol(0, 0, "a")} | {cuts._S(s, 0) for s in range(4)}
    D = {"n": 1, "delta": {(0, e): 0 for e in "abocd"}}
    assert cuts.cut_unfounded_plan(D) == 2
    b = cuts.cnf.var("S/par", 1, 0, 0)
    assert cuts.cnf.added == [[-cuts._S(2, 0), b], [-cuts._S(3, 0), b]]
