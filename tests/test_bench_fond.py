"""benchmarks/fond.py: discovery and ordering on a tiny fake collection, and its oracle."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def _fond():
    spec = importlib.util.spec_from_file_location("bench_fond", ROOT / "benchmarks" / "fond.py")
    mod = importlib.util.module_from_spec(spec)
    sys.modules["bench_fond"] = mod          # dataclasses look the module up
    spec.loader.exec_module(mod)
    return mod


def _domain(name):
    return f"; a comment (define (problem fake))\n(define (domain {name}) (:predicates (p)))\n"


def _problem(name, domain, pad=0):
    return f"(define (problem {name}) (:domain {domain}) (:init) (:goal (p)))" + " " * pad + "\n"


def test_discover_both_layouts_and_order(tmp_path):
    fond = _fond()
    shared = tmp_path / "benchmarks" / "shared"
    shared.mkdir(parents=True)
    (shared / "domain.pddl").write_text(_domain("s"))
    (shared / "domain-fixed.pddl").write_text(_domain("s"))
    (shared / "domain-other.pddl").write_text(_domain("other"))
    (shared / "domain.pddl.fip").write_text("not pddl")
    (shared / "p10.pddl").write_text(_problem("p10", "s"))
    (shared / "p2.pddl").write_text(_problem("p2", "s"))
    (shared / "p1.pddl").write_text(_problem("p1", "s", pad=50))
    per = tmp_path / "benchmarks" / "per"
    per.mkdir()
    for i in (1, 2):
        (per / f"d_{i}_1.pddl").write_text(_domain(f"f{i}"))
        (per / f"p_{i}_1.pddl").write_text(_problem(f"p{i}", f"f{i}", pad=i))
    (per / "d_1_1-fixed.pddl").write_text(_domain("f1"))
    mapf = tmp_path / "benchmarks" / "mapf"
    mapf.mkdir()
    (mapf / "domain_p01.pddl").write_text(_domain("m"))
    (mapf / "p01.pddl").write_text(_problem("p01", "m"))
    (mapf / "p02.pddl").write_text(_problem("p02", "nowhere"))
    (tmp_path / "benchmarks" / "empty").mkdir()

    found = fond.discover(tmp_path)
    assert sorted(found) == ["mapf", "per", "shared"]
    by = {d: {p.name: p for p in ps} for d, ps in found.items()}
    assert set(by["shared"]) == {"p1", "p2", "p10"}
    assert all(p.domain.name == "domain-fixed.pddl" for p in by["shared"].values())
    assert by["per"]["p_1_1"].domain.name == "d_1_1-fixed.pddl"
    assert by["per"]["p_2_1"].domain.name == "d_2_1.pddl"
    assert by["mapf"]["p01"].domain.name == "domain_p01.pddl"
    assert by["mapf"]["p02"].domain is None and "nowhere" in by["mapf"]["p02"].note
    # by size, then p2 before p10
    assert [p.name for p in fond.smallest(found["shared"], 2)] == ["p2", "p10"]
    assert [p.name for p in fond.smallest(found["per"], 1)] == ["p_1_1"]
    assert [p.name for p in fond.smallest(found["shared"], 2, skip=1)] == ["p10", "p1"]


def test_a_sub_folder_beside_own_files_is_a_domain_of_its_own(tmp_path):
    """forest/original-problems: the folder's own files are one domain, the sub-folder's
    another, named by its path; a folder with no files of its own takes its sub-folders'."""
    fond = _fond()
    forest = tmp_path / "benchmarks" / "forest"
    (forest / "original-problems").mkdir(parents=True)
    (forest / "domain.pddl").write_text(_domain("f"))
    (forest / "p1.pddl").write_text(_problem("p1", "f"))
    (forest / "original-problems" / "domain-fixed.pddl").write_text(_domain("f"))
    (forest / "original-problems" / "p1.pddl").write_text(_problem("p1", "f"))
    nested = tmp_path / "benchmarks" / "nested" / "inner"
    nested.mkdir(parents=True)
    (nested / "domain.pddl").write_text(_domain("n"))
    (nested / "p1.pddl").write_text(_problem("p1", "n"))
    found = fond.discover(tmp_path)
    assert sorted(found) == ["forest", "forest/original-problems", "nested"]
    (mine,) = found["forest"]
    (theirs,) = found["forest/original-problems"]
    assert mine.domain == forest / "domain.pddl"
    assert theirs.domain == forest / "original-problems" / "domain-fixed.pddl"
    assert found["nested"][0].domain == nested / "domain.pddl"


def test_private_predicate_and_oracle():
    fond = _fond()
    states = {"s0": ["at(a)", "k"], "s1": ["at(b)", "k"], "s2": ["at(c)", "on(x,y)", "k"]}
    assert fond.private_predicate(states, "s0") == ("at", ["at(b)", "at(c)"])
    # s0 -try-> o0 -> {s1, s0}; s1 goal.  strong: no (s0 may stay), strong-cyclic: yes
    world = {"vertices": {"s0": "act", "o0": "obs", "s1": "act", "s2": "act", "o2": "obs"},
             "initial": ["s0"],
             "edges": [["s0", "o0", "try"], ["o0", "s1", "[a]"], ["o0", "s0", "[b]"],
                       ["s0", "o2", "go"], ["o2", "s2", "[c]"]]}
    assert fond.oracle(world, ["s1"]) == (False, True)
    assert fond.oracle(world, ["s2"]) == (True, True)
    world["edges"][2] = ["o0", "s2", "[b]"]      # s2 a dead end now, unless it is the goal
    assert fond.oracle(world, ["s1"]) == (False, False)


def test_run_all_stop_rule_and_resume(tmp_path, monkeypatch):
    """--all: round by round over the domains, a domain left after N consecutive
    over-limit/timeout rows (an ok row in between resets the count), and a second run
    takes the rows of the log instead of measuring them again."""
    import argparse
    fond = _fond()
    for d, n in (("a", 5), ("b", 3)):
        folder = tmp_path / "benchmarks" / d
        folder.mkdir(parents=True)
        (folder / "domain.pddl").write_text(_domain(d))
        for i in range(n):
            (folder / f"p{i}.pddl").write_text(_problem(f"p{i}", d, pad=i))
    outcome = {("a", "p0"): "ok", ("a", "p1"): "over-limit", ("a", "p2"): "ok",
               ("a", "p3"): "timeout", ("a", "p4"): "over-limit",
               ("b", "p0"): "over-limit", ("b", "p1"): "timeout", ("b", "p2"): "ok"}
    measured = []

    def measure(p, args, work, stop_at):
        measured.append((p.domain_name, p.name))
        return fond.Row(p.domain_name, p.name, p.size, p.domain.name,
                        outcome[(p.domain_name, p.name)])
    monkeypatch.setattr(fond, "measure", measure)
    args = argparse.Namespace(skip=0, log=tmp_path / "log.jsonl", stop_after=2, timeout=1,
                              max_states=10, import_only=True)
    found = fond.discover(tmp_path)
    rows = fond.run_all(found, args, 0.0, float("inf"))
    assert measured == [("a", "p0"), ("b", "p0"), ("a", "p1"), ("b", "p1"), ("a", "p2"),
                        ("a", "p3"), ("a", "p4")]
    assert [(r.domain, r.problem, r.import_status) for r in rows] == [
        ("a", "p0", "ok"), ("a", "p1", "over-limit"), ("a", "p2", "ok"),
        ("a", "p3", "timeout"), ("a", "p4", "over-limit"),
        ("b", "p0", "over-limit"), ("b", "p1", "timeout"),
        ("b", "p2", "not run (stop rule)")]
    measured.clear()
    again = fond.run_all(found, args, 0.0, float("inf"))
    assert measured == []
    assert [r.import_status for r in again] == [r.import_status for r in rows]
