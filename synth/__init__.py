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
from synth.synthesis.disclosure import DisclosureResult, find_disclosure
from synth.synthesis.divulged import Result, find_divulged
from synth.synthesis.pairs import PairResult, find_pair
from synth.version import __version__
from synth.files import display as _display  # noqa: F401  (sets the notebook methods)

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
