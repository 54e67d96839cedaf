"""Benchmark sweeps (``synth.bench.runner``, ``synth bench``) and ``synth generate``.

Never asserts timings: the machine is shared and slow runs are legitimate.
"""

import csv
import json
import sys

import pytest
from hypothesis import given
from hypothesis import strategies as st
from typer.testing import CliRunner

import synth.bench.one_run as one_run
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
        assert set(r) == set(one_run.FIELDS)
        assert r["status"] == "found", r
        assert r["states"] == 2 and r["optimal"] is True and r["verified"] is True
        assert r["wall_seconds"] >= 0 and r["cpu_seconds"] >= 0 and r["max_rss_kib"] > 0
        assert r["world_vertices"] > 0 and r["killed"] is False
    sat = [r for r in rows if r["encoding"] == "sat"]
    assert all(r["variables"] > 0 and r["constraints"] > 0 for r in sat)
    from synth.encodings import DEFAULT_SOLVER
    assert DEFAULT_SOLVER == "glucose4" and all(r["solver"] == DEFAULT_SOLVER for r in sat)

    with open(out / "results.csv", newline="") as f:
        reader = csv.DictReader(f)
        assert tuple(reader.fieldnames) == one_run.FIELDS
        table = list(reader)
    assert len(table) == 4 and {r["status"] for r in table} == {"found"}

    md = (out / "results.md").read_text().splitlines()
    assert md[0].startswith("| instance |") and md[0].rstrip().endswith("| sat | baseline |")
    body = [line for line in md[2:] if line.startswith("| homes-")]
    assert len(body) == 2 and all("n = 2" in line for line in body)

    png = (out / "time-homes.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n"


def test_overrun_is_unknown(tmp_path):
    """A tiny time limit on a harder instance (grids 5 × 5 seed 0 takes seconds with either):
    the run answers unknown or is killed."""
    rows = bench.run_sweep("grids", [5], ["sat", "baseline"], timeout=0.05, out_dir=tmp_path,
                           progress=False, grace_seconds=0.0)
    assert [r["status"] for r in rows] == ["unknown", "unknown"], rows
    assert "> 0.05 s" in (tmp_path / "results.md").read_text()


class _Sleeper(one_run.ChildProcess):
    """A child that reports ready and then never answers."""

    def __init__(self, run):
        import queue
        import subprocess
        import tempfile
        import threading
        self.err = tempfile.TemporaryFile()
        code = (f"import time; print({one_run._MARK!r} + '{{\"ready\": true}}', flush=True); "
                "time.sleep(60)")
        self.proc = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE,
                                     stderr=self.err, text=True)
        self.q = queue.Queue()
        threading.Thread(target=self._read, daemon=True).start()


def test_a_run_past_its_limit_is_killed(monkeypatch):
    monkeypatch.setattr(one_run, "ChildProcess", _Sleeper)
    run = bench.plan_runs(["homes"], [2], ["sat"], timeout=0.1)[0]
    row = one_run.run_one(run, grace_seconds=0.1)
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
    assert all(set(r) == set(one_run.FIELDS) for r in rows)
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


# ------------------------------------------------------------------ the pair task

PAIR = dict(family=["homes", "random"], sizes={"homes": [2], "random": [2]},
            encodings=list(bench.PAIR_ENCODINGS), timeout=30, task="pair")


@pytest.fixture(scope="module")
def pair_sweep(tmp_path_factory):
    out = tmp_path_factory.mktemp("pair")
    rows = bench.run_sweep(**PAIR, jobs=2, out_dir=out, progress=False)
    return out, rows


def test_pair_sweep_runs_every_configuration_on_the_planless_problem(pair_sweep):
    """Each row agrees with the same search run here, on the family's problem without
    its plan, and every pair was verified again by the parent's child."""
    from synth.bench.families import FAMILIES
    from synth.synthesis.pair_baselines import enumerate_pair, policy_pair
    from synth.synthesis.pairs import find_pair
    out, rows = pair_sweep
    assert [(r["instance"], r["encoding"]) for r in rows] == [
        (i, e) for i in ("homes-2-0", "random-2-0") for e in bench.PAIR_ENCODINGS]
    search = {"sat": lambda p: find_pair(p, encoding="sat"),
              "cpsat": lambda p: find_pair(p, encoding="cpsat"),
              "baseline-policy": policy_pair, "baseline-enumerate": enumerate_pair}
    for r in rows:
        assert set(r) == set(bench.PAIR_FIELDS) and (r["task"], r["mode"]) == ("pair", "cover")
        problem = FAMILIES[r["family"]](r["size"], r["seed"])
        assert problem.plan is not None
        want = search[r["encoding"]](problem)
        assert (r["status"], r["states"], r["plan_states"], r["optimal"], r["within"]) == (
            want.status, want.states, want.plan_states, want.optimal, want.within), r
        assert r["verified"] is (r["status"] == "found") and r["killed"] is False
    assert {r["status"] for r in rows} >= {"found", "none", "unknown"}

    with open(out / "results.csv", newline="") as f:
        reader = csv.DictReader(f)
        assert tuple(reader.fieldnames) == bench.PAIR_FIELDS
        assert len(list(reader)) == len(rows)
    md = (out / "results.md").read_text()
    assert md.splitlines()[0].rstrip().endswith(
        "| sat | cpsat | baseline-policy | baseline-enumerate |")
    assert "find-pair, mode cover" in md and "| baseline-policy / sat | 1 |" in md
    assert (out / "time-homes.png").read_bytes()[:4] == b"\x89PNG"


def _pair_row(instance, encoding, status, seconds, states=None, plan_states=None,
              optimal=False, within=None, killed=False):
    return dict(instance=instance, family="grids", size=3, seed=0, task="pair", mode="cover",
                encoding=encoding, solver="", repetition=0, status=status, states=states,
                plan_states=plan_states, optimal=optimal, within=within, timeout=10.0,
                wall_seconds=seconds, killed=killed, world_vertices=26)


def test_pair_markdown_cells_and_summary(tmp_path):
    rows = [_pair_row("a", "sat", "found", 1.0, 3, 5, optimal=True),
            _pair_row("a", "cpsat", "unknown", 9.9),
            _pair_row("a", "baseline-policy", "found", 4.0, 4, 4),
            _pair_row("a", "baseline-enumerate", "unknown", 0.5),
            _pair_row("b", "sat", "found", 2.0, 2, 6, optimal=True),
            _pair_row("b", "cpsat", "found", 5.0, 2, 6, optimal=True),
            _pair_row("b", "baseline-policy", "unknown", 9.99),
            _pair_row("e", "baseline-policy", "unknown", 10.0),
            _pair_row("e", "baseline-enumerate", "unknown", None),
            _pair_row("b", "baseline-enumerate", "unknown", 1.0, killed=True),
            _pair_row("c", "sat", "none", 0.25, within="any"),
            _pair_row("c", "cpsat", "none", 0.5, within=12),
            _pair_row("c", "baseline-policy", "none", 0.1, within="any"),
            _pair_row("c", "baseline-enumerate", "error: x", None),
            _pair_row("f", "sat", "unknown", 10.0),
            _pair_row("f", "cpsat", "none", 3.0, within=12),
            _pair_row("f", "baseline-policy", "unknown", 0.1),
            _pair_row("d", "sat", "found", 2.0, 2, 2, optimal=True),
            _pair_row("d", "cpsat", "found", 1.0, 2, 2, optimal=True),
            _pair_row("d", "baseline-policy", "found", 1.0, 2, 3),
            _pair_row("d", "baseline-enumerate", "found", 3.0, 2, 2, optimal=True)]
    text = bench.write_markdown(rows, tmp_path / "r.md").read_text()
    lines = text.splitlines()
    cells = {x.split(" | ")[0][2:]: x.split(" | ")[5:] for x in lines if x[:4] in (
        "| a ", "| b ", "| c ", "| d ", "| e ")}
    assert cells["a"] == ["1.00 s, D 3, P 5 opt.", "> 10 s", "4.00 s, D 4, P 4",
                          "0.50 s, no answer |"]
    assert cells["b"][2:] == ["9.99 s, no answer", "> 10 s |"]
    assert cells["c"] == ["0.25 s, none", "0.50 s, none ≤ 12", "0.10 s, none", "error |"]
    assert cells["e"] == ["—", "—", "> 10 s", "> 10 s |"]
    assert ("Only find_pair answers (a pair found, or none proven, by a joint encoding and by "
            "no baseline): b (D 2, P 6 opt.), f (none ≤ 12).") in lines
    assert "find_pair finds a smaller D than the baseline: a (baseline-policy)." in lines
    ratios = [x for x in lines if x.startswith("| baseline-")]
    assert ratios == ["| baseline-policy / sat | 2 | 2.2 | 0.5 | 4 |",
                      "| baseline-policy / cpsat | 1 | 1 | 1 | 1 |",
                      "| baseline-enumerate / sat | 1 | 1.5 | 1.5 | 1.5 |",
                      "| baseline-enumerate / cpsat | 1 | 3 | 3 | 3 |"]
    assert bench.write_plots(rows, tmp_path)[0].name == "time-grids.png"
    quiet = [r for r in rows if r["instance"] == "c"]
    text = bench.write_markdown(quiet, tmp_path / "q.md").read_text()
    assert "baseline: no instance." in text and "| ratio |" not in text
    assert "and by no baseline): no instance." in text


def test_pair_reverification_catches_a_bad_pair():
    from dataclasses import replace

    from synth.bench.families import FAMILIES
    from synth.synthesis.pairs import find_pair
    run = dict(bench.plan_runs(["homes"], [2], ["sat"], task="pair")[0])
    problem = one_run._build(run)
    assert problem.plan is None and problem.terminal is None
    assert FAMILIES["homes"](2, 0).plan is not None
    r = find_pair(problem)
    assert one_run._reverified(run, problem, r)
    same = replace(r, divulged=r.plan)          # D = P: not strict
    assert not one_run._reverified(run, problem, same)
    assert one_run._reverified(dict(run, mode="plan"), problem, same)
    assert not one_run._reverified(run, problem, replace(r, verified=False))


@pytest.mark.parametrize("kw,key", [
    (dict(task="pairs"), "--task"),
    (dict(task="pair", mode="all"), "--divulge"),
    (dict(task="pair", encodings=["ilp"]), "--encodings"),
    (dict(encodings=["baseline-policy"]), "--encodings"),
])
def test_pair_plan_runs_bad_input(kw, key):
    from synth.errors import InputError
    args = dict(families=["homes"], sizes=[2], encodings=["sat"]) | kw
    with pytest.raises(InputError) as e:
        bench.plan_runs(**args)
    assert e.value.key == key


def test_divulged_runs_carry_no_pair_keys():
    run = bench.plan_runs(["homes"], [2], ["sat"])[0]
    assert "task" not in run and "mode" not in run
    assert one_run._build(run).plan is not None


@pytest.mark.parametrize("args,needle", [
    (["--task", "pairs"], "pairs"),
    (["--task", "pair", "--divulge", "all"], "all"),
    (["--divulge", "plan"], "--task pair"),
    (["--task", "pair", "--encodings", "baseline"], "baseline"),
])
def test_cli_bench_pair_bad_input_exits_2(args, needle, tmp_path):
    r = CliRunner().invoke(app, ["bench", *args, "-o", str(tmp_path)])
    assert r.exit_code == 2, r.output
    assert needle in r.stderr and "Traceback" not in r.output


def test_cli_bench_pair(tmp_path):
    r = CliRunner().invoke(app, ["bench", "--task", "pair", "--divulge", "plan", "--family",
                                 "random", "--sizes", "2", "--encodings",
                                 "sat,baseline-enumerate", "--timeout", "20", "-o",
                                 str(tmp_path), "--json"])
    assert r.exit_code == 0, r.output
    runs = json.loads(r.stdout)["runs"]
    assert [(x["encoding"], x["mode"], x["task"]) for x in runs] == [
        ("sat", "plan", "pair"), ("baseline-enumerate", "plan", "pair")]
    assert all("plan_states" in x for x in runs)
    r = CliRunner().invoke(app, ["bench", "--task", "pair", "--quick", "--family", "random",
                                 "--sizes", "2", "--encodings", "baseline-policy", "-o",
                                 str(tmp_path)])
    assert r.exit_code == 0, r.output
    assert "random-2-0" in r.stdout and "P" in r.stdout


# ---------------------------------------------------------------- configurations and the split

def test_plan_runs_expands_observer_encodings_for_sat_and_cpsat_only():
    runs = bench.plan_runs(["corridors"], [2], ["sat", "cpsat", "ilp", "baseline", "portfolio"],
                           solvers=["cadical195", "glucose4"], observer_encodings=["exact", "cegar"])
    got = [(r["encoding"], r["solver"], r["observer_encoding"]) for r in runs]
    assert got == [("sat", s, o) for s in ("cadical195", "glucose4") for o in ("exact", "cegar")] \
        + [("cpsat", "", "exact"), ("cpsat", "", "cegar"), ("ilp", "", ""), ("baseline", "", ""),
           ("portfolio", "", "")]
    assert [bench._label(r) for r in runs] == [
        "sat (cadical195, exact)", "sat (cadical195, cegar)", "sat (glucose4, exact)",
        "sat (glucose4, cegar)", "cpsat (exact)", "cpsat (cegar)", "ilp", "baseline", "portfolio"]


def test_plan_runs_without_observer_encodings_keeps_the_default():
    runs = bench.plan_runs(["grids"], [2], ["sat", "cpsat"])
    assert [(r["observer_encoding"], bench._label(r)) for r in runs] == [("", "sat"),
                                                                         ("", "cpsat")]
    one = bench.plan_runs(["grids"], [2], ["cpsat"], observer_encodings=["exact"])
    assert [(r["observer_encoding"], bench._label(r)) for r in one] == [("exact", "cpsat")]


def test_default_sizes_cover_every_family():
    from synth.bench.families import FAMILIES
    assert set(bench.DEFAULT_SIZES) == set(FAMILIES)
    runs = bench.plan_runs(["corridors"], bench.DEFAULT_SIZES, ["sat"])
    assert [r["size"] for r in runs] == list(bench.DEFAULT_SIZES["corridors"])


@pytest.mark.parametrize("observers,value,message", [
    (["exakt"], "exakt", "unknown observer encoding; choose from exact, cegar"),
    (["exact", "exact"], "exact,exact", "an observer encoding is listed twice")])
def test_plan_runs_refuses_bad_observer_encodings(observers, value, message):
    with pytest.raises(bench.InputError) as e:
        bench.plan_runs(["grids"], [2], ["sat"], observer_encodings=observers)
    assert (e.value.key, e.value.value) == ("--observer-encodings", value)
    assert e.value.message == message


_STEP = st.fixed_dictionaries(
    {"step": st.sampled_from(["build", "any size", "early refutation", "lower bound", "n=1",
                              "n=12", "explain", "certify"]),
     "seconds": st.floats(0, 100, allow_nan=False)},
    optional={"build_seconds": st.floats(0, 100, allow_nan=False)})


@given(st.lists(_STEP, max_size=8), st.lists(_STEP, max_size=8))
def test_step_split_adds_up_over_concatenation(a, b):
    """The split of a run is the sum over its steps; steps of no kind count nowhere."""
    sa, sb, sab = bench.step_split(a), bench.step_split(b), bench.step_split(a + b)
    assert set(sab) == set(one_run.SPLIT_FIELDS)
    for k in one_run.SPLIT_FIELDS:
        assert sab[k] == pytest.approx(sa[k] + sb[k], abs=2e-4)
    counted = sum(s["seconds"] for s in a if s["step"] not in ("explain", "certify")) \
        + sum(s.get("build_seconds", 0) for s in a)
    assert sum(sa.values()) == pytest.approx(counted, abs=3e-4)


@pytest.mark.parametrize("step,column", [
    ({"step": "build", "seconds": 1.5}, "build_seconds"),
    ({"step": "any size", "seconds": 1.5}, "decide_seconds"),
    ({"step": "early refutation", "seconds": 1.5}, "decide_seconds"),
    ({"step": "lower bound", "seconds": 1.5}, "decide_seconds"),
    ({"step": "n=3", "seconds": 1.5}, "search_seconds"),
    ({"step": "any size", "build_seconds": 1.5, "seconds": 0}, "build_seconds"),
    ({"step": "explain", "seconds": 1.5}, None),
])
def test_step_split_puts_each_kind_in_its_column(step, column):
    split = bench.step_split([step])
    assert split == {k: 1.5 if k == column else 0.0 for k in one_run.SPLIT_FIELDS}


def test_sweep_with_observer_encodings_and_the_portfolio(tmp_path):
    rows = bench.run_sweep("corridors", [2], ["sat", "portfolio"], timeout=30,
                           observer_encodings=["exact", "cegar"], out_dir=tmp_path,
                           progress=False)
    assert [(r["encoding"], r["observer_encoding"]) for r in rows] == [
        ("sat", "exact"), ("sat", "cegar"), ("portfolio", "")]
    for r in rows:
        assert set(r) == set(one_run.FIELDS)
        assert (r["status"], r["states"], r["optimal"], r["verified"]) == ("found", 4, True, True)
        assert all(r[k] >= 0 for k in one_run.SPLIT_FIELDS)
        assert sum(r[k] for k in one_run.SPLIT_FIELDS) <= r["wall_seconds"]
    exact, cegar, _ = rows
    assert exact["build_seconds"] > 0 and exact["search_seconds"] > 0
    # the observer encoding reaches find_divulged: the two last models differ
    assert (exact["variables"], exact["constraints"]) != (cegar["variables"], cegar["constraints"])
    header = (tmp_path / "results.md").read_text().splitlines()[0]
    assert header.endswith("| sat (exact) | sat (cegar) | portfolio |")
    with open(tmp_path / "results.csv", newline="") as f:
        table = list(csv.DictReader(f))
    assert [t["observer_encoding"] for t in table] == ["exact", "cegar", ""]


def test_cli_bench_observer_encodings(tmp_path):
    r = CliRunner().invoke(app, ["bench", "--family", "corridors", "--sizes", "2", "--encodings",
                                 "sat", "--observer-encodings", "cegar,exact", "--timeout", "30",
                                 "-o", str(tmp_path), "--json"])
    assert r.exit_code == 0, r.output
    runs = json.loads(r.stdout)["runs"]
    assert [(x["observer_encoding"], x["status"], x["states"]) for x in runs] == [
        ("cegar", "found", 4), ("exact", "found", 4)]
    r = CliRunner().invoke(app, ["bench", "--family", "corridors", "--sizes", "2", "--encodings",
                                 "sat", "--observer-encodings", "cegar", "--timeout", "30",
                                 "-o", str(tmp_path)])
    assert r.exit_code == 0 and "sat (glucose4, cegar)" in r.stdout, r.output
    r = CliRunner().invoke(app, ["bench", "--observer-encodings", "symbolic", "-o", str(tmp_path)])
    assert r.exit_code == 2 and "--observer-encodings" in r.stderr and "symbolic" in r.stderr


def test_a_run_child_ends_when_its_parent_is_killed(tmp_path):
    """A killed ``synth bench`` leaves no child behind: the child's watch thread sees its
    parent change and ends it.  The parent here starts a child that would sleep for
    10 minutes, prints its pid and is killed with SIGKILL at once, before the child
    has started its watch: the parent's pid comes through the environment, as
    ``_Child`` passes it."""
    import os
    import signal
    import subprocess
    import sys
    import time

    child = ("from synth.bench.children import exit_with_parent; exit_with_parent(0.05); "
             "import time; time.sleep(600)")
    parent = subprocess.Popen(
        [sys.executable, "-c",
         "import subprocess, sys, time; "
         "import os; os.environ['SYNTH_BENCH_PARENT'] = str(os.getpid()); "
         f"c = subprocess.Popen([sys.executable, '-c', {child!r}]); "
         "print(c.pid, flush=True); time.sleep(600)"],
        stdout=subprocess.PIPE, text=True)
    pid = int(parent.stdout.readline())
    os.kill(parent.pid, signal.SIGKILL)
    parent.wait()
    def ended() -> bool:                     # gone, or a zombie that init has not reaped
        try:
            with open(f"/proc/{pid}/stat") as f:
                return f.read().rsplit(")", 1)[1].split()[0] == "Z"
        except FileNotFoundError:
            return True
        except OSError:
            try:
                os.kill(pid, 0)
            except ProcessLookupError:
                return True
            return False

    for _ in range(600):                     # a guard against a hang, not a timing
        if ended():
            break
        time.sleep(0.05)
    else:
        os.kill(pid, signal.SIGKILL)
        raise AssertionError("the child outlived its killed parent by 30 s")


_PORTFOLIO_PARENT = (
    "from synth.bench.families import FAMILIES\n"
    "from synth.bench.portfolio import find_divulged_portfolio\n"
    "find_divulged_portfolio(FAMILIES['grids'](9, 0), timeout=600, configs=["
    "{'encoding': 'sat', 'solver': 'glucose4'}, {'encoding': 'cpsat'}])\n")


def _marked(mark: str) -> list:
    """The live (not zombie) processes whose environment carries ``mark``: a parent's
    descendants, even after they were re-parented to init."""
    import psutil
    out = []
    for p in psutil.process_iter():
        try:
            if p.environ().get("SYNTH_TEST_MARK") == mark and p.status() != psutil.STATUS_ZOMBIE:
                out.append(p)
        except (psutil.NoSuchProcess, psutil.AccessDenied, psutil.ZombieProcess):
            pass
    return out


@pytest.mark.parametrize("signame", ["SIGTERM", "SIGKILL"])
@pytest.mark.parametrize("parent, children", [
    # synth bench: its run child, which runs a portfolio with (at least two) children
    (["-c", "from synth.cli import main; main()", "bench", "--family", "grids", "--sizes",
      "9", "--encodings", "portfolio", "--timeout", "600"], {"synth.bench.runner": 1, "synth.bench.portfolio": 2}),
    # find_divulged_portfolio in a Python process: two configurations, two children
    (["-c", _PORTFOLIO_PARENT], {"synth.bench.portfolio": 2}),
], ids=["bench-portfolio", "portfolio"])
def test_a_killed_parent_leaves_no_descendant(parent, children, signame, tmp_path):
    """Start the parent on grids-9-0 (tens of seconds to solve), wait until its children
    run (each has used some CPU: past the interpreter's start), kill the parent and look:
    within 30 s (a guard against a hang; the watch polls every 0.5 s) no process that
    inherited its environment is left.  Before the portfolio's children watched their
    parent, both kinds of kill left the portfolio's children running."""
    import os
    import signal
    import subprocess
    import time
    import uuid

    import psutil
    mark = uuid.uuid4().hex
    env = {**os.environ, "SYNTH_TEST_MARK": mark}
    proc = subprocess.Popen([sys.executable, *parent], cwd=tmp_path, env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)

    def running() -> dict:
        got: dict = {}
        for p in _marked(mark):
            try:
                # a leaf has run once it used CPU past the interpreter's start; a
                # child that only waits for its own children (the bench runner, idle
                # under 0.1 s of CPU when synth/ is byte-compiled) once it has them
                if p.pid != proc.pid and (sum(p.cpu_times()[:2]) >= 0.1 or p.children()):
                    name = p.cmdline()[-1]
                    got[name] = got.get(name, 0) + 1
            except psutil.Error:
                pass
        return got

    try:
        for _ in range(1200):                # a guard against a hang, not a timing
            now = running()
            if all(now.get(k, 0) >= n for k, n in children.items()):
                break
            assert proc.poll() is None, "the parent ended before its children ran"
            time.sleep(0.05)
        else:
            raise AssertionError(f"the children never ran: {running()}")
        os.kill(proc.pid, getattr(signal, signame))
        proc.wait()
        for _ in range(600):
            left = _marked(mark)
            if not left:
                break
            time.sleep(0.05)
        assert [p.cmdline() for p in left] == []
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
        for p in _marked(mark):
            p.kill()


def _expected_runs(families, sizes, seeds, encodings, solvers, observers, repeat, timeout,
                   pair=None):
    """plan_runs' documented expansion, written out independently: every instance, then
    every encoding, solver (sat only), observer encoding (sat and cpsat of the divulged
    task only) and repetition, in that order."""
    out = []
    for f in families:
        for size in sizes[f]:
            for seed in seeds:
                for e in encodings:
                    for s in (solvers if e == "sat" else [""]):
                        for o in (observers if e in ("sat", "cpsat") and not pair else [""]):
                            for r in range(repeat):
                                run = {"instance": f"{f}-{size}-{seed}", "family": f,
                                       "size": size, "seed": seed, "encoding": e, "solver": s,
                                       "repetition": r, "timeout": float(timeout),
                                       "solver_label": len(solvers) > 1 and e == "sat"}
                                if pair:
                                    run.update(task="pair", mode=pair)
                                else:
                                    run.update(observer_encoding=o, observer_label=(
                                        len(observers) > 1 and e in ("sat", "cpsat")))
                                out.append(run)
    return out


def test_plan_runs_is_the_product_of_its_axes():
    sizes = {"homes": [3, 2], "grids": [2]}
    runs = bench.plan_runs(["homes", "grids"], sizes, ["sat", "cpsat", "baseline"],
                           solvers=["glucose4", "minisat22"], seeds=[1, 0], repeat=2,
                           timeout=5, observer_encodings=["exact", "cegar"])
    assert runs == _expected_runs(["homes", "grids"], sizes, [1, 0],
                                  ["sat", "cpsat", "baseline"], ["glucose4", "minisat22"],
                                  ["exact", "cegar"], 2, 5)
    assert all(type(r["timeout"]) is float for r in runs)
    one = bench.plan_runs(["corridors"], [2], ["sat", "ilp"], solvers=["minisat22"])
    assert one == _expected_runs(["corridors"], {"corridors": [2]}, [0], ["sat", "ilp"],
                                 ["minisat22"], [""], 1, 60)
    pair = bench.plan_runs(["homes"], [2], ["sat", "baseline-policy"], task="pair",
                           mode="plan", solvers=["glucose4", "minisat22"], repeat=2)
    assert pair == _expected_runs(["homes"], {"homes": [2]}, [0], ["sat", "baseline-policy"],
                                  ["glucose4", "minisat22"], [""], 2, 60, pair="plan")
    # observer encodings are for the divulged task: a pair sweep does not multiply by them
    assert bench.plan_runs(["homes"], [2], ["sat", "baseline-policy"], task="pair",
                           mode="plan", solvers=["glucose4", "minisat22"], repeat=2,
                           observer_encodings=["exact", "cegar"]) == pair
    default = bench.plan_runs(["grids", "random"], {"grids": [5]}, ["baseline"])
    assert [r["instance"] for r in default] == ["grids-5-0"] + [
        f"random-{s}-0" for s in bench.DEFAULT_SIZES["random"]]
    from synth.encodings import DEFAULT_SOLVER
    assert bench.plan_runs(["homes"], [2], ["sat"])[0]["solver"] == DEFAULT_SOLVER


def test_plan_runs_needs_sizes_for_a_family_without_defaults(monkeypatch):
    """Every shipped family has default sizes; one without them and not in ``sizes``
    is refused by name (not a TypeError)."""
    from synth.bench.families import FAMILIES
    from synth.errors import InputError
    monkeypatch.setitem(FAMILIES, "plain", FAMILIES["grids"])
    with pytest.raises(InputError) as e:
        bench.plan_runs(["grids", "plain"], {"grids": [2]}, ["baseline"])
    assert (e.value.key, e.value.message) == ("--sizes", "no sizes for family plain")
    assert [r["instance"] for r in bench.plan_runs(["plain"], {"plain": [3]}, ["baseline"])] \
        == ["plain-3-0"]


@pytest.mark.parametrize("kw, key, value, says", [
    (dict(task="all"), "--task", "all", "unknown task; choose from divulged, pair"),
    (dict(task="pair", mode="every"), "--divulge", "every",
     "unknown mode; choose from cover, plan, decoy"),
    (dict(families=[]), "--family", None, "give at least one family"),
    (dict(families=["homes", "towns"]), "--family", "towns", "unknown family; choose from "
     "corridors, feasible, grids, homes, random"),
    (dict(encodings=[]), "--encodings", None, "give at least one encoding"),
    (dict(encodings=["sat", "smt"]), "--encodings", "smt",
     "unknown encoding; choose from sat, cpsat, ilp, baseline, portfolio"),
    (dict(task="pair", encodings=["ilp"]), "--encodings", "ilp",
     "unknown encoding for the pair task; choose from sat, cpsat, baseline-policy, "
     "baseline-enumerate"),
    (dict(encodings=["sat", "ilp", "sat"]), "--encodings", "sat,ilp,sat",
     "an encoding is listed twice"),
    (dict(solvers=["glucose4", "nosuch"]), "--solver", "nosuch", "unknown python-sat solver; "
     "choose one of ..."),
    (dict(solvers=["lingeling"]), "--solver", "lingeling", "python-sat cannot stop this solver "
     "at a time limit (no interrupt(), no conflict budget); choose another solver or give no "
     "time limit"),
    (dict(observer_encodings=["exact", "lazy"]), "--observer-encodings", "lazy",
     "unknown observer encoding; choose from exact, cegar"),
    (dict(observer_encodings=["cegar", "cegar"]), "--observer-encodings", "cegar,cegar",
     "an observer encoding is listed twice"),
    (dict(sizes={"homes": []}), "--sizes", None, "no sizes for family homes"),
    (dict(sizes=[2, 0]), "--sizes", 0, "sizes must be integers ≥ 1"),
    (dict(sizes=[2.5]), "--sizes", 2.5, "sizes must be integers ≥ 1"),
    (dict(seeds=[]), "--seeds", [], "seeds must be integers ≥ 0"),
    (dict(seeds=[0, -1]), "--seeds", [0, -1], "seeds must be integers ≥ 0"),
    (dict(seeds=[0.5]), "--seeds", [0.5], "seeds must be integers ≥ 0"),
    (dict(repeat=0), "--repeat", 0, "must be at least 1"),
    (dict(repeat=1.5), "--repeat", 1.5, "must be at least 1"),
    (dict(timeout=0), "--timeout", 0, "must be a positive number of seconds"),
    (dict(timeout=None), "--timeout", None, "must be a positive number of seconds"),
    (dict(timeout=float("nan")), "--timeout", "nan", "must be a positive number of seconds"),
])
def test_plan_runs_bad_input_names_key_value_and_why(kw, key, value, says):
    from synth.errors import InputError
    args = dict(families=["homes"], sizes=[2], encodings=["sat"]) | kw
    with pytest.raises(InputError) as e:
        bench.plan_runs(**args)
    if says.endswith("..."):                 # the list of python-sat's solvers: theirs
        from synth.synthesis.divulged import solver_names
        says = says[:-3] + ", ".join(solver_names())
    assert (e.value.key, e.value.message) == (key, says)
    if value == "nan":
        assert e.value.value != e.value.value
    elif value is not None:
        assert e.value.value == value
    # the edges of the ranges are accepted
    assert bench.plan_runs(["homes"], [1], ["baseline"], seeds=[0], repeat=1, timeout=1e-3)
