"""Grounding through the static literals against grounding every tuple (issue 28, item 3).

The grounder extends parameter bindings one at a time and drops a binding as
soon as a static literal or equality of the precondition fails
(``_Grounder._candidates``).  The reference grounds every tuple of the
product and keeps those whose precondition is not statically false: the
tasks must be equal, action for action.  A task whose full product is over
the binding limit but whose static literals leave few bindings is grounded,
not refused.
"""

from __future__ import annotations

from itertools import product

import pytest

from synth.errors import InputError
from synth.files.pddl import task as task_mod
from synth.files.pddl.task import parse_task
from synth.files.pddl.world import explore
from tests.test_pddl_applicable import random_task

GRID = """(define (domain grid) (:requirements :typing :negative-preconditions :equality
    :non-deterministic)
  (:types int)
  (:predicates (xpos ?x - int) (ypos ?y - int) (next ?i ?j - int) (unsafe ?x ?y - int)
               (dead))
  (:action move-dl :parameters (?x ?y ?x2 ?y2 - int)
    :precondition (and (not (unsafe ?x ?y)) (not (dead)) (xpos ?x) (ypos ?y) (next ?x2 ?x)
                       (and (next ?y2 ?y) (not (= ?x2 ?y2))))
    :effect (oneof (and (not (xpos ?x)) (not (ypos ?y)) (xpos ?x2) (ypos ?y2)) (dead)))
  (:action move-ur :parameters (?x ?y ?x2 ?y2 - int)
    :precondition (and (not (dead)) (xpos ?x) (ypos ?y) (next ?x ?x2) (next ?y ?y2))
    :effect (and (not (xpos ?x)) (not (ypos ?y)) (xpos ?x2) (ypos ?y2))))"""


def grid_problem(n: int) -> str:
    objects = " ".join(f"n{i}" for i in range(n))
    nexts = " ".join(f"(next n{i} n{i + 1})" for i in range(n - 1))
    unsafe = " ".join(f"(unsafe n{i} n{(3 * i) % n})" for i in range(0, n, 2))
    return (f"(define (problem g{n}) (:domain grid) (:objects {objects} - int) "
            f"(:init (xpos n0) (ypos n0) {nexts} {unsafe}) (:goal (xpos n{n - 1})))")


def every_tuple(monkeypatch):
    """Make the grounder try every tuple of the product (the reference)."""
    def candidates(self, schema, budget):
        return list(product(*(self.objects_of(p.type_tags) for p in schema.parameters)))
    monkeypatch.setattr(task_mod._Grounder, "_candidates", candidates)


@pytest.mark.parametrize("seed", range(80))
def test_random_tasks_ground_as_every_tuple_does(seed, monkeypatch):
    fast = random_task(seed)
    every_tuple(monkeypatch)
    assert fast == random_task(seed)


@pytest.mark.parametrize("n", [1, 2, 5, 9])
def test_a_grid_grounds_as_every_tuple_does(n, monkeypatch):
    fast = parse_task(GRID, grid_problem(n))
    every_tuple(monkeypatch)
    slow = parse_task(GRID, grid_problem(n))
    assert fast == slow
    assert n == 1 or len(fast.actions) > 0


def test_static_literals_keep_a_large_grid_under_the_binding_limit():
    # 2 * 40**4 = 5 120 000 tuples; the static literals leave about 2 * 40 * 40
    task = parse_task(GRID, grid_problem(40))
    assert len(task.actions) < 4000
    assert len(explore(task).states) >= 40


def test_the_limit_still_refuses_what_the_static_literals_do_not_cut():
    with pytest.raises(InputError, match=r"grounding needs \d+ parameter bindings, more "
                                         r"than the 100 synth tries"):
        parse_task(GRID, grid_problem(12), max_groundings=100)


def test_an_error_in_a_pruned_binding_is_still_reported():
    """The precondition's errors are found on the first tuple, as when every tuple was
    tried, even if the static literals rule out every binding."""
    domain = """(define (domain e) (:predicates (s ?x) (f))
      (:action a :parameters (?x) :precondition (and (undeclared ?x) (s ?x)) :effect (f)))"""
    with pytest.raises(InputError, match="predicate is not declared"):
        parse_task(domain, "(define (problem e) (:domain e) (:objects o) (:init) (:goal (f)))")
