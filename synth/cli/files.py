"""Commands that write files for people: ``render`` (a picture of a p-graph),
``report`` (an HTML page, MODEL §3, §4) and ``import-pddl`` (a problem from a
PDDL domain and problem, MODEL §1–§2).

Deferred imports: :mod:`synth.files.report` (hashlib, html, the notebook
display: about 10 ms) and :mod:`synth.files.pddl` (its grounding and sensor
modules: about 10–15 ms) are imported by ``report`` and ``import-pddl`` when
they run, not by every ``synth`` command.
"""

import time
from enum import Enum
from pathlib import Path
from typing import List, Optional

import typer
from rich.text import Text

import synth.files.io as io
from synth.cli.common import (EXIT_OK, EXIT_UNKNOWN, JSON_OPTION, SOLUTION_OPTION, Encoding,
                              emit_json, flag, guard,
                              load_problem, max_states_option, need_file, picture,
                              solver_option, timeout_option)
from synth.cli.output import err, progress, say, summary
from synth.deadline import Deadline
from synth.errors import InputError, Timeout
from synth.files.render import render as draw

__all__ = ["render", "report", "import_pddl", "examples"]


class GraphPart(str, Enum):
    world = "world"
    plan = "plan"


def _load_any_graph(path: str, part: Optional[str] = None):
    """A p-graph, a filter when ``vertices`` is a list, or a problem's world or plan
    (``part``, default the plan) when the file is a problem (MODEL §5)."""
    obj = io.read_json(need_file(path, "p-graph file"))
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
    json_out: bool = JSON_OPTION,
) -> None:
    """Draw a p-graph: squares for act vertices, circles for obs vertices (ellipses for a
    filter), an arrow into each initial vertex; for a problem file, its plan (or, with
    --part world, its world).  Exit 0; 2 on bad input."""
    with guard():
        picture(output, "--output")
        G = _load_any_graph(file, None if part is None else part.value)
        draw(G, output, title=title)
        if json_out:
            emit_json({"output": output, "format": Path(output).suffix.lower().lstrip("."),
                       "vertices": len(G.vertices), "edges": len(G.edges)})
        else:
            say(f"drew {output}: {summary(G)}")
    raise typer.Exit(EXIT_OK)


_R_PROBLEM = typer.Argument(..., metavar="PROBLEM", help="Problem file (JSON, MODEL §5).")
_R_OUTPUT = typer.Option(..., "-o", "--output", metavar="FILE.html",
                         help="The HTML page to write (its folder must exist).")
_R_DIVULGED = typer.Option(
    None, "--divulged", "-d", metavar="plan|closure|world|FILE", show_default="plan",
    help="The divulged plan D to check, as for 'synth check'; repeat it to divulge the "
         "union.")
_R_FIND = flag("--find", "Also run find-divulged and report its answer and the D it finds.")
_R_TIMEOUT = timeout_option("With --find: give up after S seconds.")
_R_ENCODING = typer.Option(None, "--encoding", case_sensitive=False, show_default="sat",
                           help="With --find: sat, cpsat or ilp.")
_R_MAX_STATES = max_states_option(show_default="none: any size",
                                  help="With --find: at most N vertices in D.")
_R_SOLVER = solver_option("With --find: the python-sat solver for sat (NAME+NAME: a "
                          "race, as in find-divulged).")
_R_PLAUSIBLE = flag("--plausible", "With --find: require L(D) ∩ L(W) ⊆ L(P*).")
_R_ALLOW_EQUAL = flag("--allow-equal", "With --find: allow L(D) ∩ L(W) = L(P) ∩ L(W).")


def report(
    problem: str = _R_PROBLEM,
    output: str = _R_OUTPUT,
    divulged: Optional[List[str]] = _R_DIVULGED,
    find: bool = _R_FIND,
    timeout: Optional[float] = _R_TIMEOUT,
    encoding: Optional[Encoding] = _R_ENCODING,
    max_states: Optional[int] = _R_MAX_STATES,
    solver: Optional[str] = _R_SOLVER,
    plausible: bool = _R_PLAUSIBLE,
    allow_equal: bool = _R_ALLOW_EQUAL,
    solution: Optional[str] = SOLUTION_OPTION,
    json_out: bool = JSON_OPTION,
) -> None:
    """Write an HTML report: pictures of W, P and D (violating estimates coloured on W),
    the estimates, the violations with streams and executions and, with --find, the
    find-divulged answer (MODEL §3, §4).

    One self-contained page (inline SVG and CSS, no scripts, no network).  Without
    Graphviz the page says the pictures are missing and keeps every table.  Exit 0
    when the page is written, whatever the stipulations; 2 on bad input.
    """
    with guard():
        import synth.files.report as report_mod     # deferred: see the module docstring
        report_mod.check_output(output)
        options = {k: v for k, v in (("timeout", timeout), ("max_states", max_states),
                                     ("solver", solver), ("plausible", plausible or None),
                                     ("allow_equal", allow_equal or None),
                                     ("encoding", encoding and encoding.value)) if v is not None}
        if options and not find:
            raise InputError("is a find-divulged option; add --find",
                             key="--" + sorted(options)[0].replace("_", "-"))
        prob = load_problem(problem, solution=solution)
        rep = report_mod.build_report(
            prob, divulged or ["plan"], find=find,
            find_options={**options, "progress": progress} if find else None,
            base_dir=Path(problem).parent, source=problem)
        report_mod.write_report(rep.html, output)
        found = None if rep.answer is None else rep.answer.status
        if json_out:
            emit_json({"output": output, "ok": rep.check.ok,
                       "violations": len(rep.check.violations), "find": found})
        else:
            say(f"wrote {output}: {'holds' if rep.check.ok else 'violated'}"
                + ("" if found is None else f"; find-divulged: {found}"))
    raise typer.Exit(EXIT_OK)


_I_OUTPUT = typer.Option(..., "-o", "--output", metavar="DIR",
                         help="Write DIR/problem.json, DIR/world.json and DIR/states.json "
                              "(DIR is created if missing; the files are replaced).")
_I_OBSERVATIONS = typer.Option(
    None, "--observations", metavar="FILE", show_default="none: observe the outcome",
    help='Sensor file (JSON): {"reveals": PATTERNS, "actions": {SCHEMA: PATTERNS}}, '
         'PATTERNS a list of globs over predicate names (at) and group names (at_*): '
         'every action reveals the atoms "reveals" matches, an action of SCHEMA also '
         'those of its list; an observation is then the revealed atoms true in the '
         'successor.  Without it, an observation is the outcome itself: the atoms '
         'added and deleted.')
_I_MAX_STATES = max_states_option(default=100_000,
                                  help="Refuse problems with more than N reachable states "
                                       "(exit 2); it also bounds the outcomes of one action.")
_I_TIMEOUT = timeout_option("Give up after S seconds (exit 3, unknown); nothing is written then.")
_I_PRIVATE = typer.Option(
    None, "--private", metavar="GLOB", show_default="none",
    help="Add the stipulation not only(G) for each fluent atom G the glob matches "
         "(predicate names like at, group names like at_*): the observer must never be "
         "sure of it.  Atoms true in the initial state are left out (the observer knows "
         "the start).  Repeat it for more patterns.")
_I_DISCLOSE_SCHEMA = flag("--disclose-schema",
                          "Disclose each ground action as its schema: move(hall,kitchen) as move.")


def import_pddl(
    domain: str = typer.Argument(..., metavar="DOMAIN", help="PDDL domain file (STRIPS/ADL, "
                                 "oneof effects allowed)."),
    problem: str = typer.Argument(..., metavar="PROBLEM", help="PDDL problem file."),
    output: str = _I_OUTPUT,
    observations: Optional[str] = _I_OBSERVATIONS,
    max_states: int = _I_MAX_STATES,
    timeout: Optional[float] = _I_TIMEOUT,
    private: Optional[List[str]] = _I_PRIVATE,
    disclose_schema: bool = _I_DISCLOSE_SCHEMA,
    json_out: bool = JSON_OPTION,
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
    disclosure and observer to problem.json (--private and --disclose-schema
    write some), then run synth closure or synth check --divulged
    closure|world (--solution strong-cyclic for FOND models built for
    strong-cyclic plans).  Progress goes to stderr about once a second once
    the import has run a second.  Exit 0; 2 on bad PDDL (file, place and value named), an
    unsupported feature (named), a bad sensor file, a sensor file under which
    two outcomes look alike but differ, or more than N states; 3 when
    --timeout passes (nothing is written).
    """
    with guard():
        import synth.files.pddl as pddl                  # deferred: see the module docstring
        started = time.monotonic()
        deadline = Deadline(None if timeout is None else started + timeout)
        try:
            imported = pddl.import_pddl(domain, problem, observations=observations,
                                        max_states=max_states, deadline=deadline,
                                        progress=_import_progress)
            for old, new in imported.renamed.items():
                progress(f"renamed {old!r} to {new!r} in the PDDL files: the PDDL parser "
                         f"refuses it as a keyword")
            if time.monotonic() - started > 1:
                counts = imported.summary()
                progress(f"writing {counts['vertices']} vertices and {counts['edges']} edges "
                         f"to {output}")
            stips, skipped = pddl.private_stipulations(imported, private or ())
            if skipped:
                progress(f"--private: left out {', '.join(skipped)}: true in the initial "
                         f"state, which the observer knows")
            path = pddl.write_imported(imported, output, deadline=deadline, stipulations=stips,
                                       disclosure=(pddl.schema_disclosure(imported)
                                                   if disclose_schema else None))
        except Timeout as late:
            if json_out:
                emit_json({"status": "unknown", "output": None, "message": str(late)})
            else:
                say(f"unknown: {late}; nothing written", "bold yellow")
            raise typer.Exit(EXIT_UNKNOWN) from None
        counts = imported.summary()
        if json_out:
            emit_json({"output": str(path), **counts})
        else:
            say(f"wrote {path}: {counts['domain']}/{counts['problem']} with "
                f"{counts['states']} states, {counts['vertices']} vertices, "
                f"{counts['edges']} edges, {counts['goal']} goal states, "
                f"{counts['groups']} groups")
            if not imported.goal:
                err.print(Text("no reachable state satisfies the goal", style="yellow"))
    raise typer.Exit(EXIT_OK)


def _import_progress(done: int, found: int, seconds: float) -> None:
    """import-pddl's live progress (about once a second, only once it has run a second)."""
    progress(f"exploring: {done} states expanded, {found} found, {seconds:.0f} s "
             f"({done / max(seconds, 1e-9):.0f} states/s)")


def examples(
    copy: Optional[str] = typer.Option(None, "--copy", metavar="DIR", show_default="print",
                                       help="Copy the examples into DIR (which must not "
                                            "exist yet) instead of printing where they are."),
    json_out: bool = JSON_OPTION,
) -> None:
    """Print the directory of the shipped examples (wheelchair/, pddl/: README.md and
    MODEL §7), or copy them out with --copy DIR.  Exit 0; 2 when DIR exists or its
    folder does not."""
    with guard():
        where = io.copy_examples(copy) if copy is not None else io.EXAMPLES
        if json_out:
            emit_json({"examples": str(where)})
        else:
            typer.echo(str(where) if copy is None else f"copied the examples to {where}")
    raise typer.Exit(EXIT_OK)
