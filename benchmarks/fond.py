"""The FOND benchmark collection as a benchmark (issue 28 items 3 and 4).

Run by hand from the repository root (never by CI), on a local checkout of
the public collection https://github.com/AI-Planning/fond-domains (its files
are read where they are, never copied into this repository):

    python benchmarks/fond.py PATH [--k 2] [--timeout 60] [--max-states 100000]
                              [--pair-timeout S] [--domains NAME ...] [--jobs 1] [--skip N]
                              [--budget S] [--import-only] [--skip-pair]
                              [--out benchmarks/results/fond.md]

PATH is the checkout (or its ``benchmarks/`` folder).  Every sub-folder
holding PDDL files is a domain.

**Discovery** (:func:`discover`).  Each ``*.pddl`` file is read far enough
to see whether it defines a ``(domain`` or a ``(problem``; a file that
defines neither is ignored, so are other extensions (``.fip``, generators).
A problem's domain file is, in this order: a per-problem domain named after
it (``p_10_1.pddl`` → ``d_10_1-fixed.pddl``, ``d_10_1.pddl``; ``p01.pddl`` →
``domain_p01.pddl``; ``pb3.pddl`` → ``dm3.pddl``), then ``domain-fixed.pddl``,
``domain.pddl``, then the only domain file of the folder whose ``(domain
NAME)`` is the problem's ``(:domain NAME)``.  ``-fixed`` files are the
collection's own repairs (declared requirements, fixed PDDL bugs), so they
come first.  A problem without a domain file is reported, not run.  Only the
folder's own files count, unless it has none: then its sub-folders'; a
sub-folder of a folder with files of its own is a domain of its own, named
by its path (``forest/original-problems``, the unrepaired IPC files, whose
type ``problem`` ``import-pddl`` renames: the ``pddl`` package refuses it
as a keyword).  ``--skip N`` leaves out the N smallest problems of each
domain (to measure the next ones).

**Order** (:func:`smallest`): problems by file size in bytes, then by name
with numbers compared as numbers (``p2`` before ``p10``); the ``--k``
smallest of each domain are run.  File size is a proxy for the number of
objects and initial facts; it does not predict the number of reachable
states, which is what the import measures.

**Steps**, each in its own process (``synth`` of this checkout's
environment) with a time limit, so a slow problem cannot hang the run:

1. ``synth import-pddl DOMAIN PROBLEM --json --timeout T --max-states N``:
   states, vertices, edges, wall seconds (of the whole process, so parsing
   and writing included) its processor time (``cpu s``: the machine is shared, so wall time
   varies with the load) and states per second; or the error, classified as
   ``over-limit`` (more than N states or outcomes), ``over-bindings`` (the
   grounder's limit on the parameter bindings of the actions), ``unsupported`` (a PDDL
   feature synth refuses by name), ``timeout`` (exit 3), ``error`` (any
   other exit 2: the first line of the message is kept).
2. ``synth closure --json`` under ``--solution strong`` and
   ``--solution strong-cyclic``: solvable, and the size of P* (vertices,
   edges).
3. ``synth find-pair --json --timeout T --solution C`` on the problem with a
   generated stipulation, C ``strong`` when a strong plan exists and
   ``strong-cyclic`` when only a strong-cyclic one does (marked ``(sc)`` in the
   table):
   ``not only(G)`` for each ground atom G of one predicate, the atoms true
   in the initial state left out (as ``import-pddl --private`` does, since
   the observer knows the start).  The predicate (:func:`private_predicate`)
   is, generically, the one with the most ground atoms that change value
   among the reachable states (true in some, false in others; ties by
   name): in most domains that is the robot's or vehicle's position
   (``vehicle-at``, ``at``) or the arrangement (``on``), the thing an
   onlooker would want hidden.  Recorded: status, |D|, |P|, seconds.
4. An independent fixpoint (:func:`oracle`) over the written ``world.json``
   and the goal: the strong least fixpoint (an act vertex is good if some
   action leads to an obs vertex all of whose, at least one, successors are
   good) and the strong-cyclic greatest fixpoint (the largest S such that
   from every state of S some action whose outcomes all stay in S leads,
   through such actions, to the goal); compared with synth's two answers.
   Skipped above ``--oracle-states`` states.

**The whole collection** (``--all --log FILE [--stop-after N]``, implies
``--import-only``): every problem of every domain, one process at a time,
round by round (the smallest problem of each domain, then the second
smallest of each, ...), each row appended to the JSON-lines ``--log`` as it
is done, so a stopped run resumes where it was (problems already in the log
are not run again).  With ``--stop-after N`` a domain is left after N
consecutive problems that were refused for more than ``--max-states`` states
or ran out of ``--timeout`` (the larger problems of that domain are listed as
``not run (stop rule)``).  A timed-out row keeps the states found by then
(from the progress lines) in ``note``.

**Old against new** (``--compare OLD_SYNTH --only DOMAIN/PROBLEM ...``): the
import of each named problem by the ``synth`` executable OLD_SYNTH (another
checkout's environment) and by this one's, one process at a time, old first,
each with ``--timeout``; the table gives both (states, wall and processor
seconds) and whether the three files written are byte for byte the same.

``--import-only`` runs step 1 only (for item 3's measurement: does every
problem with at most 100 000 states import within 10 s).  ``--budget S``
stops starting new steps after S seconds (the rest is reported as not
run).  The report (Markdown, ``--out``) gives the machine, the date, the
commit of the collection checkout and the exact command, one row per
problem, the counts and the disagreements with the oracle; a CSV with the
same rows is written beside it.
"""

from __future__ import annotations

import argparse
import csv
import datetime
import json
import os
import platform
import re
import shlex
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from synth.bench.machine import processor                  # noqa: E402

_DEFINE = re.compile(r"\(\s*define\s*\(\s*(domain|problem)\s+([^\s()]+)", re.I)
_OF_DOMAIN = re.compile(r"\(\s*:domain\s+([^\s()]+)", re.I)


# --------------------------------------------------------------------- discovery

def _head(path: Path, limit: int = 1 << 16) -> str:
    try:
        with open(path, encoding="utf-8", errors="replace") as f:
            text = f.read(limit)
    except OSError:
        return ""
    return "\n".join(line.split(";", 1)[0] for line in text.splitlines())


def kind_of(path: Path) -> tuple[str | None, str | None, str | None]:
    """(``"domain"``/``"problem"``/None, its name, for a problem the domain it names)."""
    text = _head(path)
    m = _DEFINE.search(text)
    if not m:
        return None, None, None
    kind, name = m.group(1).lower(), m.group(2).lower()
    of = None
    if kind == "problem":
        d = _OF_DOMAIN.search(text)
        of = d.group(1).lower() if d else None
    return kind, name, of


def _natural(name: str) -> list:
    return [int(t) if t.isdigit() else t for t in re.split(r"(\d+)", name)]


def _own_domain_names(stem: str) -> list[str]:
    """File stems a per-problem domain of the problem ``stem`` may have."""
    out = []
    m = re.fullmatch(r"p(_.+)", stem)
    if m:
        out += [f"d{m.group(1)}-fixed", f"d{m.group(1)}"]
    out += [f"domain_{stem}-fixed", f"domain_{stem}", f"domain-{stem}", f"{stem}-domain"]
    m = re.fullmatch(r"pb_?(\d+)", stem)
    if m:
        out += [f"dm{m.group(1)}"]
    return out


@dataclass
class Problem:
    domain_name: str          # the folder
    problem: Path
    domain: Path | None
    size: int                 # bytes of the problem file
    note: str = ""

    @property
    def name(self) -> str:
        return self.problem.stem


def discover(root: Path) -> dict[str, list[Problem]]:
    """Every domain folder under ``root`` and its problems, each with its domain file."""
    root = Path(root)
    if (root / "benchmarks").is_dir():
        root = root / "benchmarks"
    found: dict[str, list[Problem]] = {}
    folders = sorted(p for p in root.iterdir() if p.is_dir() and not p.name.startswith("."))
    for folder in list(folders):        # a folder with its own files: its sub-folders apart
        if any(folder.glob("*.pddl")):
            folders += sorted(p for p in folder.iterdir() if p.is_dir() and any(p.glob("*.pddl")))
    for folder in folders:
        name = folder.relative_to(root).as_posix()
        files = sorted(folder.glob("*.pddl")) or sorted(folder.rglob("*.pddl"))
        kinds = {f: kind_of(f) for f in files}
        domains = {f: k for f, k in kinds.items() if k[0] == "domain"}
        problems = [f for f, k in kinds.items() if k[0] == "problem"]
        if not problems:
            continue
        out = []
        for p in problems:
            d, note = _domain_for(p, domains, kinds[p][2])
            out.append(Problem(name, p, d, p.stat().st_size, note))
        found[name] = out
    return found


def _domain_for(problem: Path, domains: dict, wanted: str | None) -> tuple[Path | None, str]:
    here = {f: k for f, k in domains.items() if f.parent == problem.parent}
    by_stem = {f.stem: f for f in here}
    for stem in _own_domain_names(problem.stem):
        if stem in by_stem:
            return by_stem[stem], ""
    for stem in ("domain-fixed", "domain"):
        f = by_stem.get(stem)
        if f is not None and (wanted is None or here[f][1] == wanted):
            return f, ""
    same = [f for f, k in here.items() if k[1] == wanted]
    if len(same) == 1:
        return same[0], ""
    if not same:
        return None, f"no domain file for (:domain {wanted})"
    return None, f"{len(same)} domain files define {wanted}: " + ", ".join(f.name for f in same)


def smallest(problems: list[Problem], k: int, skip: int = 0) -> list[Problem]:
    """The ``k`` smallest problems (file size, then natural name order) after the ``skip``
    smallest."""
    return sorted(problems, key=lambda p: (p.size, _natural(str(p.problem))))[skip:skip + k]


# --------------------------------------------------------------------- steps

def synth_command() -> list[str]:
    exe = Path(sys.executable).parent / "synth"
    return [str(exe)] if exe.exists() else [sys.executable, "-m", "synth"]


_CPU = ("import resource, subprocess, sys; r = subprocess.run(sys.argv[1:]); "
        "u = resource.getrusage(resource.RUSAGE_CHILDREN); "
        "sys.stderr.write(f'\\ncpu-seconds {u.ru_utime + u.ru_stime:.3f}\\n'); "
        "sys.stderr.write(f'peak-rss-kb {u.ru_maxrss}\\n'); sys.exit(r.returncode)")


def run(cmd: list[str], limit: float, cpu: bool = False) -> tuple[int | None, str, str, float]:
    """(exit code or None on the time limit, stdout, stderr, wall seconds).

    The command runs in its own session, killed as a whole at the limit.
    With ``cpu``, it runs under a small Python wrapper that appends
    ``cpu-seconds X`` (the command's processor time) to stderr.
    """
    if cpu:
        cmd = [sys.executable, "-c", _CPU, *cmd]
    t = time.perf_counter()
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                         start_new_session=True)
    try:
        out, err = p.communicate(timeout=limit)
        return p.returncode, out, err, time.perf_counter() - t
    except subprocess.TimeoutExpired:
        try:
            os.killpg(p.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        out, err = p.communicate()
        return None, out or "", err or "", time.perf_counter() - t


def cpu_seconds(err: str) -> float | None:
    m = re.search(r"^cpu-seconds ([0-9.]+)$", err, re.M)
    return float(m.group(1)) if m else None


def peak_mb(err: str) -> int | None:
    """The peak resident memory (MB) the ``cpu`` wrapper of :func:`run` reported."""
    m = re.search(r"^peak-rss-kb ([0-9]+)$", err, re.M)
    return round(int(m.group(1)) / 1024) if m else None


def _message(err: str) -> str:
    """The error line of a synth command's stderr (not its progress lines)."""
    lines = [ln.strip() for ln in err.splitlines() if ln.strip()]
    for ln in lines:
        if ln.startswith("synth: error:") or ln.startswith("Error"):
            ln = ln.removeprefix("synth: error:").strip()
            return re.sub(r"^\S*/([^/\s]+\.pddl): ", r"\1: ", ln)[:240]
    lines = [ln for ln in lines if not re.match(r"(exploring|grounding|parsing|writing|"
                                                r"cpu-seconds|peak-rss-kb)\b", ln)]
    return lines[-1][:240] if lines else ""


def classify(code: int | None, err: str) -> str:
    if code is None or code == 3:
        return "timeout"
    low = err.lower()
    if "more than" in low and "bindings" in low:
        return "over-bindings"
    if "more than" in low and ("states" in low or "outcomes" in low):
        return "over-limit"
    if any(w in low for w in ("not supported", "unsupported", "refused", "synth reads", "does not support")):
        return "unsupported"
    return "error"


def parse_atom(text: str) -> tuple[str, ...]:
    if "(" not in text:
        return (text,)
    head, rest = text.split("(", 1)
    args = rest.rstrip(")")
    return (head, *([a for a in args.split(",")] if args else []))


def private_predicate(states: dict[str, list[str]], initial: str) -> tuple[str | None, list[str]]:
    """The predicate with the most ground atoms that change value, and its atoms not true initially.

    An atom changes if it is true in some reachable state and false in
    another; ties go to the predicate name first in alphabetical order.
    """
    seen: dict[str, int] = {}
    n = len(states)
    for atoms in states.values():
        for a in atoms:
            seen[a] = seen.get(a, 0) + 1
    changing: dict[str, list[str]] = {}
    for a, c in seen.items():
        if c < n:
            changing.setdefault(parse_atom(a)[0], []).append(a)
    if not changing:
        return None, []
    pred = min(changing, key=lambda p: (-len(changing[p]), p))
    start = set(states.get(initial, ()))
    return pred, sorted(a for a in changing[pred] if a not in start)


def stipulations_for(atoms: list[str]) -> list[str]:
    from synth.files.pddl.names import group_name
    from synth.model.formula import name_text
    return [f"not only({name_text(group_name(parse_atom(a)))})" for a in atoms]


def oracle(world: dict, goal: list[str]) -> tuple[bool, bool]:
    """(strong solvable, strong-cyclic solvable) by plain fixpoints over world.json."""
    kind = world["vertices"]
    succ: dict[str, list[str]] = {v: [] for v in kind}
    for a, b, _ in world["edges"]:
        succ[a].append(b)
    goal = set(goal)
    acts = [v for v, k in kind.items() if k == "act"]

    def attractor(inside: set[str]) -> set[str]:
        # least fixpoint: act vertices with an action all of whose outcomes are good
        good = set(goal & inside)
        changed = True
        while changed:
            changed = False
            for v in acts:
                if v in good or v not in inside:
                    continue
                for o in succ[v]:
                    if succ[o] and all(s in good for s in succ[o]):
                        good.add(v)
                        changed = True
                        break
        return good

    def cyclic() -> set[str]:
        s = set(acts)
        while True:
            safe = {v: [o for o in succ[v] if succ[o] and all(x in s for x in succ[o])] for v in s}
            # reach the goal backwards through safe actions (any outcome may be the one taken)
            reach = set(goal & s)
            changed = True
            while changed:
                changed = False
                for v in s:
                    if v in reach:
                        continue
                    if any(any(x in reach for x in succ[o]) for o in safe[v]):
                        reach.add(v)
                        changed = True
            if reach == s:
                return s
            s = reach

    init = world["initial"]
    strong = attractor(set(acts))
    cyc = cyclic()
    return any(i in strong for i in init), any(i in cyc for i in init)


@dataclass
class Row:
    domain: str
    problem: str
    bytes: int
    domain_file: str = ""
    import_status: str = "not run"
    states: int | None = None
    vertices: int | None = None
    edges: int | None = None
    import_s: float | None = None
    import_cpu: float | None = None
    states_per_s: float | None = None
    message: str = ""
    strong: str = ""
    strong_closure: str = ""
    cyclic: str = ""
    cyclic_closure: str = ""
    closure_s: float | None = None
    predicate: str = ""
    stipulations: int | None = None
    pair_status: str = ""
    pair_solution: str = ""
    pair_d: int | None = None
    pair_p: int | None = None
    pair_s: float | None = None
    oracle_strong: str = ""
    oracle_cyclic: str = ""
    extra: dict = field(default_factory=dict)


COLUMNS = [f for f in Row.__dataclass_fields__ if f != "extra"]


def _closure(problem: Path, solution: str, limit: float) -> tuple[str, str, float]:
    code, out, err, secs = run(synth_command() + ["closure", str(problem), "--json",
                                                  "--solution", solution], limit)
    if code is None:
        return "timeout", "", secs
    if code != 0:
        return "error", _message(err), secs
    d = json.loads(out)
    c = d.get("closure")
    size = f"{len(c['vertices'])}/{len(c['edges'])}" if c else "0"
    return ("yes" if d["solvable"] else "no"), size, secs


def measure(p: Problem, args, work: Path, stop_at: float) -> Row:
    row = Row(p.domain_name, p.name, p.size, p.domain.name if p.domain else "")
    if p.domain is None:
        row.import_status, row.message = "no domain", p.note
        return row
    if time.monotonic() > stop_at:
        return row
    out = work / f"{p.domain_name}__{p.name}"
    cmd = synth_command() + ["import-pddl", str(p.domain), str(p.problem), "-o", str(out), "--json",
                             "--timeout", str(args.timeout), "--max-states", str(args.max_states)]
    code, so, err, secs = run(cmd, args.timeout + 30, cpu=True)
    row.import_s = round(secs, 2)
    row.import_cpu = cpu_seconds(err)
    if code != 0:
        row.import_status = classify(code, err)
        row.message = (_message(err) if code is not None
                       else f"killed after {secs:.0f} s (past its own --timeout)")
        found = re.findall(r"exploring: (\d+) states expanded, (\d+) found", err)
        if row.import_status == "timeout" and found:
            row.message += f" ({found[-1][1]} states found, {found[-1][0]} expanded by then)"
        return row
    info = json.loads(so)
    row.import_status = "ok"
    row.states, row.vertices, row.edges = info["states"], info["vertices"], info["edges"]
    row.states_per_s = round(row.states / secs, 1) if secs > 0 else None
    if args.import_only:
        return row
    problem = out / "problem.json"
    for solution, attr in (("strong", "strong"), ("strong-cyclic", "cyclic")):
        if time.monotonic() > stop_at:
            return row
        status, size, s = _closure(problem, solution, args.timeout)
        setattr(row, attr, status)
        setattr(row, attr + "_closure", size)
        row.closure_s = round((row.closure_s or 0) + s, 2)
    if row.states <= args.oracle_states:
        world = json.loads((out / "world.json").read_text())
        goal = json.loads(problem.read_text())["goal"]
        s, c = oracle(world, goal)
        row.oracle_strong, row.oracle_cyclic = ("yes" if s else "no"), ("yes" if c else "no")
    if time.monotonic() > stop_at or args.skip_pair:
        return row
    states = json.loads((out / "states.json").read_text())["states"]
    world_initial = "s0" if "s0" in states else min(states, key=_natural)
    pred, atoms = private_predicate(states, world_initial)
    row.predicate = pred or "-"
    if not atoms:
        row.pair_status = "no stipulation"
        return row
    stips = stipulations_for(atoms)
    row.stipulations = len(stips)
    spec = json.loads(problem.read_text())
    spec["stipulations"] = stips
    private = out / "problem-private.json"
    private.write_text(json.dumps(spec))
    # the concept the problem has plans for: strong if any, else strong-cyclic (FOND's)
    row.pair_solution = "strong-cyclic" if row.strong != "yes" and row.cyclic == "yes" \
        else "strong"
    code, so, err, secs = run(synth_command() + ["find-pair", str(private), "--json",
                                                 "--timeout", str(args.pair_timeout),
                                                 "--solution", row.pair_solution],
                              args.pair_timeout + 30)
    row.pair_s = round(secs, 2)
    if code is None:
        row.pair_status = "killed"
    elif so.strip().startswith("{"):
        d = json.loads(so)
        row.pair_status = d["status"]
        row.pair_d, row.pair_p = d.get("states"), d.get("plan_states")
    else:
        row.pair_status = f"exit {code}"
        row.message = _message(err)
    return row


# --------------------------------------------------------------------- report

def machine() -> str:
    model = processor()
    load = " ".join(f"{x:.1f}" for x in os.getloadavg()) if hasattr(os, "getloadavg") else "n/a"
    return f"{platform.system()} {platform.machine()}, {os.cpu_count()} CPUs ({model}), load {load}, Python {platform.python_version()}"


def git_commit(path: Path) -> str:
    try:
        return subprocess.run(["git", "-C", str(path), "log", "-1", "--format=%H (%cs)"],
                              capture_output=True, text=True, timeout=10).stdout.strip() or "n/a"
    except (OSError, subprocess.SubprocessError):
        return "n/a"


def _cell(v) -> str:
    return "" if v is None else str(v)


def report(rows: list[Row], args, command: str, started: str, wall: float, missing: list[Problem]) -> str:
    lines = ["# The FOND collection (`benchmarks/fond.py`)", "",
             f"- date: {started} UTC, {wall:.0f} s in all",
             f"- machine: {machine()}",
             f"- synth: commit {git_commit(ROOT)}",
             f"- collection: {Path(args.path).resolve()} at commit {git_commit(Path(args.path))}",
             f"- command: `{command}`", ""]
    ok = [r for r in rows if r.import_status == "ok"]
    lines += [f"{len(rows)} problems run, {len(ok)} imported; "
              + ", ".join(f"{s}: {sum(r.import_status == s for r in rows)}"
                          for s in sorted({r.import_status for r in rows} - {"ok"})), ""]
    if not args.import_only:
        for attr, label in (("strong", "strong"), ("cyclic", "strong-cyclic")):
            vals = [getattr(r, attr) for r in ok]
            lines.append(f"- {label} plan: yes {vals.count('yes')}, no {vals.count('no')}, "
                         f"other {len(vals) - vals.count('yes') - vals.count('no')}")
        checked = [r for r in ok if r.oracle_strong and r.strong in ("yes", "no")
                   and r.cyclic in ("yes", "no")]
        for r in ok:
            if r.oracle_strong and r not in checked:
                lines.append(f"  - not compared (synth {r.strong}/{r.cyclic}): {r.domain}/{r.problem}, "
                             f"oracle {r.oracle_strong}/{r.oracle_cyclic}")
        agree = [r for r in checked if r.oracle_strong == r.strong and r.oracle_cyclic == r.cyclic]
        lines.append(f"- oracle (independent fixpoint): {len(checked)} checked, {len(agree)} agree")
        for r in checked:
            if r not in agree:
                lines.append(f"  - DISAGREES: {r.domain}/{r.problem}: synth {r.strong}/{r.cyclic}, "
                             f"oracle {r.oracle_strong}/{r.oracle_cyclic}")
        pairs = [r.pair_status + (" (strong-cyclic)" if r.pair_solution == "strong-cyclic"
                                  else "") for r in ok if r.pair_status]
        lines.append("- find-pair: " + ", ".join(f"{s} {pairs.count(s)}" for s in sorted(set(pairs))))
        lines.append("")
    small = [r for r in ok if r.states <= 100_000]
    slow = [r for r in small if r.import_s > 10 or (r.import_cpu or 0) > 10]
    lines.append(f"Import within 10 s: {len(small) - len(slow)} of the {len(small)} imported problems "
                 f"(≤ 100 000 states); slower: "
                 + (", ".join(f"{r.domain}/{r.problem} ({r.states} states, {r.import_s} s, cpu {r.import_cpu} s)" for r in slow)
                    or "none"))
    lines.append("")
    if getattr(args, "all", False):
        lines += summary(rows)
    head = ["domain", "problem", "bytes", "import", "states", "vertices", "import s", "cpu s",
            "states/s"]
    if not args.import_only:
        head += ["strong", "P* strong", "strong-cyclic", "P* cyclic", "oracle", "predicate",
                 "stips", "find-pair", "|D|/|P|", "pair s"]
    head += ["note"]
    lines += ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in rows:
        cells = [r.domain, r.problem, r.bytes, r.import_status, r.states, r.vertices, r.import_s,
                 r.import_cpu, r.states_per_s]
        if not args.import_only:
            orc = f"{r.oracle_strong}/{r.oracle_cyclic}" if r.oracle_strong else ""
            dp = f"{r.pair_d}/{r.pair_p}" if r.pair_d is not None else ""
            pair = r.pair_status + (" (sc)" if r.pair_solution == "strong-cyclic"
                                    and r.pair_status else "")
            cells += [r.strong, r.strong_closure, r.cyclic, r.cyclic_closure, orc, r.predicate,
                      r.stipulations, pair, dp, r.pair_s]
        cells += [r.message.replace("|", "\\|")]
        lines.append("| " + " | ".join(_cell(c) for c in cells) + " |")
    if missing:
        lines += ["", "Problems without a domain file (not run): "
                  + ", ".join(f"{p.domain_name}/{p.name} ({p.note})" for p in missing)]
    return "\n".join(lines) + "\n"


def summary(rows: list[Row]) -> list[str]:
    """Markdown lines: processor-time figures and one row per domain (for ``--all``)."""
    ok = [r for r in rows if r.import_status == "ok" and r.import_cpu]
    big = [r for r in ok if r.states >= 10_000]
    out = [f"- CPU > 10 s among the imported: "
           f"{sum(r.import_cpu > 10 for r in ok)}; wall > 10 s: {sum(r.import_s > 10 for r in ok)}"
           f" (the machine's load makes wall time 2–4 × the CPU time)"]
    if big:
        rate = sum(r.states for r in big) / sum(r.import_cpu for r in big)
        out.append(f"- states per CPU second, whole process (start-up, parsing, grounding, "
                   f"exploring, writing), over the {len(big)} imports of ≥ 10 000 states: "
                   f"{rate:.0f} (their median: "
                   f"{sorted(r.states / r.import_cpu for r in big)[len(big) // 2]:.0f})")
    out += ["", "| domain | problems | imported | over the state limit | over the binding limit "
            "| timeout | other | not run | largest imported (states) | most CPU s (problem) |",
            "|" + "---|" * 10]
    for d in dict.fromkeys(r.domain for r in rows):
        rs = [r for r in rows if r.domain == d]
        imp = [r for r in rs if r.import_status == "ok"]
        count = {k: sum(r.import_status == k for r in rs)
                 for k in ("ok", "over-limit", "over-bindings", "timeout")}
        waiting = sum(r.import_status.startswith("not run") for r in rs)
        other = len(rs) - sum(count.values()) - waiting
        largest = max((r.states for r in imp), default="")
        worst = max(imp, key=lambda r: r.import_cpu or 0, default=None)
        out.append(f"| {d} | {len(rs)} | {count['ok']} | {count['over-limit']} "
                   f"| {count['over-bindings']} | {count['timeout']} | {other} | {waiting} "
                   f"| {largest} | {f'{worst.import_cpu} ({worst.problem})' if worst else ''} |")
    return out + [""]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("path", type=Path)
    ap.add_argument("--k", type=int, default=2)
    ap.add_argument("--skip", type=int, default=0, help="leave out the N smallest of each domain")
    ap.add_argument("--timeout", type=float, default=60, help="per step (import, each closure)")
    ap.add_argument("--pair-timeout", type=float, default=None, help="find-pair's (default --timeout)")
    ap.add_argument("--max-states", type=int, default=100_000)
    ap.add_argument("--oracle-states", type=int, default=20_000)
    ap.add_argument("--domains", nargs="*", default=None)
    ap.add_argument("--jobs", type=int, default=1)
    ap.add_argument("--budget", type=float, default=None, help="start no step after S seconds")
    ap.add_argument("--import-only", action="store_true")
    ap.add_argument("--skip-pair", action="store_true", help="no find-pair step")
    ap.add_argument("--all", action="store_true",
                    help="every problem, round by round over the domains (implies --import-only)")
    ap.add_argument("--log", type=Path, default=None,
                    help="with --all: JSON-lines log of the rows, resumed from")
    ap.add_argument("--stop-after", type=int, default=None,
                    help="with --all: leave a domain after N consecutive over-limit/timeout")
    ap.add_argument("--compare", default=None, metavar="OLD_SYNTH",
                    help="import the --only problems with OLD_SYNTH and this synth, side by side")
    ap.add_argument("--only", nargs="*", default=None, metavar="DOMAIN/PROBLEM")
    ap.add_argument("--out", type=Path, default=ROOT / "benchmarks" / "results" / "fond.md")
    args = ap.parse_args(argv)
    if args.pair_timeout is None:
        args.pair_timeout = args.timeout
    command = "python benchmarks/fond.py " + " ".join(shlex.quote(a) for a in (argv or sys.argv[1:]))
    started = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M")
    t0 = time.monotonic()
    stop_at = t0 + args.budget if args.budget else float("inf")
    found = discover(args.path)
    if args.domains:
        unknown = set(args.domains) - set(found)
        if unknown:
            ap.error("no such domain: " + ", ".join(sorted(unknown)))
        found = {d: found[d] for d in args.domains}
    missing = [p for d in found for p in found[d] if p.domain is None]
    if args.compare:
        text = compare(found, args, command, started)
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(text)
        print(text)
        return 0
    if args.all:
        args.import_only = True
        rows = run_all(found, args, t0, stop_at)
        text = report(rows, args, command, started, time.monotonic() - t0, missing)
        write_report(args.out, text, rows)
        return 0
    chosen = [p for d in found for p in smallest(found[d], args.k, args.skip)]
    lock = threading.Lock()
    with tempfile.TemporaryDirectory(prefix="fond-") as tmp:
        def one(p):
            r = measure(p, args, Path(tmp), stop_at)
            with lock:
                print(f"[{time.monotonic() - t0:6.0f} s] {r.domain}/{r.problem}: {r.import_status} "
                      f"{r.states} states {r.import_s} s; strong {r.strong} cyclic {r.cyclic} "
                      f"oracle {r.oracle_strong}/{r.oracle_cyclic}; pair {r.pair_status} {r.message}",
                      file=sys.stderr, flush=True)
            return r
        with ThreadPoolExecutor(max(1, args.jobs)) as pool:
            rows = list(pool.map(one, chosen))
    text = report(rows, args, command, started, time.monotonic() - t0, missing)
    write_report(args.out, text, rows)
    print(text)
    return 0


def _import_once(exe: list[str], p: Problem, out: Path, args) -> tuple:
    """(outcome, states, wall s, cpu s, peak MB) of one import by the synth command ``exe``."""
    cmd = exe + ["import-pddl", str(p.domain), str(p.problem), "-o", str(out), "--json",
                 "--timeout", str(args.timeout), "--max-states", str(args.max_states)]
    code, so, err, secs = run(cmd, args.timeout + 30, cpu=True)
    if code != 0:
        return classify(code, err), None, round(secs, 2), cpu_seconds(err), peak_mb(err)
    return "ok", json.loads(so)["states"], round(secs, 2), cpu_seconds(err), peak_mb(err)


def compare(found: dict[str, list[Problem]], args, command: str, started: str) -> str:
    """Old and new import of each ``--only`` problem, side by side (a Markdown report)."""
    by_name = {f"{d}/{p.name}": p for d, ps in found.items() for p in ps}
    unknown = [n for n in args.only or () if n not in by_name]
    if unknown:
        raise SystemExit("no such problem: " + ", ".join(unknown))
    old = [args.compare]
    lines = ["# import-pddl, old against new (`benchmarks/fond.py --compare`)", "",
             f"- date: {started} UTC", f"- machine: {machine()}",
             f"- new: commit {git_commit(ROOT)}; old: `{args.compare}`",
             f"- command: `{command}`", "",
             "| problem | states | old | old wall s | old cpu s | new | new wall s | new cpu s "
             "| cpu old/new | peak MB old → new | files |", "|" + "---|" * 11]
    with tempfile.TemporaryDirectory(prefix="fond-cmp-") as tmp:
        for name in args.only or ():
            p = by_name[name]
            a, b = Path(tmp) / "old", Path(tmp) / "new"
            ro = _import_once(old, p, a, args)
            rn = _import_once(synth_command(), p, b, args)
            files = ("absent" if ro[0] != "ok" or rn[0] != "ok" else
                     "same" if all((a / f).read_bytes() == (b / f).read_bytes()
                                   for f in ("world.json", "states.json", "problem.json"))
                     else "DIFFER")
            ratio = f"{ro[3] / rn[3]:.1f}" if ro[3] and rn[3] else ""
            lines.append(f"| {name} | {_cell(rn[1] if rn[1] is not None else ro[1])} | {ro[0]} "
                         f"| {ro[2]} | {_cell(ro[3])} | {rn[0]} | {rn[2]} | {_cell(rn[3])} "
                         f"| {ratio} | {_cell(ro[4])} → {_cell(rn[4])} | {files} |")
            print(lines[-1], file=sys.stderr, flush=True)
            shutil.rmtree(a, ignore_errors=True)
            shutil.rmtree(b, ignore_errors=True)
    return "\n".join(lines) + "\n"


def write_report(out: Path, text: str, rows: list[Row]) -> None:
    """The Markdown report at ``out`` and the CSV of ``rows`` beside it."""
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(text)
    with open(out.with_suffix(".csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(COLUMNS)
        for r in rows:
            w.writerow([_cell(getattr(r, c)) for c in COLUMNS])


STOPPING = ("over-limit", "timeout")


def run_all(found: dict[str, list[Problem]], args, t0: float, stop_at: float) -> list[Row]:
    """Every problem (after ``--skip``), round by round over the domains, logged and resumable.

    Rows already in ``args.log`` are taken from it, not run again.  A
    domain is left after ``args.stop_after`` consecutive rows in
    :data:`STOPPING`; its remaining problems get the status ``not run (stop
    rule)``.  Returns the rows in the order domain, then problem size.
    """
    order = {d: smallest(ps, len(ps), args.skip) for d, ps in found.items()}
    done: dict[tuple[str, str], Row] = {}
    if args.log and args.log.exists():
        for line in args.log.read_text().splitlines():
            if line.strip():
                d = json.loads(line)
                d.pop("extra", None)
                done[(d["domain"], str(d["problem_path"]))] = Row(**{k: d[k] for k in COLUMNS})
    log = open(args.log, "a") if args.log else None
    streak = {d: 0 for d in order}
    rows: dict[tuple[str, str], Row] = {}
    depth = max((len(ps) for ps in order.values()), default=0)
    with tempfile.TemporaryDirectory(prefix="fond-") as tmp:
        for i in range(depth):
            for d, ps in order.items():
                if i >= len(ps):
                    continue
                p = ps[i]
                key = (d, str(p.problem))
                if args.stop_after and streak[d] >= args.stop_after:
                    rows[key] = Row(d, p.name, p.size, p.domain.name if p.domain else "",
                                    "not run (stop rule)")
                    continue
                r = done.get(key)
                if r is None:
                    if time.monotonic() > stop_at:
                        rows[key] = Row(d, p.name, p.size, import_status="not run")
                        continue
                    r = measure(p, args, Path(tmp), stop_at)
                    shutil.rmtree(Path(tmp) / f"{p.domain_name}__{p.name}", ignore_errors=True)
                    if log:
                        log.write(json.dumps({**{c: getattr(r, c) for c in COLUMNS},
                                              "problem_path": str(p.problem)}) + "\n")
                        log.flush()
                    print(f"[{time.monotonic() - t0:6.0f} s] {d}/{p.name}: {r.import_status} "
                          f"{r.states} states {r.import_s} s cpu {r.import_cpu} {r.message}",
                          file=sys.stderr, flush=True)
                rows[key] = r
                streak[d] = streak[d] + 1 if r.import_status in STOPPING else 0
    if log:
        log.close()
    return [rows[(d, str(p.problem))] for d, ps in order.items() for p in ps]


if __name__ == "__main__":
    sys.exit(main())
