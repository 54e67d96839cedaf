"""Stipulations in hindsight (MODEL §3.1): ``later(φ)``, ``later(k, φ)`` and ``check``.

The oracle enumerates the executions of L(W) ∩ L(D) up to a length bound
(``ops.product``) and computes every H(u, u·v) from its definition — the
world state after the first |u| events of each execution behind u·v — so it
shares no code with the triple-set construction.
"""

from __future__ import annotations

import json

import pytest
from hypothesis import given, settings, strategies as st
from typer.testing import CliRunner

from synth.bench.generators import random_problem
from synth.cli import app
from synth.errors import InputError
from synth.files.io import load_problem
from synth.inference.hindsight import (hindsight_estimate, hindsight_nodes, hindsight_violations,
                                       is_hindsight)
from synth.inference.observers import check
from synth.model.formula import Later, parse
from synth.model.ops import product
from synth.model.pgraph import ACT, OBS, PGraph
from synth.model.problem import DIVULGED, EXECUTED, PERFECT, WORLD, Problem, Stipulation
from tests.strategies import language, pgraphs

from .conftest import WHEELCHAIR

# -- the oracle ----------------------------------------------------------------

MAX_LEN = 9


def _world_states(W: PGraph, executions) -> dict:
    """The world vertex each execution reaches (W is state-determined)."""
    at = {(): next(iter(W.initial))}
    for s in sorted(executions, key=len):
        if s:
            (at[s],) = W.succ(at[s[:-1]], s[-1])
    return at


def naive(problem: Problem, D: PGraph, scope: str, max_len: int = MAX_LEN):
    """{(u, u·v): H(u, u·v)} and the checked streams u·v, for |u·v| ≤ ``max_len``."""
    W, P = problem.world, problem.plan
    events = sorted(W.events | D.events | P.events)
    img = lambda s: tuple(problem.h(e) for e in s)   # noqa: E731
    execs = language(product(W, D), max_len, events)
    at = _world_states(W, execs)
    H: dict = {}
    for s in execs:
        x = img(s)
        for i in range(len(s) + 1):
            H.setdefault((x[:i], x), set()).add(at[s[:i]])
    if scope == DIVULGED:
        checked = {x for _, x in H}
    else:
        checked = {img(s) for s in language(product(W, P), max_len, events)}
    return {k: frozenset(v) for k, v in H.items()}, checked


def naive_state(problem: Problem, D: PGraph, stream: tuple) -> frozenset:
    """X(u·v): the (world, D) pairs of the executions behind ``stream``."""
    WD = product(problem.world, D)
    events = sorted(problem.world.events | D.events)
    out = set()
    for s in language(WD, len(stream), events):
        if len(s) == len(stream) and tuple(problem.h(e) for e in s) == stream:
            out.update(_reached(WD, s))
    return frozenset(out)


def _reached(G, s):
    vs = set(G.initial)
    for e in s:
        vs = {t for v in vs for t in G.succ(v, e)}
    return vs


# -- problems ------------------------------------------------------------------

@st.composite
def problems(draw, scopes=(DIVULGED, EXECUTED)):
    """A small random problem (perfect observer) and a divulged D."""
    seed = draw(st.integers(0, 10_000))
    scope = draw(st.sampled_from(scopes))
    disclosure = draw(st.sampled_from(["identity", "merge", "actions"]))
    problem = random_problem(seed, world_vertices=draw(st.integers(2, 8)),
                             disclosure="identity" if disclosure == "identity" else "merge",
                             scope=scope, stipulations=2)
    W = problem.world
    if disclosure == "actions":   # every action looks alike: observations tell them apart later
        problem = problem.with_(disclosure={e: "act" for e in W.actions})
    kind = draw(st.sampled_from(["world", "plan", "random"]))
    if kind == "world":
        D = W
    elif kind == "plan":
        D = problem.plan
    else:
        D = draw(pgraphs(max_vertices=5, initial_type=W.initial_type))
    return problem, D


def _with(problem: Problem, texts) -> Problem:
    return problem.with_(stipulations=tuple(Stipulation(t, parse(t)) for t in texts))


# -- the construction against the oracle ------------------------------------------

@settings(max_examples=120, deadline=None)
@given(problems())
def test_hindsight_estimates_agree_with_enumeration_of_stream_pairs(case):
    problem, D = case
    nodes = hindsight_nodes(problem, D)
    longest = max((len(n.stream) for n in nodes), default=0)
    bound = min(longest, MAX_LEN)
    H, checked = naive(problem, D, problem.scope, bound)
    for k in (0, 1, 2, 3, None):
        window = lambda steps: k is None or steps <= k   # noqa: E731
        expected = {est for (u, x), est in H.items() if x in checked and window(len(x) - len(u))}
        got = {n.estimate for n in nodes if window(n.steps)}
        within = {n.estimate for n in nodes if window(n.steps) and len(n.stream) <= bound}
        assert expected <= got, f"k={k}: estimates the construction misses"
        assert within <= expected, f"k={k}: estimates no stream pair has"
    if longest <= MAX_LEN:
        assert {n.estimate for n in nodes} == {est for (u, x), est in H.items() if x in checked}


@settings(max_examples=100, deadline=None)
@given(problems())
def test_every_node_is_witnessed_by_its_two_streams(case):
    problem, D = case
    for n in hindsight_nodes(problem, D):
        if len(n.stream) > MAX_LEN:
            continue
        u, x = n.earlier_stream, n.stream
        assert x[:len(u)] == u and len(x) - len(u) == n.steps
        H, checked = naive(problem, D, problem.scope, len(x))
        assert H[(u, x)] == n.estimate
        assert x in checked
        assert naive_state(problem, D, x) == n.state
        assert {w for w, _, _ in n.triples} == n.estimate
        assert {(w, d) for _, w, d in n.triples} == n.state


@settings(max_examples=100, deadline=None)
@given(problems())
def test_hindsight_estimate_of_one_pair_agrees_with_enumeration(case):
    problem, D = case
    H, _ = naive(problem, D, DIVULGED, 6)
    for (u, x), est in H.items():
        assert hindsight_estimate(problem, D, u, x) == est
    assert hindsight_estimate(problem, D, (), ("no such image",)) == frozenset()
    with pytest.raises(ValueError):
        hindsight_estimate(problem, D, ("x",), ("y",))


@settings(max_examples=100, deadline=None)
@given(problems(), st.data())
def test_hindsight_estimates_only_shrink_as_the_stream_grows(case, data):
    problem, D = case
    H, _ = naive(problem, D, DIVULGED, 6)
    pairs = sorted(H, key=lambda p: (len(p[1]), p))
    u, x = data.draw(st.sampled_from(pairs))
    previous = hindsight_estimate(problem, D, u, u)
    for i in range(len(u) + 1, len(x) + 1):
        current = hindsight_estimate(problem, D, u, x[:i])
        assert current and current <= previous
        previous = current
    assert previous == H[(u, x)]


# -- check with later ------------------------------------------------------------

def _key(v):
    """A totally ordered key (frozensets compare by inclusion, so they are sorted first)."""
    return (v.stipulation.text, tuple(sorted(map(repr, v.state))), v.stream,
            tuple(sorted(v.estimate, key=repr)))


@settings(max_examples=100, deadline=None)
@given(problems())
def test_later_zero_gives_exactly_the_verdicts_of_the_formula(case):
    problem, D = case
    plain = check(problem, D)
    texts = [s.text for s in problem.stipulations]
    later = check(_with(problem, [f"later(0, {t})" for t in texts]), D)
    assert later.ok == plain.ok
    rename = {f"later(0, {t})": t for t in texts}
    assert sorted((rename[k[0]],) + k[1:] for k in map(_key, later.violations)) == \
        sorted(map(_key, plain.violations))
    for v in later.violations:
        assert v.earlier_stream == v.stream
    for v, w in zip(sorted(later.violations, key=lambda v: (rename[v.stipulation.text],
                                                            v.stream)),
                    sorted(plain.violations, key=lambda v: (v.stipulation.text, v.stream))):
        assert v.executions == w.executions


@settings(max_examples=100, deadline=None)
@given(problems())
def test_later_is_monotone_in_k(case):
    problem, D = case
    text = problem.stipulations[0].text
    bad = []
    for k in (0, 1, 2, 3, None):
        stip = f"later({text})" if k is None else f"later({k}, {text})"
        res = check(_with(problem, [stip]), D, witnesses=False)
        bad.append({v.estimate for v in res.violations})
        assert res.ok == (not res.violations)
        for v in res.violations:
            assert k is None or len(v.stream) - len(v.earlier_stream) <= k
    for smaller, larger in zip(bad, bad[1:]):
        assert smaller <= larger


@settings(max_examples=100, deadline=None)
@given(problems())
def test_violations_are_exactly_the_failing_hindsight_estimates(case):
    problem, D = case
    nodes = hindsight_nodes(problem, D)
    bound = min(MAX_LEN, max(len(n.stream) for n in nodes))
    H, checked = naive(problem, D, problem.scope, bound)
    texts = [s.text for s in problem.stipulations]
    stips = [f"later({texts[0]})", f"later(1, {texts[-1]})"]
    prob = _with(problem, stips)
    res = hindsight_violations(prob, D)
    for stip, k in zip(prob.stipulations, (None, 1)):
        holds = stip.formula.evaluate
        expected = {est for (u, x), est in H.items() if x in checked
                    and (k is None or len(x) - len(u) <= k) and not holds(est, prob.groups)}
        got = {v.estimate for v in res if v.stipulation == stip}
        assert expected <= got
        for v in res:
            if v.stipulation == stip and len(v.stream) <= bound:
                assert H[(v.earlier_stream, v.stream)] == v.estimate
                assert v.stream in checked
                assert not holds(v.estimate, prob.groups)
    assert check(prob, D).ok == (not res)
    assert {_key(v) for v in check(prob, D).violations} == {_key(v) for v in res}


@settings(max_examples=60, deadline=None)
@given(problems(scopes=(EXECUTED,)))
def test_scope_executed_checks_only_what_the_plan_can_produce(case):
    problem, D = case
    text = problem.stipulations[0].text
    prob = _with(problem, [f"later({text})"])
    H, p_streams = naive(problem, D, EXECUTED, 6)
    executed = check(prob, D, scope=EXECUTED, witnesses=False)
    divulged = check(prob, D, scope=DIVULGED, witnesses=False)
    assert {v.estimate for v in executed.violations} <= {v.estimate for v in divulged.violations}
    for v in executed.violations:
        if len(v.stream) <= 6:
            assert v.stream in p_streams
    f = prob.stipulations[0].formula
    expected = {est for (u, x), est in H.items() if x in p_streams
                and not f.evaluate(est, prob.groups)}
    assert expected <= {v.estimate for v in executed.violations}


# -- a hand-made example: the ordinary estimates never reveal, hindsight does ------------

W = PGraph.build({"w0": ACT, "w1": OBS, "w2": OBS, "w3": ACT, "w4": ACT}, ["w0"],
                 [("w0", "w1", "a"), ("w0", "w2", "b"), ("w1", "w3", "x"), ("w2", "w4", "y"),
                  ("w1", "w4", "z"), ("w2", "w3", "z")])
SECRET = "not only(w1) & not only(w2)"


def _hand(stipulations, h=None, observer=PERFECT):
    return Problem(W, frozenset({"w3", "w4"}), W, frozenset({"w3", "w4"}),
                   disclosure={"b": "a"} if h is None else h, observer=observer,
                   stipulations=tuple(Stipulation(t, parse(t)) for t in stipulations))


def test_hindsight_reveals_what_the_current_estimate_hides():
    assert check(_hand([SECRET]), W).ok
    res = check(_hand([f"later({SECRET})"]), W)
    assert not res.ok
    found = {(v.earlier_stream, v.stream, v.estimate) for v in res.violations}
    assert found == {(("a",), ("a", "x"), frozenset({"w1"})),
                     (("a",), ("a", "y"), frozenset({"w2"}))}
    v = next(v for v in res.violations if v.stream == ("a", "x"))
    assert v.executions == (("a", "x"),)
    assert v.state == frozenset({("w3", "w3")})
    # z keeps the secret: it is emitted in both w1 and w2
    assert hindsight_estimate(_hand([]), W, ("a",), ("a", "z")) == frozenset({"w1", "w2"})
    # with b disclosed as itself, the secret is out at once and later adds nothing new
    now = check(_hand([SECRET], h={}), W)
    later = check(_hand([f"later({SECRET})"], h={}), W)
    assert {v.estimate for v in now.violations} == {v.estimate for v in later.violations}


def test_later_zero_and_later_one_on_the_example():
    assert check(_hand([f"later(0, {SECRET})"]), W).ok
    assert not check(_hand([f"later(1, {SECRET})"]), W).ok


def test_json_and_violation_fields():
    res = check(_hand([SECRET, f"later(1, {SECRET})", "not w4"]), W)
    js = res.to_json()
    kinds = {(v["stipulation"], tuple(v["earlier_stream"]) if v["earlier_stream"] is not None
              else None) for v in js["violations"]}
    assert (f"later(1, {SECRET})", ("a",)) in kinds
    assert ("not w4", None) in kinds
    for v in js["violations"]:
        assert {"stipulation", "state", "stream", "estimate", "executions",
                "earlier_stream"} <= set(v)


def test_later_needs_the_perfect_observer():
    with pytest.raises(InputError) as info:
        check(_hand([f"later({SECRET})"]), W, observer=WORLD)
    assert info.value.key == "observer" and "perfect" in info.value.message
    with pytest.raises(InputError):
        check(_hand([f"later({SECRET})"], observer=WORLD), W)
    assert check(_hand([SECRET], observer=WORLD), W).ok is not None   # no later: fine
    assert is_hindsight(Stipulation("later(a)", parse("later(a)")))
    assert not is_hindsight(Stipulation("a", parse("a")))


def test_no_later_stipulation_means_no_hindsight_violation():
    assert hindsight_violations(_hand([SECRET]), W) == ()


def test_max_steps_bounds_the_construction():
    p = _hand([])
    all_nodes = hindsight_nodes(p, W)
    assert max(n.steps for n in all_nodes) == 1
    zero = hindsight_nodes(p, W, max_steps=0)
    assert {n.steps for n in zero} == {0}
    assert {n.estimate for n in zero} == {n.estimate for n in all_nodes if n.steps == 0}


def test_singleton_estimates_are_not_expanded():
    for n in hindsight_nodes(_hand([]), W):
        if n.steps > 0:
            # every expanded parent had two candidates: here only the start after 'a'
            assert n.earlier_stream == ("a",)


# -- the wheelchair example (MODEL §7) ---------------------------------------------------

def test_wheelchair_plan_and_closure_in_hindsight():
    prob = load_problem(WHEELCHAIR / "problem.json")
    prob = _with(prob, ["later(not only(guest_M))", "later(not only(guest_S))"])
    assert not check(prob, prob.plan).ok
    from synth.files.io import divulged_from_spec
    assert check(prob, divulged_from_spec(prob, ["closure"])).ok


# -- files and the command line ----------------------------------------------------------

def _write_problem(tmp_path, stipulations, observer="perfect"):
    data = json.loads((WHEELCHAIR / "problem.json").read_text())
    for key in ("world", "plan"):
        data[key] = str(WHEELCHAIR / data[key])
    data["observer"] = observer
    data["stipulations"] = stipulations
    path = tmp_path / "p.json"
    path.write_text(json.dumps(data))
    return path


def test_load_rejects_later_with_another_observer(tmp_path):
    path = _write_problem(tmp_path, ["not only(guest_M)", "later(2, not only(guest_M))"],
                          observer="world")
    with pytest.raises(InputError) as info:
        load_problem(path)
    e = info.value
    assert e.file == str(path) and e.key == "stipulations[1]"
    assert e.value == "later(2, not only(guest_M))" and "perfect" in e.message


def test_load_reports_a_misplaced_later_with_its_column(tmp_path):
    path = _write_problem(tmp_path, ["not only(guest_M) & later(yard)"])
    with pytest.raises(InputError) as info:
        load_problem(path)
    assert info.value.key == "stipulations[0]" and info.value.column == 21


def test_cli_check_shows_both_streams(tmp_path):
    path = _write_problem(tmp_path, ["later(not only(guest_M))"])
    runner = CliRunner()
    res = runner.invoke(app, ["check", str(path), "--json"])
    assert res.exit_code == 1, res.output
    js = json.loads(res.stdout)
    assert js["violations"] and all(v["earlier_stream"] is not None for v in js["violations"])
    human = runner.invoke(app, ["check", str(path), "--divulged", "plan"])
    assert human.exit_code == 1 and "earlier stream" in human.stdout
    ok = runner.invoke(app, ["check", str(path), "--divulged", "closure"])
    assert ok.exit_code == 0 and "earlier stream" not in ok.stdout
    bad = runner.invoke(app, ["check", str(_write_problem(tmp_path, ["later(a"]))])
    assert bad.exit_code == 2 and "Traceback" not in bad.output


def test_later_parses_into_a_stipulation_whose_formula_is_later():
    f = parse("later(2, not only(guest_M))")
    assert isinstance(f, Later) and f.k == 2


# -- overrides, edge cases ---------------------------------------------------------------

# W cycles w0 -a-> w1 -x-> w0; P unrolls it twice, so the same observer state is
# reached with different plan states: one triple set, several (world, P) sets.
CYCLE = PGraph.build({"w0": ACT, "w1": OBS}, ["w0"], [("w0", "w1", "a"), ("w1", "w0", "x")])
UNROLLED = PGraph.build({f"p{i}": ACT if i % 2 == 0 else OBS for i in range(5)}, ["p0"],
                        [(f"p{i}", f"p{i + 1}", "a" if i % 2 == 0 else "x") for i in range(4)])


def _cycle(texts, scope=EXECUTED, observer=PERFECT):
    return Problem(CYCLE, frozenset({"w0"}), UNROLLED, frozenset({"p4"}), scope=scope,
                   observer=observer,
                   stipulations=tuple(Stipulation(t, parse(t)) for t in texts))


def test_one_violation_per_triple_set_whatever_the_plan_state():
    plain = check(_cycle(["not w0"]), CYCLE)
    later = check(_cycle(["later(0, not w0)"]), CYCLE)
    assert [(v.stream, v.estimate) for v in plain.violations] == [((), frozenset({"w0"}))]
    assert [(v.earlier_stream, v.stream, v.estimate) for v in later.violations] == \
        [((), (), frozenset({"w0"}))]
    unbounded = check(_cycle(["later(not w0)"]), CYCLE)
    assert len(unbounded.violations) == 1
    # with scope divulged every stream is checked, still one triple set
    assert len(check(_cycle(["later(not w0)"], scope=DIVULGED), CYCLE).violations) == 1
    # one node per (triple set, plan states), for the five streams P can produce
    nodes = hindsight_nodes(_cycle([]), CYCLE)
    assert [n.stream for n in nodes] == [("a", "x") * (i // 2) + ("a",) * (i % 2)
                                         for i in range(5)]
    assert len({n.triples for n in nodes}) == 2


def test_scope_and_observer_overrides():
    prob = _cycle(["later(not w0)"], scope=DIVULGED, observer=WORLD)
    # hindsight_nodes and hindsight_violations use the perfect observer whatever the problem says
    assert len(hindsight_nodes(prob, CYCLE)) == 2
    assert len(hindsight_nodes(prob, CYCLE, scope=EXECUTED)) == 5
    assert len(hindsight_nodes(prob.with_(scope=EXECUTED), CYCLE, scope=DIVULGED)) == 2
    stop = Problem(CYCLE, frozenset(), PGraph.build({"p0": ACT}, ["p0"], []), frozenset(),
                   stipulations=(Stipulation("later(not w1)", parse("later(not w1)")),))
    # P stops at once: only ε is executed; with scope divulged w1 is seen too
    assert hindsight_violations(stop, CYCLE, scope=EXECUTED) == ()
    found = hindsight_violations(stop, CYCLE)
    assert [(v.earlier_stream, v.stream, v.estimate, v.executions) for v in found] == \
        [(("a",), ("a",), frozenset({"w1"}), ())]
    assert found == hindsight_violations(stop.with_(scope=EXECUTED), CYCLE, scope=DIVULGED)
    assert check(stop, CYCLE, scope=EXECUTED).ok and not check(stop, CYCLE).ok


def test_hindsight_estimate_of_streams_outside_the_language():
    p = _hand([])
    assert hindsight_estimate(p, W, ("nope",), ("nope",)) == frozenset()
    assert hindsight_estimate(p, W, ("a", "x", "x"), ("a", "x", "x", "y")) == frozenset()
    with pytest.raises(ValueError, match="not a prefix"):
        hindsight_estimate(p, W, ("a",), ())
