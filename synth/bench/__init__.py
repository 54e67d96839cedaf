"""Scalable problem families, random problems and benchmark sweeps.

Modules
-------
families    seeded, scalable families (homes, grids, random, ...)
generators  random problems (the oracle tests' input)
runner      ``run_sweep``: each run in its own process, CSV/Markdown/plots, Dask
one_run     ``run_one``: one run in its own process (the child protocol, the row)
portfolio   ``find_divulged_portfolio``: configurations raced in processes or on Dask
"""
