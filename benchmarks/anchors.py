"""How ``sat`` numbers D: the lower bound's clique (anchors) against breadth first.

Run by hand from the repository root (never by CI):

    python benchmarks/anchors.py [--seeds 0-99] [--timeout 30] [--lengths 3-7]
        [--waits 1-3] [--encoding sat|cpsat|ilp] [--configs bfs,slack 2]
        [--out benchmarks/results/anchors.md]

The problems: ``corridor_variant(s, lengths=..., waits=...)`` for each seed
(a corridor problem of random length, waits, scope and stipulations whose
lower-bound clique has several executions; ``synth.bench.generators``).  Each
is solved by ``find_divulged`` (``--encoding``, default ``sat`` with its
default solver; ``explain=False``,
``--timeout`` seconds) under every numbering of ``CONFIGS``, one call after the
other in one process (the numbering is two module constants of
``synth.synthesis.divulged``, set before each call):

- ``bfs``: breadth first at every size (the code before anchors);
- ``slack s``: anchors at every size, on models of capacity k + s, then
  k + 2s, k + 4s, … (k the clique's size; ``slack 2`` is the default).

``--configs`` (comma-separated names) runs only some of them.

(The first version of this benchmark, in ``results/anchors-then-bfs.md``,
measured anchors at the sizes k … k + s followed by BFS; its configurations
are no longer in the code.)

The report gives, per numbering, the calls answered (found or none) and
``unknown``, the summed and the largest wall time, split by where the minimum
lies (at k, above k, none), and every problem where two numberings differ in
answer (a bug) or where one took over a second.
"""

from __future__ import annotations

import argparse
import os
import platform
import time
from collections import defaultdict
from pathlib import Path

import synth.synthesis.divulged as divulged
from synth.bench.families import corridor_variant
from synth.bench.machine import processor
from synth.synthesis.divulged import find_divulged

ROOT = Path(__file__).resolve().parent.parent
CONFIGS = (("bfs", 10 ** 9, 0), ("slack 1", 3, 1), ("slack 2", 3, 2), ("slack 4", 3, 4))


def _range(text: str) -> tuple[int, int]:
    a, _, b = text.partition("-")
    return int(a), int(b or a)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", default="0-99")
    ap.add_argument("--timeout", type=float, default=30.0)
    ap.add_argument("--lengths", default="3-7")
    ap.add_argument("--waits", default="1-3")
    ap.add_argument("--encoding", default="sat", choices=("sat", "cpsat", "ilp"))
    ap.add_argument("--configs", default=",".join(n for n, *_ in CONFIGS),
                    help="comma-separated numberings to run (default: all)")
    ap.add_argument("--out", default=None,
                    help="default: benchmarks/results/anchors.md (anchors-ENCODING.md for cpsat, ilp)")
    args = ap.parse_args()
    if args.out is None:
        args.out = str(ROOT / "benchmarks/results" /
                       ("anchors.md" if args.encoding == "sat" else f"anchors-{args.encoding}.md"))
    names = [c.strip() for c in args.configs.split(",")]
    unknown = [c for c in names if c not in {n for n, *_ in CONFIGS}]
    if unknown:
        ap.error(f"--configs: unknown numbering {unknown[0]!r}; choose from "
                 f"{', '.join(n for n, *_ in CONFIGS)}")
    configs = [c for c in CONFIGS if c[0] in names]
    lo, hi = _range(args.seeds)
    lengths, waits = _range(args.lengths), _range(args.waits)
    started = time.strftime("%Y-%m-%d %H:%M")
    rows = []
    for seed in range(lo, hi + 1):
        problem = corridor_variant(seed, lengths=lengths, waits=waits)
        row = {"seed": seed}
        for name, least, slack in configs:
            divulged.MIN_ANCHORS, divulged.ANCHOR_SLACK = least, slack
            t = time.monotonic()
            r = find_divulged(problem, timeout=args.timeout, explain=False,
                              encoding=args.encoding)
            wall = time.monotonic() - t
            k = next((s["states"] for s in r.steps if s["step"] == "lower bound"), None)
            row[name] = (r.status, r.states, wall)
            row["k"] = k
        rows.append(row)
        print(seed, {n: (row[n][0], row[n][1], round(row[n][2], 2)) for n, *_ in configs},
              "k =", row["k"], flush=True)

    def where(row) -> str:
        answers = [row[n] for n, *_ in configs if row[n][0] == "found"]
        if not answers:
            return "none" if any(row[n][0] == "none" for n, *_ in configs) else "unknown"
        return "minimum at k" if answers[0][1] == row["k"] else "minimum above k"

    lines = [f"# Numbering D: anchors against breadth first (`benchmarks/anchors.py`)", "",
             f"Machine: {processor()}, nproc {os.cpu_count()}, Python {platform.python_version()}; "
             f"started {started}. Command: `python benchmarks/anchors.py --seeds {args.seeds} "
             f"--timeout {args.timeout:g} --lengths {args.lengths} --waits {args.waits} "
             f"--encoding {args.encoding} --configs '{args.configs}'`. "
             f"One process, the numberings one after the other on each problem.", "",
             "| numbering | answered | unknown | summed wall (s) | largest (s) | "
             "minimum at k (s) | minimum above k (s) | none (s) |",
             "|---|---|---|---|---|---|---|---|"]
    for name, *_ in configs:
        done = [r for r in rows if r[name][0] in ("found", "none")]
        by = defaultdict(float)
        for r in rows:
            by[where(r)] += r[name][2]
        lines.append(f"| {name} | {len(done)} | {len(rows) - len(done)} | "
                     f"{sum(r[name][2] for r in rows):.2f} | "
                     f"{max(r[name][2] for r in rows):.2f} | {by['minimum at k']:.2f} | "
                     f"{by['minimum above k']:.2f} | {by['none']:.2f} |")
    counts = defaultdict(int)
    for r in rows:
        counts[where(r)] += 1
    lines += ["", "Problems: " + ", ".join(f"{v} {k}" for k, v in sorted(counts.items())) + ".",
              "", "Problems where the answers differ or a call took over a second "
              "(status, n, seconds per numbering):", ""]
    for r in rows:
        answers = {(r[n][0], r[n][1]) for n, *_ in configs if r[n][0] != "unknown"}
        if len(answers) > 1 or any(r[n][2] > 1 for n, *_ in configs):
            lines.append(f"- seed {r['seed']} (k = {r['k']}, {where(r)}): " + "; ".join(
                f"{n} {r[n][0]} {r[n][1]} {r[n][2]:.2f}" for n, *_ in configs)
                + (" **differ**" if len(answers) > 1 else ""))
    Path(args.out).write_text("\n".join(lines) + "\n", encoding="utf-8")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
