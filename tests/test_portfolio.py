"""The portfolio (``synth.bench.portfolio``): the first verified answer of a race wins."""

from __future__ import annotations

import psutil
import pytest

from synth.errors import InputError
from synth.files.io import load_problem
from synth.inference.verify import verify
from synth.synthesis.divulged import find_divulged
from synth.bench.portfolio import DEFAULT_CONFIGS, PortfolioConfig, find_divulged_portfolio

from .conftest import WHEELCHAIR

CONFIGS = [{"encoding": "sat", "solver": "cadical195", "observer_encoding": "cegar"},
           {"encoding": "cpsat", "observer_encoding": "exact"}]


def test_local_race_answers_as_one_configuration_does():
    problem = load_problem(WHEELCHAIR / "problem-quiet-yard.json")
    one = find_divulged(problem)
    before = {c.pid for c in psutil.Process().children(recursive=True)}
    r = find_divulged_portfolio(problem, configs=CONFIGS, timeout=120)
    after = {c.pid for c in psutil.Process().children(recursive=True)}
    assert (r.status, r.states, r.optimal) == (one.status, one.states, one.optimal)
    assert r.encoding in ("sat/cadical195/cegar", "cpsat/exact")
    assert verify(problem, r.divulged).ok
    assert not after - before                                  # the losers were killed


def test_a_none_wins_too():
    problem = load_problem(WHEELCHAIR / "problem.json").with_(disclosure={})
    r = find_divulged_portfolio(problem, configs=CONFIGS, timeout=120, plausible=True)
    assert r.status == "none" and r.within == "any"


def test_the_default_configurations_are_option_values():
    assert all(isinstance(c, PortfolioConfig) for c in DEFAULT_CONFIGS)
    assert [c.name for c in DEFAULT_CONFIGS] == [
        "sat/glucose4/cegar", "sat/minisat22/cegar", "sat/cadical195/cegar", "cpsat/cegar",
        "sat/glucose4/exact"]
    assert DEFAULT_CONFIGS[3].options() == {"encoding": "cpsat", "observer_encoding": "cegar"}
    for c in DEFAULT_CONFIGS:
        assert PortfolioConfig.of(c.options()) == c and PortfolioConfig.of(c) is c
    assert PortfolioConfig.of(CONFIGS[1]).name == "cpsat/exact"
    with pytest.raises(TypeError):
        PortfolioConfig.of({"encoding": "sat", "colour": "red"})


def test_bad_configurations_fail_before_the_race():
    problem = load_problem(WHEELCHAIR / "problem.json")
    with pytest.raises(InputError):
        find_divulged_portfolio(problem, configs=[{"encoding": "smt"}])
    with pytest.raises(InputError):
        find_divulged_portfolio(problem, configs=[{"encoding": "sat", "solver": "kissat"}])
    with pytest.raises(InputError):
        find_divulged_portfolio(problem, configs=[])


def test_race_on_a_dask_local_cluster():
    from distributed import LocalCluster
    problem = load_problem(WHEELCHAIR / "problem-quiet-yard.json")
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=False,
                      dashboard_address=None) as cluster:
        r = find_divulged_portfolio(problem, configs=CONFIGS, timeout=120, scheduler=cluster)
    assert r.status == "found" and r.states == 2 and r.optimal
    assert verify(problem, r.divulged).ok


def test_a_worker_collects_garbage_as_the_console_script_does(monkeypatch, capsys):
    """The worker process's entry point sets the console script's collector thresholds
    before it runs its configuration (which it reports on stdout, after the mark)."""
    import gc
    import io
    import json

    from synth.files.io import LARGE_HEAP_THRESHOLDS
    from synth.bench import portfolio

    before = gc.get_threshold()
    seen = []
    monkeypatch.setattr(portfolio, "run_config",
                        lambda problem, config, options: seen.append(gc.get_threshold())
                        or {"status": "none", "config": config})
    monkeypatch.setattr("sys.stdin", io.StringIO(json.dumps(
        {"problem": {}, "config": {"encoding": "sat"}, "options": {}})))
    try:
        gc.set_threshold(700, 10, 10)
        portfolio._child_main()
    finally:
        gc.set_threshold(*before)
    assert seen == [LARGE_HEAP_THRESHOLDS] and LARGE_HEAP_THRESHOLDS[0] > 700
    out = capsys.readouterr().out
    assert out.startswith(portfolio._MARK)
    assert json.loads(out[len(portfolio._MARK):]) == {"status": "none",
                                                       "config": {"encoding": "sat"}}
