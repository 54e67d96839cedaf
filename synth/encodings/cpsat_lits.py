"""The ``cpsat`` encoding's literal plumbing: Boolean gates over CP-SAT literals and one
solve under a deadline (``encodings/cpsat.md``; what :mod:`synth.encodings.cnf` is for
``sat``).

:class:`Lits` is the :class:`synth.encodings.gates.Gates` of
:class:`synth.encodings.cpsat.CpSatEncoding`, ``CpSatReachedSets`` and the exact
disclosure model (:mod:`synth.encodings.policy_model`), which also solves with
:func:`solve_cp`.

Classes
-------
Lits

Functions
---------
solve_cp
"""

from __future__ import annotations

from ortools.sat.python import cp_model

from synth.deadline import Deadline
from synth.encodings.gates import PythonConstants, decided
from synth.encodings.instance import Clock

__all__ = ["Lits", "solve_cp", "SEED"]

#: A fixed seed: runs repeat exactly.
SEED = 0


class Lits(PythonConstants):
    """Boolean gates over CP-SAT literals; Python ``True``/``False`` are constants."""

    def __init__(self, model: cp_model.CpModel, clock: Clock | None = None):
        self.m = model
        self.clock = clock or Clock(None, "")

    def new(self):
        self.clock.tick()
        return self.m.new_bool_var("")

    @staticmethod
    def neg(x):
        return (not x) if isinstance(x, bool) else ~x

    def or_(self, lits):
        lits, known = decided(lits, False)
        if known is not None:
            return known
        g = self.new()
        self.m.add_bool_or(lits).only_enforce_if(g)
        for x in lits:
            self.m.add_implication(x, g)
        return g

    def and_(self, lits):
        lits, known = decided(lits, True)
        if known is not None:
            return known
        g = self.new()
        self.m.add_bool_and(lits).only_enforce_if(g)
        self.m.add_bool_or([self.neg(x) for x in lits]).only_enforce_if(~g)
        return g

    def iff(self, a, b):
        if isinstance(a, bool):
            return b if a else self.neg(b)
        if isinstance(b, bool):
            return a if b else self.neg(a)
        g = self.new()
        self.m.add(a == b).only_enforce_if(g)
        self.m.add(a != b).only_enforce_if(~g)
        return g

    def or_of_ands(self, pairs):
        """A literal ⇔ ∨ (q ∧ b) over ``pairs`` (q a literal or True, b a literal): the
        clauses q ∧ b → g, and g → ∨ p with p → q ∧ b."""
        m = self.m
        if len(pairs) == 1 and pairs[0][0] is True:
            return pairs[0][1]
        g = m.new_bool_var("")
        support = []
        for q, b in pairs:
            if q is True:
                m.add_implication(b, g)
                support.append(b)
                continue
            m.add_bool_or([~q, ~b, g])
            p = m.new_bool_var("")
            m.add_bool_and([q, b]).only_enforce_if(p)
            support.append(p)
        m.add_bool_or(support).only_enforce_if(g)
        return g

    def clause(self, lits) -> None:
        lits = [x for x in lits if x is not False]
        if not any(x is True for x in lits):
            self.m.add_bool_or(lits)        # empty: infeasible

    def at_least(self, lits, k: int):
        return self.count(lits, k, "ge")

    def count(self, lits, k: int, kind: str):
        """A literal true iff |{true lits}| ≥ k (``ge``), ≤ k (``le``) or = k (``eq``)."""
        fixed = sum(1 for x in lits if x is True)
        var = [x for x in lits if not isinstance(x, bool)]
        k -= fixed
        lo, hi = 0, len(var)
        if kind == "ge":
            if k <= lo:
                return True
            if k > hi:
                return False
        elif kind == "le":
            if k >= hi:
                return True
            if k < lo:
                return False
        else:
            if k < lo or k > hi:
                return False
        g = self.new()
        s = sum(var)
        if kind == "ge":
            self.m.add(s >= k).only_enforce_if(g)
            self.m.add(s <= k - 1).only_enforce_if(~g)
        elif kind == "le":
            self.m.add(s <= k).only_enforce_if(g)
            self.m.add(s >= k + 1).only_enforce_if(~g)
        else:
            self.m.add(s == k).only_enforce_if(g)
            self.m.add(s != k).only_enforce_if(~g)
        return g


def solve_cp(model, assumptions: list, deadline: Deadline | None):
    """Solve ``model`` under ``assumptions`` with one worker and seed ``SEED``.

    Returns (True | False | None, the solver, its status); None: time limit.
    """
    solver = cp_model.CpSolver()
    solver.parameters.random_seed = SEED
    solver.parameters.num_workers = 1
    left = Deadline.of(deadline).remaining()
    if left is not None:
        solver.parameters.max_time_in_seconds = max(left, 0.001)
    model.clear_assumptions()
    model.add_assumptions(assumptions)
    status = solver.solve(model)
    model.clear_assumptions()
    if status in (cp_model.OPTIMAL, cp_model.FEASIBLE):
        return True, solver, status
    if status == cp_model.INFEASIBLE:
        return False, solver, status
    if status == cp_model.UNKNOWN:
        return None, solver, status
    raise RuntimeError(f"CP-SAT: {solver.status_name(status)}: {model.validate()}")
