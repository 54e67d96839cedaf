"""Commands that analyse a problem or p-graphs: ``check``, ``closure``, ``solves``
(MODEL §2, §3) and ``sde``, ``union``, ``product``, ``compare`` (MODEL §1).
"""

from pathlib import Path
from typing import List, Optional

import typer

import synth.inference.observers as observers
import synth.model.closure as closure_mod
import synth.model.solves as solves_mod
import synth.model.ops as ops
from synth.cli.common import (EXIT_NO, EXIT_OK, JSON_OPTION, PROBLEM_ARGUMENT, SOLUTION_OPTION,
                              check_divulged,
                              emit_json, graph_json, guard, load_pgraph, load_problem, plain,
                              with_warnings, writable, write_graph)
from synth.cli.output import (add_rows, columns, estimate, out, progress, say, show, summary, t,
                              titled, word)
import synth.files.io as io
from synth.files.io import vertex_names
from synth.text import plural

__all__ = ["check", "closure", "solves", "sde", "union", "product", "compare"]

_CHECK_DIVULGED = typer.Option(
    None, "--divulged", "-d", metavar="plan|closure|world|FILE", show_default="plan",
    help="The divulged plan D: 'plan' (D = P), 'closure' (D = P*), 'world' (D = W) or a "
         "p-graph file (relative to the current directory, else to the problem file's).  "
         "Repeat it to divulge the union.")
_CLOSURE_OUTPUT = typer.Option(None, "-o", "--output", metavar="FILE",
                               show_default="none: P* is not written",
                               help="Write P* to FILE as a p-graph.")
_GRAPH_OUTPUT = typer.Option(None, "-o", "--output", metavar="FILE",
                             show_default="none: print the JSON on stdout",
                             help="Write the result to FILE (a p-graph, docs/MODEL.md §5).")
_A = typer.Argument(..., metavar="A", help="First p-graph file.")
_B = typer.Argument(..., metavar="B", help="Second p-graph file.")

_RELATION_TEXT = {
    "equal": "L(A) = L(B)",
    "subset": "L(A) ⊂ L(B)",
    "superset": "L(B) ⊂ L(A)",
    "incomparable": "neither language includes the other",
}


def check(
    problem: str = PROBLEM_ARGUMENT,
    divulged: Optional[List[str]] = _CHECK_DIVULGED,
    solution: Optional[str] = SOLUTION_OPTION,
    json_out: bool = JSON_OPTION,
) -> None:
    """Check the stipulations against what the observer infers from D (docs/MODEL.md §3).

    Lists every observer state with its estimate and a shortest stream reaching
    it, then each violated stipulation with a witness stream.  Exit 0 if every
    stipulation holds, 1 if one is violated.
    """
    with guard():
        prob = load_problem(problem, solution=solution)
        specs = list(divulged or ["plan"])
        base = Path(problem).parent
        for spec in specs:
            check_divulged(spec, base, ("plan", "closure", "world"))
        if "plan" in specs:
            prob.require_plan("check --divulged plan (the default)")
        D = io.divulged_from_spec(prob, specs, base)
        result = observers.check(prob, D)
        if json_out:
            emit_json(with_warnings(result.to_json(), prob.warnings))
        else:
            _check_human(result, specs)
    raise typer.Exit(EXIT_OK if result.ok else EXIT_NO)


def _check_human(result, specs: List[str]) -> None:
    table = titled(f"Observer estimates (D = {' ⊎ '.join(specs)})")
    table.add_column("#", justify="right")
    columns(table, "stream (shortest)", "estimate", "checked")
    add_rows(table, ((t(i), t(word(s.stream)), t(estimate(s.estimate)),
                      t("yes" if s.checked else "no"))
                     for i, s in enumerate(result.observer_states)),
             total=len(result.observer_states))
    out.print(table)
    if result.violations:
        hindsight = any(v.earlier_stream is not None for v in result.violations)
        vt = columns(titled("Violations"), "stipulation")
        if hindsight:   # later(...): the estimate is of the moment the earlier stream ended
            vt.add_column("earlier stream")
        columns(vt, "stream", "estimate", "e.g. execution")
        add_rows(vt, ((t(v.stipulation.text),
                       *([t(word(v.earlier_stream))] if hindsight else []),
                       t(word(v.stream)), t(estimate(v.estimate)),
                       t(word(v.executions[0]) if v.executions else "—"))
                      for v in result.violations), total=len(result.violations))
        out.print(vt)
    if result.outside is not None:
        say(f"some executions leave the observer's filter (outside the model), e.g. "
            f"{word(result.outside)}", "yellow")
    if result.ok:
        say("holds: every stipulation holds on every checked estimate", "bold green")
    else:
        say(f"violated: {plural(len(result.violations), 'violation')}", "bold red")


def closure(
    problem: str = PROBLEM_ARGUMENT,
    output: Optional[str] = _CLOSURE_OUTPUT,
    solution: Optional[str] = SOLUTION_OPTION,
    json_out: bool = JSON_OPTION,
) -> None:
    """Compute the plan closure P* of the world and goal, with a policy π (docs/MODEL.md §2).

    P* is the sub-graph of W on the vertices from which the goal can be forced;
    π picks, at each green act vertex, an action leading to green.  The plan
    is not needed.  Exit 0.
    """
    with guard():
        writable(output, "--output")
        prob = load_problem(problem, solution=solution)
        c = closure_mod.closure(prob.world, prob.goal, prob.solution)
        if output and c.graph is not None:
            write_graph(c.graph, output)
        policy = _named_policy(prob.world, c.policy)
        if json_out:
            emit_json(with_warnings({
                "closure": None if c.graph is None else graph_json(c.graph),
                "policy": policy, "solvable": c.solvable}, prob.warnings))
        else:
            _closure_human(c, policy, output)
    raise typer.Exit(EXIT_OK)


def _named_policy(world, policy) -> dict:
    """π with the world's vertex names as keys, sorted by name."""
    if all(type(v) is str for v in world.vertices):    # file names: each its own name
        return dict(sorted(policy.items()))
    names = vertex_names(world)
    return {names.get(v, show(v)): a for v, a in
            sorted(policy.items(), key=lambda kv: names.get(kv[0], show(kv[0])))}


def _closure_human(c, policy: dict, output: Optional[str]) -> None:
    if c.solvable and c.graph is not None:
        say(f"solvable: P* has {summary(c.graph)}", "bold green")
    else:
        say("not solvable: the start is not green, P* is empty", "bold red")
    if policy:
        table = columns(titled("Policy π (green act vertex → action)"), "vertex", "action")
        add_rows(table, ((t(v), t(a)) for v, a in policy.items()), total=len(policy))
        out.print(table)
    if output:
        if c.graph is not None:
            say(f"wrote {output}")
        else:
            progress(f"nothing written to {output}: P* is empty")


def solves(
    problem: str = PROBLEM_ARGUMENT,
    solution: Optional[str] = SOLUTION_OPTION,
    json_out: bool = JSON_OPTION,
) -> None:
    """Does the plan P solve (W, V_goal)?  Gives a witness execution if not (docs/MODEL.md §2).

    Exit 0 if it does, 1 if it does not.
    """
    with guard():
        prob = load_problem(problem, solution=solution)
        plan = prob.require_plan("solves")
        s = solves_mod.solves(prob.world, prob.goal, plan, prob.terminal, prob.solution)
        if json_out:
            emit_json(with_warnings({
                "ok": s.ok, "reason": s.reason,
                "witness": None if s.witness is None else list(s.witness),
                "state": None if s.state is None else plain(s.state)}, prob.warnings))
        elif s.ok:
            say("yes: the plan solves the problem", "bold green")
        else:
            say(f"no: {s.reason}", "bold red")
            say(f"witness execution: {word(s.witness)}")
            if s.state is not None:
                say(f"joint state: {show(s.state)}")
    raise typer.Exit(EXIT_OK if s.ok else EXIT_NO)


def _graph_command(output: Optional[str], json_out: bool, what: str, make) -> None:
    """sde / union / product: ``make()`` the p-graph, then write it to ``output`` or print
    its JSON; exit 0."""
    with guard():
        writable(output, "--output")
        G = make()
        if output:
            write_graph(G, output)
            if json_out:
                emit_json({"output": output, "vertices": len(G.vertices),
                           "edges": len(G.edges)})
            else:
                say(f"wrote {output}: {what} with {summary(G)}")
        else:
            emit_json(graph_json(G))
    raise typer.Exit(EXIT_OK)


def sde(
    file: str = typer.Argument(..., metavar="FILE", help="P-graph file."),
    output: Optional[str] = _GRAPH_OUTPUT,
    json_out: bool = JSON_OPTION,
) -> None:
    """The state-determined expansion SDE(G): same language, |V_s| ≤ 1 (docs/MODEL.md
    §1).  Exit 0."""
    _graph_command(output, json_out, "SDE", lambda: ops.sde(load_pgraph(file)))


def union(
    files: List[str] = typer.Argument(..., metavar="FILE...", help="P-graph files."),
    output: Optional[str] = _GRAPH_OUTPUT,
    json_out: bool = JSON_OPTION,
) -> None:
    """The union G ⊎ H ⊎ ...: L is the union of the languages (docs/MODEL.md §1).  Exit 0."""
    _graph_command(output, json_out, "union",
                   lambda: ops.union(*[load_pgraph(f) for f in files]))


def product(
    a: str = _A,
    b: str = _B,
    output: Optional[str] = _GRAPH_OUTPUT,
    json_out: bool = JSON_OPTION,
) -> None:
    """The product G ⊗ H: L is the intersection of the languages (docs/MODEL.md §1).  Exit 0."""
    _graph_command(output, json_out, "product",
                   lambda: ops.product(load_pgraph(a), load_pgraph(b)))


def compare(
    a: str = _A,
    b: str = _B,
    json_out: bool = JSON_OPTION,
) -> None:
    """Compare the languages of two p-graphs: equal, A ⊂ B, B ⊂ A or incomparable.

    Gives a shortest execution of A not in B and one of B not in A, when
    there is one.  Exit 0.
    """
    with guard():
        c = ops.compare(load_pgraph(a), load_pgraph(b))
        if json_out:
            emit_json({"relation": c.relation,
                       "a_not_b": None if c.a_not_b is None else list(c.a_not_b),
                       "b_not_a": None if c.b_not_a is None else list(c.b_not_a)})
        else:
            say(f"{c.relation}: {_RELATION_TEXT.get(c.relation, c.relation)}", "bold")
            if c.a_not_b is not None:
                say(f"in {a}, not in {b}: {word(c.a_not_b)}")
            if c.b_not_a is not None:
                say(f"in {b}, not in {a}: {word(c.b_not_a)}")
    raise typer.Exit(EXIT_OK)
