"""``synth.status.Status``: an Enum whose values are the statuses' strings, so the JSON,
the equality with strings and the printed examples stay as they were."""

from __future__ import annotations

import json

import pytest

from synth.bench.families import home_problem
from synth.status import Status


def test_values_and_members():
    assert [s.value for s in Status] == ["found", "none", "unknown"]
    assert Status("found") is Status.FOUND and Status("none") is Status.NONE
    assert Status("unknown") is Status.UNKNOWN
    with pytest.raises(ValueError):
        Status("error")


@pytest.mark.parametrize("s", list(Status))
def test_a_status_is_its_string(s):
    assert s == s.value and s.value == s and isinstance(s, str)
    assert hash(s) == hash(s.value) and {s.value: 1}[s] == 1
    assert str(s) == s.value and f"{s}" == s.value and format(s, ">8") == f"{s.value:>8}"
    assert repr(s) == repr(s.value)
    assert json.dumps({"status": s}) == json.dumps({"status": s.value})


def test_results_hold_the_enum_and_serialise_as_before():
    from synth.synthesis.divulged import find_divulged
    from synth.synthesis.pairs import find_pair
    r = find_divulged(home_problem(2, 2))
    assert r.status is Status.FOUND and r.status == "found"
    assert r.to_json()["status"] == "found"
    assert json.loads(json.dumps(r.to_json()))["status"] == "found"
    assert repr((r.status, r.optimal)) == "('found', True)"
    p = find_pair(home_problem(2, 2), max_states=3)
    assert isinstance(p.status, Status) and p.to_json()["status"] == p.status.value


def test_results_built_from_strings_hold_the_enum():
    from synth.synthesis.divulged import Result
    kw = dict(states=None, optimal=False, divulged=None, within=None, encoding="sat",
              seconds=0.0, verified=False)
    assert Result(status="unknown", **kw).status is Status.UNKNOWN
    with pytest.raises(ValueError):
        Result(status="maybe", **kw)
