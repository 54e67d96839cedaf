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

The modules ``synth.model.closure`` (plan closure) and ``synth.model.solves`` keep their
functions under their own names: ``synth.model.closure.closure(W, goal)``.
"""

from pathlib import Path

from synth.errors import FormulaError, InputError, SynthError, VerificationError
from synth.files.io import load_filter, load_pgraph, load_problem, pgraph_to_json, save_pgraph
from synth.inference.observers import CheckResult, check
from synth.model.ops import compare, inclusion_witness, product, sde, union
from synth.model.pgraph import ACT, OBS, Edge, Filter, PGraph
from synth.model.problem import Problem, Stipulation
from synth.synthesis.divulged import Result, find_divulged
from synth.synthesis.disclosure import DisclosureResult, find_disclosure
from synth.inference.verify import verify
from synth.version import __version__
from synth.files import display as _display  # noqa: F401  (sets the notebook methods)

#: The example problems shipped with the source tree (``examples/``).
EXAMPLES = Path(__file__).resolve().parent.parent / "examples"

__all__ = ["ACT", "OBS", "Edge", "Filter", "PGraph", "Problem", "Stipulation",
           "SynthError", "InputError", "FormulaError", "VerificationError",
           "load_pgraph", "load_filter", "load_problem", "save_pgraph", "pgraph_to_json",
           "sde", "union", "product", "compare", "inclusion_witness", "check", "CheckResult", "find_divulged", "Result", "verify", "EXAMPLES",
           "find_disclosure", "DisclosureResult"]
