"""Time limits are honoured while models are built, not only while they are solved.

The clock is read in the building loops (``synth.encodings.instance.Clock``); a
deadline that has passed makes every builder stop with ``Timeout``, and
``find_divulged`` answer ``unknown`` naming the phase.  No test measures time:
deadlines here are already in the past.
"""

from __future__ import annotations

from synth.deadline import Deadline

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
        cls(inst, 8, deadline=Deadline(time.monotonic() - 1))
    cls(inst, 2, deadline=Deadline(time.monotonic() + 600))          # a later deadline builds


@pytest.mark.parametrize("cls", [SatReachedSets, CpSatReachedSets, IlpReachedSets])
def test_reached_set_builders_stop_at_the_deadline(cls):
    inst = build_instance(home_problem(4, 4).with_(observer="world"))
    with pytest.raises(Timeout, match="building the"):
        cls(inst, deadline=Deadline(time.monotonic() - 1))


def test_instance_stops_at_the_deadline():
    with pytest.raises(Timeout, match="building the instance"):
        build_instance(home_problem(5, 5).with_(observer="world"), Deadline(time.monotonic() - 1))


@pytest.mark.parametrize("observer", ["perfect", "world"])
def test_find_divulged_is_unknown_when_time_runs_out_anywhere(observer):
    problem = home_problem(5, 5).with_(observer=observer)
    r = find_divulged(problem, timeout=1e-9)
    assert r.status == "unknown" and "time limit" in r.message
    assert r.divulged is None and not r.optimal


def _verify_timing_out(monkeypatch, fails) -> list:
    """Give find-divulged a ``verify`` that records each call's deadline and raises
    Timeout on the calls where ``fails(deadlines so far)``; returns the deadlines."""
    import synth.synthesis.candidates as candidates
    import synth.synthesis.divulged as divulged
    from synth.inference.verify import verify
    deadlines: list = []

    def late(*args, deadline=Deadline(None), **kw):
        deadlines.append(deadline)
        if fails(deadlines):
            raise Timeout("checking a D (0 observer states so far)")
        return verify(*args, deadline=deadline, **kw)
    monkeypatch.setattr(divulged, "verify", late)        # the any-size D's check
    monkeypatch.setattr(candidates, "verify", late)      # a candidate's
    return deadlines


def test_a_candidate_checked_past_the_deadline_gives_unknown(monkeypatch):
    """The check of a candidate D (exponential in the worst case) gets the search's
    deadline; a Timeout there is an ``unknown`` with what was proven, not a crash."""
    deadlines = _verify_timing_out(monkeypatch, lambda d: len(d) == 2)
    r = find_divulged(grid_problem(3, 3, seed=2), timeout=600)
    assert all(d.limited for d in deadlines[:2]), deadlines   # (then the best D known is verified)
    assert r.status == "unknown" and "checking a D" in r.message and r.divulged is not None


def test_the_any_size_ds_verification_has_the_deadline(monkeypatch):
    """When the knowledge game's D is the answer (seed 8: the lower bound meets it, no
    SAT call), its verification runs under the deadline too: past it, ``unknown``."""
    from tests.test_synthesis import tiny_problem

    problem = tiny_problem(8, "perfect", "divulged")
    r = find_divulged(problem, explain=False)
    assert r.status == "found" and [s["step"] for s in r.steps] == ["any size", "lower bound"]
    _verify_timing_out(monkeypatch, lambda d: d[-1].limited)
    assert find_divulged(problem, explain=False).status == "found"     # no deadline
    r = find_divulged(problem, explain=False, timeout=600)
    # nor is the D shown with the unknown: it could not be verified either
    assert r.status == "unknown" and "checking a D" in r.message and r.divulged is None
    assert "could not be verified in time" in r.message and not r.verified


def test_an_unknown_shows_the_best_d_if_it_is_verified_within_the_grace(monkeypatch):
    """At the deadline the best D known is verified with UNKNOWN_VERIFY_GRACE seconds
    more: shown if that succeeds (the deadline given is past the search's)."""
    import synth.synthesis.divulged as divulged
    from tests.test_synthesis import tiny_problem

    problem = tiny_problem(8, "perfect", "divulged")
    seen = _verify_timing_out(monkeypatch, lambda d: len(d) == 1)
    start = time.monotonic()
    r = find_divulged(problem, explain=False, timeout=600)
    assert r.status == "unknown" and r.divulged is not None and r.verified
    assert r.optimal is False and r.impossible_below == 2     # the lower bound's
    assert len(seen) == 2 and seen[0].end <= start + 601
    # the deadline has not passed here, so the grace runs from it
    assert seen[1].end == pytest.approx(seen[0].end + divulged.UNKNOWN_VERIFY_GRACE)


# ------------------------------------------------------ solve_limited: interrupt or chunks

def _pigeonhole(holes: int) -> list:
    """holes + 1 pigeons in ``holes`` holes: unsat, and hard for CDCL solvers."""
    from pysat.examples.genhard import PHP
    return PHP(holes).clauses


@pytest.mark.parametrize("name", ["glucose4", "minisat22", "cadical195", "glucose4+minisat22"])
def test_solve_limited_stops_at_the_deadline_and_the_solver_goes_on(name, monkeypatch):
    """One solver, or a race of solvers (``A+B``, synth.encodings.race).  Glucose can
    take seconds to honour an interrupt on the pigeonhole formula (3 s once), past
    INTERRUPT_GRACE: the grace is raised here, so that the solver is not abandoned
    (deleting an abandoned solver under its running thread would crash the test)."""
    import threading

    from pysat.solvers import Solver

    from synth.encodings import cnf
    from synth.encodings.race import SolverRace, race_members
    from synth.encodings.cnf import abandoned, solve_limited

    monkeypatch.setattr(cnf, "INTERRUPT_GRACE", 120.0)

    clauses = _pigeonhole(11)
    top = max(abs(x) for c in clauses for x in c)
    members = race_members(name)
    with (Solver(name=name) if len(members) == 1 else SolverRace(members)) as s:
        for c in clauses:
            s.add_clause(c)
        out = {}
        t = threading.Thread(target=lambda: out.setdefault(
            "r", solve_limited(s, [], Deadline(time.monotonic() + 0.3))), daemon=True)
        t.start()
        t.join(240)                             # a guard against a hang, not a timing
        assert not t.is_alive() and out["r"] is None and not abandoned(s)
        # the interrupt is cleared: an easy question on the same solver is answered
        s.add_clause([top + 1])
        assert solve_limited(s, [-(top + 1)], Deadline(time.monotonic() + 60)) is False
        assert solve_limited(s, [-(top + 1)], None) is False
        assert solve_limited(s, [], Deadline(time.monotonic() - 1)) is None   # already past


class _Slow:
    """A solver with ``interrupt()`` that honours it only ``lag`` seconds later (as
    MapleCM can); ``answer`` is what it returns when not interrupted."""

    def __init__(self, lag: float, work: float = 60.0, answer=True, error=None):
        import threading
        self.lag, self.work, self.answer, self.error = lag, work, answer, error
        self.stop = threading.Event()
        self.clauses: list = []
        self.running = False
        self.deleted = 0
        self.calls = 0

    def clear_interrupt(self):
        self.stop.clear()

    def interrupt(self):
        self.stop.set()

    def add_clause(self, clause):
        assert not self.running, "a clause added while the solver runs"
        self.clauses.append(clause)

    def delete(self):
        assert not self.running, "deleted while it runs"
        self.deleted += 1

    def solve_limited(self, assumptions=(), expect_interrupt=False):
        self.calls += 1
        self.running = True
        try:
            if self.error is not None:
                raise self.error
            if self.stop.wait(self.work):
                time.sleep(self.lag)
                return None
            return self.answer
        finally:
            self.running = False


def test_a_solver_slow_to_honour_its_interrupt_is_abandoned():
    """Past the deadline and INTERRUPT_GRACE the answer is None, the solver is left to
    its thread: the builder adds no clause to it, its methods raise instead of touching
    it, and delete() (the builder's, a user's, or both) frees it once, after it stops."""
    import threading

    from synth.encodings import cnf
    from synth.encodings.cnf import CnfBuilder, abandoned, solve_limited

    slow = _Slow(lag=cnf.INTERRUPT_GRACE + 2.0)
    start = time.monotonic()
    assert solve_limited(slow, [], Deadline(start + 0.2)) is None
    waited = time.monotonic() - start
    assert abandoned(slow) and slow.running
    # not the lag: the grace and some slack (a guard against a hang, not a speed claim)
    assert waited < 0.2 + cnf.INTERRUPT_GRACE + 1.5, waited
    # its thread: a daemon (the process may exit while the solver still runs)
    workers = [t for t in threading.enumerate() if t.name == "synth-sat"]
    assert len(workers) == 1 and workers[0].daemon
    assert solve_limited(slow, [], Deadline(time.monotonic() + 60)) is None      # at once, it still runs
    assert slow.calls == 1
    cnf = CnfBuilder("glucose4")
    cnf.solver.delete()
    cnf.solver = slow
    cnf.add([1, 2])                  # counted, not passed on
    assert cnf.clauses == 2 and slow.clauses == []
    with pytest.raises(RuntimeError, match="abandoned at a time limit"):
        slow.add_clause([3])         # a user's clause: an error, not a crash
    with pytest.raises(RuntimeError, match="abandoned at a time limit"):
        slow.solve_limited()
    assert slow.clauses == [] and slow.calls == 1
    cnf.close()
    slow.delete()                    # and a user's delete, as the with-block would
    assert slow.deleted == 0         # not under the running search
    # one thread waits to free it, however often it is deleted; a daemon, or the
    # process could not exit before the solver stops
    frees = [t for t in threading.enumerate() if t.name == "synth-sat-free"]
    assert len(frees) == 1 and frees[0].daemon
    deadline = time.monotonic() + 10
    while slow.running and time.monotonic() < deadline:
        time.sleep(0.05)
    assert not slow.running                              # its thread ended on its own
    assert [t for t in threading.enumerate() if t.name == "synth-sat"] == []
    while not slow.deleted and time.monotonic() < deadline:
        time.sleep(0.05)
    time.sleep(0.1)
    assert slow.deleted == 1                             # freed once, after it stopped
    assert [t for t in threading.enumerate() if t.name == "synth-sat-free"] == []

    # one that stops within the grace is not abandoned, and its interrupt is cleared
    prompt = _Slow(lag=0.1)
    assert solve_limited(prompt, [], Deadline(time.monotonic() + 0.2)) is None
    assert not abandoned(prompt) and not prompt.stop.is_set()
    # within the deadline: the plain answer, and a solver's error is raised here
    assert solve_limited(_Slow(lag=0, work=0.05, answer=False), [], Deadline(time.monotonic() + 60)) \
        is False
    with pytest.raises(ValueError, match="broken"):
        solve_limited(_Slow(lag=0, error=ValueError("broken")), [], Deadline(time.monotonic() + 60))


def test_a_real_solver_abandoned_mid_search_is_freed_after_it_stops(monkeypatch):
    """Glucose abandoned while it searches the pigeonhole formula (its interrupt held
    back, so that it cannot stop in time): delete() under the running search would
    crash the process; here it returns at once, and the solver is freed when it stops."""
    from pysat.solvers import Solver

    from synth.encodings import cnf
    from synth.encodings.cnf import abandoned, solve_limited

    s = Solver(name="glucose4", bootstrap_with=_pigeonhole(11))
    interrupt = s.interrupt
    s.interrupt = lambda: None       # as a solver that takes its time to honour it
    monkeypatch.setattr(cnf, "INTERRUPT_GRACE", 0.1)
    assert solve_limited(s, [], Deadline(time.monotonic() + 0.2)) is None
    assert abandoned(s) and s.solver is not None
    with pytest.raises(RuntimeError, match="abandoned"):
        s.add_clause([1, 2])
    touching = [name for name in cnf._TOUCHING if hasattr(Solver, name)]
    assert {"add_clause", "solve", "solve_limited", "enum_models", "get_model"} <= \
        set(touching)
    for name in touching:            # each would reach into the running search
        with pytest.raises(RuntimeError, match="abandoned"):
            getattr(s, name)()
    s.delete()
    s.delete()
    assert s.solver is not None      # still searching: not freed under it
    interrupt()                      # now it stops
    deadline = time.monotonic() + 60
    while s.solver is not None and time.monotonic() < deadline:
        time.sleep(0.05)
    assert s.solver is None          # freed, once, by the deferred delete


def test_solve_limited_refuses_a_solver_it_cannot_stop():
    """Lingeling (no interrupt(), no budget): with a deadline, an InputError on --solver
    instead of a search that could not end at it; without one, the plain answer."""
    from pysat.solvers import Solver

    from synth.encodings.cnf import budgeted, solve_limited
    from synth.errors import InputError
    with Solver(name="lingeling", bootstrap_with=[[1, 2], [-1, 2]]) as s:
        assert not budgeted(s)
        with pytest.raises(InputError, match="cannot stop this solver") as e:
            solve_limited(s, [], Deadline(time.monotonic() + 60))
        assert e.value.key == "--solver" and e.value.value == "lingeling"
        assert solve_limited(s, [-2], None) is False
    with Solver(name="cadical195") as s:
        assert budgeted(s)


def test_solve_limited_within_its_deadline_is_the_plain_answer():
    from pysat.solvers import Solver

    from synth.encodings.cnf import solve_limited
    for name in ("glucose4", "cadical195"):
        with Solver(name=name, bootstrap_with=[[1, 2], [-1, 2], [1, -2]]) as s:
            assert solve_limited(s, [], Deadline(time.monotonic() + 60)) is True
            assert solve_limited(s, [-2], Deadline(time.monotonic() + 60)) is False
            assert solve_limited(s, [], None) is True
