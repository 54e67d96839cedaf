"""Time ``synth import-pddl`` on a scalable FOND domain, against the tests' naive expansion.

Run by hand from the repository root (never by CI):

    python benchmarks/pddl_import.py [--domain doors|tiretrail] [--doors 5 6 7 8 9]
                                     [--limit-doors 10] [--repeat 3]
                                     [--out benchmarks/results/pddl_import.md]

The domain: a hub room and k rooms, each behind its own door that may turn
out locked the first time the robot tries it (``oneof``), with a passage
back to the hub.  Reachable states: 3^k + k·3^(k-1) (door statuses untried,
open or locked, times the robot's room; a room is entered only through its
open door).  For each k it times, best of ``--repeat`` (``time.perf_counter``):

- ``load_task``: parse (the ``pddl`` package) and ground;
- ``explore``: the reachable states into the world W with goal and groups;
- ``write``: ``world.json``, ``states.json``, ``problem.json``;
- ``naive``: the brute-force expansion of ``tests/test_pddl.py`` (lifted
  formulas evaluated under bindings at every state), once, up to k = 7
  (it is slow), as the comparison;

and, once, how long the default limit (100 000 states) takes to refuse the
problem with ``--limit-doors`` doors.  It prints a Markdown report and
writes it to ``--out``.  The columns *cpu s* and *states/s* are the
processor time of load, explore and write together (the machine is shared:
wall-clock times vary with its load, processor time much less).

``--domain tiretrail`` (also of this script, not from any collection): a
line of k places, each with a spare tyre; driving may give a flat tyre
(``oneof``), a flat is changed with the spare of the place, or pumped,
which may fail (a strong-cyclic retry).  Reachable states: k·2^(k+1).
"""

from __future__ import annotations

import argparse
import datetime
import os
import platform
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from synth.bench.machine import processor                 # noqa: E402
from synth.errors import InputError                       # noqa: E402
from synth.files.pddl import write_imported                # noqa: E402
from synth.files.pddl.task import load_task                # noqa: E402
from synth.files.pddl.world import MAX_STATES, explore     # noqa: E402

DOMAIN = """(define (domain doors)
  (:requirements :typing :negative-preconditions :non-deterministic)
  (:types room door)
  (:constants hub - room)
  (:predicates (at ?r - room) (door ?d - door ?r - room) (tried ?d - door) (locked ?d - door))
  (:action try-door :parameters (?d - door ?r - room)
    :precondition (and (at hub) (door ?d ?r) (not (tried ?d)))
    :effect (and (tried ?d) (oneof (and (not (at hub)) (at ?r)) (locked ?d))))
  (:action use-door :parameters (?d - door ?r - room)
    :precondition (and (at hub) (door ?d ?r) (tried ?d) (not (locked ?d)))
    :effect (and (not (at hub)) (at ?r)))
  (:action back :parameters (?r - room)
    :precondition (at ?r)
    :effect (and (not (at ?r)) (at hub))))
"""


TIRETRAIL = """(define (domain tiretrail)
  (:requirements :typing :non-deterministic :negative-preconditions)
  (:types place)
  (:predicates (at ?p - place) (road ?a - place ?b - place) (spare ?p - place) (flat))
  (:action drive :parameters (?a - place ?b - place)
    :precondition (and (at ?a) (road ?a ?b) (not (flat)))
    :effect (and (not (at ?a)) (at ?b) (oneof (and) (flat))))
  (:action change :parameters (?p - place)
    :precondition (and (at ?p) (spare ?p) (flat))
    :effect (and (not (flat)) (not (spare ?p))))
  (:action pump :parameters (?p - place)
    :precondition (and (at ?p) (flat))
    :effect (oneof (and) (not (flat)))))
"""


def tiretrail(k: int) -> str:
    ps = " ".join(f"p{i}" for i in range(k))
    roads = " ".join(f"(road p{i} p{i + 1}) (road p{i + 1} p{i})" for i in range(k - 1))
    spares = " ".join(f"(spare p{i})" for i in range(k))
    return (f"(define (problem trail-{k}) (:domain tiretrail) (:objects {ps} - place)"
            f" (:init (at p0) {roads} {spares}) (:goal (at p{k - 1})))")


def problem(k: int) -> str:
    rooms = " ".join(f"r{i}" for i in range(k))
    doors = " ".join(f"d{i}" for i in range(k))
    init = " ".join(f"(door d{i} r{i})" for i in range(k))
    return (f"(define (problem doors-{k}) (:domain doors) (:objects {rooms} - room {doors} - door)"
            f" (:init (at hub) {init}) (:goal (at r0)))")


def expected_states(k: int, domain: str = "doors") -> int:
    return 3 ** k + k * 3 ** (k - 1) if domain == "doors" else k * 2 ** (k + 1)


def best(f, repeat: int):
    times, value = [], None
    for _ in range(repeat):
        t = time.perf_counter()
        value = f()
        times.append(time.perf_counter() - t)
    return min(times), value


def machine() -> list[str]:
    model = processor()
    return [f"- date: {datetime.datetime.now().astimezone().isoformat(timespec='seconds')}",
            f"- processor: {model}; cpu_count: {os.cpu_count()}",
            f"- python {platform.python_version()}, {platform.platform()}",
            f"- load average (1, 5, 15 min) at the end: "
            f"{', '.join(f'{x:.2f}' for x in os.getloadavg())}"]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--domain", choices=("doors", "tiretrail"), default="doors")
    ap.add_argument("--doors", type=int, nargs="+", default=[5, 6, 7, 8, 9],
                    help="the sizes k (doors, or places of tiretrail)")
    ap.add_argument("--limit-doors", type=int, default=10)
    ap.add_argument("--naive-up-to", type=int, default=7)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results" / "pddl_import.md"))
    args = ap.parse_args(argv)

    from tests.test_pddl import Naive

    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        dfile = tmp / "domain.pddl"
        make = problem if args.domain == "doors" else tiretrail
        dfile.write_text(DOMAIN if args.domain == "doors" else TIRETRAIL)
        for k in args.doors:
            pfile = tmp / f"problem-{k}.pddl"
            pfile.write_text(make(k))
            cpu = time.process_time()
            t_load, task = best(lambda: load_task(dfile, pfile), args.repeat)
            t_explore, imp = best(lambda: explore(task), args.repeat)
            assert len(imp.states) == expected_states(k, args.domain), (k, len(imp.states))
            t_write, _ = best(lambda: write_imported(imp, tmp / f"out-{k}"), args.repeat)
            cpu = (time.process_time() - cpu) / args.repeat
            t_naive = None
            if k <= args.naive_up_to:
                t = time.perf_counter()
                states, _, _ = Naive(dfile, pfile).expand(limit=10 ** 7)
                t_naive = time.perf_counter() - t
                assert len(states) == len(imp.states)
            rows.append((k, len(imp.states), len(imp.bare.vertices), len(imp.bare.edges),
                         len(task.actions), t_load, t_explore, t_write, t_naive, cpu))
            print(f"k={k}: {rows[-1]}", file=sys.stderr)
        pfile = tmp / "problem-limit.pddl"
        pfile.write_text(make(args.limit_doors))
        t = time.perf_counter()
        try:
            explore(load_task(dfile, pfile))
            refused = "not refused"
        except InputError as e:
            refused = str(e).split(": ", 2)[-1]
        t_limit = time.perf_counter() - t

    fmt = lambda x: "n/a" if x is None else (f"{x:.3f}" if x < 100 else f"{x:.0f}")
    lines = ["# PDDL import benchmark", "", "`python benchmarks/pddl_import.py`", ""] + machine()
    what = ("a hub and k rooms behind doors that may be locked (oneof)"
            if args.domain == "doors" else "k places in a line, flat tyres (oneof), spares")
    lines += ["", f"Domain `{args.domain}` (see the script): {what}.  Best of {args.repeat}; "
              "*naive* is the tests' brute-force expansion (once), the comparison; *cpu s* the "
              "processor time of one load + explore + write (mean), *states/s* states over it.",
              "",
              "| k | states | vertices | edges | ground actions | load_task s | explore s | "
              "write s | naive s | explore states/s | naive / explore | cpu s | states/s |",
              "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for k, n, v, e, a, tl, te, tw, tn, cpu in rows:
        ratio = "n/a" if tn is None else f"{tn / te:.1f}"
        lines.append(f"| {k} | {n} | {v} | {e} | {a} | {fmt(tl)} | {fmt(te)} | {fmt(tw)} | "
                     f"{fmt(tn)} | {n / te:.0f} | {ratio} | {fmt(cpu)} | {n / cpu:.0f} |")
    lines += ["", f"Limit: k = {args.limit_doors} "
              f"({expected_states(args.limit_doors, args.domain)} reachable "
              f"states) with the default --max-states {MAX_STATES}: refused after "
              f"{t_limit:.2f} s (load and explore) with: {refused}", ""]
    text = "\n".join(lines)
    print(text)
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_text(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
