"""``solves`` on arrays gives the reference's verdict (MODEL §2, §2.1).

For a plan and a world with at most one target per (vertex, label),
:func:`synth.model.solves.solves` decides on the arrays of P ⊗ W
(:func:`synth.model.fast_solves.joint_verdict`).  On random pairs (a plan
drawn freely, or cut out of the world so that the search goes deep) the
verdict is the reference's to the witness, state and event, for both
solution concepts, with one or both graphs array-backed; each failure's
witness is checked against its definition by an independent search.
"""

from __future__ import annotations

from collections import deque

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from synth.model.arrays import ArrayPGraph, arrays_of
from synth.model.ops import reached
from synth.model.pgraph import ACT, OBS, PGraph
from synth.model.problem import SOLUTIONS, STRONG_CYCLIC
from synth.model.solves import solves

from tests.strategies import pgraphs

SETTINGS = settings(max_examples=200, deadline=None,
                    suppress_health_check=[HealthCheck.too_slow])

LABELS = dict(actions=("a", "b", "c"), observations=("x", "y"))


def second_initial(draw, g: PGraph) -> PGraph:
    """``g``, sometimes with a second initial vertex of the same type."""
    t = g.initial_type
    more = [v for v in g.vertices if g.types[v] == t and v not in g.initial]
    if more and draw(st.booleans()):
        return g.replace(initial=g.initial | {draw(st.sampled_from(more))})
    return g


@st.composite
def problems(draw):
    w = draw(pgraphs(min_vertices=1, max_vertices=16, state_determined=True, **LABELS))
    if draw(st.integers(0, 3)):
        # a plan inside W (most of W's actions, all its observations or most), so that
        # the search goes deep; its dead ends terminal
        every_obs = draw(st.booleans())
        keep = [(e.source, e.target, x) for e in w.edges for x in sorted(e.labels)
                if (every_obs and w.types[e.source] == OBS) or draw(st.integers(0, 5))]
        p = PGraph.build(dict(w.types), w.initial, keep, actions=w.actions,
                         observations=w.observations)
        terminal = {v for v in p.vertices if not p.out(v)}
    else:
        p = draw(pgraphs(min_vertices=1, max_vertices=10, state_determined=True,
                         initial_type=w.initial_type if draw(st.integers(0, 4)) else None,
                         **LABELS))
        terminal = set()
    w, p = second_initial(draw, w), second_initial(draw, p)
    goal = draw(st.sets(st.sampled_from(w.vertices), max_size=5))
    terminal |= draw(st.sets(st.sampled_from(p.vertices), max_size=3))
    if draw(st.integers(0, 3)):
        goal |= {v for v in terminal if v in w.types}          # fewer terminal failures
    return w, frozenset(goal), p, frozenset(terminal)


def successors(w, p, state):
    q, v = state
    return [(q2, v2) for x, qs in p.out(q).items() for q2 in qs for v2 in w.out(v).get(x, ())]


def reachable(w, p, start, through) -> set:
    seen, queue = {start}, deque([start])
    while queue:
        s = queue.popleft()
        if not through(s):
            continue
        for t in successors(w, p, s):
            if t not in seen:
                seen.add(t)
                queue.append(t)
    return seen


def check_witness(w, goal, p, terminal, s) -> None:
    """The failure ``s`` is what its reason says, at a state its witness reaches."""
    q, v = s.state
    assert q in reached(p, s.witness) and v in reached(w, s.witness)
    prow, wrow = p.out(q), w.out(v)
    if s.reason == "unsafe-action":
        assert p.types[q] == ACT and s.event in prow and s.event not in wrow
    elif s.reason == "unhandled-observation":
        assert p.types[q] == OBS and q not in terminal and s.event in wrow
        assert s.event not in prow
    elif s.reason == "terminal-not-goal":
        assert q in terminal and v not in goal
    elif s.reason == "dead-end":
        assert q not in terminal and not successors(w, p, s.state)
    elif s.reason == "cycle":
        inner = lambda t: t[0] not in terminal                # noqa: E731
        assert any(s.state in reachable(w, p, t, inner) and inner(t)
                   for t in successors(w, p, s.state))
    elif s.reason == "goal-unreachable":
        found = reachable(w, p, s.state, lambda t: t[0] not in terminal)
        assert not any(t[0] in terminal for t in found)
    else:
        assert s.reason == "type-mismatch" and s.witness == ()


@pytest.mark.parametrize("solution", SOLUTIONS)
@SETTINGS
@given(problems(), st.sampled_from(["both", "world", "plan"]))
def test_solves_on_arrays_is_the_reference(solution, problem, backed):
    w, goal, p, terminal = problem
    fw = ArrayPGraph(arrays_of(w)) if backed in ("both", "world") else w
    fp = ArrayPGraph(arrays_of(p)) if backed in ("both", "plan") else p
    fast = solves(fw, goal, fp, terminal, solution)
    assert fast == solves(w, goal, p, terminal, solution)
    if not fast.ok:
        check_witness(w, goal, p, terminal, fast)


def test_a_cycle_and_a_state_that_reaches_no_terminal():
    w = PGraph.build({"s": ACT, "o": OBS, "g": ACT, "t": ACT}, ["s"],
                     [("s", "o", "go"), ("o", "s", "back"), ("o", "g", "win"),
                      ("g", "o", "go")])
    p = PGraph.build({"s": ACT, "o": OBS, "g": ACT}, ["s"],
                     [("s", "o", "go"), ("o", "s", "back"), ("o", "g", "win"),
                      ("g", "o", "go")])
    fw, fp = ArrayPGraph(arrays_of(w)), ArrayPGraph(arrays_of(p))
    strong = solves(fw, ["g"], fp, [])
    assert (strong.reason, strong.witness, strong.state) == ("cycle", (), ("s", "s"))
    cyclic = solves(fw, ["g"], fp, [], STRONG_CYCLIC)
    assert (cyclic.reason, cyclic.state) == ("goal-unreachable", ("s", "s"))
    assert solves(fw, ["g"], fp, ["g"], STRONG_CYCLIC).ok


def test_initial_types_that_differ():
    w = ArrayPGraph(arrays_of(PGraph.build({"s": ACT}, ["s"], [])))
    p = ArrayPGraph(arrays_of(PGraph.build({"q": OBS}, ["q"], [])))
    assert solves(w, [], p, []) == solves(w.replace(), [], p.replace(), [])
    assert solves(w, [], p, []).reason == "type-mismatch"


def test_deep_witnesses():
    """From s the terminal g is reachable; from t (after go, y) only a loop: the cycle and
    the unreachable terminal are both met there, with that witness."""
    types = {"s": ACT, "o": OBS, "g": ACT, "t": ACT, "q": OBS}
    edges = [("s", "o", "go"), ("o", "g", "x"), ("o", "t", "y"), ("t", "q", "go"),
             ("q", "t", "y")]
    w = ArrayPGraph(arrays_of(PGraph.build(types, ["s"], edges)))
    p = ArrayPGraph(arrays_of(PGraph.build(types, ["s"], edges)))
    for solution, reason in (("strong", "cycle"), (STRONG_CYCLIC, "goal-unreachable")):
        s = solves(w, ["g"], p, ["g"], solution)
        assert (s.reason, s.witness, s.state) == (reason, ("go", "y"), ("t", "t"))
        assert s == solves(w.replace(), ["g"], p.replace(), ["g"], solution)


def test_missing_labels_include_a_label_outside_h_alphabet():
    """``missing_labels``: at each pair (gs[i], hs[i]), G's labels that H lacks there,
    also a label H's alphabet does not have at all."""
    import numpy as np

    from synth.model.fast_solves import missing_labels
    G = arrays_of(PGraph.build({"s": ACT, "o": OBS, "t": OBS}, ["s"],
                               [("s", "o", "a"), ("s", "t", "b"), ("s", "t", "c")]))
    H = arrays_of(PGraph.build({"s": ACT, "o": OBS}, ["s"], [("s", "o", "a"), ("s", "o", "c")]))
    assert "b" in G.labels and "b" not in H.labels
    gs = np.array([G.names.index("s"), G.names.index("o")])
    hs = np.array([H.names.index("s"), H.names.index("o")])
    i, x = missing_labels(G, H, gs, hs)
    assert list(zip(i.tolist(), [G.labels[k] for k in x.tolist()])) == [(0, "b")]
