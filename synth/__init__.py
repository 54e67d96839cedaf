"""synth: which plan should a robot divulge so that an observer's inferences obey
privacy stipulations?  See MODEL §1–§4 and the seed paper (Zhang, Shell, O'Kane,
"What does my knowing your plans tell me?").

The library in one screen:

>>> import synth
>>> problem = synth.load_problem(synth.EXAMPLES / "wheelchair" / "problem-quiet-yard.json")
>>> synth.check(problem, problem.plan).ok          # D = P: the guest's room leaks
False
>>> result = synth.find_divulged(problem)
>>> result.status, result.states, result.optimal, result.verified
('found', 2, True, True)

``__all__`` is the whole face (docs/ARCHITECTURE.md lists the same names); the
operations of §1, the plan closure and the rest keep their modules:
``synth.model.closure.closure(W, goal)``, ``synth.model.ops.sde(G)``.
"""

from synth.errors import FormulaError, InputError, SynthError, Timeout, VerificationError
from synth.files.io import (EXAMPLES, load_filter, load_pgraph, load_problem, pgraph_to_json,
                            problem_to_json, save_json, save_pgraph)
from synth.inference.observers import CheckResult, check
from synth.inference.verify import Verification, verify
from synth.model.pgraph import ACT, OBS, Edge, Filter, PGraph
from synth.model.problem import Problem, Stipulation
from synth.synthesis.result import Result
from synth.version import __version__
from synth.files import display as _display  # noqa: F401  (sets the notebook methods)

#: The searches, each imported when first asked for (``synth.find_pair``, ``from synth
#: import find_pair``): they and their engine (the options, the registry, the instance,
#: the policy optimisers) cost ~10 ms more than the rest of ``import synth`` (``python
#: benchmarks/startup.py``: "import synth" against "first search").
_SEARCHES = {"find_divulged": "divulged", "find_pair": "pairs", "PairResult": "pairs",
             "find_disclosure": "disclosure", "DisclosureResult": "disclosure"}


def __getattr__(name: str):
    module = _SEARCHES.get(name)
    if module == "divulged":
        from synth.synthesis.divulged import find_divulged
        globals().update(find_divulged=find_divulged)
    elif module == "pairs":
        from synth.synthesis.pairs import PairResult, find_pair
        globals().update(find_pair=find_pair, PairResult=PairResult)
    elif module == "disclosure":
        from synth.synthesis.disclosure import DisclosureResult, find_disclosure
        globals().update(find_disclosure=find_disclosure, DisclosureResult=DisclosureResult)
    else:
        raise AttributeError(f"module 'synth' has no attribute {name!r}")
    return globals()[name]


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_SEARCHES))


__all__ = [
    # the jobs (MODEL §3, §4)
    "find_divulged", "find_pair", "find_disclosure", "check", "verify",
    # files (MODEL §5)
    "load_problem", "load_pgraph", "load_filter", "save_pgraph", "save_json",
    "problem_to_json", "pgraph_to_json", "EXAMPLES",
    # the model (MODEL §1, §4)
    "PGraph", "Filter", "Edge", "ACT", "OBS", "Problem", "Stipulation",
    # results
    "Result", "PairResult", "DisclosureResult", "CheckResult", "Verification",
    # errors
    "SynthError", "InputError", "FormulaError", "VerificationError", "Timeout",
]
