"""Instance building against the rest of find-divulged, old and new code in one run.

Run by hand from the repository root (never by CI):

    python benchmarks/instance_views.py --old DIR [--timeout 300] [--observer perfect world]
        PROBLEM.json ...

Each problem file is solved by ``find_divulged`` (``sat``, its defaults,
``explain=False``, the observer replaced by each ``--observer``) in a child
process per (problem, observer, code), old and new one after another, with
``PYTHONPATH`` set to that code's checkout.  The report gives the call's wall
and CPU seconds, the wall (and CPU) seconds of the instance views (the child
wraps ``build_instance`` and the views an ``Instance`` computes when first
asked: ``world_steps``, ``plan_observer``, ``stream_classes``, ...; nested
ones counted once), and the split of the wall time by step (MODEL §4,
:func:`synth.bench.one_run.step_split`): model building (``build`` steps),
the any-size decision, the size search, and the rest (what no step covers:
``build_instance`` itself, verification).  The views asked for inside a step
(the knowledge game's, in the any-size decision) are part of that step too.
A call past ``--timeout`` answers ``unknown``; a child past timeout + 60 s
is killed.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

CHILD = r"""
import dataclasses, json, resource, sys, time
import synth
import synth.encodings.instance as I
from synth.files.io import load_problem
from synth.model.observer import as_observer
from synth.synthesis.divulged import find_divulged
path, observer, timeout = sys.argv[1], sys.argv[2], float(sys.argv[3])
problem = load_problem(path)
problem = dataclasses.replace(problem, observer=as_observer(observer))
from functools import cached_property
spent, spent_cpu, depth = [], [], [0]
def timed(f):
    def g(*a, **k):
        t, c = time.perf_counter(), time.process_time()
        depth[0] += 1
        try:
            return f(*a, **k)
        finally:
            depth[0] -= 1
            if not depth[0]:                # the outermost view only
                spent.append(time.perf_counter() - t)
                spent_cpu.append(time.process_time() - c)
    return g
I.build_instance = timed(I.build_instance)
for name in ("world_steps", "world_posts", "world_graph", "plan_observer", "stream_classes",
             "estimate_groups", "spine"):
    view = cached_property(timed(I.Instance.__dict__[name].func))
    view.__set_name__(I.Instance, name)
    setattr(I.Instance, name, view)
def cpu():
    u = resource.getrusage(resource.RUSAGE_SELF)
    return u.ru_utime + u.ru_stime
c0, t0 = cpu(), time.perf_counter()
r = find_divulged(problem, timeout=timeout, explain=False)
wall, used = time.perf_counter() - t0, cpu() - c0
from synth.bench.one_run import step_split
split = {k.split("_")[0]: v for k, v in step_split(r.steps).items()}
print(json.dumps(dict(synth=synth.__file__, status=str(r.status), states=r.states, wall=wall, cpu=used,
                      instance=sum(spent), instance_cpu=sum(spent_cpu), world=len(problem.world.vertices), **split)))
"""


def run(code: Path, problem: str, observer: str, timeout: float) -> dict:
    env = dict(os.environ, PYTHONPATH=str(code), PYTHONHASHSEED="0")
    t = time.perf_counter()
    try:
        # -P: the working directory's synth must not come before the checkout's
        out = subprocess.run([sys.executable, "-P", "-c", CHILD, problem, observer, str(timeout)],
                             env=env, capture_output=True, text=True, timeout=timeout + 60)
    except subprocess.TimeoutExpired:
        return dict(status="killed", wall=time.perf_counter() - t)
    if out.returncode:
        return dict(status="error", wall=time.perf_counter() - t, message=out.stderr[-300:])
    r = json.loads(out.stdout.strip().splitlines()[-1])
    if not Path(r["synth"]).resolve().is_relative_to(code.resolve()):
        raise SystemExit(f"the child imported {r['synth']}, not the synth of {code}")
    return r


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--old", type=Path, required=True)
    ap.add_argument("--timeout", type=float, default=300.0)
    ap.add_argument("--observer", nargs="+", default=["perfect", "world"])
    ap.add_argument("--out", type=Path)
    ap.add_argument("problems", nargs="+")
    args = ap.parse_args(argv)
    lines = ["| problem | observer | code | status | wall s | CPU s | views (CPU s) | "
             "build | any size | size search | rest |", "|" + "---|" * 11]
    for problem in args.problems:
        name = Path(problem).parent.name
        for observer in args.observer:
            for code, root in (("old", args.old), ("new", ROOT)):
                r = run(root, problem, observer, args.timeout)
                if "instance" in r:
                    rest = r["wall"] - r["build"] - r["decide"] - r["search"]
                    cells = [f"{r['wall']:.2f}", f"{r['cpu']:.2f}", f"{r['instance']:.2f} ({r['instance_cpu']:.2f})",
                             f"{r['build']:.2f}", f"{r['decide']:.2f}", f"{r['search']:.2f}",
                             f"{rest:.2f}"]
                    status = r["status"] + (f" n={r['states']}" if r.get("states") else "")
                else:
                    cells = [f"{r['wall']:.2f}"] + ["–"] * 6
                    status = r["status"]
                line = f"| {name} | {observer} | {code} | {status} | " + " | ".join(cells) + " |"
                print(line, flush=True)
                lines.append(line)
    if args.out:
        args.out.write_text("\n".join(lines) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
