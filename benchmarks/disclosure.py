"""find-disclosure on the wheelchair (MODEL §4.4): rounds and seconds per D, engine, cuts.

For ``cpsat-model`` the rounds are the CP-SAT models solved (relaxed and exact per K).

Run from the repository root: ``python benchmarks/disclosure.py [--repeat N]``.
Prints one Markdown table row per configuration (the median of N runs) and
the machine it ran on.  The weights must agree across configurations; the
script says so and exits 1 if they do not.
"""

import argparse
import os
import platform
import statistics
import sys
import time
from pathlib import Path

from synth.files.io import load_problem
from synth.synthesis.disclosure import CUTS, ENGINES, MODEL_ENGINE, find_disclosure

PROBLEM = Path(__file__).resolve().parent.parent / "examples/wheelchair/problem-options.json"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--divulged", nargs="*", default=["plan", "closure", "world", "find"])
    args = ap.parse_args()
    problem = load_problem(PROBLEM)
    print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
          f"Python {platform.python_version()}")
    print("| D | engine | cuts | weight | rounds | seconds (median) |")
    print("|---|---|---|---|---|---|")
    weights = {}
    for spec in args.divulged:
        for engine in ENGINES:
            for cuts in CUTS:
                if spec == "find" and cuts == "assignment":
                    continue            # kernel is already the cut for find here
                if engine == MODEL_ENGINE and (spec == "find" or cuts != CUTS[0]):
                    continue            # no cuts, and a given D only
                times = []
                for _ in range(args.repeat):
                    t = time.perf_counter()
                    r = find_disclosure(problem, divulged=spec, engine=engine, cuts=cuts)
                    times.append(time.perf_counter() - t)
                weights.setdefault(spec, set()).add(r.weight)
                shown = "none (one model per K)" if engine == MODEL_ENGINE else cuts
                print(f"| {spec} | {engine} | {shown} | {r.weight} | {r.rounds} | "
                      f"{statistics.median(times):.2f} |", flush=True)
    bad = {s: w for s, w in weights.items() if len(w) != 1}
    if bad:
        print(f"weights disagree: {bad}")
        return 1
    print("weights agree across engines and cut kinds")
    return 0


if __name__ == "__main__":
    sys.exit(main())
