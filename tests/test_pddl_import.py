"""import-pddl with a time limit and progress (issue 28, item 3; MODEL §6).

The timeout gives exit 3 and writes nothing (the texts are made first, then
renamed into place); progress reaches the callback about once a second.
"""

from __future__ import annotations

import json
import re
import time

import pytest

from synth.deadline import Deadline
from typer.testing import CliRunner

import synth
from synth.cli import app
from synth.errors import Timeout
from synth.files.pddl import import_pddl, write_imported
from synth.files.pddl import world as world_mod
from synth.files.pddl.task import load_task
from synth.files.pddl.world import explore

HOME = synth.EXAMPLES / "pddl" / "home"


def test_a_passed_deadline_stops_the_import():
    with pytest.raises(Timeout) as info:
        import_pddl(HOME / "domain.pddl", HOME / "problem.pddl",
                    deadline=Deadline(time.monotonic() - 1))
    assert "importing the PDDL problem" in str(info.value)


def test_a_passed_deadline_writes_nothing(tmp_path):
    imp = import_pddl(HOME / "domain.pddl", HOME / "problem.pddl")
    (tmp_path / "problem.json").write_text("mine")
    with pytest.raises(Timeout):
        write_imported(imp, tmp_path / "new", deadline=Deadline(time.monotonic() - 1))
    with pytest.raises(Timeout):
        write_imported(imp, tmp_path, deadline=Deadline(time.monotonic() - 1))
    assert not (tmp_path / "new").exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["problem.json"]
    assert (tmp_path / "problem.json").read_text() == "mine"
    write_imported(imp, tmp_path, deadline=Deadline(time.monotonic() + 60))
    assert sorted(p.name for p in tmp_path.iterdir()) == ["problem.json", "states.json",
                                                          "world.json"]
    assert json.loads((tmp_path / "problem.json").read_text())["world"] == "world.json"


@pytest.mark.parametrize("phase", ["building the world", "writing world.json",
                                   "writing states.json"])
def test_a_deadline_passed_during_a_long_phase_stops_it(tmp_path, monkeypatch, phase):
    """The long loops of an import (building the world, writing its lines) look at the
    clock as they go, not only between phases: with a look every element, each phase
    looks more often than once, and a deadline that passes at its second look stops the
    import there, with nothing written."""
    import synth.files.pddl as pddl
    monkeypatch.setattr(world_mod, "CHECK_EVERY", 1)
    monkeypatch.setattr(pddl, "WRITE_CHECK_EVERY", 1)
    looks: dict = {}
    real = Deadline.check

    def check(self, where: str) -> None:
        key = where.removeprefix("importing the PDDL problem (").removesuffix(")")
        looks[key] = looks.get(key, 0) + 1
        if key == phase and looks[key] == 2:
            raise Timeout(where)
        real(self, where)
    monkeypatch.setattr(Deadline, "check", check)
    with pytest.raises(Timeout, match=re.escape(phase)):
        imp = import_pddl(HOME / "domain.pddl", HOME / "problem.pddl",
                          deadline=Deadline(time.monotonic() + 600))
        write_imported(imp, tmp_path / "out", deadline=Deadline(time.monotonic() + 600))
    assert looks[phase] == 2
    assert not (tmp_path / "out").exists()
    looks.clear()
    phase = None                        # no deadline passes now: count every look
    imp = import_pddl(HOME / "domain.pddl", HOME / "problem.pddl",
                      deadline=Deadline(time.monotonic() + 600))
    write_imported(imp, tmp_path / "out", deadline=Deadline(time.monotonic() + 600))
    assert looks["building the world"] == len(imp.states) + 2   # before, each state, after
    assert looks["writing world.json"] > len(imp.world.vertices)
    assert looks["writing states.json"] >= 2 * len(imp.states)  # the atoms, then the lines


def test_cli_timeout_is_unknown_and_writes_nothing(tmp_path):
    r = CliRunner().invoke(app, ["import-pddl", str(HOME / "domain.pddl"),
                                 str(HOME / "problem.pddl"), "-o", str(tmp_path / "out"),
                                 "--timeout", "1e-9", "--json"], catch_exceptions=False)
    assert r.exit_code == 3, r.output
    assert json.loads(r.stdout)["status"] == "unknown"
    assert not (tmp_path / "out").exists()
    r = CliRunner().invoke(app, ["import-pddl", str(HOME / "domain.pddl"),
                                 str(HOME / "problem.pddl"), "-o", str(tmp_path / "out"),
                                 "--timeout", "60"], catch_exceptions=False)
    assert r.exit_code == 0 and (tmp_path / "out" / "world.json").exists()


def test_progress_about_once_a_second(monkeypatch):
    clock = iter(range(0, 10 ** 6, 2))                   # every look: two seconds later
    monkeypatch.setattr(world_mod.time, "monotonic", lambda: float(next(clock)))
    monkeypatch.setattr(world_mod, "CHECK_EVERY", 1)
    seen = []
    imp = explore(load_task(HOME / "domain.pddl", HOME / "problem.pddl"),
                  progress=lambda done, found, s: seen.append((done, found, s)))
    n = len(imp.states)
    assert [d for d, _, _ in seen] == list(range(n))     # each look is a second later
    assert all(d < f <= n for d, f, _ in seen)
    assert [s for _, _, s in seen] == sorted(s for _, _, s in seen)


# ---------------------------------------------------------------- privacy questions (item 2)

def test_private_and_schema_disclosure(tmp_path):
    from synth.files.io import load_problem
    from synth.files.pddl import private_stipulations, schema_disclosure

    imp = import_pddl(HOME / "domain.pddl", HOME / "problem.pddl")
    stips, skipped = private_stipulations(imp, ["at", "locked_*"])
    assert stips == ["not only(at_bedroom)", "not only(at_garden)", "not only(at_kitchen)",
                     "not only(locked_front)"]
    assert skipped == ["at_hall"]                         # the start: the observer knows it
    h = schema_disclosure(imp)
    assert h["move(hall,kitchen)"] == "move" and set(h) == set(imp.world.actions)
    path = write_imported(imp, tmp_path, stipulations=stips, disclosure=h)
    prob = load_problem(path)
    assert [s.text for s in prob.stipulations] == stips and prob.h("use-door(front,hall,bedroom)") \
        == "use-door"
    assert not prob.warnings


def test_private_pattern_matching_nothing_is_refused(tmp_path):
    r = CliRunner().invoke(app, ["import-pddl", str(HOME / "domain.pddl"),
                                 str(HOME / "problem.pddl"), "-o", str(tmp_path / "out"),
                                 "--private", "nothing_*"], catch_exceptions=False)
    assert r.exit_code == 2 and "--private" in r.output and "nothing_*" in r.output
    assert not (tmp_path / "out").exists()


def _example(tmp_path, name, problem="problem.pddl", observations=None, **kw):
    import json as _json

    from synth.files.io import load_problem
    from synth.files.pddl import private_stipulations, schema_disclosure

    home = synth.EXAMPLES / "pddl" / name
    imp = import_pddl(home / "domain.pddl", home / problem,
                      observations=None if observations is None else home / observations)
    stips, _ = private_stipulations(imp, ["at"])
    path = write_imported(imp, tmp_path / name, stipulations=stips,
                          disclosure=schema_disclosure(imp))
    obj = _json.loads(path.read_text())
    obj["plan"] = str(home / "plan.json")
    path.write_text(_json.dumps(obj))
    return load_problem(path)


def test_courier_example_needs_strong_cyclic_plans(tmp_path):
    from synth.files.io import divulged_from_spec
    from synth.inference.observers import check
    from synth.model.closure import closure
    from synth.model.solves import solves

    p = _example(tmp_path, "courier", observations="observations.json")
    assert not closure(p.world, p.goal).solvable
    assert closure(p.world, p.goal, "strong-cyclic").solvable
    assert solves(p.world, p.goal, p.plan, p.terminal).reason == "cycle"
    assert solves(p.world, p.goal, p.plan, p.terminal, "strong-cyclic").ok
    cyc = p.with_(solution="strong-cyclic")
    assert not check(cyc, p.plan).ok                      # the plan shows the road
    assert check(cyc, divulged_from_spec(cyc, ["closure"])).ok
    two = _example(tmp_path, "courier", "problem-two-spares.pddl", "observations.json")
    assert closure(two.world, two.goal).solvable


def test_lift_example_policies_differ(tmp_path):
    from synth.model.closure import closure
    from synth.model.solves import solves

    p = _example(tmp_path, "lift")
    assert not solves(p.world, p.goal, p.plan, p.terminal).ok
    assert solves(p.world, p.goal, p.plan, p.terminal, "strong-cyclic").ok
    strong, cyc = closure(p.world, p.goal), closure(p.world, p.goal, "strong-cyclic")
    assert strong.green == cyc.green
    assert dict(strong.policy) == {"s0": "stairs(lobby,office)", "s2": "stairs(office,lab)"}
    assert dict(cyc.policy) == {"s0": "lift(lobby,lab)", "s2": "lift(office,lab)"}
