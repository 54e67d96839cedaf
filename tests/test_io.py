"""Tests of synth.files.io: reading, validating and writing the MODEL §5 files."""

from __future__ import annotations

from synth.deadline import Deadline

import copy
import json
import os
import time
from pathlib import Path
from types import MappingProxyType

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from synth.model.observer import FilterObserver
from synth.errors import FormulaError, InputError
from synth.files.io import (filter_from_json, filter_to_json, load_filter, load_pgraph, load_problem,
                      pgraph_from_json, pgraph_to_json, problem_from_json, problem_to_json,
                      read_json, save_json, save_pgraph, vertex_names)
from synth.model.ops import is_state_determined
from synth.model.pgraph import ACT, OBS, Filter, PGraph
from synth.model.problem import DIVULGED, EXECUTED, PERFECT, WORLD

from tests.conftest import WHEELCHAIR
from tests.strategies import filters, pgraphs

GRAPH = {
    "vertices": {"a0": "act", "o1": "obs", "a1": "act"},
    "initial": ["a0"],
    "edges": [["a0", "o1", ["go", "wait"]], ["o1", "a1", "ok"], ["a1", "o1", "go"]],
    "groups": {"start": ["a0"]},
}


def graph(**changes) -> dict:
    g = copy.deepcopy(GRAPH)
    for k, v in changes.items():
        if v is None:
            del g[k]
        else:
            g[k] = v
    return g


def error(fn, *args, **kwargs) -> InputError:
    with pytest.raises(InputError) as info:
        fn(*args, **kwargs)
    return info.value


def assert_located(err: InputError, file: str | None, key: str | None, value=InputError._UNSET):
    text = str(err)
    if file is not None:
        assert err.file == file and text.startswith(file + ": "), text
    if key is not None:
        assert err.key == key and f": {key}: " in text, text
    if value is not InputError._UNSET:
        assert f"(got {value!r})" in text, text


# ------------------------------------------------------------------ p-graphs

def test_valid_graph_loads():
    g = pgraph_from_json(GRAPH, file="w.json")
    assert g.vertices == ("a0", "o1", "a1")
    assert g.types == {"a0": ACT, "o1": OBS, "a1": ACT}
    assert g.initial == {"a0"}
    assert g.actions == {"go", "wait"} and g.observations == {"ok"}
    assert g.groups == {"start": frozenset({"a0"})}
    assert sorted(g.succ("a0", "wait")) == ["o1"]


def test_input_is_not_mutated():
    obj = graph()
    pgraph_from_json(obj)
    assert obj == GRAPH


def test_duplicate_edges_merge():
    g = pgraph_from_json(graph(edges=[["a0", "o1", "go"], ["a0", "o1", ["wait", "go"]],
                                      ["o1", "a1", "ok"]]))
    assert len(g.edges) == 2
    assert {e.labels for e in g.edges} == {frozenset({"go", "wait"}), frozenset({"ok"})}


@pytest.mark.parametrize("obj, key, value, words", [
    # not an object
    (["a0"], None, ["a0"], "must be a JSON object"),
    ("graph", None, "graph", "must be a JSON object"),
    # unknown keys (the allowed ones are listed)
    (graph(colour="red"), "colour", "colour", "allowed keys: vertices, initial, edges, groups"),
    # missing keys
    (graph(edges=None), None, InputError._UNSET, "missing key 'edges'"),
    (graph(vertices=None), None, InputError._UNSET, "missing key 'vertices'"),
    (graph(initial=None), None, InputError._UNSET, "missing key 'initial'"),
    # wrong JSON types
    (graph(vertices=["a0", "o1"]), "vertices", ["a0", "o1"],
     "this is a filter file, but a p-graph file"),
    (graph(initial="a0"), "initial", "a0", "must be a list"),
    (graph(initial=[0]), "initial[0]", 0, "a number"),
    (graph(edges={"a0": "o1"}), "edges", {"a0": "o1"}, "must be a list"),
    (graph(groups=["a0"]), "groups", ["a0"], "must be an object"),
    (graph(groups={"start": "a0"}), "groups.start", "a0", "must be a list"),
    (graph(groups={"start": [1]}), "groups.start", 1, "a number"),
    (graph(actions="go"), "actions", "go", "must be a list"),
    (graph(observations=[None]), "observations[0]", None, "null"),
    (graph(edges=[["a0", 7, "go"]]), "edges[0]", 7, "a number"),
    (graph(edges=[["a0", "o1", 3]]), "edges[0]", 3, "a string or a list"),
    # vertex type not act/obs
    (graph(vertices={"a0": "ack", "o1": "obs"}), "vertices.a0", "ack", "'act' or 'obs'"),
    (graph(vertices={"a 0": 1}), 'vertices["a 0"]', 1, "'act' or 'obs'"),
    (graph(vertices={"": "act"}), "vertices", "", "non-empty strings"),
    # empty vertex set, empty initial, initial of two types
    (graph(vertices={}), "vertices", {}, "at least one vertex"),
    (graph(initial=[]), "initial", [], "at least one initial vertex"),
    (graph(initial=["a0", "o1"]), "initial", ["a0", "o1"], "one type"),
    # dangling references
    (graph(edges=[["a0", "zz", "go"]]), "edges[0]", "zz", "unknown vertex"),
    (graph(edges=[["o1", "a1", "ok"], ["zz", "o1", "go"]]), "edges[1]", "zz", "unknown vertex"),
    (graph(initial=["a0", "zz"]), "initial[1]", "zz", "not a vertex"),
    (graph(groups={"yard": ["a0", "zz"]}), "groups.yard", "zz", "unknown vertex"),
    # edge not a 3-list
    (graph(edges=[["a0", "o1"]]), "edges[0]", ["a0", "o1"], "[from, to, label or [labels]]"),
    (graph(edges=["a0"]), "edges[0]", "a0", "[from, to, label or [labels]]"),
    # empty label list, non-string labels
    (graph(edges=[["a0", "o1", []]]), "edges[0]", [], "at least one label"),
    (graph(edges=[["a0", "o1", ["go", 5]]]), "edges[0]", 5, "a label must be a string"),
    (graph(edges=[["a0", "o1", [""]]]), "edges[0]", "", "empty string"),
    # act→act and obs→obs
    (graph(edges=[["a0", "a1", "go"]]), "edges[0]", ["a0", "a1"], "both ends are 'act'"),
    (graph(vertices={"a0": "act", "o1": "obs", "o2": "obs"}, edges=[["o1", "o2", "ok"]],
           groups=None), "edges[0]", ["o1", "o2"], "both ends are 'obs'"),
    # an edge leaving an act vertex with a declared observation, and vice versa
    (graph(observations=["ok", "go"]), "edges[0]", "go", "carries a declared observation"),
    (graph(actions=["go", "wait", "ok"]), "edges[1]", "ok", "carries a declared action"),
    # an event both action and observation: declared lists overlap, or used both ways
    (graph(actions=["go", "wait", "ok"], observations=["ok"]), "observations", "ok",
     "both an action and an observation"),
    (graph(edges=[["a0", "o1", "go"], ["o1", "a1", ["ok", "go"]]]), "edges[1]", "go",
     "both an action and an observation"),
    # label not in a declared alphabet
    (graph(actions=["go"]), "edges[0]", "wait", "not in the declared actions"),
    (graph(observations=["fine"]), "edges[1]", "ok", "not in the declared observations"),
])
def test_pgraph_errors(obj, key, value, words):
    err = error(pgraph_from_json, obj, file="w.json")
    assert_located(err, "w.json", key, value)
    assert words in str(err)


def test_an_event_used_both_ways_names_its_first_use():
    err = error(pgraph_from_json, graph(edges=[["a0", "o1", "go"], ["o1", "a1", ["ok", "go"]]]))
    assert ("an event cannot be both an action and an observation: it is one of the actions on "
            "edges[0] and one of the observations here") in str(err)


def test_declared_alphabets_are_kept():
    g = pgraph_from_json(graph(actions=["go", "wait", "stay"], observations=["ok", "bad"]))
    assert g.actions == {"go", "wait", "stay"} and g.observations == {"ok", "bad"}


def test_long_values_are_cut_short():
    err = error(pgraph_from_json, list(range(500)), file="w.json")
    assert len(str(err)) < 200 and "..." in str(err)


# ------------------------------------------------------------------- filters

FILTER = {"vertices": ["q0", "q1"], "initial": ["q0"],
          "edges": [["q0", "q1", ["act", "arrive"]], ["q1", "q1", "act"]]}


def test_filter_loads_untyped():
    f = filter_from_json(FILTER)
    assert isinstance(f, Filter)
    assert f.vertices == ("q0", "q1") and f.initial == {"q0"}
    assert f.alphabet == {"act", "arrive"}
    assert filter_from_json({**FILTER, "alphabet": ["act", "arrive", "x"]}).alphabet == \
        {"act", "arrive", "x"}


@pytest.mark.parametrize("obj, key, value, words", [
    (["q0"], None, ["q0"], "must be a JSON object"),
    ({**FILTER, "groups": {}}, "groups", "groups", "allowed keys: vertices, initial, edges, alphabet"),
    ({k: v for k, v in FILTER.items() if k != "initial"}, None, InputError._UNSET,
     "missing key 'initial'"),
    ({**FILTER, "vertices": {"q0": "act"}}, "vertices", {"q0": "act"},
     "this is a p-graph file, but a filter file"),
    ({**FILTER, "vertices": []}, "vertices", [], "at least one vertex"),
    ({**FILTER, "vertices": ["q0", "q1", "q0"]}, "vertices[2]", "q0", "listed twice"),
    ({**FILTER, "initial": []}, "initial", [], "at least one initial vertex"),
    ({**FILTER, "initial": ["q9"]}, "initial[0]", "q9", "not a vertex"),
    ({**FILTER, "edges": [["q0", "q9", "act"]]}, "edges[0]", "q9", "unknown vertex"),
    ({**FILTER, "edges": [["q0", "q1"]]}, "edges[0]", ["q0", "q1"], "[from, to"),
    ({**FILTER, "edges": [["q0", "q1", []]]}, "edges[0]", [], "at least one label"),
    ({**FILTER, "edges": [["q0", "q1", [1]]]}, "edges[0]", 1, "must be a string"),
    ({**FILTER, "alphabet": ["act"]}, "edges[0]", "arrive", "not in the declared alphabet"),
    ({**FILTER, "alphabet": "act"}, "alphabet", "act", "must be a list"),
])
def test_filter_errors(obj, key, value, words):
    err = error(filter_from_json, obj, file="i.json")
    assert_located(err, "i.json", key, value)
    assert words in str(err)


# ------------------------------------------------------------- reading files

def test_load_missing_file(tmp_path):
    path = tmp_path / "nope.json"
    err = error(load_pgraph, path)
    assert_located(err, str(path), None)
    assert "no such file" in str(err)


def test_load_directory_and_unreadable(tmp_path):
    assert "directory" in str(error(load_pgraph, tmp_path))
    bad = tmp_path / "bad.json"
    bad.write_bytes(b'{"vertices": "\xff"}')
    assert_located(error(load_pgraph, bad), str(bad), None)
    assert "UTF-8" in str(error(load_pgraph, bad))


def test_load_invalid_json_gives_line_and_column(tmp_path):
    path = tmp_path / "w.json"
    path.write_text('{\n "vertices": {"a0": "act"},\n "initial": ["a0"]\n "edges": []\n}\n')
    err = error(load_pgraph, path)
    assert_located(err, str(path), None)
    assert "invalid JSON" in str(err) and "line 4, column 2" in str(err)


def test_load_duplicate_key(tmp_path):
    path = tmp_path / "w.json"
    path.write_text('{"vertices": {"a0": "act", "a0": "obs"}, "initial": ["a0"], "edges": []}')
    err = error(load_pgraph, path)
    assert_located(err, str(path), None, "a0")
    assert "twice" in str(err)


def test_load_errors_name_the_file(tmp_path):
    path = tmp_path / "w.json"
    save_json(graph(vertices={"a0": "ack"}), path)
    assert_located(error(load_pgraph, path), str(path), "vertices.a0", "ack")
    path = tmp_path / "i.json"
    save_json({**FILTER, "initial": ["q9"]}, path)
    assert_located(error(load_filter, path), str(path), "initial[0]", "q9")


# ------------------------------------------------------------------ problems

WORLD_GRAPH = {
    "vertices": {"a0": "act", "o1": "obs", "a1": "act", "a2": "act"},
    "initial": ["a0"],
    "edges": [["a0", "o1", "go"], ["o1", "a1", "ok"], ["o1", "a2", "bad"]],
    "groups": {"left": ["a1"]},
}
PLAN_GRAPH = {
    "vertices": {"p0": "act", "p1": "obs", "p2": "act", "p3": "act"},
    "initial": ["p0"],
    "edges": [["p0", "p1", "go"], ["p1", "p2", "ok"], ["p1", "p3", "bad"]],
}
PROBLEM = {"world": "world.json", "goal": ["a1"], "plan": "plan.json",
           "stipulations": ["not only(left)"]}


@pytest.fixture
def pdir(tmp_path) -> Path:
    save_json(WORLD_GRAPH, tmp_path / "world.json")
    save_json(PLAN_GRAPH, tmp_path / "plan.json")
    save_json(PROBLEM, tmp_path / "problem.json")
    return tmp_path


def write_problem(pdir: Path, **changes) -> Path:
    obj = copy.deepcopy(PROBLEM)
    for k, v in changes.items():
        if v is None:
            del obj[k]
        else:
            obj[k] = v
    path = pdir / "problem.json"
    save_json(obj, path)
    return path


def problem_error(pdir: Path, **changes) -> tuple[InputError, str]:
    path = write_problem(pdir, **changes)
    return error(load_problem, path), str(path)


def test_problem_defaults(pdir):
    p = load_problem(pdir / "problem.json")
    assert p.source == str(pdir / "problem.json")
    assert p.goal == {"a1"}
    assert p.terminal == {"p2", "p3"}            # plan vertices without out-edges
    assert p.observer == PERFECT and p.scope == DIVULGED
    assert dict(p.disclosure) == {}
    assert p.groups == {"left": frozenset({"a1"})}
    assert [s.text for s in p.stipulations] == ["not only(left)"]
    assert p.stipulations[0].formula.evaluate(frozenset({"a1", "a2"}), p.groups)


def test_problem_all_keys(pdir, tmp_path):
    path = write_problem(pdir, terminal=["p2"], disclosure={"go": "move", "bad": "ok"},
                         observer=WORLD.name, scope=EXECUTED, groups={"right": ["a2"]})
    p = load_problem(path)
    assert p.terminal == {"p2"} and p.observer == WORLD and p.scope == EXECUTED
    assert p.h("go") == "move" and p.h("bad") == "ok" and p.h("ok") == "ok"
    assert p.groups == {"left": frozenset({"a1"}), "right": frozenset({"a2"})}


def test_relative_paths_resolve_against_the_problem_file(tmp_path, monkeypatch):
    (tmp_path / "graphs").mkdir()
    (tmp_path / "problems").mkdir()
    save_json(WORLD_GRAPH, tmp_path / "graphs" / "world.json")
    save_json(PLAN_GRAPH, tmp_path / "graphs" / "plan.json")
    save_json(FILTER, tmp_path / "graphs" / "filter.json")
    save_json({**PROBLEM, "world": "../graphs/world.json", "plan": "../graphs/plan.json",
               "observer": "../graphs/filter.json"}, tmp_path / "problems" / "p.json")
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)
    p = load_problem(tmp_path / "problems" / "p.json")
    assert set(p.world.vertices) == set(WORLD_GRAPH["vertices"])
    assert isinstance(p.observer, FilterObserver) and p.observer.filter.vertices == ("q0", "q1")
    # problem_from_json: base_dir given, else the file's directory
    obj = read_json(tmp_path / "problems" / "p.json")
    assert len(problem_from_json(obj, base_dir=tmp_path / "problems").world) == 4
    assert len(problem_from_json(obj, file=str(tmp_path / "problems" / "p.json")).world) == 4


def test_inline_world_plan_observer():
    obj = {**PROBLEM, "world": WORLD_GRAPH, "plan": PLAN_GRAPH, "observer": FILTER}
    p = problem_from_json(obj, file="p.json")
    assert p.world.groups == {"left": frozenset({"a1"})}
    assert p.plan.initial == {"p0"}
    assert isinstance(p.observer, FilterObserver) and p.observer.filter.alphabet == {"act", "arrive"}
    assert p.source == "p.json"


def test_inline_errors_are_located_under_their_key():
    bad_world = copy.deepcopy(WORLD_GRAPH)
    bad_world["vertices"]["a0"] = "ack"
    err = error(problem_from_json, {**PROBLEM, "world": bad_world}, file="p.json")
    assert_located(err, "p.json", "world.vertices.a0", "ack")
    bad_plan = {**PLAN_GRAPH, "edges": [["p0", "p9", "go"]]}
    err = error(problem_from_json, {**PROBLEM, "world": WORLD_GRAPH, "plan": bad_plan},
                file="p.json")
    assert_located(err, "p.json", "plan.edges[0]", "p9")
    bad_filter = {**FILTER, "initial": ["q9"]}
    err = error(problem_from_json, {**PROBLEM, "world": WORLD_GRAPH, "plan": PLAN_GRAPH,
                                    "observer": bad_filter}, file="p.json")
    assert_located(err, "p.json", "observer.initial[0]", "q9")
    err = error(problem_from_json, {**PROBLEM, "world": {**WORLD_GRAPH, "colour": 1}},
                file="p.json")
    assert_located(err, "p.json", "world.colour", "colour")


def test_nested_file_errors_name_the_nested_file(pdir):
    bad_world = copy.deepcopy(WORLD_GRAPH)
    bad_world["edges"].append(["a0", "a1", "go"])
    save_json(bad_world, pdir / "world.json")
    assert_located(error(load_problem, pdir / "problem.json"), str(pdir / "world.json"),
                   "edges[3]", ["a0", "a1"])
    (pdir / "plan.json").write_text("{ nope")
    save_json(WORLD_GRAPH, pdir / "world.json")
    err = error(load_problem, pdir / "problem.json")
    assert_located(err, str(pdir / "plan.json"), None)
    assert "line 1, column 3" in str(err)
    save_json(PLAN_GRAPH, pdir / "plan.json")
    save_json({**FILTER, "edges": [["q0", "q9", "a"]]}, pdir / "filter.json")
    err, _ = problem_error(pdir, observer="filter.json")
    assert_located(err, str(pdir / "filter.json"), "edges[0]", "q9")


def test_observer_filter_file(pdir):
    save_json(FILTER, pdir / "filter.json")
    p = load_problem(write_problem(pdir, observer="filter.json"))
    assert isinstance(p.observer, FilterObserver) and p.observer.filter.initial == {"q0"}


@pytest.mark.parametrize("changes, key, value, words", [
    (dict(colour=1), "colour", "colour", "allowed keys: world, goal, plan"),
    (dict(world=None), None, InputError._UNSET, "missing key 'world'"),
    (dict(goal=None), None, InputError._UNSET, "missing key 'goal'"),
    (dict(world=3), "world", 3, "a file name or an inline object"),
    (dict(world="nope.json"), "world", "nope.json", "no such file"),
    (dict(plan="nope.json"), "plan", "nope.json", "no such file"),
    (dict(goal="a1"), "goal", "a1", "must be a list"),
    (dict(goal=["a1", "zz"]), "goal[1]", "zz", "not a vertex of the world"),
    (dict(terminal=["p2", "a1"]), "terminal[1]", "a1", "not a vertex of the plan"),
    (dict(disclosure=["go"]), "disclosure", ["go"], "must be an object"),
    (dict(disclosure={"go": ""}), "disclosure.go", "", "empty string"),
    (dict(disclosure={"go": 1}), "disclosure.go", 1, "must be a string"),
    (dict(observer="perfct"), "observer", "perfct", "must be 'perfect', 'world'"),
    (dict(observer=1), "observer", 1, "must be 'perfect', 'world'"),
    (dict(scope="everything"), "scope", "everything", "'divulged' or 'executed'"),
    (dict(groups={"right": ["a2", "zz"]}), "groups.right", "zz", "unknown vertex"),
    (dict(groups={"left": ["a1"]}), "groups.left", "left", "both here and in the world"),
    (dict(stipulations="not only(left)"), "stipulations", "not only(left)", "must be a list"),
    (dict(stipulations=["true", 3]), "stipulations[1]", 3, "must be a string"),
    (dict(stipulations=["true", "any(kitchen)"]), "stipulations[1]", "kitchen", "unknown name"),
])
def test_problem_errors(pdir, changes, key, value, words):
    err, file = problem_error(pdir, **changes)
    assert_located(err, file, key, value)
    assert words in str(err)


def test_group_clash_is_an_error_even_when_identical(pdir):
    err, file = problem_error(pdir, groups={"right": ["a2"], "left": ["a1"]})
    assert_located(err, file, "groups.left", "left")
    assert str(pdir / "world.json") in str(err)


def test_stipulation_syntax_error_has_key_and_column(pdir):
    err, file = problem_error(pdir, stipulations=["true", "any(left) -> (only(left)"])
    assert isinstance(err, FormulaError)
    assert_located(err, file, "stipulations[1]")
    assert err.column is not None and f"at column {err.column}" in str(err)
    assert "any(left) -> (only(left)" in str(err)


def test_stipulation_names_use_the_merged_groups(pdir):
    p = load_problem(write_problem(pdir, groups={"right": ["a2"]},
                                   stipulations=["any(right) -> !left", "a2 | left"]))
    assert len(p.stipulations) == 2
    err, file = problem_error(pdir, groups={"a1": ["a2"]}, stipulations=["any(a1)"])
    assert_located(err, file, "stipulations[0]", "a1")
    assert "ambiguous" in str(err)


def test_world_must_be_state_determined(pdir):
    world = copy.deepcopy(WORLD_GRAPH)
    world["edges"].append(["o1", "a2", "ok"])
    save_json(world, pdir / "world.json")
    err = error(load_problem, pdir / "problem.json")
    assert str(err) == (f"{pdir / 'world.json'}: world: the world is not state-determined: "
                        "execution ['go', 'ok'] reaches 2 vertices ('a1', 'a2')")
    err = error(problem_from_json, {**PROBLEM, "world": world}, file="p.json", base_dir=pdir)
    assert str(err).startswith("p.json: world: the world is not state-determined: "
                               "execution ['go', 'ok']")


def test_event_action_in_world_observation_in_plan(pdir):
    plan = {"vertices": {"p0": "act", "p1": "obs", "p2": "act"}, "initial": ["p0"],
            "edges": [["p0", "p1", "wait"], ["p1", "p2", "go"]]}
    save_json(plan, pdir / "plan.json")
    err = error(load_problem, pdir / "problem.json")
    assert_located(err, str(pdir / "problem.json"), "plan", "go")
    assert "both an action and an observation" in str(err)
    plan["edges"] = [["p0", "p1", "ok"]]
    save_json(plan, pdir / "plan.json")
    assert_located(error(load_problem, pdir / "problem.json"), str(pdir / "problem.json"),
                   "plan", "ok")


def test_plan_and_world_initial_types_agree(pdir):
    plan = {"vertices": {"p1": "obs", "p2": "act"}, "initial": ["p1"],
            "edges": [["p1", "p2", "ok"]]}
    save_json(plan, pdir / "plan.json")
    err = error(load_problem, pdir / "problem.json")
    assert_located(err, str(pdir / "problem.json"), "plan", ["p1"])
    assert "'obs'" in str(err) and "'act'" in str(err)


# ---------------------------------------------------------------- wheelchair

@pytest.mark.parametrize("name", ["problem.json", "problem-quiet-yard.json"])
def test_wheelchair_problems_load(name):
    p = load_problem(WHEELCHAIR / name)
    assert p.source == str(WHEELCHAIR / name)
    assert is_state_determined(p.world)
    assert p.terminal == {"p7"}
    assert p.goal == {"at_B_M", "at_B_S", "at_B_u"}
    assert {"yard", "back_yard", "guest_M", "guest_S"} <= set(p.groups)
    assert p.groups == p.world.groups
    assert p.h("intrude") == "arrive" and p.h("go_M") == "act"
    assert len(p.stipulations) == 3 and p.observer == PERFECT and p.scope == DIVULGED


def test_wheelchair_groups_merge(tmp_path):
    obj = read_json(WHEELCHAIR / "problem.json")
    obj["groups"] = {"bedroom": ["at_M_S"]}
    obj["stipulations"].append("not only(bedroom)")
    p = problem_from_json(obj, file="p.json", base_dir=WHEELCHAIR)
    assert p.groups["bedroom"] == {"at_M_S"} and "yard" in p.groups
    obj["groups"] = {"yard": ["at_B_u"]}
    assert_located(error(problem_from_json, obj, file="p.json", base_dir=WHEELCHAIR),
                   "p.json", "groups.yard", "yard")


def test_an_unknown_name_of_thousands_of_characters_is_shown_cut_short():
    """A stipulation may name 9999 characters' worth of name (a digit run joined to
    letters is a name); the error names the key and shows a prefix of it."""
    obj = read_json(WHEELCHAIR / "problem.json")
    name = "9" * 5000 + "guest_S"
    obj["stipulations"].append(f"not only({name})")
    err = error(problem_from_json, obj, file="p.json", base_dir=WHEELCHAIR)
    assert err.key == f"stipulations[{len(obj['stipulations']) - 1}]"
    assert "unknown name" in str(err) and len(str(err)) < 300, len(str(err))
    assert err.value == name            # the value itself stays whole for callers


@pytest.mark.parametrize("name", ["wo\rld", "a\nb", "tab\there", "bell\x07"])
def test_a_key_with_a_line_break_or_control_character_stays_on_one_line(name):
    obj = read_json(WHEELCHAIR / "problem.json")
    obj[name] = obj.pop("world")
    err = error(problem_from_json, obj, file="p.json", base_dir=WHEELCHAIR)
    assert err.key == name                          # the key itself, for callers
    text = str(err)
    assert text.isprintable() and repr(name)[1:-1] in text, text


EXAMPLE_GRAPHS = sorted(p.name for p in WHEELCHAIR.glob("*.json")
                        if not p.name.startswith("problem"))


@pytest.mark.parametrize("name", EXAMPLE_GRAPHS)
def test_example_graphs_round_trip(name):
    g = load_pgraph(WHEELCHAIR / name)
    assert canon(pgraph_from_json(pgraph_to_json(g))) == canon(g)
    # the shipped files are already in the written format, up to order
    assert_same_json(pgraph_to_json(g), read_json(WHEELCHAIR / name))


def assert_same_json(ours: dict, theirs: dict):
    def norm(d):
        d = dict(d)
        d["edges"] = sorted(map(json.dumps, d["edges"]))
        d["groups"] = {k: sorted(v) for k, v in d.get("groups", {}).items()}
        return d
    assert norm(ours) == norm(theirs)


# ------------------------------------------------------------------- writing

def canon(g: PGraph) -> tuple:
    """Everything the round-trip law keeps, with vertices by name."""
    n = vertex_names(g)
    return ({n[v]: g.types[v] for v in g.vertices}, [n[v] for v in g.vertices],
            frozenset(n[v] for v in g.initial),
            frozenset((n[e.source], n[e.target], e.labels) for e in g.edges),
            g.actions, g.observations,
            {k: frozenset(n[v] for v in vs) for k, vs in g.groups.items()})


def test_vertex_names():
    f = Filter.build(["a", ("a", "b"), frozenset({"b", "a"}), 7, (("a", 1), frozenset()),
                      frozenset({("x", "y"), "c"})], ["a"], [])
    assert list(vertex_names(f).values()) == ["a", "a|b", "{a,b}", "7", "a|1|{}", "{c,x|y}"]


def test_vertex_name_clashes_get_suffixes():
    f = Filter.build([("a", "b"), "a|b#2", "a|b", ("a|b",), 1, "1", ("a", "b", "c"),
                      ("a|b", "c")], [1], [])
    names = vertex_names(f)
    # str ids keep their names; the others take the first free '#k', in vertex order
    assert names == {("a", "b"): "a|b#3", "a|b#2": "a|b#2", "a|b": "a|b", ("a|b",): "a|b#4",
                     1: "1#2", "1": "1", ("a", "b", "c"): "a|b|c", ("a|b", "c"): "a|b|c#2"}
    assert vertex_names(f) == names                  # deterministic
    assert len(set(names.values())) == len(names)


def test_pgraph_to_json_format():
    g = PGraph.build({("s", 1): ACT, "o": OBS, 2: ACT}, [2, ("s", 1)],
                     [(("s", 1), "o", ["wait", "go"]), ("o", 2, "ok")],
                     actions=["go", "wait", "stay"], groups={"g": ["o", ("s", 1)]})
    assert pgraph_to_json(g) == {
        "vertices": {"s|1": "act", "o": "obs", "2": "act"},
        "initial": ["2", "s|1"],
        "edges": [["s|1", "o", ["go", "wait"]], ["o", "2", "ok"]],
        "groups": {"g": ["o", "s|1"]},
        "actions": ["go", "stay", "wait"],     # written because 'stay' is on no edge
    }
    assert "observations" not in pgraph_to_json(g)
    assert canon(pgraph_from_json(pgraph_to_json(g))) == canon(g)


def test_save_pgraph_is_atomic_and_readable(tmp_path):
    g = load_pgraph(WHEELCHAIR / "world.json")
    path = tmp_path / "out.json"
    save_pgraph(g, path)
    save_pgraph(g, path)                                 # overwrite
    assert os.listdir(tmp_path) == ["out.json"]          # no temp file left behind
    text = path.read_text()
    assert text.startswith('{\n "vertices": {\n  "at_M_intruded"') and text.endswith("}\n")
    assert canon(load_pgraph(path)) == canon(g)
    f = filter_from_json(FILTER)
    save_pgraph(f, tmp_path / "f.json")
    assert load_filter(tmp_path / "f.json").vertices == f.vertices


def test_save_json_failure_leaves_nothing(tmp_path):
    with pytest.raises(TypeError):
        save_json({"x": object()}, tmp_path / "x.json")
    assert os.listdir(tmp_path) == []


def test_problem_to_json_round_trip(pdir):
    p = load_problem(write_problem(pdir, groups={"right": ["a2"]}, observer=FILTER,
                                   disclosure={"go": "move"}, terminal=["p2"]))
    obj = problem_to_json(p)
    assert obj["groups"] == {"right": ["a2"]} and "left" in obj["world"]["groups"]
    q = problem_from_json(json.loads(json.dumps(obj)), file="q.json")
    assert canon(q.world) == canon(p.world) and canon(q.plan) == canon(p.plan)
    assert (q.goal, q.terminal, dict(q.disclosure), q.scope, dict(q.groups)) == \
        (p.goal, p.terminal, dict(p.disclosure), p.scope, dict(p.groups))
    assert q.observer.filter.vertices == p.observer.filter.vertices
    assert [s.text for s in q.stipulations] == [s.text for s in p.stipulations]


# ---------------------------------------------------------------- hypothesis

ODD_IDS = ["s", ("s",), "1", 1, 2, ("a", 1), frozenset({"a", "b"}), frozenset(), "a|1",
           ("a|1",), (("a", 1), frozenset({"c"})), "{a,b}", "x#2", "x", ("x",), ("x",) * 2]


@st.composite
def odd_pgraphs(draw):
    """P-graphs over awkward vertex ids (tuples, frozensets, ints, clashing names)."""
    ids = draw(st.lists(st.sampled_from(ODD_IDS), min_size=1, max_size=8, unique=True))
    types = {v: draw(st.sampled_from((ACT, OBS))) for v in ids}
    t0 = types[ids[0]]
    same = [v for v in ids if types[v] == t0]
    initial = draw(st.lists(st.sampled_from(same), min_size=1, max_size=2, unique=True))
    edges = []
    for u in ids:
        targets = [v for v in ids if types[v] != types[u]]
        if not targets:
            continue
        labels = ("go", "stay", "look") if types[u] == ACT else ("ok", "bad")
        for v in draw(st.lists(st.sampled_from(targets), max_size=2, unique=True)):
            edges.append((u, v, draw(st.lists(st.sampled_from(labels), min_size=1, max_size=3))))
    groups = {name: draw(st.lists(st.sampled_from(ids), max_size=3))
              for name in draw(st.lists(st.sampled_from(["g", "h", "yard"]), unique=True))}
    return PGraph.build(types, initial, edges,
                        actions=draw(st.lists(st.sampled_from(["go", "jump"]))),
                        observations=draw(st.lists(st.sampled_from(["ok", "beep"]))),
                        groups=groups)


@settings(max_examples=150, deadline=None)
@given(st.one_of(pgraphs(), odd_pgraphs()))
def test_round_trip_law(g):
    obj = pgraph_to_json(g)
    h = pgraph_from_json(json.loads(json.dumps(obj)))
    assert canon(h) == canon(g)
    assert pgraph_to_json(h) == obj                       # names are a fixed point


@settings(max_examples=80, deadline=None)
@given(filters())
def test_filter_round_trip(f):
    obj = filter_to_json(f)
    g = filter_from_json(json.loads(json.dumps(obj)))
    n = vertex_names(f)
    assert list(g.vertices) == [n[v] for v in f.vertices]
    assert g.initial == {n[v] for v in f.initial}
    assert {(e.source, e.target, e.labels) for e in g.edges} == \
        {(n[e.source], n[e.target], e.labels) for e in f.edges}
    assert g.alphabet == f.alphabet


# ---------------------------------------------------------------- no plan (MODEL §4.3, §5)

def test_problem_without_plan(pdir):
    p = load_problem(write_problem(pdir, plan=None))
    assert p.plan is None and p.terminal is None
    assert p.events == p.world.alphabet | p.world.events
    obj = problem_to_json(p)
    assert "plan" not in obj and "terminal" not in obj
    q = problem_from_json(obj)
    assert q.plan is None and canon(q.world) == canon(p.world)
    err = error(p.require_plan, "solves")
    assert_located(err, str(pdir / "problem.json"), "plan")
    assert "has no plan, and solves needs one" in str(err)


def test_terminal_needs_a_plan(pdir):
    err, file = problem_error(pdir, plan=None, terminal=["p2"])
    assert_located(err, file, "terminal", ["p2"])
    assert "no plan" in str(err)


def test_problem_with_a_plan_defaults_terminal_in_code():
    w = pgraph_from_json(WORLD_GRAPH)
    from synth.model.problem import Problem
    assert Problem(w, frozenset(), w).terminal == frozenset(
        v for v in w.vertices if not w.out(v))
    assert Problem(w, frozenset(), w).require_plan("x") is w
    with pytest.raises(ValueError):
        Problem(w, frozenset(), None, frozenset({"a1"}))


# ---------------------------------------------------------------- warnings (MODEL §5)

def test_foreign_disclosure_key_is_a_warning(pdir):
    path = write_problem(pdir, disclosure={"fly": "act", "go": "move"})
    p = load_problem(path)
    assert p.h("fly") == "act" and p.h("go") == "move"
    assert p.warnings == (f"{path}: disclosure.fly: not an event of the world or the plan; "
                          "kept, since a disclosure policy belongs to the robot, not to one "
                          "world (got 'fly')",)
    assert load_problem(write_problem(pdir, disclosure={"go": "move"})).warnings == ()


def test_warnings_name_every_foreign_key_once_in_file_order(pdir):
    p = load_problem(write_problem(pdir, disclosure={"zz": "a", "go": "b", "aa": "c"},
                                   disclosure_options={"yy": ["x"], "go": ["go"]}))
    keys = [w.split(": ")[1] for w in p.warnings]
    assert keys == ["disclosure.zz", "disclosure.aa", "disclosure_options.yy"]


def test_events_of_the_plan_alone_are_events(pdir):
    plan = copy.deepcopy(PLAN_GRAPH)
    plan["edges"].append(["p2", "p1", "wave"])      # an action the world does not have
    save_json(plan, pdir / "plan.json")
    assert load_problem(write_problem(pdir, disclosure={"wave": "act"})).warnings == ()
    assert load_problem(write_problem(pdir, plan=None, disclosure={"wave": "act"})).warnings


# ---------------------------------------------------------------- disclosure_options (§4.4)

def test_disclosure_options_default_weights_and_order(pdir):
    p = load_problem(write_problem(pdir, disclosure_options={
        "go": ["act", "go", {"label": "move", "weight": 5}, {"label": "g"}],
        "ok": [{"label": "ok", "weight": -2}, {"label": "ok2", "weight": 0}]}))
    assert dict(p.disclosure_options) == {
        "go": (("act", 0), ("go", 1), ("move", 5), ("g", 0)),
        "ok": (("ok", -2), ("ok2", 0))}
    with pytest.raises(TypeError):
        p.disclosure_options["bad"] = ()                # immutable
    assert load_problem(write_problem(pdir)).disclosure_options == {}


@pytest.mark.parametrize("options, key, value, words", [
    (["go"], "disclosure_options", ["go"], "must be an object"),
    ({"go": "act"}, "disclosure_options.go", "act", "must be a list of labels"),
    ({"go": []}, "disclosure_options.go", [], "at least one option"),
    ({"go": [3]}, "disclosure_options.go[0]", 3, "a label (a string) or an object"),
    ({"go": ["act", None]}, "disclosure_options.go[1]", None, "a label (a string)"),
    ({"go": [""]}, "disclosure_options.go[0]", "", "empty string"),
    ({"go": ["act", "act"]}, "disclosure_options.go[1]", "act", "listed twice"),
    ({"go": ["act", {"label": "act", "weight": 2}]}, "disclosure_options.go[1]", "act",
     "listed twice"),
    ({"go": [{"label": 7}]}, "disclosure_options.go[0].label", 7, "must be a string"),
    ({"go": [{"weight": 1}]}, "disclosure_options.go[0]", {"weight": 1}, "needs a 'label'"),
    ({"go": [{"label": "a", "wieght": 1}]}, "disclosure_options.go[0].wieght", "wieght",
     "allowed keys: label, weight"),
    ({"go": [{"label": "a", "weight": 1.5}]}, "disclosure_options.go[0].weight", 1.5,
     "must be an integer"),
    ({"go": [{"label": "a", "weight": True}]}, "disclosure_options.go[0].weight", True,
     "must be an integer"),
    ({"go": [{"label": "a", "weight": "3"}]}, "disclosure_options.go[0].weight", "3",
     "must be an integer"),
    ({"": ["a"]}, 'disclosure_options[""]', "", "empty string"),
])
def test_disclosure_options_errors(pdir, options, key, value, words):
    err, file = problem_error(pdir, disclosure_options=options)
    assert_located(err, file, key, value)
    assert words in str(err)


def test_disclosure_option_weights_must_be_finite_and_short(pdir):
    obj = {**PROBLEM, "disclosure_options": {"go": [{"label": "a", "weight": float("inf")}]}}
    err = error(problem_from_json, obj, file="p.json", base_dir=pdir)
    assert_located(err, "p.json", "disclosure_options.go[0].weight", float("inf"))
    assert "finite integer" in str(err)
    path = pdir / "problem.json"
    path.write_text(json.dumps(PROBLEM)[:-1] +
                    ', "disclosure_options": {"go": [{"label": "a", "weight": 1e999}]}}')
    assert "finite" in str(error(load_problem, path))
    path.write_text(json.dumps(PROBLEM)[:-1] +
                    ', "disclosure_options": {"go": [{"label": "a", "weight": 1234567890123}]}}')
    assert_located(error(load_problem, path), str(path), "disclosure_options.go[0].weight")


options_maps = st.dictionaries(
    st.sampled_from(["go", "ok", "bad", "fly"]),
    st.lists(st.tuples(st.sampled_from(["go", "ok", "act", "obs", "x"]),
                       st.integers(-10 ** 12 + 1, 10 ** 12 - 1)),
             min_size=1, max_size=4, unique_by=lambda t: t[0]).map(tuple),
    max_size=4)


@settings(max_examples=100, deadline=None)
@given(options_maps)
def test_disclosure_options_round_trip(options):
    from synth.model.problem import Problem
    w = pgraph_from_json(WORLD_GRAPH)
    p = Problem(w, frozenset({"a1"}), pgraph_from_json(PLAN_GRAPH),
                disclosure_options=MappingProxyType(options))
    obj = json.loads(json.dumps(problem_to_json(p)))
    q = problem_from_json(obj)
    assert dict(q.disclosure_options) == options
    for e, items in obj.get("disclosure_options", {}).items():
        for item, (label, weight) in zip(items, options[e]):
            # a bare label exactly when its weight is the default one
            assert isinstance(item, str) is (weight == int(label == e))


# ---------------------------------------------------------------- limits and odd text

def test_lone_surrogates_are_refused_at_load_with_their_key(pdir):
    world = copy.deepcopy(WORLD_GRAPH)
    world["vertices"]["a\udc80"] = "act"
    save_json(world, pdir / "world.json")
    err = error(load_problem, pdir / "problem.json")
    assert_located(err, str(pdir / "world.json"), "vertices")
    assert "\\udc80" in str(err) and "lone surrogate" in str(err)
    str(err).encode("utf-8")
    save_json(WORLD_GRAPH, pdir / "world.json")
    for changes, key in [(dict(stipulations=["any(\ud800)"]), "stipulations[0]"),
                         (dict(groups={"\udfff": ["a1"]}), "groups"),
                         (dict(disclosure={"go": "\ud800x"}), "disclosure.go")]:
        err, file = problem_error(pdir, **changes)
        assert_located(err, file, key)


def test_surrogates_in_inline_objects_and_filters(pdir):
    err = error(pgraph_from_json, {**GRAPH, "edges": [["a0", "o1", "g\ud800"]]}, file="g.json")
    assert_located(err, "g.json", "edges[0][2]")
    err = error(filter_from_json, {**FILTER, "vertices": ["q0", "\ud800"]}, file="f.json")
    assert_located(err, "f.json", "vertices[1]")
    err = error(problem_from_json, {**PROBLEM, "world": {**WORLD_GRAPH, "groups": {"\ud800": []}}},
                file="p.json", base_dir=pdir)
    assert_located(err, "p.json", "world.groups")


def test_deep_and_huge_json_files_are_input_errors(tmp_path):
    path = tmp_path / "deep.json"
    path.write_text('{"vertices": ' + "[" * 10_000 + "]" * 10_000 + "}")
    assert "nested too deeply" in str(error(load_pgraph, path))
    path.write_text('{"vertices": ' + "[" * 40 + "]" * 40 + "}")
    assert_located(error(load_pgraph, path), str(path), "vertices" + "[0]" * 31)  # level 33
    path.write_text('{"vertices": ' + "9" * 5000 + "}")
    err = error(load_pgraph, path)
    assert_located(err, str(path), "vertices")
    assert len(str(err)) < 250
    path.write_text('{"vertices": {"a": NaN}}')
    assert_located(error(load_pgraph, path), str(path), "vertices.a")


@pytest.mark.parametrize("text, words", [
    ("atleast(" + "9" * 5000 + ", {a1})", "at most 12 digits"),
    ("not " * 2400 + "a1", "nests at most 100 operators"),
    ("a1 -> " * 1500 + "a1", "nests at most 100 operators"),
    ("a1 | " * 3000 + "a1", "at most 10000 characters"),
])
def test_stipulations_beyond_the_limits(pdir, text, words):
    err, file = problem_error(pdir, stipulations=["true", text])
    assert_located(err, file, "stipulations[1]")
    assert words in str(err)
    assert len(str(err)) < 300


def test_all_stipulations_together_are_limited(pdir):
    from synth.files.limits import MAX_FORMULA_CHARS, MAX_STIPULATION_CHARS
    one = " | ".join(["a1"] * (MAX_FORMULA_CHARS // 5))
    count = MAX_STIPULATION_CHARS // len(one)
    err, file = problem_error(pdir, stipulations=[one] * (count + 1))
    assert_located(err, file, f"stipulations[{count}]")
    assert "together" in str(err)


def test_a_recursion_error_while_parsing_is_an_input_error(pdir, monkeypatch):
    import synth.files.io as io

    def deep(text):
        raise RecursionError("maximum recursion depth exceeded")
    monkeypatch.setattr(io, "parse", deep)
    err, file = problem_error(pdir, stipulations=["(" * 50 + "a1" + ")" * 50])
    assert_located(err, file, "stipulations[0]")
    assert "nested too deeply" in str(err) and "(((((" in str(err)
    assert len(str(err)) < 200


def test_duplicate_key_message_is_short(tmp_path):
    path = tmp_path / "dup.json"
    long = "k" * 1000
    path.write_text(f'{{"{long}": 1, "{long}": 2}}')
    err = error(read_json, path)
    assert "twice" in str(err) and len(str(err)) < 200


# ---------------------------------------------------------------- the deadline

def test_a_deadline_in_the_past_stops_loading(pdir):
    from synth.errors import Timeout
    with pytest.raises(Timeout) as info:
        load_problem(pdir / "problem.json", deadline=Deadline(time.monotonic() - 1))
    assert "reading" in str(info.value)
    p = load_problem(pdir / "problem.json", deadline=Deadline(time.monotonic() + 600))
    assert [s.text for s in p.stipulations] == ["not only(left)"]


def test_every_phase_of_loading_looks_at_the_clock(pdir, monkeypatch):
    """With a clock that ticks once per look, a deadline of k ticks stops loading at the
    k-th look; the phases named run from reading the file to parsing the last stipulation."""
    from synth.errors import Timeout
    from synth.files import limits

    path = write_problem(pdir, observer=FILTER, stipulations=["true", "not only(left)", "a1"])
    ticks = iter(range(10 ** 6))
    monkeypatch.setattr(limits.time, "monotonic", lambda: next(ticks))
    phases = []
    for k in range(200):
        ticks = iter(range(10 ** 6))
        try:
            load_problem(path, deadline=Deadline(k - 0.5))
        except Timeout as late:
            phases.append(late.phase)
        else:
            break
    assert phases, "no look at the clock"
    assert phases[0].startswith("reading") and phases[-1].endswith("(parsing stipulations[2])")
    for needed in ("(world)", "(plan)", "state-determined", "(parsing stipulations[0])"):
        assert any(needed in ph for ph in phases), needed
    # past the last look, loading succeeds and is the same as without a deadline
    ticks = iter(range(10 ** 6))
    assert len(load_problem(path, deadline=Deadline(len(phases) + 0.5)).stipulations) == 3


def test_json_text_escapes_only_when_it_must():
    from synth.files.io import json_text
    assert json_text({"a": "é"}) == '{\n "a": "é"\n}'
    text = json_text({"a": "é\ud800"})
    text.encode("utf-8")
    assert json.loads(text) == {"a": "é\ud800"}


def test_save_pgraph_writes_names_built_in_code(tmp_path):
    g = PGraph.build({"a\ud800": ACT, "o": OBS}, ["a\ud800"], [("a\ud800", "o", "é")])
    save_pgraph(g, tmp_path / "g.json")
    assert json.loads((tmp_path / "g.json").read_text(encoding="utf-8"))["initial"] == \
        ["a\ud800"]


def test_error_messages_keep_their_parts():
    from synth.errors import MAX_KEY, located
    key = "k" * MAX_KEY
    assert located("m", key=key) == f"{key}: m"
    assert located("m", key=key + "x") == f"{key[:MAX_KEY - 3]}...: m"
    err = InputError("bad", file="f.json", key="k", value=1)
    assert err.args == (str(err),) and "bad" in repr(err)
    f = FormulaError("unexpected", text="a &", column=4, key="k")
    g = f.at(file="p.json", key_prefix="stipulations[0]")
    assert (g.message, g.text, g.column, g.file, g.key) == \
        ("unexpected", "a &", 4, "p.json", "stipulations[0].k")
    assert FormulaError("unexpected").at(key_prefix="s").key == "s"
    assert str(FormulaError("empty formula")) == "empty formula"
    assert str(FormulaError("empty formula", text="")) == "empty formula"


def test_a_problem_in_code_refuses_terminal_vertices_without_a_plan():
    from synth.model.problem import Problem
    w = pgraph_from_json(WORLD_GRAPH)
    with pytest.raises(ValueError, match="^terminal vertices need a plan$"):
        Problem(w, frozenset(), None, frozenset({"a1"}))


@pytest.mark.parametrize("item, words", [
    (True, "a boolean"), (None, "null"), (1.5, "a number"), (3, "a number"), (["a"], "a list"),
    ({"a": 1}, "an object"), ((), "a list"),
])
def test_json_types_in_messages(item, words):
    err = error(pgraph_from_json, graph(initial=[item]), file="g.json")
    assert f"this item is {words}" in str(err)


def test_problem_from_json_resolves_paths_and_honours_the_deadline(pdir, monkeypatch):
    from synth.errors import Timeout
    p = problem_from_json(PROBLEM, file=str(pdir / "problem.json"))      # beside the file
    assert p.world.vertices == pgraph_from_json(WORLD_GRAPH).vertices
    monkeypatch.chdir(pdir)
    assert problem_from_json(PROBLEM).plan is not None                  # the current folder
    with pytest.raises(Timeout):
        problem_from_json(PROBLEM, base_dir=pdir, deadline=Deadline(time.monotonic() - 1))


def test_the_deadline_reaches_filter_files(pdir, monkeypatch):
    from synth.errors import Timeout
    from synth.files import limits
    save_json(FILTER, pdir / "filter.json")
    path = write_problem(pdir, observer="filter.json")
    phases = []
    for k in range(60):
        ticks = iter(range(10 ** 6))
        monkeypatch.setattr(limits.time, "monotonic", lambda: next(ticks))
        try:
            load_problem(path, deadline=Deadline(k - 0.5))
            break
        except Timeout as late:
            phases.append(late.phase)
    assert f"reading {pdir / 'filter.json'}" in phases
    assert any(ph.startswith("reading the edges of") and ph.endswith("filter.json")
               for ph in phases)
    assert any(ph.startswith("reading the edges of") and ph.endswith("world.json")
               for ph in phases)


def test_a_new_plan_gets_its_own_terminal_vertices():
    from synth.model.pgraph import PGraph
    from synth.model.problem import Problem
    W = PGraph.build({"w0": "act", "w1": "obs"}, ["w0"], [("w0", "w1", "go")])
    P = PGraph.build({"p0": "act", "p1": "obs"}, ["p0"], [("p0", "p1", "go")])
    prob = Problem(W, frozenset({"w1"}), W, terminal=frozenset({"w1"}))
    assert prob.with_(plan=P).terminal == {"p1"}
    assert prob.with_(plan=None).terminal is None and prob.with_(plan=None).plan is None
    assert prob.with_(plan=P, terminal=frozenset()).terminal == frozenset()
    assert prob.with_(goal=frozenset()).terminal == {"w1"}


# ---------------------------------------------------------------- garbage collection

@pytest.mark.parametrize("enabled", [True, False])
def test_loading_pauses_the_collector_and_restores_it(monkeypatch, enabled):
    import gc
    import synth.files.io as io
    seen = []
    real = io._pgraph
    monkeypatch.setattr(io, "_pgraph", lambda *a: seen.append(gc.isenabled()) or real(*a))
    was = gc.isenabled()
    try:
        (gc.enable if enabled else gc.disable)()
        load_problem(WHEELCHAIR / "problem.json")
        assert seen == [False, False] and gc.isenabled() is enabled
        load_pgraph(WHEELCHAIR / "plan.json")
        pgraph_from_json(GRAPH)
        assert seen == [False] * 4 and gc.isenabled() is enabled
        with pytest.raises(InputError):
            pgraph_from_json(graph(initial=["nowhere"]))
        assert gc.isenabled() is enabled
    finally:
        (gc.enable if was else gc.disable)()
