
from synth.deadline import Deadline
"""The solver-free baseline ``exhaustive_divulged`` (MODEL §4) against ``find_divulged``."""

import time

import pytest

from synth.synthesis.baseline import exhaustive_divulged
from synth.bench.families import grid_problem, home_problem
from synth.bench.generators import random_problem
from synth.synthesis.divulged import find_divulged
from synth.inference.verify import verify

TINY = [
    ("grid 1x2", lambda: grid_problem(1, 2)),
    ("grid 2x2", lambda: grid_problem(2, 2)),
    ("home 2,1", lambda: home_problem(2, 1)),
] + [(f"random {seed} {obs}", (lambda s=seed, o=obs: random_problem(s, world_vertices=5,
                                                                    observer=o)))
     for seed in (0, 1, 2, 3, 5, 8) for obs in ("perfect", "world", "filter")]


@pytest.mark.parametrize("plausible", [False, True], ids=["any", "plausible"])
@pytest.mark.parametrize("name,make", TINY, ids=[t[0] for t in TINY])
def test_agrees_with_find_divulged(name, make, plausible):
    problem = make()
    expected = find_divulged(problem, max_states=2, plausible=plausible)
    got = exhaustive_divulged(problem, max_states=2, plausible=plausible)
    assert got.encoding == "baseline"
    assert (got.status, got.states) == (expected.status, expected.states)
    if got.status == "found":
        assert got.optimal and got.verified and got.impossible_below == got.states
        assert verify(problem, got.divulged, plausible=plausible).ok
        assert len(got.divulged.vertices) == got.states
    else:
        assert got.status == "none" and got.within in (2, "any") and not got.verified


def test_some_tiny_problems_have_a_divulged_plan():
    """The agreement above is not only about 'none'."""
    found = [name for name, make in TINY
             if exhaustive_divulged(make(), max_states=2).status == "found"]
    assert len(found) >= 3, found


def test_wheelchair_quiet_yard_needs_two_states():
    r = exhaustive_divulged(home_problem(2, 1), max_states=3)
    assert (r.status, r.states, r.optimal) == ("found", 2, True)
    assert [s["step"] for s in r.steps] == ["n=1", "n=2"]
    assert r.steps[-1]["variables"] is None and r.steps[-1]["candidates"] >= 1


def test_three_states_agree_on_a_random_problem():
    for seed in range(30):
        p = random_problem(seed, world_vertices=7)
        a = find_divulged(p, max_states=3)
        if a.status == "found" and a.states == 3:
            b = exhaustive_divulged(p, max_states=3)
            assert (b.status, b.states) == ("found", 3)
            return
    pytest.skip("no random problem needs three states")   # pragma: no cover


def test_deadline_gives_unknown():
    r = exhaustive_divulged(grid_problem(3, 3), max_states=3, deadline=Deadline(time.monotonic() - 1))
    assert r.status == "unknown" and r.states is None and not r.optimal
    assert r.message == "time limit reached"


def test_bad_bound():
    with pytest.raises(ValueError):
        exhaustive_divulged(grid_problem(1, 2), max_states=0)
