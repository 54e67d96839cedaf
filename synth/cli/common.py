"""What every command shares: errors and exit codes, checked inputs and outputs,
loading with warnings, one JSON writer, one time-limit preamble, common options.

- :func:`guard` maps bad input to one ``synth: error:`` line and exit 2;
  :func:`verdict` maps a find-* status to its exit code (found 0, none 1,
  else 3).
- :func:`writable`, :func:`writable_folder` and :func:`picture` refuse an
  output that cannot be written before any work (MODEL §6).
- :func:`load_problem` prints the warnings of loading a problem;
  :func:`emit_json` writes the one JSON object of ``--json`` (with
  :func:`with_warnings` for commands that load a problem).
- :func:`answer_in_time` is the time-limit preamble of the find-* commands:
  ``--timeout`` covers loading too, and a time limit is the answer
  ``unknown``.
"""

import json
import math
import os
import shutil
import sys
import time
from contextlib import contextmanager
from enum import Enum
from pathlib import Path
from typing import Any, Callable, Iterator, Optional, TypeVar

import typer

import synth.files.io as io
import synth.encodings.registry as registry
from synth.deadline import NO_DEADLINE, Deadline
from synth.errors import InputError, SynthError, Timeout, VerificationError
from synth.files.limits import MAX_INT_DIGITS, SHOWN, short
from synth.files.render import FORMATS
from synth.model.pgraph import Filter, PGraph
from synth.model.problem import SOLUTIONS
from synth.cli.output import printable, progress, show

EXIT_OK, EXIT_NO, EXIT_USAGE, EXIT_UNKNOWN, EXIT_INTERNAL = 0, 1, 2, 3, 4

R = TypeVar("R")


# --------------------------------------------------------------------------- errors

def line(kind: str, message: str) -> None:
    """``synth: KIND: MESSAGE`` on stderr."""
    sys.stderr.write(f"synth: {kind}: {printable(message)}\n")
    sys.stderr.flush()


def fail(message: str) -> None:
    """Print ``synth: error: MESSAGE`` and exit 2."""
    line("error", message)
    raise typer.Exit(EXIT_USAGE)


@contextmanager
def guard() -> Iterator[None]:
    """Bad input → message on stderr and exit 2, never a traceback; bugs go on to the root."""
    try:
        yield
    except (typer.Exit, VerificationError):
        raise
    except SynthError as e:
        fail(str(e))
    except FileNotFoundError as e:
        fail(f"{e.filename or e}: no such file")
    except IsADirectoryError as e:
        fail(f"{e.filename or e}: is a directory, not a file")
    except PermissionError as e:
        fail(f"{e.filename or e}: permission denied")
    except UnicodeDecodeError as e:
        fail(f"a file is not UTF-8 text: {e}")
    except OSError as e:
        fail(f"{e.filename or ''}: {e.strerror or e}".lstrip(": "))


def verdict(status: str) -> int:
    """The exit code of a find-* answer: found 0, none 1, unknown 3."""
    return {"found": EXIT_OK, "none": EXIT_NO}.get(status, EXIT_UNKNOWN)


# --------------------------------------------------------------------------- values

def number(text: str, option: str, kind: type, least: float):
    """``text`` as an int or float ≥ ``least``; a usage error (exit 2) naming it otherwise."""
    noun = "an integer" if kind is int else "a number"
    text = text if isinstance(text, str) else str(text)   # typer passes defaults through
    if kind is int and len(text.strip().lstrip("+-")) > MAX_INT_DIGITS:
        raise typer.BadParameter(f"must be {noun} of at most {MAX_INT_DIGITS} digits, got "
                                 f"{short(text, SHOWN)!r}")
    try:
        value = kind(text)
    except (TypeError, ValueError):
        raise typer.BadParameter(f"must be {noun}, got {short(text, SHOWN)!r}") from None
    if value < least:
        raise typer.BadParameter(f"must be at least {least}, got {text!r}")
    return value


def seconds(text: str) -> float:
    """A ``--timeout``: a finite number of seconds > 0 (the same rule in every command)."""
    try:
        value = float(text)
    except (TypeError, ValueError):
        raise typer.BadParameter(f"must be a number of seconds, got "
                                 f"{short(text, SHOWN)!r}") from None
    if not math.isfinite(value) or value <= 0:
        raise typer.BadParameter(f"must be a finite number of seconds greater than 0, got "
                                 f"{short(text, SHOWN)!r}")
    return value


def check_divulged(spec: str, base: Path, names: tuple) -> None:
    """Refuse a ``--divulged`` that is neither one of ``names`` nor an existing file
    (relative to the current directory, else to ``base``)."""
    if spec not in names and not (Path(spec).is_file() or (base / spec).is_file()):
        choices = ", ".join(repr(name) for name in names)
        raise InputError(f"must be {choices} or an existing p-graph file", key="--divulged",
                         value=spec)


# --------------------------------------------------------------------------- outputs, first

def writable(path: Optional[str], option: str) -> None:
    """Refuse, before any work, an output file that cannot be written (MODEL §6)."""
    if path is None:
        return
    p = Path(path)
    folder = p.parent
    if p.is_dir():
        raise InputError("is a directory; name a file to write", key=option, value=path)
    if not folder.exists():
        raise InputError(f"cannot write the file: no such folder {str(folder)!r}", key=option,
                         value=path)
    if not folder.is_dir():
        raise InputError(f"cannot write the file: {str(folder)!r} is not a folder", key=option,
                         value=path)
    if not os.access(folder, os.W_OK | os.X_OK) or (p.exists() and not os.access(p, os.W_OK)):
        raise InputError("cannot write the file: permission denied", key=option, value=path)


def writable_folder(path: str, option: str) -> None:
    """Refuse, before any work, an output folder that cannot be made or written."""
    p = Path(path)
    if p.exists() and not p.is_dir():
        raise InputError("is a file; name a folder to write into", key=option, value=path)
    existing = p
    while not existing.exists():
        existing = existing.parent
    if not existing.is_dir():
        raise InputError(f"cannot make the folder: {str(existing)!r} is not a folder",
                         key=option, value=path)
    if not os.access(existing, os.W_OK | os.X_OK):
        raise InputError("cannot write into the folder: permission denied", key=option,
                         value=path)


def picture(path: Optional[str], option: str) -> None:
    """Refuse, before any work, a picture that cannot be drawn: format, Graphviz, folder."""
    if path is None:
        return
    suffix = Path(path).suffix.lower()
    if suffix not in FORMATS:
        raise InputError("unknown picture format; the output must end in .svg, .png or .dot",
                         key=option, value=path)
    if suffix != ".dot" and shutil.which("dot") is None:
        raise InputError(f"drawing {suffix} needs Graphviz's 'dot', which is not installed "
                         f"(Debian: apt-get install graphviz); or write .dot", key=option,
                         value=path)
    writable(path, option)


# --------------------------------------------------------------------------- files

def need_file(path: str, what: str = "file") -> str:
    """``path``, refused unless it names an existing file (``what``: its kind, in messages)."""
    p = Path(path)
    if not p.exists():
        raise InputError(f"no such {what}", file=path)
    if p.is_dir():
        raise InputError(f"is a directory, not a {what}", file=path)
    return path


def load_problem(path: str, deadline: Deadline = NO_DEADLINE, solution: Optional[str] = None):
    """The problem file at ``path``, its warnings printed on stderr (MODEL §5);
    ``solution`` (``--solution``) overrides its solution concept (MODEL §2.1)."""
    problem = io.load_problem(need_file(path, "problem file"), deadline=deadline)
    for warning in problem.warnings:
        line("warning", warning)
    return problem if solution is None else problem.with_(solution=solution)


def solution_concept(text: str) -> str:
    """A ``--solution``: ``strong`` or ``strong-cyclic`` (MODEL §2.1); a usage error otherwise."""
    if text not in SOLUTIONS:
        raise typer.BadParameter(f"must be one of {', '.join(SOLUTIONS)}, got "
                                 f"{short(str(text), SHOWN)!r}")
    return text


def load_pgraph(path: str):
    """The p-graph file at ``path``."""
    return io.load_pgraph(need_file(path, "p-graph file"))


def write_graph(G, path: str) -> None:
    """Write the p-graph ``G`` to ``path``; a failure names the user's path."""
    try:
        io.save_pgraph(G, path)
    except OSError as e:            # name the user's path, not a temporary file
        raise InputError(f"cannot write the file: {e.strerror or e}", file=path) from None


def write_problem(problem, path) -> None:
    """Write ``problem`` as one problem file at ``path``; a failure names the path."""
    try:
        io.save_json(io.problem_to_json(problem), path)
    except OSError as e:
        raise InputError(f"cannot write the file: {e.strerror or e}", file=str(path)) from None


# --------------------------------------------------------------------------- JSON

def emit_json(obj: Any) -> None:
    """Print ``obj`` (made plain by :func:`plain`) as the one JSON object on stdout."""
    sys.stdout.write(io.json_text(plain(obj), indent=2) + "\n")
    sys.stdout.flush()


def with_warnings(obj: dict, warnings) -> dict:
    """A command's JSON answer with the warnings of loading its problem (MODEL §5)."""
    return {**obj, "warnings": list(warnings)}


def plain(x: Any) -> Any:
    """``x`` with sets, tuples, graphs and odd vertex ids turned into JSON values."""
    if x is None or isinstance(x, (bool, int, float, str)):
        return x
    if isinstance(x, dict) or hasattr(x, "items") and not isinstance(x, (PGraph, Filter)):
        return {show(k): plain(v) for k, v in x.items()}
    if isinstance(x, (PGraph, Filter)):
        return graph_json(x)
    if isinstance(x, (set, frozenset)):
        items = [plain(v) for v in x]
        return sorted(items, key=lambda v: json.dumps(v, sort_keys=True))
    if isinstance(x, (list, tuple)):
        return [plain(v) for v in x]
    if isinstance(x, Enum):
        return plain(x.value)
    return str(x)


def graph_json(G) -> dict:
    """The file format (MODEL §5) of the p-graph or filter ``G``."""
    if isinstance(G, Filter):
        return io.filter_to_json(G)
    return io.pgraph_to_json(G)


# --------------------------------------------------------------------------- time limit

def answer_in_time(problem: str, timeout: Optional[float], prepare: Callable[[Any], None],
                   answer: Callable[[Any, Optional[float]], R],
                   unknown: Callable[[str, float], R],
                   solution: Optional[str] = None) -> tuple[Any, tuple, R]:
    """Load the problem file ``problem`` and answer it, all within ``timeout`` seconds.

    ``prepare(problem)`` checks the problem against the command's options
    (raising :class:`InputError`); then ``answer(problem, left)`` runs with
    the seconds left (None: no limit).  A :class:`Timeout` while loading or
    answering, or no time left after loading, is printed on stderr and
    answered by ``unknown(message, seconds since the start)``.  Returns the
    problem (None when loading ran out of time), its warnings and the answer.
    ``solution``: as for :func:`load_problem`.
    """
    start = time.monotonic()
    deadline = Deadline(None if timeout is None else start + timeout)
    loaded, warnings = None, ()
    try:
        loaded = load_problem(problem, deadline, solution)
        warnings = loaded.warnings
        prepare(loaded)
        left = deadline.remaining()
        if left is not None and left <= 0:
            raise Timeout("loading the problem")
        result = answer(loaded, left)
    except Timeout as late:
        progress(str(late))
        result = unknown(str(late), time.monotonic() - start)
    return loaded, warnings, result


# --------------------------------------------------------------------------- options

def flag(name: str, help: str):
    """An on/off option ``name``, off by default."""
    return typer.Option(False, name, help=help)


SOLUTION_OPTION = typer.Option(
    None, "--solution", metavar="strong|strong-cyclic", parser=solution_concept,
    show_default="the problem's 'solution' key, else strong",
    help="The solution concept every 'solves' follows: strong plans, or strong-cyclic plans "
         "(docs/MODEL.md §2.1).")
JSON_OPTION = flag("--json", "Print exactly one JSON object on stdout instead of the human "
                             "report.")
PROBLEM_ARGUMENT = typer.Argument(..., metavar="PROBLEM",
                                  help="Problem file (JSON, docs/MODEL.md §5).")


#: The choices of --encoding: the back ends of the registry (:mod:`synth.encodings.registry`).
Encoding = Enum("Encoding", {n: n for n in registry.NAMES}, type=str)


def max_states_option(help: str, show_default: Any = True, default: Optional[int] = None):
    """A ``--max-states N`` option: an integer ≥ 1."""
    return typer.Option(default, "--max-states", metavar="N",
                        parser=lambda s: number(s, "--max-states", int, 1),
                        show_default=show_default, help=help)


def timeout_option(help: str, show_default: str = "no time limit"):
    """A ``--timeout S`` option: a finite number of seconds > 0."""
    return typer.Option(None, "--timeout", metavar="S", parser=seconds,
                        show_default=show_default, help=help)


def solver_option(help: str):
    """A ``--solver NAME`` option: a python-sat solver (default glucose4)."""
    return typer.Option(None, "--solver", metavar="NAME", show_default="glucose4", help=help)
