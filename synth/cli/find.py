"""The synthesis commands: ``find-divulged`` (MODEL §4), ``find-pair`` (§4.3) and
``find-disclosure`` (§4.4).

Each checks its outputs first, then loads the problem and answers it within
``--timeout`` through :func:`synth.cli.common.answer_in_time` (a time limit
is the answer ``unknown``, exit 3), writes what it found and reports it: a
status line, the answer's facts and the edge tables of D (and P), or with
``--json`` the answer's JSON and the loading warnings.
"""

from enum import Enum
from functools import partial
from pathlib import Path
from typing import Callable, Optional

import typer

import synth.synthesis.disclosure as disclosure
import synth.synthesis.divulged as synthesis
import synth.synthesis.pairs as pairs
import synth.bench.portfolio as portfolio_mod
import synth.encodings.registry as registry
import synth.files.io as io
from synth.cli.common import (JSON_OPTION, PROBLEM_ARGUMENT, SOLUTION_OPTION, Encoding,
                              answer_in_time,
                              check_divulged, emit_json, flag, guard, max_states_option, number,
                              picture, solver_option, timeout_option, verdict, with_warnings,
                              writable, writable_folder, write_graph, write_problem)
from synth.cli.output import (add_rows, columns, edge_table, facts, out, progress, say,
                              say_status, t, titled, word)
from synth.errors import InputError
from synth.files.render import render
from synth.synthesis.options import DisclosureOptions, DivulgedOptions, PairOptions

__all__ = ["find_divulged", "find_pair", "find_disclosure"]


class ObserverEncoding(str, Enum):
    exact = "exact"
    cegar = "cegar"


class PairMode(str, Enum):
    cover = "cover"
    plan = "plan"
    decoy = "decoy"


#: find-pair's --encoding: the back ends that can search pairs.
PairEncoding = Enum("PairEncoding",
                    {n: n for n in registry.supporting(registry.Capability.PAIRS)}, type=str)


class PolicyEngine(str, Enum):
    maxsat = "maxsat"
    cpsat = "cpsat"
    cpsat_model = "cpsat-model"


# --------------------------------------------------------------------------- answers

def _answer(result, warnings, json_out: bool, human: Callable[[], None]) -> None:
    """Print a find-* answer, its JSON with the loading ``warnings`` or ``human()``, and
    exit with its verdict (found 0, none 1, unknown 3)."""
    if json_out:
        emit_json(with_warnings(result.to_json(), warnings))
    else:
        human()
    raise typer.Exit(verdict(result.status))


def _head(status_line: str, result, rows) -> None:
    """The start of a find-* report: the status line, the facts ``rows`` then seconds,
    verified and certified, and the answer's message."""
    say_status(status_line, result.status)
    facts((*rows, ("seconds", f"{result.seconds:.2f}"), ("verified", result.verified),
           ("certified", result.certified)))
    if result.message:
        say(str(result.message))


# --------------------------------------------------------------------------- find-divulged

_D_OUTPUT = typer.Option(None, "-o", "--output", metavar="FILE",
                         show_default="none: D is only printed",
                         help="Write the divulged plan D to FILE.")
_D_MAX_STATES = max_states_option(
    show_default="none: any size (with --decoy: 12)",
    help="Allow at most N vertices in D (N ≥ 1).  Without it the search is also "
         "bounded, by 12, when a later(...) stipulation that is not convex fails on the D "
         "of the any-size decision; 'within' states the bound.")
_D_ENCODING = typer.Option(Encoding.sat, "--encoding", case_sensitive=False,
                           metavar="sat|cpsat|ilp",
                           help="Encoding of the search: sat (python-sat), cpsat "
                                "(OR-Tools CP-SAT) or ilp (OR-Tools MIP, SCIP).")
_D_SOLVER = solver_option(
    "SAT solver for --encoding sat: a python-sat name (kissat excepted; lingeling only "
    "without --timeout, which nothing can stop it at); a wrong one lists them all.  "
    "NAME+NAME races solvers in threads on one formula (e.g. glucose4+minisat22; each "
    "with interrupt(), so not CaDiCaL): the first answer of each call counts.")
_D_TIMEOUT = timeout_option("Give up after S seconds (> 0), loading included: the answer is "
                            "'unknown'.")
_D_PLAUSIBLE = flag("--plausible", "Require L(D) ∩ L(W) ⊆ L(P*): D only reveals "
                                   "goal-directed behaviour.")
_D_ALLOW_EQUAL = flag("--allow-equal", "Allow L(D) ∩ L(W) = L(P) ∩ L(W) (no strict dilution).")
_D_OBSERVER_ENCODING = typer.Option(
    ObserverEncoding(synthesis.DEFAULT_OBSERVER_ENCODING), "--observer-encoding",
    case_sensitive=False, metavar="exact|cegar",
    help="Perfect observer, size search: 'exact' models the observer's knowledge in the "
         "solver (symbolic observer states per class of streams; sat and cpsat); "
         "'cegar' refines the model with the streams of each rejected candidate "
         "(always for ilp).")
#: ``synth.synthesis.strategy.DEFAULT_NODE_BUDGET`` as ``--help`` shows it, written out:
#: importing the knowledge game (and python-sat with it) costs ~8 ms of every command's
#: start-up (benchmarks/startup.py); tests/test_cli.py checks that the two agree.
NODE_BUDGET_SHOWN = "200000"
_D_NODE_BUDGET = typer.Option(
    None, "--node-budget", metavar="N", parser=lambda s: number(s, "--node-budget", int, 1),
    show_default=NODE_BUDGET_SHOWN,
    help="Perfect observer: knowledge nodes the any-size decision may explore; past "
         "it the size search goes on alone and may end 'unknown'.")
_D_DECOY = flag("--decoy", "D must also be a decoy cover of P: a union of plans that solve "
                           "the problem (sat and cpsat; the size search is then bounded by "
                           "--max-states, default 12).")
_D_CERTIFY = flag("--certify", "sat only: re-solve every unsat step the answer rests on with "
                               "a proof-logging solver and check its DRAT proof in-process "
                               "(dratify); the answer says whether it is certified.")
_D_DIMACS = typer.Option(
    None, "--dimacs", metavar="DIR", show_default="none: no files",
    help="sat only: write every SAT call to DIR as a DIMACS file (comment header: the "
         "size asked, what sat and unsat mean; the assumptions as unit clauses).")
_D_PORTFOLIO = flag(
    "--portfolio",
    "Race several configurations (sat with Glucose, MiniSat and CaDiCaL, cpsat, "
    "the exact observer model; as many as there are cores, at least two), each in "
    "its own process; the first verified answer "
    "wins and the others are stopped (--encoding, --solver, --observer-encoding, "
    "--certify and --dimacs do not apply).")
_D_SCHEDULER = typer.Option(
    None, "--scheduler", metavar="ADDRESS", show_default="none: local processes",
    help="With --portfolio: race on this Dask scheduler (tcp://host:port) instead of "
         "local processes.")
_D_RENDER = typer.Option(None, "--render", metavar="OUT.svg|png|dot",
                         show_default="none: no picture", help="Also draw D to this picture.")


def find_divulged(
    problem: str = PROBLEM_ARGUMENT,
    output: Optional[str] = _D_OUTPUT,
    max_states: Optional[int] = _D_MAX_STATES,
    encoding: Encoding = _D_ENCODING,
    solver: Optional[str] = _D_SOLVER,
    timeout: Optional[float] = _D_TIMEOUT,
    plausible: bool = _D_PLAUSIBLE,
    allow_equal: bool = _D_ALLOW_EQUAL,
    observer_encoding: ObserverEncoding = _D_OBSERVER_ENCODING,
    node_budget: Optional[int] = _D_NODE_BUDGET,
    decoy: bool = _D_DECOY,
    certify: bool = _D_CERTIFY,
    dimacs_dir: Optional[str] = _D_DIMACS,
    portfolio: bool = _D_PORTFOLIO,
    scheduler: Optional[str] = _D_SCHEDULER,
    render_to: Optional[str] = _D_RENDER,
    solution: Optional[str] = SOLUTION_OPTION,
    json_out: bool = JSON_OPTION,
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
    where it fails; the any-size decision follows what the observer learns
    later, so its 'none' holds at any size, and only when a later(...)
    formula that is not convex fails on its D is the search bounded by
    --max-states or 12 (within).
    Exit 0 found, 1 none (proven), 3 unknown (time limit or budget).
    """
    with guard():
        writable(output, "--output")
        picture(render_to, "--render")
        if dimacs_dir is not None:
            writable_folder(dimacs_dir, "--dimacs")
        common = dict(max_states=max_states, plausible=plausible, allow_equal=allow_equal,
                      node_budget=node_budget, progress=progress)
        single = dict(encoding=encoding.value, solver=solver, certify=certify,
                      observer_encoding=observer_encoding.value, dimacs=dimacs_dir, decoy=decoy)
        _, warnings, result = answer_in_time(
            problem, timeout, partial(_divulged_ready, portfolio=portfolio, scheduler=scheduler),
            partial(_divulged_answer, common=common, single=None if portfolio else single,
                    scheduler=scheduler),
            partial(_divulged_unknown, encoding.value), solution)
        D = result.divulged
        if D is not None and output:
            write_graph(D, output)
        if D is not None and render_to:
            render(D, render_to, title=f"D for {problem}")
        _answer(result, warnings, json_out, lambda: _divulged_human(result, output, render_to))


def _divulged_ready(prob, portfolio: bool, scheduler: Optional[str]) -> None:
    prob.require_plan("find-divulged")
    if scheduler is not None and not portfolio:
        raise InputError("--scheduler races a portfolio: add --portfolio",
                         key="--scheduler", value=scheduler)


def _divulged_answer(prob, left: Optional[float], common: dict, single: Optional[dict],
                     scheduler: Optional[str]):
    """find-divulged's search: one configuration (``single``), or the portfolio."""
    if single is None:
        return portfolio_mod.find_divulged_portfolio(prob, scheduler=scheduler, timeout=left,
                                                     **common)
    return synthesis.find_divulged(prob, options=DivulgedOptions(timeout=left, **single,
                                                                 **common))


def _divulged_unknown(encoding: str, message: str, seconds: float):
    return synthesis.Result(status="unknown", states=None, optimal=False, divulged=None,
                            within=None, encoding=encoding, seconds=seconds, verified=False,
                            message=message)


def _divulged_human(result, output: Optional[str], render_to: Optional[str]) -> None:
    _head(result.status, result, (("states", result.states), ("optimal", result.optimal),
                                  ("within", result.within), ("encoding", result.encoding)))
    if result.explanation:
        say("why: these cannot hold together:")
        for item in result.explanation:
            if isinstance(item, dict):
                item = "; ".join(f"{k}: {word(v) if isinstance(v, (list, tuple)) else v}"
                                 for k, v in item.items())
            say(f"  - {item}")
    if result.divulged is not None:
        edge_table("D", result.divulged)
        if output:
            say(f"wrote {output}")
        if render_to:
            say(f"drew {render_to}")


# --------------------------------------------------------------------------- find-pair

_P_PROBLEM = typer.Argument(..., metavar="PROBLEM",
                            help="Problem file (JSON, docs/MODEL.md §5); its plan, if any, "
                                 "is ignored.")
_P_DIVULGE = typer.Option(
    PairMode.cover, "--divulge", case_sensitive=False,
    help="cover: D strictly dilutes P inside the world; plan: D = P, the plan is "
         "published as it is; decoy: D dilutes P and is a union of plans that solve the "
         "problem (the observer cannot tell it from a genuine plan).")
_P_OUTPUT = typer.Option(
    None, "-o", "--output", metavar="FILE", show_default="none: the pair is only printed",
    help="Write a complete problem file with the plan found (synth check and synth "
         "solves run on it), and D beside it as <FILE stem>-divulged.json.")
_P_MAX_STATES = max_states_option(
    show_default="any size for an explicit or world observer, 12 for the perfect one",
    help="At most N vertices in D (the bound is stated in 'within').")
_P_ENCODING = typer.Option(PairEncoding.sat, "--encoding", case_sensitive=False,
                           help="sat (python-sat) or cpsat (OR-Tools CP-SAT).")
_P_SOLVER = solver_option("python-sat solver for --encoding sat (NAME+NAME: a race, as in "
                          "find-divulged).")
_P_TIMEOUT = timeout_option("Give up after S seconds (answer 'unknown').")
_P_ALLOW_EQUAL = flag("--allow-equal", "cover and decoy: allow L(D) ∩ L(W) = L(P) ∩ L(W).")
_P_CERTIFY = flag("--certify", "sat only: re-solve every unsat step the answer rests on (each "
                               "size of D and of P below its minimum, the any-size decision) "
                               "with a proof-logging solver and check the DRAT proof (JSON: "
                               "certified, and a certificate per step).")


def find_pair(
    problem: str = _P_PROBLEM,
    divulge: PairMode = _P_DIVULGE,
    output: Optional[str] = _P_OUTPUT,
    max_states: Optional[int] = _P_MAX_STATES,
    encoding: PairEncoding = _P_ENCODING,
    solver: Optional[str] = _P_SOLVER,
    timeout: Optional[float] = _P_TIMEOUT,
    allow_equal: bool = _P_ALLOW_EQUAL,
    certify: bool = _P_CERTIFY,
    solution: Optional[str] = SOLUTION_OPTION,
    json_out: bool = JSON_OPTION,
) -> None:
    """Find a plan P that solves the problem and a plan D to divulge for it (MODEL §4.3).

    The fewest D vertices first, then the fewest P vertices for that D; the
    answer says whether both are proven minimal.  P is verified by the
    section 2 algorithms, D by the section 3 checker (and the decoy test).
    Stipulations in hindsight, later(...), are honoured by cuts: the exact
    constraint of each pair of streams where a candidate D fails them (scope
    executed, --divulge cover|decoy: every D inside which no plan's streams
    pass them is excluded, and --certify is refused).  With --solution
    strong-cyclic (or the problem's key) P solves strong-cyclically: it may
    retry, and must reach the goal from every state it reaches (MODEL §2.1).
    Exit 0 found, 1 none (proven within the bound stated), 3 unknown.
    """
    with guard():
        writable(output, "--output")
        if output:
            writable(str(_divulged_path(output)), "--output")
        options = dict(divulge=divulge.value, max_states=max_states, encoding=encoding.value,
                       solver=solver, allow_equal=allow_equal, certify=certify,
                       progress=progress)
        prob, warnings, result = answer_in_time(
            problem, timeout, lambda prob: None,
            lambda prob, left: pairs.find_pair(prob, options=PairOptions(
                timeout=left, **options)),
            partial(_pair_unknown, divulge.value, encoding.value), solution)
        if result.plan is not None and output:
            write_problem(prob.with_(plan=result.plan, terminal=pairs.sinks(result.plan)),
                          output)
            write_graph(result.divulged, str(_divulged_path(output)))
        _answer(result, warnings, json_out, lambda: _pair_human(result, output))


def _divulged_path(output: str) -> Path:
    """Where find-pair writes D: beside ``output``, as ``<stem>-divulged.json``."""
    path = Path(output)
    return path.with_name(path.stem + "-divulged.json")


def _pair_unknown(mode: str, encoding: str, message: str, seconds: float):
    return pairs.PairResult(status="unknown", mode=mode, plan=None, divulged=None,
                               plan_states=None, states=None, optimal=False, within=None,
                               encoding=encoding, seconds=seconds, verified=False,
                               message=message)


def _pair_human(result, output: Optional[str]) -> None:
    _head(f"{result.status} ({result.mode})", result,
          (("D states", result.states), ("P states", result.plan_states),
           ("optimal", result.optimal), ("within", result.within),
           ("encoding", result.encoding)))
    for title, G in (("P", result.plan), ("D", result.divulged)):
        if G is not None:
            edge_table(title, G)
    if output and result.plan is not None:
        say(f"wrote {output} and {_divulged_path(output)}")


# --------------------------------------------------------------------------- find-disclosure

_S_PROBLEM = typer.Argument(..., metavar="PROBLEM",
                            help="Problem file (JSON, docs/MODEL.md §5) with "
                                 "disclosure_options.")
_S_DIVULGED = typer.Option(
    "plan", "--divulged", "-d", metavar="plan|closure|world|FILE|find",
    help="The divulged plan D: 'plan', 'closure', 'world', a p-graph file (relative to "
         "the current directory, else to the problem file's), or 'find': D is found with "
         "the policy (the smallest D for the best policy).")
_S_OUTPUT = typer.Option(
    None, "-o", "--output", metavar="FILE", show_default="none: the policy is only printed",
    help="Write the problem file with the chosen policy as its disclosure.")
_S_ENGINE = typer.Option(
    PolicyEngine.maxsat, "--engine", case_sensitive=False,
    metavar="maxsat|cpsat|cpsat-model",
    help="The optimiser proposing policies to the cut loop: maxsat (python-sat's RC2) or "
         "cpsat (OR-Tools CP-SAT); or cpsat-model: no cut loop, one CP-SAT model of the "
         "perfect observer under a symbolic policy (a given D; later(...) by no-goods). All are "
         "exact.")
_S_MAX_STATES = max_states_option(
    show_default="any size; 12 with a later(...) that is not convex when the any-size D fails it",
    help="With --divulged find: allow at most N vertices in D (N ≥ 1); 'optimal' and "
         "'none' then hold among the policies with such a D (the bound is stated in "
         "'within').")
_S_TIMEOUT = timeout_option("Give up after S seconds (> 0), loading included: the answer is "
                            "'unknown' with the best upper bound on the weight.")
_S_PLAUSIBLE = flag("--plausible", "With --divulged find: require L(D) ∩ L(W) ⊆ L(P*).")
_S_ALLOW_EQUAL = flag("--allow-equal", "With --divulged find: allow L(D) ∩ L(W) = L(P) ∩ L(W).")
_S_CERTIFY = flag("--certify", "maxsat with a given D: refute 'a heavier policy obeys the "
                               "cuts' once more with a proof-logging solver and check the "
                               "DRAT proof (JSON: certified, certificate).")


def find_disclosure(
    problem: str = _S_PROBLEM,
    divulged: str = _S_DIVULGED,
    output: Optional[str] = _S_OUTPUT,
    engine: PolicyEngine = _S_ENGINE,
    max_states: Optional[int] = _S_MAX_STATES,
    timeout: Optional[float] = _S_TIMEOUT,
    plausible: bool = _S_PLAUSIBLE,
    allow_equal: bool = _S_ALLOW_EQUAL,
    certify: bool = _S_CERTIFY,
    solution: Optional[str] = SOLUTION_OPTION,
    json_out: bool = JSON_OPTION,
) -> None:
    """Choose the disclosure policy of the largest weight among the problem's
    disclosure_options that keeps the stipulations (docs/MODEL.md §4.4).

    Each listed event takes one of its labels; the others keep the problem's
    disclosure.  The weight is proven optimal (MaxSAT or CP-SAT with sound
    cuts from the section 3 checker, or cpsat-model's exact and relaxed
    models of the observer); the policy is checked on D.  With
    --divulged find it is optimal among the policies for which a D with at
    most 'within' vertices exists ('any': every policy): --max-states, or
    find-divulged's bound of 12 under later(...) stipulations that are not
    convex.  Exit 0
    found, 1 none (no policy works, within the bound stated), 3 unknown (time
    limit; 'bound' is an upper bound on the best weight).
    """
    with guard():
        writable(output, "--output")
        base = Path(problem).parent
        options = dict(engine=engine.value, max_states=max_states, plausible=plausible,
                       allow_equal=allow_equal, certify=certify, progress=progress)

        def given(prob):
            """The --divulged value as find_disclosure takes it: a name, or the D a file holds."""
            return divulged if divulged in ("plan", "closure", "world", "find") \
                else io.divulged_from_spec(prob, [divulged], base)

        prob, warnings, result = answer_in_time(
            problem, timeout, partial(_disclosure_ready, problem, divulged),
            lambda prob, left: disclosure.find_disclosure(prob, options=DisclosureOptions(
                divulged=given(prob), timeout=left, **options)),
            partial(_disclosure_unknown, "find" if divulged == "find" else "given",
                    engine.value), solution)
        if result.disclosure is not None and output:
            write_problem(prob.with_(disclosure=result.disclosure), output)
        _answer(result, warnings, json_out, lambda: _disclosure_human(result, output))


def _disclosure_ready(problem: str, divulged: str, prob) -> None:
    check_divulged(divulged, Path(problem).parent, ("plan", "closure", "world", "find"))
    if divulged in ("plan", "find"):
        prob.require_plan(f"find-disclosure --divulged {divulged}")
    if not prob.disclosure_options:
        raise InputError("the problem lists no disclosure_options, and find-disclosure "
                         "needs them (event → labels it may be disclosed as)",
                         file=problem, key="disclosure_options")


def _disclosure_unknown(mode: str, engine: str, message: str, seconds: float):
    return disclosure.DisclosureResult(
        status="unknown", disclosure=None, weight=None, optimal=False, bound=None,
        divulged=None, mode=mode, engine=engine, seconds=seconds, verified=False,
        message=message)


def _disclosure_human(result, output: Optional[str]) -> None:
    _head(result.status, result,
          (("weight", result.weight), ("optimal", result.optimal),
           ("within", result.within), ("bound", result.bound), ("D states", result.states),
           ("engine", result.engine),
           ("models solved" if result.engine == "cpsat-model" else "policies tried",
            result.rounds)))
    if result.disclosure is not None:
        table = columns(titled("disclosure (events not listed are disclosed as themselves)"),
                        "event", "disclosed as")
        add_rows(table, ((t(e), t(x)) for e, x in result.disclosure.items()))
        out.print(table)
    if output and result.disclosure is not None:
        say(f"wrote {output}")
