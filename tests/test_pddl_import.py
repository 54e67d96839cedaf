"""import-pddl with a time limit and progress (issue 28, item 3; MODEL §6).

The timeout gives exit 3 and writes nothing (the texts are made first, then
renamed into place); progress reaches the callback about once a second.
"""

from __future__ import annotations

import json
import re
import time

import pytest

from synth.deadline import Deadline
from typer.testing import CliRunner

import synth
from synth.cli import app
from synth.errors import Timeout
from synth.files.pddl import import_pddl, write_imported
from synth.files.pddl import world as world_mod
from synth.files.pddl.task import load_task
from synth.files.pddl.world import explore

HOME = synth.EXAMPLES / "pddl" / "home"


def test_a_passed_deadline_stops_the_import():
    with pytest.raises(Timeout) as info:
        import_pddl(HOME / "domain.pddl", HOME / "problem.pddl",
                    deadline=Deadline(time.monotonic() - 1))
    assert "importing the PDDL problem" in str(info.value)


def test_a_passed_deadline_writes_nothing(tmp_path):
    imp = import_pddl(HOME / "domain.pddl", HOME / "problem.pddl")
    (tmp_path / "problem.json").write_text("mine")
    with pytest.raises(Timeout):
        write_imported(imp, tmp_path / "new", deadline=Deadline(time.monotonic() - 1))
    with pytest.raises(Timeout):
        write_imported(imp, tmp_path, deadline=Deadline(time.monotonic() - 1))
    assert not (tmp_path / "new").exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["problem.json"]
    assert (tmp_path / "problem.json").read_text() == "mine"
    write_imported(imp, tmp_path, deadline=Deadline(time.monotonic() + 60))
    assert sorted(p.name for p in tmp_path.iterdir()) == ["problem.json", "states.json",
                                                          "world.json"]
    assert json.loads((tmp_path / "problem.json").read_text())["world"] == "world.json"


@pytest.mark.parametrize("phase", ["building the world", "writing world.json",
                                   "writing states.json"])
def test_a_deadline_passed_during_a_long_phase_stops_it(tmp_path, monkeypatch, phase):
    """The long loops of an import (building the world, writing its lines) look at the
    clock as they go, not only between phases: with a look every element, each phase
    looks more often than once, and a deadline that passes at its second look stops the
    import there, with nothing written."""
    from synth.files.pddl import text as text_mod
    monkeypatch.setattr(world_mod, "CHECK_EVERY", 1)
    monkeypatch.setattr(text_mod, "WRITE_CHECK_EVERY", 1)
    looks: dict = {}
    real = Deadline.check

    def check(self, where: str) -> None:
        key = where.removeprefix("importing the PDDL problem (").removesuffix(")")
        looks[key] = looks.get(key, 0) + 1
        if key == phase and looks[key] == 2:
            raise Timeout(where)
        real(self, where)
    monkeypatch.setattr(Deadline, "check", check)
    with pytest.raises(Timeout, match=re.escape(phase)):
        imp = import_pddl(HOME / "domain.pddl", HOME / "problem.pddl",
                          deadline=Deadline(time.monotonic() + 600))
        write_imported(imp, tmp_path / "out", deadline=Deadline(time.monotonic() + 600))
    assert looks[phase] == 2
    assert not (tmp_path / "out").exists()
    looks.clear()
    phase = None                        # no deadline passes now: count every look
    imp = import_pddl(HOME / "domain.pddl", HOME / "problem.pddl",
                      deadline=Deadline(time.monotonic() + 600))
    write_imported(imp, tmp_path / "out", deadline=Deadline(time.monotonic() + 600))
    assert looks["building the world"] == len(imp.states) + 2   # before, each state, after
    # written straight from the states: their vertices, edges and blocks, then the groups
    assert looks["writing world.json"] == 3 * len(imp.states) + len(imp.block_groups)
    assert looks["writing states.json"] == len(imp.states)


def test_cli_timeout_is_unknown_and_writes_nothing(tmp_path):
    r = CliRunner().invoke(app, ["import-pddl", str(HOME / "domain.pddl"),
                                 str(HOME / "problem.pddl"), "-o", str(tmp_path / "out"),
                                 "--timeout", "1e-9", "--json"], catch_exceptions=False)
    assert r.exit_code == 3, r.output
    assert json.loads(r.stdout)["status"] == "unknown"
    assert not (tmp_path / "out").exists()
    r = CliRunner().invoke(app, ["import-pddl", str(HOME / "domain.pddl"),
                                 str(HOME / "problem.pddl"), "-o", str(tmp_path / "out"),
                                 "--timeout", "60"], catch_exceptions=False)
    assert r.exit_code == 0 and (tmp_path / "out" / "world.json").exists()


def test_progress_about_once_a_second(monkeypatch):
    clock = iter(range(0, 10 ** 6, 2))                   # every look: two seconds later
    monkeypatch.setattr(world_mod.time, "monotonic", lambda: float(next(clock)))
    monkeypatch.setattr(world_mod, "CHECK_EVERY", 1)
    seen = []
    imp = explore(load_task(HOME / "domain.pddl", HOME / "problem.pddl"),
                  progress=lambda done, found, s: seen.append((done, found, s)))
    n = len(imp.states)
    assert [d for d, _, _ in seen] == list(range(n))     # each look is a second later
    assert all(d < f <= n for d, f, _ in seen)
    assert [s for _, _, s in seen] == sorted(s for _, _, s in seen)


# ---------------------------------------------------------------- privacy questions (item 2)

def test_private_and_schema_disclosure(tmp_path):
    from synth.files.io import load_problem
    from synth.files.pddl import private_stipulations, schema_disclosure

    imp = import_pddl(HOME / "domain.pddl", HOME / "problem.pddl")
    stips, skipped = private_stipulations(imp, ["at", "locked_*"])
    assert stips == ["not only(at_bedroom)", "not only(at_garden)", "not only(at_kitchen)",
                     "not only(locked_front)"]
    assert skipped == ["at_hall"]                         # the start: the observer knows it
    h = schema_disclosure(imp)
    assert h["move(hall,kitchen)"] == "move" and set(h) == set(imp.world.actions)
    path = write_imported(imp, tmp_path, stipulations=stips, disclosure=h)
    prob = load_problem(path)
    assert [s.text for s in prob.stipulations] == stips and prob.h("use-door(front,hall,bedroom)") \
        == "use-door"
    assert not prob.warnings


def test_private_pattern_matching_nothing_is_refused(tmp_path):
    r = CliRunner().invoke(app, ["import-pddl", str(HOME / "domain.pddl"),
                                 str(HOME / "problem.pddl"), "-o", str(tmp_path / "out"),
                                 "--private", "nothing_*"], catch_exceptions=False)
    assert r.exit_code == 2 and "--private" in r.output and "nothing_*" in r.output
    assert not (tmp_path / "out").exists()


def _example(tmp_path, name, problem="problem.pddl", observations=None, **kw):
    import json as _json

    from synth.files.io import load_problem
    from synth.files.pddl import private_stipulations, schema_disclosure

    home = synth.EXAMPLES / "pddl" / name
    imp = import_pddl(home / "domain.pddl", home / problem,
                      observations=None if observations is None else home / observations)
    stips, _ = private_stipulations(imp, ["at"])
    path = write_imported(imp, tmp_path / name, stipulations=stips,
                          disclosure=schema_disclosure(imp))
    obj = _json.loads(path.read_text())
    obj["plan"] = str(home / "plan.json")
    path.write_text(_json.dumps(obj))
    return load_problem(path)


def test_courier_example_needs_strong_cyclic_plans(tmp_path):
    from synth.files.io import divulged_from_spec
    from synth.inference.observers import check
    from synth.model.closure import closure
    from synth.model.solves import solves

    p = _example(tmp_path, "courier", observations="observations.json")
    assert not closure(p.world, p.goal).solvable
    assert closure(p.world, p.goal, "strong-cyclic").solvable
    assert solves(p.world, p.goal, p.plan, p.terminal).reason == "cycle"
    assert solves(p.world, p.goal, p.plan, p.terminal, "strong-cyclic").ok
    cyc = p.with_(solution="strong-cyclic")
    assert not check(cyc, p.plan).ok                      # the plan shows the road
    assert check(cyc, divulged_from_spec(cyc, ["closure"])).ok
    two = _example(tmp_path, "courier", "problem-two-spares.pddl", "observations.json")
    assert closure(two.world, two.goal).solvable


def test_lift_example_policies_differ(tmp_path):
    from synth.model.closure import closure
    from synth.model.solves import solves

    p = _example(tmp_path, "lift")
    assert not solves(p.world, p.goal, p.plan, p.terminal).ok
    assert solves(p.world, p.goal, p.plan, p.terminal, "strong-cyclic").ok
    strong, cyc = closure(p.world, p.goal), closure(p.world, p.goal, "strong-cyclic")
    assert strong.green == cyc.green
    assert dict(strong.policy) == {"s0": "stairs(lobby,office)", "s2": "stairs(office,lab)"}
    assert dict(cyc.policy) == {"s0": "lift(lobby,lab)", "s2": "lift(office,lab)"}


# ---------------------------------------------------------------- groups by blocks (MODEL §5)

def test_world_json_gives_the_groups_by_blocks(tmp_path):
    """world.json lists each state's vertices once (``blocks``) and each atom's group as
    the states where it holds (``block_groups``), not every vertex of every group; it
    reads back to the same groups, and so does the old form (``groups`` listing every
    vertex), which stays readable."""
    from synth.files.io import load_problem, read_json
    imp = import_pddl(HOME / "domain.pddl", HOME / "problem.pddl")
    path = write_imported(imp, tmp_path / "new")
    obj = read_json(path.parent / "world.json")
    assert "groups" not in obj and len(obj["blocks"]) == len(imp.states)
    assert obj["blocks"][0][0] == "s0" and all(len(set(b)) == len(b) for b in obj["blocks"])
    assert sum(map(len, obj["block_groups"].values())) < \
        sum(map(len, imp.world.groups.values()))
    new = load_problem(path)
    expected = {g: frozenset(vs) for g, vs in imp.world.groups.items()}
    assert dict(new.world.groups) == expected and dict(new.groups) == expected
    old = dict(obj)
    old["groups"] = {g: sorted(v for i in ids for v in obj["blocks"][i])
                     for g, ids in old.pop("block_groups").items()}
    del old["blocks"]
    (tmp_path / "new" / "world.json").write_text(json.dumps(old))
    assert dict(load_problem(path).world.groups) == expected
    assert load_problem(path).world.edges == new.world.edges


@pytest.mark.parametrize("change, key, words, got", [
    ({"blocks": {"a": 1}}, "blocks", "must be a list of lists", "{'a': 1}"),
    ({"blocks": [["s0"], "s1"]}, "blocks[1]", "a block must be a list", "'s1'"),
    ({"blocks": [["s0", "nowhere"]]}, "blocks[0]", "known vertex id", "'nowhere'"),
    ({"block_groups": {"g": [0, 5]}}, "block_groups.g[1]", "names no block: there are 2",
     "5"),
    ({"block_groups": {"g": [True]}}, "block_groups.g[0]", "names no block", "True"),
    ({"block_groups": {"g": 0}}, "block_groups.g", "list of block indices", "0"),
    ({"block_groups": [0]}, "block_groups", "must be an object", "[0]"),
    ({"groups": {"g": ["s0"]}}, "block_groups.g", "both in groups and in block_groups",
     "'g'"),
])
def test_bad_blocks_exit_2_naming_the_key(tmp_path, change, key, words, got):
    """Exit 2, the message naming the file, the key and the offending value."""
    world = {"vertices": {"s0": "act", "s0.go": "obs", "s1": "act"}, "initial": ["s0"],
             "edges": [["s0", "s0.go", "go"], ["s0.go", "s1", "ok"]],
             "blocks": [["s0", "s0.go"], ["s1"]], "block_groups": {"g": [0]}}
    world.update(change)
    (tmp_path / "world.json").write_text(json.dumps(world))
    (tmp_path / "p.json").write_text(json.dumps({"world": "world.json", "goal": ["s1"]}))
    r = CliRunner().invoke(app, ["closure", str(tmp_path / "p.json")], catch_exceptions=False)
    assert r.exit_code == 2, r.output
    assert "world.json" in r.stderr and key in r.stderr and words in r.stderr, r.stderr
    assert f"(got {got})" in r.stderr, r.stderr
    assert "Traceback" not in r.output


# ---------------------------------------------------------------- names that are keywords

KW_DOMAIN = """(define (domain kw) (:requirements :typing :non-deterministic)
  (:types place problem)
  (:constants grid - problem)
  (:predicates (at ?p - place) (solving ?x - problem))
  (:action go :parameters (?a ?b - place ?x - problem)
   :precondition (and (at ?a) (solving ?x))
   :effect (oneof (and (at ?b) (not (at ?a))) (and))))"""
KW_PROBLEM = """(define (problem kw1) (:domain kw)
  (:objects here there - place)
  (:init (at here) (solving grid)) (:goal (at there)))"""


def test_a_type_named_like_a_parser_keyword_is_renamed(tmp_path):
    """forest's type ``problem`` (IPC-2008): the parser refuses it, so it is renamed in
    both files (not where it heads a list: ``(problem kw1)``), and the world is the one
    of the same files renamed by hand."""
    from synth.files.pddl.task import parse_task
    (tmp_path / "d.pddl").write_text(KW_DOMAIN)
    (tmp_path / "p.pddl").write_text(KW_PROBLEM)
    imp = import_pddl(tmp_path / "d.pddl", tmp_path / "p.pddl")
    assert dict(imp.renamed) == {"problem": "problem-kw"}
    by_hand = explore(parse_task(KW_DOMAIN.replace(" problem", " task"),
                                 KW_PROBLEM.replace("- problem", "- task")))
    assert imp.world.edges == by_hand.world.edges and imp.goal == by_hand.goal
    assert dict(imp.world.groups) == dict(by_hand.world.groups)
    r = CliRunner().invoke(app, ["import-pddl", str(tmp_path / "d.pddl"),
                                 str(tmp_path / "p.pddl"), "-o", str(tmp_path / "out")],
                           catch_exceptions=False)
    assert r.exit_code == 0 and "renamed 'problem' to 'problem-kw'" in r.stderr, r.output


def test_a_keyword_that_heads_a_list_is_still_refused(tmp_path):
    """A predicate named ``problem`` is written ``(problem …)``, where renaming would
    change the syntax: the parser's error stands (exit 2, file named)."""
    (tmp_path / "d.pddl").write_text(KW_DOMAIN.replace("(solving ?x - problem)",
                                                       "(problem ?x - place)"))
    (tmp_path / "p.pddl").write_text(KW_PROBLEM)
    r = CliRunner().invoke(app, ["import-pddl", str(tmp_path / "d.pddl"),
                                 str(tmp_path / "p.pddl"), "-o", str(tmp_path / "out")],
                           catch_exceptions=False)
    assert r.exit_code == 2 and "keyword" in r.stderr and "d.pddl" in r.stderr, r.output
    assert "Traceback" not in r.output
