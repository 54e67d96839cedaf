"""The options of each search as one checked value (``synth.synthesis.options``)."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest

from synth.bench.families import home_problem
from synth.encodings import DEFAULT_SOLVER
from synth.errors import InputError
from synth.synthesis.options import (CUTS, DEFAULT_OBSERVER_ENCODING, ENGINES, MODEL_ENGINE,
                                     MODES, OBSERVER_ENCODINGS, DisclosureOptions,
                                     DivulgedOptions, PairOptions, options_from)


def test_constants():
    assert OBSERVER_ENCODINGS == ("exact", "cegar") and DEFAULT_OBSERVER_ENCODING == "cegar"
    assert MODES == ("cover", "plan", "decoy")
    assert ENGINES == ("maxsat", "cpsat", "cpsat-model") and MODEL_ENGINE == "cpsat-model"
    assert CUTS == ("monotone", "kernel", "assignment")
    from synth.synthesis import disclosure, divulged, pairs
    assert (divulged.OBSERVER_ENCODINGS, pairs.MODES, disclosure.ENGINES, disclosure.CUTS) == \
        (OBSERVER_ENCODINGS, MODES, ENGINES, CUTS)


def _search(name):
    from synth.synthesis import disclosure, divulged, pairs
    return {"divulged": divulged.find_divulged, "pair": pairs.find_pair,
            "disclosure": disclosure.find_disclosure}[name]


@pytest.mark.parametrize("cls, name", [(DivulgedOptions, "divulged"), (PairOptions, "pair"),
                                       (DisclosureOptions, "disclosure")])
def test_defaults_match_the_search(cls, name):
    import inspect
    params = inspect.signature(_search(name)).parameters
    o = cls()
    for f in dataclasses.fields(cls):
        if f.init:
            assert params[f.name].default == getattr(o, f.name), f.name
    assert set(params) - {f.name for f in dataclasses.fields(cls)} == {"problem", "options"}


def test_what_validation_fixes():
    o = DivulgedOptions()
    assert o.solver_name == DEFAULT_SOLVER and o.backend.name == "sat" and not o.records
    assert DivulgedOptions(encoding="cpsat").solver_name is None
    assert DivulgedOptions(solver="minisat22").solver_name == "minisat22"
    assert DivulgedOptions(certify=True).records
    assert DivulgedOptions().with_(encoding="ilp").backend.name == "ilp"
    with pytest.raises(InputError):
        DivulgedOptions().with_(encoding="ilp", decoy=True)
    p = PairOptions()
    assert p.solver_name == DEFAULT_SOLVER and p.backend.name == "sat"
    assert PairOptions(encoding="cpsat").solver_name is None


def test_frozen():
    for o in (DivulgedOptions(), PairOptions(), DisclosureOptions()):
        with pytest.raises(dataclasses.FrozenInstanceError):
            o.timeout = 3.0


def _refused(cls, **kw) -> InputError:
    with pytest.raises(InputError) as e:
        cls(**kw)
    return e.value


@pytest.mark.parametrize("kw, key, says", [
    (dict(encoding="smt"), "--encoding", "unknown encoding; choose one of sat, cpsat, ilp"),
    (dict(encoding="ilp", solver="glucose4"), "--solver", "the ilp encoding has one solver"),
    (dict(solver="nosuch"), "--solver", "unknown python-sat solver"),
    (dict(solver="lingeling", timeout=5.0), "--solver", "cannot stop this solver"),
    (dict(max_states=0), "--max-states", "must be at least 1"),
    (dict(max_states=-3), "--max-states", "must be at least 1"),
    (dict(encoding="ilp", decoy=True), "--decoy", "decoy covers need the sat or cpsat"),
    (dict(encoding="cpsat", certify=True), "--certify", "certified answers need the sat"),
    (dict(encoding="ilp", dimacs="d"), "--dimacs", "DIMACS files need the sat encoding"),
    (dict(observer_encoding="exakt"), "--observer-encoding",
     "unknown observer encoding; choose one of exact, cegar"),
])
def test_divulged_refusals(kw, key, says):
    e = _refused(DivulgedOptions, **kw)
    assert e.key == key and says in str(e), str(e)
    value = next(iter(kw.values()))
    assert str(e).endswith(f" (got {value!r})") and e.value == value


def test_messages_in_full(tmp_path):
    assert str(_refused(DivulgedOptions, max_states=0)) == "--max-states: must be at least 1 (got 0)"
    assert DivulgedOptions(max_states=1).max_states == 1 == PairOptions(max_states=1).max_states
    assert str(_refused(DivulgedOptions, observer_encoding="x")) == \
        "--observer-encoding: unknown observer encoding; choose one of exact, cegar (got 'x')"
    f = tmp_path / "f"
    f.write_text("")
    assert str(_refused(DivulgedOptions, dimacs=f)) == \
        f"--dimacs: exists and is not a directory (got {str(f)!r})"
    assert str(_refused(PairOptions, divulge="all")) == \
        "--divulge: unknown mode; choose one of cover, plan, decoy (got 'all')"
    assert str(_refused(DisclosureOptions, engine="z3")) == \
        "--engine: unknown engine; choose one of maxsat, cpsat, cpsat-model (got 'z3')"
    assert str(_refused(DisclosureOptions, cuts="all")) == \
        "--cuts: unknown cut kind; choose one of monotone, kernel, assignment (got 'all')"
    assert str(_refused(DisclosureOptions, certify=True, divulged="find")) == \
        ("--certify: certified answers need the maxsat engine and a given D (with find, the "
         "cuts rest on find-divulged's answers) (got 'find')")


def test_divulged_refusals_come_in_order():
    # the encoding first, then the solver, the size, the combinations, the observer encoding
    assert _refused(DivulgedOptions, encoding="smt", max_states=0).key == "--encoding"
    assert _refused(DivulgedOptions, solver="nosuch", max_states=0).key == "--solver"
    assert _refused(DivulgedOptions, max_states=0, encoding="ilp", decoy=True).key == \
        "--max-states"
    assert _refused(DivulgedOptions, encoding="ilp", decoy=True, certify=True).key == "--decoy"
    assert _refused(DivulgedOptions, encoding="ilp", certify=True, dimacs="d").key == "--certify"
    assert _refused(DivulgedOptions, encoding="ilp", dimacs="d",
                    observer_encoding="x").key == "--dimacs"


def test_dimacs_paths(tmp_path):
    f = tmp_path / "file"
    f.write_text("x")
    e = _refused(DivulgedOptions, dimacs=f)
    assert e.key == "--dimacs" and "exists and is not a directory" in str(e)
    o = DivulgedOptions(dimacs=str(tmp_path / "new"))
    assert o.dimacs == Path(tmp_path / "new") and not o.dimacs.exists() and o.records
    assert DivulgedOptions(dimacs=tmp_path).dimacs == tmp_path


@pytest.mark.parametrize("kw, key, says", [
    (dict(divulge="all"), "--divulge", "unknown mode; choose one of cover, plan, decoy"),
    (dict(encoding="ilp"), "--encoding", "find-pair needs the sat or cpsat encoding"),
    (dict(encoding="smt"), "--encoding", "unknown encoding"),
    (dict(encoding="cpsat", solver="glucose4"), "--solver", "the cpsat encoding has one"),
    (dict(solver="lingeling", timeout=1.0), "--solver", "cannot stop this solver"),
    (dict(max_states=0), "--max-states", "must be at least 1"),
    (dict(encoding="cpsat", certify=True), "--certify", "certified answers need the sat"),
])
def test_pair_refusals(kw, key, says):
    e = _refused(PairOptions, **kw)
    assert e.key == key and says in str(e), str(e)


def test_pair_refusals_come_in_order():
    assert _refused(PairOptions, divulge="all", encoding="ilp").key == "--divulge"
    assert _refused(PairOptions, encoding="ilp", solver="nosuch").key == "--encoding"
    assert _refused(PairOptions, solver="nosuch", max_states=0).key == "--solver"
    assert _refused(PairOptions, max_states=0, encoding="cpsat", certify=True).key == \
        "--max-states"


@pytest.mark.parametrize("kw, key, says", [
    (dict(engine="z3"), "--engine", "unknown engine; choose one of maxsat, cpsat, cpsat-model"),
    (dict(cuts="all"), "--cuts", "unknown cut kind; choose one of monotone, kernel, assignment"),
    (dict(certify=True, engine="cpsat"), "--certify", "certified answers need the maxsat"),
    (dict(certify=True, divulged="find"), "--certify", "certified answers need the maxsat"),
])
def test_disclosure_refusals(kw, key, says):
    e = _refused(DisclosureOptions, **kw)
    assert e.key == key and says in str(e), str(e)
    if kw.get("certify"):
        assert e.value == ("cpsat" if "engine" in kw else "find")


def test_disclosure_refusals_come_in_order():
    assert _refused(DisclosureOptions, engine="z3", cuts="all").key == "--engine"
    assert _refused(DisclosureOptions, cuts="all", certify=True, engine="cpsat").key == "--cuts"
    DisclosureOptions(certify=True)             # maxsat and a given D
    DisclosureOptions(engine="cpsat-model", cuts="kernel")


def test_options_from():
    assert options_from(DivulgedOptions, None, {"max_states": 3}) == \
        DivulgedOptions(max_states=3)
    o = PairOptions(max_states=2)
    assert options_from(PairOptions, o, {"max_states": None, "divulge": "cover"}) is o
    with pytest.raises(TypeError, match=r"not both \(divulge, max_states\)"):
        options_from(PairOptions, o, {"max_states": 4, "divulge": "plan"})
    with pytest.raises(TypeError, match="options must be PairOptions, not DivulgedOptions"):
        options_from(PairOptions, DivulgedOptions(), {})


def test_the_searches_take_options():
    from synth.synthesis.disclosure import find_disclosure
    from synth.synthesis.divulged import find_divulged
    from synth.synthesis.pairs import find_pair
    p = home_problem(2, 2)
    a = find_divulged(p, encoding="cpsat")
    b = find_divulged(p, options=DivulgedOptions(encoding="cpsat"))
    assert (a.status, a.states, a.optimal, a.encoding) == (b.status, b.states, b.optimal,
                                                           b.encoding)
    with pytest.raises(TypeError):
        find_divulged(p, options=DivulgedOptions(), max_states=2)
    a, b = find_pair(p, max_states=3), find_pair(p, options=PairOptions(max_states=3))
    assert (a.status, a.states, a.plan_states) == (b.status, b.states, b.plan_states)
    from synth.model.formula import parse
    from synth.model.pgraph import PGraph
    from synth.model.problem import Problem, Stipulation
    W = PGraph.build({"s": "act", "a": "obs", "b": "obs", "t": "act"}, ["s"],
                     [("s", "a", "left"), ("s", "b", "right"), ("a", "t", "ok"),
                      ("b", "t", "ok")])
    q = Problem(W, frozenset({"t"}), W, stipulations=(
        Stipulation("not only(a)", parse("not only(a)")),),
        disclosure_options={"left": (("left", 1), ("move", 0)),
                            "right": (("right", 1), ("move", 0))})
    a = find_disclosure(q, divulged="world", engine="cpsat")
    b = find_disclosure(q, options=DisclosureOptions(divulged="world", engine="cpsat"))
    assert (a.status, a.disclosure, a.weight, a.optimal) == \
        (b.status, b.disclosure, b.weight, b.optimal) == ("found", {"left": "move",
                                                                   "right": "move"}, 0, True)
    with pytest.raises(TypeError):
        find_disclosure(q, options=DisclosureOptions(), engine="cpsat")
    with pytest.raises(InputError, match="disclosure_options"):   # the problem's own check
        find_disclosure(p, options=DisclosureOptions())
