"""HTML and SVG for p-graphs, check results and synthesis results (MODEL §1, §3, §4).

Two kinds of functions.  *Fragments* (``graph_fragment``,
``estimates_fragment``, ``violations_fragment``, ``check_fragment``,
``result_fragment``) are HTML without style, built from the classes of
:data:`CSS`; :mod:`synth.files.report` puts them into a page.  The
*notebook* functions (``pgraph_html``, ``check_html``, ``result_html``)
wrap a fragment with :data:`CSS` in a ``<div class="synth">``: they are the
``_repr_html_`` methods of :class:`~synth.model.pgraph.PGraph`,
:class:`~synth.inference.observers.CheckResult` and
:class:`~synth.synthesis.result.Result`, and :func:`graph_svg` is
``_repr_svg_`` of p-graphs and filters.  This module sets those methods when
it is imported (``import synth`` imports it), so that the model and the
results know nothing of HTML.

Every name, label, stream and stipulation is HTML-escaped; pictures are
Graphviz's SVG (:func:`synth.files.render.to_svg`), inlined by
:func:`inline_svg`.  Without Graphviz there is no picture and the fragment
says so; the tables are always there.

>>> from synth.model.pgraph import PGraph, ACT, OBS
>>> g = PGraph.build({"<a>": ACT, "o": OBS}, ["<a>"], [("<a>", "o", "go")])
>>> page = graph_fragment(g, picture=False)
>>> "&lt;a&gt;" in page and "<a>" not in page
True
"""

from __future__ import annotations

import re
from typing import Iterable, Mapping, Sequence

from synth.files.render import to_svg
from synth.inference.observers import CheckResult
from synth.model.json_form import vertex_names
from synth.model.pgraph import Filter, PGraph
from synth.synthesis.result import Result

__all__ = ["CSS", "PALETTE", "MAX_ROWS", "MAX_PICTURE", "graph_svg", "inline_svg",
           "graph_fragment", "estimates_fragment", "violations_fragment", "check_fragment",
           "result_fragment", "verdict_fragment", "stipulation_colours", "pgraph_html",
           "check_html", "result_html", "word", "esc", "code", "set_text"]

MAX_ROWS = 200        # table rows shown in a notebook before "… and k more"
MAX_PICTURE = 400     # vertices above which a graph is not drawn
PALETTE = ("#fbb4ae", "#b3cde3", "#ccebc5", "#decbe4", "#fed9a6", "#ffffb3", "#e5d8bd",
           "#fddaec")  # ColorBrewer Pastel1: one colour per violated stipulation, then again

CSS = """\
.synth { font-family: system-ui, -apple-system, "Segoe UI", Helvetica, Arial, sans-serif;
  line-height: 1.4; color: #1d1d1f; }
.synth table { border-collapse: collapse; margin: 0.4em 0 1em 0; }
.synth th, .synth td { border: 1px solid #d0d0d7; padding: 0.2em 0.55em; text-align: left;
  vertical-align: top; }
.synth th { background: #f3f3f6; font-weight: 600; }
.synth td.num { text-align: right; font-variant-numeric: tabular-nums; }
.synth code { font-family: ui-monospace, "SFMono-Regular", Menlo, Consolas, monospace;
  font-size: 0.92em; }
.synth .swatch { display: inline-block; width: 0.9em; height: 0.9em; margin-right: 0.35em;
  border: 1px solid #777; vertical-align: -0.1em; }
.synth tr.violated td { background: #fff4f2; }
.synth .verdict { font-weight: 700; padding: 0.25em 0.6em; border-radius: 0.3em;
  display: inline-block; }
.synth .ok, .synth .found { background: #e3f6e5; color: #145a1e; }
.synth .bad, .synth .none { background: #fde4e1; color: #8a1c12; }
.synth .unknown { background: #fff3cd; color: #6b4e00; }
.synth .note { color: #555; font-style: italic; }
.synth figure { margin: 0.6em 0 1.2em 0; }
.synth figure svg { max-width: 100%; height: auto; }
.synth figcaption { font-size: 0.92em; color: #333; }
"""


def esc(x) -> str:
    """``str(x)`` escaped for HTML text and attribute values.

    >>> esc('<b>&"x')
    '&lt;b&gt;&amp;&quot;x'
    """
    import html     # here, not at the top: ~1.1 ms of `import synth` (benchmarks/startup.py)
    return html.escape(str(x), quote=True)


def word(w: Iterable | None) -> str:
    """A stream or execution as text: events joined by spaces, ``ε`` when empty.

    >>> word(("act", "empty")), word(()), word(None)
    ('act empty', 'ε', '—')
    """
    if w is None:
        return "—"
    w = [str(x) for x in w]
    return " ".join(w) if w else "ε"


def set_text(items: Iterable) -> str:
    """A set of vertices as text, members sorted.

    >>> set_text({"b", "a"})
    '{a, b}'
    """
    return "{" + ", ".join(sorted(str(x) for x in items)) + "}"


def code(text) -> str:
    """``text`` escaped in a ``<code>`` element.

    >>> code("a<b")
    '<code>a&lt;b</code>'
    """
    return f"<code>{esc(text)}</code>"


def _yes(flag) -> str:
    return {True: "yes", False: "no", None: "—"}.get(flag, esc(flag))


def _swatch(colour: str) -> str:
    return f'<span class="swatch" style="background:{esc(colour)}"></span>'


def _table(headers: Sequence[str], rows: Sequence[Sequence[str]], *, cls: str = "",
           max_rows: int | None = None, row_classes: Sequence[str] | None = None) -> str:
    """A table; cells are HTML already.  Past ``max_rows`` rows, a last row counts the rest."""
    shown = rows if max_rows is None else rows[:max_rows]
    head = "".join(f"<th>{esc(h)}</th>" for h in headers)
    body = []
    for i, row in enumerate(shown):
        rc = row_classes[i] if row_classes else ""
        attr = f' class="{esc(rc)}"' if rc else ""
        body.append(f"<tr{attr}>" + "".join(_cell(c) for c in row) + "</tr>")
    if len(rows) > len(shown):
        body.append(f'<tr><td class="note" colspan="{len(headers)}">… and '
                    f"{len(rows) - len(shown)} more</td></tr>")
    attr = f' class="{esc(cls)}"' if cls else ""
    return (f"<table{attr}><thead><tr>{head}</tr></thead><tbody>" + "".join(body)
            + "</tbody></table>")


def _cell(c) -> str:
    if isinstance(c, tuple):            # (html, css class)
        return f'<td class="{esc(c[1])}">{c[0]}</td>'
    return f"<td>{c}</td>"


# --------------------------------------------------------------------------- graphs

_ID = re.compile(r'\bid="([^"]*)"')
_REF = re.compile(r'(url\(#|href="#)')


def inline_svg(svg: str, prefix: str | None = None) -> str:
    """Graphviz's SVG document as an element to put inside HTML.

    Drops what precedes ``<svg`` (XML declaration, doctype) and every
    comment, and puts ``prefix`` (default: a digest of the text) before every
    ``id`` and reference, so that several pictures on one page never share
    an id.

    >>> inline_svg('<?xml version="1.0"?><svg><!-- a\\n b --> <g id="node1"/></svg>', "w")
    '<svg><g id="w-node1"/></svg>'
    """
    if prefix is None:
        import hashlib  # here, not at the top: ~2.7 ms of `import synth` (benchmarks/startup.py)
        prefix = "g" + hashlib.sha1(svg.encode("utf-8")).hexdigest()[:10]
    body = svg[max(svg.find("<svg"), 0):]
    body = re.sub(r"<!--.*?-->\s*", "", body, flags=re.S)
    body = _ID.sub(lambda m: f'id="{prefix}-{m.group(1)}"', body)
    body = _REF.sub(lambda m: f"{m.group(1)}{prefix}-", body)
    return body.strip()


def graph_svg(G: PGraph | Filter, *, highlight: Iterable | Mapping | None = None,
              max_vertices: int = MAX_PICTURE) -> str | None:
    """The picture of ``G`` as inline SVG (:func:`inline_svg`).

    Returns None without Graphviz's ``dot`` or when ``G`` has more than
    ``max_vertices`` vertices (Jupyter then shows no SVG).  ``highlight`` is
    that of :func:`synth.files.render.to_dot`.
    """
    if len(G.vertices) > max_vertices:
        return None
    svg = to_svg(G, highlight=highlight)
    return None if svg is None else inline_svg(svg)


def _picture_note(G, max_vertices: int) -> str:
    if len(G.vertices) > max_vertices:
        why = (f"{len(G.vertices)} vertices are too many to draw (at most {max_vertices}); "
               "the tables list them")
    else:
        why = ("Graphviz's dot is not installed (Debian: apt-get install graphviz), so there "
               "is no picture; the tables list the graph")
    return f'<p class="note picture-missing">{esc(why)}.</p>'


def graph_fragment(G: PGraph | Filter, *, highlight: Iterable | Mapping | None = None,
                   caption: str = "", picture: bool = True, max_rows: int | None = None,
                   max_vertices: int = MAX_PICTURE) -> str:
    """A figure with the picture of ``G`` (or a note why there is none), then its tables.

    The tables (vertices: name, type, initial, groups; edges: from, labels,
    to) are in a ``<details>`` element, open when there is no picture.

    Parameters
    ----------
    G : PGraph or Filter
    highlight
        As in :func:`synth.files.render.to_dot`.
    caption : str
        HTML (escaped already) put under the picture.
    picture : bool
        Draw the picture (else only the tables).
    max_rows : int, optional
        Rows per table before "… and k more" (default: all).
    max_vertices : int
        Larger graphs are not drawn.
    """
    parts, drawn = [], False
    if picture:
        svg = graph_svg(G, highlight=highlight, max_vertices=max_vertices)
        drawn = svg is not None
        figure = svg if drawn else _picture_note(G, max_vertices)
        cap = f"<figcaption>{caption}</figcaption>" if caption else ""
        parts.append(f'<figure class="graph">{figure}{cap}</figure>')
    summary = f"{len(G.vertices)} vertices, {len(G.edges)} edges"
    parts.append(f'<details class="graph-tables"{"" if drawn else " open"}>'
                 f"<summary>{summary}</summary>{_graph_tables(G, max_rows)}</details>")
    return "\n".join(parts)


def _graph_tables(G: PGraph | Filter, max_rows: int | None) -> str:
    names = vertex_names(G)
    typed = isinstance(G, PGraph)
    groups: dict = {}
    for g, members in (G.groups.items() if typed else ()):
        for v in members:
            groups.setdefault(v, []).append(g)
    headers = ["vertex", "type", "initial", "groups"] if typed else ["vertex", "initial"]
    rows = []
    for v in G.vertices:
        row = [code(names[v])]
        if typed:
            row.append(esc(G.types[v]))
        row.append("yes" if v in G.initial else "")
        if typed:
            row.append(esc(", ".join(sorted(groups.get(v, ())))))
        rows.append(row)
    edges = [[code(names[e.source]), code(", ".join(sorted(e.labels))), code(names[e.target])]
             for e in G.edges]
    return (_table(headers, rows, cls="vertices", max_rows=max_rows)
            + _table(["from", "labels", "to"], edges, cls="edges", max_rows=max_rows))


# --------------------------------------------------------------------------- check results

def stipulation_colours(texts: Iterable[str]) -> dict[str, str]:
    """One :data:`PALETTE` colour per distinct stipulation text, in order (cycling).

    >>> stipulation_colours(["a", "b", "a"])
    {'a': '#fbb4ae', 'b': '#b3cde3'}
    """
    colours: dict[str, str] = {}
    for t in texts:
        if t not in colours:
            colours[t] = PALETTE[len(colours) % len(PALETTE)]
    return colours


def _colours_of(result, colours: Mapping[str, str] | None) -> Mapping[str, str]:
    if colours is not None:
        return colours
    return stipulation_colours(v.stipulation.text for v in result.violations)


def _state_text(result, state) -> str:
    parts = []
    for v in state:
        d = result._describe(v)
        parts.append("(" + ", ".join(map(str, d)) + ")" if isinstance(d, list) else str(d))
    return "{" + ", ".join(sorted(parts)) + "}"


def verdict_fragment(result) -> str:
    """``holds`` or ``violated: k violation(s)``, with the observer and scope."""
    if result.ok:
        verdict = '<span class="verdict ok">holds</span> every stipulation holds on every ' \
                  'checked estimate'
    else:
        verdict = (f'<span class="verdict bad">violated</span> {len(result.violations)} '
                   f"violation(s)")
    return (f'<span class="check-verdict">{verdict} <span class="note">(observer '
            f"{esc(result.observer)}, scope {esc(result.scope)}, "
            f"{len(result.observer_states)} observer states)</span></span>")


def estimates_fragment(result, *, colours: Mapping[str, str] | None = None,
                       max_rows: int | None = None) -> str:
    """The table of observer states: shortest stream, state, estimate, checked, violated.

    A row whose estimate violates stipulations has class ``violated`` and a
    swatch of each one's colour (``colours``: stipulation text → colour for
    every violated stipulation, default :func:`stipulation_colours` in the
    order of the violations).
    """
    colours = _colours_of(result, colours)
    broken: dict = {}
    for v in result.violations:
        broken.setdefault(v.state, []).append(v.stipulation.text)
    rows, classes = [], []
    for i, o in enumerate(result.observer_states):
        texts = list(dict.fromkeys(broken.get(o.state, ())))
        cell = "<br>".join(_swatch(colours[t]) + esc(t) for t in texts)
        rows.append([(str(i), "num"), code(word(o.stream)), code(_state_text(result, o.state)),
                     code(set_text(o.estimate)), _yes(o.checked), cell])
        classes.append("violated" if texts else "")
    return _table(["#", "stream (shortest)", "observer state", "estimate", "checked",
                   "violates"], rows, cls="estimates", max_rows=max_rows, row_classes=classes)


def violations_fragment(result, *, colours: Mapping[str, str] | None = None,
                        max_rows: int | None = None) -> str:
    """The violations: stipulation, shortest checked stream, estimate, executions behind it.

    Also says when some executions leave the observer's filter (outside the
    model), with the shortest such stream.
    """
    colours = _colours_of(result, colours)
    parts = []
    if result.violations:
        rows = [[_swatch(colours[v.stipulation.text]) + esc(v.stipulation.text),
                 code(word(v.stream)), code(set_text(v.estimate)),
                 "<br>".join(code(word(x)) for x in v.executions) or "—"]
                for v in result.violations]
        parts.append(_table(["stipulation", "stream", "estimate", "executions behind the stream"],
                            rows, cls="violations", max_rows=max_rows))
    else:
        parts.append('<p class="note">No violations.</p>')
    if result.outside is not None:
        ex = "" if result.outside_execution is None else \
            f" (execution {code(word(result.outside_execution))})"
        parts.append(f'<p class="note outside">Some executions leave the observer\'s filter '
                     f"(outside the model, they impose nothing), e.g. the stream "
                     f"{code(word(result.outside))}{ex}.</p>")
    return "\n".join(parts)


def check_fragment(result, *, colours: Mapping[str, str] | None = None,
                   max_rows: int | None = None) -> str:
    """Verdict, estimates and violations of a :class:`CheckResult` (MODEL §3)."""
    return "\n".join([f"<p>{verdict_fragment(result)}</p>", "<h3>Estimates</h3>",
                      estimates_fragment(result, colours=colours, max_rows=max_rows),
                      "<h3>Violations</h3>",
                      violations_fragment(result, colours=colours, max_rows=max_rows)])


# --------------------------------------------------------------------------- synthesis results

def result_fragment(result, *, max_rows: int | None = None, picture: bool = True,
                    max_vertices: int = MAX_PICTURE) -> str:
    """The answer of find-divulged (MODEL §4, §6): status, the numbers, D, the search steps.

    ``certified`` is shown when the search was asked for certified answers.
    """
    status = str(result.status)
    fields = [("status", f'<span class="verdict {esc(status)}">{esc(status)}</span>'),
              ("states", esc(_dash(result.states))), ("optimal", _yes(result.optimal)),
              ("within", esc(_dash(result.within))),
              ("impossible below", esc(result.impossible_below)),
              ("encoding", esc(result.encoding)), ("seconds", f"{result.seconds:.2f}"),
              ("verified", _yes(result.verified))]
    if result.certified is not None:
        fields.append(("certified", _yes(result.certified)))
    parts = ['<table class="answer"><tbody>'
             + "".join(f"<tr><th>{esc(k)}</th><td>{v}</td></tr>" for k, v in fields)
             + "</tbody></table>"]
    if result.message:
        parts.append(f'<p class="message">{esc(result.message)}</p>')
    if result.explanation:
        items = "".join(f"<li>{_explained(e)}</li>" for e in result.explanation)
        parts.append(f'<p>Why: these cannot hold together:</p><ul class="explanation">{items}</ul>')
    if result.divulged is not None:
        D = result.divulged
        parts.append(f"<h3>D found ({len(D.vertices)} vertices)</h3>")
        parts.append(graph_fragment(D, picture=picture, max_rows=max_rows,
                                    max_vertices=max_vertices))
    if result.steps:
        keys = list(dict.fromkeys(k for s in result.steps for k in s))
        rows = [[esc(_dash(s.get(k))) for k in keys] for s in result.steps]
        parts.append(f"<details><summary>search steps ({len(rows)})</summary>"
                     + _table(keys, rows, cls="steps", max_rows=max_rows) + "</details>")
    return "\n".join(parts)


def _dash(x):
    return "—" if x is None else x


def _explained(item) -> str:
    if not isinstance(item, Mapping):
        return esc(item)
    return "; ".join(f"{esc(k)}: "
                     + (code(word(v)) if isinstance(v, (list, tuple)) else esc(v))
                     for k, v in item.items())


# --------------------------------------------------------------------------- notebooks

def _notebook(fragment: str) -> str:
    return f'<div class="synth"><style>{CSS}</style>\n{fragment}\n</div>'


def pgraph_html(G: PGraph) -> str:
    """``PGraph._repr_html_``: the picture (with Graphviz) and the vertex and edge tables."""
    return _notebook(graph_fragment(G, max_rows=MAX_ROWS))


def check_html(result) -> str:
    """``CheckResult._repr_html_``: verdict, estimates and violations."""
    return _notebook(check_fragment(result, max_rows=MAX_ROWS))


def result_html(result) -> str:
    """``Result._repr_html_``: the find-divulged answer with D."""
    return _notebook(result_fragment(result, max_rows=MAX_ROWS))


def _attach() -> None:
    """Set the notebook methods (IPython's ``_repr_html_``, ``_repr_svg_``) of the
    model's graphs and the results to the functions above."""
    PGraph._repr_html_ = pgraph_html
    PGraph._repr_svg_ = graph_svg
    Filter._repr_svg_ = graph_svg
    CheckResult._repr_html_ = check_html
    Result._repr_html_ = result_html


_attach()
