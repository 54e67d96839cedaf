"""Several python-sat solvers racing on one formula, in threads (``encodings/sat.md``).

A :class:`SolverRace` looks like one python-sat solver to the ``sat``
encoding: every clause goes to each member, and each solve call runs every
member at once, each in its own thread, on the same assumptions.  The first
member to answer wins; the others are interrupted and wait, with what they
learnt, for the next call.  python-sat releases the GIL while a solver runs
with ``expect_interrupt=True``, so the members use separate cores.  The
answer is the same whichever member wins (each decides the same formula);
the model (hence the D found) and the core may differ from run to run.

Members must implement ``interrupt()`` (CaDiCaL does not in python-sat): the
loser of a race is stopped that way.
"""
from __future__ import annotations

import queue
import threading

from pysat.solvers import Solver

__all__ = ["SolverRace", "RACE_SEPARATOR", "race_members", "capability", "of_name", "interruptible",
           "interruptible_name"]

RACE_SEPARATOR = "+"


def race_members(name: str) -> list[str]:
    """The solver names of a race name: ``"glucose4+minisat22"`` → both; a plain name → [it].

    >>> race_members("glucose4+minisat22"), race_members("glucose4")
    (['glucose4', 'minisat22'], ['glucose4'])
    """
    return name.split(RACE_SEPARATOR)


def capability(solver, attr: str, call) -> bool:
    """Whether ``call()`` works on ``solver``: python-sat raises NotImplementedError for
    what a solver lacks.  Remembered on the solver as ``attr``."""
    known = getattr(solver, attr, None)
    if known is None:
        try:
            call()
            known = True
        except NotImplementedError:
            known = False
        setattr(solver, attr, known)
    return known


def of_name(name: str, test) -> bool:
    """``test(solver)`` on a new python-sat solver called ``name``, deleted after."""
    s = Solver(name=name)
    try:
        return test(s)
    finally:
        s.delete()


def interruptible(solver) -> bool:
    """Whether python-sat implements ``interrupt()`` for this solver (not for CaDiCaL)."""
    return capability(solver, "_synth_interruptible", solver.clear_interrupt)


def interruptible_name(name: str) -> bool:
    """Whether python-sat implements ``interrupt()`` for the solver called ``name``."""
    return of_name(name, interruptible)


class SolverRace:
    """The python-sat solver interface the ``sat`` encoding uses, over several solvers.

    Parameters
    ----------
    names : sequence of str
        At least two python-sat names of solvers with ``interrupt()``.
    """

    def __init__(self, names):
        if len(names) < 2:
            raise ValueError(f"a race needs at least two solvers (got {list(names)})")
        self.members = [Solver(name=n) for n in names]
        self.winner: int | None = None      # member that answered the last call
        self.wins = [0] * len(self.members)

    def add_clause(self, clause) -> None:
        for s in self.members:
            s.add_clause(clause)

    def solve(self, assumptions=()) -> bool:
        r = self._race(list(assumptions))
        if r is None:
            raise RuntimeError("a race without a deadline was interrupted")
        return r

    def solve_limited(self, assumptions=(), expect_interrupt: bool = False):
        """True/False from the first member to answer, None once :meth:`interrupt` stops all."""
        return self._race(list(assumptions))

    def _race(self, assumptions: list):
        answers: queue.Queue = queue.Queue()

        def run(i: int, s: Solver) -> None:
            try:
                answers.put((i, s.solve_limited(assumptions=assumptions, expect_interrupt=True),
                             None))
            except BaseException as exc:         # re-raised in the caller's thread
                answers.put((i, None, exc))

        threads = [threading.Thread(target=run, args=(i, s), daemon=True)
                   for i, s in enumerate(self.members)]
        for t in threads:
            t.start()
        result, error = None, None
        try:
            for _ in threads:
                i, r, exc = answers.get()
                if exc is not None:
                    error = exc
                    break
                if r is not None:
                    result, self.winner = r, i
                    self.wins[i] += 1
                    break
        finally:
            for s in self.members:
                s.interrupt()
            for t in threads:
                t.join()
            for s in self.members:
                s.clear_interrupt()
        if error is not None:
            raise error
        return result

    def interrupt(self) -> None:
        for s in self.members:
            s.interrupt()

    def clear_interrupt(self) -> None:
        for s in self.members:
            s.clear_interrupt()

    def conf_budget(self, budget: int) -> None:
        raise NotImplementedError("a race is stopped by interrupt(), not by a conflict budget")

    def _last(self) -> Solver:
        if self.winner is None:
            raise RuntimeError("no race has been won yet")
        return self.members[self.winner]

    def get_model(self):
        return self._last().get_model()

    def get_core(self):
        return self._last().get_core()

    def delete(self) -> None:
        for s in self.members:
            s.delete()

    def __enter__(self) -> "SolverRace":
        return self

    def __exit__(self, *exc) -> None:
        self.delete()
