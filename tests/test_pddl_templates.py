"""Compiled schemas against the grounder's walk of the formulas (issue 28, item 3).

:mod:`synth.files.pddl.templates` compiles a schema's precondition and effect
once into functions of the parameter values; the reference is the grounder
walking the ``pddl`` formula objects for every binding (what it does when a
compile function returns None).  On random tasks with static and fluent
predicates, constants, equality, ``or``, ``imply``, ``not``, ``when`` and
``oneof``, and schemas whose parameters no static literal binds, the grounded
tasks and the explored worlds must be equal.
"""

from __future__ import annotations

import random

import pytest

from synth.files.pddl import task as task_mod
from synth.files.pddl import templates
from synth.files.pddl.semantics import outcomes
from synth.files.pddl.task import parse_task
from synth.files.pddl.world import explore

FLUENT = {"p": 0, "q": 0, "at": 1, "seen": 1}
STATIC = {"adj": 2, "safe": 1}
OBJECTS = ("a", "b", "c")


def _atom(rng, params, preds) -> str:
    name = rng.choice(sorted(preds))
    return "(" + " ".join([name] + [rng.choice(params + ["a"]) for _ in range(preds[name])]) + ")"


def _condition(rng, params, depth=0) -> str:
    kind = rng.random()
    if depth < 2 and kind < 0.32:
        op = "or" if kind < 0.12 else "imply" if kind < 0.22 else "and"
        return f"({op} {_condition(rng, params, depth + 1)} {_condition(rng, params, depth + 1)})"
    if params and kind < 0.4:
        eq = f"(= {rng.choice(params)} {rng.choice(params + ['a'])})"
        return eq if rng.random() < 0.5 else f"(not {eq})"
    atom = _atom(rng, params, STATIC if kind < 0.55 else FLUENT)
    return f"(not {atom})" if rng.random() < 0.3 else atom


def _effect(rng, params, depth=0) -> str:
    kind = rng.random()
    if depth < 2 and kind < 0.25:
        return "(oneof " + " ".join(_effect(rng, params, depth + 1) for _ in range(2)) + ")"
    if depth < 2 and kind < 0.4:
        return f"(when {_condition(rng, params, 1)} {_literals(rng, params)})"
    if depth == 1 and kind < 0.5:      # the grammar has no (and …) right inside (and …)
        return _literals(rng, params)
    atom = _atom(rng, params, FLUENT)
    return f"(not {atom})" if rng.random() < 0.4 else atom


def _literals(rng, params) -> str:
    return "(and " + " ".join(_effect(rng, params, 2) for _ in range(rng.randint(0, 2))) + ")"


def texts(seed: int) -> tuple[str, str]:
    """A random domain and problem; about half the schemas have no static literal."""
    rng = random.Random(seed)
    actions = []
    for k in range(rng.randint(2, 5)):
        params = ["?x", "?y", "?z", "?w"][:rng.randint(0, 4)]
        parts = [_condition(rng, params) for _ in range(rng.randint(0, 3))]
        if rng.random() < 0.5:     # a teleport: fluent conditions on some parameters only
            parts = [_atom(rng, params[:1], FLUENT)] if params else []
        actions.append(f"(:action act{k} :parameters ({' '.join(params)}) "
                       f":precondition (and {' '.join(parts)}) "
                       f":effect (and {' '.join(_effect(rng, params) for _ in range(2))}))")
    preds = " ".join("(" + " ".join([n] + [f"?v{i}" for i in range(k)]) + ")"
                     for n, k in {**FLUENT, **STATIC}.items())
    domain = (f"(define (domain r{seed}) (:requirements :negative-preconditions :equality "
              f":disjunctive-preconditions :conditional-effects :non-deterministic) "
              f"(:constants a) (:predicates {preds}) {' '.join(actions)})")
    init = " ".join(rng.sample([f"(adj {x} {y})" for x in OBJECTS for y in OBJECTS]
                               + [f"(safe {x})" for x in OBJECTS] + ["(p)", "(at b)"],
                               rng.randint(0, 8)))
    problem = (f"(define (problem x) (:domain r{seed}) (:objects b c) "
               f"(:init {init}) (:goal (at c)))")
    return domain, problem


def walked(monkeypatch) -> None:
    """Make the grounder walk the formulas for every binding (the reference)."""
    monkeypatch.setattr(task_mod, "compile_formula", lambda *args: None)
    monkeypatch.setattr(task_mod, "compile_effect", lambda *args: None)


def _world(task) -> tuple:
    imp = explore(task, max_states=5000)
    return (list(imp.states.values()), [[(a.term, succ) for a, succ in row] for row in imp.moves],
            sorted(imp.goal))


@pytest.mark.parametrize("seed", range(120))
def test_compiled_schemas_ground_and_explore_as_the_walk_does(seed, monkeypatch):
    domain, problem = texts(seed)
    fast = parse_task(domain, problem)
    fast_world = _world(fast)
    walked(monkeypatch)
    slow = parse_task(domain, problem)
    assert fast == slow
    assert fast_world == _world(slow)


def test_the_random_schemas_are_compiled_and_not_trivial():
    """The generator's schemas are compiled (none left to the walk), and the tasks have
    actions, several states and state-dependent effects."""
    refused = []
    real = templates.compile_effect

    def spy(e, *args):
        out = real(e, *args)
        refused.append(out is None)
        return out
    tasks = []
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(task_mod, "compile_effect", spy)
        tasks = [parse_task(*texts(seed)) for seed in range(120)]
    assert refused and not any(refused)
    assert sum(len(_world(t)[0]) >= 5 for t in tasks) >= 20
    assert any("when" in str(a.effect) for t in tasks for a in t.actions)
    assert any("oneof" in str(a.effect) for t in tasks for a in t.actions)


def test_a_quantifier_is_left_to_the_walk(monkeypatch):
    domain = ("(define (domain d) (:requirements :universal-preconditions) (:predicates (p ?x)) "
              "(:action go :parameters (?y) :precondition (forall (?x) (p ?x)) "
              ":effect (p ?y)))")
    problem = "(define (problem x) (:domain d) (:objects a b) (:init (p a)) (:goal (p b)))"
    answers = []
    real = templates.compile_formula
    monkeypatch.setattr(task_mod, "compile_formula",
                        lambda *args: answers.append(real(*args)) or answers[-1])
    task = parse_task(domain, problem)
    assert answers == [None]
    assert [a.precondition for a in task.actions] == [("and", (("atom", ("p", "a")),
                                                               ("atom", ("p", "b"))))] * 2


@pytest.mark.parametrize("seed", range(40))
def test_an_and_of_literals_has_the_outcome_the_combination_gives(seed):
    """semantics.outcomes' shortcut for an ``and`` of add/del literals against the general
    combination (each literal wrapped in a one-part ``oneof``, which takes no shortcut)."""
    rng = random.Random(seed)
    atoms = [("p",), ("at", "a"), ("at", "b"), ("on", "a", "b")]
    parts = tuple((rng.choice(["add", "del"]), rng.choice(atoms)) for _ in range(rng.randint(0, 5)))
    wrapped = ("and", tuple(("oneof", (p,)) for p in parts))
    state = frozenset(rng.sample(atoms, 2))
    assert outcomes(("and", parts), state) == outcomes(wrapped, state)
    assert outcomes(("and", parts), state, 1) == outcomes(wrapped, state, 1)
