"""Writing an array-backed p-graph as MODEL §5 JSON text without building its edges.

:func:`pgraph_text` gives, for an :class:`~synth.model.arrays.ArrayPGraph`,
exactly the text :func:`synth.files.writing.save_pgraph` writes for it
(``json_text(pgraph_to_json(g))``, indent 1), from the arrays: the edges are
never made as :class:`~synth.model.pgraph.Edge` objects, and the text is
joined from pieces rather than by the json module's indenting encoder
(which runs in Python).

Functions
---------
pgraph_text
"""

from __future__ import annotations

from json.encoder import encode_basestring

from synth.model.arrays import ArrayPGraph
from synth.model.json_form import vertex_names
from synth.model.pgraph import ACT, OBS

__all__ = ["pgraph_text"]


def _block(items: list[str], pad: str, close: str, empty: str) -> str:
    """``items`` (already indented by ``pad``) as an indented JSON array or object body."""
    if not items:
        return empty
    return empty[0] + "\n" + pad + (",\n" + pad).join(items) + "\n" + close + empty[1]


def pgraph_text(g: ArrayPGraph) -> str | None:
    """The JSON text of ``g`` (as ``json_text(pgraph_to_json(g))``), or None when a name or
    label is not ASCII (then the general writer decides how to escape it)."""
    A = g.arrays
    names = vertex_names(g)
    q = {v: encode_basestring(n) for v, n in names.items()}
    labels = [encode_basestring(x) for x in A.labels]
    if not all(s.isascii() for s in q.values()) or not all(s.isascii() for s in labels):
        return None
    vs = A.names
    kinds = (encode_basestring(OBS), encode_basestring(ACT))
    vertices = [f"{q[v]}: {kinds[a]}" for v, a in zip(vs, A.act.tolist())]
    initial = sorted(names[vs[i]] for i in A.initial.tolist())
    edges = []
    for u, v, xs in A.edge_groups():
        if len(xs) == 1:
            lab = labels[xs[0]]
        else:
            lab = "[\n    " + ",\n    ".join(labels[k] for k in xs) + "\n   ]"
        edges.append(f"[\n   {q[vs[u]]},\n   {q[vs[v]]},\n   {lab}\n  ]")
    parts = [f'"vertices": {_block(vertices, "  ", " ", "{}")}',
             f'"initial": {_block([encode_basestring(n) for n in initial], "  ", " ", "[]")}',
             f'"edges": {_block(edges, "  ", " ", "[]")}']
    if A.groups:
        groups = [f"{encode_basestring(name)}: "
                  + _block([encode_basestring(n) for n in sorted(names[vs[i]]
                                                                 for i in m.tolist())],
                           "   ", "  ", "[]")
                  for name, m in A.groups.items()]
        parts.append(f'"groups": {_block(groups, "  ", " ", "{}")}')
    used = g.events
    for key, alphabet in (("actions", g.actions), ("observations", g.observations)):
        if alphabet - used:
            parts.append(f'"{key}": '
                         + _block([encode_basestring(x) for x in sorted(alphabet)], "  ", " ",
                                  "[]"))
    return _block(parts, " ", "", "{}")
