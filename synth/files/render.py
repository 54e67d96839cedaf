"""Pictures of p-graphs and filters (MODEL §6, ``synth render``).

:func:`to_dot` writes Graphviz DOT text in pure Python, drawn as in the seed
paper: ``act`` vertices are squares (``shape=box``), ``obs`` vertices
circles, a filter's untyped vertices ellipses; every initial vertex gets an
incoming arrow from an invisible point; an edge is labelled with its label
set, sorted and joined by ``", "``.  :func:`render` writes ``.dot`` itself
and pipes the text through Graphviz's ``dot`` for ``.svg`` and ``.png``.

Vertex names are those :mod:`synth.files.io` writes to files, so a picture and a
file agree; DOT node ids are synthetic (``n0``, ``n1``, ...) and names only
appear, escaped, in labels, so any name is safe.

>>> from synth.model.pgraph import PGraph, ACT, OBS
>>> g = PGraph.build({"a": ACT, "o": OBS}, ["a"], [("a", "o", ["go", "stay"]), ("o", "a", "ok")])
>>> print(to_dot(g))                                  # doctest: +NORMALIZE_WHITESPACE
digraph "p-graph" {
  rankdir=LR;
  node [fontname="Helvetica", fontsize=11, width=0.4, height=0.4, margin=0.06];
  edge [fontname="Helvetica", fontsize=10];
  n0 [label="a", shape=box];
  n1 [label="o", shape=circle];
  init0 [shape=point, style=invis, width=0, height=0, label=""];
  init0 -> n0;
  n0 -> n1 [label="go, stay"];
  n1 -> n0 [label="ok"];
}
"""

from __future__ import annotations

import shutil
from pathlib import Path
from typing import Iterable, Mapping, Union

from synth.errors import InputError
from synth.model.json_form import vertex_names
from synth.model.pgraph import ACT, OBS, Filter, PGraph

__all__ = ["to_dot", "to_svg", "render", "dot_quote", "FORMATS", "HIGHLIGHT"]

FORMATS = (".svg", ".png", ".dot")
HIGHLIGHT = "#ffd27f"
_SHAPES = {ACT: "box", OBS: "circle"}
_NO_DOT = ("Graphviz's 'dot' is not installed; install it (Debian: apt-get install graphviz) "
           "or write .dot")


def dot_quote(text: str) -> str:
    """``text`` as a DOT double-quoted string, shown literally in a label.

    >>> print(dot_quote('say "hi"\\\\now'))
    "say \\"hi\\"\\\\now"
    """
    out = (str(text).replace("\\", "\\\\").replace('"', '\\"')
           .replace("\r\n", "\n").replace("\r", "\n").replace("\n", "\\n"))
    return f'"{out}"'


def _order(vs: Iterable, names: dict) -> list:
    return sorted(vs, key=lambda v: names[v])


def _fill(shape: str, colours) -> str:
    """The DOT attributes filling a vertex of ``shape`` with ``colours``.

    One colour fills it; several split it into stripes (a box) or wedges
    (a circle or an ellipse), one per colour, in the order given.

    >>> _fill("box", "red")
    'style=filled, fillcolor="red"'
    >>> _fill("circle", ("red", "blue"))
    'style=wedged, fillcolor="red:blue"'
    """
    colours = (colours,) if isinstance(colours, str) else tuple(colours)
    if len(colours) == 1:
        return f"style=filled, fillcolor={dot_quote(colours[0])}"
    style = "striped" if shape == "box" else "wedged"
    return f"style={style}, fillcolor={dot_quote(':'.join(colours))}"


def to_dot(G: Union[PGraph, Filter], *, title: str | None = None,
           highlight: Iterable | Mapping | None = None) -> str:
    """Graphviz DOT text for the p-graph or filter ``G``.

    ``title`` is drawn above the graph.  ``highlight`` fills vertices: an
    iterable of vertices fills each with ``HIGHLIGHT``; a mapping from
    vertices to a colour, or to a non-empty sequence of colours (Graphviz
    colour names or ``#rrggbb``), fills each with its colours, split into
    stripes or wedges when there are several.  The output depends only on
    the arguments (vertices in ``G``'s order, edges in ``G``'s order), so it
    repeats.

    >>> from synth.model.pgraph import PGraph, ACT, OBS
    >>> g = PGraph.build({"a": ACT, "o": OBS}, ["a"], [("a", "o", "go")])
    >>> [l for l in to_dot(g, highlight={"a": ["red", "blue"]}).splitlines() if "fill" in l]
    ['  n0 [label="a", shape=box, style=striped, fillcolor="red:blue"];']
    """
    names = vertex_names(G)
    ids = {v: f"n{i}" for i, v in enumerate(G.vertices)}
    if isinstance(highlight, Mapping):
        marked = {v: c for v, c in highlight.items() if c}
    else:
        marked = dict.fromkeys(highlight or (), HIGHLIGHT)
    typed = isinstance(G, PGraph)
    lines = [f"digraph {dot_quote(title or ('p-graph' if typed else 'filter'))} {{",
             "  rankdir=LR;",
             '  node [fontname="Helvetica", fontsize=11, width=0.4, height=0.4, margin=0.06];',
             '  edge [fontname="Helvetica", fontsize=10];']
    if title:
        lines.append(f"  labelloc=t; label={dot_quote(title)};")
    for v in G.vertices:
        shape = _SHAPES.get(G.types[v], "ellipse") if typed else "ellipse"
        attrs = [f"label={dot_quote(names[v])}", f"shape={shape}"]
        if v in marked:
            attrs.append(_fill(shape, marked[v]))
        lines.append(f"  {ids[v]} [{', '.join(attrs)}];")
    for k, v in enumerate(_order(G.initial, names)):
        lines.append(f'  init{k} [shape=point, style=invis, width=0, height=0, label=""];')
        lines.append(f"  init{k} -> {ids[v]};")
    for e in G.edges:
        label = ", ".join(sorted(e.labels))
        lines.append(f"  {ids[e.source]} -> {ids[e.target]} [label={dot_quote(label)}];")
    lines.append("}")
    return "\n".join(lines) + "\n"


def _run_dot(text: str, fmt: str, where: str) -> bytes:
    """Graphviz's ``dot -T<fmt>`` output for the DOT ``text``; errors name ``where``."""
    import subprocess   # here, not at the top: ~2.5 ms of `import synth` (benchmarks/startup.py)
    dot = shutil.which("dot")
    if dot is None:
        raise InputError(_NO_DOT, key="output", value=where)
    try:
        done = subprocess.run([dot, f"-T{fmt}"], input=text.encode("utf-8"),
                              capture_output=True, timeout=120)
    except (OSError, subprocess.SubprocessError) as err:
        raise InputError(f"running Graphviz's 'dot' failed: {err}", file=where) from None
    if done.returncode != 0:
        message = done.stderr.decode("utf-8", "replace").strip() or f"exit code {done.returncode}"
        raise InputError(f"Graphviz's 'dot' failed: {message}", file=where)
    return done.stdout


def to_svg(G: Union[PGraph, Filter], *, title: str | None = None,
           highlight: Iterable | Mapping | None = None) -> str | None:
    """The SVG text of :func:`to_dot`'s picture, or None without Graphviz's ``dot``.

    Raises :class:`InputError` when ``dot`` is there but fails.
    """
    if shutil.which("dot") is None:
        return None
    text = to_dot(G, title=title, highlight=highlight)
    return _run_dot(text, "svg", "SVG picture").decode("utf-8")


def render(G: Union[PGraph, Filter], path, *, title: str | None = None,
           highlight: Iterable | Mapping | None = None) -> Path:
    """Write a picture of ``G`` to ``path``; the suffix picks the format.

    ``.dot`` writes :func:`to_dot`'s text; ``.svg`` and ``.png`` run Graphviz's
    ``dot``.  Raises :class:`InputError` for an unknown suffix, a missing
    ``dot``, a failing ``dot`` or a file that cannot be written.
    """
    path = Path(path)
    fmt = path.suffix.lower()
    if fmt not in FORMATS:
        raise InputError("unknown picture format; the output must end in .svg, .png or .dot",
                         key="output", value=str(path))
    text = to_dot(G, title=title, highlight=highlight)
    data = text.encode("utf-8") if fmt == ".dot" else _run_dot(text, fmt[1:], str(path))
    try:
        path.write_bytes(data)
    except OSError as err:
        raise InputError(f"cannot write the picture: {err.strerror or err}",
                         file=str(path)) from None
    return path
