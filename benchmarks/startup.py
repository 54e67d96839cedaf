"""Start-up time, old and new code side by side: ``import synth`` and ``synth --help``.

Run by hand from the repository root (never by CI):

    python benchmarks/startup.py --old DIR [--repeat 30]

Each case is one fresh interpreter (``python -c "import synth"``; the same and
``synth.find_divulged``, which the face imports when first asked for; ``python -m
synth.cli --help``) with ``PYTHONPATH`` set to a checkout: the old code (the
checkout at ``--old``, e.g. ``git archive REV | tar -x -C DIR``) and this one,
interleaved (each round runs every case, old then new) so that both share the
machine's load.
Both checkouts are byte-compiled first (``compileall``), as an installed
package is, so that neither pays for compiling its sources.  The report gives,
per case and code, the median, the quartiles and the minimum of the wall times
in milliseconds, and the ratio of the medians new / old.
"""

from __future__ import annotations

import argparse
import compileall
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

#: (name, arguments after ``python``).
CASES = (
    ("import synth", ["-c", "import synth"]),
    ("first search", ["-c", "import synth; synth.find_divulged"]),
    ("synth --help", ["-m", "synth.cli", "--help"]),
)


def wall_ms(code: Path, args: list[str]) -> float:
    """One interpreter run of ``args`` over ``code``'s checkout, in milliseconds."""
    env = {**os.environ, "PYTHONPATH": str(code)}
    start = time.perf_counter()
    subprocess.run([sys.executable, *args], cwd="/", env=env, check=True,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return (time.perf_counter() - start) * 1000


def summary(times: list[float]) -> str:
    q1, med, q3 = statistics.quantiles(times, n=4)
    return f"{med:7.1f} ({q1:.1f}–{q3:.1f}, min {min(times):.1f})"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--old", type=Path, required=True, help="the old checkout")
    parser.add_argument("--repeat", type=int, default=30, help="runs per case and code")
    args = parser.parse_args(argv)
    codes = {"old": args.old.resolve(), "new": ROOT}
    for code in codes.values():
        compileall.compile_dir(code / "synth", quiet=1)
    print(f"python {sys.version.split()[0]}, {args.repeat} runs per case and code, "
          f"interleaved; median (quartiles, min) in ms")
    print(f"| case | old ms | new ms | new / old |\n|---|---|---|---|")
    times = {(name, label): [] for name, _ in CASES for label in codes}
    for name, case in CASES:                    # one unmeasured run each: warm the caches
        for code in codes.values():
            wall_ms(code, case)
    for _ in range(args.repeat):                # every case and code in every round
        for name, case in CASES:
            for label, code in codes.items():
                times[name, label].append(wall_ms(code, case))
    for name, _ in CASES:
        old, new = times[name, "old"], times[name, "new"]
        ratio = statistics.median(new) / statistics.median(old)
        print(f"| {name} | {summary(old)} | {summary(new)} | {ratio:.2f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
