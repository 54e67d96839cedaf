"""The library's face (synth.__all__) is complete and small, and docs/ARCHITECTURE.md
lists the same names."""

import json
import re
import subprocess
import sys
import types

import pytest

from typer.testing import CliRunner

import synth
from synth.cli import app
from tests.conftest import ROOT

FACE = ["find_divulged", "find_pair", "find_disclosure", "check", "verify",
        "load_problem", "load_pgraph", "load_filter", "save_pgraph", "save_json",
        "problem_to_json", "pgraph_to_json", "EXAMPLES",
        "PGraph", "Filter", "Edge", "ACT", "OBS", "Problem", "Stipulation",
        "Result", "PairResult", "DisclosureResult", "CheckResult", "Verification",
        "SynthError", "InputError", "FormulaError", "VerificationError", "Timeout"]


def test_all_is_the_public_api_and_nothing_else():
    assert synth.__all__ == FACE
    public = {n for n in dir(synth)
              if not n.startswith("_") and not isinstance(getattr(synth, n), types.ModuleType)}
    assert public == set(FACE), "no name beside __all__ (no pathlib.Path)"
    assert all(getattr(synth, n) is not None for n in FACE)
    assert public == {n for n, v in vars(synth).items()
                      if not n.startswith("_") and not isinstance(v, types.ModuleType)}


def test_the_searches_are_imported_when_first_asked_for():
    code = ("import sys, synth; before = 'synth.synthesis.pairs' in sys.modules; "
            "from synth import find_pair; "
            "print(before, find_pair.__module__, 'synth.synthesis.disclosure' in sys.modules)")
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         cwd=ROOT, check=True)
    assert run.stdout.split() == ["False", "synth.synthesis.pairs", "False"]
    with pytest.raises(AttributeError, match="no attribute 'nope'"):
        synth.nope
    code = ("import sys, synth.synthesis.result; before = 'synth.synthesis.divulged' in sys.modules; "
            "from synth.synthesis import find_divulged; print(before, find_divulged.__module__)")
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         cwd=ROOT, check=True)
    assert run.stdout.split() == ["False", "synth.synthesis.divulged"]


def test_architecture_lists_the_same_names():
    text = (ROOT / "docs" / "ARCHITECTURE.md").read_text(encoding="utf-8")
    row = next(line for line in text.splitlines() if line.startswith("| `synth/__init__.py`"))
    listed = re.findall(r"`(\w+)`", row.split("|")[3])
    assert listed == FACE


def test_the_examples_are_inside_the_package():
    assert synth.EXAMPLES.parent == ROOT / "synth"
    assert (synth.EXAMPLES / "wheelchair" / "problem-quiet-yard.json").is_file()
    assert (ROOT / "examples").resolve() == synth.EXAMPLES


def test_synth_examples_prints_or_copies_them(tmp_path):
    runner = CliRunner()
    r = runner.invoke(app, ["examples"])
    assert (r.exit_code, r.stdout) == (0, f"{synth.EXAMPLES}\n")
    assert json.loads(runner.invoke(app, ["examples", "--json"]).stdout) == {
        "examples": str(synth.EXAMPLES)}
    target = tmp_path / "mine"
    r = runner.invoke(app, ["examples", "--copy", str(target)])
    assert (r.exit_code, r.stdout) == (0, f"copied the examples to {target}\n")
    copied = sorted(str(p.relative_to(target)) for p in target.rglob("*") if p.is_file())
    shipped = sorted(str(p.relative_to(synth.EXAMPLES)) for p in synth.EXAMPLES.rglob("*")
                     if p.is_file())
    assert copied == shipped and "wheelchair/problem.json" in copied
    for where, message in [(target, "already exists"), (tmp_path / "no" / "x", "no such folder")]:
        r = runner.invoke(app, ["examples", "--copy", str(where)])
        assert r.exit_code == 2 and str(where) in r.stderr and message in r.stderr
