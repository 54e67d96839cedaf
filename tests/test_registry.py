"""The back-end registry (``synth.encodings.registry``): one record per encoding, what
each can do, and the one refusal of an unsupported combination."""

from __future__ import annotations

import pytest

from synth.bench.families import home_problem
from synth.encodings.interface import BoundedModel, SolverModel
from synth.encodings.registry import (BACKENDS, NAMES, Backend, Capability, backend,
                                      check_solver, require, supporting)
from synth.errors import InputError

C = Capability
#: What each back end can do, written out once more by hand.
EXPECTED = {
    "sat": {C.SOLVERS, C.DECOYS, C.PAIRS, C.CYCLIC_PAIRS, C.CERTIFY, C.DIMACS,
            C.EXACT_OBSERVER, C.SPINE, C.HINDSIGHT},
    "cpsat": {C.DECOYS, C.PAIRS, C.CYCLIC_PAIRS, C.EXACT_OBSERVER, C.HINDSIGHT, C.DISCLOSURE},
    "ilp": {C.HINDSIGHT},
}
CLASSES = {"sat": ("SatEncoding", "SatReachedSets"),
           "cpsat": ("CpSatEncoding", "CpSatReachedSets"),
           "ilp": ("IlpEncoding", "IlpReachedSets")}
CONFIGS = {"sat": "SatConfig", "cpsat": "CpSatConfig", "ilp": "IlpConfig"}


def test_the_records_in_order():
    assert NAMES == ("sat", "cpsat", "ilp")
    assert tuple(b.name for b in BACKENDS) == NAMES
    for b in BACKENDS:
        assert isinstance(b, Backend) and backend(b.name) is b
        assert b.capabilities == frozenset(EXPECTED[b.name])
        assert b.module == f"synth.encodings.{b.name}"
        for c in Capability:
            assert b.can(c) == (c in EXPECTED[b.name])


@pytest.mark.parametrize("name", NAMES)
def test_each_record_names_its_classes(name):
    b = backend(name)
    bounded, reached = b.bounded, b.reached_sets
    assert (bounded.__name__, reached.__name__) == CLASSES[name]
    assert (b.bounded_name, b.reached_sets_name) == CLASSES[name]
    assert bounded.__module__ == b.module == reached.__module__
    assert bounded.name == name == reached.name
    from synth.encodings.instance import build_instance
    enc = bounded(build_instance(home_problem(2, 2)), 2)
    assert isinstance(enc, BoundedModel)
    enc.close()
    rs = reached(build_instance(home_problem(2, 2).with_(observer="world")))
    assert isinstance(rs, SolverModel) and not isinstance(rs, BoundedModel)
    rs.close()


@pytest.mark.parametrize("name", NAMES)
def test_each_record_builds_its_options_as_one_frozen_value(name):
    """The bounded model takes its options as keywords or as the value the record builds:
    the same model either way; both at once, or an option it does not have, is refused."""
    b = backend(name)
    assert b.config.__name__ == b.config_name == CONFIGS[name]
    assert b.config.__module__ == b.module
    config = b.configure(plausible=True, allow_equal=True)
    assert isinstance(config, b.config) and (config.plausible, config.allow_equal) == (True, True)
    assert b.configure() == b.config() and b.configure() != config
    with pytest.raises(AttributeError):
        config.plausible = False
    from synth.encodings.instance import build_instance
    inst = build_instance(home_problem(2, 2))
    by_value = b.bounded(inst, 3, config=config)
    by_keywords = b.bounded(inst, 3, plausible=True, allow_equal=True)
    plain = b.bounded(inst, 3)
    assert by_value.config is config and by_keywords.config == config
    assert by_value.size == by_keywords.size != plain.size
    for n in (1, 2, 3):
        assert by_value.solve(n) == by_keywords.solve(n)
    for enc in (by_value, by_keywords, plain):
        enc.close()
    with pytest.raises(TypeError, match="not both"):
        b.bounded(inst, 3, config=config, plausible=True)
    with pytest.raises(TypeError):
        b.configure(frobnicate=True)


def test_records_are_frozen():
    with pytest.raises(AttributeError):
        backend("sat").name = "smt"


@pytest.mark.parametrize("capability", list(Capability))
def test_supporting_lists_in_registry_order(capability):
    assert supporting(capability) == tuple(n for n in NAMES if capability in EXPECTED[n])


def test_capability_parts():
    assert (C.DECOYS.option, C.DECOYS.what) == ("--decoy", "decoy covers")
    assert (C.CERTIFY.option, C.CERTIFY.what) == ("--certify", "certified answers")
    assert (C.DIMACS.option, C.DIMACS.what) == ("--dimacs", "DIMACS files")
    assert (C.PAIRS.option, C.PAIRS.what) == ("--encoding", "find-pair")
    assert C.EXACT_OBSERVER.option == "--observer-encoding"
    assert C.SOLVERS.option == "--solver"


def test_an_unknown_encoding_names_them_all():
    with pytest.raises(InputError) as e:
        backend("smt")
    assert str(e.value) == "--encoding: unknown encoding; choose one of sat, cpsat, ilp " \
                           "(got 'smt')"
    assert (e.value.key, e.value.value) == ("--encoding", "smt")
    with pytest.raises(InputError) as e:
        backend("smt", key="--encodings")
    assert e.value.key == "--encodings"
    with pytest.raises(InputError, match="unknown encoding"):
        require("smt", C.DECOYS)


#: Every unsupported (back end, capability) and the one message refusing it.
REFUSALS = {
    ("cpsat", C.SOLVERS): "--solver: the cpsat encoding has one solver; --solver is for sat "
                          "(got 'cpsat')",
    ("ilp", C.SOLVERS): "--solver: the ilp encoding has one solver; --solver is for sat "
                        "(got 'ilp')",
    ("ilp", C.DECOYS): "--decoy: decoy covers need the sat or cpsat encoding (got 'ilp')",
    ("ilp", C.PAIRS): "--encoding: find-pair needs the sat or cpsat encoding (got 'ilp')",
    ("ilp", C.CYCLIC_PAIRS): "--encoding: strong-cyclic find-pair needs the sat or cpsat "
                             "encoding (got 'ilp')",
    ("cpsat", C.CERTIFY): "--certify: certified answers need the sat encoding (got 'cpsat')",
    ("ilp", C.CERTIFY): "--certify: certified answers need the sat encoding (got 'ilp')",
    ("cpsat", C.DIMACS): "--dimacs: DIMACS files need the sat encoding (got 'cpsat')",
    ("ilp", C.DIMACS): "--dimacs: DIMACS files need the sat encoding (got 'ilp')",
    ("ilp", C.EXACT_OBSERVER): "--observer-encoding: the exact observer model needs the sat "
                               "or cpsat encoding (got 'ilp')",
    ("cpsat", C.SPINE): "--encoding: numbering D along the plan's longest execution needs "
                        "the sat encoding (got 'cpsat')",
    ("ilp", C.SPINE): "--encoding: numbering D along the plan's longest execution needs the "
                      "sat encoding (got 'ilp')",
    ("sat", C.DISCLOSURE): "--engine: the exact disclosure model needs the cpsat encoding "
                           "(got 'sat')",
    ("ilp", C.DISCLOSURE): "--engine: the exact disclosure model needs the cpsat encoding "
                           "(got 'ilp')",
}


def test_the_refusals_cover_every_unsupported_pair():
    unsupported = {(b.name, c) for b in BACKENDS for c in Capability if not b.can(c)}
    assert unsupported == set(REFUSALS)


@pytest.mark.parametrize("pair", sorted(REFUSALS, key=lambda p: (p[0], p[1].name)))
def test_each_refusal_names_what_supports_it(pair):
    name, capability = pair
    with pytest.raises(InputError) as e:
        require(name, capability)
    assert str(e.value) == REFUSALS[pair]
    assert (e.value.key, e.value.value) == (capability.option, name)
    with pytest.raises(InputError) as e:
        require(name, capability, key="--other")
    assert e.value.key == "--other"


@pytest.mark.parametrize("name", NAMES)
def test_require_returns_the_record_when_supported(name):
    for c in EXPECTED[name]:
        assert require(name, c) is backend(name)


def test_check_solver():
    from synth.encodings import DEFAULT_SOLVER
    assert check_solver("sat", None) == DEFAULT_SOLVER
    assert check_solver("sat", "minisat22", timed=True) == "minisat22"
    assert check_solver("cpsat", None) is None and check_solver("ilp", None, timed=True) is None
    with pytest.raises(InputError, match="the ilp encoding has one solver"):
        check_solver("ilp", "glucose4")
    with pytest.raises(InputError, match="unknown encoding"):
        check_solver("smt", None)
    with pytest.raises(InputError, match="cannot stop this solver"):
        check_solver("sat", "lingeling", timed=True)
    assert check_solver("sat", "lingeling") == "lingeling"
    with pytest.raises(InputError, match="unknown python-sat solver"):
        check_solver("sat", "nosuch")


@pytest.mark.parametrize("kw, says", [
    (dict(encoding="ilp", decoy=True), "--decoy: decoy covers need the sat or cpsat encoding"),
    (dict(encoding="cpsat", certify=True), "--certify: certified answers need the sat "),
    (dict(encoding="ilp", dimacs="/nonexistent/d"), "--dimacs: DIMACS files need the sat "),
    (dict(encoding="smt"), "--encoding: unknown encoding; choose one of sat, cpsat, ilp"),
])
def test_find_divulged_refuses_through_the_registry(kw, says):
    from synth.synthesis.divulged import find_divulged
    with pytest.raises(InputError) as e:
        find_divulged(home_problem(2, 2), **kw)
    assert str(e.value).startswith(says), str(e.value)


@pytest.mark.parametrize("kw, says", [
    (dict(encoding="ilp"), "--encoding: find-pair needs the sat or cpsat encoding"),
    (dict(encoding="cpsat", certify=True), "--certify: certified answers need the sat "),
    (dict(encoding="cpsat", solver="glucose4"), "--solver: the cpsat encoding has one "),
])
def test_find_pair_refuses_through_the_registry(kw, says):
    from synth.synthesis.pairs import find_pair
    with pytest.raises(InputError) as e:
        find_pair(home_problem(2, 2), **kw)
    assert str(e.value).startswith(says), str(e.value)


def test_the_bench_lists_come_from_the_registry():
    from synth.bench import runner
    assert runner.BENCH_ENCODINGS == NAMES + ("baseline", "portfolio")
    assert runner.DEFAULT_ENCODINGS == NAMES + ("baseline",)
    assert runner.PAIR_ENCODINGS == supporting(C.PAIRS) + ("baseline-policy",
                                                           "baseline-enumerate")
    from synth.synthesis.divulged import ENCODINGS
    assert ENCODINGS == NAMES


def _says(call) -> InputError:
    with pytest.raises(InputError) as e:
        call()
    return e.value


def test_check_solver_messages_in_full():
    from synth.encodings.registry import solver_names
    from synth.encodings.cnf import UNSTOPPABLE
    listed = ", ".join(solver_names())
    e = _says(lambda: check_solver("sat", "nosuch"))
    assert str(e) == f"--solver: unknown python-sat solver; choose one of {listed} (got 'nosuch')"
    e = _says(lambda: check_solver("sat", "kissat"))
    assert str(e) == ("--solver: kissat ignores assumptions, which the incremental search needs; "
                      f"choose one of {listed} (got 'kissat')")
    e = _says(lambda: check_solver("sat", "glucose4+ks"))
    assert str(e) == ("--solver: 'ks' in the race 'glucose4+ks': kissat ignores assumptions, "
                      "which the incremental search needs; choose one of "
                      f"{listed} (got 'glucose4+ks')")
    e = _says(lambda: check_solver("sat", "lingeling", timed=True))
    assert str(e) == f"--solver: {UNSTOPPABLE} (got 'lingeling')"
    e = _says(lambda: check_solver("sat", "minisat22+minisat22"))
    assert str(e) == "--solver: a race names each solver once (got 'minisat22+minisat22')"
    assert (e.key, e.value) == ("--solver", "minisat22+minisat22")
    e = _says(lambda: check_solver("sat", "glucose4+cadical195+minisat22"))
    assert str(e) == ("--solver: a race (+) stops its losers with interrupt(), which python-sat "
                      "does not have for cadical195 (got 'glucose4+cadical195+minisat22')")
    e = _says(lambda: check_solver("sat", "cadical195+cadical153"))
    assert "does not have for cadical195, cadical153 (got" in str(e)
    assert check_solver("sat", "glucose4+minisat22") == "glucose4+minisat22"
    assert check_solver("sat", "cadical195", timed=True) == "cadical195"     # budgets stop it


def test_cryptominisat_is_refused_without_its_package(monkeypatch):
    import importlib.util

    from synth.encodings import registry
    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec",
                        lambda name, *a: None if name == "pycryptosat" else real(name, *a))
    assert registry._refusal("cryptosat") == ("CryptoMiniSat needs the package pycryptosat, "
                                              "which is not installed")
    assert registry._refusal("kissat404") == ("kissat ignores assumptions, which the "
                                              "incremental search needs")
    assert registry._refusal("glucose4") is None
    monkeypatch.setattr(importlib.util, "find_spec",
                        lambda name, *a: object() if name == "pycryptosat" else real(name, *a))
    assert registry._refusal("cryptosat") is None
