"""The analysis commands on worlds of 10⁵ and 10⁶ vertices: old code, new code and libFAUDES.

Run by hand (never by CI):

    python benchmarks/arrays.py --old /tmp/old-arrays [--new .] [--sizes 100000 1000000]
        [--repeat 1] [--timeout 300] [--data /tmp/arrays-data]
        [--out benchmarks/results/arrays.md]

For each size n it writes (once, into ``--data``) the seeded world of
``benchmarks/analysis.py`` (``make_world(n, 1)``: W, goal, a plan D inside W,
the nondeterministic N) as MODEL §5 files: ``world.json``, ``plan.json``,
``nondet.json`` and ``problem.json`` (h merges u6 and u7, stipulation
``not only(watched)``).  Then it runs, each as a whole process, in turn
(old, new, libFAUDES) for ``--repeat`` rounds:

- ``synth closure problem.json`` and ``synth check problem.json`` (D = P),
  human output to /dev/null, at every size, and ``check`` with the ``world``
  observer (``problem-world.json``: the same problem with ``"observer":
  "world"``);
- ``synth union world.json plan.json -o FILE``, ``synth compare world.json
  plan.json``, ``synth solves`` of ``problem-solves.json`` (goal ∪ terminal:
  the whole of P ⊗ W is searched, and a cycle found) and of
  ``problem-cyclic.json`` (the same, strong-cyclic), and ``synth closure
  problem.json --solution strong-cyclic``, at every size (``--commands``
  picks rows by command);
- ``synth sde nondet.json -o FILE`` and ``synth product world.json plan.json
  -o FILE`` at every size, and at the smallest beside a libFAUDES process that reads the
  same JSON files (``json``), builds ``faudes.Generator``s, runs
  ``faudes.Deterministic`` / ``faudes.Product`` and writes the result
  (``Generator.Write``): what a user of libFAUDES's Python module waits for.

Each process is measured by ``os.wait4``: wall-clock seconds, CPU seconds
(user + system) and peak resident memory.  A run past ``--timeout`` is
killed and reported as such.  The machine is shared: the CPU seconds are
the steadier measure when other jobs run.
"""

from __future__ import annotations

import argparse
import os
import platform
import signal
import subprocess
import sys
import time
from datetime import date
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "benchmarks"))
sys.path.insert(0, str(ROOT))

CLI = "import sys; from synth.cli import main; sys.argv[0] = 'synth'; main()"

FAUDES = r"""
import contextlib, io, json, sys
with contextlib.redirect_stdout(io.StringIO()):
    import faudes
def generator(path):
    doc = json.load(open(path))
    g = faudes.Generator()
    g.StateNamesEnabled(False)
    labels = set(doc.get("actions", [])) | set(doc.get("observations", []))
    for _, _, ls in doc["edges"]:
        labels.update([ls] if isinstance(ls, str) else ls)
    ev = {x: g.InsEvent(x) for x in sorted(labels)}
    idx = {}
    for i, v in enumerate(doc["vertices"], 1):
        g.InsState(i)
        idx[v] = i
    for v in doc["initial"]:
        g.SetInitState(idx[v])
    g.InjectMarkedStates(g.States())
    st = g.SetTransition
    for u, v, ls in doc["edges"]:
        s, t = idx[u], idx[v]
        for x in ([ls] if isinstance(ls, str) else ls):
            st(s, ev[x], t)
    return g
op, out, *files = sys.argv[1:]
r = faudes.Generator()
r.StateNamesEnabled(False)
gs = [generator(f) for f in files]
if op == "sde":
    faudes.Deterministic(gs[0], r)
else:
    faudes.Product(gs[0], gs[1], r)
r.Write(out)
print(r.Size(), r.TransRelSize())
"""


def write_world(n: int, folder: Path) -> Path:
    """The files of size ``n`` in ``folder`` (made once); returns problem.json."""
    problem = folder / "problem.json"
    if problem.is_file():
        _world_observer(problem)
        return problem
    from analysis import DISCLOSURE, STIPULATION, make_world
    from synth.files.writing import save_json
    from synth.model.json_form import pgraph_to_json
    folder.mkdir(parents=True, exist_ok=True)
    W, goal, D, N = make_world(n, 1)
    save_json(pgraph_to_json(W), folder / "world.json")
    save_json(pgraph_to_json(D), folder / "plan.json")
    save_json(pgraph_to_json(N), folder / "nondet.json")
    terminal = sorted(v for v in D.vertices if not D.out(v))
    save_json({"world": "world.json", "goal": sorted(goal), "plan": "plan.json",
               "terminal": terminal, "disclosure": DISCLOSURE,
               "stipulations": [STIPULATION]}, problem)
    _world_observer(problem)
    return problem


def _world_observer(problem: Path) -> None:
    """``problem-world.json`` beside ``problem``: the same with the ``world`` observer."""
    import json
    target = problem.with_name("problem-world.json")
    if not target.is_file():
        doc = json.loads(problem.read_text(encoding="utf-8"))
        target.write_text(json.dumps(dict(doc, observer="world"), indent=1), encoding="utf-8")


def measure(argv: list[str], env: dict, cwd: Path, timeout: float) -> dict:
    """Wall seconds, CPU seconds and peak RSS (MiB) of one process (``os.wait4``)."""
    start = time.perf_counter()
    proc = subprocess.Popen(argv, env=env, cwd=cwd, stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE, start_new_session=True)
    deadline = start + timeout
    while True:
        pid, status, usage = os.wait4(proc.pid, os.WNOHANG)
        if pid:
            break
        if time.perf_counter() > deadline:
            os.killpg(proc.pid, signal.SIGKILL)
            pid, status, usage = os.wait4(proc.pid, 0)
            return {"timeout": True, "wall": time.perf_counter() - start}
        time.sleep(0.02)
    wall = time.perf_counter() - start
    code = os.waitstatus_to_exitcode(status)
    err = proc.stderr.read().decode(errors="replace")
    proc.returncode = code
    if code not in (0, 1):
        raise SystemExit(f"{argv[2:]} exited {code}: {err[-500:]}")
    return {"wall": wall, "cpu": usage.ru_utime + usage.ru_stime,
            "rss": usage.ru_maxrss / 1024, "timeout": False}


def write_variants(folder: Path) -> None:
    """The problem files the ``solves`` rows read, made once beside problem.json:
    ``problem-solves.json`` (the goal is V_goal ∪ V_term, so that no terminal state
    fails and the search covers all of P ⊗ W) and ``problem-cyclic.json`` (the same
    with ``"solution": "strong-cyclic"``)."""
    import json
    cyclic = folder / "problem-cyclic.json"
    if cyclic.is_file():
        return
    doc = json.loads((folder / "problem.json").read_text(encoding="utf-8"))
    doc["goal"] = sorted(set(doc["goal"]) | set(doc["terminal"]))
    (folder / "problem-solves.json").write_text(json.dumps(doc, indent=1), encoding="utf-8")
    doc["solution"] = "strong-cyclic"
    cyclic.write_text(json.dumps(doc, indent=1), encoding="utf-8")


def language_rows(n: int, out: Path) -> list[tuple[str, list, list]]:
    """The rows of the commands that ran the reference algorithms before (issue 29
    item 2): union, compare, solves (both solution concepts), strong-cyclic closure."""
    return [(f"union, {n:.0e}", ["union", "world.json", "plan.json", "-o",
                                 str(out / "union.json")], []),
            (f"compare, {n:.0e}", ["compare", "world.json", "plan.json"], []),
            (f"solves strong, {n:.0e}", ["solves", "problem-solves.json"], []),
            (f"solves strong-cyclic, {n:.0e}", ["solves", "problem-cyclic.json"], []),
            (f"closure strong-cyclic, {n:.0e}", ["closure", "problem.json", "--solution",
                                                 "strong-cyclic"], [])]


def rows_for(n: int, folder: Path, out: Path, smallest: bool) -> list[tuple[str, list, list]]:
    """(row name, synth arguments, libFAUDES arguments or []) for size ``n``."""
    rows = [(f"closure, {n:.0e}", ["closure", "problem.json"], []),
            (f"check, {n:.0e}", ["check", "problem.json"], []),
            (f"check world, {n:.0e}", ["check", "problem-world.json"], [])] \
        + language_rows(n, out)
    rows = [(f"sde, {n:.0e}", ["sde", "nondet.json", "-o", str(out / "sde.json")],
             ["sde", str(out / "sde.gen"), "nondet.json"] if smallest else []),
            (f"product, {n:.0e}", ["product", "world.json", "plan.json", "-o",
                                   str(out / "product.json")],
             ["product", str(out / "product.gen"), "world.json", "plan.json"]
             if smallest else [])] + rows
    return rows


def cell(m: dict | None, key: str) -> str:
    if m is None:
        return "—"
    if m["timeout"]:
        return f"> {m['wall']:.0f}" if key == "wall" else "killed"
    return f"{m[key]:.2f}" if key != "rss" else f"{m[key]:.0f}"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--old", type=Path, required=True, help="a checkout of the old code")
    ap.add_argument("--new", type=Path, default=ROOT)
    ap.add_argument("--sizes", type=int, nargs="+", default=[100_000, 1_000_000])
    ap.add_argument("--repeat", type=int, default=1)
    ap.add_argument("--timeout", type=float, default=300.0)
    ap.add_argument("--data", type=Path, default=Path("/tmp/arrays-data"))
    ap.add_argument("--skip-old", nargs="*", default=[], metavar="ROW",
                    help="rows not to run with the old code (e.g. 'check, 1e+06')")
    ap.add_argument("--only", nargs="*", default=None, metavar="COMMAND",
                    help="run only these commands (e.g. closure check 'check world')")
    ap.add_argument("--out", type=Path, default=ROOT / "benchmarks" / "results" / "arrays.md")
    ap.add_argument("--commands", nargs="*", default=None, metavar="COMMAND",
                    help="run only the rows of these commands (e.g. 'union solves')")
    args = ap.parse_args()
    versions = {"old": args.old.resolve(), "new": args.new.resolve()}
    load = os.getloadavg()
    results: dict = {}
    order = []
    for n in sorted(args.sizes):
        folder = args.data / f"w{n}"
        write_world(n, folder)
        write_variants(folder)
        scratch = args.data / "out"
        scratch.mkdir(parents=True, exist_ok=True)
        for name, synth_args, faudes_args in rows_for(n, folder, scratch, n == min(args.sizes)):
            if args.commands is not None and synth_args[0] not in args.commands:
                continue
            if args.only is not None and name.split(",")[0] not in args.only:
                continue
            order.append(name)
            for _ in range(args.repeat):
                for v, code in versions.items():
                    if v == "old" and name in args.skip_old:
                        continue
                    env = dict(os.environ, PYTHONPATH=str(code))
                    m = measure([sys.executable, "-c", CLI, *synth_args], env, folder,
                                args.timeout)
                    results.setdefault((name, v), []).append(m)
                    print(f"{name:16} {v:6} {m}", flush=True)
                if faudes_args:
                    m = measure([sys.executable, "-c", FAUDES, *faudes_args], dict(os.environ),
                                folder, args.timeout)
                    results.setdefault((name, "libFAUDES"), []).append(m)
                    print(f"{name:16} faudes {m}", flush=True)
    text = report(results, order, args, load)
    args.out.write_text(text, encoding="utf-8")
    print(text)
    return 0


def best(ms: list | None) -> dict | None:
    if not ms:
        return None
    done = [m for m in ms if not m["timeout"]]
    return min(done, key=lambda m: m["wall"]) if done else ms[0]


def report(results: dict, order: list, args, load) -> str:
    from synth.bench.machine import processor
    lines = ["# Analysis commands on large worlds: old, new, libFAUDES", "",
             f"{date.today()}, {processor()}, {os.cpu_count()} vCPUs shared with other jobs "
             f"(load average {load[0]:.1f} at the start, {os.getloadavg()[0]:.1f} at the end), "
             f"Python {platform.python_version()}; "
             f"`python benchmarks/arrays.py --old {args.old} --sizes "
             f"{' '.join(map(str, args.sizes))} --repeat {args.repeat}`; worlds of "
             "`benchmarks/analysis.py` (`make_world(n, 1)`).  Each command is one whole "
             "process (start-up, reading the JSON, the algorithm, the output); best of the "
             "rounds by wall time; CPU = user + system seconds; RSS = peak resident MiB.  "
             "Other jobs shared the two vCPUs, so wall time exceeds CPU time by their share.",
             "", "| command | old wall | old CPU | old RSS | new wall | new CPU | new RSS | "
             "libFAUDES wall | libFAUDES CPU | libFAUDES RSS | new / old CPU | "
             "new / libFAUDES CPU | new / libFAUDES RSS |",
             "|---|" + "---:|" * 12]
    for name in order:
        o, n, f = (best(results.get((name, v))) for v in ("old", "new", "libFAUDES"))

        def ratio(a, b, key):
            if not a or not b or a["timeout"] or b["timeout"]:
                return "—"
            return f"{a[key] / b[key]:.2f}"
        lines.append(f"| {name} | " + " | ".join(cell(m, k) for m in (o, n, f)
                                                 for k in ("wall", "cpu", "rss"))
                     + f" | {ratio(n, o, 'cpu')} | {ratio(n, f, 'cpu')} | {ratio(n, f, 'rss')} |")
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    sys.exit(main())
