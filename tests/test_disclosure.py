
from synth.deadline import Deadline
"""``find_disclosure`` (MODEL §4.4) against enumeration of every policy; the CLI command."""

import itertools
import json
import random
import time
from types import MappingProxyType

import pytest
from pysat.solvers import Solver
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

from synth.model.observer import FilterObserver
from synth.bench.generators import random_problem
from synth.cli import app
from synth.encodings.policy import CpSatPolicies, MaxSatPolicies, Space, Term
from synth.errors import InputError
from synth.files.io import divulged_from_spec, load_problem
from synth.inference.observers import check
from synth.model.formula import parse
from synth.model.problem import Stipulation
from synth.synthesis.baseline import exhaustive_divulged
from synth.synthesis.disclosure import (_check_cuts, _cut, _find_cuts, find_disclosure,
                                        policy_map, polarity, relevant_events)

POOL = ("h0", "h1")
FIND_STATES = 2


def with_options(problem, seed: int, events: int = 3):
    """``problem`` with random ``disclosure_options`` on up to ``events`` of its events:
    the own name, labels of a small pool and other events' names, random weights."""
    rng = random.Random(seed)
    names = sorted(problem.events)
    options = {}
    for e in rng.sample(names, min(events, len(names))):
        labels = [e] + rng.sample(POOL + tuple(n for n in names if n != e), rng.randint(1, 2))
        rng.shuffle(labels)
        options[e] = tuple((x, rng.choice((int(x == e), rng.randint(-1, 3)))) for x in labels)
    return problem.with_(disclosure_options=MappingProxyType(options))


def policies(problem):
    """Every policy of the options: (choice, weight)."""
    items = sorted(problem.disclosure_options.items())
    for picks in itertools.product(*(opts for _, opts in items)):
        yield ({e: x for (e, _), (x, _) in zip(items, picks)}, sum(w for _, w in picks))


def under(problem, choice):
    return problem.with_(disclosure=MappingProxyType(policy_map(problem, choice)))


def best_by_enumeration(problem, passes):
    weights = [w for choice, w in policies(problem) if passes(under(problem, choice))]
    return max(weights, default=None)


def problems(observers=("perfect", "world", "filter")):
    return st.builds(lambda seed, observer, scope, merge, opt_seed: (
        random_problem(seed, world_vertices=5, observer=observer, scope=scope,
                       stipulations=2, disclosure="merge" if merge else "identity"), opt_seed),
        st.integers(0, 10**6), st.sampled_from(observers),
        st.sampled_from(("divulged", "executed")), st.booleans(), st.integers(0, 10**6))


def assert_answer(problem, D, r, best):
    if best is None:
        assert r.status == "none" and r.optimal and r.disclosure is None
        return
    assert r.status == "found" and r.optimal and r.verified
    assert r.weight == best == r.bound
    chosen = problem.with_(disclosure=MappingProxyType(r.disclosure))
    assert check(chosen, D, witnesses=False).ok
    assert {e: chosen.h(e) for e in problem.disclosure_options} == dict(r.choice)
    assert Space.of(problem.disclosure_options).weight(r.choice) == r.weight


# ---------------------------------------------------------------- fixed D: the oracle

@settings(max_examples=40, deadline=None, suppress_health_check=list(HealthCheck))
@given(problems(), st.sampled_from(("plan", "world", "closure")))
def test_fixed_divulged_matches_enumeration(case, spec):
    base, opt_seed = case
    problem = with_options(base, opt_seed)
    try:
        D = divulged_from_spec(problem, [spec])
    except InputError:
        return                                      # an empty closure
    best = best_by_enumeration(problem, lambda p: check(p, D, witnesses=False).ok)
    for engine, cuts in (("maxsat", "monotone"), ("cpsat", "monotone"), ("maxsat", "kernel"),
                         ("cpsat", "assignment")):
        assert_answer(problem, D, find_disclosure(problem, divulged=D, engine=engine,
                                                  cuts=cuts), best)


@settings(max_examples=60, deadline=None, suppress_health_check=list(HealthCheck))
@given(problems(), st.sampled_from(("plan", "world")))
def test_every_cut_keeps_every_passing_policy(case, spec):
    """Soundness, directly: no cut derived from a failing policy removes a passing one."""
    base, opt_seed = case
    problem = with_options(base, opt_seed, events=4)
    assert_cuts_sound(problem, divulged_from_spec(problem, [spec]))


@pytest.mark.parametrize("spec", ["plan", "closure", "world"])
def test_cuts_on_the_wheelchair_keep_every_passing_policy(wheelchair, spec):
    full = load_problem(wheelchair / "problem-options.json")
    keep = ("check_M", "go_K", "go_M", "empty", "occ", "fresh_air")
    problem = full.with_(disclosure_options=MappingProxyType(
        {e: full.disclosure_options[e] for e in keep}))
    assert_cuts_sound(problem, divulged_from_spec(problem, [spec]))


def assert_cuts_sound(problem, D):
    space = Space.of(problem.disclosure_options)
    events = relevant_events(problem, D)
    results = [(c, check(under(problem, c), D, witnesses=False)) for c, _ in policies(problem)]
    passing = [c for c, r in results if r.ok]
    for choice, r in results:
        if r.ok:
            continue
        cuts = [c for kind in ("monotone", "kernel")
                for c in _check_cuts(problem, under(problem, choice), space, events, choice,
                                     r.violations, D, kind)]
        cuts += [_cut(kind, space, problem, events, choice)
                 for kind in ("assignment", "kernel", "finer", "coarser")
                 if kind == "assignment" or kind == "kernel" and not isinstance(problem.observer, FilterObserver)
                 or problem.observer.perfect
                 and (kind == "coarser" or problem.scope == "divulged")
                 and all(polarity(v.stipulation.formula)[kind == "coarser"]
                         for v in r.violations)]
        for cut in cuts:
            assert not holds(cut, choice, problem)
            for good in passing:
                assert holds(cut, good, problem), (cut, choice, good)


def holds(cut, choice, problem):
    """The cut's disjunction on a policy (an evaluator independent of the encodings)."""
    def image(e):
        return choice.get(e, problem.h(e))
    return any((image(t.a) == t.b if t.kind == "pick" else image(t.a) == image(t.b))
               == t.positive for t in cut)


# ---------------------------------------------------------------- later(...) honoured

LATER = ("later(not only(g0))", "later(1, not w1)", "later(any(g0) -> only(g0))")


def with_later(problem, text):
    return problem.with_(stipulations=problem.stipulations + (Stipulation(text, parse(text)),))


def test_later_stipulations_are_honoured():
    """Against enumeration with ``check`` (hindsight included), and some instance where
    the later stipulation lowers the best weight (so the test can fail)."""
    lowered = 0
    for seed in range(40):
        base = random_problem(seed, world_vertices=5, stipulations=1)
        if "g0" not in base.groups:
            continue
        problem = with_options(base, seed, events=3)
        D = problem.plan
        later = with_later(problem, LATER[seed % len(LATER)])
        best = best_by_enumeration(later, lambda p: check(p, D, witnesses=False).ok)
        plain = best_by_enumeration(problem, lambda p: check(p, D, witnesses=False).ok)
        assert_answer(later, D, find_disclosure(later, divulged="plan"), best)
        assert_answer(later, D, find_disclosure(later, divulged="plan", engine="cpsat"), best)
        lowered += best != plain
    assert lowered


def test_later_with_find_matches_enumeration_within_the_bound():
    """--divulged find with later(...) (formerly refused): the weight is the best among
    the policies for which enumeration finds a D of at most FIND_STATES vertices
    (``exhaustive_divulged``, verified by ``check`` in hindsight), and ``within`` says
    that bound (or "any"); some instance where the later stipulation lowers it."""
    seen = {"found": 0, "none": 0, "lowered": 0}
    for seed in range(60):
        base = random_problem(seed, world_vertices=4 + seed % 2, stipulations=0,
                              disclosure="merge")
        if "g0" not in base.groups:
            continue
        problem = with_options(base, seed, events=2)
        later = with_later(problem, LATER[seed % len(LATER)])

        def exists(p):
            return exhaustive_divulged(p, max_states=FIND_STATES).status == "found"

        best = best_by_enumeration(later, exists)
        r = find_disclosure(later, divulged="find", max_states=FIND_STATES)
        assert r.within in (FIND_STATES, "any"), seed
        if best is None:
            assert (r.status, r.optimal) == ("none", True), seed
        else:
            assert (r.status, r.weight, r.optimal, r.verified) == ("found", best, True, True), seed
            chosen = later.with_(disclosure=MappingProxyType(r.disclosure))
            assert check(chosen, r.divulged, witnesses=False).ok
            assert r.states == exhaustive_divulged(chosen, max_states=FIND_STATES).states
            assert find_disclosure(later, divulged="find", max_states=FIND_STATES,
                                   engine="cpsat").weight == best
        seen[r.status] += 1
        seen["lowered"] += best != best_by_enumeration(problem, exists)
    assert seen["found"] >= 5 and seen["none"] >= 1 and seen["lowered"] >= 1, seen


@settings(max_examples=10, deadline=None, suppress_health_check=list(HealthCheck))
@given(st.integers(0, 10**6), st.sampled_from(LATER))
def test_later_with_find_never_weighs_more_than_its_present_tense(seed, text):
    """later(φ) implies φ (MODEL §3.1): within one bound, the best weight can only drop."""
    from synth.inference.hindsight import present_tense
    base = random_problem(seed, world_vertices=4 + seed % 2, stipulations=0,
                          disclosure="merge")
    if "g0" not in base.groups:
        return
    later = with_later(with_options(base, seed, events=2), text)
    r = find_disclosure(later, divulged="find", max_states=FIND_STATES)
    plain = find_disclosure(present_tense(later), divulged="find", max_states=FIND_STATES)
    if r.status == "found":
        assert plain.status == "found" and plain.weight >= r.weight
    if plain.status == "none":
        assert r.status == "none"


def revealing_options():
    """tests/test_hindsight_synthesis.revealing() with options for b and x: keeping b
    merged with a and disclosing x as y is the only way; under the heavier policies
    find-divulged's none holds at any size (the knowledge game in hindsight)."""
    from .test_hindsight_synthesis import revealing
    return revealing().with_(disclosure={}, disclosure_options=MappingProxyType(
        {"b": (("a", 0), ("b", 1)), "x": (("x", 1), ("y", 0))}))


def test_later_with_find_is_decided_at_any_size():
    """Formerly bounded by find-divulged's 12: later(not only(w1)) is increasing, so every
    none the cuts rest on holds at any size; a bound comes only from --max-states, when
    the policy's smallest D is larger."""
    r = find_disclosure(revealing_options(), divulged="find")
    assert (r.status, r.weight, r.disclosure) == ("found", 0, {"b": "a", "x": "y"})
    assert r.within == "any" and r.optimal and r.message == ""
    assert r.to_json()["within"] == "any"
    r = find_disclosure(revealing_options(), divulged="find", max_states=3)
    assert (r.status, r.weight, r.within) == ("found", 0, "any")
    r = find_disclosure(revealing_options(), divulged="find", max_states=1)
    assert (r.status, r.within, r.optimal) == ("none", 1, True)
    assert "with a D of at most 1 vertex" in r.message
    assert find_disclosure(revealing_options(), divulged="plan").within is None


def test_later_with_find_on_the_command_line(tmp_path):
    from synth.files.io import problem_to_json
    path = tmp_path / "problem.json"
    path.write_text(json.dumps(problem_to_json(revealing_options())))
    runner = CliRunner()
    r = runner.invoke(app, ["find-disclosure", str(path), "--divulged", "find", "--json",
                            "--max-states", "3"])
    out = json.loads(r.stdout)
    assert r.exit_code == 0, r.stderr
    assert (out["status"], out["weight"], out["within"], out["optimal"]) == \
        ("found", 0, "any", True)
    r = runner.invoke(app, ["find-disclosure", str(path), "--divulged", "find",
                            "--max-states", "1"])
    assert r.exit_code == 1 and "within" in r.stdout and "at most 1 vertex" in r.stdout


# ---------------------------------------------------------------- D found with h

@settings(max_examples=12, deadline=None, suppress_health_check=list(HealthCheck))
@given(problems(observers=("perfect", "world")))
def test_find_matches_enumeration(case):
    base, opt_seed = case
    problem = with_options(base, opt_seed, events=2)
    best = best_by_enumeration(
        problem, lambda p: exhaustive_divulged(p, max_states=FIND_STATES).status == "found")
    r = find_disclosure(problem, divulged="find", max_states=FIND_STATES)
    assert r.within in (FIND_STATES, "any")
    if best is None:
        assert r.status == "none"
        return
    assert (r.status, r.weight, r.optimal, r.verified) == ("found", best, True, True)
    chosen = problem.with_(disclosure=MappingProxyType(r.disclosure))
    assert check(chosen, r.divulged, witnesses=False).ok
    assert r.states == exhaustive_divulged(chosen, max_states=FIND_STATES).states
    cp = find_disclosure(problem, divulged="find", max_states=FIND_STATES, engine="cpsat")
    assert cp.weight == best


def test_find_on_the_wheelchair_matches_enumeration(wheelchair):
    """Five of the wheelchair's options, every policy decided by find_divulged (any size,
    the knowledge game): the loop needs several rounds here, and both engines agree."""
    from synth.synthesis.divulged import find_divulged
    full = load_problem(wheelchair / "problem-options.json")
    keep = ("check_M", "go_K", "go_M", "empty", "occ")
    problem = full.with_(disclosure_options=MappingProxyType(
        {e: full.disclosure_options[e] for e in keep}))
    best = best_by_enumeration(problem, lambda p: find_divulged(p).status == "found")
    for engine in ("maxsat", "cpsat"):
        r = find_disclosure(problem, divulged="find", engine=engine)
        assert (r.status, r.weight, r.optimal, r.verified) == ("found", best, True, True)
        assert r.rounds > 1
        assert check(problem.with_(disclosure=MappingProxyType(r.disclosure)), r.divulged).ok


# ---------------------------------------------------------------- the pieces

@settings(max_examples=100, deadline=None)
@given(st.integers(0, 10**6), st.data())
def test_polarity_is_sound(seed, data):
    """An increasing formula true on E is true on every superset; a decreasing one on
    every subset (brute force over the subsets of a small world)."""
    problem = random_problem(seed, world_vertices=4, stipulations=2)
    vertices = sorted(problem.world.vertices)
    for stip in problem.stipulations:
        inc, dec = polarity(stip.formula)
        small = frozenset(data.draw(st.sets(st.sampled_from(vertices))))
        big = small | frozenset(data.draw(st.sets(st.sampled_from(vertices))))
        f = stip.formula
        if inc and f.evaluate(small, problem.groups):
            assert f.evaluate(big, problem.groups)
        if dec and f.evaluate(big, problem.groups):
            assert f.evaluate(small, problem.groups)


def test_polarity_of_connectives():
    cases = {"a": (True, False), "not a": (False, True), "a & only(b)": (False, False),
             "a | atleast(2, {a, b})": (True, False), "only(a) -> b": (True, False),
             "a -> b": (False, False), "true <-> false": (True, True),
             "later(atmost(1, {a, b}))": (False, True), "false": (True, True),
             "all({a, b}) & any(c)": (True, False), "not (a | only(b))": (False, False)}
    assert {t: polarity(parse(t)) for t in cases} == cases


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 10**6))
def test_engines_agree_with_enumeration_on_random_cuts(seed):
    """Both optimisers return a heaviest policy obeying random cuts (or none)."""
    rng = random.Random(seed)
    events = ["a", "b", "c"]
    labels = ["a", "b", "c", "x"]
    options = {e: tuple((x, rng.randint(-2, 3)) for x in rng.sample(labels, rng.randint(1, 3)))
               for e in events}
    space = Space.of(options)
    cuts = []
    for _ in range(rng.randint(0, 5)):
        cut = []
        for _ in range(rng.randint(0, 3)):
            e, f = rng.sample(events, 2)
            cut.append(Term("pick", e, rng.choice([x for x, _ in options[e]]), rng.random() < .5)
                       if rng.random() < .5 else Term("same", e, f, positive=rng.random() < .5))
        cuts.append(tuple(cut))
    allowed = [w for c, w in (({e: x for e, (x, _) in zip(events, p)}, sum(w for _, w in p))
                              for p in itertools.product(*(options[e] for e in events)))
               if all(any((c[t.a] == t.b if t.kind == "pick" else c[t.a] == c[t.b]) == t.positive
                          for t in cut) for cut in cuts)]
    for cls in (MaxSatPolicies, CpSatPolicies):
        opt = cls(space)
        for cut in cuts:
            opt.add_cut(cut)
        for p in (opt.best(), opt.best(deadline=Deadline(time.monotonic() + 60))):
            if not allowed:
                assert p.status == "none" and p.choice is None
            else:
                assert p.status == "optimal" and p.bound == p.weight == max(allowed)
                assert space.weight(p.choice) == p.weight and set(p.choice) == set(events)
        opt.close()
    # the CNF --certify refutes: satisfiable iff a policy obeying the cuts is heavier
    opt = MaxSatPolicies(space)
    for cut in cuts:
        opt.add_cut(cut)
    weights = sorted({w for p in itertools.product(*(options[e] for e in events))
                      for w in [sum(w for _, w in p)]})
    for w in [weights[0] - 1] + weights:
        with Solver(name="glucose4", bootstrap_with=opt.heavier_cnf(w)) as s:
            assert s.solve() == any(a > w for a in allowed), (seed, w, allowed)


def test_cpsat_stopped_before_a_solution_bounds_by_the_best_weight():
    """CP-SAT reports an objective bound of 0 when stopped before any solution: not a bound."""
    space = Space.of({f"e{i}": ((f"e{i}", 5), ("x", 0)) for i in range(30)})
    opt = CpSatPolicies(space)
    real = opt._cp

    class Stopped:                  # a CP-SAT stopped by its time limit before any solution
        def __init__(self):
            self.parameters = real.CpSolver().parameters

        def Solve(self, model):
            return real.UNKNOWN

        def BestObjectiveBound(self):
            return 0.0

    class Fake:
        def __getattr__(self, name):
            return getattr(real, name)
        CpSolver = Stopped
    opt._cp = Fake()
    p = opt.best(deadline=Deadline(time.monotonic() + 60))
    assert p.status == "unknown" and p.bound == space.best_weight == 150
    # past its deadline it answers unknown, with the same bound, without solving
    opt._cp = real
    p = opt.best(deadline=Deadline(time.monotonic() - 1))
    assert p.status == "unknown" and p.bound == space.best_weight
    assert opt.best(deadline=Deadline(time.monotonic() + 60)).weight == 150


@settings(max_examples=15, deadline=None, suppress_health_check=list(HealthCheck))
@given(problems(), st.sampled_from(("plan", "world")))
def test_certified_answers_match_the_uncertified_ones(case, spec):
    base, opt_seed = case
    problem = with_options(base, opt_seed)
    D = divulged_from_spec(problem, [spec])
    plain = find_disclosure(problem, divulged=D)
    r = find_disclosure(problem, divulged=D, certify=True)
    assert (r.status, r.weight, r.disclosure) == (plain.status, plain.weight, plain.disclosure)
    assert plain.certified is None and plain.certificate is None
    assert r.certified is True and r.certificate["checked"] and r.certificate["proof_lines"] > 0
    assert r.to_json()["certified"] is True


def test_certify_needs_maxsat_and_a_given_d(wheelchair):
    problem = load_problem(wheelchair / "problem-options.json")
    for kw in ({"engine": "cpsat"}, {"divulged": "find"}):
        with pytest.raises(InputError, match="certified answers need"):
            find_disclosure(problem, certify=True, **kw)
    r = CliRunner().invoke(app, ["find-disclosure", str(wheelchair / "problem-options.json"),
                                 "--certify", "--json"])
    out = json.loads(r.stdout)
    assert r.exit_code == 0 and out["certified"] is True and out["weight"] == 8


def test_find_cuts_follow_the_polarity_of_every_stipulation():
    base = with_options(random_problem(0, world_vertices=5), 0, events=4)
    space = Space.of(base.disclosure_options)
    events = relevant_events(base, None)
    kinds = ("finer", "coarser", "kernel", "assignment")
    choice = next(c for c, _ in policies(base)   # one where the four cuts differ
                  if len({_cut(k, space, base, events, c) for k in kinds}) == 4
                  and all(_cut(k, space, base, events, c) for k in kinds))

    def cuts_for(texts, cuts="monotone"):
        problem = base.with_(stipulations=tuple(Stipulation(t, parse(t)) for t in texts))
        return _find_cuts(problem, space, events, choice, cuts)

    def cut(kind):
        return _cut(kind, space, base, events, choice)
    assert cuts_for(["not only(w0)", "any(w1)"]) == [cut("finer")]
    assert cuts_for(["only({w0, w1})", "not w2"]) == [cut("coarser")]
    assert cuts_for(["not only(w0)", "only({w0, w1})"]) == [cut("kernel")]
    assert cuts_for(["true"]) == [cut("finer"), cut("coarser")]
    assert cuts_for(["not only(w0)"], "assignment") == [cut("assignment")]
    assert cuts_for(["not only(w0)"], "kernel") == [cut("kernel")]
    assert cuts_for([]) == [()]
    assert all(cut(k) for k in kinds)


def test_policy_map_writes_the_whole_disclosure():
    problem = load_problem("examples/wheelchair/problem-options.json")
    h = policy_map(problem, {"go_M": "go_M", "occ": "reading", "check_M": "act"})
    assert h["occ"] == "reading" and "go_M" not in h and h["go_K"] == "act"
    assert h["intrude"] == "arrive"


def test_no_options_and_bad_arguments_are_input_errors():
    problem = random_problem(2, world_vertices=4)
    with pytest.raises(InputError, match="disclosure_options"):
        find_disclosure(problem)
    problem = with_options(problem, 2)
    with pytest.raises(InputError, match="engine"):
        find_disclosure(problem, engine="gurobi")
    with pytest.raises(InputError, match="cut"):
        find_disclosure(problem, cuts="best")


# ---------------------------------------------------------------- the wheelchair

def test_wheelchair_discloses_more_than_all_act(wheelchair):
    problem = load_problem(wheelchair / "problem-options.json")
    all_act = {e: ("act" if e in problem.world.actions else problem.h(e))
               for e in problem.disclosure_options}
    today = Space.of(problem.disclosure_options).weight(all_act)
    for spec, engine in (("plan", "cpsat"), ("closure", "maxsat")):
        D = divulged_from_spec(problem, [spec])
        r = find_disclosure(problem, divulged=spec)
        cp = find_disclosure(problem, divulged=spec, engine=engine, cuts="kernel")
        assert r.status == cp.status == "found" and r.weight == cp.weight > today
        chosen = problem.with_(disclosure=MappingProxyType(r.disclosure))
        assert check(chosen, D, witnesses=False).ok
    assert not check(under(problem, all_act), problem.plan, witnesses=False).ok


# ---------------------------------------------------------------- the command line

@pytest.fixture
def run(wheelchair, monkeypatch):
    monkeypatch.chdir(wheelchair)
    runner = CliRunner()
    return lambda *args: runner.invoke(app, [str(a) for a in args], catch_exceptions=False)


def test_cli_found_json_and_output_round_trip(run, tmp_path):
    out = tmp_path / "chosen.json"
    r = run("find-disclosure", "problem-options.json", "--json", "-o", out)
    assert r.exit_code == 0, r.stderr
    obj = json.loads(r.stdout)
    assert obj["status"] == "found" and obj["optimal"] and obj["verified"]
    assert obj["weight"] == obj["bound"] and obj["warnings"] == [] and obj["divulged"] is None
    written = load_problem(out)
    assert dict(written.disclosure) == obj["disclosure"]
    assert check(written, written.plan).ok
    c = run("check", out)
    assert c.exit_code == 0
    human = run("find-disclosure", "problem-options.json", "--engine", "cpsat")
    assert human.exit_code == 0 and "found" in human.stdout
    assert f"{obj['weight']}" in human.stdout


def test_cli_find_gives_d(run):
    r = run("find-disclosure", "problem-options.json", "--divulged", "find", "--json")
    assert r.exit_code == 0, r.stderr
    obj = json.loads(r.stdout)
    assert obj["status"] == "found" and obj["divulged"]["vertices"] and obj["states"]


def test_cli_none(run, wheelchair, tmp_path):
    src = json.loads((wheelchair / "problem-options.json").read_text())
    src["world"] = str(wheelchair / "world.json")
    src["plan"] = str(wheelchair / "plan.json")
    src["stipulations"] = ["not only(at_L_u)"]      # false on the start estimate: every h fails
    path = tmp_path / "hopeless.json"
    path.write_text(json.dumps(src))
    r = run("find-disclosure", path, "--json")
    assert r.exit_code == 1, r.stderr
    obj = json.loads(r.stdout)
    assert obj["status"] == "none" and obj["disclosure"] is None and obj["weight"] is None
    human = run("find-disclosure", path)
    assert human.exit_code == 1 and human.stdout.startswith("none")
    assert "no policy among the options" in human.stdout


def test_cli_divulged_file_is_read_beside_the_problem(run, wheelchair, monkeypatch, tmp_path):
    by_name = json.loads(run("find-disclosure", "problem-options.json", "--json").stdout)
    monkeypatch.chdir(tmp_path)
    r = run("find-disclosure", wheelchair / "problem-options.json", "-d", "plan.json", "--json")
    assert r.exit_code == 0, r.stderr
    assert json.loads(r.stdout)["weight"] == by_name["weight"]


def test_cli_bad_input(run):
    r = run("find-disclosure", "problem.json")
    assert r.exit_code == 2 and "disclosure_options" in r.stderr and "problem.json" in r.stderr
    assert "Traceback" not in r.stderr
    r = run("find-disclosure", "problem-options.json", "--divulged", "nowhere.json")
    assert r.exit_code == 2 and "--divulged" in r.stderr
    r = run("find-disclosure", "problem-options.json", "--engine", "gurobi")
    assert r.exit_code == 2
    r = run("find-disclosure", "missing.json")
    assert r.exit_code == 2 and "missing.json" in r.stderr
    r = run("find-disclosure", "problem-options.json", "-o", "/nonexistent/dir/x.json")
    assert r.exit_code == 2 and "--output" in r.stderr


def test_cli_timeout_is_unknown(run):
    # a microsecond: past the deadline while loading, however fast the machine (0.05 s was
    # enough to finish the whole search on a quiet machine)
    r = run("find-disclosure", "problem-options.json", "--divulged", "world", "--timeout",
            "0.000001", "--json")
    assert r.exit_code == 3, r.stderr
    obj = json.loads(r.stdout)
    assert obj["status"] == "unknown" and not obj["optimal"] and obj["disclosure"] is None
