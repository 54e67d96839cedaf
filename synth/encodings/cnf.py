"""The CNF plumbing of the ``sat`` encoding: a python-sat solver behind a deadline,
and :class:`CnfBuilder`, the variables, clauses and Tseitin gates written into it.

``encodings/sat.md`` ("Time limits", "Racing solvers") writes up how a solver is
stopped at a deadline; :class:`CnfBuilder` serves both models of
:mod:`synth.encodings.sat` and the CNF of :class:`synth.synthesis.strategy.SafeSubsets`.

Classes
-------
CnfBuilder
    Variables keyed by tuples, clauses counted (and recorded on demand), the
    gates of :class:`synth.encodings.gates.Gates`, one solver or a race.

Functions
---------
solve_limited, abandoned, budgeted, stoppable_name
"""

from __future__ import annotations

import threading

from pysat.formula import IDPool
from pysat.solvers import Solver

from synth.deadline import Deadline
from synth.errors import InputError
from synth.encodings.race import SolverRace, capability, interruptible, of_name, race_members
from synth.encodings.instance import Clock

__all__ = ["solve_limited", "abandoned", "ABANDONED", "budgeted", "stoppable_name", "CnfBuilder",
           "CONFLICT_CHUNK", "INTERRUPT_GRACE", "UNSTOPPABLE"]

CONFLICT_CHUNK = 500
#: Seconds a solver may take, after its deadline, to honour ``interrupt()``; past them it
#: is abandoned (:func:`solve_limited`).
INTERRUPT_GRACE = 2.0
UNSTOPPABLE = ("python-sat cannot stop this solver at a time limit (no interrupt(), no "
               "conflict budget); choose another solver or give no time limit")


def solve_limited(solver: Solver, assumptions, deadline: Deadline | None):
    """``True``/``False``, or ``None`` when ``deadline`` passes (``None``: no limit).

    A solver with ``interrupt()`` (Glucose, MiniSat, …) runs in a thread of its
    own, and is interrupted at the deadline.  Some solvers honour the interrupt
    only seconds later (MapleCM took 9 s past a 60 s limit on a grid problem):
    one that has not stopped :data:`INTERRUPT_GRACE` seconds after the deadline
    is *abandoned*: the answer is ``None``, and every later call on it answers
    ``None`` at once (:func:`abandoned`); its thread ends when the solver stops.
    An abandoned solver's ``delete()`` frees it once it has stopped (not under
    the running search, which would crash the process), and its methods that
    read or change the formula raise ``RuntimeError`` (:data:`ABANDONED`).
    CaDiCaL has no ``interrupt()`` in python-sat, so its search runs in chunks
    of conflicts and the clock is read between chunks.  Lingeling has neither
    ``interrupt()`` nor budgets (and keeps the GIL while it solves): nothing can
    stop it, so it is refused with a deadline (``InputError`` on ``--solver``).
    """
    deadline = Deadline.of(deadline)
    if not deadline.limited:
        return solver.solve(assumptions=assumptions)
    if deadline.expired() or abandoned(solver):
        return None
    if interruptible(solver):
        return _in_thread(solver, assumptions, deadline)
    if not budgeted(solver):
        raise InputError(UNSTOPPABLE, key="--solver",
                         value=type(getattr(solver, "solver", solver)).__name__.lower())
    while True:
        if deadline.expired():
            return None
        solver.conf_budget(CONFLICT_CHUNK)
        r = solver.solve_limited(assumptions=assumptions)
        if r is not None:
            return r


def _in_thread(solver, assumptions, deadline: Deadline):
    """``solve_limited`` in a daemon thread until ``deadline``; then ``interrupt()`` and
    INTERRUPT_GRACE seconds more before the solver is abandoned."""
    answer: list = []

    def run() -> None:
        try:
            answer.append((solver.solve_limited(assumptions=assumptions,
                                                expect_interrupt=True), None))
        except BaseException as exc:         # re-raised in the caller's thread
            answer.append((None, exc))

    worker = threading.Thread(target=run, daemon=True, name="synth-sat")
    worker.start()
    worker.join(deadline.remaining())
    if worker.is_alive():
        solver.interrupt()
        worker.join(INTERRUPT_GRACE)
    if worker.is_alive():
        _abandon(solver, worker)
        return None
    solver.clear_interrupt()
    result, exc = answer[0]
    if exc is not None:
        raise exc
    return result


#: the error of an abandoned solver's methods (:func:`solve_limited`)
ABANDONED = ("this SAT solver was abandoned at a time limit and may still be running: it "
             "takes no clause and gives no answer; delete() frees it once it stops")

#: python-sat methods that would touch an abandoned solver's formula or search
_TOUCHING = ("add_clause", "append_formula", "add_atmost", "add_xor_clause", "solve",
             "solve_limited", "enum_models", "get_model", "get_core",
             "get_proof", "get_status", "propagate", "set_phases", "conf_budget",
             "prop_budget")


def _abandon(solver, worker: threading.Thread) -> None:
    """Mark ``solver`` abandoned (:func:`solve_limited`): ``delete()`` waits for
    ``worker`` in a thread of its own (once, however often it is called), and the
    methods of :data:`_TOUCHING` raise ``RuntimeError`` instead of reaching into a
    running search."""
    solver._synth_abandoned = True
    free, once = solver.delete, threading.Lock()

    def delete() -> None:
        if once.acquire(blocking=False):
            threading.Thread(target=lambda: (worker.join(), free()), daemon=True,
                             name="synth-sat-free").start()

    def refuse(*args, **kwargs):
        raise RuntimeError(ABANDONED)

    solver.delete = delete
    for name in _TOUCHING:
        if hasattr(solver, name):
            setattr(solver, name, refuse)


def budgeted(solver) -> bool:
    """Whether python-sat gives ``solver`` conflict budgets (not Lingeling); remembered.
    The probe sets the budget that the chunked search sets anyway."""
    return capability(solver, "_synth_budgeted", lambda: solver.conf_budget(CONFLICT_CHUNK))


def stoppable_name(name: str) -> bool:
    """Whether :func:`solve_limited` can stop the python-sat solver ``name`` at a
    deadline (``interrupt()`` or conflict budgets: all but Lingeling)."""
    return of_name(name, lambda s: interruptible(s) or budgeted(s))


def abandoned(solver) -> bool:
    """Whether :func:`solve_limited` gave up waiting for ``solver`` to stop: it may still
    be running, so it takes no clause and gives no model; ``delete()`` is deferred
    until it stops."""
    return getattr(solver, "_synth_abandoned", False)


class CnfBuilder:
    """Variables keyed by tuples, clauses straight into a solver, counted."""

    def __init__(self, solver_name: str, clock: Clock | None = None, record: bool = False):
        self.pool = IDPool()
        members = race_members(solver_name)
        self.solver = Solver(name=solver_name) if len(members) == 1 else SolverRace(members)
        self.clauses = 0
        self.clock = clock or Clock(None, "")
        self.formula: list | None = [] if record else None   # the clauses, when recorded
        self.observer = None            # called with (assumptions, result) after each solve
        self.last_assumptions: list = []  # of the last solve (refutation reads them)
        self.TRUE = self.var("true")
        self.add([self.TRUE])

    def var(self, *key) -> int:
        return self.pool.id(key)

    def add(self, clause) -> None:
        if not abandoned(self.solver):
            self.solver.add_clause(clause)
        self.clauses += 1
        if self.formula is not None:
            self.formula.append(list(clause))
        self.clock.tick()

    def add_all(self, clauses: list) -> None:
        """:meth:`add` each clause of ``clauses``, in order (one call for many: the
        stream cuts' layers write hundreds of thousands)."""
        if not abandoned(self.solver):
            add = self.solver.add_clause
            for clause in clauses:
                add(clause)
        self.clauses += len(clauses)
        if self.formula is not None:
            self.formula.extend(list(clause) for clause in clauses)
        self.clock.ticks(len(clauses))

    def solve(self, assumptions: list, deadline: Deadline):
        """``solve_limited`` on this builder's solver, remembering the assumptions."""
        self.last_assumptions = list(assumptions)
        result = solve_limited(self.solver, assumptions, deadline)
        if self.observer is not None:
            self.observer(self.last_assumptions, result)
        return result

    def close(self) -> None:
        """Free the solver (an abandoned one once it has stopped)."""
        self.solver.delete()

    def refutation(self) -> list:
        """Assumptions that, with the clauses, are unsat after the last unsat solve (its core)."""
        core = self.solver.get_core()
        return list(core) if core is not None else list(self.last_assumptions)

    def new(self) -> int:
        return self.pool.id(("aux", self.pool.top + 1))

    @property
    def variables(self) -> int:
        return self.pool.top

    # -- gates (Tseitin) --------------------------------------------------
    def or_(self, lits) -> int:
        lits = list(dict.fromkeys(l for l in lits if l != -self.TRUE))
        if any(l == self.TRUE for l in lits):
            return self.TRUE
        if not lits:
            return -self.TRUE
        if len(lits) == 1:
            return lits[0]
        g = self.new()
        self.add([-g] + lits)
        for l in lits:
            self.add([g, -l])
        return g

    def and_(self, lits) -> int:
        return -self.or_([-l for l in lits])

    def iff(self, a: int, b: int) -> int:
        g = self.new()
        self.add([-g, -a, b]); self.add([-g, a, -b])
        self.add([g, a, b]); self.add([g, -a, -b])
        return g

    def at_least(self, lits, k: int) -> int:
        """A literal true iff at least ``k`` of ``lits`` are true (a unary counter)."""
        if k <= 0:
            return self.TRUE
        if k > len(lits):
            return -self.TRUE
        # c[j]: at least j of the inputs seen so far (j = 1..k), both directions.
        c = [self.TRUE] + [-self.TRUE] * k
        for x in lits:
            nxt = [self.TRUE]
            for j in range(1, k + 1):
                nxt.append(self.or_([c[j], self.and_([c[j - 1], x])]))
            c = nxt
        return c[k]

    # -- the rest of the Gates interface (synth.encodings.gates) -----------
    def const(self, value: bool) -> int:
        return self.TRUE if value else -self.TRUE

    def value_of(self, lit: int):
        return True if lit == self.TRUE else False if lit == -self.TRUE else None

    @staticmethod
    def neg(lit: int) -> int:
        return -lit

    def clause(self, lits) -> None:
        self.add(list(lits))

    def selector(self, key) -> int:
        return self.var("sel", *key)
