"""``synth.deadline.Deadline``: a time limit as a value.  A fake clock (one value per
look) makes every answer exact; no test measures time."""

from __future__ import annotations

import time

import pytest
from hypothesis import given, settings, strategies as st

from synth.deadline import NO_DEADLINE, Deadline
from synth.errors import Timeout


@pytest.fixture
def clock(monkeypatch):
    """Set ``clock.now``; ``time.monotonic`` answers it."""
    class Clock:
        now = 100.0
        looks = 0

        def __call__(self):
            self.looks += 1
            return self.now
    c = Clock()
    monkeypatch.setattr(time, "monotonic", c)
    return c


def test_no_limit():
    d = Deadline.after(None)
    assert d == NO_DEADLINE == Deadline() and d.end is None and not d.limited
    assert d.remaining() is None and not d.expired()
    d.check("anything")
    assert d.child(5.0).end is not None and d.child(None) is d
    assert d.child(fraction=0.5) is d and d.extended(3.0) is d


def test_after_remaining_expired(clock):
    d = Deadline.after(10.0)
    assert d == Deadline(110.0) and d.limited
    assert d.remaining() == 10.0 and not d.expired()
    clock.now = 110.0
    assert d.remaining() == 0.0 and not d.expired()       # at the end: not yet past it
    d.check("phase")
    clock.now = 110.5
    assert d.remaining() == 0.0 and d.expired()
    with pytest.raises(Timeout) as e:
        d.check("building the sat model")
    assert e.value.phase == "building the sat model"
    assert str(e.value) == "time limit reached while building the sat model"


def test_each_question_looks_at_the_clock_once(clock):
    d = Deadline(105.0)
    for ask in (d.remaining, d.expired, lambda: d.check("x")):
        before = clock.looks
        ask()
        assert clock.looks == before + 1
    before = clock.looks
    NO_DEADLINE.expired(), NO_DEADLINE.remaining(), NO_DEADLINE.check("x")
    assert clock.looks == before


def test_child_deadlines(clock):
    d = Deadline(110.0)
    assert d.child(5.0) == Deadline(105.0)
    assert d.child(50.0) == d                          # never past the parent
    assert d.child(None) is d
    assert d.child(fraction=0.5) == Deadline(105.0)
    assert d.child(fraction=0.0) == Deadline(100.0)
    assert d.child(fraction=1.0) == Deadline(110.0)
    clock.now = 120.0                                  # past the parent: a child is past too
    assert d.child(fraction=0.5) == Deadline(120.0) and d.child(fraction=0.5).remaining() == 0
    with pytest.raises(ValueError, match="^a child deadline takes seconds or a fraction, "
                                         "not both$"):
        d.child(1.0, fraction=0.5)
    for bad in (-0.1, 1.5):
        with pytest.raises(ValueError, match="^a fraction is between 0 and 1$"):
            d.child(fraction=bad)


def test_of():
    assert Deadline.of(None) is NO_DEADLINE
    d = Deadline(3.0)
    assert Deadline.of(d) is d
    for bad in (3.0, 3, "3"):
        with pytest.raises(TypeError) as e:
            Deadline.of(bad)
        assert str(e.value) == f"a deadline is a Deadline or None, not {type(bad).__name__}"


def test_extended(clock):
    assert Deadline(110.0).extended(5.0) == Deadline(115.0)
    clock.now = 200.0
    assert Deadline(110.0).extended(5.0) == Deadline(205.0)   # past: the grace starts now


def test_frozen():
    with pytest.raises(AttributeError):
        Deadline(1.0).end = 2.0


@settings(max_examples=200, deadline=None)
@given(end=st.floats(-1e6, 1e6), now=st.floats(-1e6, 1e6),
       seconds=st.floats(0, 1e6), fraction=st.floats(0, 1))
def test_laws(end, now, seconds, fraction):
    real = time.monotonic
    try:
        time.monotonic = lambda: now
        d = Deadline(end)
        assert d.expired() == (now > end)
        assert d.remaining() == max(0.0, end - now)
        assert d.child(seconds).end <= end and d.child(seconds).end <= now + seconds
        c = d.child(fraction=fraction)
        assert c.end <= max(end, now) + 1e-6 and c.end >= now
        assert d.extended(seconds).end == max(now, end) + seconds
    finally:
        time.monotonic = real


def test_the_loaders_and_models_take_a_deadline():
    from synth.bench.families import home_problem
    from synth.encodings.instance import build_instance
    with pytest.raises(Timeout, match="building the instance"):
        build_instance(home_problem(5, 5).with_(observer="world"), Deadline(time.monotonic() - 1))
    assert build_instance(home_problem(2, 2), NO_DEADLINE).problem is not None
