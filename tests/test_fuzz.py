"""Fuzzing: whatever the input, a result or an InputError, never another exception (MODEL §5);
on the command line, an exit code of 0–3 and never a traceback (MODEL §6).

The inputs are random JSON values, the wheelchair problem with random mutations (of its
structure and of its text), and random token soups for the stipulation grammar.

The examples are the same on every run (``derandomize``), so that a run of the suite
(and CI) checks a fixed sample and passes or fails the same way each time.  To search
for new failures, draw fresh examples: ``SYNTH_FUZZ=random python -m pytest
tests/test_fuzz.py`` (a failure then prints the example; add it to the tests).
"""

from __future__ import annotations

import copy
import json
import os
import tempfile
from pathlib import Path

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

from synth.cli import app
from synth.errors import InputError
from synth.files.io import (filter_from_json, load_problem, pgraph_from_json, problem_from_json,
                            read_json)
from synth.inference.observers import check
from synth.model.formula import Formula, parse

from tests.conftest import WHEELCHAIR

#: fresh examples on each run only when asked for (see the module docstring)
RANDOM = os.environ.get("SYNTH_FUZZ") == "random"


def fuzz(examples: int) -> settings:
    return settings(max_examples=examples, deadline=None, derandomize=not RANDOM,
                    database=None if not RANDOM else settings.default.database,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])


def _inline_problem(name: str) -> dict:
    """A wheelchair problem with its world and plan inline (one self-contained document)."""
    doc = read_json(WHEELCHAIR / name)
    for key in ("world", "plan"):
        doc[key] = read_json(WHEELCHAIR / doc[key])
    return doc


PROBLEMS = [_inline_problem("problem.json"), _inline_problem("problem-quiet-yard.json")]

# ------------------------------------------------------------------ strategies

def _long_integer(digits: int) -> int:
    """An integer of ``abs(digits)`` digits, negative if ``digits`` is (built lazily: even
    hypothesis cannot print a 5000-digit literal)."""
    n = 10 ** abs(digits) - 1
    return -n if digits < 0 else n


surrogates = st.characters(min_codepoint=0xD800, max_codepoint=0xDFFF)
names = st.text(st.characters(codec="utf-8") | surrogates, max_size=8) | st.sampled_from(
    ["at_L_u", "act", "obs", "go_M", "occ", "yard", "guest_M", "", "plan", "closure",
     "world.json", "plan.json", "perfect", "executed"])
scalars = (st.none() | st.booleans() | st.integers() | st.floats() | names
           | st.sampled_from([5000, -13, 12]).map(_long_integer))
json_values = st.recursive(
    scalars, lambda inner: st.lists(inner, max_size=5)
    | st.dictionaries(names, inner, max_size=5), max_leaves=25)

TOKENS = ["(", ")", "{", "}", ",", "!", "~", "not", "&", "and", "|", "or", "->", "<->",
          "true", "false", "any", "all", "only", "atleast", "atmost", "exactly", "0", "2",
          "12", "99999999999999", "a", "b", "x.y", '"q r"', '"', "later", " "]
formulas = (st.lists(st.sampled_from(TOKENS), max_size=40).map(" ".join)
            | st.lists(st.sampled_from(TOKENS), max_size=40).map("".join)
            | st.text(max_size=40))


def _paths(doc, prefix=()):
    """Every path into ``doc`` (member names and list indices)."""
    out = [prefix]
    todo = [(doc, prefix)]
    while todo:
        value, path = todo.pop()
        items = value.items() if isinstance(value, dict) else \
            enumerate(value) if isinstance(value, list) else ()
        for k, v in items:
            out.append(path + (k,))
            todo.append((v, path + (k,)))
    return out


def _get(doc, path):
    for k in path:
        doc = doc[k]
    return doc


@st.composite
def mutated_documents(draw):
    """A wheelchair problem document after 1–3 random edits of its structure."""
    doc = copy.deepcopy(draw(st.sampled_from(PROBLEMS)))
    for _ in range(draw(st.integers(1, 3))):
        paths = [p for p in _paths(doc) if p]
        path = draw(st.sampled_from(paths))
        parent, last = _get(doc, path[:-1]), path[-1]
        edit = draw(st.sampled_from(["replace", "delete", "insert", "string", "formula"]))
        if edit == "replace":
            parent[last] = draw(json_values)
        elif edit == "delete":
            del parent[last]
        elif edit == "insert" and isinstance(parent, dict):
            parent[draw(names)] = draw(json_values)
        elif edit == "insert":
            parent.insert(last, draw(json_values))
        elif edit == "string":
            parent[last] = draw(names)
        elif isinstance(doc.get("stipulations", []), list):
            doc.setdefault("stipulations", []).append(draw(formulas))
        else:   # an earlier edit made it a non-list: the loader must refuse that
            doc["stipulations"] = [draw(formulas)] if draw(st.booleans()) else doc["stipulations"]
    return doc


NASTY = ["9" * 5000, "[" * 3000, "{" * 40, '"\\ud800"', '"\\udfff x"', "NaN", "-Infinity",
         "1e999", "-0", '"a": 1, "a": 2', "\x00", "\ufeff", ",", "]", "}", '"', "\\",
         '"stipulations": ["' + "not " * 3000 + 'a"]', "1234567890123", "true", "null"]


@st.composite
def mutated_texts(draw):
    """The JSON text of a (maybe structurally mutated) problem after 1–3 random text edits."""
    doc = draw(mutated_documents()) if draw(st.booleans()) else draw(st.sampled_from(PROBLEMS))
    try:
        text = json.dumps(doc, ensure_ascii=draw(st.booleans()))
    except ValueError:                  # an integer too long for Python to write
        text = json.dumps(PROBLEMS[0])
    for _ in range(draw(st.integers(1, 3))):
        i = draw(st.integers(0, len(text)))
        edit = draw(st.sampled_from(["insert", "delete", "cut"]))
        if edit == "insert":
            text = text[:i] + draw(st.sampled_from(NASTY) | st.text(max_size=5)) + text[i:]
        elif edit == "delete":
            text = text[:i] + text[i + draw(st.integers(1, 20)):]
        else:
            text = text[:i]
    return text


# ------------------------------------------------------------------ the loaders

def _result_or_input_error(fn, *args, **kwargs):
    try:
        return fn(*args, **kwargs)
    except InputError as err:
        str(err).encode("utf-8")              # every message can be printed
        assert len(str(err)) < 2000
        return None


@fuzz(300)
@given(json_values)
def test_random_json_loads_or_is_an_input_error(value):
    _result_or_input_error(pgraph_from_json, value, file="g.json")
    _result_or_input_error(filter_from_json, value, file="f.json")
    _result_or_input_error(problem_from_json, value, file="p.json", base_dir=WHEELCHAIR)


@fuzz(300)
@given(mutated_documents())
def test_mutated_problems_load_and_check_or_are_input_errors(doc):
    problem = _result_or_input_error(problem_from_json, doc, file="p.json",
                                     base_dir=WHEELCHAIR)
    if problem is not None:
        for D in (problem.world, problem.plan):
            if D is not None:
                _result_or_input_error(check, problem, D)


@fuzz(200)
@given(mutated_texts())
def test_mutated_files_load_or_are_input_errors(text):
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "problem.json"
        path.write_text(text, encoding="utf-8", errors="surrogatepass")
        _result_or_input_error(load_problem, path)


@fuzz(500)
@given(formulas)
def test_the_formula_parser_gives_a_formula_or_an_input_error(text):
    f = _result_or_input_error(parse, text)
    assert f is None or isinstance(f, Formula)


# ------------------------------------------------------------------ the command line

COMMANDS = [["check"], ["check", "--json"], ["check", "-d", "world"], ["solves", "--json"],
            ["closure"], ["find-divulged", "--max-states", "2", "--timeout", "5", "--json"]]


@fuzz(300)
@given(mutated_texts(), st.sampled_from(COMMANDS))
def test_the_command_line_never_crashes_on_a_mutated_problem(text, command):
    runner = CliRunner()
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "problem.json"
        path.write_text(text, encoding="utf-8", errors="surrogatepass")
        r = runner.invoke(app, [command[0], str(path), *command[1:]], catch_exceptions=False)
    assert r.exit_code in (0, 1, 2, 3), (r.exit_code, r.stderr)
    assert "Traceback" not in r.stderr and "Traceback" not in r.stdout
    if r.exit_code == 2:
        # one line, or for a formula error that line and the formula with a caret under
        # the offending column
        lines = r.stderr.splitlines()
        assert r.stderr.startswith("synth: error: ") and r.stderr.endswith("\n"), r.stderr
        assert len(lines) == 1 or (len(lines) == 3 and " at column " in lines[0]
                                   and lines[2].strip() == "^"), r.stderr
    elif "--json" in command:
        assert isinstance(json.loads(r.stdout), dict)
