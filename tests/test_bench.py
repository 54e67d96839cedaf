"""Benchmark sweeps (``synth.bench.runner``, ``synth bench``) and ``synth generate``.

Never asserts timings: the machine is shared and slow runs are legitimate.
"""

import csv
import json
import sys

import pytest
from typer.testing import CliRunner

import synth.bench.runner as bench
from synth.cli import app
from synth.files.io import load_problem

TINY = dict(family="homes", sizes=[2, 3], encodings=["sat", "baseline"], timeout=10)


def key(row):
    return (row["instance"], row["encoding"], row["solver"], row["repetition"])


@pytest.fixture(scope="module")
def local_sweep(tmp_path_factory):
    out = tmp_path_factory.mktemp("bench")
    rows = bench.run_sweep(**TINY, jobs=2, out_dir=out, progress=False)
    return out, rows


def test_sweep_writes_csv_md_png(local_sweep):
    out, rows = local_sweep
    assert len(rows) == 4                                   # 2 sizes × 2 encodings
    assert {(r["instance"], r["encoding"]) for r in rows} == {
        (f"homes-{s}-0", e) for s in (2, 3) for e in ("sat", "baseline")}
    for r in rows:
        assert set(r) == set(bench.FIELDS)
        assert r["status"] == "found", r
        assert r["states"] == 2 and r["optimal"] is True and r["verified"] is True
        assert r["wall_seconds"] >= 0 and r["cpu_seconds"] >= 0 and r["max_rss_kib"] > 0
        assert r["world_vertices"] > 0 and r["killed"] is False
    sat = [r for r in rows if r["encoding"] == "sat"]
    assert all(r["variables"] > 0 and r["constraints"] > 0 for r in sat)
    assert all(r["solver"] == "cadical195" for r in sat)

    with open(out / "results.csv", newline="") as f:
        reader = csv.DictReader(f)
        assert tuple(reader.fieldnames) == bench.FIELDS
        table = list(reader)
    assert len(table) == 4 and {r["status"] for r in table} == {"found"}

    md = (out / "results.md").read_text().splitlines()
    assert md[0].startswith("| instance |") and md[0].rstrip().endswith("| sat | baseline |")
    body = [line for line in md[2:] if line.startswith("| homes-")]
    assert len(body) == 2 and all("n = 2" in line for line in body)

    png = (out / "time-homes.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n"


def test_overrun_is_unknown(tmp_path):
    """A tiny time limit on a harder instance: the run answers unknown or is killed."""
    rows = bench.run_sweep("grids", [4], ["sat", "baseline"], timeout=0.05, out_dir=tmp_path,
                           progress=False, grace_seconds=0.0)
    assert [r["status"] for r in rows] == ["unknown", "unknown"], rows
    assert "> 0.05 s" in (tmp_path / "results.md").read_text()


class _Sleeper(bench._Child):
    """A child that reports ready and then never answers."""

    def __init__(self, run):
        import queue
        import subprocess
        import tempfile
        import threading
        self.err = tempfile.TemporaryFile()
        code = (f"import time; print({bench._MARK!r} + '{{\"ready\": true}}', flush=True); "
                "time.sleep(60)")
        self.proc = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE,
                                     stderr=self.err, text=True)
        self.q = queue.Queue()
        threading.Thread(target=self._read, daemon=True).start()


def test_a_run_past_its_limit_is_killed(monkeypatch):
    monkeypatch.setattr(bench, "_Child", _Sleeper)
    run = bench.plan_runs(["homes"], [2], ["sat"], timeout=0.1)[0]
    row = bench.run_one(run, grace_seconds=0.1)
    assert row["status"] == "unknown" and row["killed"] is True
    assert "killed" in row["message"]


def test_a_missing_module_is_an_error_not_a_crash(tmp_path, monkeypatch):
    monkeypatch.setenv("PYTHONPATH", str(tmp_path))
    (tmp_path / "pysat").mkdir()
    (tmp_path / "pysat" / "__init__.py").write_text("raise ImportError('no pysat here')\n")
    rows = bench.run_sweep("homes", [2], ["sat", "baseline"], timeout=10, out_dir=tmp_path / "o",
                           progress=False)
    status = {r["encoding"]: r["status"] for r in rows}
    assert status["sat"].startswith("error: ") and "pysat" in status["sat"]
    assert status["baseline"] == "found"
    assert "error" in (tmp_path / "o" / "results.md").read_text()


def test_dask_cluster_gives_the_same_results(local_sweep, tmp_path):
    distributed = pytest.importorskip("distributed")
    _, local = local_sweep
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        rows = bench.run_sweep(**TINY, out_dir=tmp_path, progress=False,
                               scheduler=cluster.scheduler_address)
    assert [key(r) for r in rows] == [key(r) for r in local]
    assert [(r["status"], r["states"]) for r in rows] == [(r["status"], r["states"])
                                                          for r in local]
    assert all(set(r) == set(bench.FIELDS) for r in rows)
    assert (tmp_path / "results.csv").exists() and (tmp_path / "time-homes.png").exists()


def test_markdown_cells(tmp_path):
    base = dict(family="grids", size=3, seed=0, solver="", repetition=0, timeout=10.0,
                world_vertices=26, within=None, states=None)
    rows = [dict(base, instance="grids-3-0", encoding="sat", status="found", states=6,
                 wall_seconds=1.234),
            dict(base, instance="grids-3-0", encoding="cpsat", status="unknown",
                 wall_seconds=10.0),
            dict(base, instance="grids-3-0", encoding="ilp", status="error: ImportError: x",
                 wall_seconds=None),
            dict(base, instance="grids-3-0", encoding="baseline", status="none", within=3,
                 wall_seconds=0.5)]
    text = bench.write_markdown(rows, tmp_path / "r.md").read_text()
    line = next(x for x in text.splitlines() if x.startswith("| grids-3-0"))
    assert line == ("| grids-3-0 | grids | 3 | 0 | 26 | 1.23 s, n = 6 | > 10 s | error | "
                    "0.50 s, none ≤ 3 |")
    assert bench.write_plots(rows, tmp_path)[0].name == "time-grids.png"


def test_plan_runs_expands_solvers_for_sat_only():
    runs = bench.plan_runs(["grids"], [2], ["sat", "baseline"], solvers=["cadical195", "glucose4"],
                           seeds=[0, 1], repeat=2)
    assert len(runs) == 2 * (2 + 1) * 2      # seeds × (2 sat solvers + baseline) × repeat
    assert {bench._label(r) for r in runs} == {"sat (cadical195)", "sat (glucose4)", "baseline"}


@pytest.mark.parametrize("args,needle", [
    (["--family", "mazes"], "mazes"),
    (["--encodings", "sat,smt"], "smt"),
    (["--solvers", "nosuchsolver"], "nosuchsolver"),
    (["--sizes", "two"], "two"),
    (["--timeout", "0"], "timeout"),
])
def test_bench_bad_input_exits_2(args, needle, tmp_path):
    r = CliRunner().invoke(app, ["bench", *args, "-o", str(tmp_path)])
    assert r.exit_code == 2, r.output
    assert needle in r.stderr and "Traceback" not in r.output


def test_cli_bench_quick_preset_with_overrides(tmp_path):
    out = tmp_path / "b"
    r = CliRunner().invoke(app, ["bench", "--quick", "--family", "homes", "grids", "--sizes", "2",
                                 "--encodings", "baseline", "-o", str(out), "--json"])
    assert r.exit_code == 0, r.output
    obj = json.loads(r.stdout)
    assert [(x["instance"], x["encoding"], x["timeout"]) for x in obj["runs"]] == [
        ("homes-2-0", "baseline", 10.0), ("grids-2-0", "baseline", 10.0)]
    assert [x["status"] for x in obj["runs"]] == ["found", "none"]
    assert sorted(p.rsplit("/", 1)[-1] for p in obj["files"]) == [
        "results.csv", "results.md", "time-grids.png", "time-homes.png"]


def test_cli_bench_human(tmp_path):
    r = CliRunner().invoke(app, ["bench", "--family", "grids", "--sizes", "2", "--encodings",
                                 "baseline", "--timeout", "10", "-o", str(tmp_path)])
    assert r.exit_code == 0, r.output
    assert "grids-2-0" in r.stdout and "wrote" in r.stdout


def test_cli_generate(tmp_path):
    r = CliRunner().invoke(app, ["generate", "grids", "--size", "2", "3", "--seed", "0",
                                 "--seed", "1", "-o", str(tmp_path), "--json"])
    assert r.exit_code == 0, r.output
    paths = json.loads(r.stdout)["problems"]
    assert [p.split("/")[-2] for p in paths] == ["grids-2-0", "grids-2-1", "grids-3-0",
                                                 "grids-3-1"]
    assert len(load_problem(paths[-1]).world.vertices) > 0
    r = CliRunner().invoke(app, ["generate", "homes", "--size", "2", "-o", str(tmp_path)])
    assert r.exit_code == 0 and "homes-2-0" in r.stdout


@pytest.mark.parametrize("args,needle", [
    (["mazes", "--size", "2"], "mazes"),
    (["homes", "--size", "1"], "homes"),
    (["grids", "--size", "x"], "x"),
])
def test_cli_generate_bad_input(args, needle, tmp_path):
    r = CliRunner().invoke(app, ["generate", *args, "-o", str(tmp_path)])
    assert r.exit_code == 2, r.output
    assert needle in r.stderr and "Traceback" not in r.output
