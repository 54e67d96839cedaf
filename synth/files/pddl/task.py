"""A PDDL domain and problem, read, checked and grounded (input of MODEL §1–§2).

The files are parsed by the ``pddl`` package; this module checks what that
package lets through (undeclared predicates, wrong arities, unbound
variables, unknown objects and types, a problem for another domain) and
refuses what synth cannot model (numeric fluents, derived predicates,
durative actions, …), always with an :class:`~synth.errors.InputError` that
names the file, the place (``action move``, ``init``, ``goal``) and the
offending value.

Grounding binds each action schema's parameters to the tuples of objects
of the right types and compiles precondition, effect and goal into ground
formulas over *fluent* atoms (atoms of predicates that some effect
changes): static atoms are decided at once from the initial state, so a
ground action whose precondition is statically false is dropped.  The
tuples are extended one parameter at a time, and a static literal or
equality of the precondition's top conjunction is tested as soon as its
parameters are bound, so the bindings it rules out are never made (a
4-parameter move over a 20 × 20 grid tries hundreds, not 160 000).
Quantifiers are expanded over the objects, ``imply`` is rewritten, ``=``
compares object names.

Ground formulas are ``True``, ``False``, ``("atom", atom)``,
``("not", f)``, ``("and", (f, …))`` and ``("or", (f, …))``.  Ground effects
are ``("add", atom)``, ``("del", atom)``, ``("and", (e, …))``,
``("oneof", (e, …))`` and ``("when", formula, e)``.  An atom is a tuple of
lowercased names ``(predicate, arg, …)``.

What a ground formula or effect means in a state (:func:`holds`,
:func:`outcomes`, :func:`successor`, :func:`as_literals`) is
:mod:`synth.files.pddl.semantics`'s; they are importable from here too.

Functions
---------
load_task, parse_task, holds, as_literals, outcomes, successor

Classes
-------
Task, GroundAction

>>> domain = '''(define (domain d) (:requirements :non-deterministic)
...   (:predicates (p) (q))
...   (:action flip :parameters () :precondition (not (p))
...    :effect (oneof (p) (and (p) (q)))))'''
>>> problem = "(define (problem x) (:domain d) (:init) (:goal (q)))"
>>> task = parse_task(domain, problem)
>>> [a.event for a in task.actions], sorted(task.initial)
(['flip'], [])
>>> [sorted(successor(frozenset(), o)) for o in outcomes(task.actions[0].effect, frozenset())]
[[('p',)], [('p',), ('q',)]]
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from functools import lru_cache
from itertools import product
from pathlib import Path
from typing import Iterable, Mapping, Sequence

import lark
from lark import Lark
from pddl.exceptions import PDDLError, PDDLMissingRequirementError
from pddl.logic.base import And, ExistsCondition, ForallCondition, Imply, Not, OneOf, Or
from pddl.logic.effects import Forall, When
from pddl.logic.functions import FunctionExpression
from pddl.logic.predicates import EqualTo, Predicate
from pddl.logic.terms import Variable
from pddl.parser import GRAMMAR_FILE, PARSERS_DIRECTORY
from pddl.parser.domain import DomainTransformer
from pddl.parser.problem import ProblemTransformer
from pddl.requirements import _extend_domain_requirements

from synth.errors import InputError
from synth.files.pddl.names import term_text
from synth.files.pddl.semantics import TooManyOutcomes, as_literals, holds, outcomes, successor
from synth.files.pddl.templates import (NOTHING, compile_effect, compile_formula, effects, junction,
                                        negation)

__all__ = ["Task", "GroundAction", "Atom", "load_task", "parse_task", "holds", "as_literals",
           "outcomes",
           "successor", "TooManyOutcomes", "MAX_GROUNDINGS"]

Atom = tuple[str, ...]

#: How many parameter bindings grounding tries, over all action schemas, at most.
MAX_GROUNDINGS = 1_000_000

#: Past MAX_GROUNDINGS bindings, how many partial bindings (times MAX_GROUNDINGS) the
#: search through the static literals may look at to find that fewer remain.
_SEARCH_BUDGET = 4

# Features the ``pddl`` grammar has no rule for: found by a scan of the text
# so that the message can say which feature it is.
_UNSUPPORTED_TEXT = (
    (re.compile(r"\(\s*:durative-action\b"), "durative actions (:durative-action)"),
    (re.compile(r":durative-actions\b|:duration-inequalities\b|:continuous-effects\b"
                r"|:timed-initial-literals\b"), "temporal PDDL requirements"),
    (re.compile(r"\(\s*:(?:process|event)\b"), "PDDL+ processes and events"),
    (re.compile(r":constraints\b"), "constraints (:constraints)"),
    (re.compile(r"\(\s*preference\b|:preferences\b"), "preferences"),
    (re.compile(r":probabilistic-effects\b|\(\s*probabilistic\b"),
     "probabilistic effects (PPDDL)"),
)
_SUPPORTED = ("STRIPS and ADL with non-deterministic effects: :strips, :typing, "
              ":negative-preconditions, :disjunctive-preconditions, :equality, "
              ":existential-preconditions, :universal-preconditions, "
              ":conditional-effects, :non-deterministic (oneof)")


@dataclass(frozen=True)
class GroundAction:
    """A ground action: ``term`` = ``(schema, arg, …)``, with ground precondition and effect."""

    term: Atom
    precondition: object
    effect: object

    @property
    def event(self) -> str:
        """The action's event name in the world: ``move(hall,kitchen)``."""
        return term_text(self.term)


@dataclass(frozen=True)
class Task:
    """A grounded PDDL task.

    ``initial`` holds the fluent atoms true at the start; ``actions`` the
    ground actions whose precondition is not statically false, sorted by
    event name; ``goal`` the ground goal formula; ``fluents`` the predicates
    some effect changes; ``atoms`` the fluent atoms that can ever hold
    (initially true or added by some ground action); ``schemas`` the action
    schema names.
    """

    domain: str
    problem: str
    initial: frozenset
    actions: tuple[GroundAction, ...]
    goal: object
    fluents: frozenset[str]
    atoms: frozenset
    schemas: frozenset[str]
    domain_file: str | None = None
    problem_file: str | None = None


# ------------------------------------------------------------------ parsing

@lru_cache(maxsize=None)
def _lark(kind: str):
    """The ``pddl`` package's LALR parser for ``kind`` (its grammar), built once (it takes ~0.5 s)."""
    return Lark(GRAMMAR_FILE.read_text(), parser="lalr", import_paths=[PARSERS_DIRECTORY],
                start=kind)


def _transformer(kind: str, requirements: frozenset = frozenset()):
    """A fresh ``pddl`` domain or problem transformer, with two fixes of pddl 0.5.1.

    - An action without ``:precondition`` or without ``:effect`` (both are
      optional in PDDL) fails with a TypeError: the grammar's optional
      parts come through as ``None`` placeholders.  The domain transformer
      drops them and gives a missing part the empty ``(and)``.
    - A problem's goal is checked against no requirements at all, so
      ``or``, ``imply``, ``exists``, ``forall`` and ``=`` in a goal always
      fail.  In PDDL a problem has the requirements of its domain
      (``requirements``) and its own; the problem transformer is given both.
      It also lacks the rules for the variables of a quantifier; they are
      the domain transformer's.
    """
    if kind == "domain":
        class _Domain(DomainTransformer):
            def action_def(self, args):
                body = args[5]
                parts = [c for c in body.children if c is not None]
                for keyword in (":precondition", ":effect"):
                    if keyword not in parts:
                        parts += [keyword, And()]
                body.children = parts
                return super().action_def(args)
        return _Domain()

    class _Problem(ProblemTransformer):
        def __init__(self):
            super().__init__()
            self._domain_transformer._extended_requirements = \
                _extend_domain_requirements(requirements)

        def requirements(self, args):
            result = super().requirements(args)
            self._domain_transformer._extended_requirements |= \
                _extend_domain_requirements(result[1])
            return result

        def typed_list_variable(self, args):
            return self._domain_transformer.typed_list_variable(args)

        def type_def(self, args):
            return self._domain_transformer.type_def(args)
    return _Problem()


def _read(path: str | Path, what: str) -> str:
    name = str(path)
    try:
        return Path(path).read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InputError(f"no such {what} file", file=name) from None
    except IsADirectoryError:
        raise InputError(f"is a directory, not a {what} file", file=name) from None
    except UnicodeDecodeError as err:
        raise InputError(f"not UTF-8 text ({err.reason} at byte {err.start})", file=name) from None
    except OSError as err:
        raise InputError(f"cannot read the file: {err.strerror or err}", file=name) from None


def _line_of(text: str, index: int) -> int:
    return text.count("\n", 0, index) + 1


def _without_comments(text: str) -> str:
    """``text`` lowercased with ``;`` comments blanked out (offsets kept)."""
    return re.sub(r";[^\n]*", lambda m: " " * len(m.group()), text).lower()


def _parse(text: str, kind: str, file: str | None, requirements: frozenset = frozenset()):
    """The ``pddl`` package's Domain or Problem for ``text``; InputErrors otherwise.

    ``requirements``: those of the domain, for a problem.
    """
    plain = _without_comments(text)
    for pattern, feature in _UNSUPPORTED_TEXT:
        m = pattern.search(plain)
        if m:
            raise InputError(f"unsupported PDDL feature: {feature}, at line "
                             f"{_line_of(text, m.start())}; synth reads {_SUPPORTED}",
                             file=file, value=m.group().strip("( \t\n"))
    if plain.lstrip().startswith(("{", "[")):
        raise InputError(f"this is a JSON file, but a PDDL {kind} file is expected here "
                         f"('(define ({kind} ...'); synth's own JSON files (problems, "
                         f"p-graphs) need no import", file=file, value=plain.lstrip()[:1])
    other = "problem" if kind == "domain" else "domain"
    m = re.match(r"\s*\(\s*define\s*\(\s*(domain|problem)\b", plain)
    if m and m.group(1) == other:
        raise InputError(f"this is a PDDL {other} file, not a {kind} file (are DOMAIN and "
                         f"PROBLEM swapped?)", file=file)
    try:
        tree = _lark(kind).parse(text)
    except lark.exceptions.UnexpectedInput as err:
        raise InputError(_syntax_message(err, kind), file=file) from None
    try:
        try:
            return _transformer(kind, requirements).transform(tree)
        except lark.exceptions.VisitError as err:
            raise err.orig_exc from None
    except PDDLMissingRequirementError as err:
        req = re.search(r":[\w-]+", str(err))
        raise InputError(f"the {kind} uses a feature whose requirement is not declared: add "
                         f"{req.group() if req else 'it'} to (:requirements …)", file=file,
                         value=req.group() if req else str(err)) from None
    except (PDDLError, lark.exceptions.LarkError) as err:
        raise InputError(f"invalid PDDL {kind}: {_one_line(str(err))}", file=file) from None
    except (TypeError, ValueError, KeyError, AttributeError, AssertionError, IndexError,
            NotImplementedError) as err:
        # the package's transformer fails this way on some malformed input
        raise InputError(f"the PDDL parser could not read this {kind} "
                         f"({type(err).__name__}: {_one_line(str(err))})", file=file) from None



def _one_line(text: str) -> str:
    return " ".join(text.split())


def _syntax_message(err, kind: str) -> str:
    head = f"PDDL syntax error in the {kind} at line {err.line}, column {err.column}"
    if isinstance(err, lark.exceptions.UnexpectedToken):
        got = "the end of the file" if err.token.type == "$END" else repr(str(err.token))
        names = ", ".join(_TOKEN_TEXT.get(t, t.lower()) for t in sorted(err.expected))
        return f"{head}: unexpected {got} (expected {names})"
    if isinstance(err, lark.exceptions.UnexpectedCharacters):
        return f"{head}: unexpected character {err.char!r}"
    return head


_TOKEN_TEXT = {"LPAR": "'('", "RPAR": "')'", "NAME": "a name", "QMARK": "'?'",
               "<END-OF-FILE>": "the end of the file", "TYPE_SEP": "'-'"}


# ---------------------------------------------------------------- grounding

class _Grounder:
    """Checks a parsed domain and problem and grounds them (one use)."""

    def __init__(self, domain, problem, domain_file: str | None, problem_file: str | None,
                 max_groundings: int):
        self.domain, self.problem = domain, problem
        self.dfile, self.pfile = domain_file, problem_file
        self.max_groundings = max_groundings
        self._unsupported_features()
        dname, pdname = str(domain.name).lower(), str(problem.domain_name).lower()
        if dname != pdname:
            raise InputError(f"the problem is for domain '{pdname}' but the domain file "
                             f"defines domain '{dname}'", file=problem_file, key="domain",
                             value=pdname)
        self.parents = {str(t).lower(): (str(p).lower() if p is not None else None)
                        for t, p in domain.types.items()}
        self.predicates = {str(p.name).lower(): p.arity for p in domain.predicates}
        self.objects: dict[str, str] = {}
        for c in domain.constants:
            self.objects[str(c.name).lower()] = self._type_of(c, domain_file, "constants")
        for o in problem.objects:
            name, typ = str(o.name).lower(), self._type_of(o, problem_file, "objects")
            if self.objects.get(name, typ) != typ:
                raise InputError(f"object is declared with type '{typ}' here and as a constant "
                                 f"of type '{self.objects[name]}' in the domain",
                                 file=problem_file, key="objects", value=name)
            self.objects[name] = typ
        self._typed: dict[tuple, list[str]] = {}
        self.fluents = frozenset(self._effect_predicates())
        self.static: set[Atom] = set()
        self.initial: set[Atom] = set()
        self._where = (problem_file, "init")
        for lit in problem.init:
            self._init_literal(lit)

    # -- checks
    def _unsupported_features(self) -> None:
        d, p = self.domain, self.problem
        if d.derived_predicates:
            raise InputError("unsupported PDDL feature: derived predicates (:derived)",
                             file=self.dfile, value=str(next(iter(d.derived_predicates)).predicate.name))
        if d.functions:
            raise InputError("unsupported PDDL feature: numeric fluents and action costs "
                             "(:functions); synth worlds have no numbers", file=self.dfile,
                             value=str(next(iter(d.functions)).name))
        if p.metric is not None:
            raise InputError("unsupported PDDL feature: metrics (:metric); synth worlds have no "
                             "numbers", file=self.pfile, key="metric")

    def _type_of(self, obj, file, key) -> str:
        tags = sorted(str(t).lower() for t in obj.type_tags)
        typ = tags[0] if tags else "object"
        if typ != "object" and typ not in self.domain_types:
            raise InputError(f"type '{typ}' of object '{str(obj.name).lower()}' is not declared "
                             f"in the domain's (:types …)", file=file, key=key, value=typ)
        return typ

    @property
    def domain_types(self) -> set[str]:
        return set(self.parents) | {p for p in self.parents.values() if p is not None}

    def _effect_predicates(self) -> Iterable[str]:
        stack = [a.effect for a in self.domain.actions if a.effect is not None]
        while stack:
            e = stack.pop()
            if isinstance(e, Predicate):
                yield str(e.name).lower()
            elif isinstance(e, Not):
                stack.append(e.argument)
            elif isinstance(e, (And, OneOf)):
                stack.extend(e.operands)
            elif isinstance(e, (When, Forall)):
                stack.append(e.effect)

    def _init_literal(self, lit) -> None:
        if isinstance(lit, Not):            # closed world: a negative literal adds nothing
            lit = lit.argument
            positive = False
        else:
            positive = True
        if not isinstance(lit, Predicate):
            raise InputError("unsupported PDDL feature in the initial state: only atoms "
                             "(numeric fluents are not supported)", file=self.pfile,
                             key="init", value=str(lit))
        atom = self._atom(lit, {})
        if positive:
            (self.initial if atom[0] in self.fluents else self.static).add(atom)

    def _fail(self, message: str, value: object = InputError._UNSET):
        file, key = self._where
        raise InputError(message, file=file, key=key, value=value)

    def _atom(self, pred, binding: Mapping[str, str]) -> Atom:
        name = str(pred.name).lower()
        if name not in self.predicates:
            self._fail("predicate is not declared in the domain's (:predicates …)", name)
        args = tuple(self._term(t, binding) for t in pred.terms)
        if len(args) != self.predicates[name]:
            self._fail(f"predicate '{name}' takes {self.predicates[name]} argument(s), "
                       f"not {len(args)}", str(pred))
        return (name, *args)

    def _term(self, term, binding: Mapping[str, str]) -> str:
        name = str(term.name).lower()
        if isinstance(term, Variable):
            if name not in binding:
                self._fail("variable is neither a parameter nor bound by a quantifier",
                           f"?{name}")
            return binding[name]
        if name not in self.objects:
            self._fail("not an object of the problem nor a constant of the domain", name)
        return name

    # -- typed objects
    def _is_a(self, typ: str, wanted: str) -> bool:
        # the pddl package refuses cyclic hierarchies and parameters typed "object"
        while typ is not None:
            if typ == wanted:
                return True
            typ = self.parents.get(typ)
        return False

    def objects_of(self, type_tags) -> list[str]:
        tags = tuple(sorted(str(t).lower() for t in type_tags))
        if tags not in self._typed:
            self._typed[tags] = sorted(o for o, t in self.objects.items()
                                       if not tags or any(self._is_a(t, w) for w in tags))
        return self._typed[tags]

    def _bindings(self, variables, binding: Mapping[str, str]) -> Iterable[dict[str, str]]:
        names = [str(v.name).lower() for v in variables]
        for values in product(*(self.objects_of(v.type_tags) for v in variables)):
            yield {**binding, **dict(zip(names, values))}

    # -- formulas and effects
    def formula(self, f, binding: Mapping[str, str]) -> object:
        if f is None:
            return True
        if isinstance(f, Predicate):
            atom = self._atom(f, binding)
            if atom[0] in self.fluents:
                return ("atom", atom)
            return atom in self.static
        if isinstance(f, EqualTo):
            return self._term(f.left, binding) == self._term(f.right, binding)
        if isinstance(f, Not):
            return negation(self.formula(f.argument, binding))
        if isinstance(f, And):
            return junction("and", (self.formula(g, binding) for g in f.operands))
        if isinstance(f, Or):
            return junction("or", (self.formula(g, binding) for g in f.operands))
        if isinstance(f, Imply):
            left, right = f.operands
            return junction("or", (negation(self.formula(left, binding)),
                                    self.formula(right, binding)))
        if isinstance(f, (ExistsCondition, ForallCondition)):
            kind = "or" if isinstance(f, ExistsCondition) else "and"
            return junction(kind, (self.formula(f.condition, b)
                                    for b in self._bindings(sorted(f.variables, key=str), binding)))
        if isinstance(f, FunctionExpression):
            self._fail("unsupported PDDL feature: numeric conditions", str(f))
        self._fail(f"unsupported PDDL condition ({type(f).__name__})", str(f))

    def effect(self, e, binding: Mapping[str, str]) -> object:
        if e is None:
            return NOTHING
        if isinstance(e, Predicate):
            return ("add", self._atom(e, binding))
        if isinstance(e, Not) and isinstance(e.argument, Predicate):
            return ("del", self._atom(e.argument, binding))
        if isinstance(e, And):
            return effects("and", (self.effect(x, binding) for x in e.operands))
        if isinstance(e, OneOf):
            return ("oneof", tuple(self.effect(x, binding) for x in e.operands))
        if isinstance(e, When):
            cond = self.formula(e.condition, binding)
            if cond is False:
                return NOTHING
            eff = self.effect(e.effect, binding)
            return eff if cond is True else ("when", cond, eff)
        if isinstance(e, Forall):
            return effects("and", (self.effect(e.effect, b)
                                    for b in self._bindings(sorted(e.variables, key=str), binding)))
        if isinstance(e, FunctionExpression):
            self._fail("unsupported PDDL feature: numeric effects", str(e))
        self._fail(f"unsupported PDDL effect ({type(e).__name__})", str(e))

    # -- bindings
    def _static_literals(self, schema) -> list[tuple]:
        """The precondition's conjuncts that are static literals or (in)equalities of the
        parameters and constants: ``(depth, positive, predicate or "=", terms)``, ``depth``
        the position of the last parameter they need (terms: ``(True, index)`` for a
        parameter, ``(False, name)`` for a constant).  Anything this cannot read
        exactly (an undeclared predicate, a wrong arity, another variable) is left to
        :meth:`formula`."""
        params = [str(p.name).lower() for p in schema.parameters]
        todo, out = [schema.precondition], []
        while todo:
            f = todo.pop()
            if isinstance(f, And):
                todo.extend(f.operands)
                continue
            positive = not isinstance(f, Not)
            g = f if positive else f.argument
            if isinstance(g, EqualTo):
                name, terms = "=", (g.left, g.right)
            elif isinstance(g, Predicate):
                name, terms = str(g.name).lower(), tuple(g.terms)
                if name in self.fluents or self.predicates.get(name) != len(terms):
                    continue
            else:
                continue
            read = []
            for t in terms:
                t_name = str(t.name).lower()
                if isinstance(t, Variable) and t_name in params:
                    read.append((True, params.index(t_name)))
                elif not isinstance(t, Variable) and t_name in self.objects:
                    read.append((False, t_name))
                else:
                    break
            else:
                depth = max((i for var, i in read if var), default=-1)
                if depth >= 0:
                    out.append((depth, positive, name, tuple(read)))
        return out

    def _candidates(self, schema, budget: list | None) -> list[tuple] | None:
        """The parameter bindings of ``schema`` (value tuples, in ``product`` order) that
        its static literals do not rule out; only those can have a precondition that is
        not statically false.  Bindings are extended one parameter at a time and each
        static literal is tested as soon as its parameters are bound.  ``budget``
        (``[n]``): give up (None) once n partial bindings in all have been looked at."""
        domains = [self.objects_of(p.type_tags) for p in schema.parameters]
        checks: list[list] = [[] for _ in domains]
        values: list = [None] * len(domains)   # depth → (key terms, {key: values}) or None
        for depth, positive, name, terms in self._static_literals(schema):
            checks[depth].append((positive, name, terms))
            if positive and name != "=" and values[depth] is None:
                values[depth] = self._values_index(name, terms, depth, domains[depth])
        static = self.static
        out: list[tuple] = []
        prefix: list[str] = []

        def ok(tests) -> bool:
            for positive, name, terms in tests:
                args = tuple(prefix[x] if var else x for var, x in terms)
                holds = args[0] == args[1] if name == "=" else (name, *args) in static
                if holds != positive:
                    return False
            return True

        def extend(k: int) -> bool:
            if k == len(domains):
                out.append(tuple(prefix))
                return True
            if values[k] is None:
                here = domains[k]
            else:                   # the values a static atom allows, given the prefix
                key_terms, index = values[k]
                here = index.get(tuple(prefix[x] if var else x for var, x in key_terms), ())
            if budget is not None:
                budget[0] -= len(here)
                if budget[0] < 0:
                    return False
            for value in here:
                prefix.append(value)
                if ok(checks[k]) and not extend(k + 1):
                    return False
                prefix.pop()
            return True
        return out if extend(0) else None

    def _values_index(self, name: str, terms: tuple, depth: int, domain: list) -> tuple:
        """For a static literal ``name(terms)`` whose last parameter is ``depth``: (the
        terms that make its key, key → the values of parameter ``depth`` in the static
        atoms of ``name`` with that key, in ``domain`` order).  Only a superset of the
        values that pass the literal (a parameter used twice is tested by ``ok``)."""
        at = next(j for j, (var, x) in enumerate(terms) if var and x == depth)
        keys = [j for j, (var, x) in enumerate(terms) if not (var and x == depth)]
        rank = {v: i for i, v in enumerate(domain)}
        index: dict = {}
        for atom in self._static_of(name):
            args = atom[1:]
            if args[at] in rank:
                index.setdefault(tuple(args[j] for j in keys), set()).add(args[at])
        return (tuple(terms[j] for j in keys),
                {k: sorted(vs, key=rank.__getitem__) for k, vs in index.items()})

    def _static_of(self, name: str) -> list:
        if not hasattr(self, "_static_by_name"):
            self._static_by_name: dict = {}
            for atom in self.static:
                self._static_by_name.setdefault(atom[0], []).append(atom)
        return self._static_by_name.get(name, [])

    def _known(self) -> tuple:
        """What :mod:`~synth.files.pddl.templates` compiles against."""
        return self.predicates, self.objects, self.fluents, self.static

    # -- the task
    def ground(self) -> Task:
        self._where = (self.pfile, "goal")
        goal = self.formula(self.problem.goal, {})
        actions: list[GroundAction] = []
        schemas = sorted(self.domain.actions, key=lambda a: str(a.name).lower())
        sizes = {str(a.name).lower(): _count(self.objects_of(v.type_tags) for v in a.parameters)
                 for a in schemas}
        tries = {}
        if sum(sizes.values()) > self.max_groundings:
            # the static literals may leave few: count those, looking at a bounded number
            budget = [_SEARCH_BUDGET * self.max_groundings]
            for a in schemas:
                found = self._candidates(a, budget)
                if found is None:
                    tries = {}
                    break
                tries[str(a.name).lower()] = found
            sizes = {k: len(v) for k, v in tries.items()} or sizes
        if sum(sizes.values()) > self.max_groundings:
            worst = max(sizes, key=sizes.get)
            raise InputError(f"grounding needs {sum(sizes.values())} parameter bindings, more "
                             f"than the {self.max_groundings} synth tries (action '{worst}' alone "
                             f"has {sizes[worst]}); use fewer objects or typed parameters",
                             file=self.dfile, key=f"action {worst}", value=sizes[worst])
        for schema in schemas:
            name = str(schema.name).lower()
            self._where = (self.dfile, f"action {name}")
            params = [str(p.name).lower() for p in schema.parameters]
            domains = [self.objects_of(p.type_tags) for p in schema.parameters]
            if all(domains):        # the first binding's errors, as if none were pruned
                self.formula(schema.precondition, dict(zip(params, (d[0] for d in domains))))
            found = tries.get(name)
            compiled = (compile_formula(schema.precondition, params, *self._known()),
                        compile_effect(schema.effect, params, *self._known()))
            if None in compiled:    # walk the formulas for each binding
                compiled = (lambda v: self.formula(schema.precondition, dict(zip(params, v))),
                            lambda v: self.effect(schema.effect, dict(zip(params, v))))
            precondition, effect = compiled
            for values in (found if found is not None else self._candidates(schema, None)):
                pre = precondition(values)
                if pre is False:
                    continue
                actions.append(GroundAction((name, *values), pre, effect(values)))
        actions.sort(key=lambda a: a.event)
        atoms = set(self.initial)
        for a in actions:
            atoms.update(_added(a.effect))
        return Task(domain=str(self.domain.name).lower(), problem=str(self.problem.name).lower(),
                    initial=frozenset(self.initial), actions=tuple(actions), goal=goal,
                    fluents=self.fluents, atoms=frozenset(atoms),
                    schemas=frozenset(str(a.name).lower() for a in schemas),
                    domain_file=self.dfile, problem_file=self.pfile)


def _count(sizes: Iterable[Sequence]) -> int:
    n = 1
    for s in sizes:
        n *= len(s)
    return n


def _added(effect) -> Iterable[Atom]:
    kind = effect[0]
    if kind == "add":
        yield effect[1]
    elif kind == "when":
        yield from _added(effect[2])
    elif kind in ("and", "oneof"):
        for part in effect[1]:
            yield from _added(part)


def parse_task(domain_text: str, problem_text: str, *, domain_file: str | None = None,
               problem_file: str | None = None, max_groundings: int = MAX_GROUNDINGS) -> Task:
    """The grounded task of a PDDL domain and problem given as text.

    Parameters
    ----------
    domain_text, problem_text : str
        PDDL source.
    domain_file, problem_file : str, optional
        Names used in error messages.
    max_groundings : int
        Refuse to try more parameter bindings than this, over all schemas.

    Returns
    -------
    Task

    Raises
    ------
    InputError
        A syntax error (with line and column), an undeclared predicate or
        type, a wrong arity, an unbound variable, an unknown object, a
        problem for another domain, a missing requirement, an unsupported
        feature (named), or too many bindings.

    Examples
    --------
    >>> parse_task("(define (domain d) (:predicates (p)))",
    ...            "(define (problem x) (:domain e) (:init) (:goal (p)))",
    ...            problem_file="x.pddl")
    Traceback (most recent call last):
    ...
    synth.errors.InputError: x.pddl: domain: the problem is for domain 'e' but the domain file defines domain 'd' (got 'e')
    """
    domain = _parse(domain_text, "domain", domain_file)
    problem = _parse(problem_text, "problem", problem_file, frozenset(domain.requirements))
    return _Grounder(domain, problem, domain_file, problem_file, max_groundings).ground()


def load_task(domain_file: str | Path, problem_file: str | Path, *,
              max_groundings: int = MAX_GROUNDINGS) -> Task:
    """The grounded task of the PDDL files ``domain_file`` and ``problem_file``.

    See :func:`parse_task`; a missing or unreadable file is an InputError too.
    """
    return parse_task(_read(domain_file, "domain"), _read(problem_file, "problem"),
                      domain_file=str(domain_file), problem_file=str(problem_file),
                      max_groundings=max_groundings)
