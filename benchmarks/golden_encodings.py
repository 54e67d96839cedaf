"""Golden answers of the three encodings: the same problems, the same answers.

Runs ``find_divulged`` (encodings sat, cpsat, ilp; plausible, decoy,
allow_equal, observer encodings exact and cegar, with and without a size
bound) and ``find_pair`` (modes cover, plan, decoy) on the shipped wheelchair
examples and on small generated problems (perfect, world and filter
observers), and records for each run the status, states, optimal, within
(plan_states for pairs) and the JSON of D (and P).  A refactoring of the
encodings must keep every line.

    python benchmarks/golden_encodings.py --write benchmarks/results/golden-encodings.json
    python benchmarks/golden_encodings.py --check benchmarks/results/golden-encodings.json

``--quick`` runs the subset that ``tests/test_golden_encodings.py`` checks
(a few seconds).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

from synth.bench.families import corridor_problem, home_problem
from synth.bench.generators import random_problem
from synth.files.io import load_problem, pgraph_to_json
from synth.synthesis.divulged import find_divulged
from synth.synthesis.pairs import find_pair

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = ROOT / "examples" / "wheelchair"


def _graph(G):
    return None if G is None else pgraph_to_json(G)


def _divulged(problem, **kw) -> dict:
    r = find_divulged(problem, **kw)
    return {"status": r.status, "states": r.states, "optimal": r.optimal, "within": r.within,
            "D": _graph(r.divulged)}


def _pair(problem, **kw) -> dict:
    r = find_pair(problem, **kw)
    return {"status": r.status, "states": r.states, "plan_states": r.plan_states,
            "optimal": r.optimal, "within": r.within, "D": _graph(r.divulged),
            "P": _graph(r.plan)}


def cases(quick: bool = False):
    """(name, thunk) for every run; ``quick``: the test's subset."""
    out = []
    problems = {p.stem: load_problem(p) for p in sorted(EXAMPLES.glob("problem*.json"))}
    encodings = ("sat", "cpsat", "ilp")
    for stem in (("problem", "problem-pair") if quick else sorted(problems)):
        P = problems[stem]
        if "pair" in stem:
            for mode in ("cover", "plan", "decoy"):
                for enc in ("sat", "cpsat"):
                    out.append((f"{stem}/pair-{mode}/{enc}",
                                lambda P=P, mode=mode, enc=enc: _pair(P, divulge=mode,
                                                                       encoding=enc)))
            continue
        for enc in encodings:
            opts = [{}, {"plausible": True}, {"allow_equal": True}, {"decoy": True},
                    {"max_states": 4}]
            if enc != "ilp":
                opts.append({"observer_encoding": "exact", "max_states": 5})
            if quick:
                opts = opts[:4]
            for o in opts:
                if o.get("decoy") and enc == "ilp":
                    continue
                name = f"{stem}/{enc}/" + ",".join(f"{k}={v}" for k, v in o.items())
                out.append((name, lambda P=P, enc=enc, o=o: _divulged(P, encoding=enc, **o)))
    for n in ((6,) if quick else (6, 9)):
        for obs in (("world", "filter") if quick else ("perfect", "world", "filter")):
            for seed in (range(3) if quick else range(10)):
                out += _random_cases(n, obs, seed, quick)
    if not quick:
        for enc in encodings:
            P = home_problem(2, 1)
            out.append((f"home-2-1/{enc}", lambda P=P, enc=enc: _divulged(P, encoding=enc)))
            P = corridor_problem(2, 1)
            out.append((f"corridor-2-1/{enc}", lambda P=P, enc=enc: _divulged(P, encoding=enc)))
    return out


def _random_cases(n: int, obs: str, seed: int, quick: bool) -> list:
    P = random_problem(seed, world_vertices=n, observer=obs, stipulations=2,
                       scope="executed" if seed % 3 == 2 else "divulged",
                       disclosure="merge" if seed % 2 else "identity")
    out = []
    for enc in ("sat", "cpsat", "ilp"):
        opts = [{}, {"max_states": 3}]
        if not quick:
            opts += [{"plausible": True}, {"allow_equal": True}]
        for o in opts:
            name = f"random-{obs}-{seed}-v{n}/{enc}/" + ",".join(f"{k}={v}" for k, v in o.items())
            out.append((name, lambda enc=enc, o=o: _divulged(P, encoding=enc, **o)))
    if obs != "perfect":
        for mode in ("cover", "decoy"):
            for enc in ("sat", "cpsat"):
                out.append((f"random-{obs}-{seed}-v{n}/pair-{mode}/{enc}",
                            lambda mode=mode, enc=enc: _pair(P, divulge=mode, encoding=enc,
                                                             max_states=3)))
    return out


def run(quick: bool = False, verbose: bool = False) -> dict:
    answers = {}
    for name, thunk in cases(quick):
        t = time.monotonic()
        try:
            answers[name] = thunk()
        except Exception as exc:        # recorded: an error is an answer too
            answers[name] = {"error": f"{type(exc).__name__}: {exc}"}
        if verbose:
            print(f"{time.monotonic() - t:7.2f}s {name}: {answers[name].get('status')}",
                  file=sys.stderr)
    return answers


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--write", type=Path)
    ap.add_argument("--check", type=Path)
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("-v", "--verbose", action="store_true")
    args = ap.parse_args(argv)
    answers = run(args.quick, args.verbose)
    if args.write:
        args.write.write_text(json.dumps(answers, indent=1, sort_keys=True) + "\n")
        print(f"{len(answers)} answers written to {args.write}")
    if args.check:
        golden = json.loads(args.check.read_text())
        now = json.loads(json.dumps(answers))
        names = set(now) if args.quick else set(golden) | set(now)
        bad = [k for k in sorted(names) if golden.get(k) != now.get(k)]
        for k in bad:
            print(f"DIFFERS {k}: {golden.get(k)} != {now.get(k)}")
        print(f"{len(now) - len(bad)} of {len(now)} answers as recorded ({len(golden)} recorded)")
        return 1 if bad else 0
    return 0


if __name__ == "__main__":
    sys.exit(main())
