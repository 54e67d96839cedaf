"""Summarise ``synth bench`` result files for benchmarks/RESULTS.md.

    python benchmarks/summarise.py DIR/results.csv [DIR2/results.csv ...]

Prints, per family, the largest size each configuration (encoding, solver)
answered within the time limit on every seed of that size, and, over the
instances on which two configurations both found a D, the geometric mean of
their wall-time ratio (their minimum n must agree; the script stops if not).

An answer is ``found``, or ``none`` proven within ``"any"`` or within at
least |V(W)| vertices (the default bound with the perfect observer).  The
baseline's ``none ≤ 3`` (it searches at most three vertices) is not an
answer; ``unknown`` and ``error`` rows are not either.
"""

from __future__ import annotations

import csv
import math
import sys
from collections import defaultdict


def config(row) -> str:
    return f"{row['encoding']} ({row['solver']})" if row["solver"] else row["encoding"]


def main(paths) -> int:
    rows = [r for p in paths for r in csv.DictReader(open(p))]
    def decided(r) -> bool:
        if r["status"] == "found":
            return True
        return r["status"] == "none" and (
            r["within"] == "any" or int(r["within"] or 0) >= int(r["world_vertices"]))

    families = sorted({r["family"] for r in rows})
    configs = sorted({config(r) for r in rows})
    print("| family | " + " | ".join(configs) + " |")
    print("|---|" + "---|" * len(configs))
    for fam in families:
        cells = []
        for c in configs:
            by_size = defaultdict(list)
            for r in rows:
                if r["family"] == fam and config(r) == c:
                    by_size[int(r["size"])].append(decided(r))
            ok = [s for s, v in by_size.items() if all(v)]
            cells.append(str(max(ok)) if ok else "–")
        print(f"| {fam} | " + " | ".join(cells) + " |")
    print()
    found = [r for r in rows if r["status"] == "found"]
    times = {(r["instance"], config(r)): float(r["wall_seconds"]) for r in found}
    sizes: dict = {}
    for r in found:
        n = sizes.setdefault(r["instance"], r["states"])
        if n != r["states"]:
            raise SystemExit(f"{r['instance']}: minimum n {n} and {r['states']} disagree")
    instances = sorted({r["instance"] for r in rows})
    print("| A / B (geometric mean of wall-time ratios, instances both found) | "
          + " | ".join(configs) + " |")
    print("|---|" + "---|" * len(configs))
    for a in configs:
        cells = []
        for b in configs:
            ratios = [times[i, a] / times[i, b] for i in instances
                      if (i, a) in times and (i, b) in times and times[i, b] > 0 and times[i, a] > 0]
            if a == b or not ratios:
                cells.append("–")
            else:
                g = math.exp(sum(map(math.log, ratios)) / len(ratios))
                cells.append(f"{g:.2f} ({len(ratios)})")
        print(f"| {a} | " + " | ".join(cells) + " |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
