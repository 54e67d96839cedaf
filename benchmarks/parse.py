"""Time the stipulation parser on large and deep inputs (MODEL §3, §5).

Run by hand (never by CI):

    python benchmarks/parse.py [--megabytes 5 10 25 50] [--depths 10000 100000 1000000]
                               [--repeat 1] [--out benchmarks/results/parse.md]

Two kinds of input, each at several sizes:

- a problem file whose ``stipulations`` list holds about N MB of formulas
  (one formula of about 100 characters per stipulation, every construct of
  the grammar, over a 100-vertex world), loaded with ``load_problem``: JSON
  decoding, parsing, and the names of each formula checked against the world;
- one formula nested d deep, three ways (``not not … a``, ``((( … a)))``
  and a chain ``a -> a -> … -> b``): ``parse``, then ``str``, and one
  evaluation with ``predicate``.

It prints a Markdown report, with the growth exponent of each kind (the
least-squares slope of log t against log of the input size), and writes it
to ``--out``.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))

from analysis import best_of, fmt, log, machine, slope   # noqa: E402

from synth.files.io import load_problem   # noqa: E402
from synth.model.formula import parse, predicate   # noqa: E402

VERTICES = 100


def world() -> dict:
    """A cycle a0 → o0 → a1 → … of ``VERTICES`` vertices, with a group."""
    n = VERTICES // 2
    vertices = {**{f"a{i}": "act" for i in range(n)}, **{f"o{i}": "obs" for i in range(n)}}
    edges = [[f"a{i}", f"o{i}", "go"] for i in range(n)]
    edges += [[f"o{i}", f"a{(i + 1) % n}", "ok"] for i in range(n)]
    return {"vertices": vertices, "initial": ["a0"], "edges": edges,
            "groups": {"watched": [f"a{i}" for i in range(0, n, 7)]}}


def stipulation(i: int) -> str:
    """The i-th formula: about 100 characters, every kind of atom and operator."""
    n = VERTICES // 2
    a, b, c = f"a{i % n}", f"o{(i * 7) % n}", f"a{(i * 13) % n}"
    return (f"not only({{{a}, {b}}}) & (any(watched) | atleast(2, {{{a}, {b}, {c}}})) "
            f"-> ({c} <-> !exactly(1, watched)) | \"{b}\"")


def problem_file(megabytes: float, directory: Path) -> tuple[Path, int, int]:
    """Write a problem with about ``megabytes`` MB of stipulations; (path, count, bytes)."""
    texts, total, i = [], 0, 0
    while total < megabytes * 1_000_000:
        t = stipulation(i)
        texts.append(t)
        total += len(t)
        i += 1
    obj = {"world": world(), "goal": ["a0"], "plan": world(), "stipulations": texts}
    path = directory / f"problem-{megabytes:g}MB.json"
    path.write_text(json.dumps(obj), encoding="utf-8")
    return path, len(texts), total


def deep(kind: str, d: int) -> str:
    if kind == "not":
        return "not " * d + "a"
    if kind == "parentheses":
        return "(" * d + "a" + ")" * d
    return " -> ".join(["a"] * d + ["b"])


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--megabytes", type=float, nargs="+", default=[5, 10, 25, 50])
    ap.add_argument("--depths", type=int, nargs="+", default=[10_000, 100_000, 1_000_000])
    ap.add_argument("--repeat", type=int, default=1, help="best of this many runs")
    ap.add_argument("--out", type=Path, default=ROOT / "benchmarks" / "results" / "parse.md")
    args = ap.parse_args(argv)
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for mb in sorted(args.megabytes):
            path, count, chars = problem_file(mb, Path(tmp))
            t, prob = best_of(args.repeat, lambda: load_problem(path))
            assert len(prob.stipulations) == count
            rows.append(dict(kind="load_problem, many stipulations", size=chars, t=t,
                             what=f"{count} stipulations, {chars / 1e6:.1f} M characters"))
            log(f"{mb} MB: {t:.2f}s")
    for kind in ("not", "parentheses", "->"):
        for d in sorted(args.depths):
            text = deep(kind, d)
            t, f = best_of(args.repeat, lambda: parse(text))
            t_str, s = best_of(args.repeat, lambda: str(f))
            t_eval, v = best_of(args.repeat, lambda: predicate(f)(frozenset({"a"})))
            rows.append(dict(kind=f"parse, {kind} nested", size=len(text), t=t,
                             what=f"depth {d}, {len(text)} characters", str=t_str, eval=t_eval))
            log(f"{kind} {d}: parse {t:.2f}s str {t_str:.2f}s predicate+evaluate {t_eval:.2f}s")
    lines = ["# Parser benchmark", "",
             "`" + " ".join(["python benchmarks/parse.py", *sys.argv[1:]]) + "`", ""]
    lines += machine()
    lines += ["", f"Best of {args.repeat} (`time.perf_counter`).  *load_problem*: a problem "
              f"file over a {VERTICES}-vertex world whose stipulations are formulas of about "
              "100 characters (JSON decoding, parsing and name checks included).  *parse*: "
              "one formula; *str* and *predicate + evaluate* on the parsed formula.", "",
              "| input | size | parse s | str s | predicate + evaluate s |",
              "|---|---|---:|---:|---:|"]
    for r in rows:
        lines.append(f"| {r['kind']} | {r['what']} | {fmt(r['t'])} | {fmt(r.get('str'))} | "
                     f"{fmt(r.get('eval'))} |")
    lines += ["", "Growth exponent: least-squares slope of log t against log(characters).", "",
              "| input | exponent |", "|---|---:|"]
    for kind in dict.fromkeys(r["kind"] for r in rows):
        k = slope([(r["size"], r["t"]) for r in rows if r["kind"] == kind])
        lines.append(f"| {kind} | {'n/a' if k is None else f'{k:.3f}'} |")
    text = "\n".join(lines) + "\n"
    print(text)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(text, encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main())
