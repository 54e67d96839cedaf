"""The formal model: p-graphs and their operations, plans and the plan closure,
stipulation formulas, and the synthesis problem (docs/MODEL.md §1–§3, §5).

Modules
-------
pgraph   p-graphs and filters (§1)
ops      SDE, union, product, images, trim (§1)
primitives  what the operations share: V0's order, BFS words, graph constructors (§1)
inclusion  language inclusion and comparison (§1)
minimise  minimisation (§1)
closure  the plan closure P* and its policy π (§2)
solves   does a plan solve a planning problem? (§2)
formula  stipulation formulas, parsed and evaluated (§3)
grammar  the parser of stipulations and its error messages (§3)
problem  the synthesis problem (§4, §5)
json_form  the JSON form of graphs and problems, as written (§5)
"""
