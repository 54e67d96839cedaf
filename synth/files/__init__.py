"""Reading and writing: the JSON files of docs/MODEL.md §5 and pictures.

Modules
-------
io      load and save p-graphs, filters and problems, with full validation (§5)
checker the located checks of one JSON document (§5)
writing JSON text, atomic saves, the shipped examples (§5)
render  DOT, SVG and PNG pictures of p-graphs and filters
display HTML and SVG for notebooks and the report (sets the notebook methods)
report  the HTML report
pddl    PDDL import: a FOND domain and problem as a problem directory (§1–§2)
"""
