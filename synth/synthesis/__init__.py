"""The synthesis problems of docs/MODEL.md §4: the search drivers.

Modules
-------
divulged  ``find_divulged``: a plan D to divulge for a given plan P (§4)
result    its answer, ``Result``
candidates  one bounded model's search for a D that passes (cuts, verification)
baseline  the solver-free exhaustive search over small D
"""

from synth.synthesis.divulged import DEFAULT_SOLVER, ENCODINGS, Result, find_divulged

__all__ = ["DEFAULT_SOLVER", "ENCODINGS", "Result", "find_divulged"]
