"""Disclosure policies as solver variables: the choice space, cuts, two optimisers (MODEL §4.4).

A :class:`Space` lists, for each event of ``disclosure_options``, the
(label, weight) pairs it may take.  A policy picks one label per listed
event; its weight is the sum of the picked weights.  The optimisers propose
the heaviest policy that obeys every :data:`Cut` added so far:

- :class:`MaxSatPolicies`: weighted MaxSAT with python-sat's RC2, one
  Boolean x[e, l] per option, ``exactly one`` per event as hard clauses,
  and a soft clause ¬x[e, l] of weight (best weight of e) − w(e, l) per
  option below the best, so the cost is the weight lost; cuts are hard
  clauses (RC2 numbers its own variables after the formula's, so each call
  builds a fresh RC2 from the grown formula rather than adding clauses
  with new auxiliary variables to a used one);
- :class:`CpSatPolicies`: OR-Tools CP-SAT, the same variables with
  ``AddExactlyOne`` and the objective maximise Σ w·x; the model grows by
  the cuts and is solved afresh each time, under the deadline.

A cut is a disjunction of :class:`Term`\\ s: ``Term("pick", e, l)`` (e takes
l), ``Term("same", e, f)`` (e and f take one label), each possibly negated.
Which cuts are sound is the driver's business
(:mod:`synth.synthesis.disclosure`, ``encodings/disclosure.md``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from synth.deadline import NO_DEADLINE, Deadline
from typing import Mapping

__all__ = ["Space", "Term", "Cut", "Proposal", "MaxSatPolicies", "CpSatPolicies", "ENGINES",
           "optimiser"]

#: The optimisers by name (the first is the default).
ENGINES = ("maxsat", "cpsat")


@dataclass(frozen=True)
class Space:
    """The choices: ``options`` is a tuple of (event, ((label, weight), ...)), sorted by event.

    Examples
    --------
    >>> s = Space.of({"go": (("go", 1), ("act", 0)), "occ": (("occ", 3),)})
    >>> s.events, s.best_weight, s.weight({"go": "act", "occ": "occ"})
    (('go', 'occ'), 4, 3)
    """

    options: tuple[tuple[str, tuple[tuple[str, int], ...]], ...]

    @classmethod
    def of(cls, options: Mapping[str, tuple[tuple[str, int], ...]]) -> "Space":
        return cls(tuple((e, tuple(opts)) for e, opts in sorted(options.items())))

    @property
    def events(self) -> tuple[str, ...]:
        return tuple(e for e, _ in self.options)

    def labels(self, event: str) -> tuple[str, ...]:
        return tuple(label for label, _ in dict(self.options)[event])

    @property
    def best_weight(self) -> int:
        """The weight of the heaviest policy, cuts aside: an upper bound on every answer."""
        return sum(max(w for _, w in opts) for _, opts in self.options)

    def weight(self, choice: Mapping[str, str]) -> int:
        """The total weight of ``choice`` (event → label)."""
        return sum(dict(opts)[choice[e]] for e, opts in self.options)


@dataclass(frozen=True)
class Term:
    """``pick``: event ``a`` takes label ``b``; ``same``: events ``a`` and ``b`` take one
    label; ``positive`` False negates it."""

    kind: str
    a: str
    b: str
    positive: bool = True


#: A cut: the disjunction of its terms (the empty cut rules out every policy).
Cut = tuple


@dataclass(frozen=True)
class Proposal:
    """An optimiser's answer: ``status`` ``optimal`` (``choice`` is a heaviest policy
    obeying the cuts, of weight ``weight``), ``none`` (no policy obeys them) or
    ``unknown`` (time limit; ``bound`` is an upper bound on the weight)."""

    status: str
    choice: Mapping[str, str] | None = None
    weight: int | None = None
    bound: int | None = None


class MaxSatPolicies:
    """Weighted MaxSAT over the choice variables, solved by RC2; cuts are hard clauses.

    Examples
    --------
    >>> s = Space.of({"a": (("a", 1), ("x", 0)), "b": (("b", 1), ("x", 0))})
    >>> m = MaxSatPolicies(s)
    >>> p = m.best()
    >>> p.status, dict(p.choice), p.weight
    ('optimal', {'a': 'a', 'b': 'b'}, 2)
    >>> m.add_cut((Term("same", "a", "b"),))          # a and b must share their label
    >>> p = m.best()
    >>> dict(p.choice), p.weight
    ({'a': 'x', 'b': 'x'}, 0)
    >>> m.add_cut((Term("pick", "a", "a"),))
    >>> m.best().status
    'none'
    >>> m.close()
    """

    def __init__(self, space: Space):
        from pysat.examples.rc2 import RC2
        from pysat.formula import WCNF

        self.space = space
        self._var: dict = {}
        self._aux: dict = {}
        self._top = 0
        self._dead = False
        wcnf = WCNF()
        for e, opts in space.options:
            lits = [self._x(e, label) for label, _ in opts]
            wcnf.append(lits)
            wcnf.extend([-a, -b] for i, a in enumerate(lits) for b in lits[i + 1:])
            best = max(w for _, w in opts)
            for label, w in opts:
                if w < best:
                    wcnf.append([-self._x(e, label)], weight=best - w)
        self._wcnf = wcnf
        self._rc2_class = RC2

    def _new(self) -> int:
        self._top += 1
        return self._top

    def _x(self, e: str, label: str) -> int:
        if (e, label) not in self._var:
            self._var[(e, label)] = self._new()
        return self._var[(e, label)]

    def _literals(self, term: Term) -> list[int]:
        """Literals whose disjunction implies ``term`` (with their defining clauses queued)."""
        if term.kind == "pick":
            x = self._x(term.a, term.b)
            return [x if term.positive else -x]
        common = sorted(set(self.space.labels(term.a)) & set(self.space.labels(term.b)))
        if term.positive:               # some common label taken by both
            out = []
            for label in common:
                key = ("both", term.a, term.b, label)
                if key not in self._aux:
                    y = self._aux[key] = self._new()
                    self._wcnf.extend([[-y, self._x(term.a, label)],
                                       [-y, self._x(term.b, label)]])
                out.append(self._aux[key])
            return out
        key = ("apart", term.a, term.b)
        if key not in self._aux:        # no common label taken by both
            y = self._aux[key] = self._new()
            self._wcnf.extend([-y, -self._x(term.a, label), -self._x(term.b, label)]
                              for label in common)
        return [self._aux[key]]

    def add_cut(self, cut: Cut) -> None:
        """Require the disjunction ``cut`` from now on."""
        clause = sorted({lit for term in cut for lit in self._literals(term)})
        if not clause:
            self._dead = True
        else:
            self._wcnf.append(clause)

    def best(self, deadline: Deadline = NO_DEADLINE) -> Proposal:
        """The heaviest policy obeying the cuts (RC2 has no time limit: the instance is small)."""
        if self._dead:
            return Proposal("none")
        with self._rc2_class(self._wcnf) as rc2:
            model = rc2.compute()
            cost = rc2.cost
        if model is None:
            return Proposal("none")
        true = {v for v in model if v > 0}
        choice = {e: label for (e, label), v in self._var.items() if v in true}
        weight = self.space.best_weight - cost
        return Proposal("optimal", choice, weight, weight)

    def heavier_cnf(self, weight: int) -> list[list[int]]:
        """CNF that is satisfiable iff some policy obeying the cuts weighs more than
        ``weight``: the hard clauses and "total penalty < best_weight − weight", the
        penalties as a cardinality constraint over copies of the penalised choices
        (``--certify`` refutes it with a checked DRAT proof)."""
        from pysat.card import CardEnc, EncType

        clauses = [list(c) for c in self._wcnf.hard]
        top = max([self._top] + [abs(l) for c in clauses for l in c])
        contradiction = [[top + 1], [-(top + 1)]]      # for a formula known to be unsat
        top += 1
        if self._dead:
            clauses.extend(contradiction)
        copies = []
        for clause, w in zip(self._wcnf.soft, self._wcnf.wght):
            (lit,) = clause                # [-x]: x costs w
            for _ in range(w):
                top += 1
                clauses.append([-top, -lit])
                clauses.append([top, lit])
                copies.append(top)
        room = self.space.best_weight - weight - 1
        if room < 0:
            clauses.extend(contradiction)
        elif copies:
            enc = CardEnc.atmost(lits=copies, bound=room, top_id=top, encoding=EncType.seqcounter)
            clauses.extend(enc.clauses)
        return clauses

    def close(self) -> None:
        pass


class CpSatPolicies:
    """CP-SAT over the choice variables, maximising the weight; cuts are Boolean constraints.

    Examples
    --------
    >>> s = Space.of({"a": (("a", 1), ("x", 0)), "b": (("b", 1), ("x", 0))})
    >>> m = CpSatPolicies(s)
    >>> m.add_cut((Term("same", "a", "b", positive=False), Term("pick", "a", "x")))
    >>> p = m.best()
    >>> dict(p.choice), p.weight
    ({'a': 'a', 'b': 'b'}, 2)
    >>> m.add_cut((Term("pick", "b", "b", positive=False),))
    >>> p = m.best()
    >>> dict(p.choice), p.weight
    ({'a': 'a', 'b': 'x'}, 1)
    """

    def __init__(self, space: Space):
        from ortools.sat.python import cp_model

        self.space = space
        self._cp = cp_model
        self._model = cp_model.CpModel()
        self._x = {(e, label): self._model.NewBoolVar(f"x[{e},{label}]")
                   for e, opts in space.options for label, _ in opts}
        self._aux: dict = {}
        for e, opts in space.options:
            self._model.AddExactlyOne(self._x[(e, label)] for label, _ in opts)
        self._model.Maximize(sum(w * self._x[(e, label)]
                                 for e, opts in space.options for label, w in opts))
        self._dead = False

    def _literal(self, term: Term):
        if term.kind == "pick":
            x = self._x[(term.a, term.b)]
            return x if term.positive else x.Not()
        key = (term.a, term.b)
        if key not in self._aux:
            common = sorted(set(self.space.labels(term.a)) & set(self.space.labels(term.b)))
            same = self._model.NewBoolVar(f"same[{term.a},{term.b}]")
            both = []
            for label in common:
                y = self._model.NewBoolVar(f"both[{term.a},{term.b},{label}]")
                self._model.AddBoolAnd([self._x[(term.a, label)], self._x[(term.b, label)]]
                                       ).OnlyEnforceIf(y)
                self._model.AddBoolOr([self._x[(term.a, label)].Not(),
                                       self._x[(term.b, label)].Not()]).OnlyEnforceIf(y.Not())
                both.append(y)
            self._model.AddMaxEquality(same, both) if both else self._model.Add(same == 0)
            self._aux[key] = same
        same = self._aux[key]
        return same if term.positive else same.Not()

    def add_cut(self, cut: Cut) -> None:
        """Require the disjunction ``cut`` from now on."""
        if not cut:
            self._dead = True
            return
        self._model.AddBoolOr([self._literal(t) for t in cut])

    def best(self, deadline: Deadline = NO_DEADLINE) -> Proposal:
        """The heaviest policy obeying the cuts; ``unknown`` with a bound past ``deadline``."""
        if self._dead:
            return Proposal("none")
        deadline = Deadline.of(deadline)
        if deadline.expired():
            return Proposal("unknown", bound=self.space.best_weight)
        cp = self._cp
        solver = cp.CpSolver()
        solver.parameters.num_workers = 1
        if deadline.limited:
            solver.parameters.max_time_in_seconds = max(deadline.remaining(), 0.001)
        status = solver.Solve(self._model)
        if status == cp.OPTIMAL:
            choice = {e: label for (e, label), x in self._x.items() if solver.Value(x)}
            weight = int(round(solver.ObjectiveValue()))
            return Proposal("optimal", choice, weight, weight)
        if status == cp.INFEASIBLE:
            return Proposal("none")
        bound = solver.BestObjectiveBound()     # a stop before any solution reports 0
        return Proposal("unknown", bound=int(math.floor(bound + 1e-9))
                        if status == cp.FEASIBLE and math.isfinite(bound)
                        else self.space.best_weight)

    def close(self) -> None:
        pass


def optimiser(engine: str, space: Space):
    """The optimiser called ``engine`` (one of :data:`ENGINES`) over ``space``."""
    from synth.errors import InputError
    if engine == "maxsat":
        return MaxSatPolicies(space)
    if engine == "cpsat":
        return CpSatPolicies(space)
    raise InputError(f"unknown engine; choose one of {', '.join(ENGINES)}", key="--engine",
                     value=engine)
