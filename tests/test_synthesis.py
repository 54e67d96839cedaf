"""find_divulged (MODEL §4) against oracles that share no code with the encodings.

1. Brute force on D: every typed, state-determined D with at most 3 vertices
   over W's events, each judged by ``synth.inference.verify.verify`` (the §3
   algorithms); the smallest valid one must be what ``find_divulged`` finds.
2. Existence at any size (explicit / ``world`` observer): every reached set R
   of M = W ⊗ h⁻¹⟨SDE(I)⟩, realised as a sub-graph D_R and judged by
   ``verify``; a valid R exists iff ``find_divulged`` does not say ``none``
   within ``"any"``.
3. The ``sat`` and ``cpsat`` encodings agree.
4. Every ``found`` D passes ``check`` and ``verify``.
5. The wheelchair examples.
6. Time limits and bad names.
7. Explanations of ``none`` are minimal unsatisfiable sets of stipulations.

The random problems come from :func:`synth.bench.generators.random_problem`; each
oracle counts the problems it really exercised and asserts there were enough,
so that no test passes vacuously.
"""

from __future__ import annotations

import itertools
import json
import threading
from collections import Counter, deque
from functools import lru_cache

import pytest
from hypothesis import given, settings, strategies as st

from synth.errors import InputError
from synth.model.formula import parse
from synth.bench.generators import random_problem
from synth.files.io import load_problem, problem_to_json
from synth.inference.observers import check
from synth.model.pgraph import ACT, OBS, PGraph
from synth.model.problem import Problem, Stipulation
from synth.synthesis import candidates
from synth.synthesis.divulged import find_divulged
from synth.inference.verify import verify

from .conftest import WHEELCHAIR

import synth.encodings.cpsat  # noqa: F401  (the cpsat encoding must import)

OBSERVERS = ("perfect", "world", "filter")
SCOPES = ("divulged", "executed")
FLAGS = [(False, False), (True, False), (False, True), (True, True)]  # (plausible, allow_equal)
SEEDS = 80
MAX_D = 3
MAX_CANDIDATES = 5000       # raw D's enumerated per problem, at most
MAX_FREE_STATES = 10        # M states outside L(P)'s reach, for the R oracle


def tiny_problem(seed: int, observer: str, scope: str) -> Problem:
    """A random tiny problem: 3–5 world vertices, 1–2 actions, 1–2 observations."""
    return random_problem(
        seed, world_vertices=3 + seed % 3, actions=("a", "b")[:1 + (seed % 5 > 0)],
        observations=("x", "y")[:1 + (seed // 2) % 2], branching=2, observer=observer,
        scope=scope, stipulations=1 + (seed // 3) % 2,
        disclosure="merge" if seed % 4 == 3 else "identity")


def reproducer(problem: Problem, **kw) -> str:
    return json.dumps({"problem": problem_to_json(problem), "args": kw})


# ---------------------------------------------------------------- oracle 1: all D


def _trimmed(W: PGraph, types: tuple, delta: dict):
    """The part of D that L(W) ∩ L(D) uses, renumbered breadth-first.

    Written here, not taken from the library: a joint search of W and D (both
    state-determined).  Returns (types, edges) with vertex 0 initial; the
    edge order follows the search, so isomorphic parts give equal keys.
    """
    (w0,) = W.initial
    number = {0: 0}
    order = [0]
    used: dict = {}
    seen = {(w0, 0)}
    queue = deque([(w0, 0)])
    while queue:
        w, d = queue.popleft()
        for e in sorted(W.labels_at(w)):
            d2 = delta.get((d, e))
            if d2 is None:
                continue
            (w2,) = W.succ(w, e)
            used[(d, e)] = d2
            if d2 not in number:
                number[d2] = len(order)
                order.append(d2)
            if (w2, d2) not in seen:
                seen.add((w2, d2))
                queue.append((w2, d2))
    new_types = tuple(types[d] for d in order)
    edges = tuple(sorted((number[d], e, number[d2]) for (d, e), d2 in used.items()))
    return new_types, edges


def _as_pgraph(types: tuple, edges) -> PGraph:
    names = [f"d{i}" for i in range(len(types))]
    return PGraph.build({names[i]: t for i, t in enumerate(types)}, [names[0]],
                        [(names[d], names[d2], e) for d, e, d2 in edges])


def all_small_d(problem: Problem, max_vertices: int = MAX_D):
    """Every typed state-determined D with ≤ ``max_vertices`` vertices over W's
    events, reduced to the distinct parts L(W) ∩ L(D) uses (validity depends
    on L(D) ∩ L(W) only, MODEL §3–§4).  Yields (raw D, trimmed key); ``None``
    when there would be more than ``MAX_CANDIDATES`` raw D's."""
    W = problem.world
    t0 = W.initial_type
    acts = sorted(W.events & W.actions)
    obss = sorted(W.events & W.observations)
    out = []
    for n in range(1, max_vertices + 1):
        for rest in itertools.product((ACT, OBS), repeat=n - 1):
            types = (t0,) + rest
            slots, choices = [], []
            for d, t in enumerate(types):
                targets = [j for j in range(n) if types[j] != t]
                for e in (acts if t == ACT else obss):
                    slots.append((d, e))
                    choices.append([None] + targets)
            count = 1
            for c in choices:
                count *= len(c)
            if len(out) + count > MAX_CANDIDATES:
                return None
            for pick in itertools.product(*choices):
                delta = {s: j for s, j in zip(slots, pick) if j is not None}
                out.append((types, delta))
    return out


def brute_force(problem: Problem, *, raw_checks: int = 0):
    """{(plausible, allow_equal): smallest valid size or None}, or None if too big.

    Each distinct trimmed D is judged once by ``verify(plausible=True,
    allow_equal=False)``; it is valid for the flags (p, ae) iff its failures
    are among those the flags waive.  ``raw_checks`` untrimmed D's are also
    verified, and must fail exactly as their trimmed part does.
    """
    cands = all_small_d(problem)
    if cands is None:
        return None
    W = problem.world
    verdict: dict = {}
    for k, (types, delta) in enumerate(cands):
        key = _trimmed(W, types, delta)
        if key not in verdict:
            v = verify(problem, _as_pgraph(*key), plausible=True, allow_equal=False)
            verdict[key] = set(v.failures)
        if k < raw_checks:
            raw = _as_pgraph(types, [(d, e, d2) for (d, e), d2 in delta.items()])
            v = verify(problem, raw, plausible=True, allow_equal=False)
            assert set(v.failures) == verdict[key], reproducer(problem)
    best = {}
    for flags in FLAGS:
        plausible, allow_equal = flags
        waived = ({"plausible"} if not plausible else set()) | ({"strict"} if allow_equal else set())
        sizes = [len(key[0]) for key, f in verdict.items() if not (f - waived)]
        best[flags] = min(sizes) if sizes else None
    return best


def assert_found_is_sound(problem: Problem, r, plausible: bool, allow_equal: bool, kw) -> None:
    """Oracle 4: a found D is verified, passes check and verify, and has ``states`` vertices."""
    assert r.verified, reproducer(problem, **kw)
    D = r.divulged
    assert D is not None and len(D.vertices) == r.states, reproducer(problem, **kw)
    assert check(problem, D).ok, reproducer(problem, **kw)
    assert verify(problem, D, plausible=plausible, allow_equal=allow_equal).ok, \
        reproducer(problem, **kw)


@pytest.mark.parametrize("scope", SCOPES)
@pytest.mark.parametrize("observer", OBSERVERS)
def test_minimum_matches_brute_force(observer, scope):
    exercised = 0
    outcomes: Counter = Counter()
    for seed in range(SEEDS):
        problem = tiny_problem(seed, observer, scope)
        best = brute_force(problem, raw_checks=25 if seed < 4 else 0)
        if best is None:
            continue
        exercised += 1
        for (plausible, allow_equal), bf in best.items():
            kw = dict(seed=seed, max_states=MAX_D, plausible=plausible, allow_equal=allow_equal)
            r = find_divulged(problem, max_states=MAX_D, plausible=plausible,
                              allow_equal=allow_equal)
            if bf is not None:
                outcomes["found"] += 1
                assert r.status == "found", reproducer(problem, **kw, brute_force=bf)
                assert r.states == bf, reproducer(problem, **kw, brute_force=bf)
                assert r.optimal, reproducer(problem, **kw)
                assert_found_is_sound(problem, r, plausible, allow_equal, kw)
            else:
                outcomes["none"] += 1
                assert r.status == "none", reproducer(problem, **kw, got=r.states)
                assert r.within in (MAX_D, "any"), reproducer(problem, **kw, within=r.within)
    assert exercised >= 15, exercised
    assert outcomes["found"] >= 5 and outcomes["none"] >= 5, outcomes


# ------------------------------------------------------- oracle 2: all reached sets


def plan_states(problem: Problem, model) -> set:
    """The states of M that L(P) ∩ L(W) reaches (computed here, on M's edges)."""
    P = problem.plan
    by_event = {}
    for s, e, t in model.edges:
        by_event.setdefault(s, []).append((e, t))
    events = sorted(problem.world.events)
    start = (frozenset(P.initial), model.initial)
    seen = {start}
    queue = deque([start])
    while queue:
        ps, m = queue.popleft()
        for e, t in by_event.get(m, ()):
            ps2 = frozenset(q for p in ps for q in P.succ(p, events[e]))
            if ps2 and (ps2, t) not in seen:
                seen.add((ps2, t))
                queue.append((ps2, t))
    return {m for _, m in seen}


def all_reached_sets(problem: Problem):
    """Every R ⊆ states(M) with L(P)'s states, each state reached through R,
    as the sub-graph D_R; None when M has more than MAX_FREE_STATES others."""
    from synth.encodings.instance import build_instance
    model = build_instance(problem).model
    W = problem.world
    events = sorted(W.events)
    forced = plan_states(problem, model)
    free = [m for m in range(len(model.states)) if m not in forced]
    if len(free) > MAX_FREE_STATES:
        return None
    out = []
    for k in range(len(free) + 1):
        for extra in itertools.combinations(free, k):
            R = forced | set(extra)
            inside = [(s, e, t) for s, e, t in model.edges if s in R and t in R]
            reach, stack = {model.initial}, [model.initial]
            while stack:
                s = stack.pop()
                for s2, _, t in inside:
                    if s2 == s and t not in reach:
                        reach.add(t)
                        stack.append(t)
            if reach != R:
                continue
            names = {m: f"r{m}" for m in R}
            types = {names[m]: W.types[model.states[m][0]] for m in sorted(R)}
            D = PGraph.build(types, [names[model.initial]],
                             [(names[s], names[t], events[e]) for s, e, t in inside])
            out.append(D)
    return out


def bigger_problem(seed: int, observer: str, scope: str) -> Problem:
    """5–7 world vertices, 3 actions: M is larger, L(P) still covers much of it."""
    return random_problem(1000 + seed, world_vertices=5 + seed % 3, actions=("a", "b", "c"),
                          branching=3, observer=observer, scope=scope,
                          stipulations=1 + seed % 2,
                          disclosure="merge" if seed % 3 == 0 else "identity")


@pytest.mark.parametrize("family,seeds", [(tiny_problem, SEEDS), (bigger_problem, 30)],
                         ids=["tiny", "bigger"])
@pytest.mark.parametrize("scope", SCOPES)
@pytest.mark.parametrize("observer", ("world", "filter"))
def test_existence_matches_reached_sets(observer, scope, family, seeds):
    exercised = 0
    outcomes: Counter = Counter()
    for seed in range(seeds):
        problem = family(seed, observer, scope)
        graphs = all_reached_sets(problem)
        if graphs is None:
            continue
        exercised += 1
        fails = [set(verify(problem, D, plausible=True, allow_equal=False).failures)
                 for D in graphs]
        for plausible, allow_equal in FLAGS:
            kw = dict(family=family.__name__, seed=seed, plausible=plausible,
                      allow_equal=allow_equal)
            waived = ({"plausible"} if not plausible else set()) | \
                ({"strict"} if allow_equal else set())
            sizes = [len(D.vertices) for D, f in zip(graphs, fails) if not (f - waived)]
            r = find_divulged(problem, plausible=plausible, allow_equal=allow_equal)
            if sizes:
                outcomes["exists"] += 1
                assert r.status == "found", reproducer(problem, **kw, smallest_R=min(sizes))
                assert r.states <= min(sizes), reproducer(problem, **kw, smallest_R=min(sizes))
                assert r.optimal, reproducer(problem, **kw)
                assert_found_is_sound(problem, r, plausible, allow_equal, kw)
            else:
                outcomes["none"] += 1
                assert r.status == "none" and r.within == "any", \
                    reproducer(problem, **kw, got=r.status, within=r.within)
    assert exercised >= 15, exercised
    assert outcomes["exists"] >= 5 and outcomes["none"] >= 5, outcomes


# --------------------------------------------------------- oracle 3: sat vs cpsat


@pytest.mark.parametrize("scope", SCOPES)
@pytest.mark.parametrize("observer", OBSERVERS)
def test_sat_and_cpsat_agree(observer, scope):
    compared = 0
    for seed in range(100, 112):
        problem = random_problem(seed, world_vertices=4 + seed % 3, observer=observer,
                                 scope=scope, stipulations=1 + seed % 2,
                                 disclosure="merge" if seed % 3 == 0 else "identity")
        for plausible, allow_equal in ((False, False), (seed % 2 == 0, seed % 3 == 0)):
            kw = dict(seed=seed, max_states=4, plausible=plausible, allow_equal=allow_equal)
            a = find_divulged(problem, max_states=4, plausible=plausible, allow_equal=allow_equal)
            b = find_divulged(problem, max_states=4, plausible=plausible, allow_equal=allow_equal,
                              encoding="cpsat")
            assert (a.status, a.states) == (b.status, b.states), \
                reproducer(problem, **kw, sat=[a.status, a.states], cpsat=[b.status, b.states])
            assert b.encoding == "cpsat" and a.encoding == "sat"
            if a.status == "found":
                assert_found_is_sound(problem, a, plausible, allow_equal, kw)
                assert_found_is_sound(problem, b, plausible, allow_equal, kw)
            compared += 1
    assert compared >= 20


@pytest.mark.parametrize("scope", SCOPES)
def test_exact_and_cegar_agree(scope):
    """The perfect observer's two bounded models, in sat and cpsat, give one answer."""
    compared, found, grown = 0, 0, 0
    for seed in range(200, 300):
        problem = random_problem(seed, world_vertices=6 + seed % 7, observer="perfect",
                                 scope=scope, stipulations=1 + seed % 2,
                                 actions=("a", "b", "c")[:2 + seed % 2],
                                 observations=("x", "y", "z")[:2 + seed % 2], disclosure="merge")
        flags = [(False, False)] + ([(seed % 2 == 0, seed % 3 == 0)] if seed % 4 == 0 else [])
        for plausible, allow_equal in flags:
            kw = dict(seed=seed, plausible=plausible, allow_equal=allow_equal)
            answers = {}
            for encoding in ("sat", "cpsat"):
                for how in ("exact", "cegar"):
                    r = find_divulged(problem, plausible=plausible, allow_equal=allow_equal,
                                      encoding=encoding, observer_encoding=how, explain=False)
                    answers[encoding, how] = (r.status, r.states, r.within)
                    if r.status == "found":
                        assert_found_is_sound(problem, r, plausible, allow_equal, kw)
                        assert r.optimal
                    grown += any(st.get("result") == "more slots" for st in r.steps)
            assert len(set(answers.values())) == 1, reproducer(problem, **kw, answers=str(answers))
            compared += 1
            found += answers["sat", "exact"][0] == "found"
    assert compared >= 100 and found >= 15, (compared, found)
    assert grown >= 2, grown       # some problems needed more than one slot per class


@settings(max_examples=300, deadline=None)
@given(st.lists(st.lists(st.sampled_from("abo"), max_size=4).map(tuple), unique=True,
                max_size=12), st.integers(0, 6))
def test_independent_streams_laws(streams, k):
    """The cuts of a round (``independent_streams``, observations {o}): min(k,
    |streams|) of the streams, each once; those that extend none of the others
    chosen by observations alone come first, in the check's order; one that does
    only once every stream left out does too."""
    obs = frozenset("o")
    out = candidates.independent_streams(streams, k, obs)
    assert len(out) == len(set(out)) == min(k, len(streams)) and set(out) <= set(streams)

    def extends(s, others):
        return any(s[:len(c)] == c and set(s[len(c):]) <= obs for c in others)
    lead = [s for i, s in enumerate(out) if not extends(s, out[:i])]
    assert out[:len(lead)] == lead
    assert lead == sorted(lead, key=streams.index)
    for i, s in enumerate(out):
        if extends(s, out[:i]):
            assert all(extends(x, out[:i]) for x in streams if x not in out), (out, i)
    if streams and k:
        assert out[0] == streams[0]


def test_observation_images():
    """The images only observations have: a grid's ``ok`` and ``bump``; an image
    that an action shares is not one."""
    from synth.bench.families import grid_problem
    from synth.encodings.instance import build_instance
    p = grid_problem(3, 3)
    assert build_instance(p).observation_images == {"ok", "bump"}
    shared = p.with_(disclosure={**p.disclosure, "ok": "vertical"})
    assert build_instance(shared).observation_images == {"bump"}


@pytest.mark.parametrize("wide", [None, 2])
def test_rounds_cut_the_independent_streams(monkeypatch, wide):
    """Each rejected candidate of the perfect observer's refinement gets the cuts
    ``independent_streams`` picks from the violations of a check that looks for
    ``cuts_per_round(N)`` × CUT_CHOICE failing observer states, N the model's
    capacity (on grids, whose observation images are ``ok`` and ``bump``, where
    some round skips an extension).  ``wide``: WIDE_MODEL lowered to 2, so that
    the models of 2 slots and more cut WIDE_CUTS streams per round."""
    from synth.bench.families import grid_problem
    from synth.encodings.sat import SatEncoding
    if wide is not None:
        monkeypatch.setattr(candidates, "WIDE_MODEL", wide)
    rounds: list = []               # (violated streams, streams cut, cuts asked) per rejection
    open_round = [False]            # between a rejection and the next solve
    capacity = [0]                  # N of the model solved last
    real_verify, real_add, real_solve = candidates.verify, SatEncoding.add_stream, \
        SatEncoding.solve

    def recording_verify(*a, **kw):
        ver = real_verify(*a, **kw)
        k = candidates.cuts_per_round(capacity[0])
        assert kw["first"] == k * candidates.CUT_CHOICE
        if not ver.ok:
            found = list(dict.fromkeys(x.stream for x in ver.check.violations))
            rounds.append((found, [], k))
            open_round[0] = True
        return ver

    def recording_add(enc, stream):
        if open_round[0] and stream not in enc.streams:
            rounds[-1][1].append(stream)
        return real_add(enc, stream)

    def recording_solve(enc, *a, **kw):
        open_round[0] = False
        capacity[0] = enc.N
        return real_solve(enc, *a, **kw)
    monkeypatch.setattr(candidates, "verify", recording_verify)
    monkeypatch.setattr(SatEncoding, "add_stream", recording_add)
    monkeypatch.setattr(SatEncoding, "solve", recording_solve)
    skipped = most = 0
    for size, seed in ((4, 0), (4, 1), (5, 2)):
        rounds.clear()
        r = find_divulged(grid_problem(size, size, seed=seed), explain=False)
        assert r.status == "found" and r.optimal
        assert rounds
        for found, added, k in rounds:
            assert added == candidates.independent_streams(found, k, frozenset({"ok", "bump"}))
            skipped += added != found[:k]
            most = max(most, len(added))
    assert skipped >= 3, skipped
    # the wide rule cut more than MAX_CUTS_PER_ROUND streams in some round; never otherwise
    assert (most > candidates.MAX_CUTS_PER_ROUND) == (wide is not None), most


# ----------------------------------------------------------------- 5: wheelchair


@lru_cache(maxsize=None)
def wheelchair(name: str) -> Problem:
    return load_problem(WHEELCHAIR / name)


@pytest.mark.parametrize("encoding", ["sat", "cpsat"])
@pytest.mark.parametrize("name", ["problem.json", "problem-quiet-yard.json"])
def test_wheelchair_found(name, encoding):
    problem = wheelchair(name)
    r = find_divulged(problem, encoding=encoding)
    assert r.status == "found" and r.verified and r.encoding == encoding
    assert_found_is_sound(problem, r, False, False, {"file": name})
    if name == "problem-quiet-yard.json":
        assert r.optimal


@pytest.mark.parametrize("encoding", ["sat", "cpsat"])
@pytest.mark.parametrize("name,plausible,allow_equal", [
    ("problem.json", False, True),
    ("problem.json", True, False),
    ("problem-quiet-yard.json", False, True),
    ("problem-quiet-yard.json", True, True),
])
def test_wheelchair_variants(name, plausible, allow_equal, encoding):
    problem = wheelchair(name)
    r = find_divulged(problem, encoding=encoding, plausible=plausible, allow_equal=allow_equal)
    assert r.status in ("found", "none")
    if r.status == "found":
        assert_found_is_sound(problem, r, plausible, allow_equal, {"file": name})


def test_wheelchair_sat_and_cpsat_same_size():
    for name in ("problem.json", "problem-quiet-yard.json"):
        a = find_divulged(wheelchair(name))
        b = find_divulged(wheelchair(name), encoding="cpsat")
        assert a.states == b.states


# ------------------------------------------------------- 6: time limit, bad names


def _run_with_guard(fn, seconds=60):
    out = {}

    def target():
        try:
            out["result"] = fn()
        except BaseException as e:   # pragma: no cover - reported below
            out["error"] = e

    t = threading.Thread(target=target, daemon=True)
    t.start()
    t.join(seconds)
    assert not t.is_alive(), "find_divulged did not return after its time limit"
    if "error" in out:
        raise out["error"]
    return out["result"]


@pytest.mark.parametrize("encoding", ["sat", "cpsat"])
@pytest.mark.parametrize("name", ["problem.json", "problem-quiet-yard.json"])
def test_tiny_timeout_is_unknown(name, encoding):
    # a nanosecond: past before the first deadline check on any machine (a millisecond
    # is a twelfth of the whole quiet-yard search today)
    problem = wheelchair(name)
    r = _run_with_guard(lambda: find_divulged(problem, encoding=encoding, timeout=1e-9))
    assert r.status == "unknown"


def test_tiny_timeout_on_random_problems_never_wrong():
    """With a tiny limit the answer is unknown or a correct one, never a hang."""
    for seed in range(6):
        problem = random_problem(seed, observer=OBSERVERS[seed % 3])
        r = _run_with_guard(lambda: find_divulged(problem, timeout=0.001))
        assert r.status in ("unknown", "found", "none")
        if r.status == "found":
            assert r.verified


@pytest.mark.parametrize("kw", [{"encoding": "nope"}, {"encoding": ""},
                                {"solver": "no-such-solver"}, {"max_states": 0},
                                {"encoding": "cpsat", "solver": "minisat22"}])
def test_bad_names_raise_input_error(kw):
    with pytest.raises(InputError):
        find_divulged(wheelchair("problem.json"), **kw)


# ---------------------------------------------------------------- 7: explanations


def contradictory_problem(stipulations, observer="perfect") -> Problem:
    """w0 -a-> w1 -x-> w2 -c-> w4 and w0 -b-> w3, with h(a) = h(b) = m.

    P is w0 -a-> w1 -x-> w2, so every D's estimates include one with w1.
    ``w1 -> w3`` needs b in D (to blur w1 with w3), ``w1 -> not w3`` forbids
    it (and c is another way to dilute P), so together they cannot hold;
    each alone can.
    """
    W = PGraph.build({"w0": ACT, "w1": OBS, "w2": ACT, "w3": OBS, "w4": OBS}, ["w0"],
                     [("w0", "w1", "a"), ("w0", "w3", "b"), ("w1", "w2", "x"),
                      ("w2", "w4", "c")])
    P = PGraph.build({"p0": ACT, "p1": OBS, "p2": ACT}, ["p0"],
                     [("p0", "p1", "a"), ("p1", "p2", "x")])
    return Problem(world=W, goal=frozenset({"w2"}), plan=P, terminal=frozenset({"p2"}),
                   disclosure={"a": "m", "b": "m"}, observer=observer,
                   stipulations=tuple(Stipulation(t, parse(t)) for t in stipulations))


CONTRA = ("w1 -> w3", "atmost(4, {w0, w1, w2, w3, w4})", "w1 -> not w3")


@pytest.mark.parametrize("observer", ["perfect", "world"])
def test_explanation_is_a_minimal_unsatisfiable_subset(observer):
    for keep in range(3):
        alone = contradictory_problem((CONTRA[keep],), observer)
        assert find_divulged(alone).status == "found", CONTRA[keep]
    r = find_divulged(contradictory_problem(CONTRA, observer))
    assert r.status == "none"
    assert r.explanation, "a none result must carry an explanation"
    for item in r.explanation:
        assert set(item) in ({"stipulation", "observer_state"}, {"stipulation", "stream"}), item
        assert item["stipulation"] in CONTRA
    named = sorted({item["stipulation"] for item in r.explanation}, key=CONTRA.index)
    assert named == ["w1 -> w3", "w1 -> not w3"]
    assert find_divulged(contradictory_problem(named, observer)).status == "none"
    for i in range(len(named)):
        fewer = named[:i] + named[i + 1:]
        assert find_divulged(contradictory_problem(fewer, observer)).status != "none", fewer


@pytest.mark.parametrize("observer", OBSERVERS)
def test_random_explanations_are_unsatisfiable_and_minimal(observer):
    """On random problems: the named stipulations alone give none; dropping one does not."""
    checked = 0
    for seed in range(40):
        problem = random_problem(seed, world_vertices=5, observer=observer, stipulations=3,
                                 disclosure="merge" if seed % 2 else "identity")
        r = find_divulged(problem)
        if r.status != "none" or not r.explanation:
            continue
        texts = {s.text: s for s in problem.stipulations}
        named = [t for t in texts if t in {item["stipulation"] for item in r.explanation}]
        sub = problem.with_(stipulations=tuple(texts[t] for t in named))
        kw = dict(seed=seed, explanation=named)
        assert find_divulged(sub).status == "none", reproducer(problem, **kw)
        for i in range(len(named)):
            fewer = problem.with_(stipulations=tuple(texts[t] for t in named[:i] + named[i + 1:]))
            assert find_divulged(fewer).status != "none", \
                reproducer(problem, **kw, dropped=named[i])
        checked += 1
    assert checked >= 3, checked
