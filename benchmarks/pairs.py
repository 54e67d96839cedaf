"""Summarise ``synth bench --task pair`` result files for benchmarks/RESULTS.md.

    python benchmarks/pairs.py DIR/results.csv [DIR2/results.csv ...]

Prints the table of ``results.md`` (one row per instance, one column per
configuration: time, |D|, |P|, "opt." when proven optimal) over all the files
at once, then the instances only find_pair answers, those where it finds a
smaller D than a baseline, and the time ratios baseline / find_pair over the
instances both found a pair for (``synth.bench.runner.write_markdown``).

It stops if the answers contradict each other: two proven-optimal pairs of
different sizes, or a baseline's D smaller than a proven-optimal one (find_pair
is optimal; a baseline never is, except where it proves it).
"""

from __future__ import annotations

import csv
import sys
import tempfile
from pathlib import Path

from synth.bench.runner import write_markdown

_INT = ("size", "seed", "repetition", "states", "plan_states", "world_vertices")
_FLOAT = ("timeout", "wall_seconds", "cpu_seconds")


def typed(row: dict) -> dict:
    """A CSV row with the types ``write_markdown`` reads (empty cells: None)."""
    out = {k: (None if v == "" else v) for k, v in row.items()}
    for k in _INT:
        out[k] = None if out.get(k) is None else int(out[k])
    for k in _FLOAT:
        out[k] = None if out.get(k) is None else float(out[k])
    for k in ("optimal", "verified", "killed"):
        out[k] = out.get(k) == "True"
    return out


def check(rows: list[dict]) -> None:
    """Stop on contradicting answers (see the module docstring)."""
    best: dict = {}
    for r in rows:
        if r["status"] == "found" and r["optimal"]:
            key = (r["states"], r["plan_states"])
            if best.setdefault(r["instance"], key) != key:
                raise SystemExit(f"{r['instance']}: optimal pairs {best[r['instance']]} "
                                 f"and {key} disagree")
    for r in rows:
        if r["status"] == "found" and r["instance"] in best and \
                r["states"] < best[r["instance"]][0]:
            raise SystemExit(f"{r['instance']}: {r['encoding']} has a D of {r['states']} "
                             f"vertices, below the optimum {best[r['instance']][0]}")
        if r["status"] == "found" and not r["verified"]:
            raise SystemExit(f"{r['instance']}: {r['encoding']}: a pair not verified")


def main(paths) -> int:
    rows = [typed(r) for p in paths for r in csv.DictReader(open(p, newline=""))]
    if not rows or any(r.get("task") != "pair" for r in rows):
        raise SystemExit("give results.csv files of synth bench --task pair")
    check(rows)
    with tempfile.TemporaryDirectory() as tmp:
        print(write_markdown(rows, Path(tmp) / "results.md").read_text(), end="")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
