"""find-pair on random tiny problems, perfect observer: is every one answered completely?

Run by hand (never by CI):

    python benchmarks/pair_tiny.py [--seeds 150] [--vertices 4 8] [--actions 2]
                                   [--observations 2] [--timeout 20]
                                   [--out benchmarks/results/pair-tiny.md]

For each seed and both scopes, a random problem (``random_problem``: the
given numbers of actions and observations, world_vertices cycling through
``--vertices``, one or two stipulations, every third seed with merged
disclosures) is given to ``find_pair`` in every mode, whole (the pair game,
model building and the size search).  Prints the answers by (status,
within or optimal), and the largest and median wall-clock times, on stdout
and, with ``--out``, in a Markdown report with the machine and the date.  An
answer is complete when it is ``found`` and optimal, or ``none`` within "any".
"""

from __future__ import annotations

import argparse
import datetime
import time
from collections import Counter
from pathlib import Path

from synth.bench.generators import random_problem
from synth.bench.machine import processor
from synth.synthesis.pairs import find_pair

MODES = ("cover", "plan", "decoy")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=150)
    ap.add_argument("--vertices", type=int, nargs=2, default=(4, 8))
    ap.add_argument("--actions", type=int, default=2)
    ap.add_argument("--observations", type=int, default=2)
    ap.add_argument("--timeout", type=float, default=20.0)
    ap.add_argument("--out", type=Path, default=None)
    a = ap.parse_args()
    lo, hi = a.vertices
    actions = tuple("abcdefgh"[:a.actions])
    observations = tuple("xyzuvw"[:a.observations])
    answers: Counter = Counter()
    times = []
    for seed in range(a.seeds):
        for scope in ("divulged", "executed"):
            problem = random_problem(seed, world_vertices=lo + seed % (hi - lo + 1),
                                     actions=actions, observations=observations, branching=2,
                                     observer="perfect", scope=scope,
                                     stipulations=1 + seed % 2,
                                     disclosure="merge" if seed % 3 == 0 else "identity")
            for mode in MODES:
                t = time.monotonic()
                r = find_pair(problem, divulge=mode, timeout=a.timeout)
                times.append((time.monotonic() - t, seed, scope, mode))
                answers[r.status, r.within if r.status == "none" else r.optimal] += 1
    times.sort()
    complete = answers["found", True] + answers["none", "any"]
    lines = [f"runs {len(times)}, complete {complete}: {dict(answers)}",
             f"max {times[-1][0]:.3f} s ({times[-1][1:]}), median "
             f"{times[len(times) // 2][0]:.3f} s, over 1 s: {sum(t > 1 for t, *_ in times)}"]
    print("\n".join(lines))
    if a.out:
        head = (f"# find-pair on random tiny problems\n\n{processor()} "
                f"(other jobs may run beside), {datetime.date.today()}; seeds {a.seeds}, "
                f"vertices {lo}-{hi}, {a.actions} actions, {a.observations} observations\n\n")
        a.out.write_text(head + "\n".join(f"- {line}" for line in lines) + "\n")


if __name__ == "__main__":
    main()
