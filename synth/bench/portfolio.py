"""A portfolio: several configurations of ``find_divulged`` race; the first verified answer wins.

Each configuration (an encoding, a python-sat solver, a way to model the
perfect observer) runs ``find_divulged`` in a process of its own, locally or
on a Dask cluster; the first answer that is complete (``found``, verified
again here by :func:`synth.inference.verify.verify`, or ``none``) wins, and
the others are cancelled: local processes are killed; on Dask, each task
runs its configuration in a child process that it kills when the
portfolio's cancellation event is set.  Every configuration computes the
same thing (the smallest D, or a proof that there is none), so which one
wins only changes the time.

Classes
-------
PortfolioConfig

Functions
---------
find_divulged_portfolio, run_config

Data
----
DEFAULT_CONFIGS
"""

from __future__ import annotations

import dataclasses
import json
import os
import queue
import subprocess
import sys
import threading
import time
import uuid
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Mapping, Sequence

from synth.bench.children import PARENT_VARIABLE, exit_with_parent
from synth.cluster import dask_client
from synth.encodings.registry import NAMES, check_solver
from synth.status import Status
from synth.errors import InputError, VerificationError
from synth.files.io import pgraph_from_json, problem_from_json, problem_to_json, tune_collector
from synth.inference.verify import verify
from synth.synthesis.divulged import Result, find_divulged
from synth.synthesis.options import DivulgedOptions

__all__ = ["PortfolioConfig", "DEFAULT_CONFIGS", "find_divulged_portfolio", "run_config"]


@dataclass(frozen=True)
class PortfolioConfig:
    """One configuration of a portfolio: the ``find_divulged`` options it sets (MODEL §4);
    None leaves an option at ``find_divulged``'s default.  Its ``name`` (the set ones
    joined by ``/``, e.g. ``sat/cadical195/cegar``) is the winner's ``encoding``.

    >>> PortfolioConfig("cpsat", observer_encoding="exact").name
    'cpsat/exact'
    >>> PortfolioConfig.of({"encoding": "sat", "solver": "minisat22"}).options()
    {'encoding': 'sat', 'solver': 'minisat22'}
    """

    encoding: str | None = None
    solver: str | None = None
    observer_encoding: str | None = None

    @classmethod
    def of(cls, config: "PortfolioConfig | Mapping") -> "PortfolioConfig":
        """``config`` itself, or the configuration a mapping of the same keys names."""
        return config if isinstance(config, cls) else cls(**config)

    def options(self) -> dict:
        """The options set, as ``find_divulged`` keywords (what a child receives as JSON)."""
        return {k: v for k, v in dataclasses.asdict(self).items() if v is not None}

    @property
    def name(self) -> str:
        return "/".join(str(v) for v in self.options().values() if v)


#: The configurations raced by default, in order of preference (the first
#: ``os.cpu_count()`` of them, at least two, race locally).
DEFAULT_CONFIGS: tuple[PortfolioConfig, ...] = (
    PortfolioConfig("sat", "glucose4", "cegar"),
    PortfolioConfig("sat", "minisat22", "cegar"),
    PortfolioConfig("sat", "cadical195", "cegar"),
    PortfolioConfig("cpsat", observer_encoding="cegar"),
    PortfolioConfig("sat", "glucose4", "exact"),
)
_MARK = "@@synth-portfolio "
_GRACE = 5.0          # seconds after the time limit before a silent child is killed


def _child_env() -> dict:
    env = dict(os.environ)
    root = str(Path(__file__).resolve().parents[2])      # synth importable, installed or not
    env["PYTHONPATH"] = os.pathsep.join(p for p in (root, env.get("PYTHONPATH")) if p)
    return env


def _result_from_json(obj: Mapping) -> Result:
    D = obj.get("divulged")
    fields = {f.name for f in dataclasses.fields(Result)}
    kw = {k: v for k, v in obj.items() if k in fields}
    kw["divulged"] = None if D is None else pgraph_from_json(D)
    kw["explanation"] = tuple(kw.get("explanation", ()))
    kw["steps"] = tuple(kw.get("steps", ()))
    return Result(**kw)


def run_config(problem_json: Mapping, config: Mapping, options: Mapping) -> dict:
    """Run one configuration in this process; the answer as ``Result.to_json()``."""
    problem = problem_from_json(problem_json)
    r = find_divulged(problem, options=DivulgedOptions(**{**options, **config}))
    return r.to_json()


def _child_main() -> None:
    """``python -m synth.bench.portfolio``: one run as JSON on stdin, its answer on stdout
    (with the console script's collector thresholds, :func:`synth.files.io.tune_collector`)."""
    exit_with_parent()              # a killed portfolio (any signal) leaves no child behind
    tune_collector()
    job = json.loads(sys.stdin.read())
    real = sys.stdout
    sys.stdout = sys.stderr
    try:
        out = run_config(job["problem"], job["config"], job["options"])
    except Exception as e:                 # reported, not raised: the race goes on
        out = {"status": "error", "message": f"{type(e).__name__}: {e}"}
    real.write(_MARK + json.dumps(out) + "\n")
    real.flush()


def _start_child(job: Mapping) -> subprocess.Popen:
    env = {**_child_env(), PARENT_VARIABLE: str(os.getpid())}   # watched: this process
    p = subprocess.Popen([sys.executable, "-m", "synth.bench.portfolio"],
                         stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                         stderr=subprocess.DEVNULL, text=True, env=env)
    p.stdin.write(json.dumps(job))
    p.stdin.close()
    return p


def _read_answer(p: subprocess.Popen) -> dict | None:
    for line in p.stdout:
        if line.startswith(_MARK):
            return json.loads(line[len(_MARK):])
    return None


def _dask_task(job: Mapping, event_name: str) -> dict | None:
    """On a Dask worker: run the job in a child process; kill it if the race is over."""
    from distributed import Event
    done = Event(event_name)
    p = _start_child(job)
    box: list = []
    reader = threading.Thread(target=lambda: box.append(_read_answer(p)), daemon=True)
    reader.start()
    while reader.is_alive():
        reader.join(0.2)
        if reader.is_alive() and done.is_set():
            p.kill()
            p.wait()
            return None
    p.wait()
    return box[0] if box else None


def _complete(answer: Mapping | None) -> bool:
    return bool(answer) and answer.get("status") in ("found", "none")


def find_divulged_portfolio(problem, *, configs: Sequence[PortfolioConfig | Mapping] | None = None,
                            timeout: float | None = None, scheduler: Any = None,
                            progress: Callable[[str], None] | None = None,
                            **options) -> Result:
    """Race configurations of :func:`synth.synthesis.divulged.find_divulged` (MODEL §4).

    Parameters
    ----------
    problem : Problem
    configs : sequence of :class:`PortfolioConfig` or mappings, optional
        Each the ``find_divulged`` keywords it sets (``encoding``, ``solver``,
        ``observer_encoding``; a mapping of those keys is turned into a
        :class:`PortfolioConfig`); default: the first max(2, cpu count) of
        :data:`DEFAULT_CONFIGS` locally, all of them on a cluster.
    timeout : float, optional
        Seconds for every configuration; no complete answer by then: the
        best ``unknown`` (the one with the most proven).
    scheduler : str, ``distributed.LocalCluster`` or ``distributed.Client``, optional
        Race on this Dask cluster instead of local processes.
    **options
        Further ``find_divulged`` keywords (``max_states``, ``plausible``,
        ``allow_equal``, ...), the same for every configuration.

    Returns
    -------
    Result
        The winner's answer (its ``encoding`` names the winning
        configuration, e.g. ``sat/cadical195/cegar``); a found D has been
        verified again in this process.
    """
    say = progress or (lambda _m: None)
    t0 = time.monotonic()
    if configs is None:
        k = len(DEFAULT_CONFIGS) if scheduler is not None else max(2, os.cpu_count() or 1)
        configs = DEFAULT_CONFIGS[:k]
    configs = [PortfolioConfig.of(c) for c in configs]
    if not configs:
        raise InputError("a portfolio needs at least one configuration", key="--portfolio",
                         value=[])
    for c in configs:            # bad names fail here, not in a child
        check_solver(c.encoding or NAMES[0], c.solver, timed=timeout is not None)
    options = {**options, "timeout": timeout, "explain": options.get("explain", True)}
    options.pop("progress", None)
    problem_json = problem_to_json(problem)
    jobs = [{"problem": problem_json, "config": c.options(), "options": options}
            for c in configs]
    say(f"portfolio: {', '.join(c.name for c in configs)}")
    if scheduler is None:
        answers = _race_local(jobs, timeout)
    else:
        answers = _race_dask(jobs, scheduler)
    for name, answer in answers:
        say(f"portfolio: {name}: {answer.get('status') if answer else 'cancelled'}")
    winner = next(((n, a) for n, a in answers if _complete(a)), None)
    if winner is None:
        unknowns = [(n, a) for n, a in answers if a and a.get("status") == Status.UNKNOWN]
        if not unknowns:
            errors = "; ".join(f"{n}: {a.get('message')}" for n, a in answers if a)
            raise VerificationError(f"no configuration of the portfolio answered ({errors})")
        winner = max(unknowns, key=lambda na: na[1].get("impossible_below", 1))
    name, answer = winner
    r = _result_from_json(answer)
    if r.divulged is not None:
        ver = verify(problem, r.divulged, plausible=options.get("plausible", False),
                     allow_equal=options.get("allow_equal", False), witnesses=False)
        if not ver.ok:
            raise VerificationError(f"the portfolio's winner {name} returned a D that fails "
                                    f"{', '.join(ver.failures)}")
    return dataclasses.replace(r, encoding=name, seconds=time.monotonic() - t0,
                               message=(r.message + "; " if r.message else "")
                               + f"portfolio of {len(configs)}, won by {name}")


def _race_local(jobs: list, timeout: float | None) -> list:
    """Start every job; stop at the first complete answer; kill the rest."""
    answers: queue.Queue = queue.Queue()
    procs = []
    for i, job in enumerate(jobs):
        p = _start_child(job)
        procs.append(p)
        threading.Thread(target=lambda i=i, p=p: answers.put((i, _read_answer(p))),
                         daemon=True).start()
    got: dict = {}
    limit = None if timeout is None else time.monotonic() + timeout + _GRACE
    try:
        while len(got) < len(jobs):
            wait = None if limit is None else max(limit - time.monotonic(), 0)
            try:
                i, a = answers.get(timeout=wait)
            except queue.Empty:
                break
            got[i] = a
            if _complete(a):
                break
    finally:
        for p in procs:
            if p.poll() is None:
                p.kill()
            p.wait()
    return [(PortfolioConfig.of(job["config"]).name, got.get(i)) for i, job in enumerate(jobs)]


def _race_dask(jobs: list, scheduler) -> list:
    got: dict = {}
    with dask_client(scheduler) as client:
        from distributed import Event
        from distributed import as_completed as dask_completed
        event_name = f"synth-portfolio-{uuid.uuid4().hex}"
        done = Event(event_name, client=client)
        futures = [client.submit(_dask_task, job, event_name, pure=False) for job in jobs]
        index = {f.key: i for i, f in enumerate(futures)}
        for f in dask_completed(futures):
            i = index[f.key]
            try:
                got[i] = f.result()
            except Exception as e:
                got[i] = {"status": "error", "message": f"{type(e).__name__}: {e}"}
            if _complete(got[i]):
                break
        done.set()
        for f in futures:
            f.cancel()
    return [(PortfolioConfig.of(job["config"]).name, got.get(i)) for i, job in enumerate(jobs)]


if __name__ == "__main__":  # pragma: no cover - the child process
    _child_main()
