"""The ``synth`` command line (MODEL §6) on the wheelchair example (MODEL §7)."""

import json
import os
import shutil
import subprocess
import sys

import pytest
from typer.testing import CliRunner

from synth.cli import app
from synth.files.io import load_pgraph, pgraph_from_json

HAVE_DOT = shutil.which("dot") is not None


@pytest.fixture
def run(wheelchair, monkeypatch):
    """Run ``synth ARGS`` inside examples/wheelchair; returns the click Result."""
    monkeypatch.chdir(wheelchair)
    runner = CliRunner()

    def invoke(*args):
        return runner.invoke(app, [str(a) for a in args], catch_exceptions=False)
    return invoke


def as_json(result) -> dict:
    obj = json.loads(result.stdout)
    assert isinstance(obj, dict)
    return obj


def assert_bad_input(result, *needles):
    assert result.exit_code == 2, (result.exit_code, result.stdout, result.stderr)
    text = result.stderr
    assert text.strip(), "the message goes to stderr"
    assert "Traceback" not in result.output and "Traceback" not in text
    for needle in needles:
        assert needle in text, (needle, text)
    return text


# ---------------------------------------------------------------- help

COMMANDS = ["check", "closure", "solves", "find-divulged", "sde", "union", "product",
            "compare", "render"]


def test_help_lists_every_command(run):
    r = run("--help")
    assert r.exit_code == 0
    for c in COMMANDS:
        assert c in r.stdout


@pytest.mark.parametrize("command", COMMANDS)
def test_every_command_has_help_and_json(run, command):
    r = run(command, "--help")
    assert r.exit_code == 0
    assert "--json" in r.stdout
    assert "Usage" in r.stdout


def test_find_divulged_help_documents_its_options(run):
    text = run("find-divulged", "--help").stdout
    for opt in ("--max-states", "--encoding", "--solver", "--timeout", "--plausible",
                "--allow-equal", "--render", "--output"):
        assert opt in text


# ---------------------------------------------------------------- check: MODEL §7

SECTION_7 = [
    ("problem.json", ["plan"], 1),
    ("problem.json", ["closure"], 0),
    ("problem.json", ["world"], 0),
    ("problem-quiet-yard.json", ["plan"], 1),
    ("problem-quiet-yard.json", ["closure"], 1),
    ("problem-quiet-yard.json", ["world"], 1),
    ("problem-quiet-yard.json", ["decoy-quiet-yard.json", "plan"], 0),
]


@pytest.mark.parametrize("problem, divulged, code", SECTION_7)
def test_check_section_7(run, problem, divulged, code):
    args = ["check", problem]
    for d in divulged:
        args += ["--divulged", d]
    r = run(*args)
    assert r.exit_code == code, r.output
    assert ("holds" if code == 0 else "violated") in r.stdout
    j = run(*args, "--json")
    assert j.exit_code == code
    obj = as_json(j)
    assert obj["ok"] is (code == 0)
    assert isinstance(obj["observer_states"], list) and obj["observer_states"]
    for s in obj["observer_states"]:
        assert {"state", "estimate", "stream", "checked"} <= set(s)
        assert isinstance(s["stream"], list) and isinstance(s["estimate"], list)
    assert bool(obj["violations"]) is (code == 1)
    for v in obj["violations"]:
        assert {"stipulation", "stream", "estimate", "executions", "state"} <= set(v)
    assert "outside" in obj


def test_check_default_is_the_plan(run):
    assert run("check", "problem.json").exit_code == 1


def test_check_plan_names_the_guests_room(run):
    obj = as_json(run("check", "problem.json", "--divulged", "plan", "--json"))
    texts = {v["stipulation"] for v in obj["violations"]}
    assert texts & {"not only(guest_M)", "not only(guest_S)"}


def test_check_quiet_yard_closure_violates_the_yard(run):
    obj = as_json(run("check", "problem-quiet-yard.json", "--divulged", "closure", "--json"))
    assert "any(yard) -> only(yard)" in {v["stipulation"] for v in obj["violations"]}


def test_check_divulged_file_relative_to_problem(run, wheelchair, monkeypatch, tmp_path):
    monkeypatch.chdir(tmp_path)
    r = run("check", wheelchair / "problem-quiet-yard.json", "-d", "decoy-quiet-yard.json",
            "-d", "plan")
    assert r.exit_code == 0, r.output


# ---------------------------------------------------------------- closure, solves

def test_closure_json(run):
    r = run("closure", "problem.json", "--json")
    assert r.exit_code == 0
    obj = as_json(r)
    assert obj["solvable"] is True
    closure = pgraph_from_json(obj["closure"])
    assert "at_L_u" in closure.initial
    assert obj["policy"] and all(isinstance(a, str) for a in obj["policy"].values())
    assert set(obj["policy"]) <= set(closure.vertices)


def test_closure_output_file(run, tmp_path):
    out = tmp_path / "closure.json"
    r = run("closure", "problem-quiet-yard.json", "-o", out)
    assert r.exit_code == 0
    assert "solvable" in r.stdout
    assert load_pgraph(out).initial == frozenset({"at_L_u"})


def test_solves_yes(run):
    r = run("solves", "problem.json")
    assert r.exit_code == 0, r.output
    obj = as_json(run("solves", "problem.json", "--json"))
    assert obj["ok"] is True
    assert {"ok", "reason", "witness"} <= set(obj)


def test_solves_no_with_witness(run, tmp_path, wheelchair):
    # a plan that enters M without looking: the guest may be there
    plan = {"vertices": {"p0": "act", "p1": "obs", "p2": "act", "p3": "obs", "p4": "act"},
            "initial": ["p0"],
            "edges": [["p0", "p1", "go_M"], ["p1", "p2", "arrive"], ["p2", "p3", "go_B"],
                      ["p3", "p4", "fresh_air"]]}
    (tmp_path / "plan.json").write_text(json.dumps(plan))
    problem = json.loads((wheelchair / "problem.json").read_text())
    problem["world"] = str(wheelchair / "world.json")
    problem["plan"] = "plan.json"
    problem["terminal"] = ["p4"]
    (tmp_path / "problem.json").write_text(json.dumps(problem))
    r = run("solves", tmp_path / "problem.json")
    assert r.exit_code == 1, r.output
    obj = as_json(run("solves", tmp_path / "problem.json", "--json"))
    assert obj["ok"] is False and obj["reason"]
    assert obj["witness"] and obj["witness"][0] == "go_M"


# ---------------------------------------------------------------- find-divulged

def test_find_divulged_quiet_yard(run, tmp_path):
    out = tmp_path / "D.json"
    r = run("find-divulged", "problem-quiet-yard.json", "-o", out, "--json")
    assert r.exit_code == 0, r.output
    obj = as_json(r)
    for key in ("status", "states", "optimal", "divulged", "within", "encoding", "seconds",
                "verified"):
        assert key in obj, key
    assert obj["status"] == "found" and obj["verified"] is True
    assert obj["encoding"] == "sat"
    D = pgraph_from_json(obj["divulged"])
    assert len(D.vertices) == obj["states"]
    assert load_pgraph(out).vertices == D.vertices
    # the answer passes the independent check, divulged as a file
    assert run("check", "problem-quiet-yard.json", "--divulged", out).exit_code == 0


def test_find_divulged_human_output_and_render(run, tmp_path):
    pic = tmp_path / "D.dot"
    r = run("find-divulged", "problem-quiet-yard.json", "--render", pic)
    assert r.exit_code == 0, r.output
    assert "found" in r.stdout
    assert pic.read_text().startswith("digraph")


def test_find_divulged_cpsat(run):
    r = run("find-divulged", "problem-quiet-yard.json", "--encoding", "cpsat", "--json")
    assert r.exit_code == 0, r.output
    assert as_json(r)["encoding"] == "cpsat"


def test_find_divulged_none_within_one_state(run):
    # one vertex carries no edge, so it cannot contain the plan's executions
    r = run("find-divulged", "problem-quiet-yard.json", "--max-states", "1", "--json")
    assert r.exit_code == 1, r.output
    obj = as_json(r)
    assert obj["status"] == "none" and obj["divulged"] is None


# ---------------------------------------------------------------- sde, union, product, compare

def test_sde_prints_pgraph_json(run):
    r = run("sde", "plan.json")
    assert r.exit_code == 0
    G = pgraph_from_json(json.loads(r.stdout))
    assert len(G.vertices) <= 8


def test_sde_output_file(run, tmp_path):
    out = tmp_path / "sde.json"
    r = run("sde", "world.json", "-o", out)
    assert r.exit_code == 0 and "wrote" in r.stdout
    assert load_pgraph(out)
    j = run("sde", "world.json", "-o", out, "--json")
    assert as_json(j)["vertices"] == len(load_pgraph(out).vertices)


def test_union_and_compare(run, tmp_path):
    out = tmp_path / "u.json"
    r = run("union", "plan-quiet-yard.json", "decoy-quiet-yard.json", "-o", out)
    assert r.exit_code == 0
    c = run("compare", "plan-quiet-yard.json", out, "--json")
    assert c.exit_code == 0
    obj = as_json(c)
    assert obj["relation"] == "subset"
    assert obj["a_not_b"] is None and obj["b_not_a"][0] == "check_S"
    h = run("compare", out, "plan-quiet-yard.json")
    assert h.exit_code == 0 and "superset" in h.stdout


def test_union_prints_json(run):
    r = run("union", "plan.json", "decoy-quiet-yard.json")
    assert r.exit_code == 0
    assert len(pgraph_from_json(json.loads(r.stdout)).vertices) == 16


def test_product_and_compare_equal(run, tmp_path):
    out = tmp_path / "p.json"
    assert run("product", "plan.json", "world.json", "-o", out).exit_code == 0
    obj = as_json(run("compare", out, "plan.json", "--json"))
    assert obj == {"relation": "equal", "a_not_b": None, "b_not_a": None}


def test_compare_incomparable(run):
    obj = as_json(run("compare", "plan.json", "plan-quiet-yard.json", "--json"))
    assert obj["relation"] == "incomparable"
    assert obj["a_not_b"][-1] == "fresh_air" and obj["b_not_a"][-1] == "arrive"


# ---------------------------------------------------------------- render

def test_render_dot(run, tmp_path):
    out = tmp_path / "w.dot"
    r = run("render", "world-quiet-yard.json", "-o", out)
    assert r.exit_code == 0
    text = out.read_text()
    assert "shape=box" in text and "shape=circle" in text


def test_render_filter(run, tmp_path):
    f = tmp_path / "filter.json"
    f.write_text(json.dumps({"vertices": ["i", "j"], "initial": ["i"], "edges": [["i", "j", "x"]]}))
    out = tmp_path / "f.dot"
    assert run("render", f, "-o", out, "--json").exit_code == 0
    assert "shape=ellipse" in out.read_text()


@pytest.mark.skipif(not HAVE_DOT, reason="Graphviz's 'dot' is not installed (.ci/run installs it)")
def test_render_svg(run, tmp_path):
    out = tmp_path / "plan.svg"
    r = run("render", "plan-quiet-yard.json", "-o", out, "--json")
    assert r.exit_code == 0
    assert as_json(r)["output"] == str(out)
    assert b"</svg>" in out.read_bytes()


# ---------------------------------------------------------------- bad input → exit 2

def test_missing_file(run):
    text = assert_bad_input(run("check", "nope.json"), "nope.json")
    assert "no such" in text


@pytest.mark.parametrize("command", [["sde"], ["union", "plan.json"], ["product", "plan.json"],
                                     ["compare", "plan.json"], ["render", "-o", "x.dot"],
                                     ["closure"], ["solves"], ["find-divulged"]])
def test_missing_file_every_command(run, command):
    assert_bad_input(run(*command, "nope.json"), "nope.json")


def test_bad_json(run, tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text('{"world": "world.json",')
    assert_bad_input(run("check", bad), "bad.json", "JSON")
    assert_bad_input(run("sde", bad), "bad.json")


def test_unknown_key(run, tmp_path, wheelchair):
    obj = json.loads((wheelchair / "problem.json").read_text())
    obj["world"] = str(wheelchair / "world.json")
    obj["plan"] = str(wheelchair / "plan.json")
    obj["stipluations"] = []
    p = tmp_path / "typo.json"
    p.write_text(json.dumps(obj))
    assert_bad_input(run("check", p), "typo.json", "stipluations")
    assert_bad_input(run("find-divulged", p), "stipluations")


def test_bad_divulged_value(run):
    assert_bad_input(run("check", "problem.json", "--divulged", "plans"), "--divulged", "plans")


def test_bad_encoding(run):
    r = run("find-divulged", "problem.json", "--encoding", "maxsat")
    assert_bad_input(r, "maxsat")


def test_non_integer_max_states(run):
    assert_bad_input(run("find-divulged", "problem.json", "--max-states", "three"), "three")


def test_unknown_picture_format(run):
    assert_bad_input(run("render", "plan.json", "-o", "plan.gif"), "plan.gif")


def test_usage_errors_exit_2(run):
    assert run("product", "plan.json").exit_code == 2
    assert run("no-such-command").exit_code == 2
    assert run("check", "problem.json", "--frobnicate").exit_code == 2


def test_bad_pgraph_names_file_and_key(run, tmp_path):
    g = tmp_path / "g.json"
    g.write_text(json.dumps({"vertices": {"a": "ack"}, "initial": ["a"], "edges": []}))
    assert_bad_input(run("sde", g), "g.json", "ack")


# ---------------------------------------------------------------- the real console script

def _synth() -> list[str]:
    exe = shutil.which("synth")
    return [exe] if exe else [sys.executable, "-m", "synth.cli"]


def test_console_script_json(wheelchair):
    p = subprocess.run(_synth() + ["compare", "plan.json", "plan.json", "--json"],
                       cwd=wheelchair, capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    assert json.loads(p.stdout)["relation"] == "equal"


def test_console_script_bad_input(wheelchair):
    p = subprocess.run(_synth() + ["sde", "missing.json"], cwd=wheelchair,
                       capture_output=True, text=True, timeout=120,
                       env={**os.environ, "COLUMNS": "200"})
    assert p.returncode == 2
    assert "missing.json" in p.stderr and "Traceback" not in p.stderr
    assert p.stdout == ""


def test_find_divulged_unknown_on_time_limit(run):
    r = run("find-divulged", "problem-quiet-yard.json", "--timeout", "1e-9", "--json")
    assert r.exit_code == 3, r.output
    assert as_json(r)["status"] == "unknown"


def test_bad_solver_and_timeout(run):
    assert_bad_input(run("find-divulged", "problem.json", "--solver", "nosuchsat"), "nosuchsat")
    assert_bad_input(run("find-divulged", "problem.json", "--timeout", "soon"), "soon")
    assert_bad_input(run("find-divulged", "problem.json", "--max-states", "0"), "max-states")


def test_unwritable_output(run, tmp_path):
    target = tmp_path / "no" / "such" / "dir" / "out.json"
    r = run("sde", "plan.json", "-o", target)
    assert_bad_input(r, str(target), "cannot write")
    assert not target.exists()


def test_missing_required_arguments(run):
    assert run("union").exit_code == 2
    assert run("render", "plan.json").exit_code == 2
    assert run("check").exit_code == 2


def test_json_is_one_object_and_nothing_else(run):
    for args in (["check", "problem.json", "--json"], ["closure", "problem.json", "--json"],
                 ["solves", "problem.json", "--json"], ["sde", "plan.json", "--json"],
                 ["compare", "plan.json", "plan.json", "--json"]):
        r = run(*args)
        assert isinstance(json.loads(r.stdout), dict), args
