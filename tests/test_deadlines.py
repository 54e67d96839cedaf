"""Time limits are honoured while models are built, not only while they are solved.

The clock is read in the building loops (``synth.encodings.instance.Clock``); a
deadline that has passed makes every builder stop with ``Timeout``, and
``find_divulged`` answer ``unknown`` naming the phase.  No test measures time:
deadlines here are already in the past.
"""

from __future__ import annotations

import time

import pytest

from synth.bench.families import grid_problem, home_problem
from synth.encodings.cpsat import CpSatEncoding, CpSatReachedSets
from synth.encodings.ilp import IlpEncoding, IlpReachedSets
from synth.encodings.instance import build_instance
from synth.encodings.sat import SatEncoding, SatReachedSets
from synth.errors import Timeout
from synth.synthesis.divulged import find_divulged


@pytest.mark.parametrize("cls", [SatEncoding, CpSatEncoding, IlpEncoding])
def test_bounded_builders_stop_at_the_deadline(cls):
    inst = build_instance(grid_problem(4, 4))
    with pytest.raises(Timeout, match="building the"):
        cls(inst, 8, deadline=time.monotonic() - 1)
    cls(inst, 2, deadline=time.monotonic() + 600)          # a later deadline builds


@pytest.mark.parametrize("cls", [SatReachedSets, CpSatReachedSets, IlpReachedSets])
def test_reached_set_builders_stop_at_the_deadline(cls):
    inst = build_instance(home_problem(4, 4).with_(observer="world"))
    with pytest.raises(Timeout, match="building the"):
        cls(inst, deadline=time.monotonic() - 1)


def test_instance_stops_at_the_deadline():
    with pytest.raises(Timeout, match="building the instance"):
        build_instance(home_problem(5, 5).with_(observer="world"), time.monotonic() - 1)


@pytest.mark.parametrize("observer", ["perfect", "world"])
def test_find_divulged_is_unknown_when_time_runs_out_anywhere(observer):
    problem = home_problem(5, 5).with_(observer=observer)
    r = find_divulged(problem, timeout=1e-9)
    assert r.status == "unknown" and "time limit" in r.message
    assert r.divulged is None and not r.optimal


def test_a_candidate_checked_past_the_deadline_gives_unknown(monkeypatch):
    """The check of a candidate D (exponential in the worst case) gets the search's
    deadline; a Timeout there is an ``unknown`` with what was proven, not a crash."""
    import synth.synthesis.divulged as divulged
    from synth.inference.verify import verify
    deadlines = []

    def late(*args, deadline=None, **kw):
        deadlines.append(deadline)
        if len(deadlines) == 2:
            raise Timeout("checking a D (0 observer states so far)")
        return verify(*args, deadline=deadline, **kw)
    monkeypatch.setattr(divulged, "verify", late)
    r = find_divulged(grid_problem(3, 3, seed=2), timeout=600)
    assert None not in deadlines[:2], deadlines       # (then the best D known is verified)
    assert r.status == "unknown" and "checking a D" in r.message and r.divulged is not None


# ------------------------------------------------------ solve_limited: interrupt or chunks

def _pigeonhole(holes: int) -> list:
    """holes + 1 pigeons in ``holes`` holes: unsat, and hard for CDCL solvers."""
    from pysat.examples.genhard import PHP
    return PHP(holes).clauses


@pytest.mark.parametrize("name", ["glucose4", "minisat22", "cadical195", "glucose4+minisat22"])
def test_solve_limited_stops_at_the_deadline_and_the_solver_goes_on(name):
    """One solver, or a race of solvers (``A+B``, synth.encodings.race)."""
    import threading

    from pysat.solvers import Solver

    from synth.encodings.race import SolverRace, race_members
    from synth.encodings.sat import solve_limited

    clauses = _pigeonhole(11)
    top = max(abs(x) for c in clauses for x in c)
    members = race_members(name)
    with (Solver(name=name) if len(members) == 1 else SolverRace(members)) as s:
        for c in clauses:
            s.add_clause(c)
        out = {}
        t = threading.Thread(target=lambda: out.setdefault(
            "r", solve_limited(s, [], time.monotonic() + 0.3)), daemon=True)
        t.start()
        t.join(120)                             # a guard against a hang, not a timing
        assert not t.is_alive() and out["r"] is None
        # the interrupt is cleared: an easy question on the same solver is answered
        s.add_clause([top + 1])
        assert solve_limited(s, [-(top + 1)], time.monotonic() + 60) is False
        assert solve_limited(s, [-(top + 1)], None) is False
        assert solve_limited(s, [], time.monotonic() - 1) is None   # already past


def test_solve_limited_within_its_deadline_is_the_plain_answer():
    from pysat.solvers import Solver

    from synth.encodings.sat import solve_limited
    for name in ("glucose4", "cadical195"):
        with Solver(name=name, bootstrap_with=[[1, 2], [-1, 2], [1, -2]]) as s:
            assert solve_limited(s, [], time.monotonic() + 60) is True
            assert solve_limited(s, [-2], time.monotonic() + 60) is False
            assert solve_limited(s, [], None) is True
