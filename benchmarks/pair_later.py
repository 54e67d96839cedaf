"""find-pair with stipulations in hindsight: old and new code side by side in one run.

Run by hand from the repository root (never by CI):

    python benchmarks/pair_later.py --old DIR [--seeds 400] [--timeout 10]

The problems are those of ``tests/test_pair_hindsight.py`` (:func:`active`): for
each seed and both scopes, a random problem of 4–6 world vertices, two actions and
two observations, merged disclosures, and one ``later(φ)`` or ``later(k, φ)`` on
which the present-tense pair game's pair fails in hindsight (the seeds where
none is found within twelve tries are skipped).  Each is solved by
``find_pair`` in every mode, ``--timeout`` seconds per call, first by the
checkout at ``--old`` (one process, ``PYTHONPATH`` set to it), then by this one.
Prints, per pair of answers, how many calls went from (old status, within) to
(new status, within), every found pair whose sizes differ, and per code the
summed and the largest time inside ``find_pair``.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from collections import Counter
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

CHILD = """
import json, sys, time
import synth
from synth.files.io import problem_from_json
from synth.synthesis.pairs import find_pair
for i, js in enumerate(json.load(open(sys.argv[1]))):
    p = problem_from_json(js)
    for mode in ("cover", "plan", "decoy"):
        t = time.monotonic()
        r = find_pair(p, divulge=mode, timeout=float(sys.argv[2]))
        print(json.dumps([i, mode, str(r.status), r.within, r.states,
                          time.monotonic() - t, synth.__file__]), flush=True)
"""


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--old", type=Path, required=True, help="a checkout of the old code")
    ap.add_argument("--seeds", type=int, default=400)
    ap.add_argument("--timeout", type=float, default=10.0)
    args = ap.parse_args()
    sys.path.insert(0, str(ROOT))
    from synth.files.io import problem_to_json
    from tests.test_pair_hindsight import active
    cases = [problem_to_json(c[0]) for scope in ("divulged", "executed")
             for c in map(lambda s: active(s, scope), range(args.seeds)) if c is not None]
    print(f"{len(cases)} problems, {3 * len(cases)} calls per code", flush=True)
    got = {}
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "cases.json"
        path.write_text(json.dumps(cases))
        for code, root in (("old", args.old.resolve()), ("new", ROOT)):
            out = subprocess.run([sys.executable, "-c", CHILD, str(path), str(args.timeout)],
                                 cwd=tmp, env=dict(os.environ, PYTHONPATH=str(root)),
                                 capture_output=True, text=True, check=True).stdout
            rows = [json.loads(line) for line in out.splitlines()]
            if any(not r[6].startswith(str(root)) for r in rows):
                raise SystemExit(f"the child did not import the code at {root}")
            got[code] = {(r[0], r[1]): r for r in rows}
    changes: Counter = Counter()
    for key, n in got["new"].items():
        o = got["old"][key]
        changes[f"old {o[2]} (within {o[3]}) -> new {n[2]} (within {n[3]})"] += 1
        if o[2] == n[2] == "found" and o[4] != n[4]:
            print(f"sizes differ: problem {key[0]}, {key[1]}: old {o[4]}, new {n[4]}")
    for k, v in sorted(changes.items()):
        print(f"{v:4d}  {k}")
    for code, rows in got.items():
        times = [r[5] for r in rows.values()]
        print(f"{code}: {sum(times):.1f} s summed, {max(times):.2f} s largest")


if __name__ == "__main__":
    main()
