"""The exploration of an imported task against a brute-force reference (issue 28, item 3).

:func:`synth.files.pddl.world.explore` finds each state's applicable actions
from its parent's (:mod:`synth.files.pddl.applicable`) and computes
successors and labels on bit masks.  The reference here does neither: at
each state it tests every ground action with :func:`holds` and applies each
outcome with :func:`successor` and :func:`outcome_label`, breadth first.  On
random small tasks (literal, nested, disjunctive and quantified
preconditions, ``oneof`` and ``when`` effects) both must give the same
states in the same order and the same moves.
"""

from __future__ import annotations

import random

import pytest

from synth.files.pddl.applicable import Applicability, applicable_in
from synth.files.pddl.observations import outcome_label
from synth.files.pddl.semantics import holds, outcomes, successor
from synth.files.pddl.task import parse_task
from synth.files.pddl.world import explore

PREDICATES = {"p": 0, "q": 0, "at": 1, "on": 2, "seen": 1}
OBJECTS = ("a", "b")


def reference(task):
    """(states in breadth-first order, per state [(action term, {label: state number})])."""
    order, index, moves = [task.initial], {task.initial: 0}, []
    i = 0
    while i < len(order):
        s = order[i]
        row = []
        for a in task.actions:
            if not holds(a.precondition, s):
                continue
            targets: dict = {}
            for o in outcomes(a.effect, s):
                t = successor(s, o)
                targets.setdefault(outcome_label(s, t), t)
            succ = {}
            for label, t in targets.items():
                if t not in index:
                    index[t] = len(order)
                    order.append(t)
                succ[label] = index[t]
            row.append((a.term, succ))
        moves.append(row)
        i += 1
    return order, moves


def _atom(rng, params) -> str:
    name = rng.choice(sorted(PREDICATES))
    args = [rng.choice(params + list(OBJECTS)) for _ in range(PREDICATES[name])]
    return f"({' '.join([name, *args])})"


def _literal(rng, params) -> str:
    atom = _atom(rng, params)
    return f"(not {atom})" if rng.random() < 0.3 else atom


def _condition(rng, params, depth=0) -> str:
    kind = rng.random()
    if depth < 2 and kind < 0.15:
        return f"(or {_condition(rng, params, depth + 1)} {_condition(rng, params, depth + 1)})"
    if depth < 2 and kind < 0.3:
        return f"(forall (?z) (and {_literal(rng, params + ['?z'])} {_literal(rng, params)}))"
    if depth < 2 and kind < 0.45:
        return "(and " + " ".join(_condition(rng, params, depth + 1) for _ in range(2)) + ")"
    return _literal(rng, params)


def _effect_part(rng, params) -> str:
    """One part of an action's ``(and …)`` effect: a literal, a when, or a oneof of
    conjunctions of literals."""
    kind = rng.random()
    if kind < 0.3:
        return ("(oneof " + " ".join("(and " + " ".join(_literal(rng, params) for _ in
                                                        range(rng.randint(0, 2))) + ")"
                                     for _ in range(rng.randint(2, 3))) + ")")
    if kind < 0.45:
        return f"(when {_condition(rng, params, 2)} {_literal(rng, params)})"
    return _literal(rng, params)


def random_task(seed: int):
    rng = random.Random(seed)
    actions = []
    for k in range(rng.randint(3, 6)):
        params = ["?x", "?y"][:rng.randint(0, 2)]
        pre = "(and " + " ".join(_condition(rng, params) for _ in range(rng.randint(0, 2))) + ")"
        eff = "(and " + " ".join(_effect_part(rng, params) for _ in range(rng.randint(1, 3))) + ")"
        actions.append(f"(:action act{k} :parameters ({' '.join(params)}) "
                       f":precondition {pre} :effect {eff})")
    preds = " ".join("(" + " ".join([n] + [f"?v{i}" for i in range(k)]) + ")"
                     for n, k in PREDICATES.items())
    domain = (f"(define (domain r{seed}) (:requirements :negative-preconditions "
              f":disjunctive-preconditions :universal-preconditions :conditional-effects "
              f":non-deterministic) (:constants {' '.join(OBJECTS)}) (:predicates {preds}) "
              f"{' '.join(actions)})")
    init = " ".join(_atom(rng, []) for _ in range(rng.randint(0, 4)))
    problem = (f"(define (problem x) (:domain r{seed}) "
               f"(:init {init}) (:goal (p)))")
    return parse_task(domain, problem)


@pytest.mark.parametrize("seed", range(80))
def test_explore_equals_the_brute_force_reference(seed):
    task = random_task(seed)
    imp = explore(task, max_states=5000)
    order, moves = reference(task)
    assert list(imp.states.values()) == order
    assert [[(a.term, succ) for a, succ in row] for row in imp.moves] == moves


def test_the_random_tasks_are_not_trivial():
    """The generator gives tasks with many states, formulas the literal test cannot
    take (tested by holds) and state-dependent effects."""
    sizes = [len(explore(random_task(seed), max_states=5000).states) for seed in range(80)]
    assert sum(n >= 20 for n in sizes) >= 20
    tasks = [random_task(seed) for seed in range(80)]
    assert any("or" in str(a.precondition) for t in tasks for a in t.actions)
    assert any("when" in str(a.effect) for t in tasks for a in t.actions)


@pytest.mark.parametrize("seed", range(20))
def test_a_child_gets_the_actions_that_hold_in_it(seed):
    """Applicability.child on every (state, successor) pair of a random task, not only on
    the pair that found the successor first."""
    task = random_task(seed)
    imp = explore(task, max_states=5000)
    bit = {x: 1 << k for k, x in enumerate(sorted(task.atoms))}
    gen = Applicability(task, bit)

    def mask(s):
        return sum(bit[x] for x in s)
    states = list(imp.states.values())
    for s, row in zip(states, imp.moves):
        here = applicable_in(task, s)
        assert gen.initial(s) == here
        for _, succ in row:
            for j in succ.values():
                t = states[j]
                assert gen.child(here, mask(t - s), mask(s - t), t, mask(t)) == \
                    applicable_in(task, t)
