"""Every example of README.md and docs/*.md is a test (sybil; README, "Set up").

- A ```python block runs; one written as a doctest (``>>>`` lines) has its
  outputs compared.  The blocks of one file share their names, in order.
- A ```console block is a session: each line ``$ COMMAND`` (continued by a
  trailing backslash) runs in bash, with this environment's ``synth`` first on
  the PATH, and the lines up to the next ``$`` are what it prints (stdout and
  stderr, 200 columns wide).  Lines are compared without trailing blanks; times (``0.22 s``,
  the ``seconds`` row) are masked; ``...`` alone on a line stands for any
  number of lines, inside a line for any text.  Every command must exit 0,
  unless an ``<!-- exit: N ... -->`` comment right before the block gives the
  exit code of each command in turn.
- A ```json block must be valid JSON, and one that is a p-graph or a filter
  (``synth.files.io.document_kind``) must load as one.
- Other blocks (```sh for set-up commands, bare ``` for grammars) are not run.

Each file runs in a fresh directory of its own, where ``examples`` is the
repository's: what its commands write stays there.  The root conftest.py hands
the files to pytest.
"""

import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

from sybil import Sybil
from sybil.parsers.markdown import CodeBlockParser, PythonCodeBlockParser

ROOT = Path(__file__).resolve().parent.parent
_TIME = re.compile(r"\b\d+(\.\d+)? s\b|(?<=^ seconds) +\d+(\.\d+)?\b", re.M)
_EXIT = re.compile(r"<!--\s*exit:\s*([\d ]+?)\s*-->\s*$")


def _setup(namespace: dict) -> None:
    work = Path(tempfile.mkdtemp(prefix="synth-doc-"))
    (work / "examples").symlink_to(ROOT / "examples")
    namespace["__work__"], namespace["__cwd__"] = work, os.getcwd()
    os.chdir(work)


def _teardown(namespace: dict) -> None:
    os.chdir(namespace["__cwd__"])
    shutil.rmtree(namespace["__work__"])


def _commands(source: str) -> list[tuple[str, list[str]]]:
    """The session in a console block: (command, expected lines) in order."""
    session: list[tuple[str, list[str]]] = []
    lines = source.splitlines()
    i = 0
    while i < len(lines):
        if not lines[i].startswith("$ "):
            raise ValueError(f"a console block starts with '$ ', not {lines[i]!r}")
        command = lines[i][2:]
        while command.endswith("\\"):
            i += 1
            command = command[:-1] + " " + lines[i].strip()
        i += 1
        expected = []
        while i < len(lines) and not lines[i].startswith("$ "):
            expected.append(lines[i])
            i += 1
        session.append((command, expected))
    return session


def _normal(text: str) -> str:
    return "".join(_TIME.sub("<time>", line).rstrip() + "\n" for line in text.splitlines())


def _pattern(expected: list[str]) -> re.Pattern:
    parts = [r"(?:.*\n)*?" if line.strip() == "..." else
             re.escape(line).replace(re.escape("..."), ".*") + r"\n"
             for line in _normal("\n".join(expected)).splitlines()]
    return re.compile("".join(parts))


def _exit_codes(example, n: int) -> list[int]:
    before = example.document.text[:example.start].rstrip()
    m = _EXIT.search(before)
    codes = [int(c) for c in m.group(1).split()] if m else [0] * n
    if len(codes) != n:
        raise ValueError(f"<!-- exit: ... --> gives {len(codes)} codes for {n} commands")
    return codes


def _console(example) -> str | None:
    session = _commands(example.parsed)
    env = {**os.environ, "PATH": f"{Path(sys.executable).parent}{os.pathsep}{os.environ['PATH']}",
           "COLUMNS": "200"}
    for (command, expected), code in zip(session, _exit_codes(example, len(session))):
        run = subprocess.run(["bash", "-c", command], env=env, stdout=subprocess.PIPE,
                             stderr=subprocess.STDOUT, text=True, timeout=300)
        got = run.stdout.replace(str(Path.cwd()), "...")
        if run.returncode != code:
            return f"$ {command}\nexit code {run.returncode}, expected {code}; output:\n{got}"
        if not _pattern(expected).fullmatch(_normal(got)):
            return (f"$ {command}\nexpected:\n" + "\n".join(expected) + f"\ngot:\n{got}")
    return None


def _json(example) -> str | None:
    from synth.errors import InputError
    from synth.files.io import document_kind, filter_from_json, pgraph_from_json
    try:
        obj = json.loads(example.parsed)
        load = {"p-graph": pgraph_from_json, "filter": filter_from_json}.get(document_kind(obj))
        if load is not None:
            load(obj)
    except (ValueError, InputError) as error:
        return f"not a valid example: {error}"
    return None


def examples(patterns=("README.md", "docs/*.md"), path=ROOT) -> Sybil:
    """The examples of the files matching ``patterns`` under ``path``, as sybil finds them."""
    return Sybil(parsers=[PythonCodeBlockParser(), CodeBlockParser("console", _console),
                          CodeBlockParser("json", _json)],
                 patterns=list(patterns), path=str(path), setup=_setup, teardown=_teardown)
