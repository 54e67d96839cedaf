"""Every solver model implements the driver's one interface (``synth.encodings.interface``)."""

from __future__ import annotations

import pytest

from synth.bench.generators import random_problem
from synth.encodings.cpsat import CpSatEncoding, CpSatReachedSets
from synth.encodings.ilp import IlpEncoding, IlpReachedSets
from synth.encodings.instance import build_instance
from synth.encodings.interface import BoundedModel, SolverModel
from synth.encodings.sat import SatEncoding, SatReachedSets


@pytest.mark.parametrize("cls", [SatEncoding, CpSatEncoding, IlpEncoding])
def test_bounded_models(cls):
    inst = build_instance(random_problem(3, observer="perfect"))
    enc = cls(inst, 2)
    assert isinstance(enc, BoundedModel) and isinstance(enc, SolverModel)
    r = enc.solve(2, None, None)
    assert r in (True, False)
    assert enc.solve(2, [], None) in (True, False)      # no stipulation switched on
    enc.close()


@pytest.mark.parametrize("cls", [SatReachedSets, CpSatReachedSets, IlpReachedSets])
def test_reached_set_models(cls):
    inst = build_instance(random_problem(3, observer="world"))
    rs = cls(inst)
    assert isinstance(rs, SolverModel) and not isinstance(rs, BoundedModel)
    assert rs.solve(None, None, None) == rs.solve(7, None, None)   # n is ignored
    rs.close()
