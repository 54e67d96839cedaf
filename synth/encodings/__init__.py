"""The encodings of the synthesis problem (MODEL §4), one module each.

- :mod:`synth.encodings.instance`: the fixed automata every encoding reads;
- :mod:`synth.encodings.sat`: CNF for python-sat (``encodings/sat.md``);
- :mod:`synth.encodings.cpsat`: OR-Tools CP-SAT (``encodings/cpsat.md``).

:data:`DEFAULT_SOLVER` lives here, so that naming it imports no solver.
"""

#: The python-sat solver of the sat encoding when none is named: Glucose 4.1, chosen
#: by benchmarks/scale.py over CaDiCaL 1.9.5 and MiniSat 2.2 (benchmarks/RESULTS.md).
DEFAULT_SOLVER = "glucose4"
