"""Random synthesis problems for tests and experiments (MODEL §1–§4).

Every generator takes a ``seed`` and uses its own ``random.Random(seed)``, so
the same seed (and the same parameters) always gives the same problem, on
every platform and Python version that keeps ``random``'s documented
algorithms.

Functions
---------
random_problem
    A random state-determined world W, a goal set, a plan P inside W, a label
    map h, an observer, groups and stipulations from the §3 grammar.
random_plan
    A plan of any shape over a world's events, drawn from the caller's
    ``random.Random`` (the one generator that takes one instead of a seed).
pair_problem, cyclic_pair_problem
    The tiny problems without a plan that find-pair's tests and benchmarks
    enumerate (MODEL §4.3); the second is FOND-like, for strong-cyclic plans.

The random corridors (``corridor_variant``) are with the corridors, in
:mod:`synth.bench.families`, which builds on this module.

Examples
--------
>>> p = random_problem(3, world_vertices=5)
>>> len(p.world.vertices) <= 5 and len(p.world.initial) == 1
True
>>> random_problem(3, world_vertices=5).stipulations == p.stipulations
True
"""

from __future__ import annotations

import random
from types import MappingProxyType
from typing import Sequence

from synth.model.formula import KEYWORDS, parse
from synth.model.pgraph import ACT, OBS, Filter, PGraph
from synth.model.observer import PerfectObserver, WorldObserver
from synth.model.problem import (DIVULGED, EXECUTED, PERFECT, STRONG_CYCLIC, WORLD, Problem,
                                 Stipulation)

__all__ = ["random_problem", "random_plan", "pair_problem", "cyclic_pair_problem",
           "OBSERVER_KINDS", "DISCLOSURE_KINDS"]

#: The values of ``random_problem(observer=...)``.
OBSERVER_KINDS = ("perfect", "world", "filter")
#: The values of ``random_problem(disclosure=...)``.
DISCLOSURE_KINDS = ("identity", "merge")

_ATOM_KINDS = ("name", "any", "all", "only", "atleast", "atmost", "exactly", "const")


def _random_world(rng: random.Random, n: int, actions: Sequence[str],
                  observations: Sequence[str], branching: int):
    """Types, initial vertex and edges of a random state-determined p-graph.

    Vertices ``w0 …``: grown as a random tree from ``w0`` (so every vertex is
    reachable), each vertex offering between 0 and ``branching`` of its
    labels, then every label slot the tree left open gets a random target of
    the opposite type with probability 0.6 (cycles, joins).  At most one
    target per (vertex, label): the world is state-determined.
    """
    labels_of = {ACT: list(actions), OBS: list(observations)}
    t0 = rng.choice((ACT, OBS))
    types = [t0]

    def offer(t, at_least):
        labels = labels_of[t]
        k_max = min(branching, len(labels))
        k = rng.randint(min(at_least, k_max), k_max)
        return rng.sample(labels, k)

    free = [(0, x) for x in offer(t0, 1)]
    edges: dict = {}
    while len(types) < n and free:
        v, x = free.pop(rng.randrange(len(free)))
        t = OBS if types[v] == ACT else ACT
        i = len(types)
        types.append(t)
        edges[(v, x)] = i
        # keep the tree growing while vertices are still wanted
        free.extend((i, y) for y in offer(t, 1 if not free and len(types) < n else 0))
    for v, x in free:
        targets = [j for j, t in enumerate(types) if t != types[v]]
        if targets and rng.random() < 0.6:
            edges[(v, x)] = rng.choice(targets)
    return types, edges


def _formula_text(rng: random.Random, names: list, depth: int) -> str:
    """A random formula of the MODEL §3 grammar over ``names``."""

    def name():
        return rng.choice(names)

    def a_set():
        if rng.random() < 0.5:
            return name()
        k = rng.randint(1, min(3, len(names)))
        return "{" + ", ".join(rng.sample(names, k)) + "}"

    def atom():
        kind = rng.choices(_ATOM_KINDS, weights=(3, 2, 1, 3, 2, 2, 1, 0.3))[0]
        if kind == "name":
            return name()
        if kind == "const":
            return rng.choice(("true", "false"))
        if kind in ("any", "all", "only"):
            return f"{kind}({a_set()})"
        return f"{kind}({rng.randint(0, 3)}, {a_set()})"

    def formula(d):
        """(text, compound): compound texts are parenthesised inside others."""
        if d <= 0 or rng.random() < 0.4:
            a = atom()
            return (f"not {a}", False) if rng.random() < 0.35 else (a, False)
        op = rng.choice(("not", "&", "|", "->", "<->", "and", "or"))
        if op == "not":
            return f"not {wrap(formula(d - 1))}", False
        return f"{wrap(formula(d - 1))} {op} {wrap(formula(d - 1))}", True

    def wrap(f):
        text, compound = f
        return f"({text})" if compound or text.startswith("not ") else text

    return formula(depth)[0]


def random_problem(seed: int, *, world_vertices: int = 6, actions: Sequence[str] = ("a", "b"),
                   observations: Sequence[str] = ("x", "y"), branching: int = 2,
                   observer: str = "perfect", scope: str = "divulged", stipulations: int = 1,
                   disclosure: str = "identity") -> Problem:
    """A random synthesis problem (MODEL §4), the same for the same arguments.

    Parameters
    ----------
    seed : int
        Seeds ``random.Random``; everything else is drawn from it.
    world_vertices : int, optional (default 6)
        The number of world vertices wanted (fewer when the random tree runs
        out of open label slots, which a small ``branching`` makes likely).
    actions, observations : sequence of str, optional
        The alphabets U and Y (disjoint, not keywords of the §3 grammar).
    branching : int, optional (default 2)
        The most labels a world vertex offers.
    observer : {"perfect", "world", "filter"}, optional
        ``filter``: an explicit Filter over the image alphabet h(events), either
        a random deterministic one with 1–3 states (a few (state, image)
        pairs missing or doubled) or h⟨W⟩ coarsened by a random partition of
        W's vertices into 1–3 blocks.
    scope : {"divulged", "executed"}, optional
    stipulations : int, optional (default 1)
        How many random formulas of the §3 grammar (depth ≤ 2) over the
        world vertices and the groups.
    disclosure : {"identity", "merge"}, optional
        ``merge``: two or three random events share the image ``h0`` (and,
        sometimes, two others the image ``h1``); other events map to
        themselves.

    Returns
    -------
    Problem
        World vertices ``w0 …`` (``w0`` initial, of a random type; edges
        alternate act/obs, at most one target per (vertex, label)); a goal
        set (some vertices without out-edges and one random vertex); a plan
        P on vertices ``p_w…``, the sub-graph of W reachable from the start
        that takes a random non-empty subset of the available actions at most
        act vertices (none at a few: they end the plan) and every
        observation W emits at obs vertices — it need not solve the problem;
        ``terminal``: P's vertices without out-edges; groups ``g0`` (and
        sometimes ``g1``) of random world vertices.

    Raises
    ------
    ValueError
        For an unknown ``observer``, ``scope`` or ``disclosure`` value, a
        ``world_vertices`` below 1, or alphabets that overlap or use a
        keyword.

    Notes
    -----
    A stipulation false on the start estimate {w0} makes every D fail, and
    one true on every estimate constrains nothing, so each formula is drawn
    again (up to 30 times) until it holds on {w0} and fails on some
    non-empty set of world vertices.

    Examples
    --------
    >>> from synth.model.observer import FilterObserver
    >>> p = random_problem(7, observer="filter", disclosure="merge", stipulations=2)
    >>> len(p.stipulations), isinstance(p.observer, FilterObserver)
    (2, True)
    """
    observer = _checked_observer(observer)
    if scope not in (DIVULGED, EXECUTED):
        raise ValueError(f"scope must be {DIVULGED!r} or {EXECUTED!r}, not {scope!r}")
    if disclosure not in DISCLOSURE_KINDS:
        raise ValueError(f"disclosure must be one of {DISCLOSURE_KINDS}, not {disclosure!r}")
    if world_vertices < 1:
        raise ValueError("world_vertices must be at least 1")
    actions, observations = tuple(actions), tuple(observations)
    if not actions or not observations or set(actions) & set(observations) \
            or (set(actions) | set(observations)) & KEYWORDS:
        raise ValueError("actions and observations must be non-empty, disjoint and no keywords")
    rng = random.Random(seed)
    # The draws, in this order: W, the goal, P, h, the observer, the groups, the formulas.
    world = _world_graph(rng, world_vertices, actions, observations, max(1, branching))
    leaves = [w for w in world.vertices if not world.out(w)]
    goal = {w for w in leaves if rng.random() < 0.7}
    goal.add(rng.choice(world.vertices))
    plan = _sub_plan(rng, world)
    terminal = frozenset(p for p in plan.vertices if not plan.out(p))
    h = _merged_images(rng, world, actions + observations) if disclosure == "merge" else {}
    obs = _random_observer(rng, observer, world, h, actions + observations)
    groups = _random_groups(rng, world)
    stips = [_stipulation(rng, world, groups) for _ in range(stipulations)]
    return Problem(world=world, goal=frozenset(goal), plan=plan, terminal=terminal,
                   disclosure=MappingProxyType(h), observer=obs, scope=scope,
                   groups=MappingProxyType(groups), stipulations=tuple(stips))


def _checked_observer(observer) -> str:
    """The kind ``random_problem(observer=...)`` names (PERFECT and WORLD name theirs)."""
    if isinstance(observer, (PerfectObserver, WorldObserver)):
        observer = observer.name
    if observer not in OBSERVER_KINDS:
        raise ValueError(f"observer must be one of {OBSERVER_KINDS}, not {observer!r}")
    return observer


def _world_graph(rng: random.Random, n: int, actions: tuple, observations: tuple,
                 branching: int) -> PGraph:
    """The world W of :func:`random_problem`: vertices ``w0 …``, ``w0`` initial."""
    types, wedges = _random_world(rng, n, actions, observations, branching)
    wname = [f"w{i}" for i in range(len(types))]
    return PGraph.build({wname[i]: t for i, t in enumerate(types)}, [wname[0]],
                        [(wname[v], wname[j], x) for (v, x), j in sorted(wedges.items())],
                        actions=actions, observations=observations)


def _sub_plan(rng: random.Random, world: PGraph) -> PGraph:
    """The plan P of :func:`random_problem`: a sub-graph of W reachable from ``w0``,
    on vertices ``p_w…``."""
    pname = {w: f"p_{w}" for w in world.vertices}
    ptypes: dict = {}
    pedges = []
    stack = ["w0"]
    while stack:
        w = stack.pop()
        if pname[w] in ptypes:
            continue
        ptypes[pname[w]] = world.types[w]
        labels = sorted(world.labels_at(w))
        if world.types[w] == ACT and labels:
            if rng.random() < 0.25:
                labels = []
            else:
                k = rng.randint(1, len(labels) - 1 if len(labels) > 1 and rng.random() < 0.7
                                else len(labels))
                labels = sorted(rng.sample(labels, k))
        for x in labels:
            (w2,) = world.succ(w, x)
            pedges.append((pname[w], pname[w2], x))
            stack.append(w2)
    ptypes = {pname[w]: world.types[w] for w in world.vertices if pname[w] in ptypes}
    return PGraph.build(ptypes, [pname["w0"]], pedges)


def _merged_images(rng: random.Random, world: PGraph, alphabet: tuple) -> dict:
    """The label map h of ``disclosure="merge"``: two or three events share ``h0``,
    sometimes two others ``h1``."""
    h: dict = {}
    events = sorted(world.events) or sorted(alphabet)
    pool = list(events)
    rng.shuffle(pool)
    k = min(len(pool), rng.randint(2, 3))
    for e in pool[:k]:
        h[e] = "h0"
    rest = pool[k:]
    if len(rest) >= 2 and rng.random() < 0.3:
        for e in rest[:2]:
            h[e] = "h1"
    return h


def _random_observer(rng: random.Random, observer: str, world: PGraph, h: dict,
                     events: tuple):
    """PERFECT, WORLD, or (``filter``) a random Filter over the images of ``events``."""
    if observer == "perfect":
        return PERFECT
    if observer == "world":
        return WORLD
    alphabet = sorted({h.get(e, e) for e in events})
    if rng.random() < 0.5:
        k = rng.randint(1, 3)
        qs = [f"q{i}" for i in range(k)]
        fedges = []
        for q in qs:
            for x in alphabet:
                r = rng.random()
                if r < 0.1:
                    continue
                targets = rng.sample(qs, 2 if r > 0.92 and k > 1 else 1)
                fedges.extend((q, t, x) for t in targets)
        return Filter.build(qs, [qs[0]], fedges, alphabet=alphabet)
    # h⟨W⟩ coarsened: merge W's vertices into at most 3 blocks
    k = rng.randint(1, 3)
    block = {w: (0 if w == "w0" else rng.randrange(k)) for w in world.vertices}
    fedges = [(f"q{block[e.source]}", f"q{block[e.target]}", h.get(x, x))
              for e in world.edges for x in sorted(e.labels)]
    used = sorted({f"q{b}" for b in block.values()})
    return Filter.build(used, ["q0"], fedges, alphabet=alphabet)


def _random_groups(rng: random.Random, world: PGraph) -> dict:
    """Groups ``g0`` (and sometimes ``g1``) of one to three random world vertices."""
    groups: dict = {}
    for g in range(1 if rng.random() < 0.6 else 2):
        k = rng.randint(1, max(1, min(3, len(world.vertices))))
        groups[f"g{g}"] = frozenset(rng.sample(list(world.vertices), k))
    return groups


def _stipulation(rng: random.Random, world: PGraph, groups: dict) -> Stipulation:
    """A random formula, drawn again (up to 30 times) until it holds on {w0} and fails
    on some non-empty set of world vertices (:func:`random_problem`, Notes)."""
    names = list(world.vertices) + sorted(groups)
    start = frozenset(world.initial)
    vs = list(world.vertices)
    probes = [frozenset(w for i, w in enumerate(vs) if mask >> i & 1)
              for mask in range(1, 1 << min(len(vs), 7))]
    for _attempt in range(30):
        text = _formula_text(rng, names, rng.randint(0, 2))
        f = parse(text)
        if f.evaluate(start, groups) and not all(f.evaluate(E, groups) for E in probes):
            break
    return Stipulation(text, f)


def random_plan(rng: random.Random, world: PGraph, max_vertices: int = 6) -> PGraph:
    """A random plan over ``world``'s events, of any shape MODEL §2 allows.

    1 to ``max_vertices`` vertices ``p0 …``; ``p0`` has W's initial type and is
    initial, and each other vertex of that type is initial with probability 0.2;
    each label of a vertex's type has, with probability 0.6, edges to one or two
    vertices of the other type.  So the plan may be nondeterministic, cyclic and
    have several initial vertices, and it is no sub-graph of W (unlike the plans
    of :func:`random_problem`); it need not solve anything.
    """
    acts, obss = sorted(world.events & world.actions), sorted(world.events & world.observations)
    t0 = world.initial_type
    types = {f"p{i}": t0 if i == 0 else rng.choice((ACT, OBS))
             for i in range(rng.randint(1, max_vertices))}
    names = list(types)
    initial = ["p0"] + [v for v in names[1:] if types[v] == t0 and rng.random() < 0.2]
    edges = []
    for v in names:
        targets = [u for u in names if types[u] != types[v]]
        for e in (acts if types[v] == ACT else obss):
            if targets and rng.random() < 0.6:
                for u in rng.sample(targets, min(len(targets), rng.choice((1, 1, 2)))):
                    edges.append((v, u, e))
    return PGraph.build(types, initial, edges, actions=world.actions,
                        observations=world.observations)


def pair_problem(seed: int, observer: str, scope: str) -> Problem:
    """A random problem of 3–5 world vertices, one or two actions and observations, one
    or two stipulations, every fourth with merged images: find-pair's plan is dropped by
    its caller (MODEL §4.3)."""
    return random_problem(seed, world_vertices=3 + seed % 3,
                          actions=("a", "b")[:1 + (seed % 3 > 0)],
                          observations=("x", "y")[:1 + (seed // 2) % 2], branching=2,
                          observer=observer, scope=scope, stipulations=1 + (seed // 3) % 2,
                          disclosure="merge" if seed % 4 == 3 else "identity")


def cyclic_pair_problem(seed: int, observer: str, scope: str) -> Problem:
    """A tiny FOND-like problem from :func:`pair_problem`, without a plan (MODEL §2.1): the
    goal is the act vertex farthest from the start (the start if there is none), and each
    other obs vertex may also answer with a slip back to an act vertex before it (an
    observation it does not use yet: "x", "y", else "slip"), so that plans retry; every
    third problem has no stipulation."""
    base = pair_problem(seed, observer, scope)
    W, rng = base.world, random.Random(seed)
    (w0,) = W.initial
    depth, queue = {w0: 0}, [w0]
    for v in queue:
        for x in sorted(W.out(v)):
            for t in W.succ(v, x):
                if t not in depth:
                    depth[t] = depth[v] + 1
                    queue.append(t)
    acts = [v for v in queue if W.types[v] == ACT]
    goal = frozenset({max(acts, key=lambda v: depth[v])} if acts else {w0})
    before = {e.target: e.source for e in W.edges if W.types[e.source] == ACT}
    edges = [(e.source, e.target, sorted(e.labels)) for e in W.edges]
    for v in sorted(before):
        if v in goal or rng.random() < 0.15:
            continue
        label = next(y for y in ("x", "y", "slip") if not W.succ(v, y))
        edges.append((v, before[v] if rng.random() < 0.7 else rng.choice(acts), label))
    W2 = PGraph.build(dict(W.types), list(W.initial), edges, groups=dict(W.groups))
    return base.with_(world=W2, goal=goal, plan=None, terminal=None, solution=STRONG_CYCLIC,
                      stipulations=base.stipulations if seed % 3 else ())
