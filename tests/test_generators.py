"""synth.bench.generators.random_problem: seeded, and its problems are what it says."""

from __future__ import annotations

import json

import pytest
from hypothesis import given, settings, strategies as st

from synth.model.observer import FilterObserver
from synth.model.formula import check_names
from synth.bench.generators import DISCLOSURE_KINDS, OBSERVER_KINDS, random_problem
from synth.files.io import problem_from_json, problem_to_json
from synth.model.ops import is_state_determined, reached
from synth.model.pgraph import ACT, OBS, Filter
from synth.model.problem import PERFECT, WORLD

params = st.fixed_dictionaries({
    "world_vertices": st.integers(1, 7),
    "branching": st.integers(1, 3),
    "observer": st.sampled_from(OBSERVER_KINDS),
    "scope": st.sampled_from(("divulged", "executed")),
    "stipulations": st.integers(0, 3),
    "disclosure": st.sampled_from(DISCLOSURE_KINDS),
})


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 10**6), kw=params)
def test_same_seed_same_problem(seed, kw):
    a, b = random_problem(seed, **kw), random_problem(seed, **kw)
    assert json.dumps(problem_to_json(a), sort_keys=True) == \
        json.dumps(problem_to_json(b), sort_keys=True)


def test_different_seeds_differ():
    texts = {json.dumps(problem_to_json(random_problem(s)), sort_keys=True) for s in range(20)}
    assert len(texts) > 10


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 10**6), kw=params)
def test_problem_is_well_formed(seed, kw):
    p = random_problem(seed, **kw)
    W, P = p.world, p.plan
    # W: state-determined, typed, alternating, reachable, within the size asked
    assert is_state_determined(W)
    assert 1 <= len(W.vertices) <= kw["world_vertices"]
    assert W.actions == {"a", "b"} and W.observations == {"x", "y"}
    for e in W.edges:
        assert W.types[e.source] != W.types[e.target]
        assert e.labels <= (W.actions if W.types[e.source] == ACT else W.observations)
    for w in W.vertices:
        assert len(W.out(w)) <= kw["branching"]
        assert all(len(ts) == 1 for ts in W.out(w).values())
    seen, stack = set(), list(W.initial)
    while stack:
        w = stack.pop()
        if w not in seen:
            seen.add(w)
            stack.extend(t for ts in W.out(w).values() for t in ts)
    assert seen == set(W.vertices)
    assert p.goal and p.goal <= set(W.vertices)
    # P: a sub-graph of W reachable from the start, all observations handled
    assert P.initial_type == W.initial_type
    for v in P.vertices:
        w = v[len("p_"):]
        assert P.types[v] == W.types[w]
        for x, ts in P.out(v).items():
            assert ts == tuple(f"p_{t}" for t in W.succ(w, x))
        if P.types[v] == OBS:
            assert set(P.out(v)) == set(W.out(w))
    assert p.terminal == {v for v in P.vertices if not P.out(v)}
    # h, observer, groups, stipulations
    assert set(p.disclosure) <= W.events | W.alphabet
    if kw["disclosure"] == "identity":
        assert not p.disclosure
    elif len(W.events) >= 2:
        assert len({e for e in p.disclosure if p.h(e) == "h0"}) >= 2
    if kw["observer"] == "perfect":
        assert p.observer == PERFECT
    elif kw["observer"] == "world":
        assert p.observer == WORLD
    else:
        assert isinstance(p.observer, FilterObserver)
        assert {p.h(e) for e in W.alphabet} <= p.observer.filter.alphabet
    assert p.scope == kw["scope"]
    assert len(p.stipulations) == kw["stipulations"]
    for s in p.stipulations:
        check_names(s.formula, W.vertex_set, p.groups)
    for g in p.groups.values():
        assert g and g <= W.vertex_set


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 10**6), kw=params)
def test_json_round_trip(seed, kw):
    p = random_problem(seed, **kw)
    obj = problem_to_json(p)
    q = problem_from_json(json.loads(json.dumps(obj)))
    assert problem_to_json(q) == obj


def test_filter_observers_vary():
    """Filters are h⟨W⟩ coarsened (no stream of W leaves L(I)) or random (some may)."""
    from synth.inference.observers import check
    inside = outside = 0
    for seed in range(60):
        p = random_problem(seed, observer="filter")
        if check(p, p.world).outside is None:
            inside += 1
        else:
            outside += 1
    assert inside >= 10 and outside >= 1


def test_world_vertices_reached():
    """Usually the asked number of world vertices is reached."""
    sizes = [len(random_problem(s, world_vertices=6).world.vertices) for s in range(40)]
    assert sum(n == 6 for n in sizes) >= 20


@pytest.mark.parametrize("kw", [{"observer": "nope"}, {"scope": "all"}, {"disclosure": "hide"},
                                {"world_vertices": 0}, {"actions": ("a",), "observations": ("a",)},
                                {"actions": ("any",)}])
def test_bad_arguments(kw):
    with pytest.raises(ValueError):
        random_problem(0, **kw)


def test_plan_runs_inside_world():
    """Every execution of P is one of W (P is a sub-graph of W)."""
    from tests.strategies import language
    for seed in range(30):
        p = random_problem(seed, world_vertices=5)
        for s in language(p.plan, 4):
            assert reached(p.world, s)
