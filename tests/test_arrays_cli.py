"""Every analysis command answers alike whether its files are read into arrays or not.

A seeded world of a few hundred vertices (a plan inside it, a nondeterministic
variant, a group, a merging disclosure) is written as files; each command
(``closure``, ``check``, ``solves``, ``sde``, ``product``, ``union``,
``compare``, human and ``--json``, with ``-o`` files) runs once with the
array reader (every file large enough) and once with the reference reader
(no file large enough), and the two give the same exit code, output and
written files.
"""

from __future__ import annotations

import json
import random

import pytest
from typer.testing import CliRunner

import synth.files.io as io
from synth.cli import app

N = 400


def world_files(folder, seed: int = 3) -> None:
    rng = random.Random(seed)
    acts = [f"a{i}" for i in range(N // 2)]
    obss = [f"o{i}" for i in range(N // 2)]
    vertices = {}
    for a, o in zip(acts, obss):
        vertices[a], vertices[o] = "act", "obs"
    edges, plan_edges, extra = [], [], []
    for i, a in enumerate(acts):
        if i and rng.random() < 0.03:
            continue                                    # a dead end
        labels = rng.sample(["u0", "u1", "u2", "u3", "u6"], rng.randint(1, 3))
        for x in labels:
            t = obss[(i + 1) % len(obss)] if x == labels[0] else rng.choice(obss)
            edges.append([a, t, x])
            if x == labels[0] or rng.random() < 0.5:
                plan_edges.append([a, t, x])
        if rng.random() < 0.05:
            extra.append([a, rng.choice(obss), labels[0]])
    for i, o in enumerate(obss):
        for x in rng.sample(["y0", "y1", "y2"], rng.randint(1, 2)):
            e = [o, acts[(i + 1) % len(acts)] if x == "y0" else rng.choice(acts), x]
            edges.append(e)
            plan_edges.append(e)
    world = {"vertices": vertices, "initial": ["a0"], "edges": edges,
             "groups": {"watched": sorted(rng.sample(acts + obss, 8))}}
    plan = {"vertices": vertices, "initial": ["a0"], "edges": plan_edges}
    nondet = {"vertices": vertices, "initial": ["a0"], "edges": edges + extra}
    terminal = sorted({a for a in acts} - {e[0] for e in plan_edges})
    problem = {"world": "world.json", "plan": "plan.json", "goal": sorted(rng.sample(acts, 12)),
               "terminal": terminal, "disclosure": {"u2": "u23", "u3": "u23"},
               "stipulations": ["not only(watched)", "atmost(1, watched)"]}
    for name, doc in (("world", world), ("plan", plan), ("nondet", nondet),
                      ("problem", problem)):
        (folder / f"{name}.json").write_text(json.dumps(doc, indent=1))


COMMANDS = [
    ["closure", "problem.json"], ["closure", "problem.json", "--json", "-o", "OUT"],
    ["check", "problem.json"], ["check", "problem.json", "--json"],
    ["check", "problem.json", "--divulged", "closure", "--json"],
    ["solves", "problem.json", "--json"],
    ["sde", "nondet.json", "-o", "OUT"], ["sde", "world.json"],
    ["product", "world.json", "plan.json", "-o", "OUT"], ["product", "nondet.json", "plan.json"],
    ["union", "world.json", "plan.json", "-o", "OUT"],
    ["compare", "world.json", "plan.json", "--json"], ["compare", "plan.json", "nondet.json"],
]


def run_all(folder, monkeypatch, min_bytes: int) -> list:
    monkeypatch.chdir(folder)
    monkeypatch.setattr(io, "ARRAY_READ_BYTES", min_bytes)
    runner = CliRunner()
    found = []
    for k, args in enumerate(COMMANDS):
        out = folder / f"out{k}.json"
        args = [str(out) if a == "OUT" else a for a in args]
        r = runner.invoke(app, args, catch_exceptions=False)
        found.append((args, r.exit_code, r.stdout, out.read_text() if out.exists() else None))
        if out.exists():
            out.unlink()
    return found


def test_commands_answer_alike_with_and_without_arrays(tmp_path, monkeypatch):
    world_files(tmp_path)
    fast = run_all(tmp_path, monkeypatch, 0)
    reference = run_all(tmp_path, monkeypatch, 1 << 60)
    for a, b in zip(fast, reference):
        assert a == b, a[0]


def test_the_array_reader_is_used(tmp_path, monkeypatch):
    """The comparison above is not vacuous: with MIN_BYTES at 0 the files are read into
    arrays."""
    world_files(tmp_path)
    from synth.files.io import load_pgraph
    from synth.model.arrays import ArrayPGraph
    monkeypatch.setattr(io, "ARRAY_READ_BYTES", 0)
    assert isinstance(load_pgraph(tmp_path / "world.json"), ArrayPGraph)
    monkeypatch.setattr(io, "ARRAY_READ_BYTES", 1 << 60)
    assert not isinstance(load_pgraph(tmp_path / "world.json"), ArrayPGraph)


@pytest.mark.parametrize("seed", [1, 2])
def test_other_worlds_too(tmp_path, monkeypatch, seed):
    world_files(tmp_path, seed)
    assert run_all(tmp_path, monkeypatch, 0) == run_all(tmp_path, monkeypatch, 1 << 60)


def test_start_up_does_not_load_numpy():
    """numpy is loaded for array-backed graphs only: the command line starts without it."""
    import subprocess
    import sys
    code = "import sys, synth, synth.cli; print('numpy' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout
    assert out.strip() == "False"
