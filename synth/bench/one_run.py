"""One run of a benchmark sweep in its own process (:mod:`synth.bench.runner`).

The columns of a run's row (:data:`FIELDS`, :data:`PAIR_FIELDS`,
:data:`SPLIT_FIELDS`), the child's side of the protocol (import what the run
needs, build its problem from (family, size, seed), say it is ready, solve and
report one row, as ``@@synth-bench`` JSON lines on stdout: :func:`child_main`,
which ``python -m synth.bench.runner`` calls) and the parent's side
(:class:`ChildProcess`, :func:`run_one`: the child is killed past its time
limit + :func:`grace`).  The module docstring of :mod:`synth.bench.runner`
says what is measured and how runs are isolated.
"""

from __future__ import annotations

import importlib
import json
import os
import queue
import resource
import subprocess
import sys
import tempfile
import threading
import time
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path

from synth.bench.children import PARENT_VARIABLE, exit_with_parent
from synth.bench.families import FAMILIES
from synth.bench.portfolio import find_divulged_portfolio
from synth.deadline import Deadline
from synth.encodings.registry import NAMES, backend
from synth.inference.verify import verify
from synth.synthesis.baseline import exhaustive_divulged
from synth.synthesis.divulged import find_divulged
from synth.synthesis.options import DivulgedOptions

__all__ = ["SPLIT_FIELDS", "FIELDS", "PAIR_FIELDS", "STARTUP_LIMIT", "grace", "is_pair",
           "row_fields", "error_status", "step_split", "child_main", "ChildProcess", "run_one"]

#: Columns of the build/solve split of a run (:func:`step_split`).
SPLIT_FIELDS = ("build_seconds", "decide_seconds", "search_seconds")

_COMMON = ("instance", "family", "size", "seed", "encoding", "solver", "repetition", "status",
           "states", "optimal", "within", "verified", "wall_seconds", "cpu_seconds",
           "max_rss_kib", "variables", "constraints", "world_vertices", "timeout", "killed",
           "message")

#: Columns of ``results.csv``, in order.
FIELDS = _COMMON[:6] + ("observer_encoding",) + _COMMON[6:14] + SPLIT_FIELDS + _COMMON[14:]

#: Columns of ``results.csv`` for the ``pair`` task, in order.
PAIR_FIELDS = _COMMON[:4] + ("task", "mode") + _COMMON[4:9] + ("plan_states",) + _COMMON[9:]

STARTUP_LIMIT = 300.0    # seconds a child may take to import synth and build its problem
_MARK = "@@synth-bench "  # prefix of the subprocess child's protocol lines on stdout


def grace(timeout: float) -> float:
    """Seconds a run may overrun ``timeout`` before it is killed: max(2, timeout / 4)."""
    return max(2.0, 0.25 * float(timeout))


# --------------------------------------------------------------------------- the child

def error_status(e: BaseException) -> str:
    """The status ``error: …`` of a run that raised ``e`` (one line, at most 300 characters)."""
    text = f"{type(e).__name__}: {e}".replace("\n", " ")
    return "error: " + (text if len(text) <= 300 else text[:297] + "...")


def is_pair(run: Mapping) -> bool:
    """Whether the run (or its row) is of the ``pair`` task."""
    return run.get("task") == "pair"


def row_fields(run: Mapping) -> tuple:
    """The columns of the run's row: :data:`PAIR_FIELDS` or :data:`FIELDS`."""
    return PAIR_FIELDS if is_pair(run) else FIELDS


def _build(run: Mapping):
    problem = FAMILIES[run["family"]](run["size"], run["seed"])
    return problem.with_(plan=None) if is_pair(run) else problem


def _preload(encoding: str, task: str = "divulged") -> None:
    """Import what a run needs before its clock starts (a missing encoding fails here)."""
    if task == "pair":
        importlib.import_module("synth.synthesis.pairs")
        importlib.import_module("synth.synthesis.pair_baselines")
        encoding = NAMES[0] if encoding.startswith("baseline-") else encoding
    elif encoding == "baseline":
        importlib.import_module("synth.synthesis.baseline")
        return
    if encoding == "portfolio":
        importlib.import_module("synth.bench.portfolio")
        importlib.import_module("synth.files.io")
        return
    importlib.import_module("synth.synthesis.divulged")
    importlib.import_module("synth.synthesis.strategy")     # the perfect observer's any-size step
    importlib.import_module("networkx")                     # its lower bound imports it when called
    importlib.import_module("synth.encodings.instance")
    importlib.import_module(backend(encoding).module)
    importlib.import_module(backend(NAMES[0]).module)   # the reached-set step uses it


def step_split(steps: Iterable[Mapping]) -> dict:
    """Seconds of a ``find_divulged`` run by kind of step (``Result.steps``, MODEL §4).

    ``build_seconds``: building solver models (``build`` steps, and the
    ``build_seconds`` of a reached-set step); ``decide_seconds``: the
    any-size decision (``any size``, ``early refutation``, ``lower bound``);
    ``search_seconds``: the size search (the ``n=…`` steps: solving, decoding,
    verifying candidates, stream cuts).  What the steps do not cover
    (building the instance, verifying the any-size D) is the wall time less
    the three.  Steps of other kinds are not counted.

    Examples
    --------
    >>> step_split([{"step": "any size", "seconds": 0.5}, {"step": "build", "seconds": 1.0},
    ...             {"step": "n=1", "seconds": 2.0}, {"step": "n=2", "seconds": 0.25}])
    {'build_seconds': 1.0, 'decide_seconds': 0.5, 'search_seconds': 2.25}
    """
    split = dict.fromkeys(SPLIT_FIELDS, 0.0)
    for s in steps:
        name, seconds = s["step"], float(s.get("seconds") or 0.0)
        split["build_seconds"] += float(s.get("build_seconds") or 0.0)
        if name == "build":
            split["build_seconds"] += seconds
        elif name in ("any size", "early refutation", "lower bound"):
            split["decide_seconds"] += seconds
        elif name.startswith("n="):
            split["search_seconds"] += seconds
    return {k: round(v, 4) for k, v in split.items()}


def _cpu(usage) -> float:
    return usage.ru_utime + usage.ru_stime


def _call(run: Mapping, problem, t0: float):
    """The answer of one run's search, started at ``t0``."""
    encoding, timeout, solver = run["encoding"], run["timeout"], run["solver"] or None
    if is_pair(run):
        from synth.synthesis.pair_baselines import enumerate_pair, policy_pair
        from synth.synthesis.pairs import find_pair
        search = {"baseline-policy": policy_pair,
                  "baseline-enumerate": enumerate_pair}.get(encoding)
        if search is not None:
            return search(problem, divulge=run["mode"], timeout=timeout)
        from synth.synthesis.options import PairOptions
        return find_pair(problem, options=PairOptions(divulge=run["mode"], encoding=encoding,
                                                      solver=solver, timeout=timeout))
    if encoding == "baseline":
        return exhaustive_divulged(problem, deadline=Deadline(t0 + timeout))
    if encoding == "portfolio":
        return find_divulged_portfolio(problem, timeout=timeout, explain=False)
    extra = {"observer_encoding": run["observer_encoding"]} \
        if run.get("observer_encoding") else {}
    return find_divulged(problem, options=DivulgedOptions(
        encoding=encoding, solver=solver, timeout=timeout, explain=False, **extra))


def _reverified(run: Mapping, problem, result) -> bool:
    """The answer checked again by the MODEL §3 algorithms (outside the measured time)."""
    if result.divulged is None:
        return bool(result.verified)
    if is_pair(run):
        from synth.synthesis.pairs import verify_pair
        return bool(result.verified) and result.plan is not None and \
            not verify_pair(problem, result.plan, result.divulged, run["mode"])
    return bool(result.verified) and verify(problem, result.divulged).ok


def _solve(run: Mapping, problem) -> dict:
    """Solve one run in this process; the measured part of a row."""
    r0 = resource.getrusage(resource.RUSAGE_SELF)
    c0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.monotonic()
    try:
        result = _call(run, problem, t0)
    except Exception as e:          # an encoding that cannot be imported, a bug: one bad run
        return {"status": error_status(e), "wall_seconds": round(time.monotonic() - t0, 4)}
    wall = time.monotonic() - t0
    r1 = resource.getrusage(resource.RUSAGE_SELF)
    c1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = _cpu(r1) - _cpu(r0) + _cpu(c1) - _cpu(c0)
    last = result.steps[-1] if result.steps else {}
    row = {"status": result.status, "states": result.states, "optimal": result.optimal,
           "within": result.within, "verified": _reverified(run, problem, result),
           "wall_seconds": round(wall, 4), "cpu_seconds": round(cpu, 4),
           "max_rss_kib": r1.ru_maxrss, "variables": last.get("variables"),
           "constraints": last.get("clauses"), "message": result.message}
    if is_pair(run):
        row["plan_states"] = result.plan_states
    else:
        row.update(step_split(result.steps))
    return row


def child_main() -> None:
    """``python -m synth.bench.runner``: the same protocol, a run as JSON on stdin, lines on stdout."""
    exit_with_parent()
    run = json.loads(sys.stdin.read())
    real_stdout = sys.stdout
    sys.stdout = sys.stderr         # nothing but protocol lines on the real stdout

    def send(obj):
        real_stdout.write(_MARK + json.dumps(obj) + "\n")
        real_stdout.flush()
    try:
        _preload(run["encoding"], run.get("task", "divulged"))
        problem = _build(run)
    except Exception as e:
        send({"status": error_status(e)})
        return
    send({"ready": True, "world_vertices": len(problem.world.vertices)})
    send(_solve(run, problem))


# --------------------------------------------------------------------------- the parent

_EOF = object()


class ChildProcess:
    """``python -m synth.bench.runner`` fed one run on stdin; its protocol lines arrive on a queue.

    ``command`` replaces the child's arguments after the interpreter and
    ``root`` the directory put first on its ``PYTHONPATH`` (this synth's
    by default): ``benchmarks/scale.py`` runs another checkout's synth so.
    """

    def __init__(self, run: dict, command: Sequence[str] = ("-m", "synth.bench.runner"),
                 root: str | os.PathLike | None = None):
        self.err = tempfile.TemporaryFile()
        env = dict(os.environ)
        root = str(root or Path(__file__).resolve().parents[2])   # synth importable, installed or not
        env["PYTHONPATH"] = os.pathsep.join(p for p in (root, env.get("PYTHONPATH")) if p)
        env[PARENT_VARIABLE] = str(os.getpid())
        self.proc = subprocess.Popen([sys.executable, *command], stdin=subprocess.PIPE,
                                     stdout=subprocess.PIPE, stderr=self.err, text=True, env=env)
        self.q: queue.Queue = queue.Queue()
        self.proc.stdin.write(json.dumps(run))
        self.proc.stdin.close()
        threading.Thread(target=self._read, daemon=True).start()

    def _read(self) -> None:
        for line in self.proc.stdout:
            if line.startswith(_MARK):
                try:
                    self.q.put(json.loads(line[len(_MARK):]))
                except ValueError:
                    pass
        self.q.put(_EOF)

    def recv(self, timeout: float):
        try:
            return self.q.get(timeout=timeout)
        except queue.Empty:
            return None

    def exit_code(self):
        try:
            code = self.proc.wait(5)
        except subprocess.TimeoutExpired:
            return "still running"
        self.err.seek(0)
        tail = self.err.read().decode("utf-8", "replace").strip().splitlines()[-1:]
        return f"{code}" + (f"; {tail[0][:200]}" if tail else "")

    def kill(self) -> None:
        if self.proc.poll() is None:
            self.proc.kill()
        self.proc.wait()

    def close(self) -> None:
        self.kill()
        self.err.close()


def run_one(run: dict, grace_seconds: float | None = None) -> dict:
    """One run in its own process, killed past ``timeout`` + grace; a full row of :data:`FIELDS`."""
    row = {k: run.get(k) for k in row_fields(run)}
    row.update(states=None, optimal=None, within=None, verified=False, wall_seconds=None,
               cpu_seconds=None, max_rss_kib=None, variables=None, constraints=None,
               world_vertices=None, killed=False, message="")
    if is_pair(run):
        row["plan_states"] = None
    else:
        row.update(dict.fromkeys(SPLIT_FIELDS))
    limit = run["timeout"] + (grace(run["timeout"]) if grace_seconds is None else grace_seconds)
    try:
        child = ChildProcess(run)
    except Exception as e:
        row["status"] = error_status(e)
        return row
    try:
        msg = child.recv(STARTUP_LIMIT)
        if msg is None or msg is _EOF:
            row["status"] = ("error: the run did not start within "
                             f"{STARTUP_LIMIT:g} s" if msg is None else
                             f"error: the process died while starting (exit code "
                             f"{child.exit_code()})")
            return row
        if "ready" not in msg:
            row.update(msg)
            return row
        row["world_vertices"] = msg.get("world_vertices")
        t0 = time.monotonic()
        msg = child.recv(limit)
        if msg is None:
            child.kill()
            row.update(status="unknown", killed=True, wall_seconds=round(time.monotonic() - t0, 4),
                       message=f"killed: no answer within {limit:g} s "
                               f"(time limit {run['timeout']:g} s + grace)")
        elif msg is _EOF:
            row.update(status=f"error: the process died (exit code {child.exit_code()})",
                       wall_seconds=round(time.monotonic() - t0, 4))
        else:
            row.update(msg)
        return row
    finally:
        child.close()

