"""A problem, a p-graph and a filter file swapped for one another: every command exits 2
and says what kind of file it got and what it expects (MODEL §5, §6)."""

import json

import pytest
from typer.testing import CliRunner

from synth.cli import app
from synth.files.io import document_kind, load_filter, load_pgraph, load_problem
from synth.errors import InputError
from tests.conftest import EXAMPLES, WHEELCHAIR

PROBLEM = WHEELCHAIR / "problem.json"
PGRAPH = WHEELCHAIR / "plan.json"
FILTER = {"vertices": ["i", "j"], "initial": ["i"], "edges": [["i", "j", "act"]]}
PDDL = EXAMPLES / "pddl" / "home"

EXPECTS = {"problem": "a problem file (world, goal, plan, stipulations, ...) is expected",
           "p-graph": "a p-graph file (vertices typed act or obs, initial, edges) is expected",
           "filter": "a filter file (a list of vertices, initial, edges, alphabet) is expected",
           "sensor": "a sensor file is expected",
           "PDDL": "a PDDL domain file is expected"}


@pytest.fixture
def files(tmp_path):
    (tmp_path / "filter.json").write_text(json.dumps(FILTER))
    return {"problem": str(PROBLEM), "p-graph": str(PGRAPH),
            "filter": str(tmp_path / "filter.json"), "out": str(tmp_path / "out")}


#: (command line with {problem}/{p-graph}/{filter} slots, kind it expects there)
SLOTS = [
    (["check", "{}"], "problem"),
    (["check", "{problem}", "--divulged", "{}"], "p-graph"),
    (["closure", "{}"], "problem"),
    (["solves", "{}"], "problem"),
    (["find-divulged", "{}"], "problem"),
    (["find-pair", "{}"], "problem"),
    (["find-disclosure", "{}"], "problem"),
    (["find-disclosure", str(WHEELCHAIR / "problem-options.json"), "--divulged", "{}"],
     "p-graph"),
    (["report", "{}", "-o", "{out}.html"], "problem"),
    (["report", "{problem}", "--divulged", "{}", "-o", "{out}.html"], "p-graph"),
    (["sde", "{}"], "p-graph"),
    (["union", "{p-graph}", "{}"], "p-graph"),
    (["product", "{}", "{p-graph}"], "p-graph"),
    (["compare", "{p-graph}", "{}"], "p-graph"),
    (["import-pddl", "{}", str(PDDL / "problem.pddl"), "-o", "{out}"], "PDDL"),
    (["import-pddl", str(PDDL / "domain.pddl"), str(PDDL / "problem.pddl"),
      "--observations", "{}", "-o", "{out}"], "sensor"),
]
CASES = [(args, expects, given) for args, expects in SLOTS
         for given in ("problem", "p-graph", "filter") if given != expects]


@pytest.mark.parametrize("args, expects, given", CASES,
                         ids=[f"{a[0]}-{a.index('{}')}-{g}" for a, _, g in CASES])
def test_a_file_of_another_kind_says_what_the_command_expects(files, args, expects, given):
    line = [a.format(**files) if a != "{}" else files[given] for a in args]
    r = CliRunner().invoke(app, line, catch_exceptions=False)
    assert r.exit_code == 2, (r.stdout, r.stderr)
    assert "Traceback" not in r.output
    message = r.stderr
    assert files[given] in message and EXPECTS[expects] in message, message
    if expects != "PDDL":
        assert f"this is a {given} file" in message


def test_render_draws_what_each_kind_holds(files, tmp_path):
    """render takes all three, and the problem file find-pair -o writes (no plan file)."""
    out = tmp_path / "pair.json"
    runner = CliRunner()
    assert runner.invoke(app, ["find-pair", str(WHEELCHAIR / "problem-pair.json"),
                               "-o", str(out)]).exit_code == 0
    for given in (files["problem"], files["p-graph"], files["filter"], str(out)):
        r = runner.invoke(app, ["render", given, "-o", str(tmp_path / "x.dot")])
        assert r.exit_code == 0, r.stderr
        assert r.stdout.startswith("drew ")


def test_the_problems_p_graphs_are_named(files):
    with pytest.raises(InputError, match=r"world\.json \(world\), plan\.json \(plan\); "
                                         r"synth render draws its plan or world") as e:
        load_pgraph(files["problem"])
    assert (e.value.file, e.value.key) == (files["problem"], "world")
    with pytest.raises(InputError, match="a filter is an observer") as e:
        load_pgraph(files["filter"])
    assert e.value.key == "vertices"
    with pytest.raises(InputError, match="this is a p-graph file, but a filter file"):
        load_filter(files["p-graph"])
    with pytest.raises(InputError, match="this is a filter file, but a problem file"):
        load_problem(files["filter"])


@pytest.mark.parametrize("obj, kind", [
    ({"world": {}, "goal": []}, "problem"), ({"goal": []}, "problem"),
    ({"vertices": {"a": "act"}}, "p-graph"), ({"vertices": ["a"]}, "filter"),
    ({"alphabet": []}, "filter"), ({"groups": {}}, None), ({}, None), ([], None),
    ({"reveals": [], "actions": {}}, None),
])
def test_document_kind(obj, kind):
    assert document_kind(obj) == kind


@pytest.mark.parametrize("key, given, expected", [
    ("world", "problem", "a p-graph file"), ("world", "filter", "a p-graph file"),
    ("plan", "problem", "a p-graph file"), ("observer", "p-graph", "a filter file"),
    ("observer", "problem", "a filter file"),
])
def test_a_problem_naming_a_file_of_another_kind(files, tmp_path, key, given, expected):
    problem = json.loads(PROBLEM.read_text())
    problem.update({"world": str(WHEELCHAIR / problem["world"]),
                    "plan": str(WHEELCHAIR / problem["plan"]), key: files[given]})
    path = tmp_path / "p.json"
    path.write_text(json.dumps(problem))
    with pytest.raises(InputError, match=f"this is a {given} file, but {expected}") as e:
        load_problem(path)
    assert e.value.file == files[given]
