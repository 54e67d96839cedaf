"""``synth.inference.verify.verify`` (MODEL §4): its witnesses and its flags."""

from __future__ import annotations

from synth.files.io import load_problem
from synth.inference.verify import verify

from .conftest import WHEELCHAIR


def test_violations_carry_executions_with_allow_equal():
    problem = load_problem(WHEELCHAIR / "problem.json")
    v = verify(problem, problem.plan, allow_equal=True)
    assert v.failures == ("stipulations",)
    assert v.check.violations and all(x.executions for x in v.check.violations)


def test_no_witnesses_means_no_executions():
    problem = load_problem(WHEELCHAIR / "problem-quiet-yard.json")
    v = verify(problem, problem.world, witnesses=False)     # strict holds: a witness exists
    assert "stipulations" in v.failures and "strict" in v.witnesses
    assert v.check.violations and not any(x.executions for x in v.check.violations)
    assert v.check.outside_execution is None


def test_witnesses_name_each_condition():
    problem = load_problem(WHEELCHAIR / "problem.json")
    v = verify(problem, problem.world, plausible=True)
    assert set(v.witnesses) == {"strict", "plausible"}
    assert problem.world.types and v.witnesses["strict"]      # an execution beyond P
    w = verify(problem, problem.plan)
    assert "strict" in w.failures and "strict" not in w.witnesses
