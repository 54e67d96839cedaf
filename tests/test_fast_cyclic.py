"""The strong-cyclic closure on arrays is the reference's (MODEL §2.1).

``closure(ArrayPGraph(...), goal, "strong-cyclic")`` runs
:func:`synth.model.fast_cyclic.cyclic_set`; on random state-determined worlds
it gives the reference's S (green), red, π and P*, with numpy for every
frontier, with the list loop for every frontier and with the mix; S and π
satisfy MODEL §2.1 checked directly; the command line answers alike with and
without the array reader.
"""

from __future__ import annotations

from collections import deque

import pytest
from hypothesis import HealthCheck, given, settings

import synth.model.fast_cyclic as fast_cyclic
from synth.errors import InputError
from synth.model.arrays import ArrayPGraph, arrays_of
from synth.model.closure import closure
from synth.model.pgraph import ACT, OBS, PGraph
from synth.model.problem import STRONG_CYCLIC

import tests.test_arrays_cli as arrays_cli
from tests.test_arrays import same_graph, worlds

SETTINGS = settings(max_examples=150, deadline=None,
                    suppress_health_check=[HealthCheck.too_slow])


def cyclic_on_arrays(w, goal, small):
    kept = fast_cyclic.SMALL
    fast_cyclic.SMALL = small        # 0: numpy for every frontier; 10**9: the list loop
    try:
        return closure(ArrayPGraph(arrays_of(w)), goal, STRONG_CYCLIC)
    finally:
        fast_cyclic.SMALL = kept


@pytest.mark.parametrize("small", [0, 3, 10 ** 9])
@SETTINGS
@given(worlds())
def test_cyclic_closure_on_arrays_is_the_reference(small, world):
    w, goal = world
    fast = cyclic_on_arrays(w, goal, small)
    ref = closure(w, goal, STRONG_CYCLIC)
    answer = lambda c: (c.green, c.red, dict(c.policy), c.solvable, c.graph is None)  # noqa: E731
    assert answer(fast) == answer(ref)
    if ref.graph is not None:
        same_graph(fast.graph, ref.graph)


def goal_distance(w, S, goal) -> dict:
    """Distances to the goal inside S, by a forward search from each vertex (an oracle
    independent of the backward search of both implementations)."""
    dist = {}
    for v in S:
        seen, queue = {v: 0}, deque([v])
        while queue:
            u = queue.popleft()
            if u in goal:
                dist[v] = seen[u]
                break
            for ts in w.out(u).values():
                for t in ts:
                    if t in S and t not in seen:
                        seen[t] = seen[u] + 1
                        queue.append(t)
    return dist


@SETTINGS
@given(worlds())
def test_the_set_and_policy_meet_the_definition(world):
    """MODEL §2.1: every vertex of S reaches a goal inside S; a non-goal obs vertex of S has
    observations, all into S; π[v] leads into S, one step nearer the goal."""
    w, goal = world
    c = cyclic_on_arrays(w, goal, 3)
    S = c.green
    assert goal <= S
    dist = goal_distance(w, S, goal)
    assert set(dist) == S
    for v in S - goal:
        row = w.out(v)
        if w.types[v] == OBS:
            assert row and all(t in S for ts in row.values() for t in ts)
        else:
            (t,) = row[c.policy[v]]
            assert dist[t] == dist[v] - 1


def test_no_goal_no_set():
    w = PGraph.build({"s": ACT, "o": OBS}, ["s"], [("s", "o", "go"), ("o", "s", "back")])
    c = closure(ArrayPGraph(arrays_of(w)), [], STRONG_CYCLIC)
    assert (c.solvable, c.graph, c.green, c.red) == (False, None, frozenset(), {"s", "o"})


def test_an_unknown_goal_is_named():
    w = ArrayPGraph(arrays_of(PGraph.build({"s": ACT}, ["s"], [])))
    with pytest.raises(InputError, match="goal vertex is not a world vertex"):
        closure(w, ["nowhere"], STRONG_CYCLIC)


COMMANDS = [["closure", "problem.json", "--solution", "strong-cyclic"],
            ["closure", "problem.json", "--solution", "strong-cyclic", "--json", "-o", "OUT"],
            ["closure", "cyclic.json", "--json"],
            ["solves", "problem.json", "--solution", "strong-cyclic", "--json"],
            ["solves", "solves.json"], ["solves", "solves.json", "--json"],
            ["solves", "cyclic.json"], ["solves", "cyclic.json", "--json"]]


@pytest.mark.parametrize("seed", [3, 4])
def test_commands_answer_alike_with_and_without_arrays(tmp_path, monkeypatch, seed):
    """``solves.json``: the goal holds the terminal vertices too (so the search meets a
    cycle, not a terminal state outside the goal); ``cyclic.json``: the same, strong-cyclic."""
    import json
    arrays_cli.world_files(tmp_path, seed)
    doc = json.loads((tmp_path / "problem.json").read_text())
    doc["goal"] = sorted(set(doc["goal"]) | set(doc["terminal"]))
    (tmp_path / "solves.json").write_text(json.dumps(doc))
    doc["solution"] = "strong-cyclic"
    (tmp_path / "cyclic.json").write_text(json.dumps(doc))
    monkeypatch.setattr(arrays_cli, "COMMANDS", COMMANDS)
    fast = arrays_cli.run_all(tmp_path, monkeypatch, 0)
    reference = arrays_cli.run_all(tmp_path, monkeypatch, 1 << 60)
    for a, b in zip(fast, reference):
        assert a == b, a[0]
    assert {code for _, code, _, _ in fast} == {0, 1}      # both verdicts met


@pytest.mark.parametrize("small", [0, 10 ** 9])
def test_backward_levels_are_distances_and_minus_one(small):
    """``backward_levels``: each vertex's distance to the sources along transitions,
    through ``inside`` vertices, -1 for one that does not reach them (both frontiers)."""
    import numpy as np
    w = PGraph.build({"a": ACT, "b": OBS, "c": ACT, "d": OBS, "e": OBS}, ["a"],
                     [("a", "b", "x"), ("b", "c", "o"), ("c", "d", "y"), ("d", "a", "p"),
                      ("a", "e", "z")])
    A = arrays_of(w)
    at = {n: i for i, n in enumerate(A.names)}
    inside = np.array([n != "c" for n in A.names])
    kept = fast_cyclic.SMALL
    fast_cyclic.SMALL = small
    try:
        dist = fast_cyclic.backward_levels(A.into, np.array([at["b"]]), inside)
    finally:
        fast_cyclic.SMALL = kept
    assert {n: int(dist[at[n]]) for n in A.names} == {"a": 1, "b": 0, "c": -1, "d": 2,
                                                      "e": -1}
