"""The knowledge game (``synth.synthesis.strategy``, MODEL §4.1) against oracles.

1. Any-size decision against exhaustive enumeration: every D with at most
   three vertices (``test_synthesis.brute_force``, judged by ``verify``); when
   enumeration finds one, ``decide`` must say ``found``; every D a strategy
   yields passes ``verify``; ``early_refutation`` never refutes a problem that
   has a D.
2. The construction on its own: random positional strategies (safe or not)
   yield a state-determined D whose observer (``check``'s own search) has
   exactly the strategy's nodes as estimates, stream by stream.
3. ``SafeSubsets.maximal`` against brute force over every subset.
"""

from __future__ import annotations

from synth.deadline import Deadline

import itertools
import random
from collections import Counter
from types import MappingProxyType

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from synth.bench.generators import random_problem
from synth.encodings.instance import build_instance
from synth.inference.observers import observer_states
from synth.inference.verify import trim_to_world, verify
from synth.model.formula import parse
from synth.model.ops import is_state_determined
from synth.model.problem import Stipulation
from synth.synthesis.strategy import (SafeSubsets, Strategy, decide, early_refutation,
                                      strategy_divulged)

from .test_general_plans import general_problem
from .test_synthesis import FLAGS, brute_force, reproducer, tiny_problem

SCOPES = ("divulged", "executed")


# ------------------------------------------------------- 1. against enumeration

@pytest.mark.parametrize("scope", SCOPES)
def test_decision_agrees_with_enumeration(scope):
    outcomes: Counter = Counter()
    for seed in range(70):
        problem = tiny_problem(seed, "perfect", scope)
        inst = build_instance(problem)
        best = brute_force(problem)
        for plausible, allow_equal in FLAGS:
            kw = dict(seed=seed, plausible=plausible, allow_equal=allow_equal)
            d = decide(inst, plausible=plausible, allow_equal=allow_equal)
            assert d.status in ("found", "none"), reproducer(problem, **kw)
            if d.status == "found":
                D = trim_to_world(problem.world, strategy_divulged(inst, d.strategy))
                ver = verify(problem, D, plausible=plausible, allow_equal=allow_equal)
                assert ver.ok, reproducer(problem, **kw, failures=list(ver.failures))
            oracle = SafeSubsets(problem.stipulations, problem.groups)
            refuted = early_refutation(inst, oracle, plausible=plausible)
            if refuted is not None:
                assert d.status == "none", reproducer(problem, **kw)
                outcomes["early"] += 1
            if best is None:
                continue
            if best[plausible, allow_equal] is not None:
                assert d.status == "found", reproducer(problem, **kw, brute_force=best)
                outcomes["found"] += 1
            else:
                outcomes[d.status + " (none ≤ 3)"] += 1
    assert outcomes["found"] >= 30 and outcomes["none (none ≤ 3)"] >= 30, outcomes
    assert outcomes["early"] >= 10, outcomes


# ------------------------------------------------------- 2. the construction

def random_strategy(inst, rng: random.Random, max_nodes: int = 25) -> Strategy:
    """A positional strategy choosing random subsets of the targets (safe or not)."""
    po, posts = inst.plan_observer, inst.world_posts

    def targets(q, F, x):
        out = set(po.escapes[q].get(x, ()) if q is not None else ())
        for w in F:
            out.update(posts[w].get(x, ()))
        return sorted(out, key=str)

    index = {(0, frozenset()): 0}
    nodes, nexts, streams = [(0, frozenset())], [{}], [()]
    for i in itertools.count():
        if i >= len(nodes):
            break
        q, F = nodes[i]
        images = {x for w in F for x in posts[w]}
        if q is not None:
            images |= set(po.escapes[q]) | set(po.images(q))
        for x in sorted(images):
            T = targets(q, F, x)
            C = frozenset(w for w in T if rng.random() < 0.6)
            q2 = po.delta.get((q, x)) if q is not None else None
            if q2 is None and (not C or rng.random() < 0.3):
                continue                  # a pure decoy node, or the decoy stops here
            key = (q2, C)
            if key not in index:
                if len(nodes) >= max_nodes:          # close the strategy: reuse a node
                    same_q = [k for k, (p, G) in enumerate(nodes) if p == q2 and G <= set(T)]
                    key = nodes[rng.choice(same_q)] if same_q else key
            if key not in index:
                index[key] = len(nodes)
                nodes.append(key)
                nexts.append({})
                streams.append(streams[i] + (x,))
            nexts[i][x] = index[key]
    return Strategy(tuple(nodes), tuple(nexts), tuple(streams))


def estimate_after(problem, D, word) -> frozenset:
    """{ w : s ∈ L(W) ∩ L(D), h(s) = word, s reaches w }, by a direct walk of W ⊗ D."""
    W = problem.world
    pairs = {(w, d) for w in W.initial for d in D.initial}
    for x in word:
        pairs = {(w2, d2) for w, d in pairs for e in W.labels_at(w) if problem.h(e) == x
                 for w2 in W.succ(w, e) for d2 in D.succ(d, e)}
    return frozenset(w for w, _ in pairs)


def node_estimate(inst, node) -> frozenset:
    q, F = node
    plan = inst.plan_observer.world[q] if q is not None else frozenset()
    return plan | F


@pytest.mark.parametrize("scope", SCOPES)
def test_strategy_graph_has_the_nodes_as_estimates(scope):
    checked = 0
    rng = random.Random(7)
    for seed in range(40):
        problem = random_problem(seed, world_vertices=6 + seed % 6, actions=("a", "b", "c"),
                                 observations=("x", "y"), branching=2, scope=scope,
                                 disclosure="merge" if seed % 2 else "identity",
                                 stipulations=1)
        inst = build_instance(problem)
        for _ in range(3):
            S = random_strategy(inst, rng)
            D = strategy_divulged(inst, S)
            assert is_state_determined(D), reproducer(problem)
            # D covers P: every execution of L(P) ∩ L(W) is one of D
            assert verify(problem, D, allow_equal=True).failures in ((), ("stipulations",))
            got = {o.stream: o.estimate for o in observer_states(problem, D)}
            # the estimate after each node's stream is the node's estimate ...
            for node, stream in zip(S.nodes, S.stream):
                word = tuple(inst.images[x] for x in stream)
                assert estimate_after(problem, D, word) == node_estimate(inst, node), \
                    reproducer(problem)
            # ... and the observer's estimates are exactly the nodes' (the non-empty ones)
            want = {node_estimate(inst, n) for n in S.nodes if node_estimate(inst, n)}
            assert set(got.values()) == want, reproducer(problem)
            checked += 1
    assert checked >= 100


# ------------------------------------------------------- 3. maximal safe subsets

FORMULAS = ["not only(g)", "any(y) -> only(y)", "atmost(1, y)", "all(g) | not any(g)",
            "exactly(2, {a, b, c})", "a <-> not b", "atleast(2, y) -> only(g)"]
UNIVERSE = ("a", "b", "c", "d", "e")


@settings(max_examples=300, deadline=None)
@given(texts=st.lists(st.sampled_from(FORMULAS), min_size=1, max_size=3),
       E0=st.frozensets(st.sampled_from(UNIVERSE), max_size=2),
       T=st.frozensets(st.sampled_from(UNIVERSE), max_size=5))
def test_maximal_safe_subsets_are_the_brute_force_ones(texts, E0, T):
    groups = {"g": frozenset({"a", "b"}), "y": frozenset({"c", "d", "e"})}
    stips = [Stipulation(t, parse(t)) for t in texts]
    oracle = SafeSubsets(stips, groups)
    safe = [frozenset(c) for k in range(len(T) + 1) for c in itertools.combinations(sorted(T), k)
            if all(s.formula.evaluate(E0 | frozenset(c), groups) for s in stips)]
    # a subset that differs from a safe one only by vertices no formula tells
    # apart is the same choice: compare the maximal ones up to E0's vertices
    want = {c | (T & E0) for c in safe if not any(c < o for o in safe)}
    got = list(oracle.maximal(E0, T))
    assert len(got) == len(set(got))
    for C in got:
        assert C <= T and all(s.formula.evaluate(E0 | C, groups) for s in stips)
        assert not any(C < o for o in safe), (texts, E0, T, C)
    assert set(got) == want, (texts, sorted(E0), sorted(T))


# ------------------------------------------------------- 4. early refutation, end to end

def test_a_stipulation_false_everywhere_is_refuted_before_any_size():
    from synth.files.io import load_problem
    from synth.synthesis.divulged import find_divulged

    from .conftest import WHEELCHAIR
    problem = load_problem(WHEELCHAIR / "problem.json")
    for text in ("false", "not at_L_u", "any(yard)"):
        p = problem.with_(stipulations=problem.stipulations + (Stipulation(text, parse(text)),))
        r = find_divulged(p)
        assert r.status == "none" and r.within == "any", text
        assert not any(s["step"].startswith("n=") for s in r.steps), text
        assert {"stipulation": text, "stream": []} in [dict(e) for e in r.explanation], text


def test_a_guarded_state_that_only_the_plan_reaches_is_refuted():
    from synth.files.io import load_problem
    from synth.synthesis.divulged import find_divulged

    from .conftest import WHEELCHAIR
    problem = load_problem(WHEELCHAIR / "problem.json")
    # every event disclosed as itself: the stream of checking M and seeing it
    # occupied identifies the state, whatever D divulges
    p = problem.with_(disclosure={})
    r = find_divulged(p)
    assert r.status == "none" and r.within == "any"
    streams = [e.get("stream") for e in r.explanation]
    assert ["check_M", "occ"] in streams or ["check_M", "empty"] in streams, r.explanation


# ------------------------------------------------------- 5. the lower bound

def test_lower_bound_never_exceeds_the_minimum():
    """Against enumeration (D ≤ 3) and against the size search without the bound
    (``certify=True`` refutes every smaller size by SAT instead)."""
    from synth.synthesis.divulged import find_divulged
    from synth.synthesis.strategy import lower_bound
    compared = 0
    for seed in range(40):
        scope = ("divulged", "executed")[seed % 2]
        problem = tiny_problem(seed, "perfect", scope)
        inst = build_instance(problem)
        best = brute_force(problem)
        for plausible in (False, True):
            lb = lower_bound(inst, plausible=plausible)
            if best is not None and best[plausible, False] is not None:
                assert lb <= best[plausible, False], reproducer(problem, seed=seed)
                compared += 1
            r = find_divulged(problem, plausible=plausible, certify=True, max_states=4)
            if r.status == "found":
                assert lb <= r.states, reproducer(problem, seed=seed, lb=lb, n=r.states)
    assert compared >= 20, compared


def test_lower_bound_is_the_corridors_optimum():
    from synth.bench.families import corridor_problem
    from synth.synthesis.strategy import lower_bound
    for length, waits in ((2, 1), (3, 1), (3, 2), (5, 1)):
        p = corridor_problem(length, waits, seed=length)
        assert lower_bound(build_instance(p)) == 2 * (length + waits - 1)
        # in scope executed too: the conflicts lie on the plan's own streams
        assert lower_bound(build_instance(p.with_(scope="executed"))) == 2 * (length + waits - 1)


def _adjacency(G) -> dict:
    return {v: set(G[v]) for v in G}


def test_large_clique_is_a_clique_and_exact_when_small():
    import networkx as nx
    from synth.synthesis.strategy import _large_clique
    assert len(_large_clique({})) == 0
    assert len(_large_clique(_adjacency(nx.empty_graph(5)))) == 1
    assert len(_large_clique(_adjacency(nx.complete_graph(45)))) == 45
    G = nx.disjoint_union(nx.complete_graph(7), nx.path_graph(50))
    assert len(_large_clique(_adjacency(G))) == 7
    rnd = nx.gnp_random_graph(30, 0.5, seed=3)
    assert len(_large_clique(_adjacency(rnd))) == len(max(nx.find_cliques(rnd), key=len))
    big = nx.gnp_random_graph(60, 0.5, seed=4)
    assert 2 <= len(_large_clique(_adjacency(big))) <= len(max(nx.find_cliques(big), key=len))


def test_large_clique_is_exact_at_40_vertices_where_greedy_fails():
    """A 5-clique whose members each touch one hub; 5 hubs joined to 30 leaves.

    Greedy, by degree, always takes a hub first and is stuck at 2; the exact
    search (up to 40 vertices) finds the 5-clique.
    """
    from synth.synthesis.strategy import _large_clique
    clique, hubs, leaves = range(5), range(5, 10), range(10, 40)
    adj = {v: set() for v in range(40)}

    def join(a, b):
        adj[a].add(b)
        adj[b].add(a)
    for a in clique:
        for b in clique:
            if a < b:
                join(a, b)
        join(a, a + 5)
    for h in hubs:
        for leaf in leaves:
            join(h, leaf)
    assert len(_large_clique(adj)) == 5
    adj[40] = set()                                 # 41 vertices: greedy, a clique still
    assert 2 <= len(_large_clique(adj)) <= 5


@settings(max_examples=60, deadline=None)
@given(st.integers(1, 40), st.floats(0.0, 1.0), st.integers(0, 10 ** 6))
def test_large_clique_is_the_maximum_clique_up_to_40_vertices(n, density, seed):
    import networkx as nx
    from synth.synthesis.strategy import _large_clique
    G = nx.gnp_random_graph(n, density, seed=seed)
    clique = _large_clique(_adjacency(G))
    assert len(clique) == len(max(nx.find_cliques(G), key=len))
    assert all(G.has_edge(a, b) for a in clique for b in clique if a != b)


@settings(max_examples=30, deadline=None)
@given(st.integers(41, 70), st.floats(0.0, 1.0), st.integers(0, 10 ** 6))
def test_large_clique_above_40_vertices_is_a_clique_found_greedily(n, density, seed):
    import networkx as nx
    from synth.synthesis.strategy import _large_clique
    G = nx.gnp_random_graph(n, density, seed=seed)
    clique = _large_clique(_adjacency(G))
    assert all(G.has_edge(a, b) for a in clique for b in clique if a != b)
    found = len(clique)
    assert 1 <= found <= len(max(nx.find_cliques(G), key=len))
    # the greedy clique from the vertex of highest degree is a lower bound on what it returns
    top = max(G, key=G.degree)
    clique = {top}
    for v in sorted(G, key=G.degree, reverse=True):
        if v not in clique and all(G.has_edge(v, c) for c in clique):
            clique.add(v)
    assert found >= len(clique)


def test_plan_clique_within_max_executions_and_budget():
    """``max_executions`` m: the clique has at most m executions, grows with m, and is
    the whole bound once m covers every execution state; a budget of 0 compares no
    pair (a clique of one), a larger one never gives more than the whole bound."""
    from synth.bench.families import corridor_problem
    from synth.synthesis.strategy import plan_clique
    inst = build_instance(corridor_problem(3, 2, seed=1))
    full = len(plan_clique(inst))
    sizes = [len(plan_clique(inst, max_executions=m)) for m in range(1, 16)]
    assert all(1 <= k <= m for m, k in enumerate(sizes, 1)), sizes
    assert sizes == sorted(sizes) and sizes[-1] == full == 8 and sizes[-2] == full, sizes
    assert sizes[full - 1] < full, sizes          # 8 states do not hold the clique of 8
    by_budget = [len(plan_clique(inst, budget=b)) for b in (0, 1, 10, 100, 10 ** 6)]
    assert by_budget[0] == 1 and by_budget[-1] == full, by_budget
    # a budget of one still compares the first execution with every other by type
    assert by_budget[1] == 2, by_budget
    assert all(1 <= k <= full for k in by_budget) and by_budget != [full] * 5, by_budget


#: random_problem(seed, **kwargs) with a D of the given optimum: problems on which the
#: budget and ``max_executions`` change the clique (found by comparing plan_clique with
#: variants of its own counting on 3000 random problems).
COUNTED = {
    66: dict(world_vertices=5, branching=3, disclosure="merge", scope="executed"),
    99: dict(world_vertices=10, branching=3, disclosure="identity", scope="divulged"),
    1509: dict(world_vertices=8, branching=2, disclosure="merge", scope="divulged"),
    2216: dict(world_vertices=8, branching=2, disclosure="merge", scope="divulged"),
}


@pytest.mark.parametrize("seed, thresholds, optimum",
                         [(66, [1, 40, 91], 4), (99, [1, 5, 11], 4), (1509, [1, 16, 31], 5),
                          (2216, [1, 6], 4)])
def test_plan_clique_counts_its_budget_one_visited_state_at_a_time(seed, thresholds, optimum):
    """The budget is the number of states the searches for forced executions visit, in
    all: the clique grows with it, one step at each budget where one more comparison
    completes, and is the unlimited clique from the last such budget on (these budgets
    are where this search order completes each comparison; counting two per state, or
    one state more or less, moves them)."""
    from synth.synthesis.divulged import find_divulged
    from synth.synthesis.strategy import plan_clique
    problem = random_problem(seed, stipulations=1, **COUNTED[seed])
    inst = build_instance(problem)
    sizes = [len(plan_clique(inst, budget=b)) for b in range(0, 120)]
    assert sizes == sorted(sizes) and sizes[-1] == len(plan_clique(inst)), sizes
    assert [b for b in range(1, 120) if sizes[b] > sizes[b - 1]] == thresholds, sizes
    r = find_divulged(problem, certify=True)       # the optimum without the bound
    assert (r.status, r.states) == ("found", optimum) and sizes[-1] <= optimum


@pytest.mark.parametrize("seed, sizes", [(66, [1, 2, 3, 4, 4, 4, 4, 4]),
                                         (1509, [1, 2, 3, 3, 4, 4, 4, 4])])
def test_plan_clique_takes_the_first_max_executions_states(seed, sizes):
    """``max_executions`` m: the candidates are the first m distinct execution states,
    breadth first (one more, or repeated states, give other cliques on these branching
    plans)."""
    from synth.synthesis.strategy import plan_clique
    inst = build_instance(random_problem(seed, stipulations=1, **COUNTED[seed]))
    assert [len(plan_clique(inst, max_executions=m)) for m in range(1, 9)] == sizes


@pytest.mark.parametrize("seed", [0, 1, 2, 4, 6, 7])
def test_lower_bound_never_exceeds_the_optimum_on_corridor_variants(seed):
    """Against the size search without the bound (``certify=True``); on these variants
    the bound is the optimum.  Streams that leave the plan keep their largest decoy
    part: dropping it (so that only forced executions fill the estimate) puts variant 0's
    bound at 4, above its 2-vertex optimum."""
    from synth.bench.families import corridor_variant
    from synth.synthesis.divulged import find_divulged
    from synth.synthesis.strategy import lower_bound
    problem = corridor_variant(seed)
    r = find_divulged(problem, certify=True)
    assert r.status == "found" and r.optimal
    assert lower_bound(build_instance(problem)) == r.states


@pytest.mark.parametrize("seed, kwargs, plausible, optimum", [
    (2849, dict(world_vertices=60, branching=3, disclosure="identity"), True, 5),
    (9716, dict(world_vertices=20, branching=2, disclosure="merge"), False, 4),
    (10477, dict(world_vertices=60, branching=3, disclosure="identity"), False, 5)])
def test_lower_bound_reaches_the_optimum_on_random_problems(seed, kwargs, plausible,
                                                            optimum):
    """The exact clique (9 and 14 execution states here) is the optimum, which the size
    search finds without the bound (``certify=True``).  Bron–Kerbosch's pivoting
    needs the incompatibility graph symmetric: with each pair recorded one way only,
    it misses these cliques by one."""
    from synth.synthesis.divulged import find_divulged
    from synth.synthesis.strategy import lower_bound
    problem = random_problem(seed, stipulations=1, **kwargs)
    r = find_divulged(problem, plausible=plausible, certify=True)
    assert (r.status, r.states, r.optimal) == ("found", optimum, True)
    assert lower_bound(build_instance(problem), plausible=plausible) == optimum


def test_plan_clique_with_plausible_follows_only_green_decoys():
    """With ``plausible`` the decoy parts are cut to the plan closure, so the searches
    for forced executions visit fewer states: on this problem (optimum 3 with
    ``--plausible``) a budget of one visited state already gives the whole bound
    (following every decoy, it takes a budget of 10)."""
    from synth.synthesis.divulged import find_divulged
    from synth.synthesis.strategy import plan_clique
    problem = random_problem(125330, world_vertices=6, branching=3, disclosure="merge",
                             stipulations=1, scope="executed")
    inst = build_instance(problem)
    r = find_divulged(problem, plausible=True, certify=True)
    assert (r.status, r.states, r.optimal) == ("found", 3, True)
    assert [len(plan_clique(inst, plausible=True, budget=b)) for b in range(0, 8)] == \
        [1] + [3] * 7


def _events_renamed(problem, rename):
    """``problem`` with every event e renamed ``rename(e)`` (a bijection), h carried along."""
    def graph(G):
        return G.replace(edges=tuple((e.source, e.target, frozenset(map(rename, e.labels)))
                                     for e in G.edges),
                         actions=frozenset(map(rename, G.actions)),
                         observations=frozenset(map(rename, G.observations)))
    events = problem.world.alphabet | problem.plan.alphabet
    return problem.with_(world=graph(problem.world), plan=graph(problem.plan),
                         disclosure=MappingProxyType({rename(e): problem.h(e) for e in events}))


def test_plan_clique_does_not_depend_on_event_names():
    """Incompatibility is a property of executions, not of the order in which their
    continuations are tried: renaming the events (which reorders every search over
    labels) leaves the clique's size alone on problems small enough for the exact
    clique.  The names swap a ↔ b and x ↔ y; some bounds reach 5."""
    from synth.synthesis.strategy import plan_clique
    swap = {"a": "b", "b": "a", "x": "y", "y": "x"}.get
    sizes = Counter()
    for seed in range(900):
        problem = tiny_problem(seed, "perfect", SCOPES[seed % 2])
        other = _events_renamed(problem, lambda e: swap(e, e))
        for plausible in (False, True):
            k = len(plan_clique(build_instance(problem), plausible=plausible))
            assert len(plan_clique(build_instance(other), plausible=plausible)) == k, \
                reproducer(problem, plausible=plausible)
            sizes[k] += 1
    assert max(sizes) >= 5 and sizes[3] + sizes[4] >= 20, sizes


def test_lower_bound_grows_with_the_scope_divulged_and_with_plausible():
    """Scope ``divulged`` checks every stream of D, ``executed`` only P's, and
    ``plausible`` admits fewer decoys, so each finds every incompatible pair the
    weaker setting finds (the clique graphs are nested; the clique is exact on
    these few executions): the bound is at least as large, and larger on some
    problems.  On branching plans the clique also stays within ``max_executions``."""
    from synth.synthesis.strategy import lower_bound, plan_clique
    strict = Counter()
    for seed in range(120):
        make = (tiny_problem, general_problem)[seed % 2]
        problem = make(seed, "perfect", "divulged")
        div, ex = build_instance(problem), build_instance(problem.with_(scope="executed"))
        bounds = {(scope, plausible): lower_bound(inst, plausible=plausible)
                  for scope, inst in (("divulged", div), ("executed", ex))
                  for plausible in (False, True)}
        for plausible in (False, True):
            assert bounds["divulged", plausible] >= bounds["executed", plausible], \
                reproducer(problem, bounds=bounds)
            strict["divulged"] += bounds["divulged", plausible] > bounds["executed", plausible]
        for scope in ("divulged", "executed"):
            assert bounds[scope, True] >= bounds[scope, False], reproducer(problem, bounds=bounds)
            strict["plausible"] += bounds[scope, True] > bounds[scope, False]
        if make is general_problem:
            for m in (1, 2, 3, 5):
                assert len(plan_clique(div, max_executions=m)) <= m, reproducer(problem, m=m)
    assert strict["divulged"] >= 8 and strict["plausible"] >= 3, strict


def test_lower_bound_with_small_limits_never_exceeds_the_minimum():
    """The bound stays sound when ``max_executions`` or ``budget`` cut its search."""
    from synth.synthesis.strategy import lower_bound
    compared = 0
    for seed in range(30):
        problem = tiny_problem(seed, "perfect", ("divulged", "executed")[seed % 2])
        best = brute_force(problem)
        if best is None or best[False, False] is None:
            continue
        inst = build_instance(problem)
        for kw in ({"max_executions": 1}, {"max_executions": 2}, {"max_executions": 4},
                   {"budget": 0}, {"budget": 1}, {"budget": 5}, {"budget": 20}):
            assert lower_bound(inst, **kw) <= best[False, False], reproducer(problem, **kw)
            compared += 1
    assert compared >= 70, compared


def test_lower_bound_past_its_deadline_is_still_sound():
    from synth.bench.families import corridor_problem
    from synth.synthesis.strategy import lower_bound
    inst = build_instance(corridor_problem(3, 2, seed=1))
    assert lower_bound(inst, deadline=Deadline(0.0)) == 1
    assert lower_bound(inst, max_executions=3) <= lower_bound(inst)
