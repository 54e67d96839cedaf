"""Every bounded model's own families, checked by the set of D's it admits.

For a tiny problem and each size n, a bounded model (``SatEncoding``,
``CpSatEncoding``, ``IlpEncoding``) is asked for every D with exactly n
vertices: solve, decode, (sat) cut unfounded reachability, verify with
:func:`synth.inference.verify.verify` (which shares no code with the
encodings), block exactly that D, again until unsatisfiable.  The D's found
must be exactly the oracle's: every typed, state-determined D on n vertices
numbered in BFS order (each vertex reached from 0; the sat.md, cpsat.md and
ilp.md numbering) that ``verify`` accepts, each found once.  A family that
admits too much gives a D ``verify`` rejects or a second numbering of one D;
a family that forbids too much loses a D of the oracle's.

The perfect observer's model is a relaxation refined by stream cuts (CEGAR,
as the driver does): a D that fails only its stipulations gets the cuts of its
violated streams and is asked again, a bounded number of times; with knowledge
slots (sat, cpsat) the model is exact and no cut is added.

The same holds for the find-pair families (MODEL §4.3; sat and cpsat): the D's
of a model in mode cover, decoy or plan, of find-divulged's decoy covers, of
the strong-cyclic closure, of step 2's strictly-inside plans in a derived world,
and of the any-size reached sets, each against an oracle built from
synth.inference and synth.model (plan_inside, solves, is_decoy, verify).  Last,
the gates of each back end are checked on every input.
"""

from __future__ import annotations

import itertools
from collections import deque
from functools import lru_cache

import pytest
from ortools.linear_solver import pywraplp
from ortools.sat.python import cp_model

from synth.bench.generators import random_problem
from synth.deadline import NO_DEADLINE
from synth.encodings import DEFAULT_SOLVER
from synth.encodings.cnf import CnfBuilder
from synth.encodings.cpsat import CpSatEncoding, Lits
from synth.encodings.ilp import IlpEncoding, backend
from synth.encodings.instance import build_instance, realise_reached_set, to_pgraph
from synth.encodings.sat import SatEncoding, SatReachedSets
from synth.inference.decoy import BOTTOM, inside_world, is_decoy, plan_inside
from synth.inference.verify import trim_to_world, verify
from synth.model.formula import parse
from synth.model.pgraph import ACT, OBS, PGraph
from synth.model.problem import PERFECT, STRONG, STRONG_CYCLIC, WORLD, Problem, Stipulation
from synth.model.solves import solves
from synth.synthesis.pairs import sinks, verify_pair
from synth.synthesis.strategy import plan_clique

CLASSES = (SatEncoding, CpSatEncoding, IlpEncoding)
FLAGS = [(False, False), (True, False), (False, True), (True, True)]  # (plausible, allow_equal)
N = 3
ROUNDS = 400          # solves per (problem, n), at most: the cuts must converge


def small_problem(seed: int, observer: str):
    """A random problem of 4–6 world vertices, 2 actions, 2 observations, 1 stipulation."""
    return random_problem(seed, world_vertices=4 + seed % 3, actions=("a", "b"),
                          observations=("x", "y"), branching=2, observer=observer,
                          scope=("divulged", "executed")[(seed // 2) % 2], stipulations=1,
                          disclosure="merge" if seed % 4 == 0 else "identity")


def bfs_order(n: int, E: int, delta: dict) -> list:
    """D's vertices in the order a breadth-first search from 0 meets them (events by index)."""
    order, queue = [0], deque([0])
    while queue:
        d = queue.popleft()
        for e in range(E):
            d2 = delta.get((d, e))
            if d2 is not None and d2 not in order:
                order.append(d2)
                queue.append(d2)
    return order


def numbered_ds(inst, n: int):
    """Every typed, state-determined D on n vertices in BFS numbering, as (act, delta).

    An action edge leaves an act vertex for an obs vertex, an observation edge
    an obs vertex for an act vertex; vertex 0 has the world's initial type."""
    E = len(inst.events)
    for rest in itertools.product((True, False), repeat=n - 1):
        act = (inst.initial_act, *rest)
        edges = [(d, e) for d in range(n) for e in range(E) if inst.is_action[e] == act[d]]
        choices = [[None] + [t for t in range(n) if act[t] != act[d]] for d, _ in edges]
        for targets in itertools.product(*choices):
            delta = {k: t for k, t in zip(edges, targets) if t is not None}
            if bfs_order(n, E, delta) == list(range(n)):
                yield act, delta


def key(act, delta) -> tuple:
    return tuple(act), frozenset(delta.items())


def judge(problem, inst, act, delta, plausible, allow_equal):
    D = {"n": len(act), "act": list(act), "delta": delta}
    G = trim_to_world(problem.world, to_pgraph(inst, D))
    return verify(problem, G, plausible=plausible, allow_equal=allow_equal)


def verdict(ver) -> tuple:
    return ver.ok, ver.failures, ver


@lru_cache(maxsize=None)
def oracle(seed: int, observer: str, n: int, plausible: bool, allow_equal: bool) -> frozenset:
    """The D's on n vertices (BFS numbering) that verify accepts."""
    problem = small_problem(seed, observer)
    inst = build_instance(problem)
    return frozenset(key(act, delta) for act, delta in numbered_ds(inst, n)
                     if judge(problem, inst, act, delta, plausible, allow_equal).ok)


def every_d(enc, n: int, judged, limit=None) -> list:
    """The D's of ``enc`` with exactly n vertices, each judged, then blocked (at most
    ``limit`` of them).  ``judged(act, delta)`` is (ok, failures, verification)."""
    E = len(enc.inst.events)
    found = []
    for _ in range(ROUNDS):
        r = enc.solve(n)
        if r is not True:
            assert r is False
            return found
        D = enc.decode()
        assert D["n"] == n
        if enc.cut_unfounded(D):
            continue
        ok, failures, ver = judged(D["act"], D["delta"])
        if not ok:
            # only the relaxation of the perfect observer may propose such a D
            assert enc.inst.perfect and enc.slots is None and failures == ("stipulations",), \
                (enc.name, failures, D)
            for s in dict.fromkeys(x.stream for x in ver.check.violations):
                enc.add_stream(s)
            continue
        found.append(key(D["act"], D["delta"]))
        if len(found) == limit:
            return found
        enc.block(D, [(d, e) for d in range(n) for e in range(E)])
    raise AssertionError(f"{enc.name}: no fixpoint after {ROUNDS} solves")


def renumbered(act, delta) -> tuple:
    """The key of D in BFS numbering; None if some vertex is not reached from 0."""
    delta = dict(delta)
    E = 1 + max((e for _, e in delta), default=0)
    order = bfs_order(len(act), E, delta)
    if len(order) < len(act):
        return None
    new = {d: i for i, d in enumerate(order)}
    return key([act[d] for d in order], {(new[d], e): new[d2] for (d, e), d2 in delta.items()})


def anchor_ends(delta: dict, anchors) -> list:
    """The vertex D's run on each anchor (a word of event indices) ends at."""
    ends = []
    for word in anchors:
        d = 0
        for e in word:
            d = delta[d, e]
        ends.append(d)
    return ends


def anchored_places(delta: dict, anchors) -> list:
    """Where family 3's anchored numbering puts each anchor's end: the anchor that ends
    at 0 (if one does) at 0, those after it at their index, those before it at index + 1."""
    ends = anchor_ends(delta, anchors)
    z = ends.index(0) if 0 in ends else len(anchors)
    return [0 if i == z else i if i > z else i + 1 for i in range(len(anchors))]


def check_exact(cls, seed, observer, plausible, allow_equal, numbering="bfs", capacity=N,
                **options):
    """The D's of ``cls`` per n against the oracle's.  ``numbering``: ``bfs`` (the
    model's numbering is the oracle's), ``spine`` (one numbering per D, another
    one), ``anchors`` (some numbering per D, unreached vertices allowed: a D with
    n vertices exists iff the oracle has one with at most n)."""
    problem = small_problem(seed, observer)
    inst = build_instance(problem)
    counts = []
    for n in range(1, capacity + 1):
        enc = cls(inst, capacity, plausible=plausible, allow_equal=allow_equal, **options)
        found = every_d(enc, n, lambda a, d: verdict(judge(problem, inst, a, d, plausible,
                                                          allow_equal)),
                        limit=20 if numbering == "anchors" else None)
        enc.close()
        want = oracle(seed, observer, n, plausible, allow_equal)
        where = (cls.name, seed, observer, n, plausible, allow_equal, numbering)
        if numbering == "anchors":
            some = any(oracle(seed, observer, k, plausible, allow_equal) for k in range(1, n + 1))
            assert bool(found) == some, where
            for act, delta in found:
                assert anchor_ends(dict(delta), options["anchors"]) == \
                    anchored_places(dict(delta), options["anchors"]), (where, delta)
            continue
        if numbering != "bfs":
            found = [renumbered(*k) for k in found]
        assert len(found) == len(set(found)), (where, "a D found twice")
        assert set(found) == want, (where, sorted(set(found) ^ want, key=str)[:3])
        counts.append(len(want))
    return counts


#: seeds whose oracles differ between the flags and sizes (some empty, some not)
SEEDS = {"world": (31, 35, 38, 41, 51), "filter": (2, 20, 25, 30, 41),
         "perfect": (2, 4, 20, 21, 30, 38)}


@pytest.mark.parametrize("observer", ["world", "filter", "perfect"])
@pytest.mark.parametrize("cls", CLASSES, ids=lambda c: c.name)
def test_every_d_of_each_size_exactly_once(cls, observer):
    total = 0
    for seed in SEEDS[observer]:
        for plausible, allow_equal in FLAGS:
            total += sum(check_exact(cls, seed, observer, plausible, allow_equal))
    assert total >= 10, total          # the oracle was not empty everywhere


@pytest.mark.parametrize("cls", (SatEncoding, CpSatEncoding), ids=lambda c: c.name)
def test_knowledge_slots_admit_exactly_the_d_that_pass(cls):
    """The exact perfect-observer model (family 11): no stream cut, the oracle's D's."""
    total = 0
    for seed in SEEDS["perfect"][:4]:
        inst = build_instance(small_problem(seed, "perfect"))
        slots = {c: 2 for c in range(len(inst.stream_classes.states))}
        for plausible, allow_equal in FLAGS:
            total += sum(check_exact(cls, seed, "perfect", plausible, allow_equal, slots=slots))
    assert total >= 10, total


def test_spine_numbering_is_one_per_d():
    """sat's spine numbering (family 3): each D once, every D of the oracle."""
    total = spined = 0
    for observer in ("perfect", "filter"):
        for seed in SEEDS[observer]:
            inst = build_instance(small_problem(seed, observer))
            if not inst.spine:
                continue
            spined += 1
            for plausible, allow_equal in FLAGS:
                total += sum(check_exact(SatEncoding, seed, observer, plausible, allow_equal,
                                         numbering="spine", spine=inst.spine))
    assert total >= 10 and spined >= 4, (total, spined)


@pytest.mark.parametrize("cls", CLASSES, ids=lambda c: c.name)
def test_anchored_numbering_loses_no_d(cls):
    """Anchors (family 3, anchored numbering) from plan_clique: the sizes still found."""
    anchored = 0
    for seed in SEEDS["perfect"]:
        inst = build_instance(small_problem(seed, "perfect"))
        anchors = plan_clique(inst)
        anchored += len(anchors) > 1
        for plausible, allow_equal in FLAGS:
            # N slots, and as many as anchors (the last anchor has no slot i + 1 then)
            for capacity in {N, max(len(anchors), 1)}:
                check_exact(cls, seed, "perfect", plausible, allow_equal, numbering="anchors",
                            capacity=capacity, anchors=anchors)
    assert anchored >= 2, anchored


@pytest.mark.parametrize("cls", (SatEncoding, CpSatEncoding), ids=lambda c: c.name)
def test_overflow_in_core_says_whether_the_slots_made_it_unsatisfiable(cls):
    """After an unsat exact answer with one slot per class: the assumption "no
    overflow" is in the core iff the relaxation, without it, is satisfiable (when
    it is, every core has it); without knowledge slots it never is."""
    seen = {True: 0, False: 0}
    for seed in SEEDS["perfect"]:
        inst = build_instance(small_problem(seed, "perfect"))
        slots = {c: 1 for c in range(len(inst.stream_classes.states))}
        for plausible, allow_equal in FLAGS:
            plain = cls(inst, N, plausible=plausible, allow_equal=allow_equal)
            enc = cls(inst, N, plausible=plausible, allow_equal=allow_equal, slots=slots)
            unlisted = cls(inst, N, plausible=plausible, allow_equal=allow_equal, slots={})
            for n in range(1, N + 1):   # a class not listed gets one slot
                assert [unlisted.solve(n), unlisted.solve(n, relax=True)] == \
                    [enc.solve(n), enc.solve(n, relax=True)], (cls.name, seed, n)
                assert plain.solve(n) is not None
                assert plain.overflow_in_core() is False
                if enc.solve(n) is not False:
                    continue
                in_core = enc.overflow_in_core()
                relaxed = enc.solve(n, relax=True)
                assert relaxed is not None
                if relaxed:
                    assert in_core is True, (cls.name, seed, n)
                seen[relaxed] += 1
            plain.close()
            enc.close()
            unlisted.close()
    assert seen[True] >= 2 and seen[False] >= 2, seen


# ------------------------------------------------------------------ find-pair


def pair_judge(problem, inst, act, delta, mode):
    """(ok, failures, verification) of D for find-pair in ``mode`` (MODEL §4.3, scope
    divulged, P may equal D): a plan inside D solves the problem (``plan``: D itself
    does), D is a decoy cover (``decoy``), and D passes the stipulations; or, mode
    ``divulged-decoy``, D passes MODEL §4 for the problem's P and is a decoy cover
    (§4.2).  By synth.inference and synth.model alone."""
    D = to_pgraph(inst, {"n": len(act), "act": list(act), "delta": delta})
    if mode != "plan":        # D = P is judged whole: its own actions must be W's
        D = trim_to_world(problem.world, D)
    return judge_pair_graph(problem, D, mode)


def judge_pair_graph(problem, D, mode, allow_equal=True):
    """:func:`pair_judge` of the p-graph D."""
    W, goal, solution = problem.world, problem.goal, problem.solution
    if mode == "divulged-decoy":       # find-divulged --decoy: D a decoy cover of P
        if not is_decoy(W, D, goal, solution):
            return False, ("decoy",), None
        ver = verify(problem, D, allow_equal=True)
        return ver.ok, ver.failures, ver
    P = D if mode == "plan" else plan_inside(W, D, goal, solution)
    if P is None or not solves(W, goal, P, sinks(P), solution).ok:
        return False, ("solves",), None
    if mode == "decoy" and not is_decoy(W, D, goal, solution):
        return False, ("decoy",), None
    ver = verify(problem.with_(plan=P, terminal=sinks(P)), D, allow_equal=allow_equal)
    return ver.ok, ver.failures, ver


def pair_problem(seed: int, observer: str, solution: str, mode: str = "cover"):
    """find-pair searches P: its problem has none (find-divulged --decoy keeps it)."""
    problem = small_problem(seed, observer).with_(solution=solution)
    return problem if mode == "divulged-decoy" else problem.with_(plan=None, terminal=None)


@lru_cache(maxsize=None)
def pair_oracle(seed, observer, solution, mode, n) -> frozenset:
    problem = pair_problem(seed, observer, solution, mode)
    inst = build_instance(problem)
    return frozenset(key(act, delta) for act, delta in numbered_ds(inst, n)
                     if pair_judge(problem, inst, act, delta, mode)[0])


def pair_model(cls, inst, mode: str):
    if mode == "divulged-decoy":
        return cls(inst, N, allow_equal=True, decoy=True)
    return cls(inst, N, allow_equal=True, pair=mode)


PAIR_SEEDS = {"world": (0, 1, 4, 5, 9), "filter": (0, 1, 4, 8, 12),
              "perfect": (1, 4, 5, 9, 13)}


@pytest.mark.parametrize("mode", ["cover", "decoy", "plan", "divulged-decoy"])
@pytest.mark.parametrize("cls", (SatEncoding, CpSatEncoding), ids=lambda c: c.name)
def test_find_pair_models_admit_exactly_the_d_with_a_plan_inside(cls, mode):
    """Families 13 and 14 (green, the policy, the plan inside D, D a plan itself) with
    their lazy cycle cuts, and find-divulged's decoy covers: per n, the D's of the
    model are the oracle's."""
    solution = STRONG
    total = 0
    for observer, seeds in PAIR_SEEDS.items():
        for seed in seeds:
            problem = pair_problem(seed, observer, solution, mode)
            inst = build_instance(problem)
            for n in range(1, N + 1):
                enc = pair_model(cls, inst, mode)
                found = every_d(enc, n, lambda a, d: pair_judge(problem, inst, a, d, mode))
                enc.close()
                want = pair_oracle(seed, observer, solution, mode, n)
                where = (cls.name, mode, solution, observer, seed, n)
                assert len(found) == len(set(found)), (where, "a D found twice")
                assert set(found) == want, (where, sorted(set(found) ^ want, key=str)[:3])
                total += len(want)
    assert total >= 10, total


def loop_world(observer, text: str, solution: str) -> Problem:
    """w0 –a→ o1 –x→ w0, o1 –y→ g (goal); w0 –b→ o2 –x→ w0, o2 –y→ w1 (a dead end);
    w0 –c→ o3 –x→ w3 –c→ o3 (a trap: a cycle that reaches no goal).

    Only a strong-cyclic plan solves it (take a until y comes): the strong and
    the strong-cyclic models must differ (``_green_cyclic``, ``_cut_unreaching``),
    and the trap's cycle is green only for a model that forgets the goal."""
    W = PGraph.build({"w0": ACT, "o1": OBS, "o2": OBS, "g": ACT, "w1": ACT, "o3": OBS,
                      "w3": ACT}, ["w0"],
                     [("w0", "o1", "a"), ("w0", "o2", "b"), ("o1", "w0", "x"), ("o1", "g", "y"),
                      ("o2", "w0", "x"), ("o2", "w1", "y"), ("w0", "o3", "c"),
                      ("o3", "w3", "x"), ("w3", "o3", "c")])
    P = PGraph.build({"p0": ACT, "p1": OBS, "p2": ACT}, ["p0"],
                     [("p0", "p1", "a"), ("p1", "p0", "x"), ("p1", "p2", "y")])
    return Problem(W, frozenset({"g"}), P, frozenset({"p2"}), observer=observer,
                   stipulations=(Stipulation(text, parse(text)),), solution=solution)


@pytest.mark.parametrize("mode", ["cover", "decoy", "divulged-decoy"])
@pytest.mark.parametrize("cls", (SatEncoding, CpSatEncoding), ids=lambda c: c.name)
def test_green_families_of_strong_cyclic_plans(cls, mode):
    """The strong-cyclic closure inside D (cpsat's ``_green_cyclic``, sat's
    ``_cut_unreaching``).  find-pair refuses strong-cyclic problems, so that mode
    ``plan`` (D itself a plan, acyclic) is not asked; find-divulged --decoy is the
    user of these families, the pair modes use the same ones."""
    counts = {}
    for observer in (PERFECT, WORLD):
        for text in ("not w1", "true"):
            for solution in (STRONG, STRONG_CYCLIC):
                problem = loop_world(observer, text, solution)
                if mode != "divulged-decoy":
                    problem = problem.with_(plan=None, terminal=None)
                inst = build_instance(problem)
                for n in range(1, N + 1):
                    want = {key(a, d) for a, d in numbered_ds(inst, n)
                            if pair_judge(problem, inst, a, d, mode)[0]}
                    enc = pair_model(cls, inst, mode)
                    found = every_d(enc, n, lambda a, d: pair_judge(problem, inst, a, d, mode))
                    enc.close()
                    where = (cls.name, mode, observer, text, solution, n)
                    assert len(found) == len(set(found)), (where, "a D found twice")
                    assert set(found) == want, (where, sorted(set(found) ^ want, key=str)[:3])
                    counts[solution] = counts.get(solution, 0) + len(want)
    assert counts[STRONG] == 0 and counts[STRONG_CYCLIC] >= 2, counts


def founded_sets(g):
    """Every set R of the states of g that holds the start and is reached through R."""
    others = [m for m in range(len(g.states)) if m != g.initial]
    for bits in itertools.product((False, True), repeat=len(others)):
        R = {g.initial} | {m for m, b in zip(others, bits) if b}
        seen, stack = {g.initial}, [g.initial]
        while stack:
            for k in g.outgoing[stack.pop()]:
                t = g.edges[k][2]
                if t in R and t not in seen:
                    seen.add(t)
                    stack.append(t)
        if seen == R:
            yield R


@pytest.mark.parametrize("mode", ["cover", "decoy"])
def test_find_pair_at_any_size_agrees_with_every_reached_set(mode):
    """SatReachedSets in find-pair mode (``pair_families``, its policy-cycle cuts and
    ``policy_plan``): it answers yes iff some founded R of M realises a D_R with a plan
    inside (every R tried); the pair it gives passes, its plan solves inside D_R."""
    answers = {True: 0, False: 0}
    for observer in ("world", "filter"):
        for seed in range(30):
            problem = pair_problem(seed, observer, STRONG)
            inst = build_instance(problem)
            if problem.scope != "divulged" or len(inst.model.states) > 11:
                continue       # scope executed: the plan decides which B are checked
            for allow_equal in (True, False):
                exists = any(judge_pair_graph(problem, realise_reached_set(inst, R), mode,
                                              allow_equal)[0]
                             for R in founded_sets(inst.model))
                enc = SatReachedSets(inst, allow_equal=allow_equal, pair=mode)
                r = enc.solve()
                where = (mode, observer, seed, allow_equal)
                if r:
                    D, P = enc.realise(), enc.policy_plan()
                    assert solves(problem.world, problem.goal, P, sinks(P)).ok, where
                    assert verify_pair(problem, P, D, mode, allow_equal) == (), where
                if allow_equal or r is False:    # strict: the oracle's one plan may fail
                    assert r is exists, where
                answers[r] += 1
                enc.close()
    assert answers[True] >= 10 and answers[False] >= 10, answers


@pytest.mark.parametrize("cls", CLASSES, ids=lambda c: c.name)
def test_implies_and_forbid_constrain_the_model(cls):
    """The literal operations of each back end: slot 1 → slot 2 rules out exactly n = 2
    (the slots are a prefix), forbidding slot 2 rules out n = 3.  (ilp's ``implies`` is
    read by no family of its own, so it is checked here.)"""
    checked = 0
    for seed in SEEDS["filter"]:
        inst = build_instance(small_problem(seed, "filter"))
        for plausible, allow_equal in FLAGS:
            free = cls(inst, N, plausible=plausible, allow_equal=allow_equal)
            want = [free.solve(n) for n in range(1, N + 1)]
            free.close()
            enc = cls(inst, N, plausible=plausible, allow_equal=allow_equal)
            enc.implies(enc.slot(1), enc.slot(2))
            assert [enc.solve(n) for n in range(1, N + 1)] == [want[0], False, want[2]]
            enc.forbid(enc.slot(2))
            assert [enc.solve(n) for n in range(1, N + 1)] == [want[0], False, False]
            enc.close()
            checked += want[1] + want[2]
    assert checked >= 4, checked


def leaves_out(G, P) -> bool:
    """Whether some pair of G ⊗ P that P reaches lacks an event of G that does not lead
    to a ``⊥`` of the derived world (so that P is strictly inside the D of G)."""
    start = (next(iter(G.initial)), next(iter(P.initial)))
    seen, stack = {start}, [start]
    while stack:
        v, p = stack.pop()
        for e in G.labels_at(v):
            t = G.succ(v, e)[0]
            nxt = P.succ(p, e) if e in P.labels_at(p) else []
            if not nxt:
                if not (isinstance(t, tuple) and len(t) == 2 and t[0] is BOTTOM):
                    return True
                continue
            if (t, nxt[0]) not in seen:
                seen.add((t, nxt[0]))
                stack.append((t, nxt[0]))
    return False


@pytest.mark.parametrize("cls", (SatEncoding, CpSatEncoding), ids=lambda c: c.name)
def test_strictly_inside_plans_of_a_derived_world(cls):
    """find-pair's step 2 (mode plan, ``strict_inside``, the derived world of a D):
    exactly the plans P of the derived world that solve it and leave out an event
    of D somewhere P goes."""
    total = strict_only = 0
    for observer in ("world", "filter"):
        for seed in PAIR_SEEDS[observer]:
            problem = pair_problem(seed, observer, STRONG)
            inst = build_instance(problem)
            for act, delta in sorted(pair_oracle(seed, observer, STRONG, "cover", 2), key=str):
                D = trim_to_world(problem.world, to_pgraph(
                    inst, {"n": len(act), "act": list(act), "delta": dict(delta)}))
                G, goals = inside_world(problem.world, D, problem.goal)
                derived = Problem(world=G, goal=goals, plan=None, terminal=None)
                dinst = build_instance(derived)
                for n in range(1, N + 1):
                    want = set()
                    for a, d in numbered_ds(dinst, n):
                        P = to_pgraph(dinst, {"n": n, "act": list(a), "delta": d})
                        if solves(G, goals, P, sinks(P)).ok:
                            strict_only += not leaves_out(G, P)
                            if leaves_out(G, P):
                                want.add(key(a, d))
                    enc = cls(dinst, N, pair="plan", strict_inside=True)
                    found = every_d(enc, n, lambda a, d: (True, (), None))
                    enc.close()
                    where = (cls.name, observer, seed, n, sorted(delta))
                    assert len(found) == len(set(found)), where
                    assert set(found) == want, (where, sorted(set(found) ^ want, key=str)[:3])
                    total += len(want)
    assert total >= 5 and strict_only >= 2, (total, strict_only)


# ------------------------------------------------------- the gates, exhaustively


class MipBack:
    """A fresh MIP with ilp's gates (the type of ``IlpEncoding.gates``)."""

    def __init__(self):
        enc = IlpEncoding(build_instance(small_problem(2, "world")), 1)
        self.s = pywraplp.Solver.CreateSolver(backend())
        self.g = type(enc.gates)(self.s)
        enc.close()

    def var(self, v: int):
        x = self.g.bool()
        x.SetBounds(v, v)
        return x

    def holds(self, lit, v: int) -> bool:
        self.g.row([(1, lit)], v, v)
        return self.s.Solve() == pywraplp.Solver.OPTIMAL


class CpBack:
    """A fresh CP-SAT model with cpsat's gates (:class:`synth.encodings.cpsat.Lits`)."""

    def __init__(self):
        self.m = cp_model.CpModel()
        self.g = Lits(self.m)

    def var(self, v: int):
        x = self.m.new_bool_var("")
        self.m.add(x == v)
        return x

    def holds(self, lit, v: int) -> bool:
        if isinstance(lit, bool):
            return lit == bool(v)
        self.m.add(lit == v)
        return cp_model.CpSolver().solve(self.m) in (cp_model.OPTIMAL, cp_model.FEASIBLE)


class CnfBack:
    """A fresh CNF with sat's gates (:class:`synth.encodings.cnf.CnfBuilder`)."""

    def __init__(self):
        self.g = CnfBuilder(DEFAULT_SOLVER)

    def var(self, v: int):
        x = self.g.new()
        self.g.add([x if v else -x])
        return x

    def holds(self, lit, v: int) -> bool:
        r = self.g.solve([lit if v else -lit], NO_DEADLINE)
        self.g.close()
        return r


GATES = [
    ("or", lambda g, x: g.or_(x), lambda b: any(b)),
    ("and", lambda g, x: g.and_(x), lambda b: all(b)),
    ("or of negations", lambda g, x: g.or_([g.neg(y) for y in x]), lambda b: not all(b)),
    ("iff", lambda g, x: g.iff(x[0], x[2]), lambda b: b[0] == b[2]),
    ("iff with a constant", lambda g, x: g.iff(x[0], True), lambda b: b[0]),
    ("clause-free or of ands", lambda g, x: g.or_of_ands([(True, x[0])]), lambda b: b[0]),
    ("or of ands", lambda g, x: g.or_of_ands([(x[0], x[1]), (True, x[2])]),
     lambda b: (b[0] and b[1]) or b[2]),
    ("or of ands 2", lambda g, x: g.or_of_ands([(x[0], x[1]), (x[1], x[2]), (x[2], x[0])]),
     lambda b: sum(b) >= 2),
] + [(f"at least {k}", lambda g, x, k=k: g.at_least(x, k), lambda b, k=k: sum(b) >= k)
     for k in range(5)]


#: (back end, gate): sat's builder has no ``or_of_ands`` (its stream layers are its own)
GATE_CASES = [(back, *gate) for back in (MipBack, CpBack, CnfBack) for gate in GATES
              if back is not CnfBack or "or of ands" not in gate[0]]


@pytest.mark.parametrize("back,name,gate,want", GATE_CASES,
                         ids=[f"{b.__name__}-{n}" for b, n, _, _ in GATE_CASES])
def test_gates_are_exact_on_every_input(back, name, gate, want):
    """Every gate's output is forced to its truth value: with the inputs fixed, the
    model is feasible with the output at that value and infeasible at the other."""
    for bits in itertools.product((0, 1), repeat=3):
        for v in (0, 1):
            b = back()
            lit = gate(b.g, [b.var(x) for x in bits])
            assert b.holds(lit, v) is (v == want(bits)), (name, bits, v)
