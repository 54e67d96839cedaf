"""Tests of synth.files.pddl: PDDL import (grounding, exploration, labels, groups, errors, CLI).

The oracle is a second, naive interpreter written here: it evaluates the
``pddl`` package's lifted formulas and effects directly under variable
bindings, with whole states (static atoms included), no compilation, no
static pruning and no outcome limit.  Imports of the shipped examples and of
random FOND domains (hypothesis) are compared with it state by state:
reachable states, applicable actions, successors, labels, goal, groups, and
solvability (a strong-plan fixpoint here against ``closure``).
"""

from __future__ import annotations

import json
import re
import sys
from itertools import product
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from pddl.logic.base import And, ExistsCondition, ForallCondition, Imply, Not, OneOf, Or
from pddl.logic.effects import Forall, When
from pddl.logic.predicates import EqualTo, Predicate
from pddl.logic.terms import Variable
from typer.testing import CliRunner

from synth.cli import app
from synth.errors import InputError
from synth.files.pddl import import_pddl, write_imported
from synth.files.pddl.names import group_name, split_group_name, term_text
from synth.files.pddl.observations import Sensors, sensors_from_json
from synth.files.pddl.task import (TooManyOutcomes, _parse, load_task, outcomes, parse_task,
                                   successor)
from synth.files.pddl.world import explore
from synth.files.io import load_pgraph, read_json
from synth.model.closure import closure
from synth.model.formula import KEYWORDS, parse
from synth.model.ops import is_state_determined
from synth.model.pgraph import ACT, OBS

from tests.conftest import EXAMPLES

PDDL = EXAMPLES / "pddl"
HOME, SENSING = PDDL / "home", PDDL / "sensing"


# ------------------------------------------------------------------ the oracle

class Naive:
    """Brute-force expansion of a PDDL task from the ``pddl`` package's lifted objects."""

    def __init__(self, domain_file, problem_file):
        # parsing is shared (the pddl package, with synth's two fixes); nothing after it is
        self.domain = _parse(Path(domain_file).read_text(), "domain", None)
        self.problem = _parse(Path(problem_file).read_text(), "problem", None,
                              frozenset(self.domain.requirements))
        parents = {str(t).lower(): (str(p).lower() if p else None)
                   for t, p in self.domain.types.items()}
        self.objects = {}
        for o in list(self.domain.constants) + list(self.problem.objects):
            tags = [str(t).lower() for t in o.type_tags]
            self.objects[str(o.name).lower()] = tags[0] if tags else "object"

        def is_a(t, wanted):
            while t is not None:
                if t == wanted:
                    return True
                t = parents.get(t)
            return wanted == "object"
        self.is_a = is_a
        self.fluent_preds = set()
        for a in self.domain.actions:
            self._effect_preds(a.effect)

    def _effect_preds(self, e):
        if isinstance(e, Predicate):
            self.fluent_preds.add(str(e.name).lower())
        elif isinstance(e, Not):
            self._effect_preds(e.argument)
        elif isinstance(e, (And, OneOf)):
            for x in e.operands:
                self._effect_preds(x)
        elif isinstance(e, (When, Forall)):
            self._effect_preds(e.effect)

    def typed(self, variables):
        for v in variables:
            tags = [str(t).lower() for t in v.type_tags]
            yield [o for o, t in sorted(self.objects.items())
                   if not tags or any(self.is_a(t, w) for w in tags)]

    def bindings(self, variables, b):
        names = [str(v.name).lower() for v in variables]
        for values in product(*self.typed(variables)):
            yield {**b, **dict(zip(names, values))}

    def term(self, t, b):
        n = str(t.name).lower()
        return b[n] if isinstance(t, Variable) else n

    def atom(self, p, b):
        return (str(p.name).lower(), *(self.term(t, b) for t in p.terms))

    def holds(self, f, b, s):
        if f is None:
            return True
        if isinstance(f, Predicate):
            return self.atom(f, b) in s
        if isinstance(f, EqualTo):
            return self.term(f.left, b) == self.term(f.right, b)
        if isinstance(f, Not):
            return not self.holds(f.argument, b, s)
        if isinstance(f, And):
            return all(self.holds(g, b, s) for g in f.operands)
        if isinstance(f, Or):
            return any(self.holds(g, b, s) for g in f.operands)
        if isinstance(f, Imply):
            x, y = f.operands
            return not self.holds(x, b, s) or self.holds(y, b, s)
        if isinstance(f, ExistsCondition):
            return any(self.holds(f.condition, c, s) for c in self.bindings(f.variables, b))
        if isinstance(f, ForallCondition):
            return all(self.holds(f.condition, c, s) for c in self.bindings(f.variables, b))
        raise AssertionError(f"oracle: unexpected formula {f!r}")

    def effects(self, e, b, s):
        """The set of (adds, dels) outcomes."""
        if e is None:
            return {(frozenset(), frozenset())}
        if isinstance(e, Predicate):
            return {(frozenset([self.atom(e, b)]), frozenset())}
        if isinstance(e, Not):
            return {(frozenset(), frozenset([self.atom(e.argument, b)]))}
        if isinstance(e, OneOf):
            return set().union(*(self.effects(x, b, s) for x in e.operands))
        if isinstance(e, When):
            return self.effects(e.effect, b, s) if self.holds(e.condition, b, s) \
                else {(frozenset(), frozenset())}
        parts = [self.effects(x, b, s) for x in e.operands] if isinstance(e, And) else \
            [self.effects(e.effect, c, s) for c in self.bindings(e.variables, b)]
        out = {(frozenset(), frozenset())}
        for options in parts:
            out = {(a | a2, d | d2) for a, d in out for a2, d2 in options}
        return out

    def expand(self, limit=10_000):
        """(states, moves, goal): moves[s] = {event: {successor state: None}}; None past ``limit``."""
        init = frozenset(self.atom(lit, {}) for lit in self.problem.init
                         if isinstance(lit, Predicate))
        seen, todo, moves = {init}, [init], {}
        while todo:
            s = todo.pop()
            row = moves[s] = {}
            for a in self.domain.actions:
                params = list(a.parameters)
                for b in self.bindings(params, {}):
                    if not self.holds(a.precondition, b, s):
                        continue
                    event = term_text((str(a.name).lower(), *(b[str(v.name).lower()] for v in params)))
                    succ = {(s - d) | ad for ad, d in self.effects(a.effect, b, s)}
                    row[event] = succ
                    for t in succ:
                        if t not in seen:
                            seen.add(t)
                            todo.append(t)
                            if len(seen) > limit:
                                return None
        goal = {s for s in seen if self.holds(self.problem.goal, {}, s)}
        return seen, moves, goal

    def fluent(self, s):
        return frozenset(a for a in s if a[0] in self.fluent_preds)


def naive_strongly_solvable(init, moves, goal):
    win = set(goal)
    changed = True
    while changed:
        changed = False
        for s, row in moves.items():
            if s not in win and any(succ and succ <= win for succ in row.values()):
                win.add(s)
                changed = True
    return init in win


def diff_label(s, t):
    fmt = lambda a: a[0] + (f"({','.join(a[1:])})" if len(a) > 1 else "")
    return "[" + ",".join([f"+{fmt(a)}" for a in sorted(t - s, key=fmt)]
                          + [f"-{fmt(a)}" for a in sorted(s - t, key=fmt)]) + "]"


def assert_matches_oracle(imp, naive, *, label=None):
    """The import equals the naive expansion: states, moves, labels, goal, groups, solvability."""
    expanded = naive.expand()
    assert expanded is not None
    states, moves, goal = expanded
    W = imp.world
    by_state = {s: v for v, s in imp.states.items()}
    assert len(by_state) == len(imp.states)                       # distinct states
    assert set(by_state) == {naive.fluent(s) for s in states}
    assert len(states) == len(imp.states)
    n_pairs = sum(len(row) for row in moves.values())
    assert len(W.vertices) == len(states) + n_pairs
    n_edges = n_pairs + sum(len(succ) for row in moves.values() for succ in row.values())
    assert sum(len(e.labels) for e in W.edges) == n_edges          # one label per outcome edge
    assert len(W.edges) == n_edges
    for s in states:
        v = by_state[naive.fluent(s)]
        assert W.types[v] == ACT
        assert set(W.labels_at(v)) == set(moves[s])
        for event, succ in moves[s].items():
            (o,) = W.succ(v, event)
            assert W.types[o] == OBS
            got = {(x, imp.states[t]) for x, ts in W.out(o).items() for t in ts}
            want_label = label or (lambda s_, t_: diff_label(naive.fluent(s_), naive.fluent(t_)))
            assert got == {(want_label(s, t), naive.fluent(t)) for t in succ}
    assert imp.goal == {by_state[naive.fluent(s)] for s in goal}
    assert W.initial == {"s0"} and imp.states["s0"] == naive.fluent(
        frozenset(naive.atom(lit, {}) for lit in naive.problem.init if isinstance(lit, Predicate)))
    # groups: each fluent atom true somewhere, act vertices with it and the obs vertices after them
    atoms = {a for s in states for a in naive.fluent(s)}
    assert set(W.groups) == {group_name(a) for a in atoms}
    for a in atoms:
        acts = {by_state[naive.fluent(s)] for s in states if a in s}
        after = {o for v in acts for x in W.labels_at(v) for o in W.succ(v, x)}
        assert W.groups[group_name(a)] == acts | after
    assert is_state_determined(W)
    init = next(s for s in states if by_state[naive.fluent(s)] == "s0")
    assert closure(W, imp.goal).solvable == naive_strongly_solvable(init, moves, goal)


# ------------------------------------------------------------------ examples

EXAMPLE_CASES = [(HOME, "problem.pddl", True), (HOME, "problem-no-garden.pddl", False),
                 (SENSING, "problem.pddl", True), (SENSING, "problem-no-kitchen.pddl", False)]


@pytest.mark.parametrize("folder, problem, solvable", EXAMPLE_CASES)
def test_examples_match_the_naive_expansion(folder, problem, solvable):
    imp = import_pddl(folder / "domain.pddl", folder / problem)
    assert_matches_oracle(imp, Naive(folder / "domain.pddl", folder / problem))
    assert closure(imp.world, imp.goal).solvable is solvable


def test_home_groups_hold_what_they_should():
    imp = import_pddl(HOME / "domain.pddl", HOME / "problem.pddl")
    W = imp.world
    assert set(W.groups) == {"at_hall", "at_kitchen", "at_garden", "at_bedroom",
                             "tried_front", "locked_front"}
    # the robot is in the bedroom exactly in the goal states
    assert {v for v in W.groups["at_bedroom"] if W.types[v] == ACT} == imp.goal
    # trying the door from the hall: it opens (into the bedroom) or is locked
    (o,) = W.succ("s0", "try-door(front,hall,bedroom)")
    assert sorted(W.out(o)) == ["[+at(bedroom),+tried(front),-at(hall)]",
                                "[+locked(front),+tried(front)]"]
    (locked,) = W.succ(o, "[+locked(front),+tried(front)]")
    assert locked in W.groups["locked_front"] and locked in W.groups["at_hall"]
    assert o in W.groups["at_hall"] and o not in W.groups["tried_front"]
    # a locked door is never used
    assert not any(x.startswith("use-door") for v in W.groups["locked_front"]
                   for x in W.labels_at(v))


def test_sensing_with_the_sensor_file_matches_the_naive_expansion():
    obs = read_json(SENSING / "observations.json")
    imp = import_pddl(SENSING / "domain.pddl", SENSING / "problem.pddl",
                      observations=SENSING / "observations.json")
    naive = Naive(SENSING / "domain.pddl", SENSING / "problem.pddl")
    # the file names predicates: an action's label lists its revealed predicates' true atoms
    W = imp.world
    for v, s in imp.states.items():
        for event in W.labels_at(v):
            (o,) = W.succ(v, event)
            schema = event.split("(")[0]
            shown = set(obs.get("reveals", [])) | set(obs["actions"].get(schema, []))
            for x, (t,) in W.out(o).items():
                assert x == "[" + ",".join(sorted(term_text(a) for a in imp.states[t]
                                                  if a[0] in shown)) + "]"
    assert is_state_determined(W)
    default = import_pddl(SENSING / "domain.pddl", SENSING / "problem.pddl")
    assert len(default.world.vertices) == len(W.vertices)
    assert len(default.world.edges) == len(W.edges)
    assert_matches_oracle(default, naive)


def test_a_blind_sensor_is_refused_naming_state_action_and_label():
    with pytest.raises(InputError) as e:
        import_pddl(SENSING / "domain.pddl", SENSING / "problem.pddl",
                    observations=SENSING / "observations-blind.json")
    text = str(e.value)
    assert "observations-blind.json" in text and "not state-determined" in text
    assert "sense(study)" in text and "observation []" in text and "occupied(study)" in text
    assert "{at(living)}" in text


# ------------------------------------------------------------------ random domains

NAMES = ("p", "q", "r")
OBJECTS = ("a", "b")     # a: a constant of the domain, b: an object of the problem


@st.composite
def formulas(draw, scope, depth=2, preds=None, names=("a",)):
    kinds = ["atom", "not", "eq"] + (["and", "or", "imply", "exists", "forall"] if depth else [])
    kind = draw(st.sampled_from(kinds))
    if kind == "atom" or (kind == "eq" and not scope):
        name, arity = draw(st.sampled_from(preds))
        args = [draw(st.sampled_from(scope + list(names))) for _ in range(arity)]
        return f"({name} {' '.join(args)})".replace(" )", ")")
    if kind == "eq":
        return f"(= {draw(st.sampled_from(scope))} {draw(st.sampled_from(scope + list(names)))})"
    sub = lambda sc, d: formulas(sc, d, preds, names)
    if kind == "not":
        return f"(not {draw(sub(scope, max(depth - 1, 0)))})"
    if kind in ("and", "or"):
        parts = draw(st.lists(sub(scope, depth - 1), max_size=3))
        return f"({kind} {' '.join(parts)})"
    if kind == "imply":
        return f"(imply {draw(sub(scope, depth - 1))} {draw(sub(scope, depth - 1))})"
    var = f"?q{depth}{len(scope)}"
    return f"({kind} ({var}) {draw(sub(scope + [var], depth - 1))})"


@st.composite
def literals(draw, scope, preds):
    name, arity = draw(st.sampled_from(preds))
    args = [draw(st.sampled_from(scope + ["a"])) for _ in range(arity)]
    atom = f"({name} {' '.join(args)})".replace(" )", ")")
    return atom if draw(st.sampled_from([True, True, False])) else f"(not {atom})"


@st.composite
def effects(draw, scope, depth, preds, c_effect=False):
    """An ``effect`` of the grammar: ``(and c_effect*)`` or a ``c_effect`` (forall, when, oneof, literal)."""
    kinds = ["lit"] + (["oneof", "oneof", "when", "forall"] + ([] if c_effect else ["and", "and"])
                       if depth else [])
    kind = draw(st.sampled_from(kinds))
    if kind == "lit":
        return draw(literals(scope, preds))
    if kind == "and":
        parts = draw(st.lists(effects(scope, depth - 1, preds, True), max_size=3))
        return f"(and {' '.join(parts)})"
    if kind == "oneof":
        parts = draw(st.lists(effects(scope, depth - 1, preds), min_size=1, max_size=3))
        return f"(oneof {' '.join(parts)})"
    if kind == "when":
        lits = draw(st.lists(literals(scope, preds), min_size=1, max_size=2))
        return f"(when {draw(formulas(scope, 1, preds))} (and {' '.join(lits)}))"
    var = f"?e{depth}{len(scope)}"
    return f"(forall ({var}) {draw(effects(scope + [var], depth - 1, preds))})"


@st.composite
def fond_tasks(draw):
    """A random FOND domain and problem (text) over objects a, b; one predicate is static."""
    preds = [(n, draw(st.sampled_from([0, 1, 1, 2]))) for n in NAMES]
    fluent = preds[:2]
    actions = []
    for i in range(draw(st.integers(1, 3))):
        params = [f"?x{j}" for j in range(draw(st.integers(0, 2)))]
        pre = draw(st.one_of(st.just("(and)"), formulas(params, 1, preds)))
        eff = draw(effects(params, 2, fluent))
        actions.append(f"(:action act{i} :parameters ({' '.join(params)}) "
                       f":precondition {pre} :effect {eff})")
    decls = " ".join(f"({n}{''.join(f' ?v{k}' for k in range(ar))})" for n, ar in preds)
    domain = (f"(define (domain rnd) (:requirements :negative-preconditions "
              f":disjunctive-preconditions :equality :existential-preconditions "
              f":universal-preconditions :conditional-effects :non-deterministic) "
              f"(:constants a) (:predicates {decls}) {' '.join(actions)})")
    ground = [f"({n}{''.join(' ' + o for o in args)})" for n, ar in preds
              for args in product(OBJECTS, repeat=ar)]
    init = draw(st.lists(st.sampled_from(ground), unique=True, max_size=6))
    goal = draw(formulas([], 1, preds, OBJECTS))
    problem = (f"(define (problem rp) (:domain rnd) (:objects b) "
               f"(:init {' '.join(init)}) (:goal {goal}))")
    return domain, problem


def _write(tmp_path, domain, problem):
    d, p = tmp_path / "domain.pddl", tmp_path / "problem.pddl"
    d.write_text(domain)
    p.write_text(problem)
    return d, p


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow,
                                                                   HealthCheck.function_scoped_fixture])
@given(fond_tasks())
def test_random_fond_domains_match_the_naive_expansion(tmp_path, texts):
    d, p = _write(tmp_path, *texts)
    naive = Naive(d, p)
    if naive.expand(limit=400) is None:
        with pytest.raises(InputError, match="more than 400 reachable states"):
            import_pddl(d, p, max_states=400)
        return
    assert_matches_oracle(import_pddl(d, p, max_states=400), naive)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow,
                                                                   HealthCheck.function_scoped_fixture])
@given(fond_tasks(), st.lists(st.sampled_from(["p", "q", "p_*", "q_a*", "*"]), max_size=2),
       st.lists(st.sampled_from(["p", "q_b", "q_*"]), max_size=2))
def test_random_sensor_models_label_the_revealed_atoms_or_are_refused(tmp_path, texts, every, act0):
    d, p = _write(tmp_path, *texts)
    task = parse_task(*texts)
    try:
        sensors = sensors_from_json({"reveals": every, "actions": {"act0": act0}}, task)
    except InputError as e:
        assert "matches no fluent atom" in str(e)
        return
    naive = Naive(d, p)
    expanded = naive.expand(limit=400)
    if expanded is None:
        return

    def revealed(schema, atom):
        from fnmatch import fnmatchcase
        pats = every + (act0 if schema == "act0" else [])
        return any(fnmatchcase(atom[0], x) or fnmatchcase(group_name(atom), x) for x in pats)

    def label_of(event, t):
        schema = event.split("(")[0]
        return "[" + ",".join(sorted(term_text(a) for a in naive.fluent(t)
                                     if revealed(schema, a))) + "]"
    states, moves, _ = expanded
    clash = any(len({label_of(e, t) for t in succ}) < len(succ)
                for row in moves.values() for e, succ in row.items())
    if clash:
        with pytest.raises(InputError, match="not state-determined"):
            explore(task, sensors, max_states=400)
        return
    imp = explore(task, sensors, max_states=400)
    by_state = {s: v for v, s in imp.states.items()}
    for s in states:
        v = by_state[naive.fluent(s)]
        for e, succ in moves[s].items():
            (o,) = imp.world.succ(v, e)
            got = {(x, imp.states[t]) for x, ts in imp.world.out(o).items() for t in ts}
            assert got == {(label_of(e, t), naive.fluent(t)) for t in succ}
    assert is_state_determined(imp.world)


# ------------------------------------------------------------------ names

pddl_names = st.from_regex(r"[a-z][a-z0-9_-]{0,5}", fullmatch=True)


@settings(deadline=None)     # the first formula parse builds the grammar
@given(st.lists(pddl_names, min_size=1, max_size=4))
def test_group_names_are_injective_and_bare_formula_names(term):
    name = group_name(term)
    assert split_group_name(name) == tuple(term)
    assert re.fullmatch(r"[A-Za-z0-9_.]+", name)
    if name not in KEYWORDS:
        assert parse(f"only({name})").names() == {name}


@settings(deadline=None)
@given(st.lists(pddl_names, min_size=1, max_size=3), st.lists(pddl_names, min_size=1, max_size=3))
def test_different_atoms_have_different_group_names(t1, t2):
    assert (group_name(t1) == group_name(t2)) == (t1 == t2)


@pytest.mark.parametrize("bad", ["_a", "a_", "a_1b", "A", "a b", "", ".a"])
def test_split_group_name_refuses_what_group_name_cannot_produce(bad):
    with pytest.raises(ValueError) as e:
        split_group_name(bad)
    assert str(e.value) == f"not a group name of ground atoms: {bad!r}"


def test_term_text():
    assert term_text(("wait",)) == "wait"
    assert term_text(("move", "hall", "kitchen")) == "move(hall,kitchen)"


def test_vertex_names_avoid_group_names():
    domain = ("(define (domain v) (:predicates (s0) (s1-x) (go)) (:action a :parameters () "
              ":precondition (not (go)) :effect (and (go) (s0) (s1-x))))")
    imp = explore(parse_task(domain, "(define (problem v) (:domain v) (:init) (:goal (go)))"))
    assert set(imp.world.groups) == {"s0", "s1.x", "go"}
    assert sorted(imp.world.vertices) == ["ss0", "ss0.a", "ss1"]
    assert imp.goal == {"ss1"}


def test_names_are_lowercased_and_hyphens_become_dots():
    domain = ("(define (domain V) (:predicates (In-Room ?x)) (:action Go-To :parameters (?x) "
              ":precondition (not (In-Room ?x)) :effect (In-Room ?x)))")
    imp = explore(parse_task(domain, "(define (problem P) (:domain v) (:objects Living-Room) "
                                     "(:init) (:goal (in-room living-room)))"))
    assert set(imp.world.groups) == {"in.room_living.room"}
    assert "go-to(living-room)" in imp.world.actions
    assert imp.world.succ("s0", "go-to(living-room)") == ("s0.go.to_living.room",)
    assert imp.goal == {"s1"}


# ------------------------------------------------------------------ semantics details

TOGGLE = ("(define (domain t) (:requirements :non-deterministic :conditional-effects "
          ":negative-preconditions :typing) (:types thing) (:predicates (on ?x - thing) (done))"
          " (:action flip :parameters (?x - thing) :precondition (not (done))"
          " :effect (and (done) (when (on ?x) (not (on ?x))) (when (not (on ?x)) (on ?x)))))")


def test_conditions_are_read_in_the_state_before_the_effect():
    task = parse_task(TOGGLE, "(define (problem t) (:domain t) (:objects l m - thing) "
                              "(:init (on l)) (:goal (done)))")
    imp = explore(task)
    assert sorted(map(sorted, imp.states.values())) == [
        [("done",)], [("done",), ("on", "l"), ("on", "m")], [("on", "l")]]


def test_add_wins_over_delete_and_empty_outcomes_are_outcomes():
    domain = ("(define (domain w) (:requirements :non-deterministic) (:predicates (p) (q))"
              " (:action a :parameters () :precondition (not (q))"
              " :effect (and (q) (oneof (and (p) (not (p))) (and)))))")
    imp = explore(parse_task(domain, "(define (problem w) (:domain w) (:init) (:goal (p)))"))
    assert sorted(imp.world.out("s0.a")) == ["[+p,+q]", "[+q]"]


def test_outcomes_of_the_same_successor_share_an_edge():
    domain = ("(define (domain w) (:requirements :non-deterministic) (:predicates (p))"
              " (:action a :parameters () :precondition (not (p))"
              " :effect (oneof (p) (and (p) (p)))))")
    imp = explore(parse_task(domain, "(define (problem w) (:domain w) (:init) (:goal (p)))"))
    assert dict(imp.world.out("s0.a")) == {"[+p]": ("s1",)}


def test_statically_false_actions_are_dropped_and_typed_parameters_respected():
    domain = ("(define (domain g) (:requirements :typing) (:types room door - object "
              "bedroom - room) (:constants hall - room) (:predicates (link ?a ?b - room) (at ?r - room)) "
              "(:action go :parameters (?a - room ?b - bedroom) :precondition (and (at ?a) (link ?a ?b))"
              " :effect (and (not (at ?a)) (at ?b))))")
    task = parse_task(domain, "(define (problem g) (:domain g) (:objects m s - bedroom d - door)"
                              " (:init (at hall) (link hall m) (link m s)) (:goal (at s)))")
    assert [a.event for a in task.actions] == ["go(hall,m)", "go(m,s)"]
    assert task.fluents == {"at"} and task.initial == {("at", "hall")}
    imp = explore(task)
    assert len(imp.states) == 3 and len(imp.goal) == 1


def test_action_without_precondition_or_effect_is_read():
    domain = ("(define (domain n) (:predicates (p)) (:action a :parameters () :effect (p))"
              " (:action b :parameters () :precondition (p)))")
    imp = explore(parse_task(domain, "(define (problem n) (:domain n) (:init) (:goal (p)))"))
    assert dict(imp.world.out("s0")) == {"a": ("s0.a",)}
    assert sorted(imp.world.out("s1")) == ["a", "b"]
    assert dict(imp.world.out("s1.b")) == {"[]": ("s1",)}


def test_outcome_limit():
    domain = ("(define (domain f) (:requirements :non-deterministic) (:predicates (p ?x) (d))"
              " (:action a :parameters () :precondition (not (d))"
              " :effect (and (d) (forall (?x) (oneof (p ?x) (and))))))")
    problem = "(define (problem f) (:domain f) (:objects a b c) (:init) (:goal (d)))"
    task = parse_task(domain, problem, problem_file="f.pddl")
    effect = task.actions[0].effect
    assert len(outcomes(effect, task.initial)) == 8
    assert len(outcomes(effect, task.initial, limit=8)) == 8
    with pytest.raises(TooManyOutcomes):
        outcomes(effect, task.initial, limit=7)
    assert len(explore(task, max_states=9).states) == 9
    with pytest.raises(InputError) as e:
        explore(task, max_states=7)
    assert str(e.value) == ("f.pddl: --max-states: action a has more than 7 outcomes in the "
                            "state {} (the limit --max-states 7 bounds them too) (got 7)")


def test_state_limit_is_exact():
    task = parse_task(TOGGLE, "(define (problem t) (:domain t) (:objects l m - thing) "
                              "(:init (on l)) (:goal (done)))")
    assert len(explore(task, max_states=3).states) == 3
    with pytest.raises(InputError) as e:
        explore(task, max_states=2)
    assert str(e.value) == ("--max-states: the problem has more than 2 reachable states (the "
                            "limit; raise it with --max-states) (got 2)")


def test_grounding_limit():
    domain = ("(define (domain b) (:predicates (p ?x ?y ?z)) (:action a :parameters (?x ?y ?z)"
              " :precondition (p ?x ?y ?z) :effect (not (p ?x ?y ?z))))")
    problem = "(define (problem b) (:domain b) (:objects o1 o2 o3) (:init) (:goal (and)))"
    assert len(parse_task(domain, problem, max_groundings=27).actions) == 27
    with pytest.raises(InputError, match="27 parameter bindings, more than the 26"):
        parse_task(domain, problem, max_groundings=26)


def test_successor_deletes_then_adds():
    s = frozenset({("p",), ("q",)})
    assert successor(s, (frozenset({("r",)}), frozenset({("q",)}))) == {("p",), ("r",)}


# ------------------------------------------------------------------ errors

DOMAIN = ("(define (domain d) (:requirements :typing) (:types t) (:predicates (p ?x - t) (q))"
          " (:action a :parameters (?x - t) :precondition (p ?x) :effect (not (p ?x))))")
PROBLEM = "(define (problem x) (:domain d) (:objects o - t) (:init (p o)) (:goal (q)))"


@pytest.mark.parametrize("domain, problem, where, words", [
    (DOMAIN[:-1], PROBLEM, "d.pddl", ["syntax error in the domain", "end of the file"]),
    (DOMAIN.replace("(p ?x) :effect", "(p ?x) ) :effect"), PROBLEM, "d.pddl",
     ["syntax error", "line 1, column"]),
    (DOMAIN, PROBLEM.replace("(:init", "(:init (r o)"), "p.pddl: init",
     ["not declared", "'r'"]),
    (DOMAIN, PROBLEM.replace("(:goal (q))", "(:goal (p o o))"), "p.pddl: goal",
     ["takes 1 argument"]),
    (DOMAIN, PROBLEM.replace("(:goal (q))", "(:goal (p z))"), "p.pddl: goal",
     ["not an object", "'z'"]),
    (DOMAIN.replace(":effect (not (p ?x))", ":effect (not (p ?y))"), PROBLEM, "d.pddl: action a",
     ["variable", "'?y'"]),
    (DOMAIN.replace(":effect (not (p ?x))", ":effect (s ?x)"), PROBLEM, "d.pddl: action a",
     ["not declared", "'s'"]),
    (DOMAIN, PROBLEM.replace("o - t", "o - u"), "p.pddl: objects", ["type 'u'"]),
    (DOMAIN.replace("(:types t)", "(:types t u) (:constants o - u)"), PROBLEM, "p.pddl: objects",
     ["type 't' here and as a constant of type 'u'", "'o'"]),
    (DOMAIN.replace("(:types t)", "(:types t) (:constants k - v)"), PROBLEM, "d.pddl",
     ["['v']", "not in available types"]),
    (DOMAIN, PROBLEM.replace("(:domain d)", "(:domain e)"), "p.pddl: domain", ["'e'", "'d'"]),
    (PROBLEM, DOMAIN, "d.pddl", ["problem file, not a domain file"]),
    (DOMAIN, DOMAIN, "p.pddl", ["domain file, not a problem file"]),
    (DOMAIN.replace(":precondition (p ?x)", ":precondition (or (p ?x) (q))"), PROBLEM,
     "d.pddl", ["requirement", ":disjunctive-preconditions"]),
    (DOMAIN, PROBLEM.replace("(:goal (q))", "(:goal (or (q) (p o)))"), "p.pddl",
     ["requirement", ":disjunctive-preconditions"]),
    (DOMAIN.replace(":effect (not (p ?x))", ":effect (oneof (q) (p ?x))"), PROBLEM,
     "d.pddl", [":non-deterministic"]),
    (DOMAIN.replace("(:action", "(:derived (q) (and)) (:action").replace(":typing", ":typing :derived-predicates"),
     PROBLEM, "d.pddl", ["derived predicates"]),
    (DOMAIN.replace("(:action", "(:functions (cost)) (:action").replace(":typing", ":typing :numeric-fluents"),
     PROBLEM, "d.pddl", ["numeric fluents"]),
    (DOMAIN.replace("(:action a", "(:durative-action a"), PROBLEM, "d.pddl",
     ["durative actions", "line 1"]),
    (DOMAIN.replace(":typing", ":typing :probabilistic-effects"), PROBLEM, "d.pddl",
     ["probabilistic"]),
    (DOMAIN, PROBLEM.replace("(:init", "(:constraints (q)) (:init"), "p.pddl", ["constraints"]),
    (DOMAIN.replace("(p ?x - t)", "(p ?x - t) (c ?x)").replace(":effect (not (p ?x))",
                    ":effect (when (c ?x) (q))"), PROBLEM.replace("(p o)", "(p o) (c o o)"),
     "p.pddl: init", ["takes 1 argument"]),
])
def test_bad_pddl_is_an_input_error_naming_file_and_place(tmp_path, domain, problem, where, words):
    d, p = tmp_path / "d.pddl", tmp_path / "p.pddl"
    d.write_text(domain)
    p.write_text(problem)
    with pytest.raises(InputError) as e:
        import_pddl(d, p)
    text = str(e.value)
    assert where.replace("d.pddl", str(d)).replace("p.pddl", str(p)) in text
    for w in words:
        assert w in text, text
    assert "\n" not in text


def test_the_parser_leaves_tracebacks_alone(tmp_path):
    assert not hasattr(sys, "tracebacklimit")
    with pytest.raises(InputError):
        parse_task(DOMAIN[:-1], PROBLEM)
    assert not hasattr(sys, "tracebacklimit")
    sys.tracebacklimit = 7
    try:
        with pytest.raises(InputError):
            parse_task(DOMAIN[:-1], PROBLEM)
        assert sys.tracebacklimit == 7
    finally:
        del sys.tracebacklimit


def test_missing_files(tmp_path):
    with pytest.raises(InputError, match="no such domain file"):
        import_pddl(tmp_path / "none.pddl", HOME / "problem.pddl")
    with pytest.raises(InputError, match="is a directory, not a problem file"):
        import_pddl(HOME / "domain.pddl", tmp_path)


@pytest.mark.parametrize("obj, key, words", [
    ([], None, ["JSON object"]),
    ({"reveal": []}, "reveal", ["unknown key"]),
    ({"reveals": "at"}, "reveals", ["list"]),
    ({"reveals": [3]}, "reveals[0]", ["non-empty string"]),
    ({"reveals": ["link"]}, "reveals[0]", ["matches no fluent atom", "static"]),
    ({"reveals": ["at_x*"]}, "reveals[0]", ["matches no fluent atom"]),
    ({"actions": {"fly": ["at"]}}, "actions.fly", ["not an action", "move"]),
    ({"actions": []}, "actions", ["object"]),
    ({"actions": {"move": ["occupied", "nothing"]}}, "actions.move[1]", ["matches no"]),
])
def test_bad_sensor_files(obj, key, words):
    task = parse_task((SENSING / "domain.pddl").read_text(), (SENSING / "problem.pddl").read_text())
    with pytest.raises(InputError) as e:
        sensors_from_json(obj, task, file="obs.json")
    assert e.value.file == "obs.json" and e.value.key == key
    for w in words:
        assert w in str(e.value)


def test_sensor_patterns_match_predicates_and_group_names_case_insensitively():
    task = parse_task((HOME / "domain.pddl").read_text(), (HOME / "problem.pddl").read_text())
    s = sensors_from_json({"reveals": ["AT_K*"], "actions": {"Try-Door": ["locked"]}}, task)
    assert s.reveals == ("at_k*",) and dict(s.actions) == {"try-door": ("locked",)}
    t = frozenset({("at", "kitchen"), ("at", "hall"), ("locked", "front"), ("tried", "front")})
    assert s.label(("try-door", "front", "hall", "bedroom"), t) == "[at(kitchen),locked(front)]"
    assert s.label(("move", "hall", "kitchen"), t) == "[at(kitchen)]"
    assert Sensors().label(("move",), t) == "[]"


# ------------------------------------------------------------------ writing and the CLI

def test_write_imported_round_trips(tmp_path):
    imp = import_pddl(HOME / "domain.pddl", HOME / "problem.pddl")
    path = write_imported(imp, tmp_path / "out" / "home")
    assert path == tmp_path / "out" / "home" / "problem.json"
    obj = read_json(path)
    assert obj == {"world": "world.json", "goal": sorted(imp.goal), "stipulations": []}
    W = load_pgraph(path.parent / "world.json")
    assert set(W.vertices) == set(imp.world.vertices)
    assert {(e.source, e.target, e.labels) for e in W.edges} == \
        {(e.source, e.target, e.labels) for e in imp.world.edges}
    assert dict(W.groups) == dict(imp.world.groups)
    states = read_json(path.parent / "states.json")
    assert states["domain"] == "home" and states["problem"] == "deliver"
    assert states["states"]["s0"] == ["at(hall)"]
    assert len(states["states"]) == len(imp.states)
    (tmp_path / "file").write_text("x")
    with pytest.raises(InputError, match="not a directory"):
        write_imported(imp, tmp_path / "file")


@pytest.fixture
def cli():
    runner = CliRunner()

    def invoke(*args):
        return runner.invoke(app, [str(a) for a in args], catch_exceptions=False)
    return invoke


def test_cli_import_writes_the_problem(cli, tmp_path):
    r = cli("import-pddl", HOME / "domain.pddl", HOME / "problem.pddl", "-o", tmp_path, "--json")
    assert r.exit_code == 0, r.output
    report = json.loads(r.stdout)
    imp = import_pddl(HOME / "domain.pddl", HOME / "problem.pddl")
    assert report["output"] == str(tmp_path / "problem.json")
    assert report["domain"] == "home" and report["problem"] == "deliver"
    assert report["states"] == len(imp.states) and report["edges"] == len(imp.world.edges)
    assert report["goal"] == 3 and report["groups"] == 6
    r = cli("import-pddl", HOME / "domain.pddl", HOME / "problem.pddl", "-o", tmp_path / "h")
    assert r.exit_code == 0 and "12 states" in r.stdout and "wrote" in r.stdout


def test_cli_import_with_observations(cli, tmp_path):
    r = cli("import-pddl", SENSING / "domain.pddl", SENSING / "problem.pddl", "--observations",
            SENSING / "observations.json", "-o", tmp_path, "--json")
    assert r.exit_code == 0, r.output
    W = load_pgraph(tmp_path / "world.json")
    assert {"[occupied(study)]", "[]", "[at(kitchen)]"} <= W.observations


@pytest.mark.parametrize("extra, words", [
    (["--max-states", "4"], ["more than 4 reachable states", "--max-states"]),
    (["--max-states", "0"], ["--max-states"]),
    (["--max-states", "x"], ["--max-states"]),
    (["--observations", SENSING / "observations-blind.json"], ["not state-determined"]),
    (["--observations", "missing.json"], ["missing.json", "no such file"]),
])
def test_cli_import_errors_exit_2_without_traceback(cli, tmp_path, extra, words):
    r = cli("import-pddl", SENSING / "domain.pddl", SENSING / "problem.pddl", "-o", tmp_path, *extra)
    assert r.exit_code == 2
    for w in words:
        assert w in r.output
    assert "Traceback" not in r.output


def test_cli_bad_pddl_exits_2(cli, tmp_path):
    bad = tmp_path / "bad.pddl"
    bad.write_text("(define (domain x) (:predicates (p))")
    r = cli("import-pddl", bad, HOME / "problem.pddl", "-o", tmp_path / "o")
    assert r.exit_code == 2 and str(bad) in r.output and "syntax error" in r.output
    assert "Traceback" not in r.output and not (tmp_path / "o").exists()
    r = cli("import-pddl", HOME / "domain.pddl", HOME / "problem.pddl")
    assert r.exit_code == 2 and "-o" in r.output


def test_cli_help_explains_the_import(cli):
    r = cli("import-pddl", "--help")
    assert r.exit_code == 0
    text = " ".join(r.stdout.split())
    for w in ["DOMAIN", "PROBLEM", "--observations", "--max-states", "-o", "act vertex",
              "obs vertex", "oneof", "goal", "group", "only(at_r_kitchen)", "reveals",
              "states.json", "default: 100000"]:
        assert w in text, w


def _runnable(problem_json: Path, stipulations) -> Path:
    """The imported problem (no plan: closure and check --divulged world need none)
    with ``stipulations``."""
    obj = read_json(problem_json)
    assert "plan" not in obj
    obj["stipulations"] = list(stipulations)
    path = problem_json.with_name("problem-check.json")
    path.write_text(json.dumps(obj))
    return path


@pytest.mark.parametrize("folder, problem, observations, private, start", [
    (HOME, "problem.pddl", None, "locked_front", "at_hall"),
    (HOME, "problem-no-garden.pddl", None, "locked_front", "at_hall"),
    (SENSING, "problem.pddl", "observations.json", "occupied_study", "at_living"),
    (SENSING, "problem-no-kitchen.pddl", None, "occupied_study", "at_living"),
])
def test_cli_closure_and_check_run_on_the_imported_problem(cli, tmp_path, folder, problem,
                                                           observations, private, start):
    extra = ["--observations", folder / observations] if observations else []
    r = cli("import-pddl", folder / "domain.pddl", folder / problem, "-o", tmp_path, *extra)
    assert r.exit_code == 0, r.output
    imp = import_pddl(folder / "domain.pddl", folder / problem,
                      observations=folder / observations if observations else None)
    path = _runnable(tmp_path / "problem.json",
                     [f"not only({private})", f"any({start}) -> only({start})"])
    r = cli("closure", path, "--json")
    assert r.exit_code == 0, r.output
    c = closure(imp.world, imp.goal)
    out = json.loads(r.stdout)
    assert out["solvable"] is c.solvable
    assert (out["closure"] is None) is (not c.solvable)
    if c.solvable:
        assert set(out["closure"]["vertices"]) == set(c.green)
    # D = W, identity disclosure, perfect observer: every estimate is one vertex, so
    # "not only(g)" fails exactly when some reachable vertex is in g
    r = cli("check", path, "--divulged", "world", "--json")
    out = json.loads(r.stdout)
    assert all(len(s["estimate"]) == 1 for s in out["observer_states"])
    assert {s["estimate"][0] for s in out["observer_states"]} == set(imp.world.vertices)
    violated = {v["stipulation"] for v in out["violations"]}
    assert violated == {f"not only({private})"}
    assert r.exit_code == 1
    witness = next(v for v in out["violations"])
    assert witness["estimate"][0] in imp.world.groups[private]



@pytest.mark.parametrize("text, message", [
    ("(define (domain d) (:predicates (p))",
     "PDDL syntax error in the domain at line 1, column 36: unexpected the end of the file "
     "(expected '(', ')')"),
    ("(define (domain d) (:predicates (p)) ) )",
     "PDDL syntax error in the domain at line 1, column 40: unexpected ')' "
     "(expected the end of the file)"),
    ("(define (domain d)\n (:predicates (p)) @)",
     "PDDL syntax error in the domain at line 2, column 20: unexpected character '@'"),
    ("(define (domain d)\n  (:predicates (p))\n  (:action a :parameters ( :effect (p)))",
     "PDDL syntax error in the domain at line 3, column 28: unexpected ':effect' "
     "(expected '?', ')')"),
    ("(foo)", "PDDL syntax error in the domain at line 1, column 2: unexpected 'foo' "
     "(expected define)"),
    ("\n(define (domain d)\n ; (:durative-action in a comment\n (:durative-action a)\n"
     " (:predicates (p)))",
     "unsupported PDDL feature: durative actions (:durative-action), at line 4; synth reads "
     "STRIPS and ADL with non-deterministic effects: :strips, :typing, :negative-preconditions, "
     ":disjunctive-preconditions, :equality, :existential-preconditions, "
     ":universal-preconditions, :conditional-effects, :non-deterministic (oneof) "
     "(got ':durative-action')"),
])
def test_syntax_and_feature_messages(text, message):
    with pytest.raises(InputError) as e:
        parse_task(text, PROBLEM, domain_file="d.pddl")
    assert str(e.value) == f"d.pddl: {message}"


def test_reading_errors_name_the_file(tmp_path):
    missing = tmp_path / "none.pddl"
    with pytest.raises(InputError) as e:
        import_pddl(missing, HOME / "problem.pddl")
    assert str(e.value) == f"{missing}: no such domain file"
    with pytest.raises(InputError) as e:
        import_pddl(HOME / "domain.pddl", tmp_path)
    assert str(e.value) == f"{tmp_path}: is a directory, not a problem file"
    long_name = tmp_path / ("x" * 300)
    with pytest.raises(InputError) as e:
        import_pddl(long_name, HOME / "problem.pddl")
    assert str(e.value) == f"{long_name}: cannot read the file: File name too long"
    latin = tmp_path / "latin.pddl"
    latin.write_bytes("(define (domain é))".encode("latin-1"))
    with pytest.raises(InputError) as e:
        import_pddl(latin, HOME / "problem.pddl")
    assert str(e.value).startswith(f"{latin}: not UTF-8 text (invalid continuation byte at byte 16")


def test_load_task_passes_the_grounding_limit(tmp_path):
    with pytest.raises(InputError, match="more than the 3 synth tries"):
        load_task(HOME / "domain.pddl", HOME / "problem.pddl", max_groundings=3)


@pytest.mark.parametrize("obj, message", [
    ([], "a sensor file must be a JSON object with keys reveals, actions (got [])"),
    ({"reveal": []}, "reveal: unknown key; allowed keys: reveals, actions (got 'reveal')"),
    ({"reveals": "at"}, "reveals: must be a list of atom patterns (strings) (got 'at')"),
    ({"reveals": [3]}, "reveals[0]: an atom pattern must be a non-empty string (got 3)"),
    ({"reveals": ["link"]}, "reveals[0]: pattern matches no fluent atom that can hold (fluent "
     "predicates: at, checked, occupied; static predicates never change, so revealing them "
     "tells nothing) (got 'link')"),
    ({"actions": {"fly": ["at"]}}, "actions.fly: not an action of the domain (actions: move, "
     "sense) (got 'fly')"),
    ({"actions": []}, "actions: must be an object (action schema → list of atom patterns) "
     "(got [])"),
])
def test_sensor_file_messages(obj, message):
    task = parse_task((SENSING / "domain.pddl").read_text(), (SENSING / "problem.pddl").read_text())
    with pytest.raises(InputError) as e:
        sensors_from_json(obj, task, file="obs.json")
    assert str(e.value) == f"obs.json: {message}"


def test_sensor_files_without_actions_and_with_keys_differing_in_case():
    task = parse_task((SENSING / "domain.pddl").read_text(), (SENSING / "problem.pddl").read_text())
    s = sensors_from_json({"reveals": ["at"]}, task)
    assert s.reveals == ("at",) and dict(s.actions) == {}
    s = sensors_from_json({"actions": {"Sense": ["occupied"], "sense": ["at"]}}, task)
    assert dict(s.actions) == {"sense": ("occupied", "at")}
    s = sensors_from_json({}, task)
    assert s.reveals == () and dict(s.actions) == {}


def test_summary_counts_everything():
    imp = import_pddl(SENSING / "domain.pddl", SENSING / "problem.pddl")
    W = imp.world
    assert imp.summary() == {"domain": "sensing", "problem": "cross", "states": 10,
                             "vertices": len(W.vertices), "edges": len(W.edges), "goal": 3,
                             "groups": 6, "actions": len(W.actions),
                             "observations": len(W.observations)}
    assert (len(W.actions), len(W.observations)) == (5, 6)


def test_long_states_are_cut_short_in_messages():
    preds = " ".join(f"(p{i})" for i in range(9))
    neg = " ".join(f"(not (p{i}))" for i in range(2, 9))
    domain = (f"(define (domain m) (:requirements :non-deterministic) (:predicates {preds} (q))"
              " (:action a :parameters () :precondition (not (q))"
              " :effect (and (q) (oneof (p0) (p1))))"
              f" (:action b :parameters () :precondition (q) :effect (and {neg})))")
    init = " ".join(f"(p{i})" for i in range(2, 8))
    task = parse_task(domain, f"(define (problem m) (:domain m) (:init {init}) (:goal (q)))")
    with pytest.raises(InputError) as e:
        explore(task, sensors_from_json({"reveals": ["q"]}, task, file="s.json"))
    assert str(e.value) == (
        "s.json: the sensor model makes the world not state-determined: in the state "
        "{p2, p3, p4, p5, p6, p7}, action a has two outcomes with the same observation [q] that "
        "reach different states (they differ in p0, p1); reveal an atom that tells them apart "
        "(got '[q]')")
    task = parse_task(domain, f"(define (problem m) (:domain m) (:init {init} (p8)) (:goal (q)))")
    with pytest.raises(InputError, match=r"\{p2, p3, p4, p5, p6, p7, … \(7 atoms\)\}"):
        explore(task, sensors_from_json({"reveals": ["q"]}, task, file="s.json"))


def test_parameters_range_over_their_types_only():
    domain = ("(define (domain t) (:requirements :typing :negative-preconditions) "
              "(:types wall chair - furniture furniture) (:predicates (painted ?x))"
              " (:action paint :parameters (?x - wall) :precondition (not (painted ?x))"
              " :effect (painted ?x))"
              " (:action dust :parameters (?x - furniture) :precondition (not (painted ?x))"
              " :effect (painted ?x))"
              " (:action look :parameters (?x) :precondition (not (painted ?x))"
              " :effect (painted ?x)))")
    task = parse_task(domain, "(define (problem t) (:domain t) (:objects w - wall c - chair "
                              "z) (:init) (:goal (and)))")
    assert [a.event for a in task.actions] == ["dust(c)", "dust(w)", "look(c)", "look(w)",
                                               "look(z)", "paint(w)"]


def test_write_imported_messages(tmp_path):
    imp = import_pddl(HOME / "domain.pddl", HOME / "problem.pddl")
    (tmp_path / "file").write_text("x")
    with pytest.raises(InputError) as e:
        write_imported(imp, tmp_path / "file")
    assert str(e.value) == f"{tmp_path / 'file'}: -o: exists and is not a directory"
    with pytest.raises(InputError) as e:
        write_imported(imp, tmp_path / "file" / "below")
    assert str(e.value) == (f"{tmp_path / 'file' / 'below'}: -o: cannot create the directory: "
                            "Not a directory")


def test_a_task_without_fluents_reveals_nothing():
    task = parse_task("(define (domain s) (:predicates (p)) (:action a :parameters () "
                      ":precondition (p) :effect (and)))",
                      "(define (problem s) (:domain s) (:init (p)) (:goal (p)))")
    with pytest.raises(InputError) as e:
        sensors_from_json({"reveals": ["p"]}, task)
    assert "(fluent predicates: none;" in str(e.value)


def test_applicable_actions_found_from_the_parent_are_all_found():
    # (free) is in every precondition; every state still gets exactly the actions whose
    # preconditions hold, in task order (tests/test_pddl_applicable.py: random tasks)
    from synth.files.pddl.task import holds, parse_task
    from synth.files.pddl.world import explore
    domain = """(define (domain keys) (:requirements :negative-preconditions :non-deterministic)
      (:predicates (free) (at ?x) (link ?x ?y) (seen ?x))
      (:action go :parameters (?x ?y) :precondition (and (free) (at ?x) (link ?x ?y))
        :effect (and (not (at ?x)) (at ?y) (oneof (and) (not (free)))))
      (:action rest :parameters () :precondition (not (free)) :effect (free))
      (:action look :parameters (?x) :precondition (and (free) (at ?x) (not (seen ?x)))
        :effect (seen ?x)))"""
    problem = """(define (problem k) (:domain keys) (:objects a b c)
      (:init (free) (at a) (link a b) (link b c) (link c a) (link b a)) (:goal (at c)))"""
    task = parse_task(domain, problem)
    imp = explore(task)
    assert len(imp.states) > 10
    for s, row in zip(imp.states.values(), imp.moves):
        assert [a for a, _ in row] == [a for a in task.actions if holds(a.precondition, s)]
