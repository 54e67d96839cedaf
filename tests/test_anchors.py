"""Anchored numbering of D in the ``sat`` encoding (``encodings/sat.md``, family 3),
and its forms in ``cpsat`` and ``ilp``.

The lower bound's clique (``plan_clique``) names executions of L(P) ∩ L(W) that
every D maps to distinct vertices; the ``sat`` model of the first sizes numbers
D by them instead of breadth first.  Checked here: every D that keeps a set of
executions apart has a numbering the anchored model accepts (and none when two
share a vertex), the clique is kept apart by every valid D, and the whole
search with anchors at every size agrees with enumeration.
"""

from __future__ import annotations

import itertools
import random
from collections import Counter, deque

import pytest

import synth.synthesis.divulged as divulged
from synth.bench.families import corridor_problem, corridor_variant
from synth.encodings.instance import build_instance
from synth.encodings.cpsat import CpSatEncoding
from synth.encodings.ilp import IlpEncoding
from synth.encodings.sat import SatEncoding
from synth.inference.verify import verify
from synth.model.formula import parse
from synth.model.pgraph import ACT
from synth.model.problem import Stipulation
from synth.synthesis.divulged import find_divulged
from synth.synthesis.strategy import plan_clique

from .test_general_plans import general_problem
from .test_synthesis import MAX_D, _as_pgraph, _trimmed, all_small_d, brute_force, \
    reproducer, tiny_problem


def _executions(inst, longest: int = 4) -> list:
    """The words (event indices) of L(P) ∩ L(W) up to ``longest`` events, shortest first."""
    J = inst.joint
    out, queue = [], deque([(J.initial, ())])
    while queue:
        j, word = queue.popleft()
        out.append(word)
        if len(word) < longest:
            for k in J.outgoing[j]:
                _, e, j2 = J.edges[k]
                queue.append((j2, word + (e,)))
    return out


def _end(inst, edges: dict, word: tuple) -> int | None:
    d = 0
    for e in word:
        d = edges.get((d, inst.events[e]))
        if d is None:
            return None
    return d


def _valid_ds(problem, plausible: bool, allow_equal: bool) -> list:
    """The distinct trimmed D's with at most MAX_D vertices that verify."""
    cands = all_small_d(problem)
    if cands is None:
        return []
    out = {}
    for types, delta in cands:
        key = _trimmed(problem.world, types, delta)
        if key not in out:
            out[key] = verify(problem, _as_pgraph(*key), plausible=plausible,
                              allow_equal=allow_equal, witnesses=False).ok
    return [key for key, ok in out.items() if ok]


def _accepts(inst, key, anchors, capacity: int, flags, count: bool = False):
    """Whether the anchored model, with no stream cut, has D = ``key`` under some
    numbering that keeps vertex 0 (D's initial vertex) in place; with ``count``, under
    how many."""
    types, edges = key
    n = len(types)
    enc = SatEncoding(inst, capacity, anchors=anchors, **flags)
    found = 0
    try:
        for perm in itertools.permutations(range(1, capacity), n - 1):
            place = (0,) + perm
            lits = [enc.u(d) if d < n else -enc.u(d) for d in range(capacity)]
            lits += [enc.a(place[d]) if types[d] == ACT else -enc.a(place[d]) for d in range(n)]
            present = {(place[d], inst.event_index(e), place[d2]) for d, e, d2 in edges}
            lits += [enc.delta(d, e, d2) if (d, e, d2) in present else -enc.delta(d, e, d2)
                     for d in range(capacity) for e in range(len(inst.events))
                     for d2 in range(capacity)]
            if enc.cnf.solve(lits, None):
                found += 1
                if not count:
                    break
        return found if count else found > 0
    finally:
        enc.close()


def _accepts_cpsat(inst, key, anchors, capacity: int, flags, count: bool = False):
    """As :func:`_accepts`, for the ``cpsat`` model (one model per numbering)."""
    types, edges = key
    n = len(types)
    found = 0
    for perm in itertools.permutations(range(1, capacity), n - 1):
        place = (0,) + perm
        enc = CpSatEncoding(inst, capacity, anchors=anchors, **flags)
        target = {(place[d], inst.event_index(e)): place[d2] for d, e, d2 in edges}
        for d in range(capacity):
            for e in range(len(inst.events)):
                enc.model.add(enc.succ[d, e] == target.get((d, e), -1))
        for d in range(n):
            enc.model.add(enc.act[place[d]] == int(types[d] == ACT))
        if enc.solve(n):
            found += 1
            if not count:
                break
    return found if count else found > 0


def _accepts_ilp(inst, key, anchors, capacity: int, flags, count: bool = False):
    """As :func:`_accepts`, for the ``ilp`` model (D fixed by the bounds of its binaries)."""
    types, edges = key
    n = len(types)
    enc = IlpEncoding(inst, capacity, anchors=anchors, **flags)
    found = 0
    for perm in itertools.permutations(range(1, capacity), n - 1):
        place = (0,) + perm
        present = {(place[d], inst.event_index(e), place[d2]) for d, e, d2 in edges}
        for (d, e, d2), x in enc.delta.items():
            v = int((d, e, d2) in present)
            x.SetBounds(v, v)
        for d in range(capacity):
            enc.a[d].SetBounds(0, 1)
        for d in range(n):
            v = int(types[d] == ACT)
            enc.a[place[d]].SetBounds(v, v)
        if enc.solve(n):
            found += 1
            if not count:
                break
    enc.close()
    return found if count else found > 0


def test_a_d_that_keeps_executions_apart_has_an_anchored_numbering():
    """For valid D's of tiny problems and random sets of executions: the anchored model
    accepts D exactly when D maps the set to distinct vertices, with or without the
    empty execution among them and with a spare vertex slot or none."""
    rng = random.Random(7)
    seen = Counter()
    for seed in range(60):
        problem = tiny_problem(seed, "perfect", ("divulged", "executed")[seed % 2])
        inst = build_instance(problem)
        flags = dict(plausible=bool(seed % 3 == 0), allow_equal=True)
        words = _executions(inst)
        for key in _valid_ds(problem, **flags)[:3]:
            edges = {(d, e): d2 for d, e, d2 in key[1]}
            ends = {w: _end(inst, edges, w) for w in words}
            for _ in range(4):
                chosen = rng.sample(words, min(len(words), rng.randint(1, len(key[0]) + 1)))
                apart = len({ends[w] for w in chosen}) == len(chosen)
                capacity = len(key[0]) + rng.randint(0, 1)
                got = _accepts(inst, key, chosen, capacity, flags)
                assert got == apart, reproducer(problem, D=key, anchors=chosen,
                                                capacity=capacity, **flags)
                if seen["apart"] + seen["shared"] < 150:      # the cpsat model, more slowly
                    assert _accepts_cpsat(inst, key, chosen, capacity, flags) == apart, \
                        reproducer(problem, D=key, anchors=chosen, capacity=capacity,
                                   encoding="cpsat", **flags)
                    seen["cpsat"] += 1
                    seen["cpsat, no anchor at 0"] += apart and 0 not in {ends[w] for w in chosen}
                if seen["apart"] + seen["shared"] < 100:      # and the ilp model
                    assert _accepts_ilp(inst, key, chosen, capacity, flags) == apart, \
                        reproducer(problem, D=key, anchors=chosen, capacity=capacity,
                                   encoding="ilp", **flags)
                    seen["ilp"] += 1
                    seen["ilp, no anchor at 0"] += apart and 0 not in {ends[w] for w in chosen}
                if apart and len(chosen) == len(key[0]) == capacity:
                    # every vertex an anchor's: one numbering only, in either model
                    assert _accepts(inst, key, chosen, capacity, flags, count=True) == 1
                    assert _accepts_cpsat(inst, key, chosen, capacity, flags, count=True) == 1
                    assert _accepts_ilp(inst, key, chosen, capacity, flags, count=True) == 1
                    seen["one numbering"] += 1
                seen["apart" if apart else "shared"] += 1
                seen["no empty word" if () not in chosen and apart else "empty word"] += 1
    assert seen["apart"] >= 100 and seen["shared"] >= 25 and seen["cpsat"] >= 100, seen
    assert seen["cpsat, no anchor at 0"] >= 10 and seen["one numbering"] >= 10, seen
    assert seen["ilp"] >= 80 and seen["ilp, no anchor at 0"] >= 5, seen
    assert seen["no empty word"] >= 20, seen


def _complete_d(rng: random.Random, inst, n: int):
    """A random D with n vertices (vertex 0 of W's initial type, every type present)
    that has every event of its type at every vertex, so it covers every plan; as
    (types, edges) like ``_trimmed``'s keys."""
    first = ACT if inst.initial_act else "obs"
    other = "obs" if first == ACT else ACT
    types = (first, other) + tuple(rng.choice((ACT, "obs")) for _ in range(n - 2))
    edges = []
    for d, t in enumerate(types):
        targets = [j for j in range(n) if types[j] != t]
        for e, is_action in zip(inst.events, inst.is_action):
            if is_action == (t == ACT):
                edges.append((d, e, rng.choice(targets)))
    return types, tuple(edges)


def test_anchored_numbering_of_larger_ds_and_branching_executions():
    """As above on D's of 4–5 vertices that cover everything, with executions of
    branching plans (not prefixes of one another): the anchored model accepts D
    exactly when D keeps the chosen executions apart."""
    rng = random.Random(11)
    seen = Counter()
    for seed in range(40):
        problem = general_problem(seed, "perfect", "divulged")
        inst = build_instance(problem)
        words = _executions(inst, longest=5)
        if len({len(w) for w in words}) == len(words):
            continue                                    # one path: no branching to test
        key = _complete_d(rng, inst, rng.randint(4, 5))
        edges = {(d, e): d2 for d, e, d2 in key[1]}
        for _ in range(3):
            chosen = rng.sample(words, min(len(words), rng.randint(2, len(key[0]))))
            ends = [_end(inst, edges, w) for w in chosen]
            apart = len(set(ends)) == len(chosen)
            got = _accepts(inst, key, chosen, len(key[0]), dict(allow_equal=True))
            assert got == apart, reproducer(problem, D=key, anchors=chosen)
            if seen["apart"] + seen["shared"] < 15:
                assert _accepts_cpsat(inst, key, chosen, len(key[0]),
                                      dict(allow_equal=True)) == apart, \
                    reproducer(problem, D=key, anchors=chosen, encoding="cpsat")
                seen["cpsat"] += 1
                assert _accepts_ilp(inst, key, chosen, len(key[0]),
                                    dict(allow_equal=True)) == apart, \
                    reproducer(problem, D=key, anchors=chosen, encoding="ilp")
                seen["ilp"] += 1
            lengths = [len(w) for w in chosen]
            seen["apart" if apart else "shared"] += 1
            seen["same length"] += len(set(lengths)) < len(lengths)
    assert seen["apart"] >= 10 and seen["shared"] >= 10 and seen["same length"] >= 10, seen
    assert seen["cpsat"] >= 12 and seen["ilp"] >= 12, seen


def test_every_valid_d_keeps_the_clique_apart():
    """The anchors are sound: each valid D (enumerated) maps the clique's executions to
    distinct vertices."""
    checked = 0
    for seed in range(60):
        problem = tiny_problem(seed, "perfect", ("divulged", "executed")[seed % 2])
        inst = build_instance(problem)
        for plausible in (False, True):
            clique = plan_clique(inst, plausible=plausible)
            for key in _valid_ds(problem, plausible, True):
                edges = {(d, e): d2 for d, e, d2 in key[1]}
                ends = [_end(inst, edges, w) for w in clique]
                assert None not in ends and len(set(ends)) == len(ends), \
                    reproducer(problem, D=key, clique=clique, plausible=plausible)
                checked += len(clique) >= 2
    assert checked >= 50, checked


@pytest.fixture
def anchors_everywhere(monkeypatch):
    """Anchors from a clique of one execution on, at every size up to MAX_D."""
    monkeypatch.setattr(divulged, "MIN_ANCHORS", 1)
    monkeypatch.setattr(divulged, "ANCHOR_SLACK", MAX_D)


@pytest.mark.parametrize("scope", ("divulged", "executed"))
def test_anchored_search_agrees_with_enumeration(anchors_everywhere, scope):
    outcomes = Counter()
    for seed in range(120):
        problem = (tiny_problem if seed % 2 else general_problem)(seed, "perfect", scope)
        best = brute_force(problem)
        if best is None:
            continue
        for (plausible, allow_equal), bf in best.items():
            flags = dict(plausible=plausible, allow_equal=allow_equal)
            r = find_divulged(problem, max_states=MAX_D, explain=False, **flags)
            got = (r.status, r.states if r.status == "found" else None)
            assert got == (("found", bf) if bf is not None else ("none", None)), \
                reproducer(problem, seed=seed, **flags, brute_force=bf, got=got)
            if r.status == "found":
                assert verify(problem, r.divulged, **flags).ok
            anchored = [s["anchors"] for s in r.steps if s["step"] == "build"]
            outcomes["anchored"] += any(a >= 2 for a in anchored)
            outcomes["found" if bf is not None else "none"] += 1
    assert outcomes["anchored"] >= 10 and outcomes["found"] >= 30, outcomes


@pytest.mark.parametrize("encoding", ("sat", "cpsat", "ilp"))
def test_corridors_are_solved_at_the_clique_size_with_anchors(encoding):
    cases = ((3, 1, 0), (4, 2, 1), (6, 1, 2))
    for length, waits, seed in cases[:{"sat": 3, "cpsat": 2, "ilp": 1}[encoding]]:
        p = corridor_problem(length, waits, seed=seed)
        r = find_divulged(p, explain=False, encoding=encoding)
        k = 2 * (length + waits - 1)
        assert (r.status, r.states, r.optimal) == ("found", k, True)
        assert verify(p, r.divulged).ok
        builds = [s for s in r.steps if s["step"] == "build"]
        assert builds[0]["anchors"] == k, r.steps


def test_capacities_double_up_to_eight_then_grow_by_one():
    assert [divulged.next_capacity(c) for c in (1, 2, 4, 8, 9, 10, 15)] == \
        [2, 4, 8, 9, 10, 11, 16]


@pytest.mark.parametrize("limit", (divulged.DOUBLING_LIMIT, 10 ** 9))
def test_an_optimum_of_ten_without_anchors_is_found_on_a_model_of_its_width(
        monkeypatch, tmp_path, limit):
    """Without the lower bound and anchors (``dimacs``: every size from 1 is
    refuted) a corridor of optimum 10 is solved on models of 1, 2, 4, 8, 9 and 10
    slots, and doubling alone (16 slots after 8) gives the same answer."""
    monkeypatch.setattr(divulged, "DOUBLING_LIMIT", limit)
    p = corridor_problem(4, 2, seed=1)
    r = find_divulged(p, explain=False, dimacs=tmp_path)
    assert (r.status, r.states, r.optimal) == ("found", 10, True)
    assert verify(p, r.divulged).ok
    builds = [s["capacity"] for s in r.steps if s["step"] == "build"]
    assert builds == ([1, 2, 4, 8, 9, 10] if limit == 8 else [1, 2, 4, 8, 16]), r.steps
    assert all(s["anchors"] == 0 for s in r.steps if s["step"] == "build"), r.steps


def test_anchored_and_bfs_numberings_agree_on_corridor_variants(monkeypatch):
    """A second encoding as oracle: anchors from a clique of one execution on, the
    default (cliques of 3 or more, capacities k + 2, k + 4, …), the same with
    capacities k + 1, k + 2, k + 4, …, and BFS alone give one answer (the observer by
    stream cuts, and on every fourth problem by knowledge slots); on every fifth, so
    do ``cpsat`` with anchors and with its BFS form."""
    outcomes = Counter()
    numberings = (("from one", 1, divulged.ANCHOR_SLACK),
                  ("default", divulged.MIN_ANCHORS, divulged.ANCHOR_SLACK),
                  ("slack 1", divulged.MIN_ANCHORS, 1), ("bfs", 10 ** 9, 0))
    for seed in range(100):
        problem = corridor_variant(seed)
        flags = dict(plausible=seed % 3 == 1, allow_equal=seed % 3 == 2,
                     observer_encoding="exact" if seed % 4 == 0 else "cegar")
        answers = {}
        for how, least, slack in numberings:
            monkeypatch.setattr(divulged, "MIN_ANCHORS", least)
            monkeypatch.setattr(divulged, "ANCHOR_SLACK", slack)
            r = find_divulged(problem, max_states=8, explain=False, **flags)
            answers[how] = (r.status, r.states)
            builds = [(s["anchors"], s["capacity"]) for s in r.steps if s["step"] == "build"]
            if how != "bfs" and builds and builds[0][0] >= 3:
                outcomes["anchored"] += 1
                outcomes["grown"] += len({c for _, c in builds}) > 1
                assert all(a == builds[0][0] for a, _ in builds), r.steps
        if seed % 5 == 0:           # cpsat, anchored by default and with BFS
            for how, (_, least, slack) in (("cpsat", numberings[1]), ("cpsat bfs", numberings[3])):
                monkeypatch.setattr(divulged, "MIN_ANCHORS", least)
                monkeypatch.setattr(divulged, "ANCHOR_SLACK", slack)
                r = find_divulged(problem, max_states=8, explain=False, encoding="cpsat",
                                  **flags)
                answers[how] = (r.status, r.states)
                outcomes[how] += any(s["step"] == "build" and s["anchors"] >= 3
                                     for s in r.steps)
        assert len(set(answers.values())) == 1, reproducer(problem, **flags, answers=answers)
        outcomes[answers["bfs"][0]] += 1
    assert outcomes["anchored"] >= 120 and outcomes["grown"] >= 4, outcomes
    assert outcomes["found"] >= 60 and outcomes["none"] >= 10, outcomes
    assert outcomes["cpsat"] >= 8 and outcomes["cpsat bfs"] == 0, outcomes


def test_ilp_with_anchors_agrees_with_sat_by_breadth_first(monkeypatch):
    """``ilp`` numbered by the anchors against ``sat`` numbered breadth first (a
    second encoding and a second numbering as oracle), on small corridor variants
    within five vertices, with and without ``plausible`` and ``allow_equal``."""
    outcomes = Counter()
    for seed in range(24):
        problem = corridor_variant(seed, lengths=(2, 3), waits=(1, 2))
        flags = dict(plausible=seed % 3 == 1, allow_equal=seed % 3 == 2)
        monkeypatch.setattr(divulged, "MIN_ANCHORS", 10 ** 9)
        oracle = find_divulged(problem, max_states=5, explain=False, **flags)
        monkeypatch.setattr(divulged, "MIN_ANCHORS", 3)
        r = find_divulged(problem, max_states=5, explain=False, encoding="ilp", **flags)
        assert (r.status, r.states) == (oracle.status, oracle.states), \
            reproducer(problem, **flags, ilp=(r.status, r.states),
                       sat=(oracle.status, oracle.states))
        if any(s["step"] == "build" and s["anchors"] >= 3 for s in r.steps):
            outcomes["anchored " + r.status] += 1
    assert outcomes["anchored found"] >= 5 and outcomes["anchored none"] >= 1, outcomes


def test_an_explanation_after_an_anchored_none_holds_without_the_anchors(anchors_everywhere,
                                                                         monkeypatch):
    """The anchors rest on every stipulation, and an explanation's trials drop some: a
    `none` found on an anchored model is explained on a BFS one, and one that the lower
    bound gives is shrunk with the bound.  Each explained set of stipulations alone has
    no D within the bound (BFS numbering, no anchors)."""
    explained, paths = 0, Counter()
    for seed in range(100):
        problem = corridor_variant(seed)
        r = find_divulged(problem, max_states=6)
        if r.status != "none" or r.within == "any":
            continue
        paths["bound" if r.message.startswith("every D needs") else "search"] += 1
        builds = [s["anchors"] for s in r.steps if s["step"] == "build"]
        if builds and builds[0]:        # the trials ran on a model rebuilt without anchors
            assert builds[-1] == 0 and len(builds) >= 2, r.steps
        stipulations = {e["stipulation"] for e in r.explanation}
        alone = problem.with_(stipulations=tuple(s for s in problem.stipulations
                                                 if s.text in stipulations))
        monkeypatch.setattr(divulged, "MIN_ANCHORS", 10 ** 9)
        check = find_divulged(alone, max_states=6, explain=False)
        monkeypatch.setattr(divulged, "MIN_ANCHORS", 1)
        assert check.status == "none", reproducer(problem, explanation=list(r.explanation))
        explained += len(stipulations) < len(problem.stipulations)
    assert explained >= 3 and paths["bound"] >= 5 and paths["search"] >= 3, (explained, paths)


def test_ilp_explains_an_anchored_none_on_a_rebuilt_model_as_sat_does():
    """``ilp`` too: a `none` found on its anchored model is explained on a model
    rebuilt without anchors, and the explanation names the stipulations sat's does
    (the first two such corridor variants within four vertices)."""
    explained = 0
    for seed in range(30):
        problem = corridor_variant(seed, lengths=(2, 3), waits=(1, 1))
        r = find_divulged(problem, max_states=4)
        builds = [s["anchors"] for s in r.steps if s["step"] == "build"]
        if r.status != "none" or r.within == "any" or not builds or not builds[0]:
            continue
        q = find_divulged(problem, max_states=4, encoding="ilp")
        assert q.status == "none", reproducer(problem, encoding="ilp")
        assert [s["anchors"] for s in q.steps if s["step"] == "build"] == [builds[0], 0]
        assert sorted(e["stipulation"] for e in q.explanation) == \
            sorted(e["stipulation"] for e in r.explanation), reproducer(problem)
        explained += 1
        if explained == 2:
            break
    assert explained == 2, explained


def test_an_explanation_by_the_bound_is_sound_and_minimal_just_below_it():
    """With ``max_states`` N below the lower bound (one below it, and the bound of each
    smaller set of stipulations), the bound answers `none`; with the stipulations of
    its explanation alone the bound still exceeds N, and without any one of them it
    is N or less."""
    from synth.synthesis.strategy import SafeSubsets, lower_bound
    checked = Counter()
    for seed in range(60):
        problem = corridor_variant(seed)
        extra = "atmost(1, goal_region)" if seed % 2 else "any(goal_region) -> only(goal_region)"
        if extra in {s.text for s in problem.stipulations}:
            extra = "atmost(1, goal_region)"
        problem = problem.with_(stipulations=problem.stipulations + (
            Stipulation(extra, parse(extra)),))
        inst = build_instance(problem)
        stips = problem.stipulations

        def bound(kept):
            return lower_bound(inst, SafeSubsets(kept, problem.groups))
        k = bound(stips)
        sizes = {k - 1} | {bound([s for j, s in enumerate(stips) if j != i])
                           for i in range(len(stips))}
        for N in sorted(n for n in sizes if 2 <= n < k):
            r = find_divulged(problem, max_states=N)
            if r.within == "any":       # refuted before the bound, whatever the size
                break
            assert (r.status, r.impossible_below) == ("none", k), r.steps
            kept = [s for s in stips if s.text in {e["stipulation"] for e in r.explanation}]
            assert bound(kept) > N, reproducer(problem, N=N, kept=[s.text for s in kept])
            for i in range(len(kept)):
                assert bound(kept[:i] + kept[i + 1:]) <= N, reproducer(problem, N=N, drop=i)
            checked["explained"] += 1
            checked["shrunk"] += len(kept) < len(stips)
            checked["at a smaller bound"] += N != k - 1
    assert checked["explained"] >= 30 and checked["shrunk"] >= 10, checked
    assert checked["at a smaller bound"] >= 5, checked


def test_an_explanation_by_the_bound_keeps_a_set_that_no_single_stipulation_replaces():
    """Where no single stipulation lifts the bound above N but several together do
    (and the problem is not refuted at any size): the explanation is a set of two or
    more whose bound exceeds N, minimal, and on some problems a proper subset."""
    from synth.synthesis.strategy import SafeSubsets, lower_bound
    checked = Counter()
    for seed in range(700):
        rng = random.Random(1000 + seed)
        problem = corridor_variant(seed)
        ws = sorted(map(str, problem.world.vertices))
        extra = []
        for _ in range(2):
            S = "{" + ", ".join(rng.sample(ws, rng.randint(1, 3))) + "}"
            extra.append(rng.choice([f"any({S}) -> only({S})", f"atmost(1, {S})",
                                     f"not only({S})"]))
        stips = problem.stipulations + tuple(Stipulation(x, parse(x)) for x in extra)
        problem = problem.with_(stipulations=stips)
        inst = build_instance(problem)

        def bound(kept):
            return lower_bound(inst, SafeSubsets(kept, problem.groups))
        N = bound(stips) - 1
        if N < 2 or max(bound([s]) for s in stips) > N:
            continue
        r = find_divulged(problem, max_states=N)
        if r.within == "any":
            continue
        kept = [s for s in stips if s.text in {e["stipulation"] for e in r.explanation}]
        assert r.status == "none" and len(kept) >= 2 and bound(kept) > N, \
            reproducer(problem, N=N, kept=[s.text for s in kept])
        for i in range(len(kept)):
            assert bound(kept[:i] + kept[i + 1:]) <= N, reproducer(problem, N=N, drop=i)
        checked["explained"] += 1
        checked["proper subset"] += len(kept) < len(stips)
    assert checked["explained"] >= 3 and checked["proper subset"] >= 2, checked
