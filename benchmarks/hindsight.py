"""find-divulged with stipulations in hindsight: old and new code side by side in one run.

Run by hand from the repository root (never by CI):

    python benchmarks/hindsight.py --old DIR [--seeds 0-199] [--timeout 20]
        [--task divulged|pair] [--out benchmarks/results/hindsight.md]

The problems (:func:`problem`): for each seed s, the world and disclosure of
``random_problem(s, world_vertices=4 + s % 4, ...)``, a plan of any shape
(``random_plan``), a stipulation ``later(k, not only(S))`` over one or two
random world vertices, k drawn from {none, 0, 1, 2, 3}, and, half the time,
the first of ``random_problem``'s stipulations; scope ``divulged`` for even
seeds, ``executed`` for odd ones.  Each problem is solved by ``find_divulged``
(``sat``, ``explain=False``) with no flag and with ``allow_equal``, once by the
checkout at ``--old`` and once by this one (one worker process per checkout,
``PYTHONPATH`` set to it), one call after the other, each with ``--timeout``
seconds.  With ``--task pair`` each problem is solved by
``find_pair(divulge="cover", max_states=4)`` instead (its plan unused).  The
report lists, per code, how many calls answered (found or none) and how many were ``unknown``, the summed and the
largest wall time, and every call where the two differ in status or size or
where one took over a second.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import random
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

CHILD = """
import json, sys, time
from synth.files.io import load_problem
from synth.synthesis.divulged import find_divulged
from synth.synthesis.pairs import find_pair
import synth
for line in sys.stdin:
    job = json.loads(line)
    p = load_problem(job["problem"])
    t = time.monotonic()
    if job["task"] == "pair":
        r = find_pair(p, divulge="cover", timeout=job["timeout"],
                      allow_equal=job["allow_equal"], max_states=job["max_states"])
    else:
        r = find_divulged(p, timeout=job["timeout"], explain=False,
                          allow_equal=job["allow_equal"])
    print(json.dumps({"synth": synth.__file__, "status": r.status, "states": r.states,
                      "within": r.within, "wall": time.monotonic() - t}), flush=True)
"""


def problem(seed: int):
    from synth.bench.generators import random_plan, random_problem
    from synth.model.formula import parse
    from synth.model.problem import Stipulation
    rng = random.Random(seed)
    base = random_problem(seed, world_vertices=4 + seed % 4,
                          actions=("a", "b", "c")[:1 + seed % 3],
                          observations=("x", "y")[:1 + (seed // 2) % 2], branching=2,
                          scope=("divulged", "executed")[seed % 2],
                          stipulations=1 + (seed // 3) % 2,
                          disclosure="merge" if seed % 4 == 3 else "identity")
    plan = random_plan(rng, base.world)
    ws = sorted(map(str, base.world.vertices))
    k = rng.choice([None, 0, 1, 2, 3])
    bound = "" if k is None else f"{k}, "
    text = f"later({bound}not only({rng.choice(ws)}))"
    if rng.random() < 0.3:
        text = f"later({bound}not only({{{rng.choice(ws)}, {rng.choice(ws)}}}))"
    extra = base.stipulations[:1] if rng.random() < 0.5 else ()
    return base.with_(plan=plan, stipulations=(Stipulation(text, parse(text)),) + extra)


class Worker:
    """One child process per checkout, solving one job per line of its stdin."""

    def __init__(self, code: Path, cwd: Path):
        self.code = code
        self.p = subprocess.Popen([sys.executable, "-c", CHILD], cwd=cwd, text=True,
                                  env=dict(os.environ, PYTHONPATH=str(code)),
                                  stdin=subprocess.PIPE, stdout=subprocess.PIPE)

    def run(self, path: Path, allow_equal: bool, timeout: float, task: str) -> dict:
        self.p.stdin.write(json.dumps({"problem": str(path), "timeout": timeout, "task": task,
                                       "allow_equal": allow_equal, "max_states": 4}) + "\n")
        self.p.stdin.flush()
        r = json.loads(self.p.stdout.readline())
        if not r["synth"].startswith(str(self.code)):
            raise SystemExit(f"the child imported {r['synth']}, not the code at {self.code}")
        return r

    def close(self) -> None:
        self.p.stdin.close()
        self.p.wait()


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--old", type=Path, required=True, help="a checkout of the old code")
    ap.add_argument("--seeds", default="0-199", help="a range a-b of seeds")
    ap.add_argument("--timeout", type=float, default=20.0)
    ap.add_argument("--task", choices=("divulged", "pair"), default="divulged",
                    help="find-divulged, or find-pair --divulge cover --max-states 4")
    ap.add_argument("--out", type=Path, default=ROOT / "benchmarks/results/hindsight.md")
    args = ap.parse_args()
    lo, hi = map(int, args.seeds.split("-"))
    sys.path.insert(0, str(ROOT))
    from synth.bench.machine import processor
    from synth.files.io import problem_to_json
    codes = {"old": args.old.resolve(), "new": ROOT}
    rows, totals = [], {c: {"answered": 0, "unknown": 0, "wall": 0.0, "max": 0.0} for c in codes}
    started = time.strftime("%Y-%m-%d %H:%M")
    with tempfile.TemporaryDirectory() as tmp:
        workers = {c: Worker(code, Path(tmp)) for c, code in codes.items()}
        for seed in range(lo, hi + 1):
            path = Path(tmp) / f"later-{seed}.json"
            path.write_text(json.dumps(problem_to_json(problem(seed))))
            for allow_equal in (False, True):
                got = {c: workers[c].run(path, allow_equal, args.timeout, args.task)
                       for c in codes}
                for c, r in got.items():
                    t = totals[c]
                    t["answered" if r["status"] in ("found", "none") else "unknown"] += 1
                    t["wall"] += r["wall"]
                    t["max"] = max(t["max"], r["wall"])
                same = (got["old"]["status"], got["old"]["states"]) == \
                    (got["new"]["status"], got["new"]["states"])
                if not same or max(r["wall"] for r in got.values()) > 1:
                    rows.append((seed, allow_equal, got["old"], got["new"]))
                print(f"seed {seed} allow_equal={allow_equal}: " + ", ".join(
                    f"{c} {r['status']} {r['states']} {r['wall']:.2f} s" for c, r in got.items()),
                    flush=True)
        for w in workers.values():
            w.close()
    old_commit = subprocess.run(["git", "-C", str(args.old), "rev-parse", "--short", "HEAD"],
                                capture_output=True, text=True).stdout.strip()
    new_commit = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"],
                                capture_output=True, text=True).stdout.strip()
    dirty = subprocess.run(["git", "-C", str(ROOT), "status", "--porcelain", "synth"],
                           capture_output=True, text=True).stdout.strip()
    task = "find-divulged" if args.task == "divulged" else \
        "find-pair --divulge cover --max-states 4"
    lines = [f"# Stipulations in hindsight, {task}: old ({old_commit}) and new ({new_commit}"
             f"{', with uncommitted changes' if dirty else ''}) in one run", "",
             f"{started}, {processor()}, nproc {os.cpu_count()}, "
             f"Python {platform.python_version()}; seeds {lo}–{hi}, with and without "
             f"allow_equal, {args.timeout:g} s per call (`benchmarks/hindsight.py`).", "",
             "| code | answered | unknown | summed wall | largest |", "|---|--:|--:|--:|--:|"]
    for c, t in totals.items():
        lines.append(f"| {c} | {t['answered']} | {t['unknown']} | {t['wall']:.1f} s | "
                     f"{t['max']:.2f} s |")
    lines += ["", "Calls that differ, or where one took over a second:", "",
              "| seed | allow_equal | old | new |", "|--:|---|---|---|"]
    for seed, ae, o, n in rows:
        cell = lambda r: f"{r['status']} {r['states'] or ''} {r['wall']:.2f} s"  # noqa: E731
        lines.append(f"| {seed} | {ae} | {cell(o)} | {cell(n)} |")
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text("\n".join(lines) + "\n", encoding="utf-8")
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
