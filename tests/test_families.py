"""Tests of synth.bench.families: seeded home and grid problems, writing them to disk."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

from synth.bench.families import FAMILIES, generate, grid_problem, home_problem, write_problem
from synth.files.io import divulged_from_spec, load_problem, pgraph_to_json, problem_to_json
from synth.inference.observers import check
from synth.model.ops import is_state_determined, reached
from synth.model.solves import solves
from synth.synthesis.divulged import find_divulged
from synth.inference.verify import verify

from .conftest import ROOT, WHEELCHAIR

CASES = [
    ("home-2-1", lambda: home_problem(2, 1)),
    ("home-2-1-loud", lambda: home_problem(2, 1, quiet_yard=False, seed=5)),
    ("home-2-3", lambda: home_problem(2, 3, seed=1)),
    ("home-3-2", lambda: home_problem(3, 2, seed=2)),
    ("home-4-2-e2", lambda: home_problem(4, 2, seed=3, enterable=2)),
    ("grid-3-3", lambda: grid_problem(3, 3)),
    ("grid-4-3", lambda: grid_problem(4, 3, seed=7, guarded=3)),
    ("grid-2-1", lambda: grid_problem(2, 1)),
    ("grid-1-4", lambda: grid_problem(1, 4, seed=2)),
    ("grid-5-5-walls", lambda: grid_problem(5, 5, seed=4, walls=6)),
    ("homes-3", lambda: FAMILIES["homes"](3, 1)),
    ("grids-4", lambda: FAMILIES["grids"](4, 2)),
]
IDS = [name for name, _ in CASES]


def edge_set(graph_json: dict) -> set:
    return {(u, v, tuple(sorted([l] if isinstance(l, str) else l)))
            for u, v, l in graph_json["edges"]}


@pytest.mark.parametrize("make", [m for _, m in CASES], ids=IDS)
def test_round_trip_through_files(make, tmp_path):
    problem = make()
    path = write_problem(problem, tmp_path, "p")
    assert path == tmp_path / "p" / "problem.json"
    obj = json.loads(path.read_text())
    assert obj["world"] == "world.json" and obj["plan"] == "plan.json"
    back = load_problem(path)
    for mine, theirs in ((problem.world, back.world), (problem.plan, back.plan)):
        assert list(mine.vertices) == list(theirs.vertices)
        assert dict(mine.types) == dict(theirs.types)
        assert mine.initial == theirs.initial
        assert {(e.source, e.target, e.labels) for e in mine.edges} == \
            {(e.source, e.target, e.labels) for e in theirs.edges}
    assert [s.text for s in back.stipulations] == [s.text for s in problem.stipulations]
    assert back.goal == problem.goal and back.terminal == problem.terminal
    assert dict(back.disclosure) == dict(problem.disclosure)
    assert dict(back.groups) == dict(problem.groups)
    assert problem_to_json(back) == problem_to_json(problem)


@pytest.mark.parametrize("make", [m for _, m in CASES], ids=IDS)
def test_worlds_are_state_determined_and_plans_solve(make):
    problem = make()
    assert is_state_determined(problem.world)
    verdict = solves(problem.world, problem.goal, problem.plan, problem.terminal)
    assert verdict.ok, verdict


@pytest.mark.parametrize("make", [
    lambda seed: home_problem(3, 2, seed=seed),
    lambda seed: grid_problem(4, 4, seed=seed, walls=3),
    lambda seed: FAMILIES["homes"](2, seed),
    lambda seed: FAMILIES["grids"](3, seed),
], ids=["home", "grid-walls", "homes", "grids"])
def test_same_seed_same_json(make):
    for seed in (0, 1, 17):
        assert problem_to_json(make(seed)) == problem_to_json(make(seed))
    # the seed changes something (at least the vertex order)
    assert len({json.dumps(problem_to_json(make(seed))) for seed in range(4)}) > 1


def test_same_seed_same_json_across_processes():
    code = ("import json; from synth.bench.families import home_problem, grid_problem, "
            "corridor_problem; from synth.files.io import problem_to_json; "
            "print(json.dumps([problem_to_json(home_problem(3, 3, seed=4)), "
            "problem_to_json(grid_problem(4, 3, seed=4, walls=2)), "
            "problem_to_json(corridor_problem(4, 2, seed=4))]))")
    outs = set()
    for hash_seed in ("1", "2"):
        env = dict(os.environ, PYTHONHASHSEED=hash_seed)
        run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                             env=env, cwd=ROOT, check=True)
        outs.add(run.stdout)
    assert len(outs) == 1


def test_the_seed_does_not_change_the_meaning():
    a, b = home_problem(3, 3, seed=0), home_problem(3, 3, seed=9)
    assert dict(a.world.types) == dict(b.world.types)
    assert {e.source for e in a.world.edges} == {e.source for e in b.world.edges}
    assert a.goal == b.goal and dict(a.groups) == dict(b.groups)


# --------------------------------------------------------- the reference example

@pytest.mark.parametrize("quiet,file", [(True, "problem-quiet-yard.json"),
                                        (False, "problem.json")])
@pytest.mark.parametrize("seed", [0, 3])
def test_home_2_1_is_the_wheelchair_example(quiet, file, seed):
    ours = problem_to_json(home_problem(2, 1, seed=seed, quiet_yard=quiet))
    theirs = problem_to_json(load_problem(WHEELCHAIR / file))
    for key in ("world", "plan"):
        assert sorted(ours[key]["vertices"].items()) == sorted(theirs[key]["vertices"].items())
        assert ours[key]["initial"] == theirs[key]["initial"]
        assert edge_set(ours[key]) == edge_set(theirs[key])
        assert ours[key].get("groups") == theirs[key].get("groups")
    for key in ("goal", "terminal", "disclosure", "observer", "scope", "stipulations"):
        assert ours[key] == theirs[key], key


def test_home_2_1_seed_case_table():
    """MODEL §7, quiet yard: plan violates the guest's room, closure and world the yard."""
    p = home_problem(2, 1)
    violated = lambda spec: {v.stipulation.text for v in check(p, divulged_from_spec(p, [spec])).violations}
    assert "not only(guest_M)" in violated("plan")
    assert "any(yard) -> only(yard)" not in violated("plan")
    assert violated("closure") == {"any(yard) -> only(yard)"}
    assert violated("world") == {"any(yard) -> only(yard)"}
    loud = home_problem(2, 1, quiet_yard=False)
    assert not check(loud, loud.plan).ok
    assert check(loud, divulged_from_spec(loud, ["closure"])).ok
    assert check(loud, loud.world).ok


def test_find_divulged_home_2_1():
    p = home_problem(2, 1, seed=1)
    r = find_divulged(p, timeout=60)
    assert r.status == "found" and r.verified
    assert check(p, r.divulged).ok
    assert verify(p, r.divulged).ok


# --------------------------------------------------------- homes

def test_home_knowledge_sets():
    p = home_problem(3, 1)
    W = p.world
    assert reached(W, ["check_M", "empty"]) == {"at_L_S1.S2"}
    assert reached(W, ["check_M", "empty", "check_S1", "empty"]) == {"at_L_S2"}
    assert "at_L_S2" in p.groups["guest_S2"]
    assert reached(W, ["check_S1", "occ"]) == {"at_L_S1"}
    # entering M with the guest possibly there: intrude or learn it is elsewhere
    assert W.out("to_M_u") == {"intrude": ("at_M_intruded",), "arrive": ("at_M_S1.S2",)}
    # a bedroom that is not a candidate is entered safely
    assert W.out("to_M_S2") == {"arrive": ("at_M_S2",)}
    assert "at_M_intruded" in p.groups["guest_M"]
    assert [s.text for s in p.stipulations] == [
        "not only(guest_M)", "not only(guest_S1)", "not only(guest_S2)",
        "any(yard) -> only(yard)"]
    assert p.h("check_S2") == "act" and p.h("intrude") == "arrive" and p.h("occ") == "occ"


def test_home_sizes_grow():
    sizes = [len(FAMILIES["homes"](k, 0).world.vertices) for k in range(2, 6)]
    assert sizes == sorted(sizes) and len(set(sizes)) == len(sizes)


def test_home_loud_yards():
    p = home_problem(3, 2, quiet_yard=False)
    assert {x for e in p.world.edges if e.target.startswith(("at_B_", "at_F_"))
            for x in e.labels} == {"fresh_air"}


def test_home_plan_route_follows_the_seed():
    kitchens = {next(iter(e.labels)) for seed in range(12)
                for e in home_problem(2, 3, seed=seed).plan.edges if e.source == "p2"}
    assert kitchens <= {"go_K1", "go_K2", "go_K3"} and len(kitchens) > 1


@pytest.mark.parametrize("kwargs", [dict(bedrooms=1), dict(rooms=0), dict(enterable=0),
                                    dict(bedrooms=2, enterable=3)])
def test_home_bad_arguments(kwargs):
    with pytest.raises(ValueError):
        home_problem(**kwargs)


# --------------------------------------------------------- grids

def test_grid_structure():
    p = grid_problem(3, 3)
    W = p.world
    assert W.initial == {"c0_0"} and p.goal == {"c2_2"}
    assert reached(W, ["S", "bump"]) == {"c0_0"}
    assert reached(W, ["E", "ok"]) == {"c1_0"}
    assert W.out("bump_c0_0") == {"bump": ("c0_0",)}
    assert (p.h("N"), p.h("S"), p.h("E"), p.h("W")) == ("vertical", "vertical",
                                                       "horizontal", "horizontal")
    assert p.groups["goal_region"] == {"c2_2", "to_c2_2", "bump_c2_2"}
    guarded_cells = {v for v in p.groups["guarded"] if v.startswith("c")}
    assert len(guarded_cells) == 2 and not guarded_cells & {"c0_0", "c2_2"}
    # the plan is a shortest route and passes a guarded cell
    steps = [next(iter(e.labels)) for e in p.plan.edges if p.plan.types[e.source] == "act"]
    assert len(steps) == 4
    route_cells = {next(iter(reached(W, [x for s in steps[:i] for x in (s, "ok")])))
                   for i in range(1, len(steps))}
    assert route_cells & guarded_cells
    assert not check(p, p.plan).ok


def bump_moves(p) -> int:
    """How many (cell, move) pairs bump."""
    return sum(len(e.labels) for e in p.world.edges if e.target.startswith("bump_"))


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_grid_walls_bump(seed):
    plain, walled = grid_problem(4, 4, seed=seed), grid_problem(4, 4, seed=seed, walls=5)
    assert bump_moves(plain) == 16            # the border: 4 sides of 4 cells
    assert bump_moves(walled) == 16 + 2 * 5   # a wall bumps from both sides
    assert len(walled.plan.vertices) >= len(plain.plan.vertices)
    # more walls than fit without disconnecting the grid: as many as fit
    full = grid_problem(3, 3, seed=seed, walls=100)
    assert bump_moves(full) == 12 + 2 * 4     # a spanning tree keeps 8 of 12 passages
    assert solves(full.world, full.goal, full.plan, full.terminal).ok


@pytest.mark.parametrize("kwargs", [dict(width=1, height=1), dict(width=0, height=3),
                                    dict(width=3, height=3, guarded=-1)])
def test_grid_bad_arguments(kwargs):
    with pytest.raises(ValueError):
        grid_problem(**kwargs)


@pytest.mark.parametrize("seed", [0, 1])
def test_find_divulged_grid_3x3(seed, tmp_path):
    p = load_problem(write_problem(grid_problem(3, 3, seed=seed), tmp_path, "g"))
    r = find_divulged(p, max_states=4, timeout=20)
    assert r.status in ("found", "none", "unknown")
    if r.status == "found":
        assert r.verified and check(p, r.divulged).ok


# --------------------------------------------------------- families, generate

def test_families_random_is_seeded():
    p = FAMILIES["random"](6, 3)
    assert pgraph_to_json(p.world) == pgraph_to_json(FAMILIES["random"](6, 3).world)


@pytest.mark.parametrize("size, seed", [(6, 0), (8, 1), (12, 2)])
def test_families_feasible_has_a_d_that_find_divulged_finds(size, seed):
    from synth.encodings.instance import build_instance
    p = FAMILIES["feasible"](size, seed)
    assert pgraph_to_json(p.world) == pgraph_to_json(FAMILIES["feasible"](size, seed).world)
    assert build_instance(p).escapes and not check(p, p.world, witnesses=False).ok
    r = find_divulged(p, timeout=60, explain=False)
    assert r.status == "found" and r.verified and r.optimal
    assert check(p, r.divulged).ok
    # and "random" at the same seed is the first non-trivial problem, feasible or not
    q = FAMILIES["random"](size, seed)
    assert len(q.world.vertices) == len(p.world.vertices) == size


def test_generate(tmp_path):
    paths = generate("homes", [2, 3], [0, 1], tmp_path)
    assert [p.parent.name for p in paths] == ["homes-2-0", "homes-2-1", "homes-3-0", "homes-3-1"]
    for p in paths:
        assert load_problem(p).stipulations
    with pytest.raises(ValueError):
        generate("castles", [2], [0], tmp_path)
