"""Decoy covers and plans inside D (MODEL §4.2) against a naive attractor.

The oracle is written here, on the product W ⊗ D, without the library's
closure: a pair (w, d) is *good* iff w is a goal, or (an ``act`` vertex) some
action W allows at w, D allows at d, leads to a good pair, or (an ``obs``
vertex with at least one observation) every observation W emits at w is one D
has at d and leads to a good pair.  D is a decoy cover iff every pair that
L(W) ∩ L(D) reaches is good; a plan that solves (W, V_goal) lies inside D iff
the start is good.
"""

from __future__ import annotations

from functools import lru_cache

import pytest

from synth.inference.decoy import BOTTOM, inside_world, is_bottom, is_decoy, plan_inside
from synth.model.ops import sde, union
from synth.model.pgraph import ACT, OBS, PGraph
from synth.model.solves import solves
from synth.synthesis.pairs import sinks

from synth.bench.generators import pair_problem

from .test_pairs import candidates


def _step(G: PGraph, v, e):
    s = G.succ(v, e)
    return s[0] if s else None


def attractor(W: PGraph, D: PGraph, goal) -> tuple[set, set]:
    """(reachable pairs of W ⊗ D, good pairs), by fixpoint iteration."""
    (w0,), (d0,) = W.initial, D.initial
    reach, todo = {(w0, d0)}, [(w0, d0)]
    while todo:
        w, d = todo.pop()
        for e in W.labels_at(w):
            d2 = _step(D, d, e)
            if d2 is not None and (_step(W, w, e), d2) not in reach:
                reach.add((_step(W, w, e), d2))
                todo.append((_step(W, w, e), d2))
    good = {(w, d) for w, d in reach if w in goal}
    changed = True
    while changed:
        changed = False
        for w, d in reach - good:
            nxt = [(e, (_step(W, w, e), _step(D, d, e))) for e in W.labels_at(w)]
            if W.types[w] == ACT:
                ok = any(d2[1] is not None and d2 in good for _, d2 in nxt)
            else:
                ok = bool(nxt) and all(d2[1] is not None and d2 in good for _, d2 in nxt)
            if ok:
                good.add((w, d))
                changed = True
    return reach, good


def _inside(W: PGraph, Q: PGraph, D: PGraph) -> bool:
    """L(Q) ∩ L(W) ⊆ L(D), by a joint search of the three graphs."""
    (w0,), (q0,), (d0,) = W.initial, Q.initial, D.initial
    seen, todo = {(w0, q0, d0)}, [(w0, q0, d0)]
    while todo:
        w, q, d = todo.pop()
        for e in Q.labels_at(q):
            w2 = _step(W, w, e)
            if w2 is None:
                continue
            d2 = _step(D, d, e)
            if d2 is None:
                return False
            t = (w2, _step(Q, q, e), d2)
            if t not in seen:
                seen.add(t)
                todo.append(t)
    return True


@lru_cache(maxsize=None)
def _cases(seed: int):
    problem, found = candidates(seed, "perfect", "divulged")
    if found is None:
        return problem, []
    ds, _ = found
    return problem, ds


@pytest.mark.parametrize("seed", range(12))
def test_is_decoy_and_plan_inside_agree_with_the_attractor(seed):
    problem, ds = _cases(seed)
    W, goal = problem.world, problem.goal
    assert ds, seed
    inside = 0
    for D in ds + [W]:
        reach, good = attractor(W, D, goal)
        (w0,), (d0,) = W.initial, D.initial
        assert is_decoy(W, D, goal) == (reach <= good), (seed, D)
        Q = plan_inside(W, D, goal)
        assert (Q is not None) == ((w0, d0) in good), (seed, D)
        if Q is not None:
            assert solves(W, goal, Q, sinks(Q)).ok and _inside(W, Q, D), (seed, D)
            inside += 1
    assert inside > 0


def test_the_examples_mix_decoys_and_not():
    """The cases above are not one-sided: some D are decoys, some hold a plan but
    are not decoys, some hold none."""
    kinds = set()
    for seed in range(12):
        problem, ds = _cases(seed)
        for D in ds:
            reach, good = attractor(problem.world, D, problem.goal)
            (w0,), (d0,) = problem.world.initial, D.initial
            start = (w0, d0) in good
            kinds.add((reach <= good, start))
    assert {(True, True), (False, True), (False, False)} <= kinds


@pytest.mark.parametrize("seed", range(8))
def test_solving_plans_and_their_unions_are_decoys(seed):
    problem = pair_problem(seed, "perfect", "divulged")
    W, goal = problem.world, problem.goal
    _, ds = _cases(seed)
    plans = [D for D in ds if solves(W, goal, D, sinks(D)).ok]
    for P in plans[:6]:
        assert is_decoy(W, P, goal)
    for P, Q in zip(plans[:5], plans[1:6]):
        assert is_decoy(W, sde(union(P, Q)), goal)


def test_an_observation_d_lacks_is_red():
    W = PGraph.build({"s": ACT, "o": OBS, "g": ACT, "h": ACT}, ["s"],
                     [("s", "o", "go"), ("o", "g", "ok"), ("o", "h", "bad")])
    # D takes "go" but expects only "ok": the observation "bad" leaves D
    D = PGraph.build({"a": ACT, "b": OBS, "c": ACT}, ["a"], [("a", "b", "go"), ("b", "c", "ok")])
    assert not is_decoy(W, D, {"g"}) and plan_inside(W, D, {"g"}) is None
    # even when both outcomes are goals: D does not say what the robot does after "bad"
    assert not is_decoy(W, D, {"g", "h"}) and plan_inside(W, D, {"g", "h"}) is None
    full = PGraph.build({"a": ACT, "b": OBS, "c": ACT}, ["a"],
                        [("a", "b", "go"), ("b", "c", "ok"), ("b", "c", "bad")])
    assert is_decoy(W, full, {"g", "h"})
    Q = plan_inside(W, full, {"g", "h"})
    assert Q is not None and solves(W, frozenset({"g", "h"}), Q, sinks(Q)).ok


def test_inside_world_marks_what_leaves_d():
    W = PGraph.build({"s": ACT, "o": OBS, "g": ACT, "x": OBS}, ["s"],
                     [("s", "o", "go"), ("o", "g", "ok"), ("s", "x", "jump"), ("x", "s", "back")])
    D = PGraph.build({"a": ACT, "b": OBS, "c": ACT}, ["a"], [("a", "b", "go"), ("b", "c", "ok")])
    G, goals = inside_world(W, D, {"g"})
    assert G.initial == {("s", "a")} and goals == {("g", "c")}
    assert G.succ(("s", "a"), "jump") == ((BOTTOM, OBS),) and G.types[(BOTTOM, OBS)] == OBS
    assert G.succ(("s", "a"), "go") == (("o", "b"),)
    assert (BOTTOM, ACT) not in G.vertices
    assert repr(BOTTOM) == "⊥"


def test_bad_tags_are_avoided_and_labels_advance():
    """With a tag that counts the steps, ``bad`` forbids reaching the goal late."""
    W = PGraph.build({"s": ACT, "o": OBS, "t": ACT, "p": OBS, "g": ACT}, ["s"],
                     [("s", "o", "short"), ("o", "g", "ok"),
                      ("s", "p", "long"), ("p", "t", "ok"), ("t", "o", "short")])
    count = lambda tag, e: 0 if tag is None else tag + 1  # noqa: E731
    G, goals = inside_world(W, W, {"g"}, label=count)
    assert G.initial == {("s", "s", 0)} and ("g", "g", 2) in G.vertices
    Q = plan_inside(W, W, {"g"}, label=count, bad=lambda tag: tag > 2)
    (q0,) = Q.initial
    assert Q is not None and Q.succ(q0, "short")
    assert plan_inside(W, W, {"g"}, label=count, bad=lambda tag: tag >= 2) is None


def test_plan_inside_follows_every_branch_past_a_goal():
    W = PGraph.build({"s": ACT, "o": OBS, "g": ACT, "h": ACT, "p": OBS, "g2": ACT}, ["s"],
                     [("s", "o", "go"), ("o", "g", "ok"), ("o", "h", "bad"),
                      ("h", "p", "fix"), ("p", "g2", "ok")])
    Q = plan_inside(W, W, {"g", "g2"})
    assert Q is not None and solves(W, frozenset({"g", "g2"}), Q, sinks(Q)).ok
    assert len(Q.vertices) == 6


def test_labels_see_the_events():
    """A tag holding the events seen so far: a plan may not use ``long``."""
    W = PGraph.build({"s": ACT, "o": OBS, "p": OBS, "g": ACT}, ["s"],
                     [("s", "o", "short"), ("o", "g", "ok"), ("s", "p", "long"), ("p", "g", "ok")])
    seen = lambda tag, e: frozenset() if tag is None else tag | {e}  # noqa: E731
    Q = plan_inside(W, W, {"g"}, label=seen, bad=lambda tag: "long" in tag)
    (q0,) = Q.initial
    assert Q.labels_at(q0) == {"short"}
    assert plan_inside(W, W, {"g"}, label=seen, bad=lambda tag: "ok" in tag) is None


def test_bottom_survives_pickling():
    import pickle
    assert pickle.loads(pickle.dumps(BOTTOM)) is BOTTOM
    assert pickle.loads(pickle.dumps((BOTTOM, OBS))) == (BOTTOM, OBS)


def test_is_bottom_names_the_two_sinks_of_the_derived_world_only():
    assert is_bottom((BOTTOM, "act")) and is_bottom((BOTTOM, "obs"))
    assert not is_bottom((BOTTOM, "act", "bad"))
    assert not is_bottom(("BOTTOM", "act")) and not is_bottom(BOTTOM) and not is_bottom("w")
