"""The synthesis problems of docs/MODEL.md §4: the search drivers.

Modules
-------
divulged  ``find_divulged``: a plan D to divulge for a given plan P (§4)
result    its answer, ``Result``
candidates  one bounded model's search for a D that passes (cuts, verification)
baseline  the solver-free exhaustive search over small D
"""

__all__ = ["DEFAULT_SOLVER", "ENCODINGS", "Result", "find_divulged"]


def __getattr__(name: str):
    """``synth.synthesis.find_divulged`` and the rest of ``__all__``, imported when first
    asked for, so that importing one module of the package (``synth.synthesis.result``
    for ``import synth``) does not import the search (~10 ms, ``benchmarks/startup.py``)."""
    if name not in __all__:
        raise AttributeError(f"module 'synth.synthesis' has no attribute {name!r}")
    from synth.synthesis.divulged import DEFAULT_SOLVER, ENCODINGS, Result, find_divulged
    globals().update(DEFAULT_SOLVER=DEFAULT_SOLVER, ENCODINGS=ENCODINGS, Result=Result,
                     find_divulged=find_divulged)
    return globals()[name]
