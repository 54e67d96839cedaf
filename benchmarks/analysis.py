"""Time the analysis operations of synth on large seeded worlds, against libFAUDES.

Run by hand (never by CI):

    python benchmarks/analysis.py [--sizes 1000 10000 100000] [--repeat 3]
                                  [--closure-edges 1000000] [--seed 1]
                                  [--out benchmarks/results/analysis.md]

For every size n it generates, from ``--seed``, a world W with n vertices
(state-determined, well-typed, alternating act/obs), a goal set, a
state-determined plan D inside W (a sub-graph), a label map h and a
nondeterministic p-graph N (W plus a few extra same-label edges), then times,
best of ``--repeat`` with ``time.perf_counter``:

- ``closure(W, goal)``                      (MODEL §2)
- ``sde(N)``                                (MODEL §1), and ``faudes.Deterministic``
- ``product(W, D)``                         (MODEL §1), and ``faudes.Product``
- ``check(problem, D)``, perfect observer   (MODEL §3)
- ``check`` on the same world with *twins* (below), first with the plain
  stipulation, then with ``later(1, ·)`` and ``later(·)`` around it: the
  hindsight construction of MODEL §3.1 (``synth.inference.hindsight``)

plus closure on one more world with about ``--closure-edges`` transitions.

Twins give the hindsight check something to do.  With h as above the
perfect observer always knows the pair (w, d) exactly (u6 and u7 are never
offered together), so every hindsight estimate is a single world state.
The twin world adds, at ``TWIN_FRACTION`` of the act vertices that offer
u6 (in W, and in D where D keeps u6), a u7 edge to a new obs vertex that
emits only the new observation y8, back to a random act vertex: after the
image u67 the observer hesitates between the two, and learns which it was
from the next observation, one step later.
The faudes timings exclude the conversion of our graphs to ``faudes.Generator``
(every state marked, so the marked language is our prefix-closed L(G)); the
conversion is timed and reported on its own.  synth's adjacency index
(``G._out``, built lazily once per graph and cached) is built before timing.

It prints a Markdown report and writes it to ``--out``: one row per
(operation, size), the growth exponent of each operation (least-squares slope
of log t against log(|V| + |E|) of its input), the synth / faudes ratio at the
largest size, and the machine.
"""

from __future__ import annotations

import argparse
import contextlib
import datetime
import io
import math
import os
import platform
import random
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from synth.model.closure import closure
from synth.model.formula import parse
from synth.inference.hindsight import hindsight_nodes
from synth.inference.observers import check
from synth.model.ops import is_state_determined, product, sde
from synth.model.pgraph import ACT, OBS, PGraph
from synth.model.problem import Problem, Stipulation

with contextlib.redirect_stdout(io.StringIO()):   # faudes prints matplotlib/pillow warnings
    try:
        import faudes
    except ImportError:   # pragma: no cover - the report then says "n/a"
        faudes = None

ACTIONS = tuple(f"u{i}" for i in range(8))        # u6 and u7 are never offered together
OBSERVATIONS = tuple(f"y{i}" for i in range(8))
DISCLOSURE = {"u6": "u67", "u7": "u67"}           # h: merges u6 and u7, identity elsewhere
STIPULATION = "not only(watched)"                 # 'watched': 1% of the world's vertices
GOAL_FRACTION = 0.05                              # of the act vertices
DEAD_FRACTION = 0.02                              # act vertices without out-edges
OBS_DEGREE = (0.3, 0.4, 0.3)                      # an obs vertex emits 1, 2, 3 observations
TWIN_FRACTION = 0.25                              # of the act vertices offering u6
OPS = ("closure", "sde", "product", "check", "check, twins", "check, twins, later(1, φ)",
       "check, twins, later(φ)")
TARGETS = {"closure": 1.15, "check": 1.15, "check, twins": 1.15,
           "check, twins, later(1, φ)": 1.15, "check, twins, later(φ)": 1.15}
RATIO_TARGET = 5.0                                # synth within 5x of libFAUDES


# ----------------------------------------------------------------------------
# seeded worlds

def make_world(n: int, seed: int) -> tuple[PGraph, frozenset, PGraph, PGraph]:
    """(W, goal, D, N) with |V(W)| = n, from ``seed``.

    W: act vertices ``a<i>`` and obs vertices ``o<i>`` (half each) joined into
    one cycle a0 → o0 → a1 → … → a0 (so every vertex is reachable), plus
    random edges: an ``act`` vertex offers 3–7 of the 8 actions (never both
    u6 and u7), an ``obs`` vertex emits 3–6 of the 8 observations, each label
    to one random vertex of the other type (state-determined; average
    out-degree about 4.75).  1% of the act vertices are dead ends (no
    out-edges, cycle edge rerouted past them); the goal is 5% of the act
    vertices.  D keeps, at each act vertex, the cycle action and each other
    action with probability 1/2, and every observation.  N is W with a second
    target (a new twin vertex) for one label at 5% of the vertices.
    """
    rng = random.Random(seed * 1_000_003 + n)
    n_act = n // 2
    n_obs = n - n_act
    acts = [f"a{i}" for i in range(n_act)]
    obss = [f"o{i}" for i in range(n_obs)]
    types = {}
    for i in range(max(n_act, n_obs)):
        if i < n_act:
            types[acts[i]] = ACT
        if i < n_obs:
            types[obss[i]] = OBS
    dead = set(rng.sample(range(1, n_act), max(1, int(n_act * DEAD_FRACTION)))) if n_act > 1 else set()
    live = [i for i in range(n_act) if i not in dead]
    rows: dict = {}          # vertex -> {label: target}
    # the cycle through live act vertices and every obs vertex
    obs_order = list(range(n_obs))
    for k, o in enumerate(obs_order):
        a_from = live[k % len(live)]
        a_to = live[(k + 1) % len(live)]
        rows.setdefault(acts[a_from], {})
        rows.setdefault(obss[o], {})
        lab = ACTIONS[k % 6]
        while lab in rows[acts[a_from]]:
            lab = ACTIONS[(ACTIONS.index(lab) + 1) % 6]
        rows[acts[a_from]][lab] = obss[o]
        rows[obss[o]][OBSERVATIONS[k % 8]] = acts[a_to]
    for i in live:
        row = rows.setdefault(acts[i], {})
        k = rng.randint(3, 7)
        pool = list(ACTIONS[:6]) + [rng.choice(("u6", "u7"))]
        for lab in rng.sample(pool, min(k, len(pool))):
            if lab not in row:
                row[lab] = obss[rng.randrange(n_obs)]
    for o in range(n_obs):
        row = rows.setdefault(obss[o], {})
        k = rng.choices((1, 2, 3), OBS_DEGREE)[0] - len(row)   # the cycle's counts
        for lab in rng.sample(OBSERVATIONS, max(0, k)):
            if lab not in row:
                target = rng.randrange(n_act)
                row[lab] = acts[target]
    edges = [(v, t, lab) for v, row in rows.items() for lab, t in row.items()]
    goal = frozenset(acts[i] for i in rng.sample(live, max(1, int(len(live) * GOAL_FRACTION))))
    watched = frozenset(rng.sample(list(types), max(1, n // 100)))
    W = PGraph.build(types, [acts[0]], edges, actions=ACTIONS, observations=OBSERVATIONS,
                     groups={"watched": watched})
    # D: a sub-graph of W (cycle edges kept, other actions kept with probability 1/2)
    cycle = set()
    for k, o in enumerate(obs_order):
        cycle.add((acts[live[k % len(live)]], obss[o]))
    d_edges = [(v, t, lab) for v, t, lab in edges
               if types[v] == OBS or (v, t) in cycle or rng.random() < 0.5]
    D = PGraph.build(types, [acts[0]], d_edges, actions=ACTIONS, observations=OBSERVATIONS)
    # N: W plus, at 5% of the vertices v, a second target t2 for one label x of v:
    # t2 is a new vertex (a "twin" of the first target t) that offers 1-3 of t's
    # labels, to t's targets.  So V_s = {t, t2} after such an x, and the next
    # step is state-determined again: reached sets grow to 2, not beyond.
    n_types = dict(types)
    extra = []
    for j, v in enumerate(rng.sample(list(rows), max(1, len(rows) // 20))):
        if not rows[v]:
            continue
        lab = rng.choice(sorted(rows[v]))
        t = rows[v][lab]
        twin = f"t{j}"
        n_types[twin] = types[t]
        extra.append((v, twin, lab))
        trow = rows.get(t, {})
        for x in rng.sample(sorted(trow), min(len(trow), rng.randint(1, 3))):
            extra.append((twin, trow[x], x))
    N = PGraph.build(n_types, [acts[0]], edges + extra, actions=ACTIONS,
                     observations=OBSERVATIONS)
    return W, goal, D, N


def twin_world(W: PGraph, D: PGraph, seed: int) -> tuple[PGraph, PGraph]:
    """(W, D) with twins: see the module docstring (same vertices, plus ``z<j>``)."""
    rng = random.Random(seed * 7_919 + len(W.vertices))
    acts = [a for a in W.vertices if W.types[a] == ACT]
    offering = [a for a in acts if "u6" in W.out(a)]
    chosen = sorted(rng.sample(offering, max(1, int(len(offering) * TWIN_FRACTION))))
    types = dict(W.types)
    extra = []
    for j, a in enumerate(chosen):
        twin = f"z{j}"
        types[twin] = OBS
        extra.append((a, twin, "u7", twin, rng.choice(acts)))

    def grow(G):
        edges = [(e.source, e.target, lab) for e in G.edges for lab in sorted(e.labels)]
        for a, twin, lab, _, back in extra:
            if "u6" in G.out(a):
                edges += [(a, twin, lab), (twin, back, "y8")]
        return PGraph.build(types, list(G.initial), edges, actions=ACTIONS,
                            observations=OBSERVATIONS + ("y8",), groups=G.groups)

    return grow(W), grow(D)


def transitions(G) -> int:
    return sum(len(e.labels) for e in G.edges)


def size_of(*graphs) -> int:
    return sum(len(G.vertices) + transitions(G) for G in graphs)


# ----------------------------------------------------------------------------
# libFAUDES

def to_faudes(G):
    """A faudes generator with G's states (all marked), V0 and transitions."""
    g = faudes.Generator()
    g.StateNamesEnabled(False)
    ev = {x: g.InsEvent(x) for x in sorted(G.alphabet | G.events)}
    idx = {}
    for i, v in enumerate(G.vertices, 1):
        g.InsState(i)
        idx[v] = i
    for v in G.initial:
        g.SetInitState(idx[v])
    g.InjectMarkedStates(g.States())
    st = g.SetTransition
    for e in G.edges:
        s, t = idx[e.source], idx[e.target]
        for x in e.labels:
            st(s, ev[x], t)
    return g


def faudes_result():
    r = faudes.Generator()
    r.StateNamesEnabled(False)
    return r


# ----------------------------------------------------------------------------
# timing

def best_of(repeat: int, fn):
    """(best seconds, last result) over ``repeat`` calls of ``fn``."""
    best = math.inf
    result = None
    for _ in range(repeat):
        t0 = time.perf_counter()
        result = fn()
        t = time.perf_counter() - t0
        best = min(best, t)
    return best, result


def slope(points) -> float | None:
    """Least-squares slope of log t against log size."""
    pts = [(math.log(s), math.log(t)) for s, t in points if t and t > 0]
    if len(pts) < 2:
        return None
    mx = sum(x for x, _ in pts) / len(pts)
    my = sum(y for _, y in pts) / len(pts)
    sxx = sum((x - mx) ** 2 for x, _ in pts)
    if sxx == 0:
        return None
    return sum((x - mx) * (y - my) for x, y in pts) / sxx


def log(msg: str) -> None:
    print(msg, file=sys.stderr, flush=True)


def run_size(n: int, seed: int, repeat: int, rows: list, closure_only: bool = False) -> None:
    t0 = time.perf_counter()
    W, goal, D, N = make_world(n, seed)
    index = {}
    for name, G in (("W", W), ("D", D), ("N", N)):
        t1 = time.perf_counter()
        _ = G._out   # build the cached adjacency index before timing (reported apart)
        index[name] = time.perf_counter() - t1
    assert is_state_determined(W) and is_state_determined(D)
    log(f"n={n}: generated |V|={len(W.vertices)} |E(W)|={transitions(W)} "
        f"|E(D)|={transitions(D)} |E(N)|={transitions(N)} "
        f"in {time.perf_counter() - t0:.1f}s")
    vw, ew = len(W.vertices), transitions(W)

    t, c = best_of(repeat, lambda: closure(W, goal))
    rows.append(dict(op="closure", world=vw, n=vw, edges=ew, size=size_of(W), synth=t,
                     index=index["W"],
                     out=f"{len(c.green)} green, {len(c.red)} red"))
    log(f"  closure {t:.3f}s")
    if closure_only:
        return

    t, S = best_of(repeat, lambda: sde(N))
    row = dict(op="sde", world=vw, n=len(N.vertices), edges=transitions(N), size=size_of(N),
               synth=t, index=index["N"],
               out=f"{len(S.vertices)} vertices, {transitions(S)} transitions")
    if faudes is not None:
        tc, fN = best_of(1, lambda: to_faudes(N))
        tf, _ = best_of(repeat, lambda: faudes.Deterministic(fN, faudes_result()) or None)
        r = faudes_result()
        faudes.Deterministic(fN, r)
        row.update(faudes=tf, convert=tc, fout=f"{r.Size()} states, {r.TransRelSize()} transitions")
    rows.append(row)
    log(f"  sde {t:.3f}s  faudes {row.get('faudes', float('nan')):.3f}s")

    t, Pr = best_of(repeat, lambda: product(W, D))
    row = dict(op="product", world=vw, n=vw + len(D.vertices), edges=ew + transitions(D),
               size=size_of(W, D), synth=t, index=index["W"] + index["D"],
               out=f"{len(Pr.vertices)} vertices, {transitions(Pr)} transitions")
    if faudes is not None:
        tc, (fW, fD) = best_of(1, lambda: (to_faudes(W), to_faudes(D)))
        tf, _ = best_of(repeat, lambda: faudes.Product(fW, fD, faudes_result()) or None)
        r = faudes_result()
        faudes.Product(fW, fD, r)
        row.update(faudes=tf, convert=tc, fout=f"{r.Size()} states, {r.TransRelSize()} transitions")
    rows.append(row)
    log(f"  product {t:.3f}s  faudes {row.get('faudes', float('nan')):.3f}s")

    terminal = frozenset(v for v in D.vertices if not D.out(v))
    problem = Problem(world=W, goal=goal, plan=D, terminal=terminal, disclosure=DISCLOSURE,
                      observer="perfect", groups=W.groups,
                      stipulations=(Stipulation(STIPULATION, parse(STIPULATION)),))
    t, res = best_of(repeat, lambda: check(problem, D))
    rows.append(dict(op="check", world=vw, n=vw + len(D.vertices), edges=ew + transitions(D),
                     size=size_of(W, D), synth=t, index=index["W"] + index["D"],
                     out=f"{len(res.observer_states)} observer states, "
                         f"{len(res.violations)} violations"))
    log(f"  check {t:.3f}s")

    TW, TD = twin_world(W, D, seed)
    t1 = time.perf_counter()
    _ = TW._out, TD._out
    twin_index = time.perf_counter() - t1
    for op, text in (("check, twins", STIPULATION),
                     ("check, twins, later(1, φ)", f"later(1, {STIPULATION})"),
                     ("check, twins, later(φ)", f"later({STIPULATION})")):
        twins = problem.with_(world=TW, plan=TD, groups=TW.groups,
                              terminal=frozenset(v for v in TD.vertices if not TD.out(v)),
                              stipulations=(Stipulation(text, parse(text)),))
        t, res = best_of(repeat, lambda: check(twins, TD))
        nodes = hindsight_nodes(twins, TD, max_steps=twins.stipulations[0].formula.k) \
            if text.startswith("later") else ()
        doubt = sum(1 for n in nodes if len(n.estimate) > 1)
        rows.append(dict(op=op, world=vw, n=len(TW.vertices) + len(TD.vertices),
                         edges=transitions(TW) + transitions(TD), size=size_of(TW, TD), synth=t,
                         index=twin_index,
                         out=f"{len(res.observer_states)} observer states, "
                             + (f"{len(nodes)} triple sets ({doubt} with |H| > 1), "
                                if nodes else "")
                             + f"{len(res.violations)} violations"))
        log(f"  {op} {t:.3f}s")


def closure_size_for(edges: int, rows: list) -> int:
    """A world size whose transition count is close to ``edges``.

    The average out-degree is taken from the largest world measured so far.
    """
    big = max((r for r in rows if r["op"] == "closure"), key=lambda r: r["n"], default=None)
    degree = big["edges"] / big["n"] if big else 3.5
    return max(2, round(edges / degree))


# ----------------------------------------------------------------------------
# report

def machine() -> list[str]:
    model = ""
    try:
        out = subprocess.run(["lscpu"], capture_output=True, text=True, timeout=10,
                             check=False).stdout
        for line in out.splitlines():
            if line.lower().startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    except (OSError, subprocess.SubprocessError):
        pass
    fv = "n/a"
    if faudes is not None:
        with contextlib.redirect_stdout(io.StringIO()):
            try:
                fv = faudes.Version()
            except Exception:   # noqa: BLE001 - any failure just means no version string
                fv = "installed"
    return [
        f"- date: {datetime.datetime.now().astimezone().isoformat(timespec='seconds')}",
        f"- processor: {platform.processor() or 'n/a'}; lscpu model name: {model or 'n/a'}; "
        f"cpu_count: {os.cpu_count()}",
        f"- python {platform.python_version()} ({platform.python_implementation()}), "
        f"{platform.platform()}",
        f"- libFAUDES python module: {fv}",
        f"- load average (1, 5, 15 min) at the end of the run: "
        f"{', '.join(f'{x:.2f}' for x in os.getloadavg())} (this single-threaded run "
        "counts for about 1; the rest is other processes sharing the CPUs)",
    ]


def fmt(t) -> str:
    if t is None:
        return "n/a"
    return f"{t:.4f}" if t < 10 else f"{t:.2f}"


def report(rows: list, args, largest: int) -> str:
    lines = ["# Analysis benchmark", "",
             "`" + " ".join(["python benchmarks/analysis.py", *sys.argv[1:]]) + "`", ""]
    lines += machine()
    lines += ["", f"Seed {args.seed}, best of {args.repeat} (`time.perf_counter`).  "
              f"h merges u6 and u7 (never offered at one vertex, so the perfect observer's "
              f"states stay singletons); stipulation `{STIPULATION}`; observer `perfect`, "
              "scope `divulged`.  V and E are the vertices and transitions (vertex, label, "
              "vertex) of the input (W and D together for product and check).  "
              "faudes times exclude the conversion to `faudes.Generator` (column *faudes "
              "convert*); synth times exclude building the graphs' cached adjacency index "
              "`G._out` (column *synth index*), which every operation shares.  "
              f"*twins*: at {TWIN_FRACTION:.0%} of the act vertices offering u6, W and D also "
              "offer u7 to a new obs vertex that emits only y8 (`twin_world`), so the observer "
              "hesitates between the two after u67 and knows one observation later; "
              "the three *twins* rows check the same world and D with the stipulation as it is "
              "and wrapped in `later(1, ·)` and `later(·)` (MODEL §3.1); *triple sets* counts "
              "the nodes of the hindsight construction (counted apart, not timed).",
              "", "| operation | input V | input E | synth s | faudes s | synth index s | "
              "faudes convert s | synth / faudes | synth output | faudes output |",
              "|---|---:|---:|---:|---:|---:|---:|---:|---|---|"]
    for r in rows:
        ratio = r["synth"] / r["faudes"] if r.get("faudes") else None
        lines.append(f"| {r['op']} | {r['n']} | {r['edges']} | {fmt(r['synth'])} | "
                     f"{fmt(r.get('faudes'))} | {fmt(r.get('index'))} | {fmt(r.get('convert'))} | "
                     f"{'n/a' if ratio is None else f'{ratio:.2f}'} | {r['out']} | "
                     f"{r.get('fout', '')} |")
    lines += ["", "Growth exponent: least-squares slope of log t against log(|V| + |E|) of "
              "the input, over the sizes measured.", "",
              "| operation | exponent (synth) | exponent (faudes) | target | met |"
              f" synth / faudes at |V(W)| = {largest} |",
              "|---|---:|---:|---|---|---:|"]
    for op in OPS:
        rs = [r for r in rows if r["op"] == op]
        if not rs:
            continue
        k = slope([(r["size"], r["synth"]) for r in rs])
        kf = slope([(r["size"], r["faudes"]) for r in rs if r.get("faudes")])
        target = TARGETS.get(op)
        big = [r for r in rs if r.get("faudes") and r["world"] == largest]
        ratio = big[0]["synth"] / big[0]["faudes"] if big else None
        met = []
        if target is not None:
            met.append(f"exponent ≤ {target}: {'yes' if k is not None and k <= target else 'no'}")
        if ratio is not None:
            met.append(f"≤ {RATIO_TARGET:g}× faudes: {'yes' if ratio <= RATIO_TARGET else 'no'}")
        lines.append(f"| {op} | {'n/a' if k is None else f'{k:.3f}'} | "
                     f"{'n/a' if kf is None else f'{kf:.3f}'} | "
                     f"{'≤ ' + str(target) if target else ('≤ 5× faudes' if ratio else '—')} | "
                     f"{'; '.join(met) or '—'} | {'n/a' if ratio is None else f'{ratio:.2f}'} |")
    plain = {r["world"]: r["synth"] for r in rows if r["op"] == "check, twins"}
    later = [r for r in rows if r["op"].startswith("check, twins, later")]
    if plain and later:
        lines += ["", "Hindsight overhead on the twin worlds: time of the check with the `later` "
                  "stipulation over the time of the plain check (same world, D and h).", "",
                  "| operation | |V(W)| | later / plain |", "|---|---:|---:|"]
        for r in later:
            if r["world"] in plain:
                lines.append(f"| {r['op']} | {r['world']} | {r['synth'] / plain[r['world']]:.2f} |")
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[1000, 10000, 100000],
                    help="world sizes (vertices)")
    ap.add_argument("--repeat", type=int, default=3, help="best of this many runs")
    ap.add_argument("--closure-edges", type=int, default=1_000_000,
                    help="one more closure on a world with about this many transitions (0: skip)")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--out", type=Path, default=ROOT / "benchmarks" / "results" / "analysis.md")
    args = ap.parse_args(argv)
    rows: list = []
    t0 = time.perf_counter()
    sizes = sorted(args.sizes)
    for n in sizes:
        run_size(n, args.seed, args.repeat, rows)
    if args.closure_edges:
        run_size(closure_size_for(args.closure_edges, rows), args.seed, args.repeat, rows,
                 closure_only=True)
    rows.sort(key=lambda r: (OPS.index(r["op"]), r["n"]))
    text = report(rows, args, largest=max(r["world"] for r in rows if r["op"] == "sde"))
    print(text)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(text, encoding="utf-8")
    log(f"total {time.perf_counter() - t0:.0f}s; wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
