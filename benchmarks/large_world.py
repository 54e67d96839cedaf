"""Commands on a large world, as a user runs them, old code against new.

Generates the home of ``--homes`` bedrooms (``FAMILIES["homes"]``, seed 0;
12 bedrooms: 178 133 vertices, 40 MB of JSON) and times, in a fresh process
each, the commands a user runs on it: ``synth closure``, ``synth check
--divulged plan`` and ``synth find-divulged`` (human reports, sent to
/dev/null), and the library call ``load_problem``.  Each ``--code NAME=DIR``
is a directory holding a ``synth`` package, put first on ``PYTHONPATH``; the
command line is the console script's entry point (``synth.cli.main``), so
each version runs with its own start-up settings.  Runs are interleaved
(every version once per round), and the table gives the best and the median
wall-clock time of ``--repeat`` rounds.

``python benchmarks/large_world.py --code old=/tmp/old --code new=. [--repeat 3]
[--homes 12] [--out benchmarks/results/large-world.md]``
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from datetime import date
from pathlib import Path

from synth.bench.families import FAMILIES, write_problem

from loading import _cpu          # benchmarks/loading.py (scripts run from this folder)

ROOT = Path(__file__).resolve().parent.parent

CLI = "import sys; from synth.cli import main; sys.argv[0] = 'synth'; main()"
LOAD = "import sys; from synth.files.io import load_problem; load_problem(sys.argv[1])"


def commands(problem: Path) -> dict[str, list[str]]:
    """What each row runs (arguments after ``python -c``)."""
    p = str(problem)
    return {
        "synth closure": [CLI, "closure", p],
        "synth check --divulged plan": [CLI, "check", p, "--divulged", "plan"],
        "synth find-divulged": [CLI, "find-divulged", p],
        "load_problem (library)": [LOAD, p],
    }


def run(code: Path, argv: list[str], where: Path) -> float:
    """Wall-clock seconds of ``python -c argv`` with ``code`` first on the path, in ``where``
    (not in a checkout: ``python -c`` puts the working directory before ``PYTHONPATH``)."""
    env = dict(os.environ, PYTHONPATH=str(code))
    start = time.perf_counter()
    done = subprocess.run([sys.executable, "-c", *argv], env=env, cwd=where,
                          stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    wall = time.perf_counter() - start
    if done.returncode not in (0, 1):
        raise SystemExit(f"{argv[1:]} with {code} exited {done.returncode}")
    return wall


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--code", action="append", required=True, metavar="NAME=DIR",
                    help="a version: a directory holding a synth package (repeat)")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--homes", type=int, default=12)
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results" / "large-world.md"))
    args = ap.parse_args()
    versions = {}
    for item in args.code:
        name, sep, folder = item.partition("=")
        if not sep or not (Path(folder) / "synth" / "__init__.py").is_file():
            ap.error(f"--code {item!r}: expected NAME=DIR with DIR/synth/__init__.py")
        versions[name] = Path(folder).resolve()
    load = os.getloadavg()[0]
    with tempfile.TemporaryDirectory() as tmp:
        problem = write_problem(FAMILIES["homes"](args.homes, 0), Path(tmp), "large").resolve()
        size = problem.with_name("world.json").stat().st_size / 1e6
        for name, code in versions.items():
            found = subprocess.run([sys.executable, "-c", "import synth; print(synth.__file__)"],
                                   env=dict(os.environ, PYTHONPATH=str(code)), cwd=tmp,
                                   capture_output=True, text=True).stdout.strip()
            if not Path(found).resolve().is_relative_to(code):
                raise SystemExit(f"--code {name}={code}: python imports {found} instead")
        rows = commands(problem)
        times = {(r, v): [] for r in rows for v in versions}
        for _ in range(args.repeat):
            for row, argv in rows.items():
                for name, code in versions.items():
                    times[row, name].append(run(code, argv, Path(tmp)))
                    print(f"{row:32} {name:8} {times[row, name][-1]:7.2f} s", flush=True)
    head = " | ".join(f"{v} best | {v} median" for v in versions)
    lines = ["# Commands on a large world", "",
             f"{date.today()}, {_cpu()}, Python {platform.python_version()}, load average "
             f"{load:.1f} at the start; homes {args.homes}, seed 0 ({size:.1f} MB of JSON); "
             f"wall-clock seconds of a fresh process, {args.repeat} interleaved rounds; "
             f"`python benchmarks/large_world.py "
             + " ".join(f"--code {n}={c}" for n, c in versions.items())
             + f" --repeat {args.repeat} --homes {args.homes}`.", "",
             f"| command | {head} |", "|---|" + "---:|" * (2 * len(versions))]
    for row in rows:
        cells = " | ".join(f"{min(times[row, v]):.2f} | {statistics.median(times[row, v]):.2f}"
                           for v in versions)
        lines.append(f"| {row} | {cells} |")
    text = "\n".join(lines) + "\n"
    Path(args.out).write_text(text, encoding="utf-8")
    print(text)


if __name__ == "__main__":
    main()
