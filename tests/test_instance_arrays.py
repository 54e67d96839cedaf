"""The instance views of an array-backed world equal the reference views (MODEL §4).

``build_instance`` explores an :class:`~synth.model.arrays.ArrayPGraph` world
on its arrays (synth/encodings/instance_arrays.py) and a plain p-graph on
its dicts; on random problems of every observer kind, both scopes, with and
without a plan, every view must be the same: states in the same order, edges
in the same order, the same rows.
"""

from __future__ import annotations

import dataclasses
import time

import pytest

from synth.bench.families import corridor_problem, grid_problem, home_problem
from synth.bench.generators import random_problem
from synth.deadline import Deadline
from synth.encodings.instance import Clock, build_instance
from synth.encodings.instance_arrays import explore_world, world_index
from synth.errors import Timeout
from synth.model.arrays import ArrayPGraph, arrays_of
from synth.model.observer import as_observer
from synth.model.pgraph import PGraph


def _views(inst) -> dict:
    """Everything an encoding or search reads of an instance, as plain values."""
    g = inst.model
    return {
        "events": inst.events, "is_action": inst.is_action, "initial_act": inst.initial_act,
        "joint": (inst.joint.states, inst.joint.edges), "escapes": inst.escapes,
        "model": None if g is None else (g.states, g.edges, g.outgoing, g.incoming),
        "model_plan": inst.model_plan, "model_escapes": inst.model_escapes,
        "checked": inst.checked, "green": inst.green,
        "world_steps": dict(inst.world_steps), "world_posts": dict(inst.world_posts),
        "world_graph": (inst.world_graph.states, inst.world_graph.edges),
        "plan_observer": dataclasses.astuple(inst.plan_observer),
        "stream_classes": dataclasses.astuple(inst.stream_classes),
        "spine": inst.spine, "estimate_groups": inst.estimate_groups,
    }


def _on_arrays(p):
    return dataclasses.replace(p, world=ArrayPGraph(arrays_of(p.world)))


CASES = [(seed, observer, scope, disclosure)
         for seed in range(40)
         for observer, scope, disclosure in [("perfect", "divulged", "identity"),
                                             ("world", "divulged", "merge"),
                                             ("world", "executed", "identity"),
                                             ("filter", "divulged", "merge"),
                                             ("filter", "executed", "merge")]]


@pytest.mark.parametrize("seed,observer,scope,disclosure", CASES)
def test_array_views_equal_reference_views(seed, observer, scope, disclosure):
    p = random_problem(seed, world_vertices=4 + seed % 9, actions=("a", "b", "c"),
                       observer=observer, scope=scope, disclosure=disclosure)
    q = _on_arrays(p)
    assert not isinstance(p.world, ArrayPGraph) and isinstance(q.world, ArrayPGraph)
    ref, new = build_instance(p), build_instance(q)
    assert ref.arrays is None and new.arrays is not None     # the two paths did run
    assert _views(new) == _views(ref)
    if seed % 4 == 0:                                     # without a plan (find-pair)
        ref0 = build_instance(dataclasses.replace(p, plan=None, terminal=None))
        new0 = build_instance(dataclasses.replace(q, plan=None, terminal=None))
        assert _views(new0) == _views(ref0)


def test_rows_are_read_lazily_and_cover_every_vertex():
    """The array rows are a mapping over all of W's vertices, each made when asked."""
    p = _on_arrays(random_problem(3, world_vertices=10, observer="world"))
    inst = build_instance(p)
    steps = inst.world_steps
    assert len(steps) == len(p.world.vertices) and set(steps) == set(p.world.vertices)
    w = next(iter(p.world.vertices))
    assert steps[w] is steps[w]
    assert [inst.events[e] for e, _, _ in steps[w]] == sorted(p.world.labels_at(w))


def test_a_world_with_two_targets_on_a_label_takes_the_reference_path():
    """Only plainly state-determined array worlds are explored on arrays."""
    W = PGraph.build({"s": "act", "o": "obs", "t": "obs", "u": "act"}, ["s"],
                     [("s", "o", "a"), ("o", "s", "x"), ("t", "s", "y"), ("t", "u", "y")])
    p = random_problem(0, world_vertices=4)
    A = arrays_of(W)
    assert not A.single_targets
    q = dataclasses.replace(p, world=ArrayPGraph(A), goal=frozenset({"o"}), plan=None, terminal=None,
                            stipulations=(), groups={})
    assert build_instance(q).arrays is None


@pytest.mark.parametrize("observer", ["perfect", "world"])
@pytest.mark.parametrize("make", [lambda: home_problem(3, 2, seed=1),
                                  lambda: corridor_problem(4, 1, seed=2),
                                  lambda: grid_problem(3, 3, seed=0)])
def test_array_views_equal_reference_views_on_the_families(make, observer):
    p = dataclasses.replace(make(), observer=as_observer(observer))
    assert _views(build_instance(_on_arrays(p))) == _views(build_instance(p))


def test_an_action_that_no_edge_carries_has_no_event_number():
    """W's alphabet may name a label no edge carries: it is no event, and the views agree."""
    p = random_problem(5, world_vertices=8, observer="world")
    W = p.world
    extra = PGraph.build(dict(W.types), W.initial, [(e.source, e.target, sorted(e.labels))
                                                   for e in W.edges],
                         actions=set(W.actions) | {"a_unused"}, observations=W.observations,
                         groups={g: sorted(m) for g, m in W.groups.items()})
    q = dataclasses.replace(p, world=extra)
    assert "a_unused" in arrays_of(extra).labels and "a_unused" not in extra.events
    assert _views(build_instance(_on_arrays(q))) == _views(build_instance(q))


def test_exploring_on_arrays_counts_each_state_on_the_clock():
    """The array exploration ticks the clock once per state it reaches, so a time limit
    stops it (a clean Timeout) like the reference's exploration."""
    p = _on_arrays(random_problem(7, world_vertices=10, observer="world"))
    X = build_instance(p).arrays
    running = Clock(Deadline(time.monotonic() + 3600), "exploring", every=10 ** 9)
    states, _ = explore_world(X, running)
    assert running.n == len(states) > 1
    with pytest.raises(Timeout, match="while exploring"):
        explore_world(X, Clock(Deadline(time.monotonic() - 1), "exploring", every=1))


def test_world_index_numbers_labels_no_edge_carries_minus_one():
    """``world_index``: None for a plain p-graph; a label of the alphabet that no edge
    carries has event and image -1, also in a world with no events at all."""
    W = PGraph.build({"s": "act"}, ["s"], [], actions={"a"})
    assert world_index(W, (), (), ()) is None
    X = world_index(ArrayPGraph(arrays_of(W)), (), (), ())
    assert X.event.tolist() == [-1] and X.image.tolist() == [-1]
    p = random_problem(5, world_vertices=8, observer="world")
    V = PGraph.build(dict(p.world.types), p.world.initial,
                     [(e.source, e.target, sorted(e.labels)) for e in p.world.edges],
                     actions=set(p.world.actions) | {"a_unused"},
                     observations=p.world.observations)
    events = tuple(sorted(V.events))
    Y = world_index(ArrayPGraph(arrays_of(V)), events, ("x",), (0,) * len(events))
    labels = arrays_of(V).labels
    assert [Y.event[k] for k, x in enumerate(labels) if x == "a_unused"] == [-1]
    assert [Y.image[k] for k, x in enumerate(labels) if x == "a_unused"] == [-1]
