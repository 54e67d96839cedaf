"""Answers a user can check: DIMACS files and checked DRAT proofs of unsat steps.

The ``sat`` encoding's solvers are incremental: clauses are added between
calls and assumptions switch parts on, and an unsat answer under assumptions
ends its proof without the empty clause.  So a step is certified the simple
sound way: a fresh proof-logging solver (CaDiCaL 1.9.5 by default) is given
the CNF as it stands, with the step's assumptions as unit clauses; it must
answer unsat, and its DRAT proof is checked in-process by ``dratify``.

What this certifies: that the CNF written, with those unit clauses, is
unsatisfiable (the solver's reasoning).  What it does not: that the CNF
encodes the problem (the encoding itself), which the independent
verification of every found D and the test suite cover.

Functions
---------
dimacs, certify_unsat

Classes
-------
Certificate
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Iterable, Sequence

from pysat.solvers import Solver

from synth.errors import VerificationError

__all__ = ["Certificate", "certify_unsat", "dimacs", "PROOF_SOLVER"]

#: The proof-logging solver (python-sat name).
PROOF_SOLVER = "cadical195"


@dataclass(frozen=True)
class Certificate:
    """A checked refutation: proof size in lines, solve and check times."""

    proof_lines: int
    solve_seconds: float
    check_seconds: float

    def to_json(self) -> dict:
        return {"proof_lines": self.proof_lines, "solve_seconds": round(self.solve_seconds, 4),
                "check_seconds": round(self.check_seconds, 4), "checked": True}


def dimacs(clauses: Sequence[Sequence[int]], assumptions: Iterable[int] = (),
           comments: Iterable[str] = ()) -> str:
    """The CNF with the assumptions as unit clauses, in DIMACS, comments first.

    >>> print(dimacs([[1, -2], [2]], [-1], ["n = 1"]), end="")
    c n = 1
    c assumptions as unit clauses: -1
    p cnf 2 3
    1 -2 0
    2 0
    -1 0
    """
    units = [[a] for a in assumptions]
    top = max((abs(l) for c in list(clauses) + units for l in c), default=0)
    lines = [f"c {c}" for c in comments]
    lines.append("c assumptions as unit clauses: " + (" ".join(map(str, (u[0] for u in units)))
                                                      or "none"))
    lines.append(f"p cnf {top} {len(clauses) + len(units)}")
    lines.extend(" ".join(map(str, c)) + " 0" for c in clauses)
    lines.extend(f"{u[0]} 0" for u in units)
    return "\n".join(lines) + "\n"


def certify_unsat(clauses: Sequence[Sequence[int]], assumptions: Iterable[int] = (), *,
                  solver: str = PROOF_SOLVER) -> Certificate:
    """Refute ``clauses`` ∧ ``assumptions`` with a proof-logging solver and check the proof.

    Raises
    ------
    VerificationError
        If the fresh solver finds a model (the incremental answer was wrong) or
        the DRAT proof does not check: a bug, never an answer.

    Examples
    --------
    >>> c = certify_unsat([[1, 2], [-1, 2], [1, -2]], [-2])
    >>> c.proof_lines > 0
    True
    """
    from dratify import check_proof, parse_dimacs

    units = [[a] for a in assumptions]
    formula = [list(c) for c in clauses] + units
    t = time.monotonic()
    with Solver(name=solver, bootstrap_with=formula, with_proof=True) as s:
        if s.solve():
            raise VerificationError("a step answered unsat is satisfiable for a fresh solver")
        proof = s.get_proof()
    solved = time.monotonic() - t
    t = time.monotonic()
    result = check_proof(parse_dimacs(dimacs(formula)), "\n".join(proof))
    checked = time.monotonic() - t
    if not (result.ok and result.reached_empty):
        raise VerificationError(f"the DRAT proof of an unsat step does not check: {result.reason}")
    return Certificate(len(proof), solved, checked)
