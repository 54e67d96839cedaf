"""Loading under the input limits and a deadline (docs/MODEL.md §5, §6).

Measures, on the wheelchair problem with generated stipulations:

1. parsing speed of stipulations (``synth.model.formula.parse``) at 1 000 and
   10 000 characters (the longest one allowed), best of ``--repeat``;
2. ``load_problem`` of a problem at the total limit (100 stipulations of
   10 000 characters), without a deadline;
3. how late ``load_problem`` stops when its deadline passes while it parses:
   the time from the deadline to the ``Timeout``, for deadlines 0.1 s … 1 s
   after the start (the worst over ``--repeat`` runs);
4. the time to refuse the inputs that used to crash or run for long: a 5 MB
   stipulation, 50 MB of stipulations, a 5000-digit integer, JSON nested
   10 000 deep (each through ``load_problem``, which raises ``InputError``);
5. a large world, the home of ``--homes`` bedrooms (``FAMILIES["homes"]``,
   seed 0; 0 skips it): the check of its JSON against the limits
   (``check_document``, best of ``--repeat``) and the whole ``load_problem``
   (best of 2).

``python benchmarks/loading.py [--repeat 3] [--homes 12] [--out benchmarks/results/loading.md]``
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import tempfile
import time
from datetime import date
from pathlib import Path

from synth.deadline import Deadline
from synth.errors import InputError, Timeout
from synth.bench.families import FAMILIES, write_problem
from synth.files.io import load_problem, read_json
from synth.files.limits import MAX_FORMULA_CHARS, MAX_STIPULATION_CHARS, check_document
from synth.model.formula import parse

ROOT = Path(__file__).resolve().parent.parent
WHEELCHAIR = ROOT / "examples" / "wheelchair"


def formula(chars: int) -> str:
    """A stipulation of about ``chars`` characters (a disjunction of negated atoms)."""
    unit = "!at_L_u | "
    return (unit * (chars // len(unit)))[:-3] if chars >= len(unit) else "at_L_u"


def problem_file(folder: Path, stipulations: list[str], name: str = "p.json",
                 text: str | None = None) -> Path:
    doc = read_json(WHEELCHAIR / "problem.json")
    doc["world"] = str(WHEELCHAIR / doc["world"])
    doc["plan"] = str(WHEELCHAIR / doc["plan"])
    doc["stipulations"] = stipulations
    path = folder / name
    path.write_text(text if text is not None else json.dumps(doc), encoding="utf-8")
    return path


def _cpu() -> str:
    try:
        models = [line.split(":", 1)[1].strip() for line in open("/proc/cpuinfo")
                  if line.startswith("model name")]
        return f"{models[0]}, {len(models)} cores"
    except (OSError, IndexError):
        return platform.machine()


def best(fn, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return min(times)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--homes", type=int, default=12, help="bedrooms of the large world (0: skip)")
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results" / "loading.md"))
    args = ap.parse_args()
    parse("a")                                        # build the parser once
    lines = ["# Loading under the limits and a deadline", "",
             f"{date.today()}, {_cpu()}, Python {platform.python_version()}, load average "
             f"{os.getloadavg()[0]:.1f} at the start (wall-clock times); "
             f"`python benchmarks/loading.py --repeat {args.repeat} --homes {args.homes}`.", ""]

    lines += ["| stipulation length (characters) | parse seconds (best) | characters / s |",
              "|---:|---:|---:|"]
    for n in (1_000, MAX_FORMULA_CHARS):
        text = formula(n)
        t = best(lambda: parse(text), args.repeat)
        lines.append(f"| {len(text)} | {t:.4f} | {len(text) / t:,.0f} |")

    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        full = [formula(MAX_FORMULA_CHARS)] * (MAX_STIPULATION_CHARS // MAX_FORMULA_CHARS)
        path = problem_file(folder, full)
        t = best(lambda: load_problem(path), 1)
        lines += ["", f"`load_problem` at the total limit ({len(full)} stipulations of "
                      f"{len(full[0])} characters): {t:.2f} s.", ""]

        lines += ["| deadline after the start (s) | Timeout raised after the deadline (s, worst) |",
                  "|---:|---:|"]
        for budget in (0.1, 0.5, 1.0):
            late = 0.0
            for _ in range(args.repeat):
                start = time.monotonic()
                try:
                    load_problem(path, deadline=Deadline(start + budget))
                    late = float("nan")
                except Timeout:
                    late = max(late, time.monotonic() - (start + budget))
            lines.append(f"| {budget} | {late:.3f} |")

        lines += ["", "| refused input | seconds to the InputError |", "|---|---:|"]
        cases = {
            "one stipulation of 5 MB": problem_file(folder, [formula(5_000_000)], "a.json"),
            "50 MB of stipulations (5000 × 10 000 characters)":
                problem_file(folder, [formula(MAX_FORMULA_CHARS)] * 5000, "b.json"),
            "an integer of 5000 digits":
                problem_file(folder, [], "c.json", '{"world": ' + "9" * 5000 + "}"),
            "JSON nested 10 000 deep":
                problem_file(folder, [], "d.json", '{"world": ' + "[" * 10_000 + "]" * 10_000
                             + "}"),
        }
        for what, p in cases.items():
            t0 = time.perf_counter()
            try:
                load_problem(p)
                outcome = "loaded (unexpected)"
            except InputError:
                outcome = ""
            lines.append(f"| {what} | {time.perf_counter() - t0:.3f} {outcome}|")

        if args.homes:
            path = write_problem(FAMILIES["homes"](args.homes, 0), folder, "large")
            world = path.with_name("world.json")
            doc = json.loads(world.read_text(encoding="utf-8"))
            check = best(lambda: check_document(doc), args.repeat)
            load = best(lambda: load_problem(path), 2)
            vertices = len(doc.get("vertices", ()))
            lines += ["", f"A large world: homes {args.homes}, seed 0 ({vertices} vertices, "
                          f"{world.stat().st_size / 1e6:.1f} MB of JSON): `check_document` "
                          f"{check:.2f} s (best of {args.repeat}), `load_problem` {load:.2f} s "
                          f"(best of 2)."]

    Path(args.out).write_text("\n".join(lines) + "\n", encoding="utf-8")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
