"""The observer as a type (``synth.model.observer``): what files and callers name becomes
one, the loader builds it, and the saver writes the same JSON as before."""

from __future__ import annotations

import json

import pytest

from synth.files.io import problem_from_json, problem_to_json
from synth.model.observer import (PERFECT, WORLD, FilterObserver, PerfectObserver,
                                  WorldObserver, as_observer)
from synth.model.pgraph import Filter, PGraph
from synth.model.problem import Problem

W = PGraph.build({"w0": "act", "w1": "obs", "w2": "act", "w3": "obs"}, ["w0"],
                 [("w0", "w1", "go"), ("w1", "w2", "ok"), ("w0", "w3", "stay")])
I = Filter.build(["q0", "q1"], ["q0"], [("q0", "q1", "go"), ("q1", "q1", "ok"),
                                         ("q0", "q0", "stay")])


def test_as_observer():
    assert as_observer("perfect") is PERFECT and as_observer("world") is WORLD
    assert as_observer(PERFECT) is PERFECT and as_observer(WORLD) is WORLD
    f = as_observer(I)
    assert f == FilterObserver(I) and f.filter is I and as_observer(f) is f
    for bad in ("filter", "Perfect", 1, None, W):
        with pytest.raises(ValueError, match="an observer is 'perfect', 'world'"):
            as_observer(bad)


def test_what_each_says():
    assert (PERFECT.perfect, WORLD.perfect, FilterObserver(I).perfect) == (True, False, False)
    assert (PERFECT.name, WORLD.name, FilterObserver(I).name) == ("perfect", "world", "filter")
    assert (PERFECT.described, WORLD.described, FilterObserver(I).described) == \
        ("'perfect'", "'world'", "an explicit filter")
    assert PerfectObserver() == PERFECT and WorldObserver() == WORLD
    assert PERFECT != WORLD and FilterObserver(I) != WORLD


def test_beliefs():
    inv = {"go": ["go"], "ok": ["ok"], "stay": ["stay"], "x": ["go", "stay"]}
    assert WORLD.initial(W) == {"w0"}
    assert WORLD.step(W, frozenset({"w0"}), "go", inv) == {"w1"}
    assert WORLD.step(W, frozenset({"w0"}), "x", inv) == {"w1", "w3"}
    assert WORLD.step(W, frozenset({"w0"}), "nothing", inv) == frozenset()
    f = FilterObserver(I)
    assert f.initial(W) == {"q0"}
    assert f.step(W, frozenset({"q0"}), "go") == {"q1"}
    assert f.step(W, frozenset({"q0", "q1"}), "ok", inv) == {"q1"}
    assert f.step(W, frozenset({"q1"}), "go") == frozenset()


def test_a_problem_holds_the_type():
    assert Problem(W, frozenset({"w2", "w3"})).observer is PERFECT
    assert Problem(W, frozenset({"w2", "w3"}), observer="world").observer is WORLD
    assert Problem(W, frozenset({"w2", "w3"}), observer=I).observer == FilterObserver(I)
    p = Problem(W, frozenset({"w2", "w3"})).with_(observer="world")
    assert p.observer is WORLD
    with pytest.raises(ValueError):
        Problem(W, frozenset({"w2", "w3"}), observer="perfct")


@pytest.mark.parametrize("observer", ["perfect", "world", I])
def test_files_round_trip(observer):
    p = Problem(W, frozenset({"w2", "w3"}), W, observer=observer)
    obj = problem_to_json(p)
    if isinstance(observer, str):
        assert obj["observer"] == observer
    else:
        assert obj["observer"]["initial"] == ["q0"] and obj["observer"]["vertices"] == \
            ["q0", "q1"]
    q = problem_from_json(json.loads(json.dumps(obj)))
    assert type(q.observer) is type(p.observer)
    if isinstance(observer, str):
        assert q.observer is p.observer
    else:
        assert q.observer.filter.vertices == I.vertices
        assert q.observer.filter.initial == I.initial
    assert problem_to_json(q) == obj
