"""find-pair and find-disclosure on the wheelchair examples, old and new code side by side.

Run by hand from the repository root (never by CI):

    python benchmarks/commands.py --old DIR [--repeat 5] [--out benchmarks/results/commands.md]

Each case is one ``synth`` command (``python -m synth.cli ... --json``) run in
its own process with ``PYTHONPATH`` set to a checkout: the old code (the
checkout at ``--old``, e.g. ``git archive REV | tar -x -C DIR``) and this
one, interleaved (old, new, old, new, ...) so that both share the machine's
load.  Each process's wall time is measured here; the report gives the
median and the spread (min–max) of ``--repeat`` runs per code, the ratio of
the medians new / old, and whether the answers agree: the same status,
sizes and optimality (``states``, ``plan_states``, ``optimal``,
``plan_optimal``, ``within``, ``weight``, ``disclosure``) in every run of
both.  A disagreement is printed and makes the exit status 1.

The wall time includes interpreter start-up and imports (about 0.3 s here),
which is what a user of the command waits for.
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import platform
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = ROOT / "examples" / "wheelchair"

#: (name, arguments after ``synth``); paths relative to the examples folder.
CASES = (
    ("find-pair cover", ["find-pair", "problem-pair.json"]),
    ("find-pair plan", ["find-pair", "problem-pair.json", "--divulge", "plan"]),
    ("find-pair decoy", ["find-pair", "problem-pair.json", "--divulge", "decoy"]),
    ("find-pair cover, quiet yard", ["find-pair", "problem-pair-quiet-yard.json"]),
    ("find-pair decoy, quiet yard", ["find-pair", "problem-pair-quiet-yard.json",
                                     "--divulge", "decoy"]),
    ("find-disclosure plan", ["find-disclosure", "problem-options.json"]),
    ("find-disclosure closure", ["find-disclosure", "problem-options.json",
                                 "--divulged", "closure"]),
    ("find-disclosure find", ["find-disclosure", "problem-options.json", "--divulged", "find"]),
    ("find-divulged quiet yard", ["find-divulged", "problem-quiet-yard.json"]),
)

#: The keys of an answer that must agree between runs and codes.
ANSWER_KEYS = ("status", "states", "plan_states", "optimal", "plan_optimal", "within",
               "weight", "disclosure")


def run(code: Path, args: list[str]) -> tuple[float, dict]:
    """One command of ``code``'s checkout: (wall seconds, the answer's keys)."""
    env = {**os.environ, "PYTHONPATH": str(code)}
    t = time.perf_counter()
    p = subprocess.run([sys.executable, "-m", "synth.cli", *args, "--json"], cwd=EXAMPLES,
                       env=env, capture_output=True, text=True)
    seconds = time.perf_counter() - t
    if p.returncode not in (0, 1, 3):
        raise SystemExit(f"{code}: synth {' '.join(args)} exited {p.returncode}:\n{p.stderr}")
    obj = json.loads(p.stdout)
    return seconds, {k: obj.get(k) for k in ANSWER_KEYS if k in obj}


def spread(xs: list[float]) -> str:
    return f"{statistics.median(xs):.3f} ({min(xs):.3f}–{max(xs):.3f})"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--old", type=Path, required=True, help="a checkout of the old code")
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--out", type=Path, default=ROOT / "benchmarks" / "results" / "commands.md")
    a = ap.parse_args(argv)
    codes = {"old": a.old.resolve(), "new": ROOT}
    rows, bad = [], 0
    for name, args in CASES:
        times: dict[str, list[float]] = {"old": [], "new": []}
        answers = set()
        for _ in range(a.repeat):
            for which, code in codes.items():
                seconds, answer = run(code, args)
                times[which].append(seconds)
                answers.add(json.dumps(answer, sort_keys=True))
        agree = len(answers) == 1
        bad += not agree
        if not agree:
            print(f"{name}: answers differ: {sorted(answers)}", file=sys.stderr)
        ratio = statistics.median(times["new"]) / statistics.median(times["old"])
        rows.append(f"| {name} | {spread(times['old'])} | {spread(times['new'])} | "
                    f"{ratio:.2f} | {'yes' if agree else '**no**'} | {sorted(answers)[0]} |")
        print(rows[-1], flush=True)
    head = [f"# find-pair and find-disclosure, old and new ({datetime.date.today()})", "",
            f"Machine: {platform.machine()}, {os.cpu_count()} CPUs, Python "
            f"{platform.python_version()}; old = `{codes['old']}`, new = this checkout; "
            f"{a.repeat} runs each, interleaved; wall seconds of the whole process "
            f"(median, min–max).", "",
            f"    python benchmarks/commands.py --old {a.old} --repeat {a.repeat}", "",
            "| case | old s | new s | new / old | same answer | answer |",
            "|---|---|---|---|---|---|"]
    a.out.parent.mkdir(parents=True, exist_ok=True)
    a.out.write_text("\n".join(head + rows) + "\n")
    print(f"wrote {a.out}")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
