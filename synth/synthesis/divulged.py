"""``find_divulged``: the synthesis problem of MODEL §4, end to end.

Given (W, V_goal, P, V_term, h, observer, scope, stipulations), find a
p-graph D with L(P) ∩ L(W) ⊆ L(D), L(D) ∩ L(W) ⊋ L(P) ∩ L(W) (unless
``allow_equal``), the stipulations holding on every checked estimate, and
optionally L(D) ∩ L(W) ⊆ L(P*) (``plausible``); with as few vertices as
possible.

The search:

1. With an explicit or ``world`` observer, existence at any size is decided
   first by the encoding's reached-set model (``SatReachedSets``,
   ``CpSatReachedSets`` or ``IlpReachedSets``):
   unsat is ``none`` within ``"any"``; sat gives a D whose minimised size
   bounds n.
2. Bounded D is searched for n = 1, 2, … on one solver per capacity N
   (N = 8, 16, … up to the bound; assumptions on the vertex-slot literals),
   so the first n found is the minimum and the answer is ``optimal``.
3. Each model is decoded, checked for unfounded reachability (loop cuts),
   trimmed to the executions of L(W), and verified by
   :func:`synth.inference.verify.verify` before it is returned.  With the ``perfect``
   observer, the violations verification returns become stream cuts
   (CEGAR); a D failing verification otherwise is a :class:`VerificationError`.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Callable

from synth.errors import InputError, VerificationError
from synth.files.io import pgraph_to_json
from synth.model.ops import minimise
from synth.model.pgraph import ACT, OBS, PGraph
from synth.model.problem import PERFECT, Problem
from synth.inference.verify import trim_to_world, verify

__all__ = ["Result", "find_divulged", "ENCODINGS", "DEFAULT_SOLVER"]

DEFAULT_SOLVER = "cadical195"
ENCODINGS = ("sat", "cpsat", "ilp")
INITIAL_CAPACITY = 8   # vertex slots of the first solver; doubled while no D is found
NO_STIPULATION = (": cover and strictness (and plausibility, if asked) rule it out "
                  "whatever the stipulations")
MAX_CUTS_PER_ROUND = 64   # stream cuts added per rejected candidate (shortest streams first)


@dataclass(frozen=True)
class Result:
    """The answer of :func:`find_divulged` (MODEL §4, §6).

    ``status`` is ``found``, ``none`` or ``unknown``.  ``states`` is the size
    of D (found) or of the smallest verified D known (unknown); ``optimal``
    means no D with one fewer vertex exists; ``within`` is, for ``none``, the
    vertex bound it was proven for or ``"any"``; ``impossible_below``: no D
    with fewer vertices exists.  ``explanation`` (for ``none``): a smallest
    set of (stipulation, where) that cannot hold together.
    """

    status: str
    states: int | None
    optimal: bool
    divulged: PGraph | None
    within: int | str | None
    encoding: str
    seconds: float
    verified: bool
    impossible_below: int = 1
    explanation: tuple = ()
    steps: tuple = ()
    message: str = ""

    def to_json(self) -> dict:
        return {
            "status": self.status,
            "states": self.states,
            "optimal": self.optimal,
            "divulged": None if self.divulged is None else pgraph_to_json(self.divulged),
            "within": self.within,
            "encoding": self.encoding,
            "seconds": round(self.seconds, 4),
            "verified": self.verified,
            "impossible_below": self.impossible_below,
            "explanation": [dict(e) for e in self.explanation],
            "steps": [dict(s) for s in self.steps],
            "message": self.message,
        }


def _encoding_class(encoding: str):
    if encoding == "sat":
        from synth.encodings.sat import SatEncoding
        return SatEncoding
    if encoding == "cpsat":
        from synth.encodings.cpsat import CpSatEncoding
        return CpSatEncoding
    if encoding == "ilp":
        from synth.encodings.ilp import IlpEncoding
        return IlpEncoding
    raise InputError(f"unknown encoding; choose one of {', '.join(ENCODINGS)}",
                     key="--encoding", value=encoding)


def _check_solver(encoding: str, solver: str | None) -> str | None:
    if encoding != "sat":
        if solver is not None:
            raise InputError(f"the {encoding} encoding has one solver; --solver is for sat",
                             key="--solver", value=solver)
        return None
    from pysat.solvers import SolverNames
    name = solver or DEFAULT_SOLVER
    known = {n for names in vars(SolverNames).values() if isinstance(names, tuple) for n in names}
    if name not in known:
        raise InputError(f"unknown python-sat solver; choose one of {', '.join(sorted(known))}",
                         key="--solver", value=name)
    if name.startswith("kissat"):
        raise InputError("kissat ignores assumptions, which the incremental search needs",
                         key="--solver", value=name)
    return name


def _to_pgraph(inst, D: dict) -> PGraph:
    names = [f"d{i}" for i in range(D["n"])]
    types = {names[i]: (ACT if D["act"][i] else OBS) for i in range(D["n"])}
    edges = [(names[d], names[d2], inst.events[e]) for (d, e), d2 in sorted(D["delta"].items())]
    return PGraph.build(types, [names[0]], edges)


def _describe(inst, key, streams=()) -> dict:
    i, where = key
    stip = inst.problem.stipulations[i].text
    if where is None:
        return {"stipulation": stip}
    if isinstance(where, tuple) and where and where[0] == "stream":
        return {"stipulation": stip, "stream": list(streams[where[1]])}
    return {"stipulation": stip, "observer_state": sorted(map(str, where))}


def _explain(sat_with, enc, count: int, deadline) -> list:
    """A smallest unsatisfiable set of stipulations, and where each bites.

    ``sat_with(indices, deadline)`` decides the problem exactly with only
    those stipulations (True, False, None on time-out).  First the set of
    stipulations is shrunk by deletion (exact: each trial is a full
    decision), then, within it, the (stipulation, place) selectors of the
    solver's core are shrunk by deletion (each trial an unsat proof of the
    encoding with fewer constraints, so every set kept is unsatisfiable).
    """
    keep = list(range(count))
    if sat_with([], deadline) is not False:
        for i in range(count):
            trial = [j for j in keep if j != i]
            if sat_with(trial, deadline) is False:
                keep = trial
    else:
        keep = []
    if not keep:
        return []
    if enc.solve_with(None, [k for k in enc.selectors if k[0] in keep], deadline) is not False:
        return [(i, None) for i in keep]
    keys = [k for k in enc.core_selectors() if k[0] in keep]
    i = 0
    while i < len(keys):
        trial = keys[:i] + keys[i + 1:]
        if {k[0] for k in trial} == set(keep) and \
                enc.solve_with(None, trial, deadline) is False:
            keys = trial
        else:
            i += 1
    return keys


def find_divulged(problem: Problem, *, max_states: int | None = None, encoding: str = "sat",
                  solver: str | None = None, timeout: float | None = None,
                  plausible: bool = False, allow_equal: bool = False,
                  explain: bool = True,
                  progress: Callable[[str], None] | None = None) -> Result:
    """Find a divulged plan D for ``problem`` (MODEL §4).

    Parameters
    ----------
    problem : Problem
    max_states : int, optional
        Search D with at most this many vertices.  Without it, the bound is
        the size of the reached-set solution (explicit or ``world``
        observer) or |V(W)| (``perfect``), stated in ``within``.
    encoding : {"sat", "cpsat", "ilp"}
    solver : str, optional
        A python-sat solver name for ``sat`` (default ``cadical195``).
    timeout : float, optional
        Seconds; past it the answer is ``unknown`` with the best bounds known.
    plausible, allow_equal : bool
        MODEL §4 conditions 4 and 2.
    explain : bool
        For ``none``, compute the explanation (a smallest unsatisfiable set
        of stipulations); benchmarks switch it off to time the decision alone.
    progress : callable, optional
        Called with one line of text per step.

    Returns
    -------
    Result
        Every ``found`` D has been verified by :func:`synth.inference.verify.verify`.

    Raises
    ------
    InputError
        For an unknown encoding or solver, or ``max_states`` < 1.
    VerificationError
        If a decoded D fails verification: a bug in an encoding.
    """
    t0 = time.monotonic()
    deadline = None if timeout is None else t0 + timeout
    say = progress or (lambda _msg: None)
    cls = _encoding_class(encoding)
    solver_name = _check_solver(encoding, solver)
    if max_states is not None and max_states < 1:
        raise InputError("must be at least 1", key="--max-states", value=max_states)
    from synth.encodings.instance import build_instance

    inst = build_instance(problem)
    W = problem.world
    steps: list = []
    best: PGraph | None = None

    def result(status, **kw) -> Result:
        kw.setdefault("states", None if kw.get("divulged") is None else len(kw["divulged"].vertices))
        return Result(status=status, encoding=encoding, seconds=time.monotonic() - t0,
                      steps=tuple(steps), **kw)

    def unknown(impossible_below):
        say(f"time limit reached: no D below {impossible_below} vertices"
            + (f", best D found has {len(best.vertices)}" if best is not None else ""))
        return result("unknown", optimal=False, divulged=best, within=None,
                      verified=best is not None, impossible_below=impossible_below,
                      message="time limit reached")

    if not allow_equal and not inst.escapes:
        return result("none", optimal=False, divulged=None, within="any", verified=False,
                      message="P already takes every execution W allows from where it goes: "
                              "no D dilutes it (use --allow-equal to admit L(D) ∩ L(W) = L(P) ∩ L(W))")

    upper = None
    if inst.model is not None:
        if encoding == "sat":
            from synth.encodings.sat import SatReachedSets
            rs = SatReachedSets(inst, solver=solver_name or DEFAULT_SOLVER, plausible=plausible,
                                allow_equal=allow_equal)
        else:
            if encoding == "cpsat":
                from synth.encodings.cpsat import CpSatReachedSets as RS
            else:
                from synth.encodings.ilp import IlpReachedSets as RS
            rs = RS(inst, plausible=plausible, allow_equal=allow_equal)
        v, c = rs.size
        t = time.monotonic()
        r = rs.solve(deadline)
        steps.append({"step": "any size", "variables": v, "clauses": c,
                      "seconds": round(time.monotonic() - t, 4), "result": _word(r)})
        say(f"any size: {v} variables, {c} clauses, {_word(r)} in {time.monotonic() - t:.2f} s")
        if r is None:
            rs.close()
            return unknown(1)
        if r is False:
            keys = _explain(lambda idx, dl: rs.solve(dl, [k for k in rs.selectors if k[0] in idx]),
                            rs, len(problem.stipulations), deadline) if explain else []
            rs.close()
            return result("none", optimal=False, divulged=None, within="any", verified=False,
                          explanation=tuple(_describe(inst, k) for k in keys),
                          message="no D of any size satisfies the stipulations"
                          + ("" if keys or not explain else NO_STIPULATION))
        D_R = trim_to_world(W, rs.realise())
        rs.close()
        check_R = verify(problem, D_R, plausible=plausible, allow_equal=allow_equal)
        if not check_R.ok:
            raise VerificationError(f"the reached-set D fails verification: {check_R.failures}")
        best = minimise(D_R)
        upper = len(best.vertices)
        say(f"a D with {upper} vertices exists (minimised reached-set solution)")

    if max_states is not None:
        cap = max_states if upper is None else min(max_states, upper)
    elif upper is not None:
        cap = upper
    else:
        cap = max(len(W.vertices), 1)
    within = cap

    capacity = min(cap, INITIAL_CAPACITY)
    streams: list = []
    n = 1
    while True:
        enc = cls(inst, capacity, solver=solver_name, plausible=plausible,
                  allow_equal=allow_equal) if encoding == "sat" else \
            cls(inst, capacity, plausible=plausible, allow_equal=allow_equal)
        for s in streams:
            enc.add_stream(s)
        search = _Cegar(enc, inst, problem, plausible, allow_equal, deadline, say, streams)
        while n <= capacity:
            t = time.monotonic()
            r, G = search.run(n)
            v, c = enc.size
            steps.append({"step": f"n={n}", "variables": v, "clauses": c,
                          "seconds": round(time.monotonic() - t, 4), "result": _word(r),
                          "cuts": len(enc.streams)})
            say(f"n={n}: {v} variables, {c} clauses, {_word(r)} in {time.monotonic() - t:.2f} s"
                + (" — verified" if r else ""))
            if r is None:
                enc.close()
                return unknown(n)
            if r:
                if len(G.vertices) != n:
                    raise VerificationError(f"decoded D has {len(G.vertices)} vertices "
                                            f"after trimming, expected {n}")
                enc.close()
                return result("found", optimal=True, divulged=G, within=None,
                              verified=True, impossible_below=n)
            n += 1
        if capacity >= cap:
            break
        enc.close()
        capacity = min(2 * capacity, cap)
        say(f"growing the vertex capacity to {capacity}")

    if upper is not None and cap == upper:
        enc.close()
        raise VerificationError(f"no D found with {upper} vertices although one exists")
    keys = _explain(search.run_with, enc, len(problem.stipulations), deadline) if explain else []
    enc.close()
    return result("none", optimal=False, divulged=None, within=within, verified=False,
                  impossible_below=cap + 1,
                  explanation=tuple(_describe(inst, k, enc.streams) for k in keys),
                  message=f"no D with at most {cap} vertices"
                  + ("" if keys or not explain else NO_STIPULATION))


class _Cegar:
    """Solve, decode, cut unfounded reachability, verify; refine with stream cuts."""

    def __init__(self, enc, inst, problem, plausible, allow_equal, deadline, say, streams):
        self.enc, self.inst, self.problem = enc, inst, problem
        self.plausible, self.allow_equal = plausible, allow_equal
        self.deadline, self.say, self.streams = deadline, say, streams

    def run(self, n, stipulations=None):
        """(True, D) | (False, None) | (None, None) for exactly n vertices (None: at most N).

        ``stipulations`` (indices) switches only those stipulations on.
        """
        enc, problem = self.enc, self.problem
        sub = problem if stipulations is None else problem.with_(
            stipulations=tuple(problem.stipulations[i] for i in stipulations))
        while True:
            if self.deadline is not None and time.monotonic() >= self.deadline:
                return None, None
            if stipulations is None:
                r = enc.solve(n, self.deadline)
            else:
                keys = [k for k in enc.selectors if k[0] in stipulations]
                r = enc.solve_with(n, keys, self.deadline)
            if r is not True:
                return r, None
            D = enc.decode()
            if enc.cut_unfounded(D):
                continue
            G = trim_to_world(problem.world, _to_pgraph(self.inst, D))
            ver = verify(sub, G, plausible=self.plausible, allow_equal=self.allow_equal,
                         witnesses=False)
            if ver.ok:
                return True, G
            if problem.observer == PERFECT and ver.failures == ("stipulations",):
                new = list(dict.fromkeys(x.stream for x in ver.check.violations))
                for s in new[:MAX_CUTS_PER_ROUND]:
                    if self.deadline is not None and time.monotonic() >= self.deadline:
                        break
                    if s not in self.streams:
                        self.streams.append(s)
                    enc.add_stream(s)
                where = f"n={n}" if n is not None else f"n≤{enc.N}"
                self.say(f"{where}: candidate violates {len(new)} estimate(s); "
                         f"{len(enc.streams)} stream cut(s)")
                continue
            raise VerificationError(
                f"encoding {enc.name} produced a D that fails {', '.join(ver.failures)}: "
                f"{pgraph_to_json(G)}")

    def run_with(self, stipulations, deadline=None):
        return self.run(None, stipulations)[0]


def _word(r) -> str:
    return {True: "sat", False: "unsat", None: "unknown"}[r]
