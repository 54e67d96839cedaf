"""The ``synth`` command line (MODEL §6) on the wheelchair example (MODEL §7)."""

import json
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from typer.testing import CliRunner

from synth.cli import app
from synth.files.io import load_pgraph, pgraph_from_json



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


def test_long_tables_show_max_rows_and_count_the_rest(run, monkeypatch):
    """The human report of a large result shows MAX_ROWS rows of a table and one that
    counts the others; --json still gives every row."""
    import synth.cli.output as cli
    policy = as_json(run("closure", "problem.json", "--json"))["policy"]
    assert len(policy) > 3
    monkeypatch.setattr(cli, "MAX_ROWS", 3)
    r = run("closure", "problem.json")
    assert r.exit_code == 0
    shown = [v for v in policy if re.search(rf"\b{re.escape(v)}\b", r.stdout)]
    assert len(shown) == 3, shown
    assert f"… {len(policy) - 3} more row" in r.stdout and "--json gives them all" in r.stdout
    assert len(as_json(run("closure", "problem.json", "--json"))["policy"]) == len(policy)
    monkeypatch.setattr(cli, "MAX_ROWS", len(policy))
    assert "more row" not in run("closure", "problem.json").stdout
    monkeypatch.setattr(cli, "MAX_ROWS", len(policy) - 1)
    assert "… 1 more row (" in run("closure", "problem.json").stdout
    monkeypatch.setattr(cli, "MAX_ROWS", 1)              # and the divulged plan's edges
    r = run("find-divulged", "problem-quiet-yard.json")
    assert r.exit_code == 0 and "more row" in r.stdout, r.stdout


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


def test_render_a_problem_draws_its_plan_or_its_world(run, tmp_path):
    plan, world = tmp_path / "p.dot", tmp_path / "w.dot"
    r = run("render", "problem-quiet-yard.json", "-o", plan, "--json")
    assert r.exit_code == 0, r.output
    assert as_json(r)["vertices"] == len(load_pgraph("plan-quiet-yard.json").vertices)
    r = run("render", "problem-quiet-yard.json", "--part", "world", "-o", world, "--json")
    assert r.exit_code == 0, r.output
    assert as_json(r)["vertices"] == len(load_pgraph("world-quiet-yard.json").vertices)
    assert plan.read_text() != world.read_text()


def test_render_a_planless_problem_needs_part_world(run, tmp_path):
    r = run("render", "problem-pair.json", "-o", tmp_path / "p.dot")
    assert_bad_input(r, "problem-pair.json", "plan", "--part world")
    assert run("render", "problem-pair.json", "--part", "world", "-o",
               tmp_path / "w.dot").exit_code == 0


def test_render_part_on_a_pgraph_is_bad_input(run, tmp_path):
    r = run("render", "plan-quiet-yard.json", "--part", "world", "-o", tmp_path / "p.dot")
    assert_bad_input(r, "plan-quiet-yard.json", "--part", "'world'")
    assert not (tmp_path / "p.dot").exists()


@pytest.mark.needs("dot")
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
    """The console script installed next to this interpreter (not another one on PATH)."""
    exe = os.path.join(os.path.dirname(sys.executable), "synth")
    return [exe] if os.path.exists(exe) else [sys.executable, "-m", "synth.cli"]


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


# ---------------------------------------------------------------- help (MODEL §6)

def _commands():
    import typer.main
    return sorted(typer.main.get_command(app).commands)


PLACEHOLDER = re.compile(r"(?:^|\s)<(?:bool|str|int|float|path|list\[[^\]]*\]|[a-z|]+)>", re.M)


def _option_entries(help_text: str) -> list[tuple[str, str]]:
    """(first option name, its whole entry) for each entry of the Options section."""
    section = help_text.split("Options:", 1)[1].split("\n\n")[0]
    entries, current = [], None
    for line in section.splitlines():
        m = re.match(r"  (-[\w-]+)(?:, (--[\w-]+))?", line)
        if m:
            current = [m.group(2) or m.group(1), line]
            entries.append(current)
        elif current is not None:
            current[1] += " " + line.strip()
    return [(name, re.sub(r"\s+", " ", text)) for name, text in entries]


def _flags(command) -> set[str]:
    """The option names of ``command`` (None: the root) that take no value."""
    import typer.main
    cmd = typer.main.get_command(app)
    if command is not None:
        cmd = cmd.commands[command]
    return {o for p in cmd.params if getattr(p, "is_flag", False) for o in p.opts} | \
        {"--help", "-h"}


@pytest.mark.parametrize("command", [None] + _commands())
def test_help_has_no_type_placeholders_and_shows_defaults(run, command):
    r = run(*([] if command is None else [command]), "--help")
    assert r.exit_code == 0
    assert not PLACEHOLDER.search(r.stdout), r.stdout
    assert "╭" not in r.stdout
    flags = _flags(command)
    assert "--json" in flags or command is None
    for name, entry in _option_entries(r.stdout):
        if name not in flags:
            assert "[default: " in entry or "[required]" in entry, entry
            assert "[default: (" not in entry, entry


def test_help_points_to_the_model_document(run):
    assert "docs/MODEL.md" in run("--help").stdout
    for command in ("check", "closure", "solves", "find-divulged", "sde", "generate"):
        text = run(command, "--help").stdout
        assert re.search(r"docs/MODEL\.md\s+§\d", text), command
        assert not re.search(r"(?<!docs/)MODEL §", text), command


def test_root_help_documents_the_exit_codes(run):
    text = run("--help").stdout
    for code, words in ((0, "found"), (1, "violated"), (2, "bad input"), (3, "unknown"),
                        (4, "internal error")):
        assert re.search(rf"^\s+{code}\s+.*{words}", text, re.M), code
    assert "SYNTH_DEBUG=1" in text and "--debug" in text


def test_find_divulged_help_shows_its_defaults(run):
    text = re.sub(r"\s+", " ", run("find-divulged", "--help").stdout)
    from synth.encodings import DEFAULT_SOLVER
    assert "[default: sat]" in text and f"[default: {DEFAULT_SOLVER}]" in text
    assert "[default: no time limit]" in text and "[default: none: any size (with --decoy: 12)]" in text
    from synth.synthesis.strategy import DEFAULT_NODE_BUDGET
    assert f"may end 'unknown'. [default: {DEFAULT_NODE_BUDGET}]" in text


# ---------------------------------------------------------------- one error style

@pytest.mark.parametrize("args, needle", [
    (["check"], "missing argument 'PROBLEM'"),
    (["check", "problem.json", "--frobnicate"], "--frobnicate"),
    (["no-such-command"], "no-such-command"),
    (["find-divulged", "problem.json", "--max-states", "three"], "three"),
    (["find-divulged", "problem.json", "--encoding", "maxsat"], "maxsat"),
    (["product", "plan.json"], "missing argument"),
    (["render", "plan.json"], "--output"),
])
def test_usage_errors_are_one_synth_error_line(run, args, needle):
    r = run(*args)
    text = assert_bad_input(r, needle)
    assert text.startswith("synth: error: ") and text.count("\n") == 1, text
    assert "╭" not in text and "Usage:" not in text
    assert "--help" in text


def test_input_errors_have_the_same_style(run):
    text = assert_bad_input(run("check", "nope.json"), "nope.json")
    assert text.startswith("synth: error: ") and text.count("\n") == 1


def test_no_arguments_shows_the_help(run):
    r = run()
    assert r.exit_code == 2 and "Usage:" in r.stderr + r.stdout


# ---------------------------------------------------------------- internal errors: exit 4

@pytest.fixture
def broken_sde(monkeypatch):
    import synth.model.ops as ops

    def boom(G):
        raise RuntimeError("boom\nsecond line")
    monkeypatch.setattr(ops, "sde", boom)


@pytest.mark.parametrize("error", [RuntimeError("boom"), RecursionError("deep"),
                                   KeyError("k")])
def test_an_unexpected_exception_exits_4_with_one_line(run, monkeypatch, error):
    import synth.model.ops as ops

    def fail(G):
        raise error
    monkeypatch.setattr(ops, "sde", fail)
    monkeypatch.delenv("SYNTH_DEBUG", raising=False)
    r = run("sde", "plan.json")
    assert r.exit_code == 4
    assert r.stderr.startswith("synth: internal error: " + type(error).__name__)
    assert r.stderr.count("\n") == 1 and "Traceback" not in r.stderr
    assert "--debug" in r.stderr and r.stdout == ""


def test_the_traceback_only_under_debug(run, broken_sde, monkeypatch):
    monkeypatch.delenv("SYNTH_DEBUG", raising=False)
    assert "second line" not in run("sde", "plan.json").stderr
    r = run("--debug", "sde", "plan.json")
    assert r.exit_code == 4 and "Traceback" in r.stderr and "boom" in r.stderr
    monkeypatch.setenv("SYNTH_DEBUG", "1")
    r = run("sde", "plan.json")
    assert r.exit_code == 4 and "Traceback" in r.stderr
    monkeypatch.setenv("SYNTH_DEBUG", "0")
    assert "Traceback" not in run("sde", "plan.json").stderr


def test_a_verification_error_is_an_internal_error(run, monkeypatch):
    import synth.synthesis.divulged as synthesis
    from synth.errors import VerificationError

    def wrong(*args, **kwargs):
        raise VerificationError("decoded D fails")
    monkeypatch.setattr(synthesis, "find_divulged", wrong)
    r = run("find-divulged", "problem.json")
    assert r.exit_code == 4 and "internal error: VerificationError: decoded D fails" in r.stderr


def test_console_script_internal_error(wheelchair):
    code = ("import sys, synth.model.ops as ops; ops.sde = lambda g: 1 / 0; "
            "from synth.cli import main; sys.argv = ['synth', 'sde', 'plan.json']; main()")
    env = {k: v for k, v in os.environ.items() if k != "SYNTH_DEBUG"}
    p = subprocess.run([sys.executable, "-c", code], cwd=wheelchair, capture_output=True,
                       text=True, timeout=120, env=env)
    assert p.returncode == 4, p.stderr
    assert p.stderr.startswith("synth: internal error: ZeroDivisionError")
    assert "Traceback" not in p.stderr


def test_console_script_collects_garbage_less_often(wheelchair):
    code = ("import gc, sys; from synth.cli import main; sys.argv = ['synth', '--help']\n"
            "try:\n    main()\nexcept SystemExit:\n    print(gc.get_threshold())")
    p = subprocess.run([sys.executable, "-c", code], cwd=wheelchair, capture_output=True,
                       text=True, timeout=120)
    assert p.stdout.splitlines()[-1] == "(200000, 30, 30)", p.stderr


# ---------------------------------------------------------------- outputs checked first

@pytest.fixture
def no_search(monkeypatch):
    """find_divulged, closure and sde replaced by functions that record being called."""
    import synth.model.closure as closure_mod
    import synth.model.ops as ops
    import synth.synthesis.divulged as synthesis
    calls = []
    for module, name in ((synthesis, "find_divulged"), (closure_mod, "closure"), (ops, "sde"),
                         (ops, "union"), (ops, "product")):
        monkeypatch.setattr(module, name, lambda *a, _n=name, **k: calls.append(_n))
    return calls


@pytest.mark.parametrize("args", [
    ["find-divulged", "problem.json", "-o", "{missing}/D.json"],
    ["find-divulged", "problem.json", "--render", "{missing}/D.dot"],
    ["find-divulged", "problem.json", "-o", "{dir}"],
    ["closure", "problem.json", "-o", "{missing}/c.json"],
    ["closure", "problem.json", "-o", "{dir}"],
    ["sde", "plan.json", "-o", "{missing}/s.json"],
    ["union", "plan.json", "plan.json", "-o", "{dir}"],
    ["product", "plan.json", "world.json", "-o", "{missing}/p.json"],
    ["render", "plan.json", "-o", "{missing}/p.dot"],
    ["render", "plan.json", "-o", "{dir}/p.gif"],
    ["generate", "homes", "--size", "2", "-o", "{file}"],
    ["bench", "--family", "homes", "--sizes", "2", "--out", "{file}"],
    ["bench", "--family", "homes", "--sizes", "2", "--out", "{file}/sub"],
])
def test_output_paths_are_checked_before_any_work(run, tmp_path, no_search, args):
    (tmp_path / "a-file").write_text("x")
    places = {"missing": str(tmp_path / "no" / "such"), "dir": str(tmp_path),
              "file": str(tmp_path / "a-file")}
    args = [a.format(**places) for a in args]
    text = assert_bad_input(run(*args))
    assert no_search == []
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a-file"]
    assert any(w in text for w in ("no such folder", "is a directory", "is a file",
                                   "not a folder", "picture format")), text


def test_svg_without_graphviz_is_refused_before_the_search(run, tmp_path, no_search,
                                                           monkeypatch):
    import synth.cli.common as cli
    monkeypatch.setattr(cli.shutil, "which", lambda name: None)
    out, pic = tmp_path / "D.json", tmp_path / "D.svg"
    text = assert_bad_input(run("find-divulged", "problem.json", "-o", out, "--render", pic),
                            "Graphviz", "D.svg")
    assert no_search == [] and not out.exists()
    assert "--render" in text
    assert_bad_input(run("render", "plan.json", "-o", tmp_path / "p.png"), "Graphviz")
    assert run("render", "plan.json", "-o", tmp_path / "p.dot").exit_code == 0


def test_unwritable_folder_is_refused_first(run, tmp_path, no_search):
    if os.geteuid() == 0:
        locked = tmp_path / "file-as-parent"
        locked.write_text("x")
        target = locked / "D.json"          # root may write anywhere; a file is no folder
    else:
        locked = tmp_path / "locked"
        locked.mkdir(mode=0o500)
        target = locked / "D.json"
    assert_bad_input(run("find-divulged", "problem.json", "-o", target), "--output")
    assert no_search == []


# ---------------------------------------------------------------- --solver, --timeout

def test_the_solver_error_lists_exactly_the_accepted_solvers(run):
    from synth.encodings.registry import check_solver as _check_solver, solver_names
    for bad in ("nosuchsat", "kissat", "ks"):
        text = assert_bad_input(run("find-divulged", "problem.json", "--solver", bad), bad)
        listed = text.split("choose one of ", 1)[1].split(" (got")[0].split(", ")
        assert listed == list(solver_names())
    assert not any(n.startswith("kissat") or n in ("ks", "ks4") for n in solver_names())
    for name in solver_names():
        assert _check_solver("sat", name) == name


def test_every_listed_solver_runs_the_search(run):
    from synth.synthesis.divulged import solver_names
    groups = {"cadical195", "glucose4", "minisat22", "lingeling", "maplesat", "ergo"}
    for name in sorted(groups & set(solver_names())):
        r = run("find-divulged", "problem.json", "--solver", name, "--json")
        assert r.exit_code == 0, (name, r.output)


def test_a_solver_that_cannot_be_stopped_is_refused_with_a_time_limit(run):
    """Lingeling has neither interrupt() nor budgets in python-sat: with --timeout it is
    bad input (exit 2; find_divulged checks it first), without it the search runs.
    Every other accepted solver can be stopped."""
    from synth.encodings.cnf import stoppable_name
    from synth.encodings.registry import check_solver as _check_solver, solver_names
    text = assert_bad_input(run("find-divulged", "problem.json", "--solver", "lingeling",
                                "--timeout", "30"), "--solver", "lingeling")
    assert "cannot stop this solver at a time limit" in text
    assert_bad_input(run("bench", "--family", "homes", "--solvers", "lingeling"), "--solver",
                     "lingeling")
    assert _check_solver("sat", "lingeling") == "lingeling"
    assert _check_solver("sat", "glucose4+minisat22", timed=True) == "glucose4+minisat22"
    stoppable = {n for n in solver_names() if stoppable_name(n)}
    assert set(solver_names()) - stoppable == {"lingeling", "lgl"}


def test_find_pair_refuses_a_solver_it_cannot_stop_too(run):
    text = assert_bad_input(run("find-pair", "problem.json", "--solver", "lgl", "--timeout",
                                "30"), "--solver", "lgl")
    assert "cannot stop this solver at a time limit" in text


@pytest.mark.parametrize("value", ["0", "-1", "inf", "nan", "soon", "-inf", "0.0"])
def test_timeout_is_validated_the_same_way_everywhere(run, value, no_search):
    texts = []
    for args in (["find-divulged", "problem.json"], ["bench", "--family", "homes"]):
        text = assert_bad_input(run(*args, "--timeout", value), "--timeout", value)
        texts.append(text.split("(see")[0])
    assert texts[0] == texts[1]
    assert no_search == []


def test_a_timeout_while_loading_answers_unknown(run):
    r = run("find-divulged", "problem.json", "--timeout", "1e-9", "--json")
    assert r.exit_code == 3
    obj = as_json(r)
    assert obj["status"] == "unknown" and obj["divulged"] is None
    assert "time limit reached while reading" in obj["message"]
    assert obj["warnings"] == []
    h = run("find-divulged", "problem.json", "--timeout", "1e-9")
    assert h.exit_code == 3 and "unknown" in h.stdout and "time limit" in h.stdout


# ---------------------------------------------------------------- singular and plural

def test_counts_agree_with_their_nouns(run, tmp_path):
    one = tmp_path / "one.json"
    one.write_text(json.dumps({"vertices": {"a": "act"}, "initial": ["a"], "edges": []}))
    r = run("sde", one, "-o", tmp_path / "o.json")
    assert "1 vertex, 0 edges" in r.stdout
    two = tmp_path / "two.json"
    two.write_text(json.dumps({"vertices": {"a": "act", "b": "obs"}, "initial": ["a"],
                               "edges": [["a", "b", "x"]]}))
    assert "2 vertices, 1 edge" in run("sde", two, "-o", tmp_path / "t.json").stdout


def test_one_violation_is_singular(run, tmp_path, wheelchair):
    obj = json.loads((wheelchair / "problem.json").read_text())
    obj.update(world=str(wheelchair / "world.json"), plan=str(wheelchair / "plan.json"),
               stipulations=["false"])
    (tmp_path / "p.json").write_text(json.dumps(obj))
    r = run("check", tmp_path / "p.json", "-d", "world")
    assert r.exit_code == 1
    n = len(as_json(run("check", tmp_path / "p.json", "-d", "world", "--json"))["violations"])
    assert f"violated: {n} violation{'s' if n != 1 else ''}" in r.stdout
    assert "(s)" not in r.stdout


# ---------------------------------------------------------------- warnings

def _variant(tmp_path, wheelchair, **changes) -> str:
    obj = json.loads((wheelchair / "problem.json").read_text())
    obj.update(world=str(wheelchair / "world.json"), plan=str(wheelchair / "plan.json"))
    for k, v in changes.items():
        if v is None:
            obj.pop(k, None)
        else:
            obj[k] = v
    path = tmp_path / "variant.json"
    path.write_text(json.dumps(obj))
    return str(path)


@pytest.mark.parametrize("args", [["check"], ["check", "-d", "world"], ["closure"], ["solves"],
                                  ["find-divulged"]])
def test_foreign_disclosure_keys_warn_and_go_on(run, tmp_path, wheelchair, args):
    obj = json.loads((wheelchair / "problem.json").read_text())
    path = _variant(tmp_path, wheelchair,
                    disclosure={**obj["disclosure"], "teleport": "act"})
    r = run(*args[:1], path, *args[1:], "--json")
    assert r.exit_code in (0, 1), r.output
    assert "synth: warning: " in r.stderr and "disclosure.teleport" in r.stderr
    warnings = as_json(r)["warnings"]
    assert len(warnings) == 1 and "disclosure.teleport" in warnings[0]
    plain = run(*args[:1], "problem.json", *args[1:], "--json")
    assert as_json(plain)["warnings"] == [] and "warning" not in plain.stderr


def test_a_label_that_is_not_a_string_is_still_an_error(run, tmp_path, wheelchair):
    path = _variant(tmp_path, wheelchair, disclosure={"go_M": 3})
    assert_bad_input(run("check", path), "disclosure.go_M", "must be a string")


# ---------------------------------------------------------------- problems without a plan

@pytest.mark.parametrize("args, code", [
    (["solves"], 2), (["check"], 2), (["check", "-d", "plan"], 2),
    (["check", "-d", "closure", "-d", "plan"], 2), (["find-divulged"], 2),
    (["closure"], 0), (["check", "-d", "closure"], 0), (["check", "-d", "world"], 0),
    (["check", "-d", "plan.json"], 1),
])
def test_commands_without_a_plan(run, tmp_path, wheelchair, args, code):
    path = _variant(tmp_path, wheelchair, plan=None, terminal=None)
    r = run(args[0], path, *[a if a != "plan.json" else str(wheelchair / a) for a in args[1:]])
    assert r.exit_code == code, r.output
    if code == 2:
        assert_bad_input(r, "variant.json", "plan", "has no plan")


def test_scope_executed_needs_the_plan(run, tmp_path, wheelchair):
    path = _variant(tmp_path, wheelchair, plan=None, terminal=None, scope="executed")
    assert_bad_input(run("check", path, "-d", "world"), "has no plan", "executed")
    assert run("closure", path).exit_code == 0


# ---------------------------------------------------------------- names that are not text

SURROGATE_FILES = {
    "vertex": lambda w: {**w, "vertices": {**w["vertices"], "x\ud800": "act"}},
    "event": lambda w: {**w, "edges": w["edges"] + [[w["initial"][0], next(
        v for v, t in w["vertices"].items() if t == "obs"), "e\udc00"]]},
    "group": lambda w: {**w, "groups": {**w.get("groups", {}), "g\udfff": []}},
}


@pytest.mark.parametrize("what", sorted(SURROGATE_FILES))
@pytest.mark.parametrize("args", [
    ["check", "{problem}"], ["check", "{problem}", "--json"], ["closure", "{problem}", "-o",
                                                                "{out}"],
    ["closure", "{problem}", "--json"], ["solves", "{problem}"],
    ["find-divulged", "{problem}", "-o", "{out}"], ["find-divulged", "{problem}", "--json"],
    ["sde", "{world}"], ["sde", "{world}", "-o", "{out}"], ["union", "{world}", "{world}"],
    ["product", "{world}", "{world}"], ["compare", "{world}", "{world}"],
    ["render", "{world}", "-o", "{pic}"], ["check", "problem.json", "-d", "{world}"],
])
def test_lone_surrogates_are_refused_by_every_command(run, tmp_path, wheelchair, what, args):
    world = SURROGATE_FILES[what](json.loads((wheelchair / "world.json").read_text()))
    (tmp_path / "w.json").write_text(json.dumps(world))          # ASCII: "\\ud800" escapes
    problem = _variant(tmp_path, wheelchair, world=str(tmp_path / "w.json"))
    places = {"problem": problem, "world": str(tmp_path / "w.json"),
              "out": str(tmp_path / "out.json"), "pic": str(tmp_path / "w.dot")}
    r = run(*[a.format(**places) for a in args])
    text = assert_bad_input(r, "w.json", "lone surrogate")
    assert "\\ud" in text or "\\udc" in text or "\\udf" in text
    assert not (tmp_path / "out.json").exists() and not (tmp_path / "w.dot").exists()


def test_an_output_path_that_is_not_text_is_written_and_shown_escaped(run, tmp_path):
    target = str(tmp_path / "s\udcff.json")                      # a byte 0xff in the name
    r = run("sde", "plan.json", "-o", target)
    assert r.exit_code == 0, r.output
    assert "s\\udcff.json" in r.stdout
    assert any(p.name.encode("utf-8", "surrogateescape") == b"s\xff.json"
               for p in tmp_path.iterdir())


def test_console_script_lone_surrogate(wheelchair, tmp_path):
    world = SURROGATE_FILES["vertex"](json.loads((wheelchair / "world.json").read_text()))
    (tmp_path / "w.json").write_text(json.dumps(world))
    p = subprocess.run(_synth() + ["sde", str(tmp_path / "w.json"), "--json"],
                       capture_output=True, text=True, timeout=120)
    assert p.returncode == 2 and p.stderr.startswith("synth: error: ")
    assert "Traceback" not in p.stderr and p.stdout == ""


# ---------------------------------------------------------------- messages, exactly

HINT = " (see 'synth {} --help')\n"


@pytest.mark.parametrize("args, line", [
    (["check"], "synth: error: missing argument 'PROBLEM'" + HINT.format("check")),
    (["check", "problem.json", "--frob"],
     "synth: error: no such option: --frob" + HINT.format("check")),
    (["find-divulged", "problem.json", "--max-states", "0"],
     "synth: error: invalid value for '--max-states': must be at least 1, got '0'"
     + HINT.format("find-divulged")),
    (["find-divulged", "problem.json", "--max-states", "1.5"],
     "synth: error: invalid value for '--max-states': must be an integer, got '1.5'"
     + HINT.format("find-divulged")),
    (["find-divulged", "problem.json", "--max-states", "1234567890123"],
     "synth: error: invalid value for '--max-states': must be an integer of at most 12 digits, "
     "got '1234567890123'" + HINT.format("find-divulged")),
    (["find-divulged", "problem.json", "--timeout", "soon"],
     "synth: error: invalid value for '--timeout': must be a number of seconds, got 'soon'"
     + HINT.format("find-divulged")),
    (["find-divulged", "problem.json", "--timeout", "-2"],
     "synth: error: invalid value for '--timeout': must be a finite number of seconds greater "
     "than 0, got '-2'" + HINT.format("find-divulged")),
    (["bench", "--jobs", "0"],
     "synth: error: invalid value for '--jobs' / '-j': must be at least 1, got '0'"
     + HINT.format("bench")),
])
def test_usage_error_lines(run, args, line):
    r = run(*args)
    assert r.exit_code == 2 and r.stderr == line


def test_long_option_values_are_shown_cut_short(run):
    r = run("find-divulged", "problem.json", "--timeout", "x" * 500)
    assert r.exit_code == 2 and "'xxxx" in r.stderr and len(r.stderr) < 200
    r = run("find-divulged", "problem.json", "--max-states", "9" * 500)
    assert r.exit_code == 2 and len(r.stderr) < 200


@pytest.mark.parametrize("error, line", [
    (RuntimeError("boom\nsecond line"), "RuntimeError: boom"),
    (NotImplementedError(), "NotImplementedError"),
    (KeyError(""), "KeyError: ''"),
    (ValueError("  spaced  "), "ValueError: spaced"),
])
def test_internal_error_lines(run, monkeypatch, error, line):
    import synth.model.ops as ops

    def fail(G):
        raise error
    monkeypatch.setattr(ops, "sde", fail)
    monkeypatch.delenv("SYNTH_DEBUG", raising=False)
    r = run("sde", "plan.json")
    assert r.stderr == (f"synth: internal error: {line} (a bug in synth; run again with --debug "
                        f"or SYNTH_DEBUG=1 for the traceback, and please report it)\n")


def test_internal_error_messages_are_cut_short(run, monkeypatch):
    import synth.model.ops as ops

    def fail(G):
        raise RuntimeError("x" * 1000)
    monkeypatch.setattr(ops, "sde", fail)
    r = run("sde", "plan.json")
    detail = "RuntimeError: " + "x" * 1000
    assert r.stderr.startswith("synth: internal error: " + detail[:197] + "... (a bug")


# ---------------------------------------------------------------- the human report of find-divulged

def _human_agrees_with_json(run, *args):
    """The human report shows what the JSON answer says (the JSON is the oracle)."""
    obj = as_json(run(*args, "--json"))
    text = run(*args).stdout
    flat = re.sub(r" \n", "\n", re.sub(r"[ \t]+", " ", text))
    assert obj["status"] in text.splitlines()[0]
    shown = {True: "yes", False: "no"}
    for key in ("states", "optimal", "within", "encoding", "verified"):
        if obj[key] is not None:
            value = shown[obj[key]] if isinstance(obj[key], bool) else obj[key]
            assert f" {key} {value}\n" in flat, (key, flat)
    for item in obj["explanation"]:
        assert f"stipulation: {item['stipulation']}" in text
    if obj["message"]:
        assert obj["message"] in " ".join(text.split())
    return obj, text


def test_find_divulged_human_report_found(run, tmp_path):
    out, pic = tmp_path / "D.json", tmp_path / "D.dot"
    obj, text = _human_agrees_with_json(run, "find-divulged", "problem-quiet-yard.json",
                                        "-o", out, "--render", pic)
    D = pgraph_from_json(obj["divulged"])
    assert f"D ({len(D.vertices)} vertices, {len(D.edges)} edges; initial: " \
           f"{', '.join(sorted(D.initial))})" in text
    for e in D.edges:
        row = [f"{e.source} ({D.types[e.source]})", ", ".join(sorted(e.labels)),
               f"{e.target} ({D.types[e.target]})"]
        assert re.search(r"\s*│\s*".join(map(re.escape, row)), text), row
    assert f"wrote {out}" in text and f"drew {pic}" in text
    assert " seconds " in re.sub(r"[ \t]+", " ", text)


def test_find_divulged_human_report_none(run):
    obj, text = _human_agrees_with_json(run, "find-divulged", "problem-quiet-yard.json",
                                        "--max-states", "1")
    assert obj["status"] == "none" and "D (" not in text and "wrote" not in text
    if obj["explanation"]:
        assert "why: these cannot hold together:" in text


def test_find_divulged_human_report_explains(run, tmp_path, wheelchair):
    path = _variant(tmp_path, wheelchair, stipulations=["false"], observer="world")
    obj, text = _human_agrees_with_json(run, "find-divulged", path)
    assert obj["status"] == "none" and obj["explanation"]
    assert "why: these cannot hold together:\n  - stipulation: false" in text


# ---------------------------------------------------------------- graph reports

def test_graph_report_json_and_text(run, tmp_path):
    out = tmp_path / "s.json"
    obj = as_json(run("sde", "world.json", "-o", out, "--json"))
    G = load_pgraph(out)
    assert obj == {"output": str(out), "vertices": len(G.vertices), "edges": len(G.edges)}
    text = run("product", "plan.json", "world.json", "-o", out).stdout
    P = load_pgraph(out)
    assert text == f"wrote {out}: product with {len(P.vertices)} vertices, {len(P.edges)} edges\n"
    r = run("union", "plan.json", "plan.json")
    assert pgraph_from_json(json.loads(r.stdout)).vertices


def test_graph_inputs_that_are_folders_or_missing(run, tmp_path):
    assert_bad_input(run("sde", tmp_path), str(tmp_path), "is a directory, not a p-graph file")
    assert_bad_input(run("sde", tmp_path / "x.json"), "no such p-graph file")
    assert_bad_input(run("check", tmp_path), "is a directory, not a problem file")


def test_render_reads_filters_and_reports_their_errors(run, tmp_path):
    f = tmp_path / "filter.json"
    f.write_text(json.dumps({"vertices": ["i", "i"], "initial": ["i"], "edges": []}))
    assert_bad_input(run("render", f, "-o", tmp_path / "f.dot"), "filter.json", "vertices[1]",
                     "listed twice")
    f.write_text(json.dumps(["not", "an", "object"]))
    assert_bad_input(run("render", f, "-o", tmp_path / "f.dot"), "filter.json",
                     "must be a JSON object")
    f.write_text("[" * 50 + "]" * 50)
    assert_bad_input(run("render", f, "-o", tmp_path / "f.dot"), "filter.json", "nest at most")


def test_write_failures_name_the_users_path(run, tmp_path, monkeypatch):
    import synth.files.writing as writing

    def full(*args, **kwargs):
        raise OSError(28, "No space left on device")
    monkeypatch.setattr(writing, "save_json", full)      # what save_pgraph calls
    out = tmp_path / "s.json"
    text = assert_bad_input(run("sde", "plan.json", "-o", out))
    assert text == f"synth: error: {out}: cannot write the file: No space left on device\n"


# ---------------------------------------------------------------- output folders

@pytest.mark.parametrize("command", [["bench", "--family", "homes", "--sizes", "2", "--out"],
                                     ["generate", "homes", "--size", "2", "-o"]])
def test_output_folders(run, tmp_path, no_search, monkeypatch, command):
    import synth.bench.families as families
    import synth.bench.runner as runner
    ran = []
    monkeypatch.setattr(runner, "run_sweep", lambda *a, **k: ran.append("sweep") or [])
    monkeypatch.setattr(families, "generate", lambda *a, **k: ran.append("generate") or [])
    (tmp_path / "file").write_text("x")
    option = {"-o": "--output"}.get(command[-1], command[-1])
    text = assert_bad_input(run(*command, tmp_path / "file"))
    assert text.startswith(f"synth: error: {option}: is a file; name a folder to write into")
    text = assert_bad_input(run(*command, tmp_path / "file" / "a" / "b"))
    assert "cannot make the folder" in text and "is not a folder" in text
    assert ran == []
    assert run(*command, tmp_path / "new" / "deeper").exit_code == 0
    assert ran and not (tmp_path / "new").exists()      # nothing made before the work
    import synth.cli.common as cli
    monkeypatch.setattr(cli.os, "access", lambda path, mode: False)
    ran.clear()
    text = assert_bad_input(run(*command, tmp_path / "other"))
    assert "permission denied" in text and ran == []


def test_unwritable_files_and_folders_are_refused(run, tmp_path, no_search, monkeypatch):
    import synth.cli.common as cli
    existing = tmp_path / "D.json"
    existing.write_text("{}")
    monkeypatch.setattr(cli.os, "access", lambda path, mode: Path(path) != existing)
    text = assert_bad_input(run("find-divulged", "problem.json", "-o", existing))
    assert text.startswith("synth: error: --output: cannot write the file: permission denied")
    monkeypatch.setattr(cli.os, "access", lambda path, mode: False)
    assert_bad_input(run("sde", "plan.json", "-o", tmp_path / "new.json"), "permission denied")
    assert no_search == []
    (tmp_path / "f").write_text("x")
    text = assert_bad_input(run("sde", "plan.json", "-o", tmp_path / "f" / "x.json"))
    assert "is not a folder" in text
