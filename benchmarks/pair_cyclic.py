"""find-pair on the tiny strong-cyclic problems of the tests, perfect observer.

Run by hand (never by CI), once per code to compare (old code first on the path):

    python benchmarks/pair_cyclic.py [--seeds 40] [--timeout 10]
    PYTHONPATH=/tmp/old python benchmarks/pair_cyclic.py --seeds 40 --timeout 10

For each seed and both scopes, ``cyclic_pair_problem`` of ``synth/bench/generators.py``
(a random problem of ``tests.test_pairs`` made FOND-like: a goal, slips back,
``"solution": "strong-cyclic"``) is given to ``find_pair`` in every mode, whole
(the pair game, model building and the size search), without a size bound.
Prints which code ran, the answers by (mode, status, within), the summed and the
largest wall-clock time, and each answer as a JSON line with ``--rows FILE``.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections import Counter
from pathlib import Path

sys.path.append(str(Path(__file__).resolve().parent.parent))    # the tests' generator

import synth  # noqa: E402
from synth.synthesis.pairs import find_pair  # noqa: E402
from synth.bench.generators import cyclic_pair_problem  # noqa: E402

MODES = ("cover", "plan", "decoy")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=40)
    ap.add_argument("--timeout", type=float, default=10.0)
    ap.add_argument("--rows", type=Path, default=None)
    args = ap.parse_args()
    counts: Counter = Counter()
    total, largest, rows = 0.0, 0.0, []
    for scope in ("divulged", "executed"):
        for seed in range(args.seeds):
            problem = cyclic_pair_problem(seed, "perfect", scope)
            for mode in MODES:
                t = time.monotonic()
                r = find_pair(problem, divulge=mode, timeout=args.timeout)
                dt = time.monotonic() - t
                total, largest = total + dt, max(largest, dt)
                counts[mode, str(r.status), str(r.within)] += 1
                rows.append([scope, seed, mode, str(r.status), r.states, r.plan_states,
                             r.within])
    print(f"code: {Path(synth.__file__).parent}")
    for key, n in sorted(counts.items()):
        print(" ".join(key), n)
    print(f"{len(rows)} runs, {total:.1f} s summed, {largest:.2f} s the largest")
    if args.rows is not None:
        args.rows.write_text("".join(json.dumps(r) + "\n" for r in rows))


if __name__ == "__main__":
    main()
