"""The encodings of the synthesis problem (MODEL §4), one module each.

- :mod:`synth.encodings.instance`: the fixed automata every encoding reads;
- :mod:`synth.encodings.sat`: CNF for python-sat (``encodings/sat.md``);
- :mod:`synth.encodings.cpsat`: OR-Tools CP-SAT (``encodings/cpsat.md``).
"""
