"""Benchmark sweeps of ``find_divulged``, ``find_pair`` and their baselines (MODEL §4, §4.3),
for ``synth bench``.

:func:`run_sweep` runs every (instance, configuration, repetition) of a
sweep, where an instance is (family, size, seed) of :data:`synth.bench.families.FAMILIES`
and a configuration is an encoding (one of :data:`synth.synthesis.divulged.ENCODINGS`,
``"baseline"``: :func:`synth.synthesis.baseline.exhaustive_divulged`, or
``"portfolio"``: :func:`synth.bench.portfolio.find_divulged_portfolio` with its
default configurations), a python-sat solver (``sat``) and an observer encoding
(``sat``, ``cpsat``: ``exact`` or ``cegar``, MODEL §4.1).  It writes

- ``out_dir/results.csv``: one row per run, the columns of :data:`~synth.bench.one_run.FIELDS`;
- ``out_dir/results.md``: a Markdown table, one row per instance and one
  column per configuration, each cell the median wall time and the size n of D
  (``> T s`` when the time limit T was reached);
- ``out_dir/time-<family>.png``: wall time against size, one line per
  encoding, log scale (needs matplotlib).

Tasks
-----
``task="divulged"`` (the default) times ``find_divulged`` for the family's
plan, as above.  ``task="pair"`` drops the plan and times
:func:`synth.synthesis.pairs.find_pair` (encodings ``sat``, ``cpsat``) against
the solver-free baselines of :mod:`synth.synthesis.pair_baselines`
(``baseline-policy``, ``baseline-enumerate``; their D searches use
``find_divulged``'s ``sat`` encoding), in one mode (``cover``, ``plan``,
``decoy``).  Its rows have the columns of :data:`PAIR_FIELDS` (``mode`` and
``plan_states`` too), its cells show |D| and |P| and whether the pair is
proven optimal, and ``results.md`` ends with the instances that only
find_pair answers and the time ratios of the baselines to find_pair.

Isolation and limits
--------------------
Every run has its own process (:mod:`synth.bench.one_run`): a fresh interpreter,
``python -m synth.bench.runner``, fed the run as JSON on stdin (like ``multiprocessing``'s ``spawn`` context,
but without re-importing the caller's ``__main__``, and allowed inside a
daemonic process such as a Dask worker, where ``multiprocessing`` may not
start children).  The child builds
the problem from (family, size, seed), reports that it is ready, and only
then does the clock start: ``timeout`` is passed to ``find_divulged`` (as a
deadline to the baseline; ``find_divulged`` runs with ``explain=False``, so a
``none`` is timed as the decision alone, without its explanation), and the parent kills the child if no answer
arrives within ``timeout`` + :func:`~synth.bench.one_run.grace` seconds (status ``unknown``,
``killed`` true).  The child measures its own wall time, CPU time
(``getrusage``: user + system, all threads and the processes it waited for,
such as a portfolio's, solve only), how that time splits between building
the models, the any-size decision and the size search (:func:`step_split`), and
peak resident memory (``ru_maxrss``, KiB on Linux; the whole child).  Any
exception in a run (an encoding that cannot be imported, a crash) becomes a
status ``error: …`` for that run; the sweep goes on.

``jobs`` runs that many children at once (threads in the parent each wait
for one child).  With ``scheduler`` (a ``tcp://`` address, a
``distributed.LocalCluster`` or a ``distributed.Client``) the runs are
submitted to a Dask cluster instead (``client.map(..., pure=False)``): the
worker function starts the child process, so each run is still isolated,
and the rows are the same.  The workers need synth installed.
"""

from __future__ import annotations

import csv
import os
import statistics
import sys
from collections.abc import Iterable, Mapping, Sequence
from concurrent.futures import ThreadPoolExecutor, as_completed
from pathlib import Path
from typing import Any

from synth.bench.families import FAMILIES
from synth.bench.one_run import (FIELDS, PAIR_FIELDS, child_main, error_status, is_pair,
                                 row_fields, run_one, step_split)
from synth.cluster import dask_client
from synth.encodings.registry import NAMES, Capability, check_solver, supporting
from synth.errors import InputError

__all__ = [
    "BENCH_ENCODINGS",
    "DEFAULT_ENCODINGS",
    "DEFAULT_SIZES",
    "PAIR_ENCODINGS",
    "PAIR_FIELDS",
    "TASKS",
    "QUICK",
    "plan_runs",
    "run_sweep",
    "step_split",
    "write_csv",
    "write_markdown",
    "write_plots",
]

#: Encodings a sweep accepts: the solver-based ones, the exhaustive baseline and the
#: portfolio (:func:`synth.bench.portfolio.find_divulged_portfolio`, its default race).
BENCH_ENCODINGS = NAMES + ("baseline", "portfolio")

#: Encodings of a sweep that names none (``synth bench`` and its ``--quick`` preset).
DEFAULT_ENCODINGS = NAMES + ("baseline",)

#: Encodings whose perfect-observer size search has an observer encoding (exact or cegar).
_OBSERVER_ENCODED = supporting(Capability.EXACT_OBSERVER)

#: What a sweep times: find_divulged for the family's plan, or find_pair without it.
TASKS = ("divulged", "pair")

#: Encodings of the ``pair`` task: find_pair's and the two solver-free baselines.
PAIR_ENCODINGS = supporting(Capability.PAIRS) + ("baseline-policy", "baseline-enumerate")

#: Sizes per family when none are given.
DEFAULT_SIZES = {"homes": (2, 3, 4), "grids": (2, 3, 4), "random": (4, 6, 8),
                 "corridors": (2, 3, 4), "feasible": (4, 6, 8)}

#: The ``synth bench --quick`` preset (about a minute and a half on two cores).
QUICK = {
    "families": ("homes", "grids", "random"),
    "sizes": {"homes": (2, 3), "grids": (2, 3), "random": (4, 5, 6)},
    "encodings": DEFAULT_ENCODINGS,
    "timeout": 10.0,
    "jobs": 2,
}

# --------------------------------------------------------------------------- planning

def _label(run: Mapping) -> str:
    """The configuration's column: the encoding, with the solver and observer encoding
    when the sweep has several."""
    parts = [run["solver"]] if run.get("solver_label") else []
    if run.get("observer_label"):
        parts.append(run["observer_encoding"])
    return run["encoding"] + (f" ({', '.join(parts)})" if parts else "")


def plan_runs(families: Sequence[str], sizes, encodings: Sequence[str],
              solvers: Sequence[str] | None = None, seeds: Sequence[int] = (0,),
              repeat: int = 1, timeout: float = 60, task: str = "divulged",
              mode: str = "cover",
              observer_encodings: Sequence[str] | None = None) -> list[dict]:
    """The runs of a sweep, validated: one dict per (instance, configuration, repetition).

    ``sizes`` is a sequence of ints (for every family) or a mapping family →
    sizes.  ``solvers`` applies to ``sat`` only (default: synth's default
    solver); ``observer_encodings`` (``exact``, ``cegar``) to ``sat`` and
    ``cpsat`` of the ``divulged`` task only (default: ``find_divulged``'s
    default, recorded as ""); the other encodings run once per instance and
    repetition.  ``task`` is one of :data:`TASKS`; for ``"pair"`` the
    encodings are those of :data:`PAIR_ENCODINGS`, ``mode`` that of
    ``find_pair`` (``divulge``), and each run carries ``task`` and ``mode``.
    Raises :class:`~synth.errors.InputError` for an unknown task, mode,
    family, encoding, solver or observer encoding, or a size, seed, repeat
    or timeout out of range.

    Examples
    --------
    >>> [(r["instance"], r["encoding"], r["mode"]) for r in plan_runs(
    ...     ["homes"], [2], ["sat", "baseline-policy"], task="pair", mode="decoy")]
    [('homes-2-0', 'sat', 'decoy'), ('homes-2-0', 'baseline-policy', 'decoy')]
    >>> runs = plan_runs(["corridors"], [2], ["sat", "ilp"], observer_encodings=["exact", "cegar"])
    >>> [(r["encoding"], r["observer_encoding"]) for r in runs]
    [('sat', 'exact'), ('sat', 'cegar'), ('ilp', '')]
    """
    from synth.synthesis.divulged import DEFAULT_SOLVER, OBSERVER_ENCODINGS
    from synth.synthesis.pairs import MODES

    if task not in TASKS:
        raise InputError(f"unknown task; choose from {', '.join(TASKS)}", key="--task",
                         value=task)
    if task == "pair" and mode not in MODES:
        raise InputError(f"unknown mode; choose from {', '.join(MODES)}", key="--divulge",
                         value=mode)
    allowed = PAIR_ENCODINGS if task == "pair" else BENCH_ENCODINGS
    families = list(families)
    if not families:
        raise InputError("give at least one family", key="--family")
    for f in families:
        if f not in FAMILIES:
            raise InputError(f"unknown family; choose from {', '.join(sorted(FAMILIES))}",
                             key="--family", value=f)
    encodings = list(encodings)
    if not encodings:
        raise InputError("give at least one encoding", key="--encodings")
    for e in encodings:
        if e not in allowed:
            raise InputError(f"unknown encoding{' for the pair task' if task == 'pair' else ''}"
                             f"; choose from {', '.join(allowed)}", key="--encodings", value=e)
    if len(set(encodings)) != len(encodings):
        raise InputError("an encoding is listed twice", key="--encodings", value=",".join(encodings))
    solvers = list(solvers) if solvers else [DEFAULT_SOLVER]
    for s in solvers:
        for e in supporting(Capability.SOLVERS):    # every run has its time limit
            check_solver(e, s, timed=True)
    observers = list(observer_encodings) if observer_encodings else [""]
    for o in observers:
        if o not in OBSERVER_ENCODINGS and o != "":
            raise InputError(f"unknown observer encoding; choose from "
                             f"{', '.join(OBSERVER_ENCODINGS)}",
                             key="--observer-encodings", value=o)
    if len(set(observers)) != len(observers):
        raise InputError("an observer encoding is listed twice", key="--observer-encodings",
                         value=",".join(observers))
    per_family = _sizes_per_family(families, sizes)
    seeds = list(seeds)
    if not seeds or any(not isinstance(s, int) or s < 0 for s in seeds):
        raise InputError("seeds must be integers ≥ 0", key="--seeds", value=seeds)
    if not isinstance(repeat, int) or repeat < 1:
        raise InputError("must be at least 1", key="--repeat", value=repeat)
    if timeout is None or not timeout > 0:
        raise InputError("must be a positive number of seconds", key="--timeout", value=timeout)
    several, several_observers = len(solvers) > 1, len(observers) > 1
    extra = {"task": task, "mode": mode} if task == "pair" else {}
    observed = () if task == "pair" else _OBSERVER_ENCODED
    solved = supporting(Capability.SOLVERS)
    runs = []
    for f in families:
        for size in per_family[f]:
            for seed in seeds:
                for e in encodings:
                    for s in (solvers if e in solved else [""]):
                        for o in (observers if e in observed else [""]):
                            for r in range(repeat):
                                run = {"instance": f"{f}-{size}-{seed}", "family": f,
                                       "size": size, "seed": seed, "encoding": e,
                                       "solver": s, "repetition": r, "timeout": float(timeout),
                                       "solver_label": several and e in solved, **extra}
                                if task != "pair":
                                    run.update(observer_encoding=o, observer_label=(
                                        several_observers and e in observed))
                                runs.append(run)
    return runs


def _sizes_per_family(families: list, sizes) -> dict:
    """family → its sizes (``sizes`` a sequence for every family, or a mapping family →
    sizes, a family not in it taking :data:`DEFAULT_SIZES`), each an int ≥ 1."""
    if isinstance(sizes, Mapping):
        per_family = {f: list(sizes.get(f, DEFAULT_SIZES.get(f, ()))) for f in families}
    else:
        per_family = {f: list(sizes) for f in families}
    for f, ss in per_family.items():
        if not ss:
            raise InputError(f"no sizes for family {f}", key="--sizes")
        for s in ss:
            if not isinstance(s, int) or s < 1:
                raise InputError("sizes must be integers ≥ 1", key="--sizes", value=s)
    return per_family


def _progress_bar(enabled: bool, total: int):
    from rich.console import Console
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        TextColumn,
        TimeElapsedColumn,
    )
    return Progress(TextColumn("[progress.description]{task.description}"), BarColumn(),
                    MofNCompleteColumn(), TimeElapsedColumn(),
                    console=Console(stderr=True), disable=not enabled, transient=False)


def _describe(row: Mapping) -> str:
    wall = row.get("wall_seconds")
    t = "" if wall is None else f" {wall:.2f} s"
    return f"{row['instance']} {row['encoding']}: {str(row['status'])[:40]}{t}"


def _execute_local(runs: list[dict], jobs: int, grace_seconds, tick) -> list[dict]:
    rows: list = [None] * len(runs)
    with ThreadPoolExecutor(max_workers=jobs) as pool:
        futures = {pool.submit(run_one, r, grace_seconds): i for i, r in enumerate(runs)}
        for f in as_completed(futures):
            i = futures[f]
            try:
                rows[i] = f.result()
            except Exception as e:      # pragma: no cover - run_one catches what it can
                rows[i] = _failed(runs[i], e)
            tick(rows[i])
    return rows


def _failed(run: Mapping, e: BaseException) -> dict:
    row = {k: run.get(k) for k in row_fields(run)}
    row.update(status=error_status(e), verified=False, killed=False, message="")
    return row


def _execute_dask(runs: list[dict], scheduler, grace_seconds, tick) -> list[dict]:
    rows: list = [None] * len(runs)
    with dask_client(scheduler) as client:
        from distributed import as_completed as dask_completed
        futures = client.map(run_one, runs, grace_seconds=grace_seconds, pure=False)
        index = {f.key: i for i, f in enumerate(futures)}
        for f in dask_completed(futures):
            i = index[f.key]
            try:
                rows[i] = f.result()
            except Exception as e:      # a worker that died, a missing synth on a worker
                rows[i] = _failed(runs[i], e)
            tick(rows[i])
    return rows


def run_sweep(family: str | Sequence[str], sizes, encodings: Sequence[str],
              solvers: Sequence[str] | None = None, timeout: float = 60, repeat: int = 1,
              jobs: int = 1, out_dir: str | os.PathLike = "bench-out", scheduler: Any = None,
              seeds: Sequence[int] = (0,), progress: bool = True,
              grace_seconds: float | None = None, task: str = "divulged",
              mode: str = "cover",
              observer_encodings: Sequence[str] | None = None) -> list[dict]:
    """Run a benchmark sweep and write ``results.csv``, ``results.md`` and the plots.

    Parameters
    ----------
    family : str or sequence of str
        Keys of :data:`synth.bench.families.FAMILIES`.
    sizes : sequence of int, or mapping family → sequence of int
    encodings : sequence of str
        Of :data:`BENCH_ENCODINGS` (``"baseline"``: the solver-free search;
        ``"portfolio"``: the default race of configurations), or of
        :data:`PAIR_ENCODINGS` for the ``pair`` task.
    solvers : sequence of str, optional
        python-sat solvers for ``sat``: one run per solver (default: the
        default solver).  The other encodings ignore it.
    timeout : float
        Seconds per run; a run is killed at ``timeout`` + :func:`~synth.bench.one_run.grace`.
    repeat : int
        Repetitions of every run.
    jobs : int
        Runs at once, locally (ignored with ``scheduler``).
    out_dir : path
        Created if missing; ``results.csv``, ``results.md``, ``time-<family>.png``.
    scheduler : str, LocalCluster or Client, optional
        Run on this Dask cluster instead.
    seeds : sequence of int
        Seeds of every family's generator.
    progress : bool
        A rich progress bar on stderr.
    grace_seconds : float, optional
        Overrides :func:`~synth.bench.one_run.grace` (tests).
    task : {"divulged", "pair"}
        What is timed (:data:`TASKS`): ``find_divulged`` for the family's
        plan, or ``find_pair`` and its baselines without it.
    mode : {"cover", "plan", "decoy"}
        The ``pair`` task's mode (``find_pair``'s ``divulge``).
    observer_encodings : sequence of str, optional
        ``exact``, ``cegar`` for ``sat`` and ``cpsat``: one run each (default:
        ``find_divulged``'s default).  The other encodings ignore it.

    Returns
    -------
    list of dict
        One row per run (the keys of :data:`~synth.bench.one_run.FIELDS`, or :data:`PAIR_FIELDS`
        for the ``pair`` task), in sweep order.
    """
    families = [family] if isinstance(family, str) else list(family)
    runs = plan_runs(families, sizes, encodings, solvers, seeds, repeat, timeout, task, mode,
                     observer_encodings)
    if not isinstance(jobs, int) or jobs < 1:
        raise InputError("must be at least 1", key="--jobs", value=jobs)
    out = Path(out_dir)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise InputError(f"cannot create the output directory: {e.strerror or e}",
                         file=str(out)) from None
    labels = {id(r): _label(r) for r in runs}
    with _progress_bar(progress, len(runs)) as bar:
        task = bar.add_task(f"{len(runs)} runs", total=len(runs))

        def tick(row):
            bar.update(task, advance=1, description=_describe(row))
        if scheduler is not None:
            rows = _execute_dask(runs, scheduler, grace_seconds, tick)
        else:
            rows = _execute_local(runs, jobs, grace_seconds, tick)
    for run, row in zip(runs, rows):
        row["_label"] = labels[id(run)]
    write_csv(rows, out / "results.csv")
    write_markdown(rows, out / "results.md")
    write_plots(rows, out)
    for row in rows:
        row.pop("_label", None)
    return rows


# --------------------------------------------------------------------------- reports

def write_csv(rows: Iterable[Mapping], path: str | os.PathLike) -> Path:
    """``results.csv``: the columns of :data:`~synth.bench.one_run.FIELDS` (:data:`PAIR_FIELDS` for rows of the
    ``pair`` task), one row per run."""
    path = Path(path)
    rows = list(rows)
    fields = PAIR_FIELDS if any(is_pair(r) for r in rows) else FIELDS
    with open(path, "w", newline="", encoding="utf-8") as f:
        w = csv.DictWriter(f, fieldnames=fields, extrasaction="ignore")
        w.writeheader()
        for row in rows:
            w.writerow({k: "" if row.get(k) is None else row.get(k) for k in fields})
    return path


def _censored(row: Mapping) -> bool:
    """The run reached its time limit.  find_pair's ``unknown`` always means that (a
    solver's own limit may stop it a little early), but a ``pair`` baseline may also
    give up before the limit (incomplete), which is no censoring."""
    if not is_pair(row) or not str(row["encoding"]).startswith("baseline-"):
        return row["status"] == "unknown"
    return row["status"] == "unknown" and (
        bool(row.get("killed")) or row.get("wall_seconds") in (None, "")
        or float(row["wall_seconds"]) >= float(row["timeout"]))


def _ok(row: Mapping) -> bool:
    return row["status"] in ("found", "none")


def _cell(rows: list[Mapping]) -> str:
    """One table cell: the runs of one (instance, encoding) over the repetitions."""
    if not rows:
        return "—"
    if any(str(r["status"]).startswith("error") for r in rows):
        return "error"
    if any(_censored(r) for r in rows):
        return f"> {rows[0]['timeout']:g} s"
    t = statistics.median(float(r["wall_seconds"]) for r in rows)
    r = rows[0]
    if is_pair(r):
        return f"{t:.2f} s, {_pair_answer(r)}"
    what = f"n = {r['states']}" if r["status"] == "found" else "none"
    if r["status"] == "none" and r.get("within") not in (None, "", "any"):
        what = f"none ≤ {r['within']}"
    return f"{t:.2f} s, {what}"


def _pair_answer(r: Mapping) -> str:
    """A ``pair`` cell's answer: |D| and |P| (``opt.``: proven optimal), none, or no answer."""
    if r["status"] == "found":
        opt = str(r.get("optimal")) in ("True", "true", "1")
        return f"D {r['states']}, P {r['plan_states']}" + (" opt." if opt else "")
    if r["status"] == "none":
        within = r.get("within")
        return "none" if within in (None, "", "any") else f"none ≤ {within}"
    return "no answer"


def _pair_summary(rows: list[Mapping], labels: list[str]) -> list[str]:
    """The lines after a ``pair`` table: instances only find_pair answers, the pairs
    where it has the smaller D, and the time ratios baseline / find_pair."""
    def lab(r):
        return r.get("_label") or r["encoding"]
    joint = [x for x in labels if not x.startswith("baseline")]
    bases = [x for x in labels if x.startswith("baseline")]
    by: dict = {}
    for r in rows:
        by.setdefault(r["instance"], {}).setdefault(lab(r), []).append(r)

    def found(cell):
        return bool(cell) and all(r["status"] == "found" for r in cell)

    def answered(cell):
        return bool(cell) and all(r["status"] in ("found", "none") for r in cell)

    def seconds(cell):
        return statistics.median(float(r["wall_seconds"]) for r in cell)

    only, smaller = [], []
    for name, cells in by.items():
        fp = [cells[x] for x in joint if answered(cells.get(x))]
        if fp and not any(answered(cells.get(b)) for b in bases):
            only.append(f"{name} ({_pair_answer(fp[0][0])})")
        fp = [c for c in fp if found(c)]
        if not fp:
            continue
        least = min(int(c[0]["states"]) for c in fp)
        worse = [b for b in bases if found(cells.get(b))
                 and int(cells[b][0]["states"]) > least]
        if worse:
            smaller.append(f"{name} ({', '.join(worse)})")
    lines = ["", "Only find_pair answers (a pair found, or none proven, by a joint encoding "
                 "and by no baseline): " + (", ".join(only) if only else "no instance") + ".",
             "", "find_pair finds a smaller D than the baseline: "
             + (", ".join(smaller) if smaller else "no instance") + "."]
    ratio_rows = []
    for b in bases:
        for j in joint:
            ratios = [seconds(cells[b]) / max(seconds(cells[j]), 1e-3) for cells in by.values()
                      if found(cells.get(b)) and found(cells.get(j))]
            if ratios:
                ratio_rows.append(f"| {b} / {j} | {len(ratios)} | {statistics.median(ratios):.2g}"
                                  f" | {min(ratios):.2g} | {max(ratios):.2g} |")
    if ratio_rows:
        lines += ["", "Time of a baseline over the time of find_pair, on the instances both "
                      "found a pair for:", "",
                  "| ratio | instances | median | min | max |", "|---|--:|--:|--:|--:|",
                  *ratio_rows]
    return lines


def _labels_in_order(rows: list[Mapping]) -> list[str]:
    labels: list = []
    for r in rows:
        lab = r.get("_label") or r["encoding"]
        if lab not in labels:
            labels.append(lab)
    return labels


def write_markdown(rows: Sequence[Mapping], path: str | os.PathLike) -> Path:
    """``results.md``: one row per instance, one column per encoding (time and n of D)."""
    rows = list(rows)
    labels = _labels_in_order(rows)
    instances: dict = {}
    for r in rows:
        instances.setdefault(r["instance"], []).append(r)
    timeouts = sorted({r["timeout"] for r in rows})
    reps = max((int(r["repetition"]) for r in rows), default=0) + 1
    lines = ["| instance | family | size | seed | world vertices | " + " | ".join(labels) + " |",
             "|---|---|--:|--:|--:|" + "--:|" * len(labels)]
    for name, rs in instances.items():
        r0 = rs[0]
        wv = next((r["world_vertices"] for r in rs if r.get("world_vertices") is not None), "")
        cells = [_cell([r for r in rs if (r.get("_label") or r["encoding"]) == lab])
                 for lab in labels]
        lines.append(f"| {name} | {r0['family']} | {r0['size']} | {r0['seed']} | {wv} | "
                     + " | ".join(cells) + " |")
    limit = ", ".join(f"{t:g}" for t in timeouts)
    if any(is_pair(r) for r in rows):
        modes = ", ".join(sorted({str(r.get("mode")) for r in rows if is_pair(r)}))
        lines += ["", f"find-pair, mode {modes}: wall-clock seconds "
                      f"({'median of ' + str(reps) + ' runs' if reps > 1 else 'one run'} each, "
                      f"own process), the number of vertices of D and of P (\"opt.\": proven "
                      f"optimal, fewest D vertices, then fewest P vertices); \"none\": proven "
                      f"that no pair exists (\"none ≤ k\": none with a D of at most k "
                      f"vertices); \"no answer\": an incomplete baseline gave up before the "
                      f"limit; \"> T s\": time limit T = {limit} s reached; \"error\": the "
                      f"run failed (see results.csv)."]
        lines += _pair_summary(rows, labels)
        Path(path).write_text("\n".join(lines) + "\n", encoding="utf-8")
        return Path(path)
    lines += ["", f"Wall-clock seconds ({'median of ' + str(reps) + ' runs' if reps > 1 else 'one run'}"
              f" each, own process) and the number of vertices n of the smallest D found; "
              f"\"none\": proven that no D exists (\"none ≤ k\": none with at most k vertices); "
              f"\"> T s\": time limit T = {limit} s reached; \"error\": the run failed (see "
              f"results.csv)."]
    Path(path).write_text("\n".join(lines) + "\n", encoding="utf-8")
    return Path(path)


def write_plots(rows: Sequence[Mapping], out_dir: str | os.PathLike) -> list[Path]:
    """``time-<family>.png``: wall time against size, one line per encoding, log y.

    Runs at the time limit are drawn at the limit with hollow markers;
    failed runs are left out.  Returns the files written ([] without
    matplotlib).
    """
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        sys.stderr.write("synth: warning: matplotlib is missing, no plots "
                         "(pip install 'synth[bench]')\n")
        return []
    rows = list(rows)
    paths = []
    labels = _labels_in_order(rows)
    markers = "osD^vP*X"
    families: list = []
    for r in rows:
        if r["family"] not in families:
            families.append(r["family"])
    for fam in families:
        fr = [r for r in rows if r["family"] == fam]
        fig, ax = plt.subplots(figsize=(6, 4))
        limit = max(float(r["timeout"]) for r in fr)
        for k, lab in enumerate(labels):
            xs, ys, cx, cy = [], [], [], []
            for size in sorted({int(r["size"]) for r in fr}):
                rs = [r for r in fr if int(r["size"]) == size
                      and (r.get("_label") or r["encoding"]) == lab]
                done = [r for r in rs if _ok(r)]
                if any(_censored(r) for r in rs):
                    cx.append(size)
                    cy.append(float(rs[0]["timeout"]))
                elif done:
                    xs.append(size)
                    ys.append(max(1e-3, statistics.median(float(r["wall_seconds"])
                                                          for r in done)))
            if not xs and not cx:
                continue
            m = markers[k % len(markers)]
            line, = ax.plot(xs, ys, marker=m, label=lab)
            if cx:
                allx = sorted(xs + cx)
                ally = [dict(zip(xs + cx, ys + cy))[x] for x in allx]
                ax.plot(allx, ally, color=line.get_color(), alpha=0.35)
                ax.plot(cx, cy, linestyle="none", marker=m, markerfacecolor="none",
                        color=line.get_color())
        ax.axhline(limit, color="grey", linestyle=":", linewidth=1, label="time limit")
        ax.set_yscale("log")
        ax.set_xlabel("size")
        ax.set_ylabel("wall time (s)")
        ax.set_title(f"{'find-pair' if any(is_pair(r) for r in fr) else 'find-divulged'} "
                     f"on {fam}")
        ax.set_xticks(sorted({int(r["size"]) for r in fr}))
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize="small")
        fig.tight_layout()
        p = Path(out_dir) / f"time-{fam}.png"
        fig.savefig(p, dpi=150)
        plt.close(fig)
        paths.append(p)
    return paths


if __name__ == "__main__":     # a run's child (synth.bench.one_run.ChildProcess)
    child_main()
