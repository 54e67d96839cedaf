"""The one size search of find-divulged and find-pair (``synth.synthesis.search``)."""

from __future__ import annotations

import pytest

from synth.synthesis.search import Outcome, SizeAnswer, size_search


class Model:
    def __init__(self, N, log):
        self.N, self.open, self.log = N, True, log
        log.append(("build", N))

    def close(self):
        assert self.open, "closed twice"
        self.open = False
        self.log.append(("close", self.N))


def run(lo, hi, capacity, answers, grow=lambda c: 2 * c, keep=False):
    """``answers``: n → an Outcome, or a list of them (one per ask)."""
    log: list = []
    asked: list = []
    models: list = []

    def build(N):
        models.append(Model(N, log))
        return models[-1]

    def attempt(model, n):
        assert model.open and n <= model.N
        asked.append((model.N, n))
        a = answers.get(n, Outcome.NONE)
        if isinstance(a, list):
            a = a.pop(0) if len(a) > 1 else a[0]
        return a, (f"D{n}" if a is Outcome.FOUND else None)

    return size_search(lo, hi, capacity, build, attempt, grow, keep=keep), asked, log, models


def test_outcome_words_and_answers():
    assert [o.word for o in Outcome] == ["sat", "unsat", "unknown", "more slots"]
    assert [Outcome.of(x) for x in (True, False, None)] == [Outcome.FOUND, Outcome.NONE,
                                                            Outcome.UNKNOWN]
    assert [o.answer() for o in Outcome] == [True, False, None, None]


def test_found_is_the_first_size_with_an_answer():
    a, asked, log, models = run(1, 10, 1, {5: Outcome.FOUND})
    assert a == SizeAnswer(Outcome.FOUND, 5, "D5", None)
    assert asked == [(1, 1), (2, 2), (4, 3), (4, 4), (8, 5)]
    assert [m.N for m in models] == [1, 2, 4, 8] and not any(m.open for m in models)


def test_capacity_never_passes_hi():
    a, asked, _, models = run(1, 6, 1, {})
    assert a.outcome is Outcome.NONE and a.n == 6 and a.model is None
    assert [m.N for m in models] == [1, 2, 4, 6] and [n for _, n in asked] == [1, 2, 3, 4, 5, 6]
    assert not any(m.open for m in models)


def test_none_keeps_the_last_model_when_asked():
    a, _, _, models = run(2, 5, 2, {}, grow=lambda c: c + 2, keep=True)
    assert a.outcome is Outcome.NONE and a.n == 5 and a.model is models[-1]
    assert a.model.open and not any(m.open for m in models[:-1])
    assert [m.N for m in models] == [2, 4, 5]


def test_unknown_stops_at_its_size():
    a, asked, _, models = run(1, 9, 3, {2: Outcome.UNKNOWN}, keep=True)
    assert a == SizeAnswer(Outcome.UNKNOWN, 2, None, None)
    assert asked == [(3, 1), (3, 2)] and not models[0].open


def test_grow_rebuilds_at_the_same_capacity_and_asks_again():
    a, asked, log, models = run(1, 4, 2, {2: [Outcome.GROW, Outcome.GROW, Outcome.NONE],
                                          3: Outcome.FOUND})
    assert a.outcome is Outcome.FOUND and a.n == 3
    assert asked == [(2, 1), (2, 2), (2, 2), (2, 2), (4, 3)]
    assert [m.N for m in models] == [2, 2, 2, 4] and not any(m.open for m in models)
    assert log == [("build", 2), ("close", 2), ("build", 2), ("close", 2), ("build", 2),
                   ("close", 2), ("build", 4), ("close", 4)]


def test_an_attempt_that_raises_closes_its_model():
    models = []

    def build(N):
        models.append(Model(N, []))
        return models[-1]

    def attempt(model, n):
        raise RuntimeError("a bug")
    with pytest.raises(RuntimeError):
        size_search(1, 3, 1, build, attempt, lambda c: c + 1, keep=True)
    assert not models[0].open


def test_by_default_every_model_is_closed():
    models = []

    def build(N):
        models.append(Model(N, []))
        return models[-1]
    a = size_search(1, 2, 2, build, lambda m, n: (Outcome.NONE, None), lambda c: c)
    assert a == SizeAnswer(Outcome.NONE, 2, None, None) and not models[0].open
