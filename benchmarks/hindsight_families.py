"""The scalable families with every stipulation read in hindsight: old and new side by side.

Each family problem (grids, corridors, homes) has its stipulations wrapped as
``later(φ)`` and ``later(k, φ)`` (docs/MODEL.md §3.1) and is given to
``find_divulged`` once per code tree, old and new alternating, each in its own
process (so that neither tree's modules are cached for the other).  Prints one
Markdown row per (problem, k): status, D's size, ``within`` and seconds.

Usage::

    python benchmarks/hindsight_families.py --old /tmp/old [--new .] [--timeout 60]

``--old`` is a checkout or ``git archive`` copy of the code to compare with.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from pathlib import Path

CHILD = r"""
import json, sys, time
sys.path.insert(0, sys.argv[1])
from synth.bench.families import corridor_problem, grid_problem, home_problem
from synth.model.formula import parse
from synth.model.problem import Stipulation
from synth.synthesis.divulged import find_divulged
name, k, timeout = sys.argv[2], sys.argv[3], float(sys.argv[4])
family, size, seed = name.split("-")
make = {"grid": lambda n, s: grid_problem(n, n, seed=s), "corridor": lambda n, s: corridor_problem(n),
        "home": lambda n, s: home_problem(n)}[family]
p = make(int(size), int(seed))
head = "" if k == "-" else f"{k}, "
p = p.with_(stipulations=tuple(Stipulation(f"later({head}{s.text})", parse(f"later({head}{s.text})"))
                               for s in p.stipulations))
t = time.monotonic()
r = find_divulged(p, timeout=timeout, explain=False)
print(json.dumps({"status": str(r.status), "states": r.states, "within": r.within,
                  "seconds": round(time.monotonic() - t, 2)}))
"""

PROBLEMS = ("grid-4-0", "grid-5-0", "grid-5-1", "grid-5-2", "grid-6-0", "corridor-8-0", "home-4-0")


def run(code: Path, name: str, k: str, timeout: float) -> dict:
    """One ``find_divulged`` call of the tree at ``code``, in a fresh process."""
    out = subprocess.run([sys.executable, "-c", CHILD, str(code), name, k, str(timeout)],
                         capture_output=True, text=True, timeout=timeout + 120)
    if out.returncode != 0:
        return {"status": "error", "states": None, "within": None, "seconds": None,
                "error": out.stderr.strip().splitlines()[-1:]}
    return json.loads(out.stdout.strip().splitlines()[-1])


def cell(r: dict) -> str:
    parts = [r["status"], *([str(r["states"])] if r["states"] else []),
             *([f"within {r['within']}"] if r["within"] is not None else [])]
    return f"{' '.join(parts)}, {r['seconds']} s"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--old", type=Path, required=True, help="the code to compare with")
    ap.add_argument("--new", type=Path, default=Path(__file__).resolve().parent.parent)
    ap.add_argument("--timeout", type=float, default=60.0)
    ap.add_argument("--problems", nargs="*", default=list(PROBLEMS))
    args = ap.parse_args(argv)
    print("| problem | later | old | new |")
    print("|---|---|---|---|")
    for name in args.problems:
        for k in ("-", "2"):
            old = run(args.old, name, k, args.timeout)
            new = run(args.new, name, k, args.timeout)
            print(f"| {name} | {'φ' if k == '-' else k + ', φ'} | {cell(old)} | {cell(new)} |",
                  flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
