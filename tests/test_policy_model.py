"""``find-disclosure --engine cpsat-model`` (MODEL §4.4): the observer under a symbolic h.

Oracles: enumeration of every policy with ``check``, the ``maxsat`` cut loop, and, for
the model itself, every policy fixed in it (exact with as many slots as ``check`` finds
observer states: feasible iff the policy passes; with one slot fewer: infeasible).
"""

import itertools
import json
from types import MappingProxyType

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from synth.bench.generators import random_problem
from synth.encodings.policy import Space
from synth.encodings.policy_model import PolicyModel, knowledge_graph
from synth.errors import InputError
from synth.files.io import divulged_from_spec, load_problem
from synth.inference.observers import check
from synth.inference.streams import stream_search
from synth.synthesis.disclosure import find_disclosure
from tests.test_disclosure import (LATER, assert_answer, best_by_enumeration, policies,
                                   problems, under, with_later, with_options)
from tests.test_disclosure import run  # noqa: F401  (the CLI fixture, in the wheelchair's folder)

ENGINE = "cpsat-model"


def given_d(case, spec, events=3):
    base, opt_seed = case
    problem = with_options(base, opt_seed, events=events)
    try:
        return problem, divulged_from_spec(problem, [spec])
    except InputError:
        return problem, None                        # an empty closure


@settings(max_examples=40, deadline=None, suppress_health_check=list(HealthCheck))
@given(problems(observers=("perfect",)), st.sampled_from(("plan", "world", "closure")))
def test_model_matches_enumeration_and_the_cut_loop(case, spec):
    problem, D = given_d(case, spec)
    if D is None:
        return
    best = best_by_enumeration(problem, lambda p: check(p, D, witnesses=False).ok)
    r = find_disclosure(problem, divulged=D, engine=ENGINE)
    assert_answer(problem, D, r, best)
    assert r.weight == find_disclosure(problem, divulged=D).weight


def test_random_instances_need_slots_and_lose_weight():
    """The sweep the property test samples, made to fail if it tested nothing: some
    optimum needs more than one slot and some lies below the options' best weight."""
    grew = lowered = 0
    for seed, spec in itertools.product(range(30), ("plan", "world")):
        problem = with_options(random_problem(seed, world_vertices=6,
                                              scope=("divulged", "executed")[seed % 2]),
                               seed, events=4)
        D = divulged_from_spec(problem, [spec])
        best = best_by_enumeration(problem, lambda p: check(p, D, witnesses=False).ok)
        r = find_disclosure(problem, divulged=D, engine=ENGINE)
        assert_answer(problem, D, r, best)
        grew += r.status == "found" and "with 1 knowledge" not in r.message
        lowered += best is not None and best < Space.of(problem.disclosure_options).best_weight
    assert grew and lowered


def fixed(problem, graph, choice, K, relaxed):
    model = PolicyModel(problem, graph, Space.of(problem.disclosure_options), K, relaxed)
    for e, x in choice.items():
        if (e, x) in model.h and model.h[e, x] is not True:
            model.model.add(model.h[e, x] == 1)
    return model.solve()


@settings(max_examples=25, deadline=None, suppress_health_check=list(HealthCheck))
@given(problems(observers=("perfect",)), st.sampled_from(("plan", "world")))
def test_every_fixed_policy_is_modelled_exactly(case, spec):
    problem, D = given_d(case, spec, events=2)
    graph = knowledge_graph(problem, D)
    for choice, _ in policies(problem):
        chosen = under(problem, choice)
        ok = check(chosen, D, witnesses=False).ok
        n = max(len(stream_search(chosen, D).states), 1)      # stream states (T, T, Q)
        exact = fixed(problem, graph, choice, n, relaxed=False)
        assert (exact.status == "optimal") == ok, choice
        if ok:
            assert exact.slots == n and not exact.overflow
            assert all(exact.choice[e] == x for e, x in choice.items() if e in graph.events)
            assert exact.weight == Space.of(problem.disclosure_options).weight(exact.choice)
        if n > 1:
            assert fixed(problem, graph, choice, n - 1, relaxed=False).status == "infeasible"
            if ok:                                       # the relaxation keeps every pass
                relaxed = fixed(problem, graph, choice, n - 1, relaxed=True)
                assert relaxed.status == "optimal" and relaxed.overflow


@pytest.mark.parametrize("spec", ["plan"])
def test_wheelchair_agrees_with_maxsat(wheelchair, spec):
    problem = load_problem(wheelchair / "problem-options.json")
    D = divulged_from_spec(problem, [spec])
    r = find_disclosure(problem, divulged=spec, engine=ENGINE)
    assert (r.status, r.optimal, r.verified) == ("found", True, True)
    assert r.weight == r.bound == find_disclosure(problem, divulged=spec).weight
    assert check(problem.with_(disclosure=MappingProxyType(r.disclosure)), D).ok


def test_what_the_model_does_not_cover_is_refused():
    problem = with_options(random_problem(3, world_vertices=5), 3)
    with pytest.raises(InputError, match="given D"):
        find_disclosure(problem, divulged="find", engine=ENGINE)
    for observer in ("world", "filter"):
        other = with_options(random_problem(3, world_vertices=5, observer=observer), 3)
        with pytest.raises(InputError, match="perfect observer") as err:
            find_disclosure(other, engine=ENGINE)
        assert err.value.key == "observer"
    with pytest.raises(InputError, match="cpsat-model"):
        find_disclosure(problem, engine="cpsat-models")


def test_later_stipulations_match_enumeration():
    """``later(...)`` (MODEL §3.1), modelled as φ with no-goods on the policies that fail
    only in hindsight: the optimum is enumeration's with ``check`` in hindsight, on D =
    plan and world, both scopes; made to fail if it tested nothing: some instance where
    the hindsight reading lowers the best weight below the present-tense one (so a
    no-good was needed) and some where it leaves no policy at all."""
    from synth.inference.hindsight import present_tense
    lowered = emptied = 0
    for seed, spec in itertools.product(range(40), ("plan", "world")):
        base = random_problem(seed, world_vertices=5, stipulations=1,
                              scope=("divulged", "executed")[seed % 2])
        if "g0" not in base.groups:
            continue
        problem = with_later(with_options(base, seed, events=3), LATER[seed % len(LATER)])
        D = divulged_from_spec(problem, [spec])
        best = best_by_enumeration(problem, lambda p: check(p, D, witnesses=False).ok)
        flat = best_by_enumeration(present_tense(problem),
                                   lambda p: check(p, D, witnesses=False).ok)
        r = find_disclosure(problem, divulged=D, engine=ENGINE)
        assert_answer(problem, D, r, best)
        lowered += best != flat
        emptied += best is None and flat is not None
    assert lowered and emptied


def test_no_good_excludes_exactly_one_policy():
    """A no-good removes the policy it names (up to the events off G) and no other; one
    that fixes no listed event of G leaves no policy."""
    def fix(model, choice):
        for e, x in choice.items():
            if (e, x) in model.h and model.h[e, x] is not True:
                model.model.add(model.h[e, x] == 1)
        return model.solve().status

    tried = 0
    for seed in (3, 6, 12, 31):
        problem = with_options(random_problem(seed, world_vertices=5), seed, events=2)
        D = problem.plan
        graph = knowledge_graph(problem, D)
        space = Space.of(problem.disclosure_options)
        kept = [choice for choice, _ in policies(problem)
                if check(under(problem, choice), D, witnesses=False).ok]
        K = max(len(stream_search(under(problem, c), D).states) for c in kept)
        for choice in kept:
            assert fix(PolicyModel(problem, graph, space, K, False, excluded=(choice,)),
                       choice) == "infeasible"
        for choice, other in itertools.permutations(kept, 2):
            same = all(other[e] == x for e, x in choice.items() if e in graph.events)
            model = PolicyModel(problem, graph, space, K, False, excluded=(choice,))
            assert fix(model, other) == ("infeasible" if same else "optimal")
            tried += not same
        assert PolicyModel(problem, graph, space, 1, True, excluded=({},)).solve().status \
            == "infeasible"
    assert tried


def test_time_limit_gives_unknown_with_a_bound(wheelchair):
    problem = load_problem(wheelchair / "problem-options.json")
    r = find_disclosure(problem, divulged="world", engine=ENGINE, timeout=1e-6)
    assert r.status == "unknown" and not r.optimal
    assert r.bound == Space.of(problem.disclosure_options).best_weight
    if r.disclosure is not None:
        assert r.verified and check(problem.with_(disclosure=r.disclosure), problem.world).ok


def test_cli_accepts_the_engine_and_refuses_bad_combinations(run):
    r = run("find-disclosure", "problem-options.json", "--engine", ENGINE, "--json")
    assert r.exit_code == 0, r.stderr
    obj = json.loads(r.stdout)
    assert obj["engine"] == ENGINE and obj["status"] == "found" and obj["optimal"]
    assert obj["weight"] == json.loads(run("find-disclosure", "problem-options.json",
                                           "--json").stdout)["weight"]
    human = run("find-disclosure", "problem-options.json", "--engine", ENGINE)
    assert human.exit_code == 0 and "models solved" in human.stdout
    assert "proven with" in human.stdout
    bad = run("find-disclosure", "problem-options.json", "--engine", ENGINE, "-d", "find")
    assert bad.exit_code == 2 and "--engine" in bad.stderr and "Traceback" not in bad.stderr
    bad = run("find-disclosure", "problem-options.json", "--engine", ENGINE, "--certify")
    assert bad.exit_code == 2 and "--certify" in bad.stderr
    text = " ".join(run("find-disclosure", "--help").stdout.split())
    assert "maxsat|cpsat|cpsat-model" in text and "[default: maxsat]" in text


def test_driver_reports_what_it_verified_and_refuses_a_failing_exact_answer(wheelchair,
                                                                            monkeypatch):
    """The driver around the model, with its answers replaced: a time limit after a
    verified policy gives that policy (not proven), and an exact answer that ``check``
    refutes is a bug, never an answer."""
    import synth.encodings.policy_model as pm
    from synth.errors import VerificationError
    problem = load_problem(wheelchair / "problem-options.json")
    good = dict(find_disclosure(problem).choice)
    bad = {e: opts[0][0] for e, opts in problem.disclosure_options.items()}
    space = Space.of(problem.disclosure_options)
    assert not check(under(problem, bad), problem.plan, witnesses=False).ok
    w = space.weight(good)
    monkeypatch.setattr(pm.PolicyModel, "solve", lambda self, deadline=None: pm.ModelAnswer(
        "feasible", good, w, w + 1))
    r = find_disclosure(problem, engine=ENGINE)
    assert (r.status, r.weight, r.bound, r.optimal, r.verified) == ("unknown", w, w + 1,
                                                                    False, True)
    assert dict(r.choice) == good
    monkeypatch.setattr(pm.PolicyModel, "solve", lambda self, deadline=None: pm.ModelAnswer(
        "optimal", bad, space.weight(bad), space.weight(bad)))
    with pytest.raises(VerificationError, match="cpsat-model policy fails the check"):
        find_disclosure(problem, engine=ENGINE)


def test_above_keeps_only_heavier_policies():
    """``above``: the model admits only policies heavier than it, so at the optimum less
    one it finds the optimum and at the optimum it is infeasible."""
    for seed in (3, 6, 12, 31):
        problem = with_options(random_problem(seed, world_vertices=5), seed, events=2)
        graph = knowledge_graph(problem, problem.plan)
        space = Space.of(problem.disclosure_options)
        best = PolicyModel(problem, graph, space, 2, True).solve()
        assert best.status == "optimal"
        lower = PolicyModel(problem, graph, space, 2, True, above=best.weight - 1).solve()
        assert (lower.status, lower.weight) == ("optimal", best.weight)
        assert PolicyModel(problem, graph, space, 2, True,
                           above=best.weight).solve().status == "infeasible"


def test_a_time_limit_while_building_a_model_is_unknown(wheelchair, monkeypatch):
    """The model's gates tick the clock (a passed deadline stops the building), and a
    Timeout while a model is built gives ``unknown`` with the options' best weight as the
    bound; the progress lines name the model, its slots and the bounds known."""
    import time

    import synth.encodings.policy_model as pm
    from synth.deadline import Deadline
    from synth.encodings.instance import Clock
    from synth.errors import Timeout
    problem = load_problem(wheelchair / "problem-options.json")
    graph = knowledge_graph(problem, problem.plan)
    space = Space.of(problem.disclosure_options)
    with pytest.raises(Timeout, match="model building"):
        PolicyModel(problem, graph, space, 2, True,
                    Clock(Deadline(time.monotonic() - 1), "model building", every=1))
    lines: list = []
    find_disclosure(problem, engine=ENGINE, progress=lines.append)
    assert lines[0] == f"relaxed model, 1 knowledge slots (weight ? .. {space.best_weight})"

    class Checking(pm.PolicyModel):                 # the driver's clock, checked at each tick
        def __init__(self, *args):
            args[5].every = 1
            super().__init__(*args)
    monkeypatch.setattr(pm, "PolicyModel", Checking)
    r = find_disclosure(problem, engine=ENGINE, timeout=1e-6)
    assert (r.status, r.optimal, r.disclosure, r.bound) == ("unknown", False, None,
                                                           space.best_weight)
    assert "model building" in r.message


def test_the_driver_keeps_its_documented_rounds(monkeypatch):
    """``_find_by_model``'s rounds, recorded around the real model: each model asks for
    more than the heaviest verified policy so far; a relaxed policy that passes φ but
    fails in hindsight is excluded and the relaxation solved again with the same K; K
    grows to the failing policy's observer states, at least by one, at most to 2K.
    Mode, status and the message of ``none`` are the cut loop's.  Made to fail if it
    tested nothing: a re-solve after a no-good, a growth of K, one by one past K = 2."""
    import synth.encodings.policy_model as pm
    from synth.inference.hindsight import present_tense
    real, calls = pm.PolicyModel, []

    class Spy(real):
        def __init__(self, problem, graph, space, K, relaxed, clock=None, above=None,
                     excluded=()):
            super().__init__(problem, graph, space, K, relaxed, clock, above, excluded)
            self.call = {"K": K, "relaxed": relaxed, "above": above, "excluded": excluded}
            calls.append(self.call)

        def solve(self, deadline=None):
            self.call["answer"] = answer = super().solve(deadline)
            return answer
    monkeypatch.setattr(pm, "PolicyModel", Spy)
    resolved = grown = stepped = 0
    # 141 and 255 (found by a search over seeds 60-259): K grows by one past 2
    for seed, spec in itertools.product([*range(40), 141, 255], ("plan", "world")):
        base = random_problem(seed, world_vertices=5, stipulations=1,
                              scope=("divulged", "executed")[seed % 2])
        problem = with_options(base, seed, events=3)
        if "g0" in base.groups:
            problem = with_later(problem, LATER[seed % len(LATER)])
        D = divulged_from_spec(problem, [spec])
        calls.clear()
        r = find_disclosure(problem, divulged=D, engine=ENGINE)
        cut = find_disclosure(problem, divulged=D)
        assert (r.status, r.mode) == (cut.status, cut.mode)
        if r.status == "none":
            assert r.message == cut.message
        best, grow, cap = None, 2, 2 ** len(knowledge_graph(problem, D).states)
        for now, nxt in zip(calls, calls[1:] + [None]):
            assert now["above"] == best
            if nxt is not None and nxt["K"] != now["K"]:
                K = now["K"]
                assert nxt["K"] == min(max(grow, K + 1), 2 * K, cap)
                grown += 1
                stepped += K >= 2 and nxt["K"] == K + 1
            a = now["answer"]
            if a.choice is None:
                continue
            chosen = problem.with_(disclosure=MappingProxyType(under(problem, a.choice)
                                                               .disclosure))
            passed = check(chosen, D, witnesses=False)
            if passed.ok and (best is None or a.weight > best):
                best = a.weight
            if nxt is None or passed.ok or not now["relaxed"]:
                continue
            flat = check(present_tense(chosen), D, witnesses=False)
            if flat.ok:             # fails only in hindsight: excluded, solved again
                assert (nxt["relaxed"], nxt["K"]) == (True, now["K"])
                assert len(nxt["excluded"]) == len(now["excluded"]) + 1
                resolved += 1
            else:
                grow = len(flat.observer_states)
    assert resolved and grown and stepped


def test_a_bound_above_the_verified_policy_is_proven_by_asking_for_more(monkeypatch):
    """With every relaxed bound one above its policy's weight (still an upper bound, as
    a time-limited solve may report), no bound meets a verified policy: each later model
    asks for more than the heaviest verified policy so far, and the first infeasible
    relaxation proves it optimal: the answers stay those of the real bounds."""
    import synth.encodings.policy_model as pm
    real, calls = pm.PolicyModel, []

    class Looser(real):
        def __init__(self, problem, graph, space, K, relaxed, clock=None, above=None,
                     excluded=()):
            super().__init__(problem, graph, space, K, relaxed, clock, above, excluded)
            calls.append([above, None])

        def solve(self, deadline=None):
            a = super().solve(deadline)
            if self.relaxed and a.weight is not None:
                a = pm.ModelAnswer(a.status, a.choice, a.weight, a.weight + 1, a.overflow,
                                   a.slots)
            calls[-1][1] = a
            return a
    tried = 0
    for seed, spec in itertools.product(range(30), ("plan", "world")):   # as above
        problem = with_options(random_problem(seed, world_vertices=6,
                                              scope=("divulged", "executed")[seed % 2]),
                               seed, events=4)
        D = divulged_from_spec(problem, [spec])
        exact = find_disclosure(problem, divulged=D, engine=ENGINE)
        monkeypatch.setattr(pm, "PolicyModel", Looser)
        calls.clear()
        r = find_disclosure(problem, divulged=D, engine=ENGINE, timeout=20)
        monkeypatch.setattr(pm, "PolicyModel", real)
        assert (r.status, r.weight, r.optimal) == (exact.status, exact.weight, exact.optimal)
        best = None
        for above, a in calls:
            assert above == best
            tried += above is not None
            if a.choice is not None and check(under(problem, a.choice), D,
                                              witnesses=False).ok:
                best = a.weight if best is None else max(best, a.weight)
    assert tried
