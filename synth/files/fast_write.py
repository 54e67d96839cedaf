"""Writing an array-backed p-graph as MODEL §5 JSON text without building its edges.

:func:`pgraph_text` gives, for an :class:`~synth.model.arrays.ArrayPGraph`,
exactly the text :func:`synth.files.writing.save_pgraph` writes for it
(``json_text(pgraph_to_json(g))``, indent 1), from the arrays: the edges are
never made as :class:`~synth.model.pgraph.Edge` objects, and the text is
joined from pieces rather than by the json module's indenting encoder
(which runs in Python).

Functions
---------
pgraph_text, pgraph_pieces
"""

from __future__ import annotations

from json.encoder import encode_basestring
from typing import Iterator, Mapping

from synth.model.arrays import ArrayPGraph, EdgeGroups
from synth.model.json_form import vertex_names
from synth.model.pgraph import ACT, OBS

__all__ = ["pgraph_text", "pgraph_pieces"]


_PIECE = 4096           # items joined into one piece of text


def _block(items: list[str], pad: str, close: str, empty: str) -> str:
    """``items`` (already indented by ``pad``) as an indented JSON array or object body."""
    return "".join(_pieces(items, pad, close, empty))


def _pieces(items, pad: str, close: str, empty: str) -> Iterator[str]:
    """:func:`_block` as pieces of text, :data:`_PIECE` items at a time."""
    if not items:
        yield empty
        return
    yield empty[0] + "\n" + pad
    sep = ",\n" + pad
    for k in range(0, len(items), _PIECE):
        yield (sep if k else "") + sep.join(items[k:k + _PIECE])
    yield "\n" + close + empty[1]


class _Edges:
    """The edge texts of an array p-graph, made a piece at a time."""

    def __init__(self, groups: EdgeGroups, q: Mapping, vs, labels: list):
        self.groups, self.q, self.vs, self.labels = groups, q, vs, labels

    def __len__(self) -> int:
        return len(self.groups)

    def __getitem__(self, part: slice) -> list[str]:
        q, vs, labels = self.q, self.vs, self.labels
        out = []
        for u, v, xs in self.groups[part]:
            if len(xs) == 1:
                lab = labels[xs[0]]
            else:
                lab = "[\n    " + ",\n    ".join(labels[k] for k in xs) + "\n   ]"
            out.append(f"[\n   {q[vs[u]]},\n   {q[vs[v]]},\n   {lab}\n  ]")
        return out


def pgraph_text(g: ArrayPGraph) -> str | None:
    """The JSON text of ``g`` (as ``json_text(pgraph_to_json(g))``), or None when a name or
    label is not ASCII (then the general writer decides how to escape it)."""
    pieces = pgraph_pieces(g)
    return None if pieces is None else "".join(pieces)


def pgraph_pieces(g: ArrayPGraph) -> Iterator[str] | None:
    """:func:`pgraph_text` as pieces of text (so that a large graph is written without
    holding its whole text), or None when a name or label is not ASCII."""
    A = g.arrays
    names = vertex_names(g)
    q = {v: encode_basestring(n) for v, n in names.items()}
    labels = [encode_basestring(x) for x in A.labels]
    if not all(s.isascii() for s in q.values()) or not all(s.isascii() for s in labels):
        return None
    return _text(g, names, q, labels)


def _text(g: ArrayPGraph, names: Mapping, q: Mapping, labels: list) -> Iterator[str]:
    A = g.arrays
    vs = A.names
    kinds = (encode_basestring(OBS), encode_basestring(ACT))
    vertices = [f"{q[v]}: {kinds[a]}" for v, a in zip(vs, A.act.tolist())]
    initial = sorted(names[vs[i]] for i in A.initial.tolist())
    yield '{\n "vertices": '
    yield from _pieces(vertices, "  ", " ", "{}")
    del vertices
    yield ',\n "initial": ' + _block([encode_basestring(n) for n in initial], "  ", " ", "[]")
    yield ',\n "edges": '
    yield from _pieces(_Edges(A.edge_groups(), q, vs, labels), "  ", " ", "[]")
    if A.groups:
        groups = [f"{encode_basestring(name)}: "
                  + _block([encode_basestring(n) for n in sorted(names[vs[i]]
                                                                 for i in m.tolist())],
                           "   ", "  ", "[]")
                  for name, m in A.groups.items()]
        yield ',\n "groups": ' + _block(groups, "  ", " ", "{}")
    used = g.events
    for key, alphabet in (("actions", g.actions), ("observations", g.observations)):
        if alphabet - used:
            yield (f',\n "{key}": '
                   + _block([encode_basestring(x) for x in sorted(alphabet)], "  ", " ", "[]"))
    yield "\n}"
