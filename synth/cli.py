"""The ``synth`` command line (MODEL §6): a thin layer over the library.

Each command parses its arguments, calls one library function and formats
the answer: human output with rich on stdout, progress and warnings on
stderr, or, with ``--json``, exactly one JSON object on stdout.  Exit codes
are part of the contract: ``check`` 0 holds / 1 violated, ``solves`` 0 yes /
1 no, ``find-divulged`` 0 found / 1 none / 3 unknown, the others 0; bad input
or usage is always 2 with a one-paragraph ``synth: error:`` message on stderr
and no traceback; an unexpected exception (a bug) is 4 with a one-line
``synth: internal error:`` message, the traceback only under ``--debug`` or
``SYNTH_DEBUG=1``.  Output paths (and Graphviz, for pictures) are checked
before any work.
"""

import json
import math
import os
import re
import shutil
import sys
import time
import traceback
from contextlib import contextmanager
from enum import Enum
from pathlib import Path
from typing import Any, Iterable, Iterator, List, Optional

import typer
from rich.console import Console
from rich.table import Table
from rich.text import Text
from typer.core import TyperCommand, TyperGroup

try:                                    # typer ≥ 0.20 carries its own copy of click
    from typer._click import exceptions as _click_errors
except ImportError:                     # pragma: no cover - older typer runs on click itself
    from click import exceptions as _click_errors

from synth.errors import InputError, SynthError, Timeout, VerificationError
from synth.deadline import NO_DEADLINE, Deadline
import synth.encodings.registry as _registry
from synth.files.limits import MAX_INT_DIGITS, SHOWN, short
from synth.model.pgraph import Filter, PGraph
from synth.text import plural

__all__ = ["app", "main", "EXIT_OK", "EXIT_NO", "EXIT_USAGE", "EXIT_UNKNOWN", "EXIT_INTERNAL"]

EXIT_OK, EXIT_NO, EXIT_USAGE, EXIT_UNKNOWN, EXIT_INTERNAL = 0, 1, 2, 3, 4
DEBUG_VARIABLE = "SYNTH_DEBUG"

EPILOG = f"""\b
Exit codes:
  0  holds / yes / found (and success for the other commands)
  1  violated / no / none
  2  bad input or usage (a 'synth: error:' message naming file, key, value)
  3  unknown: the time limit passed (find-divulged)
  {EXIT_INTERNAL}  internal error, a bug in synth (--debug or {DEBUG_VARIABLE}=1: the traceback)

The model, the file formats and the input limits: docs/MODEL.md."""


# --------------------------------------------------------------------------- help and errors

_PLACEHOLDER = re.compile(r" <[^<>\s]*>")


class _Help:
    """Help without typer's type placeholders (``<str>``, ``<bool>``): one name column,
    the option's metavar, its help and its default."""

    def format_options(self, ctx, formatter) -> None:
        rows: dict = {"argument": [], "option": []}
        for param in self.get_params(ctx):
            record = param.get_help_record(ctx)
            if record is not None:
                name, text = record
                shown = getattr(param, "show_default", None)
                if isinstance(shown, str):      # click would write "[default: (text)]"
                    head, found, tail = text.rpartition(f"({shown})")
                    text = head + shown + tail if found else text
                rows.get(param.param_type_name, rows["option"]).append(
                    (_PLACEHOLDER.sub("", name), text))
        for title, kind in (("Arguments", "argument"), ("Options", "option")):
            if rows[kind]:
                with formatter.section(title):
                    formatter.write_dl(rows[kind])
        if isinstance(self, TyperGroup):
            self.format_commands(ctx, formatter)


class _Command(_Help, TyperCommand):
    pass


def _debug(ctx=None) -> bool:
    on = os.environ.get(DEBUG_VARIABLE, "").strip() not in ("", "0")
    return on or bool(ctx is not None and ctx.find_root().params.get("debug"))


def _internal_error(error: BaseException, debug: bool) -> int:
    """Report an unexpected exception on one line (the traceback only when debugging)."""
    if debug:
        traceback.print_exception(error, file=sys.stderr)
    first = (str(error).strip().splitlines() or [""])[0]
    detail = f"{type(error).__name__}: {first}" if first else type(error).__name__
    if len(detail) > 200:
        detail = detail[:197] + "..."
    _line("internal error", f"{detail} (a bug in synth; run again with --debug "
                            f"or {DEBUG_VARIABLE}=1 for the traceback, and please report it)")
    return EXIT_INTERNAL


def _usage_error(error) -> int:
    """A click usage error as one ``synth: error:`` line (exit 2), like every input error."""
    message = error.format_message().strip().rstrip(".")
    if len(message) > 1 and message[0].isupper() and message[1].islower():
        message = message[0].lower() + message[1:]
    ctx = getattr(error, "ctx", None)
    hint = f" (see '{ctx.command_path} --help')" if ctx is not None else ""
    _line("error", message + hint)
    return EXIT_USAGE


_ABORT = tuple({typer.Abort, getattr(_click_errors, "Abort", typer.Abort)})
_PASS_ON = _ABORT + tuple({typer.Exit, getattr(_click_errors, "Exit", typer.Exit),
                           _click_errors.ClickException})


class _Group(_Help, TyperGroup):
    """The root command: one error style, and no traceback unless debugging."""

    def invoke(self, ctx):
        try:
            return super().invoke(ctx)
        except _PASS_ON:
            raise
        except Exception as error:        # a bug: never a verdict, never 0–3
            raise typer.Exit(_internal_error(error, _debug(ctx))) from None

    def main(self, args=None, prog_name=None, complete_var=None, standalone_mode=True,
             **extra):
        argv = list(sys.argv[1:] if args is None else args)
        try:
            code = super().main(argv, prog_name, complete_var, standalone_mode=False, **extra)
        except getattr(_click_errors, "NoArgsIsHelpError", ()) as shown:
            sys.stderr.write(_printable(shown.format_message()) + "\n")
            code = EXIT_USAGE
        except _click_errors.ClickException as error:
            code = _usage_error(error)
        except _ABORT:
            _line("error", "aborted")
            code = 130
        except Exception as error:
            code = _internal_error(error, _debug() or "--debug" in argv)
        code = code if isinstance(code, int) else EXIT_OK
        if standalone_mode:
            sys.exit(code)
        return code


class _App(typer.Typer):
    """A Typer whose commands use the placeholder-free help of :class:`_Command`."""

    def command(self, *args, cls=None, **kwargs):
        return super().command(*args, cls=cls or _Command, **kwargs)


app = _App(
    name="synth",
    cls=_Group,
    help=("Which plan should a robot divulge so that what an observer infers obeys "
          "privacy stipulations?  P-graphs, plan closure, observer estimates and the "
          "synthesis of a divulged plan (see docs/MODEL.md and README.md)."),
    epilog=EPILOG,
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
    rich_markup_mode=None,
    context_settings={"help_option_names": ["-h", "--help"], "max_content_width": 100},
)

out = Console(highlight=False, soft_wrap=False)
err = Console(stderr=True, highlight=False)

JsonOpt = typer.Option(False, "--json", help="Print exactly one JSON object on stdout instead "
                                           "of the human report.")


#: The choices of --encoding: the back ends of the registry (synth.encodings.registry).
Encoding = Enum("Encoding", {n: n for n in _registry.NAMES}, type=str)


class ObserverEncoding(str, Enum):
    exact = "exact"
    cegar = "cegar"


def _default_observer_encoding() -> "ObserverEncoding":
    from synth.synthesis.divulged import DEFAULT_OBSERVER_ENCODING
    return ObserverEncoding(DEFAULT_OBSERVER_ENCODING)


_DEFAULT_OBSERVER_ENCODING = _default_observer_encoding()


def _default_node_budget() -> int:
    from synth.synthesis.strategy import DEFAULT_NODE_BUDGET
    return DEFAULT_NODE_BUDGET


# --------------------------------------------------------------------------- helpers

def _printable(text: str) -> str:
    """``text`` with anything UTF-8 cannot carry (lone surrogates) as backslash escapes."""
    return text.encode("utf-8", "backslashreplace").decode("utf-8")


def _line(kind: str, message: str) -> None:
    sys.stderr.write(f"synth: {kind}: {_printable(message)}\n")
    sys.stderr.flush()


@contextmanager
def _guard() -> Iterator[None]:
    """Bad input → message on stderr and exit 2, never a traceback; bugs go on to the root."""
    try:
        yield
    except (typer.Exit, VerificationError):
        raise
    except SynthError as e:
        _fail(str(e))
    except FileNotFoundError as e:
        _fail(f"{e.filename or e}: no such file")
    except IsADirectoryError as e:
        _fail(f"{e.filename or e}: is a directory, not a file")
    except PermissionError as e:
        _fail(f"{e.filename or e}: permission denied")
    except UnicodeDecodeError as e:
        _fail(f"a file is not UTF-8 text: {e}")
    except OSError as e:
        _fail(f"{e.filename or ''}: {e.strerror or e}".lstrip(": "))


def _fail(message: str) -> None:
    _line("error", message)
    raise typer.Exit(EXIT_USAGE)


def _warn(problem) -> None:
    for w in problem.warnings:
        _line("warning", w)


def _need_file(path: str, what: str = "file") -> str:
    p = Path(path)
    if not p.exists():
        raise InputError(f"no such {what}", file=path)
    if p.is_dir():
        raise InputError(f"is a directory, not a {what}", file=path)
    return path


def _number(text: str, option: str, kind: type, least: float):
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


def _seconds(text: str) -> float:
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


def _writable(path: Optional[str], option: str) -> None:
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


def _writable_folder(path: str, option: str) -> None:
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


def _picture(path: Optional[str], option: str) -> None:
    """Refuse, before any work, a picture that cannot be drawn: format, Graphviz, folder."""
    if path is None:
        return
    from synth.files.render import FORMATS
    suffix = Path(path).suffix.lower()
    if suffix not in FORMATS:
        raise InputError("unknown picture format; the output must end in .svg, .png or .dot",
                         key=option, value=path)
    if suffix != ".dot" and shutil.which("dot") is None:
        raise InputError(f"drawing {suffix} needs Graphviz's 'dot', which is not installed "
                         f"(Debian: apt-get install graphviz); or write .dot", key=option,
                         value=path)
    _writable(path, option)


def _emit_json(obj: Any) -> None:
    import synth.files.io as io
    sys.stdout.write(io.json_text(_plain(obj), indent=2) + "\n")
    sys.stdout.flush()


def _plain(x: Any) -> Any:
    """``x`` with sets, tuples, graphs and odd vertex ids turned into JSON values."""
    if x is None or isinstance(x, (bool, int, float, str)):
        return x
    if isinstance(x, dict) or hasattr(x, "items") and not isinstance(x, (PGraph, Filter)):
        return {_show(k): _plain(v) for k, v in x.items()}
    if isinstance(x, (PGraph, Filter)):
        return _graph_json(x)
    if isinstance(x, (set, frozenset)):
        items = [_plain(v) for v in x]
        return sorted(items, key=lambda v: json.dumps(v, sort_keys=True))
    if isinstance(x, (list, tuple)):
        return [_plain(v) for v in x]
    if isinstance(x, Enum):
        return _plain(x.value)
    return str(x)


def _graph_json(G) -> dict:
    import synth.files.io as io
    if isinstance(G, Filter):
        return io.filter_to_json(G)
    return io.pgraph_to_json(G)


def _names(G) -> dict:
    from synth.files.render import _names as names
    return names(G)


def _show(v: Any) -> str:
    """A vertex id, set or word as short readable text."""
    if isinstance(v, str):
        return v
    if isinstance(v, (set, frozenset)):
        return "{" + ", ".join(sorted(_show(x) for x in v)) + "}"
    if isinstance(v, tuple):
        return "(" + ", ".join(_show(x) for x in v) + ")"
    return str(v)


def _word(w: Optional[Iterable[str]]) -> str:
    if w is None:
        return "—"
    w = list(w)
    return " ".join(map(str, w)) if w else "ε"


def _estimate(e: Iterable) -> str:
    return "{" + ", ".join(sorted(_show(x) for x in e)) + "}"


def _t(s: Any) -> Text:
    return Text(_printable(str(s)))


def _say(text: str, style: Optional[str] = None) -> None:
    out.print(Text(_printable(text), style=style or ""), soft_wrap=True)


def _titled(title: str) -> Table:
    """A table whose title is printed on its own line first (never squeezed)."""
    out.print()
    _say(title, "bold")
    return Table()


#: Rows a table shows in the human output; past them one row counts the rest
#: (``--json`` gives every one).
MAX_ROWS = 200


def _add_rows(table: Table, rows) -> None:
    """Add ``rows`` (tuples of cells) to ``table``: at most :data:`MAX_ROWS`, then one
    row saying how many more there are (a closure of a large world has 10⁵ of them)."""
    count = 0
    for row in rows:
        if count < MAX_ROWS:
            table.add_row(*row)
        count += 1
    if count > MAX_ROWS:
        more = count - MAX_ROWS
        table.add_row(_t(f"… {more} more row{'s' if more > 1 else ''} (--json gives them all)"),
                      *[_t("")] * (len(table.columns) - 1))


def _progress(message: str) -> None:
    err.print(Text(_printable(str(message)), style="dim"))


def _write_graph(G, path: str) -> None:
    import synth.files.io as io
    try:
        io.save_pgraph(G, path)
    except OSError as e:            # name the user's path, not a temporary file
        raise InputError(f"cannot write the file: {e.strerror or e}", file=path) from None


def _summary(G) -> str:
    return f"{plural(len(G.vertices), 'vertex')}, {plural(len(G.edges), 'edge')}"


def _load_problem(path: str, deadline: Deadline = NO_DEADLINE):
    import synth.files.io as io
    problem = io.load_problem(_need_file(path, "problem file"), deadline=deadline)
    _warn(problem)
    return problem


def _with_warnings(problem, obj: dict) -> dict:
    """A command's JSON answer with the warnings of loading ``problem`` (MODEL §5)."""
    return {**obj, "warnings": list(problem.warnings)}


def _load_pgraph(path: str):
    import synth.files.io as io
    return io.load_pgraph(_need_file(path, "p-graph file"))


def _graph_report(G, output: Optional[str], json_out: bool, what: str) -> None:
    """sde / union / product: write ``G`` to ``output`` or print its JSON."""
    if output:
        _write_graph(G, output)
        if json_out:
            _emit_json({"output": output, "vertices": len(G.vertices), "edges": len(G.edges)})
        else:
            _say(f"wrote {output}: {what} with {_summary(G)}")
    else:
        _emit_json(_graph_json(G))


# --------------------------------------------------------------------------- commands

PROBLEM_ARG = typer.Argument(..., metavar="PROBLEM", help="Problem file (JSON, docs/MODEL.md §5).")


@app.command()
def check(
    problem: str = PROBLEM_ARG,
    divulged: Optional[List[str]] = typer.Option(
        None, "--divulged", "-d", metavar="plan|closure|world|FILE", show_default="plan",
        help="The divulged plan D: 'plan' (D = P), 'closure' (D = P*), 'world' (D = W) or a "
             "p-graph file (relative to the current directory, else to the problem file's).  "
             "Repeat it to divulge the union."),
    json_out: bool = JsonOpt,
) -> None:
    """Check the stipulations against what the observer infers from D (docs/MODEL.md §3).

    Lists every observer state with its estimate and a shortest stream reaching
    it, then each violated stipulation with a witness stream.  Exit 0 if every
    stipulation holds, 1 if one is violated.
    """
    with _guard():
        import synth.inference.observers as observers
        prob = _load_problem(problem)
        specs = list(divulged or ["plan"])
        base = Path(problem).parent
        for spec in specs:
            if spec not in ("plan", "closure", "world"):
                if not (Path(spec).is_file() or (base / spec).is_file()):
                    raise InputError("must be 'plan', 'closure', 'world' or an existing p-graph "
                                     "file", key="--divulged", value=spec)
        if "plan" in specs:
            prob.require_plan("check --divulged plan (the default)")
        D = observers.divulged_from_spec(prob, specs, base)
        result = observers.check(prob, D)
        if json_out:
            _emit_json(_with_warnings(prob, _check_json(result)))
        else:
            _check_human(result, specs)
    raise typer.Exit(EXIT_OK if result.ok else EXIT_NO)


def _check_json(result) -> dict:
    if hasattr(result, "to_json"):
        return result.to_json()
    return {
        "ok": result.ok,
        "observer_states": [{"state": s.state, "estimate": s.estimate, "stream": list(s.stream),
                             "checked": s.checked} for s in result.observer_states],
        "violations": [{"stipulation": v.stipulation.text, "stream": list(v.stream),
                        "estimate": v.estimate, "executions": [list(x) for x in v.executions],
                        "state": v.state} for v in result.violations],
        "outside": None if result.outside is None else list(result.outside),
    }


def _check_human(result, specs: List[str]) -> None:
    table = _titled(f"Observer estimates (D = {' ⊎ '.join(specs)})")
    table.add_column("#", justify="right")
    table.add_column("stream (shortest)")
    table.add_column("estimate")
    table.add_column("checked")
    _add_rows(table, ((_t(i), _t(_word(s.stream)), _t(_estimate(s.estimate)),
                       _t("yes" if s.checked else "no"))
                      for i, s in enumerate(result.observer_states)))
    out.print(table)
    if result.violations:
        hindsight = any(v.earlier_stream is not None for v in result.violations)
        vt = _titled("Violations")
        vt.add_column("stipulation")
        if hindsight:   # later(...): the estimate is of the moment the earlier stream ended
            vt.add_column("earlier stream")
        vt.add_column("stream")
        vt.add_column("estimate")
        vt.add_column("e.g. execution")
        _add_rows(vt, ((_t(v.stipulation.text),
                        *([_t(_word(v.earlier_stream))] if hindsight else []),
                        _t(_word(v.stream)), _t(_estimate(v.estimate)),
                        _t(_word(v.executions[0]) if v.executions else "—"))
                       for v in result.violations))
        out.print(vt)
    if result.outside is not None:
        _say(f"some executions leave the observer's filter (outside the model), e.g. "
             f"{_word(result.outside)}", "yellow")
    if result.ok:
        _say("holds: every stipulation holds on every checked estimate", "bold green")
    else:
        _say(f"violated: {plural(len(result.violations), 'violation')}", "bold red")


@app.command()
def closure(
    problem: str = PROBLEM_ARG,
    output: Optional[str] = typer.Option(None, "-o", "--output", metavar="FILE",
                                         show_default="none: P* is not written",
                                         help="Write P* to FILE as a p-graph."),
    json_out: bool = JsonOpt,
) -> None:
    """Compute the plan closure P* of the world and goal, with a policy π (docs/MODEL.md §2).

    P* is the sub-graph of W on the vertices from which the goal can be forced;
    π picks, at each green act vertex, an action leading to green.  The plan
    is not needed.  Exit 0.
    """
    with _guard():
        _writable(output, "--output")
        prob = _load_problem(problem)
        import synth.model.closure as closure_mod
        c = closure_mod.closure(prob.world, prob.goal)
        if output and c.graph is not None:
            _write_graph(c.graph, output)
        names = _names(prob.world)
        policy = {names.get(v, _show(v)): a for v, a in
                  sorted(c.policy.items(), key=lambda kv: names.get(kv[0], _show(kv[0])))}
        if json_out:
            _emit_json(_with_warnings(prob, {
                "closure": None if c.graph is None else _graph_json(c.graph),
                "policy": policy, "solvable": c.solvable}))
        else:
            if c.solvable and c.graph is not None:
                _say(f"solvable: P* has {_summary(c.graph)}", "bold green")
            else:
                _say("not solvable: the start is not green, P* is empty", "bold red")
            if policy:
                t = _titled("Policy π (green act vertex → action)")
                t.add_column("vertex")
                t.add_column("action")
                _add_rows(t, ((_t(v), _t(a)) for v, a in policy.items()))
                out.print(t)
            if output:
                if c.graph is not None:
                    _say(f"wrote {output}")
                else:
                    _progress(f"nothing written to {output}: P* is empty")
    raise typer.Exit(EXIT_OK)


@app.command()
def solves(
    problem: str = PROBLEM_ARG,
    json_out: bool = JsonOpt,
) -> None:
    """Does the plan P solve (W, V_goal)?  Gives a witness execution if not (docs/MODEL.md §2).

    Exit 0 if it does, 1 if it does not.
    """
    with _guard():
        prob = _load_problem(problem)
        plan = prob.require_plan("solves")
        import synth.model.solves as solves_mod
        s = solves_mod.solves(prob.world, prob.goal, plan, prob.terminal)
        state = getattr(s, "state", None)
        if json_out:
            _emit_json(_with_warnings(prob, {
                "ok": s.ok, "reason": s.reason,
                "witness": None if s.witness is None else list(s.witness),
                "state": None if state is None else _plain(state)}))
        elif s.ok:
            _say("yes: the plan solves the problem", "bold green")
        else:
            _say(f"no: {s.reason}", "bold red")
            _say(f"witness execution: {_word(s.witness)}")
            if state is not None:
                _say(f"joint state: {_show(state)}")
    raise typer.Exit(EXIT_OK if s.ok else EXIT_NO)


OutputOpt = typer.Option(None, "-o", "--output", metavar="FILE",
                         show_default="none: print the JSON on stdout",
                         help="Write the result to FILE (a p-graph, docs/MODEL.md §5).")


@app.command("find-divulged")
def find_divulged(
    problem: str = PROBLEM_ARG,
    output: Optional[str] = typer.Option(None, "-o", "--output", metavar="FILE",
                                         show_default="none: D is only printed",
                                         help="Write the divulged plan D to FILE."),
    max_states: Optional[int] = typer.Option(
        None, "--max-states", metavar="N", parser=lambda s: _number(s, "--max-states", int, 1),
        show_default="none: any size (with --decoy: 12)",
        help="Allow at most N vertices in D (N ≥ 1).  Without it the search is also "
             "bounded, by 12, when a later(...) stipulation fails on the D of the any-size "
             "decision; 'within' states the bound."),
    encoding: Encoding = typer.Option(Encoding.sat, "--encoding", case_sensitive=False,
                                      metavar="sat|cpsat|ilp",
                                      help="Encoding of the search: sat (python-sat), cpsat "
                                           "(OR-Tools CP-SAT) or ilp (OR-Tools MIP, SCIP)."),
    solver: Optional[str] = typer.Option(None, "--solver", metavar="NAME",
                                         show_default="glucose4",
                                         help="SAT solver for --encoding sat: a python-sat name "
                                              "(kissat excepted; lingeling only without "
                                              "--timeout, which nothing can stop it at); a "
                                              "wrong one lists them all.  "
                                              "NAME+NAME races solvers in threads on one "
                                              "formula (e.g. glucose4+minisat22; each with "
                                              "interrupt(), so not CaDiCaL): the first answer "
                                              "of each call counts."),
    timeout: Optional[float] = typer.Option(None, "--timeout", metavar="S", parser=_seconds,
                                            show_default="no time limit",
                                            help="Give up after S seconds (> 0), loading "
                                                 "included: the answer is 'unknown'."),
    plausible: bool = typer.Option(False, "--plausible",
                                   help="Require L(D) ∩ L(W) ⊆ L(P*): D only reveals "
                                        "goal-directed behaviour."),
    allow_equal: bool = typer.Option(False, "--allow-equal",
                                     help="Allow L(D) ∩ L(W) = L(P) ∩ L(W) (no strict "
                                          "dilution)."),
    observer_encoding: ObserverEncoding = typer.Option(
        _DEFAULT_OBSERVER_ENCODING, "--observer-encoding", case_sensitive=False,
        metavar="exact|cegar",
        help="Perfect observer, size search: 'exact' models the observer's knowledge in the "
             "solver (symbolic observer states per class of streams; sat and cpsat); "
             "'cegar' refines the model with the streams of each rejected candidate "
             "(always for ilp)."),
    node_budget: Optional[int] = typer.Option(
        None, "--node-budget", metavar="N", parser=lambda s: _number(s, "--node-budget", int, 1),
        show_default=str(_default_node_budget()),
        help="Perfect observer: knowledge nodes the any-size decision may explore; past "
             "it the size search goes on alone and may end 'unknown'."),
    decoy: bool = typer.Option(
        False, "--decoy",
        help="D must also be a decoy cover of P: a union of plans that solve the problem "
             "(sat and cpsat; the size search is then bounded by --max-states, default 12)."),
    certify: bool = typer.Option(
        False, "--certify",
        help="sat only: re-solve every unsat step the answer rests on with a proof-logging "
             "solver and check its DRAT proof in-process (dratify); the answer says "
             "whether it is certified."),
    dimacs_dir: Optional[str] = typer.Option(
        None, "--dimacs", metavar="DIR", show_default="none: no files",
        help="sat only: write every SAT call to DIR as a DIMACS file (comment header: the "
             "size asked, what sat and unsat mean; the assumptions as unit clauses)."),
    portfolio: bool = typer.Option(
        False, "--portfolio",
        help="Race several configurations (sat with Glucose, MiniSat and CaDiCaL, cpsat, "
             "the exact observer model; as many as there are cores, at least two), each in "
             "its own process; the first verified answer "
             "wins and the others are stopped (--encoding, --solver, --observer-encoding, "
             "--certify and --dimacs do not apply)."),
    scheduler: Optional[str] = typer.Option(
        None, "--scheduler", metavar="ADDRESS", show_default="none: local processes",
        help="With --portfolio: race on this Dask scheduler (tcp://host:port) instead of "
             "local processes."),
    render_to: Optional[str] = typer.Option(None, "--render", metavar="OUT.svg|png|dot",
                                            show_default="none: no picture",
                                            help="Also draw D to this picture."),
    json_out: bool = JsonOpt,
) -> None:
    """Find a plan D to divulge whose every observer inference obeys the stipulations
    (docs/MODEL.md §4).

    D contains every execution of the plan, strictly more inside the world
    (unless --allow-equal), and as few vertices as possible; the answer says
    whether that size is proven minimal.  Existence at any size is decided
    first, so 'none' means no D of any size (within: any), or none with at
    most --max-states vertices.  A found D is re-verified by the section 3
    checker.  Stipulations in hindsight, later(...) (docs/MODEL.md §3.1): the
    search sees them as their present-tense argument and, for a candidate
    that fails in hindsight, adds the exact constraint of each pair of streams
    where it fails; when the any-size D fails them, the search is bounded by
    --max-states or 12 (within).
    Exit 0 found, 1 none (proven), 3 unknown (time limit or budget).
    """
    with _guard():
        _writable(output, "--output")
        _picture(render_to, "--render")
        if dimacs_dir is not None:
            _writable_folder(dimacs_dir, "--dimacs")
        start = time.monotonic()
        deadline = Deadline(None if timeout is None else start + timeout)
        import synth.synthesis.divulged as synthesis
        warnings: tuple = ()
        try:
            prob = _load_problem(problem, deadline)
            warnings = prob.warnings
            prob.require_plan("find-divulged")
            if scheduler is not None and not portfolio:
                raise InputError("--scheduler races a portfolio: add --portfolio",
                                 key="--scheduler", value=scheduler)
            left = deadline.remaining()
            if left is not None and left <= 0:
                raise Timeout("loading the problem")
            common = dict(max_states=max_states, timeout=left, plausible=plausible,
                          allow_equal=allow_equal, node_budget=node_budget, progress=_progress)
            if portfolio:
                from synth.synthesis.portfolio import find_divulged_portfolio
                result = find_divulged_portfolio(prob, scheduler=scheduler, **common)
            else:
                from synth.synthesis.options import DivulgedOptions
                result = synthesis.find_divulged(prob, options=DivulgedOptions(
                    encoding=encoding.value, solver=solver,
                    observer_encoding=observer_encoding.value, certify=certify,
                    dimacs=dimacs_dir, decoy=decoy, **common))
        except Timeout as late:
            _progress(str(late))
            result = synthesis.Result(status="unknown", states=None, optimal=False,
                                      divulged=None, within=None, encoding=encoding.value,
                                      seconds=time.monotonic() - start, verified=False,
                                      message=str(late))
        D = result.divulged
        if D is not None and output:
            _write_graph(D, output)
        if D is not None and render_to:
            from synth.files.render import render
            render(D, render_to, title=f"D for {problem}")
        if json_out:
            _emit_json({**_result_json(result), "warnings": list(warnings)})
        else:
            _result_human(result, output, render_to)
    code = {"found": EXIT_OK, "none": EXIT_NO}.get(result.status, EXIT_UNKNOWN)
    raise typer.Exit(code)


def _result_json(result) -> dict:
    if hasattr(result, "to_json"):
        obj = dict(result.to_json())
    else:
        obj = {k: getattr(result, k) for k in ("status", "states", "optimal", "within",
                                              "encoding", "seconds", "verified", "explanation")
               if hasattr(result, k)}
    D = result.divulged
    obj["divulged"] = None if D is None else _graph_json(D)
    return obj


def _result_human(result, output: Optional[str], render_to: Optional[str]) -> None:
    style = {"found": "bold green", "none": "bold red"}.get(result.status, "bold yellow")
    _say(result.status, style)
    t = Table(show_header=False, box=None)
    t.add_column()
    t.add_column()
    rows = [("states", result.states), ("optimal", result.optimal),
            ("within", getattr(result, "within", None)), ("encoding", result.encoding),
            ("seconds", f"{result.seconds:.2f}" if isinstance(result.seconds, (int, float))
             else result.seconds),
            ("verified", result.verified),
            ("certified", getattr(result, "certified", None))]
    for k, v in rows:
        if v is not None:
            t.add_row(_t(k), _t({True: "yes", False: "no"}.get(v, v) if isinstance(v, bool)
                                else v))
    out.print(t)
    message = getattr(result, "message", "")
    if message:
        _say(str(message))
    explanation = getattr(result, "explanation", None) or ()
    if explanation:
        _say("why: these cannot hold together:")
        for item in explanation:
            if isinstance(item, dict):
                item = "; ".join(f"{k}: {_word(v) if isinstance(v, (list, tuple)) else v}"
                                 for k, v in item.items())
            _say(f"  - {item}")
    D = result.divulged
    if D is not None:
        names = _names(D)
        et = _titled(f"D ({_summary(D)}; initial: "
                     f"{', '.join(sorted(names[v] for v in D.initial))})")
        et.add_column("from")
        et.add_column("labels")
        et.add_column("to")
        _add_rows(et, ((_t(f"{names[e.source]} ({D.types[e.source]})"),
                        _t(", ".join(sorted(e.labels))),
                        _t(f"{names[e.target]} ({D.types[e.target]})")) for e in D.edges))
        out.print(et)
        if output:
            _say(f"wrote {output}")
        if render_to:
            _say(f"drew {render_to}")


class PairMode(str, Enum):
    cover = "cover"
    plan = "plan"
    decoy = "decoy"


#: find-pair's --encoding: the back ends that can search pairs.
PairEncoding = Enum("PairEncoding",
                    {n: n for n in _registry.supporting(_registry.Capability.PAIRS)}, type=str)


@app.command("find-pair")
def find_pair(
    problem: str = typer.Argument(..., metavar="PROBLEM",
                                  help="Problem file (JSON, docs/MODEL.md §5); its plan, if "
                                       "any, is ignored."),
    divulge: PairMode = typer.Option(
        PairMode.cover, "--divulge", case_sensitive=False,
        help="cover: D strictly dilutes P inside the world; plan: D = P, the plan is "
             "published as it is; decoy: D dilutes P and is a union of plans that solve the "
             "problem (the observer cannot tell it from a genuine plan)."),
    output: Optional[str] = typer.Option(
        None, "-o", "--output", metavar="FILE", show_default="none: the pair is only printed",
        help="Write a complete problem file with the plan found (synth check and synth "
             "solves run on it), and D beside it as <FILE stem>-divulged.json."),
    max_states: Optional[int] = typer.Option(
        None, "--max-states", metavar="N", parser=lambda s: _number(s, "--max-states", int, 1),
        show_default="any size for an explicit or world observer, 12 for the perfect one",
        help="At most N vertices in D (the bound is stated in 'within')."),
    encoding: PairEncoding = typer.Option(PairEncoding.sat, "--encoding", case_sensitive=False,
                                          help="sat (python-sat) or cpsat (OR-Tools CP-SAT)."),
    solver: Optional[str] = typer.Option(None, "--solver", metavar="NAME",
                                         show_default="glucose4",
                                         help="python-sat solver for --encoding sat (NAME+NAME: a race, as in "
                                              "find-divulged)."),
    timeout: Optional[float] = typer.Option(None, "--timeout", metavar="S", parser=_seconds,
                                            show_default="no time limit",
                                            help="Give up after S seconds (answer 'unknown')."),
    allow_equal: bool = typer.Option(False, "--allow-equal",
                                     help="cover and decoy: allow L(D) ∩ L(W) = L(P) ∩ L(W)."),
    certify: bool = typer.Option(
        False, "--certify",
        help="sat only: re-solve every unsat step the answer rests on (each size of D and "
             "of P below its minimum, the any-size decision) with a proof-logging solver "
             "and check the DRAT proof (JSON: certified, and a certificate per step)."),
    json_out: bool = JsonOpt,
) -> None:
    """Find a plan P that solves the problem and a plan D to divulge for it (MODEL §4.3).

    The fewest D vertices first, then the fewest P vertices for that D; the
    answer says whether both are proven minimal.  P is verified by the
    section 2 algorithms, D by the section 3 checker (and the decoy test).
    Stipulations in hindsight, later(...), are honoured by cuts: the exact
    constraint of each pair of streams where a candidate D fails them (scope
    executed, --divulge cover|decoy: every D inside which no plan's streams
    pass them is excluded, and --certify is refused).
    Exit 0 found, 1 none (proven within the bound stated), 3 unknown.
    """
    with _guard():
        _writable(output, "--output")
        if output:
            stem = Path(output)
            _writable(str(stem.with_name(stem.stem + "-divulged.json")), "--output")
        start = time.monotonic()
        deadline = Deadline(None if timeout is None else start + timeout)
        import synth.synthesis.pairs as pairs
        warnings: tuple = ()
        try:
            prob = _load_problem(problem, deadline)
            warnings = prob.warnings
            left = deadline.remaining()
            if left is not None and left <= 0:
                raise Timeout("loading the problem")
            result = pairs.find_pair(prob, options=pairs.PairOptions(
                divulge=divulge.value, max_states=max_states, encoding=encoding.value,
                solver=solver, timeout=left, allow_equal=allow_equal, certify=certify,
                progress=_progress))
        except Timeout as late:
            _progress(str(late))
            result = pairs.PairResult(status="unknown", mode=divulge.value, plan=None,
                                      divulged=None, plan_states=None, states=None,
                                      optimal=False, within=None, encoding=encoding.value,
                                      seconds=time.monotonic() - start, verified=False,
                                      message=str(late))
        if result.plan is not None and output:
            _write_pair(prob, result, output)
        if json_out:
            _emit_json({**result.to_json(), "warnings": list(warnings)})
        else:
            _pair_human(result, output)
    raise typer.Exit({"found": EXIT_OK, "none": EXIT_NO}.get(result.status, EXIT_UNKNOWN))


def _facts(rows) -> None:
    """Print (name, value) rows without a header; None values are left out, booleans
    are yes/no."""
    t = Table(show_header=False, box=None)
    t.add_column()
    t.add_column()
    for k, v in rows:
        if v is not None:
            t.add_row(_t(k), _t({True: "yes", False: "no"}.get(v, v) if isinstance(v, bool)
                                else v))
    out.print(t)


def _write_pair(prob, result, output: str) -> None:
    import synth.files.io as io
    import synth.synthesis.pairs as pairs
    path = Path(output)
    divulged = path.with_name(path.stem + "-divulged.json")
    obj = io.problem_to_json(prob.with_(plan=result.plan,
                                        terminal=pairs.sinks(result.plan)))
    try:
        io.save_json(obj, path)
    except OSError as e:
        raise InputError(f"cannot write the file: {e.strerror or e}", file=output) from None
    _write_graph(result.divulged, str(divulged))


def _pair_human(result, output: Optional[str]) -> None:
    style = {"found": "bold green", "none": "bold red"}.get(result.status, "bold yellow")
    _say(f"{result.status} ({result.mode})", style)
    _facts((("D states", result.states), ("P states", result.plan_states),
            ("optimal", result.optimal), ("within", result.within),
            ("encoding", result.encoding), ("seconds", f"{result.seconds:.2f}"),
            ("verified", result.verified), ("certified", result.certified)))
    if result.message:
        _say(result.message)
    for title, G in (("P", result.plan), ("D", result.divulged)):
        if G is None:
            continue
        names = _names(G)
        et = _titled(f"{title} ({_summary(G)}; initial: "
                     f"{', '.join(sorted(names[v] for v in G.initial))})")
        et.add_column("from")
        et.add_column("labels")
        et.add_column("to")
        _add_rows(et, ((_t(f"{names[e.source]} ({G.types[e.source]})"),
                        _t(", ".join(sorted(e.labels))),
                        _t(f"{names[e.target]} ({G.types[e.target]})")) for e in G.edges))
        out.print(et)
    if output and result.plan is not None:
        stem = Path(output)
        _say(f"wrote {output} and {stem.with_name(stem.stem + '-divulged.json')}")


class PolicyEngine(str, Enum):
    maxsat = "maxsat"
    cpsat = "cpsat"
    cpsat_model = "cpsat-model"


@app.command("find-disclosure")
def find_disclosure(
    problem: str = typer.Argument(..., metavar="PROBLEM",
                                  help="Problem file (JSON, docs/MODEL.md §5) with "
                                       "disclosure_options."),
    divulged: str = typer.Option(
        "plan", "--divulged", "-d", metavar="plan|closure|world|FILE|find",
        help="The divulged plan D: 'plan', 'closure', 'world', a p-graph file (relative to "
             "the current directory, else to the problem file's), or 'find': D is found with "
             "the policy (the smallest D for the best policy)."),
    output: Optional[str] = typer.Option(
        None, "-o", "--output", metavar="FILE", show_default="none: the policy is only printed",
        help="Write the problem file with the chosen policy as its disclosure."),
    engine: PolicyEngine = typer.Option(
        PolicyEngine.maxsat, "--engine", case_sensitive=False,
        metavar="maxsat|cpsat|cpsat-model",
        help="The optimiser proposing policies to the cut loop: maxsat (python-sat's RC2) or "
             "cpsat (OR-Tools CP-SAT); or cpsat-model: no cut loop, one CP-SAT model of the "
             "perfect observer under a symbolic policy (a given D, no later(...)). All are "
             "exact."),
    max_states: Optional[int] = typer.Option(
        None, "--max-states", metavar="N", parser=lambda s: _number(s, "--max-states", int, 1),
        show_default="any size; 12 with later(...) when the any-size D fails them",
        help="With --divulged find: allow at most N vertices in D (N ≥ 1); 'optimal' and "
             "'none' then hold among the policies with such a D (the bound is stated in "
             "'within')."),
    timeout: Optional[float] = typer.Option(None, "--timeout", metavar="S", parser=_seconds,
                                            show_default="no time limit",
                                            help="Give up after S seconds (> 0), loading "
                                                 "included: the answer is 'unknown' with the "
                                                 "best upper bound on the weight."),
    plausible: bool = typer.Option(False, "--plausible",
                                   help="With --divulged find: require L(D) ∩ L(W) ⊆ L(P*)."),
    allow_equal: bool = typer.Option(False, "--allow-equal",
                                     help="With --divulged find: allow L(D) ∩ L(W) = "
                                          "L(P) ∩ L(W)."),
    certify: bool = typer.Option(
        False, "--certify",
        help="maxsat with a given D: refute 'a heavier policy obeys the cuts' once more "
             "with a proof-logging solver and check the DRAT proof (JSON: certified, "
             "certificate)."),
    json_out: bool = JsonOpt,
) -> None:
    """Choose the disclosure policy of the largest weight among the problem's
    disclosure_options that keeps the stipulations (docs/MODEL.md §4.4).

    Each listed event takes one of its labels; the others keep the problem's
    disclosure.  The weight is proven optimal (MaxSAT or CP-SAT with sound
    cuts from the section 3 checker, or cpsat-model's exact and relaxed
    models of the observer); the policy is checked on D.  With
    --divulged find it is optimal among the policies for which a D with at
    most 'within' vertices exists ('any': every policy): --max-states, or
    find-divulged's bound of 12 under later(...) stipulations.  Exit 0
    found, 1 none (no policy works, within the bound stated), 3 unknown (time
    limit; 'bound' is an upper bound on the best weight).
    """
    with _guard():
        _writable(output, "--output")
        start = time.monotonic()
        deadline = Deadline(None if timeout is None else start + timeout)
        import synth.synthesis.disclosure as disclosure
        warnings: tuple = ()
        try:
            prob = _load_problem(problem, deadline)
            warnings = prob.warnings
            base = Path(problem).parent
            if divulged not in ("plan", "closure", "world", "find"):
                if not (Path(divulged).is_file() or (base / divulged).is_file()):
                    raise InputError("must be 'plan', 'closure', 'world', 'find' or an existing "
                                     "p-graph file", key="--divulged", value=divulged)
            if divulged in ("plan", "find"):
                prob.require_plan(f"find-disclosure --divulged {divulged}")
            if not prob.disclosure_options:
                raise InputError("the problem lists no disclosure_options, and find-disclosure "
                                 "needs them (event → labels it may be disclosed as)",
                                 file=problem, key="disclosure_options")
            left = deadline.remaining()
            if left is not None and left <= 0:
                raise Timeout("loading the problem")
            result = disclosure.find_disclosure(prob, options=disclosure.DisclosureOptions(
                divulged=divulged, engine=engine.value, timeout=left,
                max_states=max_states, plausible=plausible, allow_equal=allow_equal,
                base_dir=base, certify=certify, progress=_progress))
        except Timeout as late:
            _progress(str(late))
            result = disclosure.DisclosureResult(
                status="unknown", disclosure=None, weight=None, optimal=False, bound=None,
                divulged=None, mode="find" if divulged == "find" else "given",
                engine=engine.value, seconds=time.monotonic() - start, verified=False,
                message=str(late))
        if result.disclosure is not None and output:
            _write_policy(prob, result, output)
        if json_out:
            _emit_json({**result.to_json(), "warnings": list(warnings)})
        else:
            _disclosure_human(result, output)
    raise typer.Exit({"found": EXIT_OK, "none": EXIT_NO}.get(result.status, EXIT_UNKNOWN))


def _write_policy(prob, result, output: str) -> None:
    import synth.files.io as io
    obj = io.problem_to_json(prob.with_(disclosure=result.disclosure))
    try:
        io.save_json(obj, output)
    except OSError as e:
        raise InputError(f"cannot write the file: {e.strerror or e}", file=output) from None


def _disclosure_human(result, output: Optional[str]) -> None:
    style = {"found": "bold green", "none": "bold red"}.get(result.status, "bold yellow")
    _say(result.status, style)
    _facts((("weight", result.weight), ("optimal", result.optimal),
            ("within", result.within), ("bound", result.bound), ("D states", result.states),
            ("engine", result.engine),
            ("models solved" if result.engine == "cpsat-model" else "policies tried",
             result.rounds), ("seconds", f"{result.seconds:.2f}"),
            ("verified", result.verified), ("certified", result.certified)))
    if result.message:
        _say(result.message)
    if result.disclosure is not None:
        pt = _titled("disclosure (events not listed are disclosed as themselves)")
        pt.add_column("event")
        pt.add_column("disclosed as")
        _add_rows(pt, ((_t(e), _t(x)) for e, x in result.disclosure.items()))
        out.print(pt)
    if output and result.disclosure is not None:
        _say(f"wrote {output}")


@app.command()
def sde(
    file: str = typer.Argument(..., metavar="FILE", help="P-graph file."),
    output: Optional[str] = OutputOpt,
    json_out: bool = JsonOpt,
) -> None:
    """The state-determined expansion SDE(G): same language, |V_s| ≤ 1 (docs/MODEL.md
    §1).  Exit 0."""
    with _guard():
        _writable(output, "--output")
        import synth.model.ops as ops
        G = ops.sde(_load_pgraph(file))
        _graph_report(G, output, json_out, "SDE")
    raise typer.Exit(EXIT_OK)


@app.command()
def union(
    files: List[str] = typer.Argument(..., metavar="FILE...", help="P-graph files."),
    output: Optional[str] = OutputOpt,
    json_out: bool = JsonOpt,
) -> None:
    """The union G ⊎ H ⊎ ...: L is the union of the languages (docs/MODEL.md §1).  Exit 0."""
    with _guard():
        _writable(output, "--output")
        import synth.model.ops as ops
        G = ops.union(*[_load_pgraph(f) for f in files])
        _graph_report(G, output, json_out, "union")
    raise typer.Exit(EXIT_OK)


@app.command()
def product(
    a: str = typer.Argument(..., metavar="A", help="First p-graph file."),
    b: str = typer.Argument(..., metavar="B", help="Second p-graph file."),
    output: Optional[str] = OutputOpt,
    json_out: bool = JsonOpt,
) -> None:
    """The product G ⊗ H: L is the intersection of the languages (docs/MODEL.md §1).  Exit 0."""
    with _guard():
        _writable(output, "--output")
        import synth.model.ops as ops
        G = ops.product(_load_pgraph(a), _load_pgraph(b))
        _graph_report(G, output, json_out, "product")
    raise typer.Exit(EXIT_OK)


_RELATION_TEXT = {
    "equal": "L(A) = L(B)",
    "subset": "L(A) ⊂ L(B)",
    "superset": "L(B) ⊂ L(A)",
    "incomparable": "neither language includes the other",
}


@app.command()
def compare(
    a: str = typer.Argument(..., metavar="A", help="First p-graph file."),
    b: str = typer.Argument(..., metavar="B", help="Second p-graph file."),
    json_out: bool = JsonOpt,
) -> None:
    """Compare the languages of two p-graphs: equal, A ⊂ B, B ⊂ A or incomparable.

    Gives a shortest execution of A not in B and one of B not in A, when
    there is one.  Exit 0.
    """
    with _guard():
        import synth.model.ops as ops
        c = ops.compare(_load_pgraph(a), _load_pgraph(b))
        relation = c.relation.value if isinstance(c.relation, Enum) else c.relation
        if json_out:
            _emit_json({"relation": relation,
                        "a_not_b": None if c.a_not_b is None else list(c.a_not_b),
                        "b_not_a": None if c.b_not_a is None else list(c.b_not_a)})
        else:
            _say(f"{relation}: {_RELATION_TEXT.get(str(relation), str(relation))}", "bold")
            if c.a_not_b is not None:
                _say(f"in {a}, not in {b}: {_word(c.a_not_b)}")
            if c.b_not_a is not None:
                _say(f"in {b}, not in {a}: {_word(c.b_not_a)}")
    raise typer.Exit(EXIT_OK)


class GraphPart(str, Enum):
    world = "world"
    plan = "plan"


def _load_any_graph(path: str, part: Optional[str] = None):
    """A p-graph, a filter when ``vertices`` is a list, or a problem's world or plan
    (``part``, default the plan) when the file is a problem (MODEL §5)."""
    import synth.files.io as io
    obj = io.read_json(_need_file(path, "p-graph file"))
    if isinstance(obj, dict) and "world" in obj:
        part = part or "plan"
        problem = io.load_problem(path)
        G = problem.world if part == "world" else problem.plan
        if G is None:
            raise InputError("the problem has no plan to draw; draw its world with "
                             "--part world", file=path, key="plan")
        return G
    if part is not None:
        raise InputError("--part applies to a problem file, and this is a p-graph or a "
                         "filter", file=path, key="--part", value=part)
    if isinstance(obj, dict) and isinstance(obj.get("vertices"), list):
        return io.filter_from_json(obj, file=path)
    return io.pgraph_from_json(obj, file=path)


@app.command()
def render(
    file: str = typer.Argument(..., metavar="FILE",
                               help="P-graph, filter or problem file."),
    output: str = typer.Option(..., "-o", "--output", metavar="OUT",
                               help="Picture to write: .svg or .png (needs Graphviz's 'dot') "
                                    "or .dot."),
    title: Optional[str] = typer.Option(None, "--title", metavar="TEXT",
                                        show_default="none",
                                        help="A title drawn above the graph."),
    part: Optional[GraphPart] = typer.Option(None, "--part", case_sensitive=False,
                                             show_default="plan, for a problem file",
                                             help="For a problem file: draw its world or "
                                                  "its plan."),
    json_out: bool = JsonOpt,
) -> None:
    """Draw a p-graph: squares for act vertices, circles for obs vertices (ellipses for a
    filter), an arrow into each initial vertex; for a problem file, its plan (or, with
    --part world, its world).  Exit 0; 2 on bad input."""
    with _guard():
        from synth.files.render import render as draw
        _picture(output, "--output")
        G = _load_any_graph(file, None if part is None else part.value)
        draw(G, output, title=title)
        if json_out:
            _emit_json({"output": output, "format": Path(output).suffix.lower().lstrip("."),
                        "vertices": len(G.vertices), "edges": len(G.edges)})
        else:
            _say(f"drew {output}: {_summary(G)}")
    raise typer.Exit(EXIT_OK)


@app.command()
def report(
    problem: str = typer.Argument(..., metavar="PROBLEM", help="Problem file (JSON, MODEL §5)."),
    output: str = typer.Option(..., "-o", "--output", metavar="FILE.html",
                               help="The HTML page to write (its folder must exist)."),
    divulged: Optional[List[str]] = typer.Option(
        None, "--divulged", "-d", metavar="plan|closure|world|FILE", show_default="plan",
        help="The divulged plan D to check, as for 'synth check'; repeat it to divulge the "
             "union."),
    find: bool = typer.Option(False, "--find", help="Also run find-divulged and report its "
                                                    "answer and the D it finds."),
    timeout: Optional[float] = typer.Option(None, "--timeout", metavar="S", parser=_seconds,
                                            show_default="no time limit",
                                            help="With --find: give up after S seconds."),
    encoding: Optional[Encoding] = typer.Option(None, "--encoding", case_sensitive=False,
                                                show_default="sat",
                                                help="With --find: sat, cpsat or ilp."),
    max_states: Optional[int] = typer.Option(None, "--max-states", metavar="N",
                                             parser=lambda s: _number(s, "--max-states", int, 1),
                                             show_default="none: any size",
                                             help="With --find: at most N vertices in D."),
    solver: Optional[str] = typer.Option(None, "--solver", metavar="NAME",
                                         show_default="glucose4",
                                         help="With --find: the python-sat solver for sat (NAME+NAME: a "
                                              "race, as in find-divulged)."),
    plausible: bool = typer.Option(False, "--plausible",
                                   help="With --find: require L(D) ∩ L(W) ⊆ L(P*)."),
    allow_equal: bool = typer.Option(False, "--allow-equal",
                                     help="With --find: allow L(D) ∩ L(W) = L(P) ∩ L(W)."),
    json_out: bool = JsonOpt,
) -> None:
    """Write an HTML report: pictures of W, P and D (violating estimates coloured on W),
    the estimates, the violations with streams and executions and, with --find, the
    find-divulged answer (MODEL §3, §4).

    One self-contained page (inline SVG and CSS, no scripts, no network).  Without
    Graphviz the page says the pictures are missing and keeps every table.  Exit 0
    when the page is written, whatever the stipulations; 2 on bad input.
    """
    with _guard():
        import synth.files.report as report_mod
        report_mod.check_output(output)
        options = {k: v for k, v in (("timeout", timeout), ("max_states", max_states),
                                     ("solver", solver), ("plausible", plausible or None),
                                     ("allow_equal", allow_equal or None),
                                     ("encoding", encoding and encoding.value)) if v is not None}
        if options and not find:
            raise InputError("is a find-divulged option; add --find",
                             key="--" + sorted(options)[0].replace("_", "-"))
        prob = _load_problem(problem)
        rep = report_mod.build_report(
            prob, divulged or ["plan"], find=find,
            find_options={**options, "progress": _progress} if find else None,
            base_dir=Path(problem).parent, source=problem)
        report_mod.write_report(rep.html, output)
        found = None if rep.answer is None else rep.answer.status
        if json_out:
            _emit_json({"output": output, "ok": rep.check.ok,
                        "violations": len(rep.check.violations), "find": found})
        else:
            _say(f"wrote {output}: {'holds' if rep.check.ok else 'violated'}"
                 + ("" if found is None else f"; find-divulged: {found}"))
    raise typer.Exit(EXIT_OK)


# --------------------------------------------------------------------------- bench, generate

_INTS = re.compile(r"^\d+(-\d+)?(,\d+(-\d+)?)*,?$")


class _ListOptions(_Command):
    """Lets ``--sizes 2 3 4`` stand for ``--sizes 2,3,4`` (and likewise for the other
    list options of the command): the values after such an option, up to the next
    option, are joined with commas before click parses them."""

    numeric = ("--sizes", "--size", "--seeds", "--seed")
    words = ("--family", "--encodings", "--solvers")

    def parse_args(self, ctx, args):
        joined, i = [], 0
        while i < len(args):
            a = args[i]
            joined.append(a)
            i += 1
            if a == "--":
                joined += args[i:]
                break
            if a in self.numeric or (a in self.words and not self.params_positional()):
                test = _INTS.match if a in self.numeric else (lambda t: not t.startswith("-"))
                values = []
                while i < len(args) and test(args[i]):
                    values.append(args[i])
                    i += 1
                if values:
                    joined.append(",".join(values))
        return super().parse_args(ctx, joined)

    def params_positional(self) -> bool:
        return any(getattr(p, "param_type_name", "") == "argument" for p in self.params)


def _split(values: Optional[List[str]]) -> List[str]:
    """Repeated and comma-separated option values as one flat list."""
    items: List[str] = []
    for v in values or []:
        items += [x.strip() for x in str(v).split(",") if x.strip()]
    return items


def _ints(values: Optional[List[str]], option: str, least: int) -> List[int]:
    """``2 3``, ``2,3`` and ranges ``2-4`` as a list of integers ≥ ``least``."""
    out_: List[int] = []
    for item in _split(values):
        lo, sep, hi = item.partition("-")
        try:
            if max(len(lo), len(hi)) > MAX_INT_DIGITS:
                raise ValueError(item)
            a, b = int(lo), int(hi) if sep else int(lo)
        except ValueError:
            raise InputError(f"must be integers of at most {MAX_INT_DIGITS} digits (a list such "
                             f"as '2 3 4' or '2,3' or a range '2-4')", key=option,
                             value=short(item, SHOWN)) from None
        if b < a:
            raise InputError("a range must not decrease", key=option, value=item)
        for x in range(a, b + 1):
            if x < least:
                raise InputError(f"must be at least {least}", key=option, value=x)
            out_.append(x)
    return out_


@app.command(cls=_ListOptions)
def bench(
    family: Optional[List[str]] = typer.Option(
        None, "--family", metavar="F", show_default="homes, grids, random",
        help="Problem family (homes, grids, corridors, random); repeat it or give several."),
    sizes: Optional[List[str]] = typer.Option(
        None, "--sizes", metavar="N...",
        show_default="homes/grids/corridors 2-4, random 4,6,8",
        help="Sizes, e.g. '--sizes 2 3 4', '2,3' or '2-4'."),
    seeds: Optional[List[str]] = typer.Option(None, "--seeds", metavar="S...",
                                              show_default="0", help="Generator seeds."),
    task: str = typer.Option(
        "divulged", "--task", metavar="T",
        help="divulged: find-divulged for the family's plan; pair: find-pair and its "
             "baselines, the plan dropped."),
    divulge: Optional[str] = typer.Option(
        None, "--divulge", metavar="MODE", show_default="cover",
        help="With --task pair: cover, plan or decoy (as for find-pair)."),
    encodings: Optional[List[str]] = typer.Option(
        None, "--encodings", metavar="E,...",
        show_default="sat, cpsat, ilp, baseline; for pair: sat, cpsat, baseline-policy, "
                     "baseline-enumerate",
        help="Comma-separated: sat, cpsat, ilp, baseline, portfolio (the default race of "
             "find-divulged --portfolio); for --task pair: sat, cpsat, baseline-policy, "
             "baseline-enumerate."),
    solvers: Optional[List[str]] = typer.Option(
        None, "--solvers", metavar="NAME,...", show_default="glucose4",
        help="python-sat solvers for the sat encoding, one run each."),
    observer_encodings: Optional[List[str]] = typer.Option(
        None, "--observer-encodings", metavar="O,...", show_default="find-divulged's default",
        help="Comma-separated: exact, cegar; the perfect observer's size search in sat and "
             "cpsat, one run each."),
    timeout: Optional[float] = typer.Option(
        None, "--timeout", metavar="S", parser=_seconds, show_default="60",
        help="Seconds per run (> 0); a run is killed a grace period later."),
    repeat: Optional[int] = typer.Option(None, "--repeat", metavar="R", show_default="1",
                                         parser=lambda s: _number(s, "--repeat", int, 1),
                                         help="Repetitions of every run."),
    jobs: Optional[int] = typer.Option(None, "--jobs", "-j", metavar="N", show_default="1",
                                       parser=lambda s: _number(s, "--jobs", int, 1),
                                       help="Runs at once, each in its own process."),
    out_dir: str = typer.Option("bench-out", "--out", "-o", metavar="DIR",
                                help="Directory for results.csv, results.md and "
                                     "time-<family>.png."),
    scheduler: Optional[str] = typer.Option(None, "--scheduler", metavar="ADDRESS",
                                            show_default="none: run locally",
                                            help="Run on this Dask scheduler (tcp://host:port) "
                                                 "instead of locally."),
    quick: bool = typer.Option(False, "--quick",
                               help="A small preset (homes 2-3, grids 2-3, random 4-6; all "
                                    "encodings; 10 s; 2 jobs); options given override it."),
    json_out: bool = JsonOpt,
) -> None:
    """Benchmark find-divulged (or, with --task pair, find-pair against its
    solver-free baselines): each instance × encoding × solver × observer
    encoding × repetition in its own process, under a time limit.

    Writes DIR/results.csv (one row per run: status, n, wall and CPU seconds,
    their split into model building, any-size decision and size search, peak
    memory, variables, constraints, ...), DIR/results.md (one row per
    instance, one column per configuration) and DIR/time-<family>.png; a progress
    bar goes to stderr.  Exit 0 when the sweep ran, even if some runs timed
    out or failed (see the status column).
    """
    with _guard():
        _writable_folder(out_dir, "--out")
        import synth.bench.runner as bench_mod
        if divulge is not None and task != "pair":
            raise InputError("only with --task pair", key="--divulge", value=divulge)
        preset = dict(bench_mod.QUICK) if quick else {}
        if task == "pair":
            preset["encodings"] = bench_mod.PAIR_ENCODINGS
        fams = _split(family) or list(preset.get("families", ("homes", "grids", "random")))
        size_list = _ints(sizes, "--sizes", 1)
        size_arg = size_list or dict(preset.get("sizes", bench_mod.DEFAULT_SIZES))
        encs = _split(encodings) or list(preset.get(
            "encodings", bench_mod.PAIR_ENCODINGS if task == "pair" else bench_mod.DEFAULT_ENCODINGS))
        rows = bench_mod.run_sweep(
            fams, size_arg, encs, solvers=_split(solvers) or None,
            timeout=timeout if timeout is not None else preset.get("timeout", 60.0),
            repeat=repeat or 1, jobs=jobs or preset.get("jobs", 1), out_dir=out_dir,
            scheduler=scheduler, seeds=_ints(seeds, "--seeds", 0) or [0],
            progress=True, task=task, mode=divulge or "cover",
            observer_encodings=_split(observer_encodings) or None)
        files = [str(Path(out_dir) / "results.csv"), str(Path(out_dir) / "results.md")]
        files += sorted(str(p) for p in Path(out_dir).glob("time-*.png")
                        if p.stem[len("time-"):] in set(fams))
        if json_out:
            _emit_json({"out": out_dir, "files": files, "runs": rows})
        else:
            _bench_human(rows, files)
    raise typer.Exit(EXIT_OK)


def _bench_human(rows, files: List[str]) -> None:
    t = _titled(f"Benchmark ({len(rows)} runs)")
    pair = any("plan_states" in r for r in rows)
    columns = ("instance", "encoding", "status", "n") + (("P",) if pair else ()) + \
        ("seconds", "CPU s", "MiB")
    for c in columns:
        t.add_column(c, justify="left" if c in ("instance", "encoding", "status") else "right")

    def fmt(v, f: str) -> str:
        return "" if v is None else f.format(v)

    for r in rows:
        extra = [x for x in (r["solver"], r.get("observer_encoding")) if x]
        enc = r["encoding"] + (f" ({', '.join(extra)})" if extra else "")
        status = "killed" if r.get("killed") else str(r["status"])
        t.add_row(_t(r["instance"]), _t(enc), _t(status[:60]), _t(fmt(r["states"], "{}")),
                  *([_t(fmt(r["plan_states"], "{}"))] if pair else []),
                  _t(fmt(r["wall_seconds"], "{:.2f}")), _t(fmt(r["cpu_seconds"], "{:.2f}")),
                  _t(fmt(None if r["max_rss_kib"] is None else r["max_rss_kib"] / 1024,
                         "{:.0f}")))
    out.print(t)
    errors = sum(str(r["status"]).startswith("error") for r in rows)
    if errors:
        _say(f"{errors} run(s) failed; see the status and message columns of results.csv",
             "yellow")
    for f in files:
        _say(f"wrote {f}")


@app.command(cls=_ListOptions)
def generate(
    family: str = typer.Argument(..., metavar="FAMILY",
                                 help="homes, grids, corridors, random or feasible (random "
                                      "problems that have a D)."),
    size: List[str] = typer.Option(..., "--size", metavar="N",
                                   help="A size; repeat it (or give several) for more."),
    seed: Optional[List[str]] = typer.Option(None, "--seed", metavar="S", show_default="0",
                                             help="A generator seed; repeatable."),
    output: str = typer.Option(..., "-o", "--output", metavar="DIR",
                               help="Write DIR/FAMILY-SIZE-SEED/{problem,world,plan}.json."),
    json_out: bool = JsonOpt,
) -> None:
    """Write problems of a family as problem files (docs/MODEL.md §5), one directory per
    (size, seed).

    Exit 0; 2 on an unknown family or a size the family does not have.
    """
    with _guard():
        _writable_folder(output, "--output")
        import synth.bench.families as families
        if family not in families.FAMILIES:
            raise InputError(f"unknown family; choose from {', '.join(sorted(families.FAMILIES))}",
                             key="FAMILY", value=family)
        sizes_ = _ints(size, "--size", 1)
        seeds_ = _ints(seed, "--seed", 0) or [0]
        try:
            paths = families.generate(family, sizes_, seeds_, output)
        except ValueError as e:
            raise InputError(f"cannot generate this {family} problem: {e}", key="--size") from None
        except OSError as e:
            raise InputError(f"cannot write the problems: {e.strerror or e}",
                             file=output) from None
        if json_out:
            _emit_json({"family": family, "problems": [str(p) for p in paths]})
        else:
            for p in paths:
                _say(f"wrote {p}")
    raise typer.Exit(EXIT_OK)


@app.command("import-pddl")
def import_pddl(
    domain: str = typer.Argument(..., metavar="DOMAIN", help="PDDL domain file (STRIPS/ADL, "
                                 "oneof effects allowed)."),
    problem: str = typer.Argument(..., metavar="PROBLEM", help="PDDL problem file."),
    output: str = typer.Option(..., "-o", "--output", metavar="DIR",
                               help="Write DIR/problem.json, DIR/world.json and DIR/states.json "
                                    "(DIR is created if missing; the files are replaced)."),
    observations: Optional[str] = typer.Option(
        None, "--observations", metavar="FILE", show_default="none: observe the outcome",
        help='Sensor file (JSON): {"reveals": PATTERNS, "actions": {SCHEMA: PATTERNS}}, '
             'PATTERNS a list of globs over predicate names (at) and group names (at_*): '
             'every action reveals the atoms "reveals" matches, an action of SCHEMA also '
             'those of its list; an observation is then the revealed atoms true in the '
             'successor.  Without it, an observation is the outcome itself: the atoms '
             'added and deleted.'),
    max_states: int = typer.Option(100_000, "--max-states", metavar="N",
                                   parser=lambda s: _number(s, "--max-states", int, 1),
                                   help="Refuse problems with more than N reachable states "
                                        "(exit 2); it also bounds the outcomes of one action."),
    json_out: bool = JsonOpt,
) -> None:
    """Import a PDDL domain and problem (FOND: oneof effects) as a synth problem (MODEL §1–§2).

    Grounds the actions and explores the states reachable from the initial
    state.  Each state is an act vertex s<i> (s0 the initial state); each
    ground action applicable there, an event like move(hall,kitchen), leads
    to an obs vertex s<i>.<action>; each outcome of its oneof (one for a
    deterministic action) is an observation edge to the successor state.
    The goal vertices are the states satisfying the PDDL goal.  Each fluent
    ground atom is a group named like at_r_kitchen for (at r kitchen)
    ('_' inside a name is doubled, '-' becomes '.'), holding the act
    vertices where it is true and the obs vertices after them, so
    stipulations can name it: only(at_r_kitchen).  states.json lists each
    state's true atoms.  The problem has no plan: add stipulations,
    disclosure and observer to problem.json, then run synth closure or synth
    check --divulged closure|world.  Exit 0; 2 on bad PDDL (file, place and value named), an
    unsupported feature (named), a bad sensor file, a sensor file under which
    two outcomes look alike but differ, or more than N states.
    """
    with _guard():
        from synth.files.pddl import import_pddl as import_pddl_, write_imported
        imported = import_pddl_(domain, problem, observations=observations,
                                max_states=max_states)
        path = write_imported(imported, output)
        summary = imported.summary()
        if json_out:
            _emit_json({"output": str(path), **summary})
        else:
            _say(f"wrote {path}: {summary['domain']}/{summary['problem']} with "
                 f"{summary['states']} states, {summary['vertices']} vertices, "
                 f"{summary['edges']} edges, {summary['goal']} goal states, "
                 f"{summary['groups']} groups")
            if not imported.goal:
                err.print(Text("no reachable state satisfies the goal", style="yellow"))
    raise typer.Exit(EXIT_OK)


def _version(value: bool) -> None:
    if value:
        from synth import __version__
        typer.echo(f"synth {__version__}")
        raise typer.Exit(EXIT_OK)


@app.callback()
def _root(version: bool = typer.Option(False, "--version", callback=_version, is_eager=True,
                                       help="Print the version and exit."),
          debug: bool = typer.Option(False, "--debug",
                                     help=f"On an internal error (exit {EXIT_INTERNAL}), print the "
                                          f"traceback too (or set {DEBUG_VARIABLE}=1).")) -> None:
    """synth: which plan should a robot divulge so that an observer's inferences obey
    privacy stipulations?  See docs/MODEL.md and README.md."""


def main() -> None:
    """Entry point of the ``synth`` console script."""
    from synth.files.io import tune_collector
    tune_collector()
    app(prog_name="synth")


if __name__ == "__main__":  # pragma: no cover
    main()
