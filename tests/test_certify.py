"""Answers a user can check: certified unsat steps (DRAT, dratify) and DIMACS files."""

from __future__ import annotations

import re

import pytest
from pysat.solvers import Solver

from synth.bench.generators import random_problem
from synth.encodings.certify import certify_unsat, dimacs
from synth.errors import InputError, VerificationError
from synth.files.io import load_problem
from synth.synthesis.divulged import find_divulged

from .conftest import WHEELCHAIR


def test_a_satisfiable_step_is_never_certified():
    with pytest.raises(VerificationError):
        certify_unsat([[1, 2], [-1]], [])
    assert certify_unsat([[1, 2], [-1]], [-2]).proof_lines > 0


@pytest.mark.parametrize("observer", ["perfect", "world", "filter"])
def test_every_unsat_step_of_an_answer_is_certified(observer):
    seen = {"found": 0, "none": 0}
    for seed in range(12):
        problem = random_problem(seed, world_vertices=5 + seed % 3, observer=observer)
        r = find_divulged(problem, certify=True, max_states=None if seed % 2 else 3)
        assert r.status in ("found", "none")
        seen[r.status] += 1
        unsat = [s for s in r.steps if s["step"].startswith("n=") and s["result"] == "unsat"]
        assert all(s["certificate"]["checked"] and s["certificate"]["proof_lines"] > 0
                   for s in unsat)
        if r.status == "found":
            assert r.certified is True
            assert len(unsat) == r.states - 1     # every size below the minimum
        elif r.within == "any" and observer == "perfect" and r.steps:
            assert r.certified is False            # the knowledge game is no SAT call
        else:
            assert r.certified is True             # SAT calls only, or no search at all
    assert seen["found"] and seen["none"], seen


def test_certify_needs_the_sat_encoding():
    problem = load_problem(WHEELCHAIR / "problem.json")
    for kw in ({"certify": True}, {"dimacs": "out"}):
        with pytest.raises(InputError):
            find_divulged(problem, encoding="cpsat", **kw)


def test_dimacs_files_resolve_alike_in_another_solver(tmp_path):
    problem = load_problem(WHEELCHAIR / "problem-quiet-yard.json")
    r = find_divulged(problem, dimacs=tmp_path)
    files = sorted(tmp_path.glob("call-*.cnf"))
    assert r.status == "found" and len(files) >= 2
    answers = []
    for f in files:
        text = f.read_text()
        said = re.search(r"^c this solver answered: (\w+)$", text, re.M).group(1)
        clauses = [[int(x) for x in line.split()[:-1]] for line in text.splitlines()
                   if line and line[0] not in "cp"]
        assert re.search(r"^p cnf \d+ (\d+)$", text, re.M).group(1) == str(len(clauses))
        with Solver(name="glucose4", bootstrap_with=clauses) as s:
            got = "sat" if s.solve() else "unsat"
        assert got == said, f
        answers.append(got)
    assert "sat" in answers and "unsat" in answers


def test_dimacs_puts_assumptions_as_unit_clauses():
    text = dimacs([[1, 2]], [-1, -2], ["a comment"])
    assert text.splitlines()[-2:] == ["-1 0", "-2 0"]
    with Solver(name="glucose4", bootstrap_with=[[1, 2], [-1], [-2]]) as s:
        assert not s.solve()


def test_dimacs_of_nothing_and_without_assumptions():
    assert dimacs([]) == "c assumptions as unit clauses: none\np cnf 0 0\n"
    assert dimacs([[3, -1]], [2, -4]).splitlines()[:2] == [
        "c assumptions as unit clauses: 2 -4", "p cnf 4 3"]


def test_certificate_fields_and_times():
    import time
    before = time.monotonic()
    c = certify_unsat([[1, 2], [-1, 2], [1, -2]], [-2])
    spent = time.monotonic() - before
    assert 0 <= c.solve_seconds <= spent and 0 <= c.check_seconds <= spent
    assert c.to_json() == {"proof_lines": c.proof_lines, "solve_seconds": round(c.solve_seconds, 4),
                           "check_seconds": round(c.check_seconds, 4), "checked": True}
    from synth.encodings.certify import Certificate
    assert Certificate(3, 0.123456, 1.000049).to_json() == {
        "proof_lines": 3, "solve_seconds": 0.1235, "check_seconds": 1.0, "checked": True}


def test_satisfiable_and_unchecked_steps_say_why(monkeypatch):
    with pytest.raises(VerificationError, match="^a step answered unsat is satisfiable for a "
                                                "fresh solver$"):
        certify_unsat([[1]], [])
    # a proof that checks line by line but never derives the empty clause is no refutation
    from pysat.solvers import Solver as RealSolver
    import synth.encodings.certify as certify

    class NoProof(RealSolver):
        def get_proof(self):
            return ["1 0"]

    monkeypatch.setattr(certify, "Solver", NoProof)
    with pytest.raises(VerificationError, match="^the DRAT proof of an unsat step does not check: "):
        certify_unsat([[1, 2], [-1, 2], [1, -2], [-1, -2]], [])
