"""The command a new user runs first, in fresh processes: ``synth find-divulged`` on the quiet yard.

Run by hand from the repository root (never by CI):

    python benchmarks/cold.py [--code NAME=DIR ...] [--repeat 10]
        [--problem examples/wheelchair/problem-quiet-yard.json]
        [--out benchmarks/results/cold.md]

Each ``--code`` is a checkout of synth (default: this one, as ``new``); every
round runs ``python -m synth.cli find-divulged PROBLEM --json`` once per
checkout, in an order that rotates from round to round, with ``PYTHONPATH``
set to that checkout, and records the wall time of the whole process
(interpreter start, imports, loading, the search, the verification, the
output) and the ``seconds`` that the answer reports (the library call alone,
imports done lazily inside it included).  The report gives best and median per
checkout, and checks that every checkout gives the same status and size.
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import platform
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def run(code: Path, problem: Path) -> tuple[float, dict]:
    """Wall seconds of one fresh ``find-divulged`` process of checkout ``code``, and its answer."""
    env = dict(os.environ, PYTHONPATH=str(code))
    start = time.perf_counter()
    out = subprocess.run([sys.executable, "-m", "synth.cli", "find-divulged", str(problem),
                          "--json"], env=env, capture_output=True, text=True, cwd=code)
    wall = time.perf_counter() - start
    if out.returncode not in (0, 1):
        raise SystemExit(f"{code}: exit {out.returncode}\n{out.stderr[-2000:]}")
    return wall, json.loads(out.stdout)


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--code", action="append", default=[], metavar="NAME=DIR")
    ap.add_argument("--repeat", type=int, default=10)
    ap.add_argument("--problem", type=Path,
                    default=ROOT / "examples" / "wheelchair" / "problem-quiet-yard.json")
    ap.add_argument("--out", type=Path, default=ROOT / "benchmarks" / "results" / "cold.md")
    args = ap.parse_args(argv)
    codes = dict(c.split("=", 1) for c in args.code) or {"new": str(ROOT)}
    codes = {name: Path(d).resolve() for name, d in codes.items()}
    names = list(codes)
    walls = {n: [] for n in names}
    inner = {n: [] for n in names}
    answers = {}
    for r in range(args.repeat):
        for i in range(len(names)):
            name = names[(r + i) % len(names)]
            wall, ans = run(codes[name], args.problem.resolve())
            walls[name].append(wall)
            inner[name].append(ans["seconds"])
            answers.setdefault(name, (ans["status"], ans.get("states")))
    if len(set(answers.values())) != 1:
        raise SystemExit(f"the checkouts disagree: {answers}")
    commits = {n: subprocess.run(["git", "-C", str(d), "rev-parse", "--short", "HEAD"],
                                 capture_output=True, text=True).stdout.strip()
               for n, d in codes.items()}
    load = os.getloadavg()[0]
    L = [f"# A fresh `synth find-divulged` on {args.problem.name}", "",
         f"{datetime.date.today()}, {platform.processor() or platform.machine()}, "
         f"{os.cpu_count()} cores, Python {platform.python_version()}, "
         f"load {load:.2f} at the end; {args.repeat} rounds, checkouts in rotating order. "
         f"Answer: {answers[names[0]][0]}, {answers[names[0]][1]} vertices.", "",
         "| code | commit | process wall best (s) | median (s) | reported seconds best (s) | "
         "median (s) |", "|---|---|---|---|---|---|"]
    for n in names:
        L.append(f"| {n} | {commits[n]} | {min(walls[n]):.3f} | {statistics.median(walls[n]):.3f} "
                 f"| {min(inner[n]):.4f} | {statistics.median(inner[n]):.4f} |")
    text = "\n".join(L) + "\n"
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(text)
    print(text)


if __name__ == "__main__":
    main()
