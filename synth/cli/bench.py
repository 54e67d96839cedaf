"""The benchmark commands: ``bench`` (sweeps of find-divulged or find-pair over
problem families, MODEL §7) and ``generate`` (a family's problems as problem
files, MODEL §5).

Their list options take several values after one flag (``--sizes 2 3 4``),
commas (``2,3``) and ranges (``2-4``): :class:`ListOptions`, :func:`split`
and :func:`ints`.

Deferred import: :mod:`synth.bench.runner` (csv, logging, statistics,
concurrent.futures: about 10–20 ms) is imported by ``bench`` when it runs,
not by every ``synth`` command.
"""

import re
from pathlib import Path
from typing import List, Optional

import typer

import synth.bench.families as families
from synth.cli.common import (EXIT_OK, JSON_OPTION, emit_json, flag, guard, number,
                              timeout_option, writable_folder)
from synth.cli.output import out, say, t, titled
from synth.cli.root import Command
from synth.errors import InputError
from synth.files.limits import MAX_INT_DIGITS, SHOWN, short

__all__ = ["bench", "generate", "ListOptions", "split", "ints"]

_INTS = re.compile(r"^\d+(-\d+)?(,\d+(-\d+)?)*,?$")


class ListOptions(Command):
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


def split(values: Optional[List[str]]) -> List[str]:
    """Repeated and comma-separated option values as one flat list."""
    items: List[str] = []
    for v in values or []:
        items += [x.strip() for x in str(v).split(",") if x.strip()]
    return items


def ints(values: Optional[List[str]], option: str, least: int) -> List[int]:
    """``2 3``, ``2,3`` and ranges ``2-4`` as a list of integers ≥ ``least``."""
    out_: List[int] = []
    for item in split(values):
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


_B_FAMILY = typer.Option(
    None, "--family", metavar="F", show_default="homes, grids, random",
    help="Problem family (homes, grids, corridors, random); repeat it or give several.")
_B_SIZES = typer.Option(None, "--sizes", metavar="N...",
                        show_default="homes/grids/corridors 2-4, random 4,6,8",
                        help="Sizes, e.g. '--sizes 2 3 4', '2,3' or '2-4'.")
_B_SEEDS = typer.Option(None, "--seeds", metavar="S...", show_default="0",
                        help="Generator seeds.")
_B_TASK = typer.Option(
    "divulged", "--task", metavar="T",
    help="divulged: find-divulged for the family's plan; pair: find-pair and its "
         "baselines, the plan dropped.")
_B_DIVULGE = typer.Option(None, "--divulge", metavar="MODE", show_default="cover",
                          help="With --task pair: cover, plan or decoy (as for find-pair).")
_B_ENCODINGS = typer.Option(
    None, "--encodings", metavar="E,...",
    show_default="sat, cpsat, ilp, baseline; for pair: sat, cpsat, baseline-policy, "
                 "baseline-enumerate",
    help="Comma-separated: sat, cpsat, ilp, baseline, portfolio (the default race of "
         "find-divulged --portfolio); for --task pair: sat, cpsat, baseline-policy, "
         "baseline-enumerate.")
_B_SOLVERS = typer.Option(None, "--solvers", metavar="NAME,...", show_default="glucose4",
                          help="python-sat solvers for the sat encoding, one run each.")
_B_OBSERVER_ENCODINGS = typer.Option(
    None, "--observer-encodings", metavar="O,...", show_default="find-divulged's default",
    help="Comma-separated: exact, cegar; the perfect observer's size search in sat and "
         "cpsat, one run each.")
_B_TIMEOUT = timeout_option("Seconds per run (> 0); a run is killed a grace period later.",
                            show_default="60")
_B_REPEAT = typer.Option(None, "--repeat", metavar="R", show_default="1",
                         parser=lambda s: number(s, "--repeat", int, 1),
                         help="Repetitions of every run.")
_B_JOBS = typer.Option(None, "--jobs", "-j", metavar="N", show_default="1",
                       parser=lambda s: number(s, "--jobs", int, 1),
                       help="Runs at once, each in its own process.")
_B_OUT = typer.Option("bench-out", "--out", "-o", metavar="DIR",
                      help="Directory for results.csv, results.md and time-<family>.png.")
_B_SCHEDULER = typer.Option(None, "--scheduler", metavar="ADDRESS",
                            show_default="none: run locally",
                            help="Run on this Dask scheduler (tcp://host:port) instead of "
                                 "locally.")
_B_QUICK = flag("--quick", "A small preset (homes 2-3, grids 2-3, random 4-6; all encodings; "
                           "10 s; 2 jobs); options given override it.")


def bench(
    family: Optional[List[str]] = _B_FAMILY,
    sizes: Optional[List[str]] = _B_SIZES,
    seeds: Optional[List[str]] = _B_SEEDS,
    task: str = _B_TASK,
    divulge: Optional[str] = _B_DIVULGE,
    encodings: Optional[List[str]] = _B_ENCODINGS,
    solvers: Optional[List[str]] = _B_SOLVERS,
    observer_encodings: Optional[List[str]] = _B_OBSERVER_ENCODINGS,
    timeout: Optional[float] = _B_TIMEOUT,
    repeat: Optional[int] = _B_REPEAT,
    jobs: Optional[int] = _B_JOBS,
    out_dir: str = _B_OUT,
    scheduler: Optional[str] = _B_SCHEDULER,
    quick: bool = _B_QUICK,
    json_out: bool = JSON_OPTION,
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
    with guard():
        writable_folder(out_dir, "--out")
        import synth.bench.runner as bench_mod      # deferred: see the module docstring
        if divulge is not None and task != "pair":
            raise InputError("only with --task pair", key="--divulge", value=divulge)
        preset = dict(bench_mod.QUICK) if quick else {}
        if task == "pair":
            preset["encodings"] = bench_mod.PAIR_ENCODINGS
        fams = split(family) or list(preset.get("families", ("homes", "grids", "random")))
        size_list = ints(sizes, "--sizes", 1)
        size_arg = size_list or dict(preset.get("sizes", bench_mod.DEFAULT_SIZES))
        default = bench_mod.PAIR_ENCODINGS if task == "pair" else bench_mod.DEFAULT_ENCODINGS
        encs = split(encodings) or list(preset.get("encodings", default))
        rows = bench_mod.run_sweep(
            fams, size_arg, encs, solvers=split(solvers) or None,
            timeout=timeout if timeout is not None else preset.get("timeout", 60.0),
            repeat=repeat or 1, jobs=jobs or preset.get("jobs", 1), out_dir=out_dir,
            scheduler=scheduler, seeds=ints(seeds, "--seeds", 0) or [0],
            progress=True, task=task, mode=divulge or "cover",
            observer_encodings=split(observer_encodings) or None)
        files = [str(Path(out_dir) / "results.csv"), str(Path(out_dir) / "results.md")]
        files += sorted(str(p) for p in Path(out_dir).glob("time-*.png")
                        if p.stem[len("time-"):] in set(fams))
        if json_out:
            emit_json({"out": out_dir, "files": files, "runs": rows})
        else:
            _bench_human(rows, files)
    raise typer.Exit(EXIT_OK)


def _bench_human(rows, files: List[str]) -> None:
    table = titled(f"Benchmark ({len(rows)} runs)")
    pair = any("plan_states" in r for r in rows)
    columns = ("instance", "encoding", "status", "n") + (("P",) if pair else ()) + \
        ("seconds", "CPU s", "MiB")
    for c in columns:
        table.add_column(c, justify="left" if c in ("instance", "encoding", "status")
                         else "right")

    def fmt(v, f: str) -> str:
        return "" if v is None else f.format(v)

    for r in rows:
        extra = [x for x in (r["solver"], r.get("observer_encoding")) if x]
        enc = r["encoding"] + (f" ({', '.join(extra)})" if extra else "")
        status = "killed" if r.get("killed") else str(r["status"])
        table.add_row(t(r["instance"]), t(enc), t(status[:60]), t(fmt(r["states"], "{}")),
                      *([t(fmt(r["plan_states"], "{}"))] if pair else []),
                      t(fmt(r["wall_seconds"], "{:.2f}")), t(fmt(r["cpu_seconds"], "{:.2f}")),
                      t(fmt(None if r["max_rss_kib"] is None else r["max_rss_kib"] / 1024,
                            "{:.0f}")))
    out.print(table)
    errors = sum(str(r["status"]).startswith("error") for r in rows)
    if errors:
        say(f"{errors} run(s) failed; see the status and message columns of results.csv",
            "yellow")
    for f in files:
        say(f"wrote {f}")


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
    json_out: bool = JSON_OPTION,
) -> None:
    """Write problems of a family as problem files (docs/MODEL.md §5), one directory per
    (size, seed).

    Exit 0; 2 on an unknown family or a size the family does not have.
    """
    with guard():
        writable_folder(output, "--output")
        if family not in families.FAMILIES:
            raise InputError(f"unknown family; choose from {', '.join(sorted(families.FAMILIES))}",
                             key="FAMILY", value=family)
        sizes_ = ints(size, "--size", 1)
        seeds_ = ints(seed, "--seed", 0) or [0]
        try:
            paths = families.generate(family, sizes_, seeds_, output)
        except ValueError as e:
            raise InputError(f"cannot generate this {family} problem: {e}", key="--size") from None
        except OSError as e:
            raise InputError(f"cannot write the problems: {e.strerror or e}",
                             file=output) from None
        if json_out:
            emit_json({"family": family, "problems": [str(p) for p in paths]})
        else:
            for p in paths:
                say(f"wrote {p}")
    raise typer.Exit(EXIT_OK)
