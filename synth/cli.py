"""The ``synth`` command line (MODEL §6): a thin layer over the library.

Each command parses its arguments, calls one library function and formats
the answer: human output with rich on stdout, progress on stderr, or, with
``--json``, exactly one JSON object on stdout.  Exit codes are part of the
contract: ``check`` 0 holds / 1 violated, ``solves`` 0 yes / 1 no,
``find-divulged`` 0 found / 1 none / 3 unknown, the others 0; bad input or
usage is always 2 with a one-paragraph message on stderr and no traceback.
"""

import json
import re
import sys
from contextlib import contextmanager
from enum import Enum
from pathlib import Path
from typing import Any, Iterable, Iterator, List, Optional

import typer
from rich.console import Console
from rich.table import Table
from rich.text import Text
from typer.core import TyperCommand

from synth.errors import InputError, SynthError, VerificationError
from synth.model.pgraph import Filter, PGraph

__all__ = ["app", "main"]

EXIT_OK, EXIT_NO, EXIT_USAGE, EXIT_UNKNOWN = 0, 1, 2, 3

app = typer.Typer(
    name="synth",
    help=("Which plan should a robot divulge so that what an observer infers obeys "
          "privacy stipulations?  P-graphs, plan closure, observer estimates and the "
          "synthesis of a divulged plan (see docs/MODEL.md and README.md)."),
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
    context_settings={"help_option_names": ["-h", "--help"]},
)

out = Console(highlight=False, soft_wrap=False)
err = Console(stderr=True, highlight=False)

JsonOpt = typer.Option(False, "--json", help="Print exactly one JSON object on stdout instead "
                                           "of the human report.")


class Encoding(str, Enum):
    sat = "sat"
    cpsat = "cpsat"
    ilp = "ilp"


class ObserverEncoding(str, Enum):
    exact = "exact"
    cegar = "cegar"


def _default_observer_encoding() -> "ObserverEncoding":
    from synth.synthesis.divulged import DEFAULT_OBSERVER_ENCODING
    return ObserverEncoding(DEFAULT_OBSERVER_ENCODING)


_DEFAULT_OBSERVER_ENCODING = _default_observer_encoding()


# --------------------------------------------------------------------------- helpers

@contextmanager
def _guard() -> Iterator[None]:
    """Bad input → message on stderr and exit 2, never a traceback."""
    try:
        yield
    except typer.Exit:
        raise
    except VerificationError as e:
        _fail(f"internal error (a bug in synth, please report it): {e}")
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
    except json.JSONDecodeError as e:
        _fail(f"not valid JSON: {e}")
    except OSError as e:
        _fail(f"{e.filename or ''}: {e.strerror or e}".lstrip(": "))


def _fail(message: str) -> None:
    sys.stderr.write(f"synth: error: {message}\n")
    sys.stderr.flush()
    raise typer.Exit(EXIT_USAGE)


def _need_file(path: str, what: str = "file") -> str:
    p = Path(path)
    if not p.exists():
        raise InputError(f"no such {what}", file=path)
    if p.is_dir():
        raise InputError(f"is a directory, not a {what}", file=path)
    return path


def _number(text: str, option: str, kind: type, least: float):
    """``text`` as an int or float ≥ ``least``; a usage error (exit 2) naming it otherwise."""
    try:
        value = kind(text)
    except (TypeError, ValueError):
        noun = "an integer" if kind is int else "a number"
        raise typer.BadParameter(f"must be {noun}, got {text!r}") from None
    if value < least:
        raise typer.BadParameter(f"must be at least {least}, got {text!r}")
    return value


def _emit_json(obj: Any) -> None:
    sys.stdout.write(json.dumps(_plain(obj), indent=2, ensure_ascii=False) + "\n")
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
    return Text(str(s))


def _say(text: str, style: Optional[str] = None) -> None:
    out.print(Text(text, style=style or ""), soft_wrap=True)


def _titled(title: str) -> Table:
    """A table whose title is printed on its own line first (never squeezed)."""
    out.print()
    _say(title, "bold")
    return Table()


def _progress(message: str) -> None:
    err.print(Text(str(message), style="dim"))


def _write_graph(G, path: str) -> None:
    import synth.files.io as io
    try:
        io.save_pgraph(G, path)
    except OSError as e:            # name the user's path, not a temporary file
        raise InputError(f"cannot write the file: {e.strerror or e}", file=path) from None


def _summary(G) -> str:
    return f"{len(G.vertices)} vertices, {len(G.edges)} edges"


def _load_problem(path: str):
    import synth.files.io as io
    return io.load_problem(_need_file(path, "problem file"))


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

@app.command()
def check(
    problem: str = typer.Argument(..., metavar="PROBLEM", help="Problem file (JSON, MODEL §5)."),
    divulged: Optional[List[str]] = typer.Option(
        None, "--divulged", "-d", metavar="plan|closure|world|FILE",
        help="The divulged plan D: 'plan' (D = P, the default), 'closure' (D = P*), 'world' "
             "(D = W) or a p-graph file (relative to the current directory, else to the "
             "problem file's).  Repeat it to divulge the union."),
    json_out: bool = JsonOpt,
) -> None:
    """Check the stipulations against what the observer infers from D (MODEL §3).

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
        D = observers.divulged_from_spec(prob, specs, base)
        result = observers.check(prob, D)
        if json_out:
            _emit_json(_check_json(result))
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
    for i, s in enumerate(result.observer_states):
        table.add_row(_t(i), _t(_word(s.stream)), _t(_estimate(s.estimate)),
                      _t("yes" if s.checked else "no"))
    out.print(table)
    if result.violations:
        vt = _titled("Violations")
        vt.add_column("stipulation")
        vt.add_column("stream")
        vt.add_column("estimate")
        vt.add_column("e.g. execution")
        for v in result.violations:
            ex = _word(v.executions[0]) if v.executions else "—"
            vt.add_row(_t(v.stipulation.text), _t(_word(v.stream)), _t(_estimate(v.estimate)),
                       _t(ex))
        out.print(vt)
    if result.outside is not None:
        _say(f"some executions leave the observer's filter (outside the model), e.g. "
             f"{_word(result.outside)}", "yellow")
    if result.ok:
        _say("holds: every stipulation holds on every checked estimate", "bold green")
    else:
        _say(f"violated: {len(result.violations)} violation(s)", "bold red")


@app.command()
def closure(
    problem: str = typer.Argument(..., metavar="PROBLEM", help="Problem file (JSON, MODEL §5)."),
    output: Optional[str] = typer.Option(None, "-o", "--output", metavar="FILE",
                                         help="Write P* to FILE as a p-graph."),
    json_out: bool = JsonOpt,
) -> None:
    """Compute the plan closure P* of the world and goal, with a policy π (MODEL §2).

    P* is the sub-graph of W on the vertices from which the goal can be forced;
    π picks, at each green act vertex, an action leading to green.  Exit 0.
    """
    with _guard():
        prob = _load_problem(problem)
        import synth.model.closure as closure_mod
        c = closure_mod.closure(prob.world, prob.goal)
        if output and c.graph is not None:
            _write_graph(c.graph, output)
        names = _names(prob.world)
        policy = {names.get(v, _show(v)): a for v, a in
                  sorted(c.policy.items(), key=lambda kv: names.get(kv[0], _show(kv[0])))}
        if json_out:
            _emit_json({"closure": None if c.graph is None else _graph_json(c.graph),
                        "policy": policy, "solvable": c.solvable})
        else:
            if c.solvable and c.graph is not None:
                _say(f"solvable: P* has {_summary(c.graph)}", "bold green")
            else:
                _say("not solvable: the start is not green, P* is empty", "bold red")
            if policy:
                t = _titled("Policy π (green act vertex → action)")
                t.add_column("vertex")
                t.add_column("action")
                for v, a in policy.items():
                    t.add_row(_t(v), _t(a))
                out.print(t)
            if output:
                if c.graph is not None:
                    _say(f"wrote {output}")
                else:
                    err.print(Text(f"nothing written to {output}: P* is empty"))
    raise typer.Exit(EXIT_OK)


@app.command()
def solves(
    problem: str = typer.Argument(..., metavar="PROBLEM", help="Problem file (JSON, MODEL §5)."),
    json_out: bool = JsonOpt,
) -> None:
    """Does the plan P solve (W, V_goal)?  Gives a witness execution if not (MODEL §2).

    Exit 0 if it does, 1 if it does not.
    """
    with _guard():
        prob = _load_problem(problem)
        import synth.model.solves as solves_mod
        s = solves_mod.solves(prob.world, prob.goal, prob.plan, prob.terminal)
        state = getattr(s, "state", None)
        if json_out:
            _emit_json({"ok": s.ok, "reason": s.reason,
                        "witness": None if s.witness is None else list(s.witness),
                        "state": None if state is None else _plain(state)})
        elif s.ok:
            _say("yes: the plan solves the problem", "bold green")
        else:
            _say(f"no: {s.reason}", "bold red")
            _say(f"witness execution: {_word(s.witness)}")
            if state is not None:
                _say(f"joint state: {_show(state)}")
    raise typer.Exit(EXIT_OK if s.ok else EXIT_NO)


@app.command("find-divulged")
def find_divulged(
    problem: str = typer.Argument(..., metavar="PROBLEM", help="Problem file (JSON, MODEL §5)."),
    output: Optional[str] = typer.Option(None, "-o", "--output", metavar="FILE",
                                         help="Write the divulged plan D to FILE."),
    max_states: Optional[int] = typer.Option(None, "--max-states", metavar="N",
                                             parser=lambda s: _number(s, "--max-states", int, 1),
                                             help="Allow at most N vertices in D (N ≥ 1)."),
    encoding: Encoding = typer.Option(Encoding.sat, "--encoding", case_sensitive=False,
                                      help="Encoding of the search: sat (python-sat), cpsat (OR-Tools CP-SAT) or ilp (OR-Tools MIP, SCIP)."),
    solver: Optional[str] = typer.Option(None, "--solver", metavar="NAME",
                                         help="SAT solver (a python-sat name, e.g. cadical195) "
                                              "for --encoding sat."),
    timeout: Optional[float] = typer.Option(None, "--timeout", metavar="S",
                                            parser=lambda s: _number(s, "--timeout", float, 0),
                                            help="Give up after S seconds (answer 'unknown')."),
    plausible: bool = typer.Option(False, "--plausible",
                                   help="Require L(D) ∩ L(W) ⊆ L(P*): D only reveals "
                                        "goal-directed behaviour."),
    allow_equal: bool = typer.Option(False, "--allow-equal",
                                     help="Allow L(D) ∩ L(W) = L(P) ∩ L(W) (no strict "
                                          "dilution)."),
    observer_encoding: ObserverEncoding = typer.Option(
        _DEFAULT_OBSERVER_ENCODING, "--observer-encoding", case_sensitive=False,
        help="Perfect observer, size search: 'exact' models the observer's knowledge in the "
             "solver (symbolic observer states per class of streams; sat and cpsat); "
             "'cegar' refines the model with the streams of each rejected candidate "
             "(always for ilp)."),
    node_budget: Optional[int] = typer.Option(
        None, "--node-budget", metavar="N", parser=lambda s: _number(s, "--node-budget", int, 1),
        help="Perfect observer: knowledge nodes the any-size decision may explore (default "
             "200000); past it the size search goes on alone and may end 'unknown'."),
    certify: bool = typer.Option(
        False, "--certify",
        help="sat only: re-solve every unsat step the answer rests on with a proof-logging "
             "solver and check its DRAT proof in-process (dratify); the answer says "
             "whether it is certified."),
    dimacs_dir: Optional[str] = typer.Option(
        None, "--dimacs", metavar="DIR",
        help="sat only: write every SAT call to DIR as a DIMACS file (comment header: the "
             "size asked, what sat and unsat mean; the assumptions as unit clauses)."),
    portfolio: bool = typer.Option(
        False, "--portfolio",
        help="Race several configurations (sat with CaDiCaL and Glucose, exact and cegar "
             "observer models, cpsat), each in its own process; the first verified answer "
             "wins and the others are stopped (--encoding, --solver, --observer-encoding, "
             "--certify and --dimacs do not apply)."),
    scheduler: Optional[str] = typer.Option(
        None, "--scheduler", metavar="ADDRESS",
        help="With --portfolio: race on this Dask scheduler (tcp://host:port) instead of "
             "local processes."),
    render_to: Optional[str] = typer.Option(None, "--render", metavar="OUT.svg|png|dot",
                                            help="Also draw D to this picture."),
    json_out: bool = JsonOpt,
) -> None:
    """Find a plan D to divulge whose every observer inference obeys the stipulations (MODEL §4).

    D contains every execution of the plan, strictly more inside the world
    (unless --allow-equal), and as few vertices as possible; the answer says
    whether that size is proven minimal.  Existence at any size is decided
    first, so 'none' means no D of any size (within: any), or none with at
    most --max-states vertices.  A found D is re-verified by the section 3
    checker.  Exit 0 found, 1 none (proven), 3 unknown (time limit or budget).
    """
    with _guard():
        if render_to is not None:
            _check_picture_name(render_to)
        prob = _load_problem(problem)
        import synth.synthesis.divulged as synthesis
        if scheduler is not None and not portfolio:
            raise InputError("--scheduler races a portfolio: add --portfolio",
                             key="--scheduler", value=scheduler)
        common = dict(max_states=max_states, timeout=timeout, plausible=plausible,
                      allow_equal=allow_equal, node_budget=node_budget, progress=_progress)
        if portfolio:
            from synth.synthesis.portfolio import find_divulged_portfolio
            result = find_divulged_portfolio(prob, scheduler=scheduler, **common)
        else:
            result = synthesis.find_divulged(prob, encoding=encoding.value, solver=solver,
                                             observer_encoding=observer_encoding.value,
                                             certify=certify, dimacs=dimacs_dir, **common)
        D = result.divulged
        if D is not None and output:
            _write_graph(D, output)
        if D is not None and render_to:
            from synth.files.render import render
            render(D, render_to, title=f"D for {problem}")
        if json_out:
            _emit_json(_result_json(result))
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
        for e in D.edges:
            et.add_row(_t(f"{names[e.source]} ({D.types[e.source]})"),
                       _t(", ".join(sorted(e.labels))),
                       _t(f"{names[e.target]} ({D.types[e.target]})"))
        out.print(et)
        if output:
            _say(f"wrote {output}")
        if render_to:
            _say(f"drew {render_to}")


@app.command()
def sde(
    file: str = typer.Argument(..., metavar="FILE", help="P-graph file."),
    output: Optional[str] = typer.Option(None, "-o", "--output", metavar="FILE",
                                         help="Write the result to FILE (default: print its "
                                              "JSON)."),
    json_out: bool = JsonOpt,
) -> None:
    """The state-determined expansion SDE(G): same language, |V_s| ≤ 1 (MODEL §1).  Exit 0."""
    with _guard():
        import synth.model.ops as ops
        G = ops.sde(_load_pgraph(file))
        _graph_report(G, output, json_out, "SDE")
    raise typer.Exit(EXIT_OK)


@app.command()
def union(
    files: List[str] = typer.Argument(..., metavar="FILE...", help="P-graph files."),
    output: Optional[str] = typer.Option(None, "-o", "--output", metavar="FILE",
                                         help="Write the result to FILE (default: print its "
                                              "JSON)."),
    json_out: bool = JsonOpt,
) -> None:
    """The union G ⊎ H ⊎ ...: L is the union of the languages (MODEL §1).  Exit 0."""
    with _guard():
        import synth.model.ops as ops
        G = ops.union(*[_load_pgraph(f) for f in files])
        _graph_report(G, output, json_out, "union")
    raise typer.Exit(EXIT_OK)


@app.command()
def product(
    a: str = typer.Argument(..., metavar="A", help="First p-graph file."),
    b: str = typer.Argument(..., metavar="B", help="Second p-graph file."),
    output: Optional[str] = typer.Option(None, "-o", "--output", metavar="FILE",
                                         help="Write the result to FILE (default: print its "
                                              "JSON)."),
    json_out: bool = JsonOpt,
) -> None:
    """The product G ⊗ H: L is the intersection of the languages (MODEL §1).  Exit 0."""
    with _guard():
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


def _check_picture_name(path: str) -> None:
    from synth.files.render import FORMATS
    if Path(path).suffix.lower() not in FORMATS:
        raise InputError("unknown picture format; the output must end in .svg, .png or .dot",
                         key="--render/-o", value=path)


def _load_any_graph(path: str):
    """A p-graph, or a filter when ``vertices`` is a list (MODEL §5)."""
    import synth.files.io as io
    _need_file(path, "p-graph file")
    try:
        obj = json.loads(Path(path).read_text(encoding="utf-8"))
    except (ValueError, UnicodeDecodeError):
        obj = None                      # let load_pgraph word the error
    if isinstance(obj, dict) and isinstance(obj.get("vertices"), list):
        return io.load_filter(path)
    return io.load_pgraph(path)


@app.command()
def render(
    file: str = typer.Argument(..., metavar="FILE", help="P-graph or filter file."),
    output: str = typer.Option(..., "-o", "--output", metavar="OUT",
                               help="Picture to write: .svg or .png (needs Graphviz's 'dot') "
                                    "or .dot."),
    title: Optional[str] = typer.Option(None, "--title", help="A title drawn above the graph."),
    json_out: bool = JsonOpt,
) -> None:
    """Draw a p-graph: squares for act vertices, circles for obs vertices (ellipses for a
    filter), an arrow into each initial vertex.  Exit 0."""
    with _guard():
        from synth.files.render import render as draw
        _check_picture_name(output)
        G = _load_any_graph(file)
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
        None, "--divulged", "-d", metavar="plan|closure|world|FILE",
        help="The divulged plan D to check, as for 'synth check' (default: plan); repeat it "
             "to divulge the union."),
    find: bool = typer.Option(False, "--find", help="Also run find-divulged and report its "
                                                    "answer and the D it finds."),
    timeout: Optional[float] = typer.Option(None, "--timeout", metavar="S",
                                            parser=lambda s: _number(s, "--timeout", float, 0),
                                            help="With --find: give up after S seconds."),
    encoding: Optional[Encoding] = typer.Option(None, "--encoding", case_sensitive=False,
                                                help="With --find: sat (default), cpsat or ilp."),
    max_states: Optional[int] = typer.Option(None, "--max-states", metavar="N",
                                             parser=lambda s: _number(s, "--max-states", int, 1),
                                             help="With --find: at most N vertices in D."),
    solver: Optional[str] = typer.Option(None, "--solver", metavar="NAME",
                                         help="With --find: the python-sat solver for sat."),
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


class _ListOptions(TyperCommand):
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
            a, b = int(lo), int(hi) if sep else int(lo)
        except ValueError:
            raise InputError("must be integers (a list such as '2 3 4' or '2,3' or a range "
                             "'2-4')", key=option, value=item) from None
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
        None, "--family", metavar="F", help="Problem family (homes, grids, random); repeat it "
                                            "or give several.  Default: all."),
    sizes: Optional[List[str]] = typer.Option(
        None, "--sizes", metavar="N...", help="Sizes, e.g. '--sizes 2 3 4', '2,3' or '2-4'.  "
                                              "Default per family: homes/grids 2-4, random 4,6,8."),
    seeds: Optional[List[str]] = typer.Option(None, "--seeds", metavar="S...",
                                              help="Generator seeds (default 0)."),
    encodings: Optional[List[str]] = typer.Option(
        None, "--encodings", metavar="E,...", help="Comma-separated: sat, cpsat, ilp, baseline "
                                                   "(default: all four)."),
    solvers: Optional[List[str]] = typer.Option(
        None, "--solvers", metavar="NAME,...", help="python-sat solvers for the sat encoding, "
                                                    "one run each (default cadical195)."),
    timeout: Optional[float] = typer.Option(
        None, "--timeout", metavar="S", parser=lambda s: _number(s, "--timeout", float, 0.001),
        help="Seconds per run (default 60); a run is killed a grace period later."),
    repeat: Optional[int] = typer.Option(None, "--repeat", metavar="R",
                                         parser=lambda s: _number(s, "--repeat", int, 1),
                                         help="Repetitions of every run (default 1)."),
    jobs: Optional[int] = typer.Option(None, "--jobs", "-j", metavar="N",
                                       parser=lambda s: _number(s, "--jobs", int, 1),
                                       help="Runs at once, each in its own process (default 1)."),
    out_dir: str = typer.Option("bench-out", "--out", "-o", metavar="DIR",
                                help="Directory for results.csv, results.md and "
                                     "time-<family>.png."),
    scheduler: Optional[str] = typer.Option(None, "--scheduler", metavar="ADDRESS",
                                            help="Run on this Dask scheduler (tcp://host:port) "
                                                 "instead of locally."),
    quick: bool = typer.Option(False, "--quick",
                               help="A small preset (homes 2-3, grids 2-3, random 4-6; all "
                                    "encodings; 10 s; 2 jobs); options given override it."),
    json_out: bool = JsonOpt,
) -> None:
    """Benchmark find-divulged: each instance × encoding × solver × repetition
    in its own process, under a time limit.

    Writes DIR/results.csv (one row per run: status, n, wall and CPU seconds,
    peak memory, variables, constraints, ...), DIR/results.md (one row per
    instance, one column per encoding) and DIR/time-<family>.png; a progress
    bar goes to stderr.  Exit 0 when the sweep ran, even if some runs timed
    out or failed (see the status column).
    """
    with _guard():
        import synth.bench.runner as bench_mod
        preset = bench_mod.QUICK if quick else {}
        fams = _split(family) or list(preset.get("families", ("homes", "grids", "random")))
        size_list = _ints(sizes, "--sizes", 1)
        size_arg = size_list or dict(preset.get("sizes", bench_mod.DEFAULT_SIZES))
        encs = _split(encodings) or list(preset.get("encodings", bench_mod.BENCH_ENCODINGS))
        rows = bench_mod.run_sweep(
            fams, size_arg, encs, solvers=_split(solvers) or None,
            timeout=timeout if timeout is not None else preset.get("timeout", 60.0),
            repeat=repeat or 1, jobs=jobs or preset.get("jobs", 1), out_dir=out_dir,
            scheduler=scheduler, seeds=_ints(seeds, "--seeds", 0) or [0],
            progress=True)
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
    for c in ("instance", "encoding", "status", "n", "seconds", "CPU s", "MiB"):
        t.add_column(c, justify="right" if c in ("n", "seconds", "CPU s", "MiB") else "left")

    def fmt(v, f: str) -> str:
        return "" if v is None else f.format(v)

    for r in rows:
        enc = r["encoding"] + (f" ({r['solver']})" if r["solver"] else "")
        status = "killed" if r.get("killed") else str(r["status"])
        t.add_row(_t(r["instance"]), _t(enc), _t(status[:60]), _t(fmt(r["states"], "{}")),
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
    family: str = typer.Argument(..., metavar="FAMILY", help="homes, grids or random."),
    size: List[str] = typer.Option(..., "--size", metavar="N",
                                   help="A size; repeat it (or give several) for more."),
    seed: Optional[List[str]] = typer.Option(None, "--seed", metavar="S",
                                             help="A generator seed (default 0); repeatable."),
    output: str = typer.Option(..., "-o", "--output", metavar="DIR",
                               help="Write DIR/FAMILY-SIZE-SEED/{problem,world,plan}.json."),
    json_out: bool = JsonOpt,
) -> None:
    """Write problems of a family as problem files (MODEL §5), one directory per (size, seed).

    Exit 0; 2 on an unknown family or a size the family does not have.
    """
    with _guard():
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


def _version(value: bool) -> None:
    if value:
        from synth import __version__
        typer.echo(f"synth {__version__}")
        raise typer.Exit(EXIT_OK)


@app.callback()
def _root(version: bool = typer.Option(False, "--version", callback=_version, is_eager=True,
                                       help="Print the version and exit.")) -> None:
    """synth: which plan should a robot divulge so that an observer's inferences obey
    privacy stipulations?  See docs/MODEL.md and README.md."""


def main() -> None:
    """Entry point of the ``synth`` console script."""
    app(prog_name="synth")


if __name__ == "__main__":  # pragma: no cover
    main()
