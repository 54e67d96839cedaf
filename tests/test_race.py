"""Racing solvers (``synth.encodings.race``): one formula, several solvers in threads.

A race must answer what each member answers, stop at a deadline without a hang,
go on answering after one, and give a model and core from the member that won.
No test measures which member wins or how fast.
"""

from __future__ import annotations

import json
import threading

import pytest
from hypothesis import given, settings, strategies as st
from pysat.examples.genhard import PHP
from pysat.solvers import Solver
from typer.testing import CliRunner

from synth.bench.families import grid_problem, home_problem
from synth.bench.generators import random_problem
from synth.cli import app
from synth.encodings.race import SolverRace, interruptible_name, race_members
from synth.errors import InputError
from synth.files.io import problem_to_json
from synth.inference.verify import verify
from synth.synthesis.divulged import find_divulged

RACE = "glucose4+minisat22"


def _random_cnf(seed: int, variables: int = 12, clauses: int = 50) -> list:
    import random
    rng = random.Random(seed)
    return [[rng.choice((-1, 1)) * rng.randint(1, variables) for _ in range(3)]
            for _ in range(clauses)]


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 10_000), clauses=st.integers(20, 70),
       assumed=st.lists(st.integers(-12, 12).filter(bool), max_size=4, unique_by=abs))
def test_a_race_answers_as_one_solver_with_a_model_and_a_core_of_its_own(seed, clauses,
                                                                          assumed):
    cnf = _random_cnf(seed, clauses=clauses)
    race = SolverRace(race_members(RACE))
    for c in cnf:
        race.add_clause(c)
    with Solver(name="minisat22", bootstrap_with=cnf) as one:
        expected = one.solve(assumptions=assumed)
    assert race.solve(assumptions=assumed) is expected
    if expected:
        model = set(race.get_model())
        assert all(any(x in model for x in c) for c in cnf)
        assert set(assumed) <= model
    else:
        core = race.get_core() or []      # None: unsat without assumptions
        assert set(core) <= set(assumed)
        with Solver(name="minisat22", bootstrap_with=cnf) as check:
            assert check.solve(assumptions=core) is False
    assert race.winner in (0, 1) and sum(race.wins) == 1
    race.delete()


def test_a_race_needs_two_members_and_a_winner_before_its_model():
    with pytest.raises(ValueError, match="at least two"):
        SolverRace(["glucose4"])
    race = SolverRace(["glucose4", "minisat22"])
    with pytest.raises(RuntimeError, match="no race"):
        race.get_model()
    with pytest.raises(NotImplementedError, match="interrupt"):
        race.conf_budget(10)
    race.delete()


def test_a_race_counts_its_wins_and_passes_on_a_member_error():
    race = SolverRace(["glucose4", "minisat22"])
    race.add_clause([1, 2])
    for _ in range(3):
        assert race.solve(assumptions=[-1]) is True
    assert sum(race.wins) == 3
    first, failing = race.members

    class Broken:
        def __getattr__(self, name):
            return getattr(failing, name)

        def solve_limited(self, **kw):
            raise ValueError("member failed")
    race.members[1] = Broken()
    race.members[0] = Broken()
    with pytest.raises(ValueError, match="member failed"):
        race.solve(assumptions=[])
    race.members = [first, failing]
    race.delete()


def test_a_race_without_a_deadline_that_is_interrupted_says_so():
    race = SolverRace(["glucose4", "minisat22"])
    for c in PHP(11).clauses:
        race.add_clause(c)
    timer = threading.Timer(0.3, race.interrupt)
    timer.start()
    with pytest.raises(RuntimeError, match="interrupted"):
        race.solve()
    timer.join()
    race.delete()


def test_interruptible_names():
    assert interruptible_name("glucose4") and interruptible_name("minisat22")
    assert not interruptible_name("cadical195")


@pytest.mark.parametrize("problem", [
    grid_problem(3, 3, seed=2), grid_problem(4, 4, seed=1), home_problem(3, 3),
    grid_problem(3, 3, seed=0).with_(scope="executed"),
], ids=["grids-3-2", "grids-4-1", "homes-3", "grids-3-0-executed"])
def test_find_divulged_with_a_race_finds_the_same_minimum(problem):
    alone = find_divulged(problem, solver="glucose4")
    raced = find_divulged(problem, solver=RACE)
    assert (raced.status, raced.states, raced.optimal) == (alone.status, alone.states,
                                                           alone.optimal)
    if raced.divulged is not None:
        assert verify(problem, raced.divulged, witnesses=False).ok


@settings(max_examples=10, deadline=None)
@given(seed=st.integers(0, 10_000))
def test_a_race_and_one_solver_agree_on_random_problems(seed):
    problem = random_problem(seed)
    a = find_divulged(problem, solver="minisat22", max_states=4)
    b = find_divulged(problem, solver=RACE, max_states=4)
    assert (a.status, a.states) == (b.status, b.states)


@pytest.mark.parametrize("name, says", [
    ("glucose4+cadical195", "interrupt"),
    ("glucose4+nosuch", "'nosuch' in the race"),
    ("glucose4+glucose4", "each solver once"),
    ("glucose4+kissat", "kissat ignores assumptions"),
])
def test_bad_races_exit_2_naming_the_option_and_value(tmp_path, name, says):
    path = tmp_path / "problem.json"
    path.write_text(json.dumps(problem_to_json(grid_problem(3, 3))))
    r = CliRunner().invoke(app, ["find-divulged", str(path), "--solver", name])
    assert r.exit_code == 2, r.output
    assert says in r.stderr and "--solver" in r.stderr and name in r.stderr
    assert "Traceback" not in r.stderr
    with pytest.raises(InputError):
        find_divulged(grid_problem(3, 3), solver=name)


@pytest.mark.parametrize("kw, starts", [
    ({"solver": "nosuch"}, "--solver: unknown python-sat solver; choose one of cadical"),
    ({"solver": "glucose4+nosuch"},
     "--solver: 'nosuch' in the race 'glucose4+nosuch': unknown python-sat solver; choose"),
    ({"solver": "minisat22+minisat22"}, "--solver: a race names each solver once (got"),
    ({"solver": "glucose4+cadical195"}, "--solver: a race (+) stops its losers with "
                                         "interrupt(), which python-sat does not have for "
                                         "cadical195 (got"),
    ({"solver": "glucose4", "encoding": "cpsat"},
     "--solver: the cpsat encoding has one solver; --solver is for sat (got"),
])
def test_solver_errors_name_the_option_and_say_why(kw, starts):
    with pytest.raises(InputError) as err:
        find_divulged(grid_problem(2, 2), **kw)
    assert str(err.value).startswith(starts), str(err.value)
    assert "race" not in str(err.value) or "+" in kw["solver"]


def test_cpsat_without_a_solver_name_is_fine():
    assert find_divulged(grid_problem(3, 3, seed=1), encoding="cpsat").status == "found"
