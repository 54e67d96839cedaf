"""synth: which plan should a robot divulge so that an observer's inferences obey
privacy stipulations?  See SPEC §1–§4 and the seed paper (Zhang, Shell, O'Kane,
"What does my knowing your plans tell me?").
"""

from .errors import FormulaError, InputError, SynthError, VerificationError
from .pgraph import ACT, OBS, Edge, Filter, PGraph

__all__ = ["ACT", "OBS", "Edge", "Filter", "PGraph", "SynthError", "InputError",
           "FormulaError", "VerificationError"]
__version__ = "0.1.0"
