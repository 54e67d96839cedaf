"""Tests of synth.bench.families.corridor_problem: a family whose smallest D grows.

The claim under test (the function's Notes): the smallest state-determined D
has 2K vertices, K = length + waits − 1.  Three independent oracles:

- the SAT search (``find_divulged``, which proves optimality) and the
  solver-free exhaustive baseline, on small sizes;
- the upper bound: the lasso D of the docstring, built here from the
  claimed schedule and checked by ``verify``, at every size;
- the lower bound: any D covering P with fewer than 2K vertices gives two
  of the plan vertices p1 … p{2K} of one type the same D vertex (pigeonhole),
  and then contains the *quotient* of P that merges them (D is
  state-determined); that quotient already breaks the goal stipulation on an
  estimate holding the plan's own state, which only grows in a larger D.  So
  checking every such quotient with ``check`` proves |D| ≥ 2K at any size.
"""

from __future__ import annotations

import json
from itertools import combinations

import pytest
from hypothesis import given, settings, strategies as st
from typer.testing import CliRunner

from synth.bench.families import FAMILIES, corridor_problem, generate
from synth.cli import app
from synth.files.io import divulged_from_spec, load_problem, problem_to_json
from synth.inference.observers import check
from synth.inference.verify import verify
from synth.model.ops import is_state_determined, reached
from synth.model.pgraph import ACT, OBS, PGraph
from synth.model.solves import solves
from synth.synthesis.baseline import exhaustive_divulged
from synth.synthesis.divulged import find_divulged


GOAL = "any(goal_region) -> only(goal_region)"
GUARD = "not only(guarded)"


def claimed(length: int, waits: int) -> int:
    return 2 * (length + waits - 1)


def schedule(length: int, waits: int) -> list[str]:
    return ["move"] * (length - 1) + ["wait"] * waits + ["move"]


def corridor_of(problem) -> str:
    """The corridor the plan enters: ``A`` or ``B``."""
    (enter,) = problem.plan.out("p0")
    return enter[-1]


def plan_actions(problem) -> list[str]:
    """The plan's actions in order (it is a chain p0 → p1 → …)."""
    out, v = [], "p0"
    while problem.plan.out(v):
        ((label, (target,)),) = problem.plan.out(v).items()
        if problem.plan.types[v] == ACT:
            out.append(label)
        v = target
    return out


def violated(problem, divulged) -> set[str]:
    return {v.stipulation.text for v in check(problem, divulged, witnesses=False).violations}


def lasso(length: int, waits: int) -> PGraph:
    """The upper-bound D of the docstring, built from the claimed schedule."""
    k = length + waits - 1
    steps = schedule(length, waits)
    types = {f"e{t}": ACT for t in range(k)} | {f"o{t}": OBS for t in range(k)}
    edges = [("e0", "o0", "enter_A"), ("e0", "o0", "enter_B")]
    edges += [(f"o{t}", f"e{t}", "ok") for t in range(k)]
    edges += [(f"e{t}", f"o{t + 1}", steps[t]) for t in range(k - 1)]
    edges.append((f"e{k - 1}", "o0", steps[k - 1]))
    return PGraph.build(types, ["e0"], edges)


def quotient(graph: PGraph, a, b) -> PGraph:
    """The smallest state-determined image of ``graph`` in which ``a`` and ``b`` are one vertex."""
    parent = {v: v for v in graph.vertices}

    def find(v):
        while parent[v] != v:
            v = parent[v]
        return v

    def union(u, v) -> bool:
        u, v = find(u), find(v)
        if u != v:
            parent[v] = u
        return u != v

    union(a, b)
    changed = True
    while changed:
        changed = False
        targets: dict = {}
        for e in graph.edges:
            for label in e.labels:
                key = (find(e.source), label)
                if key in targets:
                    changed |= union(targets[key], e.target)
                else:
                    targets[key] = e.target
    types = {find(v): graph.types[v] for v in graph.vertices}
    edges = [(find(e.source), find(e.target), sorted(e.labels)) for e in graph.edges]
    return PGraph.build(types, [find(v) for v in graph.initial], edges)


def must_differ(length: int, waits: int) -> list[str]:
    """p1 … p{2K}: the plan vertices whose D images the lower bound says are distinct."""
    return [f"p{i}" for i in range(1, claimed(length, waits) + 1)]


SMALL = [(2, 1), (3, 1), (4, 1), (2, 2), (3, 2), (2, 3)]


# --------------------------------------------------------- the construction

@pytest.mark.parametrize("length,waits", SMALL)
def test_world_plan_and_sizes(length, waits):
    p = corridor_problem(length, waits)
    W = p.world
    assert is_state_determined(W)
    assert (len(W.vertices), len(W.edges)) == (6 * length + 5, 8 * length + 4)
    assert plan_actions(p) == [f"enter_{corridor_of(p)}"] + schedule(length, waits)
    assert p.terminal == {f"p{2 * (length + waits + 1)}"}
    verdict = solves(W, p.goal, p.plan, p.terminal)
    assert verdict.ok, verdict
    assert p.goal == {f"A{length}", f"B{length}"}


def test_world_moves_waits_and_disclosure():
    p = corridor_problem(3, seed=2)
    W = p.world
    assert W.initial == {"start"} and W.out("start") == {"enter_A": ("to_A0",),
                                                       "enter_B": ("to_B0",)}
    assert reached(W, ["enter_B", "ok", "wait", "ok", "move", "ok"]) == {"B1"}
    assert W.out("A1") == {"move": ("to_A2",), "wait": ("stay_A1",)}
    assert W.out("stay_A1") == {"ok": ("A1",)} and W.out("A3") == {}
    assert {p.h(e) for e in ("move", "wait")} == {"step"}
    assert {p.h(e) for e in ("enter_A", "enter_B")} == {"enter"} and p.h("ok") == "ok"
    assert p.groups["goal_region"] == {"A3", "to_A3", "B3", "to_B3"}
    assert [s.text for s in p.stipulations] == [GUARD, GOAL]
    assert (p.observer.name, p.scope) == ("perfect", "divulged")


@pytest.mark.parametrize("seed", range(6))
def test_the_guarded_cell_is_inside_the_plans_corridor(seed):
    p = corridor_problem(4, seed=seed)
    x = corridor_of(p)
    cells = {v for v in p.groups["guarded"] if v[0] in "AB"}
    assert len(cells) == 1
    (cell,) = cells
    assert cell[0] == x and 1 <= int(cell[1:]) <= 3
    assert p.groups["guarded"] == {cell, f"to_{cell}", f"stay_{cell}"}


@pytest.mark.parametrize("kwargs,says", [(dict(length=1), "length=1"), (dict(length=0), "length=0"),
                                         (dict(waits=0), "waits=0"),
                                         (dict(length=3, waits=-1), "waits=-1")])
def test_bad_arguments(kwargs, says):
    with pytest.raises(ValueError, match=says):
        corridor_problem(**kwargs)


def test_defaults():
    assert problem_to_json(corridor_problem()) == problem_to_json(corridor_problem(3, 1, seed=0))
    assert plan_actions(corridor_problem())[1:] == schedule(3, 1)


# --------------------------------------------------------- not trivial

@pytest.mark.parametrize("length,waits", SMALL)
def test_the_seed_cases_fail(length, waits):
    """D = P reveals the guarded cell; closure and world blur the arrival."""
    for seed in (0, 1):
        p = corridor_problem(length, waits, seed=seed)
        assert violated(p, p.plan) == {GUARD}
        assert GOAL in violated(p, divulged_from_spec(p, ["closure"]))
        assert GOAL in violated(p, p.world)


# --------------------------------------------------------- the optimum

@pytest.mark.parametrize("length,waits,seed", [(2, 1, 0), (2, 1, 3), (3, 1, 0), (3, 1, 1),
                                               (4, 1, 2), (2, 2, 0), (3, 2, 4), (2, 3, 1)])
def test_find_divulged_finds_the_claimed_optimum(length, waits, seed):
    p = corridor_problem(length, waits, seed=seed)
    r = find_divulged(p, timeout=120, explain=False)
    assert (r.status, r.states, r.optimal, r.verified) == ("found", claimed(length, waits),
                                                           True, True)
    assert r.impossible_below == claimed(length, waits)
    assert len(r.divulged.vertices) == claimed(length, waits)
    assert verify(p, r.divulged).ok and check(p, r.divulged).ok


def test_the_baseline_agrees_on_the_smallest_corridor():
    p = corridor_problem(2, 1, seed=5)
    below = exhaustive_divulged(p, max_states=3)
    assert (below.status, below.within) == ("none", 3)
    at = exhaustive_divulged(p, max_states=4)
    assert (at.status, at.states, at.optimal) == ("found", 4, True)


@pytest.mark.parametrize("length,waits", SMALL + [(5, 1), (6, 1), (8, 1), (3, 5), (2, 8)])
def test_the_lasso_is_a_solution(length, waits):
    """Upper bound: 2K vertices suffice, whichever corridor and cell the seed picks."""
    d = lasso(length, waits)
    assert len(d.vertices) == claimed(length, waits)
    for seed in (0, 1, 2):
        p = corridor_problem(length, waits, seed=seed)
        assert verify(p, d).ok


@pytest.mark.parametrize("length,waits", SMALL + [(5, 1), (6, 1), (8, 1), (3, 5)])
def test_no_two_of_the_first_2k_plan_vertices_can_share_a_d_vertex(length, waits):
    """Lower bound: each merge of two of p1 … p{2K} breaks the goal stipulation."""
    p = corridor_problem(length, waits, seed=length + waits)
    vertices = must_differ(length, waits)
    for a, b in combinations(vertices, 2):
        if p.plan.types[a] == p.plan.types[b]:
            assert GOAL in violated(p, quotient(p.plan, a, b)), (a, b)


@pytest.mark.parametrize("length,waits", [(2, 1), (4, 1), (3, 3)])
def test_the_lower_bound_stops_at_2k(length, waits):
    """The vertex after the last wait may join the one after ``enter``: the lasso's merge."""
    p = corridor_problem(length, waits)
    after_last_wait = f"p{claimed(length, waits) + 1}"
    merged = quotient(p.plan, "p1", after_last_wait)
    assert violated(p, merged) == {GUARD}
    # p{2K+1} … p{2K+4} (the last wait's ok, the last move, its ok) join p1 … p4
    assert len(merged.vertices) == claimed(length, waits) + 1


def test_quotient_merges_what_determinism_forces():
    p = corridor_problem(3, 1)     # move move wait move
    q = quotient(p.plan, "p2", "p4")
    # p2 = p4 forces p3 = p5 (their move successors), hence p4 = p6 (their ok successors)
    assert is_state_determined(q)
    assert len(q.vertices) == len(p.plan.vertices) - 3
    # three moves in a row are now in D: the goal three steps in, one early
    assert reached(q, ["enter_" + corridor_of(p), "ok"] + ["move", "ok"] * 3)
    assert GOAL in violated(p, q)


@settings(max_examples=20, deadline=None)
@given(length=st.integers(2, 6), waits=st.integers(1, 4), seed=st.integers(0, 10_000),
       data=st.data())
def test_bounds_hold_for_every_shape_and_seed(length, waits, seed, data):
    p = corridor_problem(length, waits, seed=seed)
    assert verify(p, lasso(length, waits)).ok
    a, b = data.draw(st.sampled_from([
        (u, v) for u, v in combinations(must_differ(length, waits), 2)
        if p.plan.types[u] == p.plan.types[v]]))
    assert GOAL in violated(p, quotient(p.plan, a, b))


# --------------------------------------------------------- seeds

def shape(problem) -> str:
    """The problem as JSON with the plan's corridor renamed ``P``, the other ``Q``, the
    guarded cell left out, and vertices and edges sorted."""
    ours = corridor_of(problem)
    rename = str.maketrans({ours: "P", "AB".replace(ours, ""): "Q"})
    fix = lambda label: label.translate(rename) if isinstance(label, str) \
        else sorted(x.translate(rename) for x in label)
    obj = problem_to_json(problem)
    world = obj["world"]
    canon = {
        "vertices": sorted((fix(v), t) for v, t in world["vertices"].items()),
        "edges": sorted((fix(u), fix(v), fix(l)) for u, v, l in world["edges"]),
        "goal_region": fix(world["groups"]["goal_region"]),
        "guarded": len(world["groups"]["guarded"]),
        "plan": sorted((u, v, fix(l)) for u, v, l in obj["plan"]["edges"]),
        "goal": fix(obj["goal"]),
        "rest": {k: obj[k] for k in ("terminal", "disclosure", "observer", "scope",
                                    "stipulations")},
    }
    return json.dumps(canon, sort_keys=True)


def test_seeds_change_the_problem_but_not_its_shape():
    problems = [corridor_problem(4, 2, seed=s) for s in range(16)]
    dumps = {json.dumps(problem_to_json(p)) for p in problems}
    assert len(dumps) == 16
    assert len({shape(p) for p in problems}) == 1
    assert {corridor_of(p) for p in problems} == {"A", "B"}
    assert len({frozenset(p.groups["guarded"]) for p in problems}) > 3


@pytest.mark.parametrize("size", [2, 3])
def test_seeds_keep_the_optimum(size):
    found = {find_divulged(FAMILIES["corridors"](size, seed), timeout=60, explain=False).states
             for seed in (0, 7)}
    assert found == {2 * size}


def test_same_seed_same_problem():
    for seed in (0, 1, 23):
        assert problem_to_json(corridor_problem(5, 2, seed=seed)) == \
            problem_to_json(corridor_problem(5, 2, seed=seed))
        assert problem_to_json(FAMILIES["corridors"](4, seed)) == \
            problem_to_json(corridor_problem(4, 1, seed=seed))
    # across processes (another PYTHONHASHSEED): test_families.py


# --------------------------------------------------------- generate

def test_generate_and_reload(tmp_path):
    paths = generate("corridors", [2, 5], [0, 1], tmp_path)
    assert [p.parent.name for p in paths] == ["corridors-2-0", "corridors-2-1",
                                             "corridors-5-0", "corridors-5-1"]
    back = load_problem(paths[3])
    assert problem_to_json(back) == problem_to_json(FAMILIES["corridors"](5, 1))
    with pytest.raises(ValueError):
        FAMILIES["corridors"](1, 0)


def test_cli_generate(tmp_path):
    r = CliRunner().invoke(app, ["generate", "corridors", "--size", "3", "--seed", "2",
                                 "-o", str(tmp_path)])
    assert r.exit_code == 0, r.output
    problem = load_problem(tmp_path / "corridors-3-2" / "problem.json")
    assert len(problem.world.vertices) == 23
    bad = CliRunner().invoke(app, ["generate", "corridors", "--size", "1", "-o", str(tmp_path)])
    assert bad.exit_code == 2 and "corridors" in bad.output and "Traceback" not in bad.output
