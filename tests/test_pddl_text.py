"""The files of an import, made straight from the exploration, against the general writer.

:func:`synth.files.pddl.text.world_text` and :func:`states_text` write
``world.json`` and ``states.json`` without building the p-graph; they must
give the bytes of :func:`synth.files.pddl.text.lines` over
``pgraph_to_json(imported.bare)`` (the model's JSON form of the validated
p-graph) with the blocks, and over each state's sorted atom texts (issue 28,
item 3: faster, not one byte other).
"""

from __future__ import annotations

import json

import pytest

import synth
from synth.files.io import pgraph_to_json
from synth.files.pddl import import_pddl, write_imported
from synth.files.pddl.names import term_text
from synth.files.pddl.task import parse_task
from synth.files.pddl.text import lines, states_text, world_text
from synth.files.pddl.world import explore

from tests.test_pddl_applicable import random_task


def reference_world(imp) -> str:
    world = pgraph_to_json(imp.bare)
    world["blocks"] = list(imp.blocks)
    world["block_groups"] = dict(imp.block_groups)
    return lines(world)


def reference_states(imp) -> str:
    return lines({"domain": imp.task.domain, "problem": imp.task.problem,
                  "states": {v: tuple(sorted(term_text(a) for a in atoms))
                             for v, atoms in imp.states.items()}})


def check(imp) -> None:
    assert world_text(imp) == reference_world(imp)
    assert states_text(imp) == reference_states(imp)
    w = imp.bare                # the counts of the summary are those of the p-graph
    counts = imp.summary()
    assert (counts["vertices"], counts["edges"], counts["actions"], counts["observations"]) \
        == (len(w.vertices), len(w.edges), len(w.actions), len(w.observations))
    # and what is written reads back as the validated world with its groups
    obj = json.loads(world_text(imp))
    groups = {g: sorted(v for i in ids for v in obj["blocks"][i])
              for g, ids in obj["block_groups"].items()}
    assert groups == {g: sorted(vs) for g, vs in imp.world.groups.items()}


@pytest.mark.parametrize("seed", range(40))
def test_random_tasks(seed):
    check(explore(random_task(seed), max_states=5000))


@pytest.mark.parametrize("name, problem, sensors", [
    ("home", "problem.pddl", None), ("home", "problem-no-garden.pddl", None),
    ("courier", "problem.pddl", None), ("courier", "problem-two-spares.pddl", "observations.json"),
    ("lift", "problem.pddl", None), ("sensing", "problem.pddl", "observations.json"),
    ("sensing", "problem-no-kitchen.pddl", "observations.json")])
def test_the_shipped_examples(name, problem, sensors, tmp_path):
    folder = synth.EXAMPLES / "pddl" / name
    imp = import_pddl(folder / "domain.pddl", folder / problem,
                      observations=folder / sensors if sensors else None)
    check(imp)
    write_imported(imp, tmp_path)
    assert (tmp_path / "world.json").read_text() == reference_world(imp)
    assert (tmp_path / "states.json").read_text() == reference_states(imp)


def test_names_that_need_care():
    """A group called like a vertex (s1: vertices become ss0, …), names with '-' and '_',
    an action with no outcome change (label []), a oneof with two outcomes to one state."""
    domain = """(define (domain x-y) (:requirements :non-deterministic :negative-preconditions)
      (:predicates (s1) (a_b ?o) (done))
      (:action go-on :parameters (?o) :precondition (not (done))
        :effect (oneof (and (a_b ?o) (s1)) (and (s1) (a_b ?o)) (done)))
      (:action wait :parameters () :precondition (and) :effect (and)))"""
    problem = """(define (problem p_1) (:domain x-y) (:objects k-1 k_2) (:init) (:goal (done)))"""
    imp = explore(parse_task(domain, problem))
    assert imp.prefix == "ss"
    check(imp)
