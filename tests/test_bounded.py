"""The families written once for every encoding (``synth.encodings.bounded``)."""

from __future__ import annotations

import pytest

from synth.encodings.bounded import BoundedEncoding, ReachedSets
from synth.encodings.cpsat import CpSatEncoding, CpSatReachedSets
from synth.encodings.ilp import IlpEncoding, IlpReachedSets
from synth.encodings.instance import build_instance
from synth.encodings.sat import SatEncoding, SatReachedSets
from synth.model.pgraph import PGraph
from synth.model.problem import Problem

BOUNDED = [SatEncoding, CpSatEncoding, IlpEncoding]


def _everything_planned():
    """W: s –a→ g, and P = W: L(P) ∩ L(W) = L(W), so no D is strictly larger."""
    W = PGraph.build({"s": "act", "g": "obs"}, ["s"], [("s", "g", "a")])
    return Problem(W, frozenset({"g"}), plan=W, terminal=frozenset({"g"}))


@pytest.mark.parametrize("cls", BOUNDED)
def test_the_three_encodings_share_the_base(cls):
    assert issubclass(cls, BoundedEncoding)
    for rs in (SatReachedSets, CpSatReachedSets, IlpReachedSets):
        assert issubclass(rs, ReachedSets)


@pytest.mark.parametrize("cls", BOUNDED)
def test_strictness_without_an_escape_is_unsatisfiable(cls):
    inst = build_instance(_everything_planned())
    assert not inst.escapes
    for n in (2, 3):
        enc = cls(inst, n)
        assert enc.solve() is False
        enc.close()
        enc = cls(inst, n, allow_equal=True)
        assert enc.solve() is True
        D = enc.decode()
        assert D["delta"] == {(0, 0): 1} and D["act"] == [True, False]
        assert enc.cut_unfounded(D) == 0
        enc.close()


@pytest.mark.parametrize("cls", BOUNDED)
def test_observer_reachability_only_where_a_family_reads_it(cls):
    """The perfect observer needs x only for plausibility (and find-pair, decoys); sat
    names its literals, cpsat and ilp keep them in ``x``."""
    inst = build_instance(_everything_planned())
    assert cls(inst, 2, allow_equal=True).x is None
    enc = cls(inst, 2, allow_equal=True, plausible=True)
    assert enc.solve() is True
    if cls is not SatEncoding:
        assert (0, 0) in enc.x


@pytest.mark.parametrize("cls", BOUNDED)
def test_stipulation_constraints_select_only_the_stipulations_asked_for(cls):
    """``only`` (the cuts in hindsight: one stipulation) makes selectors for those alone."""
    from synth.model.formula import parse
    from synth.model.problem import Stipulation
    p = _everything_planned()
    p = p.with_(stipulations=tuple(Stipulation(t, parse(t)) for t in ("not g", "s or g")))
    inst = build_instance(p)
    enc = cls(inst, 2, allow_equal=True)
    g = enc.gates
    # E: the world vertices J ⊗ D reaches (D covers P, so g is reached)
    est = {st[1]: g.or_([enc.reached("y", s, d) for d in range(2)])
           for s, st in enumerate(inst.joint.states)}
    before = set(enc.selectors)
    enc.stipulation_constraints(est, g.const(True), "here", only=(1,))
    assert set(enc.selectors) - before == {(1, "here")}
    enc.stipulation_constraints(est, g.const(True), "there")
    assert set(enc.selectors) - before == {(1, "here"), (0, "there"), (1, "there")}
    assert enc.solve(keys=[(1, "here")]) is True
    assert enc.solve(keys=[(0, "there")]) is False     # g ∈ E breaks "not g"


@pytest.mark.parametrize("cls", [SatEncoding, CpSatEncoding])
def test_find_pair_checks_every_observer_state(cls):
    """find-pair searches the plan: the stipulations hold on every observer state B ≠ ∅
    (in scope executed under "the plan reaches B"), not only on those a given P reaches."""
    from synth.bench.generators import random_problem
    from synth.encodings.bounded import every_observer_state
    wheres = {}
    for scope in ("divulged", "executed"):
        p = random_problem(2, world_vertices=6, observer="world", scope=scope, stipulations=2)
        inst = build_instance(p.with_(plan=None, terminal=None))
        assert not inst.estimate_groups or scope == "divulged"
        enc = cls(inst, 3, pair="cover")
        wheres[scope] = {where for _, where in enc.selectors}
        assert wheres[scope] <= {B for B, _ in every_observer_state(inst)}
        enc.close()
    assert wheres["executed"] and wheres["executed"] == wheres["divulged"]
