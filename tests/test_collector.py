"""The collector's thresholds during find_divulged (synth.synthesis.collector)."""

import gc

import pytest

from synth.bench.families import grid_problem
from synth.synthesis.collector import LARGE_HEAP_THRESHOLDS, rare_collections
from synth.synthesis.divulged import find_divulged


@pytest.fixture
def default_thresholds():
    before = gc.get_threshold()
    gc.set_threshold(700, 10, 10)
    yield
    gc.set_threshold(*before)


def test_search_raises_thresholds_and_restores_them(default_thresholds):
    seen = []
    find_divulged(grid_problem(3, 3, seed=1), progress=lambda _m: seen.append(
        gc.get_threshold()))
    assert seen and all(t == LARGE_HEAP_THRESHOLDS for t in seen)
    assert gc.get_threshold() == (700, 10, 10)


def test_higher_thresholds_are_kept_and_restored_after_an_error(default_thresholds):
    gc.set_threshold(500_000, 5, 50)
    with pytest.raises(RuntimeError):
        with rare_collections():
            assert gc.get_threshold() == (500_000, 30, 50)
            raise RuntimeError("inside")
    assert gc.get_threshold() == (500_000, 5, 50)
