"""The any-size step (MODEL §4's facts) in three independent encodings.

``SatReachedSets`` (CNF, completion + lazy loop formulas), ``CpSatReachedSets``
(CP-SAT, integer ranks under enforcement literals) and ``IlpReachedSets``
(MIP, MTZ ranks with big-M) decide whether a reached set R of
M = W ⊗ h⁻¹⟨SDE(I)⟩ exists.  They must agree on every random problem, each
realised D_R must pass :func:`synth.inference.verify.verify` (which shares no code
with them), and ``find_divulged`` must give the same status and minimum
whichever encoding runs it — now that the any-size step is the encoding's
own, that is a real cross-check.
"""

from __future__ import annotations

from synth.deadline import Deadline

import json
import time
from collections import Counter

import pytest

import synth.encodings.sat as sat_module
from synth.encodings.cpsat import CpSatReachedSets
from synth.encodings.ilp import IlpReachedSets
from synth.encodings.instance import build_instance, realise_reached_set
from synth.encodings.sat import SatReachedSets
from synth.bench.generators import random_problem
from synth.files.io import pgraph_to_json, problem_to_json
from synth.synthesis.divulged import find_divulged
from synth.inference.verify import trim_to_world, verify

from .test_cpsat import loop_problem
from .test_synthesis import CONTRA, contradictory_problem

CLASSES = (SatReachedSets, CpSatReachedSets, IlpReachedSets)
FLAGS = [(False, False), (True, False), (False, True), (True, True)]  # (plausible, allow_equal)


def problem_for(seed: int):
    """A random problem with an explicit (``filter``) or ``world`` observer."""
    return random_problem(seed, world_vertices=5 + seed % 3, actions=("a", "b", "c"),
                          branching=3, observer=("world", "filter")[seed % 2],
                          scope=("divulged", "executed")[(seed // 2) % 2],
                          stipulations=1 + seed % 2,
                          disclosure="merge" if seed % 3 == 0 else "identity")


def reproducer(problem, **kw) -> str:
    return json.dumps({"problem": problem_to_json(problem), "args": kw})


def _founded(inst, R) -> bool:
    """Every state of R is reached from M's start through R (written here)."""
    g = inst.model
    seen, stack = {g.initial}, [g.initial]
    while stack:
        s = stack.pop()
        for k in g.outgoing[s]:
            t = g.edges[k][2]
            if t in R and t not in seen:
                seen.add(t)
                stack.append(t)
    return seen == R


# ------------------------------------------------- the three classes directly


def test_classes_agree_and_realisations_verify():
    outcomes: Counter = Counter()
    cyclic = 0
    for seed in range(40):
        problem = problem_for(seed)
        inst = build_instance(problem)
        cyclic += not inst.model.acyclic
        for plausible, allow_equal in FLAGS:
            kw = dict(seed=seed, plausible=plausible, allow_equal=allow_equal)
            answers = []
            for cls in CLASSES:
                rs = cls(inst, plausible=plausible, allow_equal=allow_equal)
                r = rs.solve()
                if r:
                    R = rs.R
                    assert inst.model_plan <= R and _founded(inst, R), reproducer(problem, **kw)
                    D = trim_to_world(problem.world, rs.realise())
                    ver = verify(problem, D, plausible=plausible, allow_equal=allow_equal)
                    assert ver.ok, reproducer(problem, **kw, cls=cls.__name__,
                                              failures=list(ver.failures))
                else:
                    assert r is False
                    core = rs.core_selectors()
                    assert set(core) <= set(rs.selectors)
                    assert rs.solve(None, core) is False, \
                        reproducer(problem, **kw, cls=cls.__name__, core=str(core))
                # with one stipulation only, and with none
                first = [k for k in rs.selectors if k[0] == 0]
                answers.append((r, rs.solve(None, first), rs.solve(7, [])))
                rs.close()
            assert len(set(answers)) == 1, reproducer(problem, **kw, answers=answers)
            outcomes[answers[0][0]] += 1
    assert outcomes[True] >= 20 and outcomes[False] >= 20, outcomes
    assert cyclic >= 10, cyclic


@pytest.mark.parametrize("cls", CLASSES, ids=lambda c: c.__name__)
def test_ranks_reject_an_unreachable_cycle(cls):
    # o3 is reached only through a and o1: with "not o1" the cycle w1 <-> o3
    # would be its only support, and it is not reachable from the start.
    inst = build_instance(loop_problem("not o1", "o2 -> o3"))
    assert not inst.model.acyclic
    assert cls(inst, allow_equal=True).solve() is False
    # without "not o1" R goes round through a, really reaching o3
    inst = build_instance(loop_problem("o2 -> o3"))
    rs = cls(inst)
    assert rs.solve() is True
    assert _founded(inst, rs.R)
    assert "o3" in {inst.model.states[m][0] for m in rs.R}


@pytest.mark.parametrize("cls", CLASSES, ids=lambda c: c.__name__)
def test_strictness_needs_an_escape_and_plausible_stays_green(cls):
    from .test_cpsat import fork_problem
    inst = build_instance(fork_problem(observer="world"))
    assert inst.model_escapes
    rs = cls(inst)
    assert rs.solve() is True and rs.R & inst.model_escapes
    # the plan alone: allow_equal admits R = the plan's states
    assert cls(inst, allow_equal=True).solve() is True
    # the escape b leads to o2, g2 (green: both goals), so plausible still holds
    assert cls(inst, plausible=True).solve() is True
    # a stipulation that forbids o2 everywhere leaves no dilution
    inst2 = build_instance(fork_problem("not o2", observer="world"))
    assert cls(inst2).solve() is False
    assert cls(inst2, allow_equal=True).solve() is True


@pytest.mark.parametrize("cls", CLASSES[1:], ids=lambda c: c.__name__)
def test_deadline_in_the_past_is_unknown(cls):
    inst = build_instance(problem_for(1))
    rs = cls(inst)
    assert rs.solve(deadline=Deadline(time.monotonic() - 1)) is None
    assert rs.solve(deadline=Deadline(time.monotonic() + 30)) in (True, False)


@pytest.mark.parametrize("cls", CLASSES, ids=lambda c: c.__name__)
def test_realise_is_the_shared_function(cls):
    inst = build_instance(loop_problem("o2 -> o3"))
    rs = cls(inst)
    assert rs.solve() is True
    D = rs.realise()
    assert pgraph_to_json(D) == pgraph_to_json(realise_reached_set(inst, rs.R))
    assert set(D.vertices) == {inst.model.states[m] for m in rs.R}


# ------------------------------------------------------------- the driver


def test_find_divulged_agrees_across_encodings():
    outcomes: Counter = Counter()
    for seed in range(40):
        problem = problem_for(seed)
        plausible, allow_equal = seed % 4 == 1, seed % 5 == 2
        got = {}
        for encoding in ("sat", "cpsat", "ilp"):
            r = find_divulged(problem, encoding=encoding, plausible=plausible,
                              allow_equal=allow_equal)
            assert r.encoding == encoding
            if r.status == "found":
                ver = verify(problem, r.divulged, plausible=plausible, allow_equal=allow_equal)
                assert ver.ok and len(r.divulged.vertices) == r.states
            named = frozenset(item["stipulation"] for item in r.explanation)
            got[encoding] = (r.status, r.states, r.within, r.optimal, named)
        assert len(set(got.values())) == 1, \
            reproducer(problem, seed=seed, plausible=plausible, allow_equal=allow_equal,
                       got={k: [str(x) for x in v] for k, v in got.items()})
        outcomes[got["sat"][0]] += 1
    assert outcomes["found"] >= 10 and outcomes["none"] >= 10, outcomes


@pytest.mark.parametrize("encoding", ["cpsat", "ilp"])
def test_driver_uses_the_encodings_own_reached_sets(encoding, monkeypatch):
    def refuse(*a, **kw):
        raise AssertionError("SatReachedSets used by a non-sat encoding")

    monkeypatch.setattr(sat_module, "SatReachedSets", refuse)
    problem = problem_for(4)
    r = find_divulged(problem, encoding=encoding)
    assert r.status in ("found", "none")
    cls = {"cpsat": CpSatReachedSets, "ilp": IlpReachedSets}[encoding]
    step = r.steps[0]
    assert step["step"] == "any size"
    assert step["variables"] == cls(build_instance(problem)).size[0]


@pytest.mark.parametrize("encoding", ["cpsat", "ilp"])
def test_explanation_at_any_size(encoding):
    r = find_divulged(contradictory_problem(CONTRA, "world"), encoding=encoding)
    assert r.status == "none" and r.within == "any"
    named = sorted({item["stipulation"] for item in r.explanation}, key=CONTRA.index)
    assert named == ["w1 -> w3", "w1 -> not w3"]
    for item in r.explanation:
        assert set(item) == {"stipulation", "observer_state"}
