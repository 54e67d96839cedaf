"""Time find-divulged on the shipped wheelchair problems, for each encoding.

Run by hand (never by CI):

    python benchmarks/synthesis.py [--repeat 5] [--encodings sat,cpsat,ilp] [--out FILE]

For each problem and encoding it runs ``synth.find_divulged`` ``--repeat``
times in this process and reports the best and median wall time of the
whole call (instance construction, every n step with its proof, decoding and
verification), the minimum n found, whether it is proven optimal, and the
size (variables, clauses/constraints) of the last solver model.
"""

from __future__ import annotations

import argparse
import datetime
import os
import platform
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from synth.files.io import load_problem  # noqa: E402
from synth.synthesis.divulged import find_divulged  # noqa: E402

PROBLEMS = [
    ROOT / "examples" / "wheelchair" / "problem-quiet-yard.json",
    ROOT / "examples" / "wheelchair" / "problem.json",
]


def machine() -> str:
    model = platform.processor() or platform.machine()
    try:
        out = subprocess.run(["lscpu"], capture_output=True, text=True, check=False).stdout
        for line in out.splitlines():
            if line.startswith("Model name"):
                model = line.split(":", 1)[1].strip()
    except OSError:
        pass
    return f"{model}, {os.cpu_count()} cores, Python {platform.python_version()}"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--encodings", default="sat,cpsat,ilp")
    ap.add_argument("--out", type=Path, default=None)
    args = ap.parse_args(argv)
    rows = []
    for path in PROBLEMS:
        problem = load_problem(path)
        for enc in args.encodings.split(","):
            times = []
            res = None
            for _ in range(args.repeat):
                t = time.perf_counter()
                res = find_divulged(problem, encoding=enc)
                times.append(time.perf_counter() - t)
            last = res.steps[-1] if res.steps else {}
            rows.append((path.name, enc, res.status, res.states, res.optimal,
                         min(times), statistics.median(times),
                         last.get("variables"), last.get("clauses")))
            print(rows[-1], flush=True)
    lines = [f"Machine: {machine()}; {datetime.date.today()}; best and median of "
             f"{args.repeat} runs of `find_divulged` (whole call, default options).", "",
             "| problem | encoding | status | n | optimal | best s | median s | variables | clauses/constraints |",
             "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append("| " + " | ".join([r[0], r[1], r[2], str(r[3]), str(r[4]), f"{r[5]:.3f}",
                                         f"{r[6]:.3f}", str(r[7]), str(r[8])]) + " |")
    text = "\n".join(lines) + "\n"
    print(text)
    if args.out:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
