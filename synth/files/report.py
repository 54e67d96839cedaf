"""An HTML report on a problem: pictures, estimates, violations, find-divulged (MODEL §3, §4).

:func:`build_report` (and :func:`report_html`, its page) builds one
self-contained page: the problem (observer, scope, disclosure, groups,
stipulations); the pictures of W, P and the divulged D, with the world
vertices of every violating estimate coloured by the stipulation it
violates (a legend says which colour is which); the table of observer
estimates; the violations with their streams and the executions behind
them; and, on request, the answer of
:func:`synth.synthesis.divulged.find_divulged` with the D it found.

The page needs nothing else: SVG and CSS are inline, there is no
JavaScript, and a Content-Security-Policy forbids every fetch.  Every name is
escaped.  Without Graphviz's ``dot`` the page is still written, says that
the pictures are missing and keeps every table (docs/DECISIONS.md).

>>> from pathlib import Path
>>> import synth
>>> from synth.files.io import load_problem
>>> home = Path(synth.__file__).parent.parent / "examples" / "wheelchair"
>>> page = report_html(load_problem(home / "problem.json"), pictures=False)
>>> page.startswith("<!DOCTYPE html>") and 'id="violations"' in page
True
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Mapping, Sequence

from synth.errors import InputError
from synth.files.display import (CSS, MAX_PICTURE, code, esc, estimates_fragment,
                                 graph_fragment, result_fragment, set_text, stipulation_colours,
                                 verdict_fragment, violations_fragment)
from synth.files.io import divulged_from_spec
from synth.inference.observers import CheckResult, check
from synth.model.observer import FilterObserver
from synth.model.pgraph import PGraph
from synth.model.problem import Problem
from synth.synthesis.divulged import Result, find_divulged
from synth.version import __version__

__all__ = ["Report", "build_report", "report_html", "check_output", "write_report",
           "violation_highlight", "PAGE_CSS"]

PAGE_CSS = """\
body { margin: 0; background: #fafafc; }
main.synth { max-width: 72rem; margin: 0 auto; padding: 1.2rem 1.6rem 3rem 1.6rem;
  background: #ffffff; }
.synth h1 { margin: 0 0 0.2em 0; font-size: 1.7em; }
.synth h2 { margin-top: 1.6em; border-bottom: 2px solid #e4e4ea; padding-bottom: 0.15em; }
.synth nav { margin: 0.6em 0 0 0; font-size: 0.95em; }
.synth nav a { margin-right: 1em; }
.synth ul.legend { list-style: none; padding-left: 0; }
.synth ul.summary-list { padding-left: 1.2em; }
"""

_CSP = "default-src 'none'; style-src 'unsafe-inline'; img-src data:"

_SECTIONS = (("summary", "Summary"), ("problem", "Problem"), ("pictures", "Pictures"),
             ("estimates", "Estimates"), ("violations", "Violations"),
             ("find", "Find-divulged"))


def check_output(path: str | Path) -> Path:
    """``path`` as a Path, if a file can be written there; else :class:`InputError`.

    The folder must exist and ``path`` must not be a directory; call it
    before any work so that a long search never ends in an unwritable path.

    >>> check_output("report.html")
    PosixPath('report.html')
    """
    p = Path(path)
    if p.is_dir():
        raise InputError("is a directory; give the name of the HTML file to write",
                         key="-o/--output", value=str(path))
    if not p.parent.is_dir():
        raise InputError("the folder to write the report in does not exist",
                         key="-o/--output", value=str(path))
    return p


def write_report(text: str, path: str | Path) -> Path:
    """Write the page ``text`` to ``path`` (UTF-8); :class:`InputError` if it cannot."""
    p = check_output(path)
    try:
        p.write_text(text, encoding="utf-8")
    except OSError as err:
        raise InputError(f"cannot write the report: {err.strerror or err}",
                         file=str(path)) from None
    return p


def violation_highlight(result, colours: Mapping[str, str]) -> dict:
    """World vertex → the colours of the stipulations whose violating estimates hold it.

    Colours follow the order of ``colours`` (stipulation text → colour), so
    a vertex split into wedges or stripes always shows them in one order.
    """
    rank = {t: i for i, t in enumerate(colours)}
    marks: dict = {}
    for v in result.violations:
        for w in v.estimate:
            marks.setdefault(w, set()).add(v.stipulation.text)
    return {w: tuple(colours[t] for t in sorted(ts, key=rank.__getitem__))
            for w, ts in marks.items()}


def _specs(divulged) -> tuple[list[str] | None, PGraph | None]:
    if divulged is None:
        return ["plan"], None
    if isinstance(divulged, PGraph):
        return None, divulged
    if isinstance(divulged, str):
        return [divulged], None
    return list(divulged), None


@dataclass(frozen=True)
class Report:
    """A report: the page (``html``), the check of D and the find-divulged answer (or None)."""

    html: str
    check: CheckResult
    answer: Result | None = None


def report_html(problem: Problem, divulged: str | Sequence[str] | PGraph | None = None,
                **options) -> str:
    """The HTML page of :func:`build_report` (same parameters)."""
    return build_report(problem, divulged, **options).html


def build_report(problem: Problem, divulged: str | Sequence[str] | PGraph | None = None, *,
                 find=False, find_options: Mapping | None = None,
                 base_dir: str | Path | None = None, source: str | None = None,
                 pictures: bool = True, max_vertices: int = MAX_PICTURE) -> Report:
    """The HTML report on ``problem`` and a divulged plan (MODEL §3, §4).

    Parameters
    ----------
    problem : Problem
    divulged : str, list of str or PGraph, optional
        The D to check, as ``synth check --divulged`` takes it: ``"plan"``
        (the default), ``"closure"``, ``"world"`` or a p-graph file, or a
        list of them (their union); or a p-graph.
    find : bool or Result
        True runs :func:`~synth.synthesis.divulged.find_divulged` with
        ``find_options`` (``timeout``, ``encoding``, ``max_states``,
        ``solver``, ``plausible``, ``allow_equal``, ``progress``) and reports
        its answer; a ``Result`` is reported as it is.
    base_dir : path, optional
        Where file names in ``divulged`` are looked up when they are not
        found from the current directory (default: the problem file's folder).
    source : str, optional
        The problem's name in the page (default: its file).
    pictures : bool
        Draw the pictures (with Graphviz).
    max_vertices : int
        Larger graphs are listed but not drawn.

    Returns
    -------
    Report
        ``html`` is the page, a complete HTML5 document; ``check`` the
        :class:`~synth.inference.observers.CheckResult` of D; ``answer``
        the find-divulged ``Result`` or None.

    Raises
    ------
    InputError
        For a bad ``divulged`` value, an empty closure, a problem without a
        plan, or a bad find option.
    """
    if problem.plan is None:
        raise InputError("a report needs the problem's plan", file=problem.source, key="plan")
    specs, D = _specs(divulged)
    if base_dir is None and problem.source:
        base_dir = Path(problem.source).parent
    if D is None:
        D = divulged_from_spec(problem, specs, base_dir)
    label = "D = " + (" ⊎ ".join(specs) if specs else "the given p-graph")
    result = check(problem, D)
    answer = _find(problem, find, find_options)
    colours = stipulation_colours(s.text for s in problem.stipulations)
    name = source or problem.source or "problem"

    sections = {
        "summary": _summary(result, answer, label),
        "problem": _problem(problem, result),
        "pictures": _pictures(problem, D, result, colours, label, pictures, max_vertices),
        "estimates": f"<p>What the observer infers from each stream ({esc(label)}).</p>"
                     + estimates_fragment(result, colours=colours),
        "violations": violations_fragment(result, colours=colours),
        "find": _find_section(answer, pictures, max_vertices),
    }
    body = "\n".join(f'<section id="{key}">\n<h2>{esc(title)}</h2>\n{sections[key]}\n</section>'
                     for key, title in _SECTIONS)
    nav = " ".join(f'<a href="#{key}">{esc(title)}</a>' for key, title in _SECTIONS)
    page = f"""<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta http-equiv="Content-Security-Policy" content="{_CSP}">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>synth report: {esc(name)}</title>
<style>
{CSS}{PAGE_CSS}</style>
</head>
<body>
<main class="synth">
<header>
<h1>synth report</h1>
<p>Problem <code>{esc(name)}</code>, {esc(label)}.</p>
<nav>{nav}</nav>
</header>
{body}
<footer><p class="note">Written by synth {esc(__version__)}; the model is docs/MODEL.md.</p>
</footer>
</main>
</body>
</html>
"""
    return Report(page, result, answer)


def _find(problem: Problem, find, options: Mapping | None):
    if find is False or find is None:
        if options:
            raise InputError("search options need find", key="find_options",
                             value=sorted(options))
        return None
    if find is True:
        return find_divulged(problem, **dict(options or {}))
    return find


def _summary(result, answer, label: str) -> str:
    items = [f"<li>{esc(label)}: {verdict_fragment(result)}</li>"]
    if answer is None:
        items.append("<li>find-divulged: not run</li>")
    else:
        extra = "" if answer.states is None else f", {answer.states} states" + \
            (" (optimal)" if answer.optimal else "")
        items.append(f'<li>find-divulged: <span class="verdict {esc(answer.status)}">'
                     f"{esc(answer.status)}</span>{esc(extra)}</li>")
    return f'<ul class="summary-list">{"".join(items)}</ul>'


def _problem(problem: Problem, result) -> str:
    W, P = problem.world, problem.plan
    observer = problem.observer
    obs_text = (f"filter ({len(observer.filter.vertices)} states)"
                if isinstance(observer, FilterObserver) else observer.name)
    rows = [("world W", f"{len(W.vertices)} vertices, {len(W.edges)} edges; start "
                        f"{set_text(W.initial)}"),
            ("goal", set_text(problem.goal)),
            ("plan P", f"{len(P.vertices)} vertices, {len(P.edges)} edges"),
            ("terminal", set_text(problem.terminal)),
            ("observer", obs_text), ("scope", str(problem.scope))]
    if problem.solution != "strong":      # the solution concept, when not the default (§2.1)
        rows.append(("solution", problem.solution))
    table = ('<table class="problem"><tbody>'
             + "".join(f"<tr><th>{esc(k)}</th><td>{esc(v)}</td></tr>" for k, v in rows)
             + "</tbody></table>")
    violated = {v.stipulation.text for v in result.violations}
    stips = "".join(
        f"<li><code>{esc(s.text)}</code>"
        + (f" — violated ({sum(v.stipulation.text == s.text for v in result.violations)}×)"
           if s.text in violated else " — holds")
        + "</li>" for s in problem.stipulations) or "<li>none</li>"
    renamed = [e for e in sorted(problem.events) if problem.h(e) != e]
    same = [e for e in sorted(problem.events) if problem.h(e) == e]
    disclosure = ('<table class="disclosure"><thead><tr><th>event</th><th>disclosed as</th>'
                  "</tr></thead><tbody>"
                  + "".join(f"<tr><td><code>{esc(e)}</code></td><td><code>{esc(problem.h(e))}"
                            f"</code></td></tr>" for e in renamed) + "</tbody></table>"
                  if renamed else "")
    if same:
        disclosure += (f"<p>{'Every other event' if renamed else 'Every event'} is disclosed "
                       f"as itself: {', '.join(code(e) for e in same)}.</p>")
    groups = "".join(f"<tr><td><code>{esc(g)}</code></td><td>{esc(set_text(vs))}</td></tr>"
                     for g, vs in sorted(problem.groups.items()))
    return (table + f'<h3>Stipulations</h3><ol class="stipulations">{stips}</ol>'
            + f"<h3>Disclosure h</h3>{disclosure}"
            + ('<h3>Groups</h3><table class="groups"><thead><tr><th>group</th>'
               f"<th>world vertices</th></tr></thead><tbody>{groups}</tbody></table>"
               if groups else ""))


def _pictures(problem: Problem, D: PGraph, result, colours: Mapping[str, str], label: str,
              pictures: bool, max_vertices: int) -> str:
    marks = violation_highlight(result, colours)
    legend = _legend(result, colours)
    kw = dict(picture=pictures, max_vertices=max_vertices)
    parts = ["<h3>World W</h3>",
             graph_fragment(problem.world, highlight=marks, caption=legend, **kw),
             "<h3>Plan P</h3>", graph_fragment(problem.plan, **kw),
             f"<h3>Divulged plan ({esc(label)})</h3>"]
    if D is problem.plan or D is problem.world:
        which = "P" if D is problem.plan else "W"
        parts.append(f'<p class="note">D is {which}, drawn above.</p>')
    else:
        parts.append(graph_fragment(D, **kw))
    if isinstance(problem.observer, FilterObserver):
        parts += ["<h3>Observer filter I</h3>", graph_fragment(problem.observer.filter, **kw)]
    return "\n".join(parts)


def _legend(result, colours: Mapping[str, str]) -> str:
    if not result.violations:
        return "No estimate violates a stipulation: no world vertex is coloured."
    items = []
    for text, colour in colours.items():
        mine = [v for v in result.violations if v.stipulation.text == text]
        if mine:
            n, k = len(mine), len(frozenset().union(*(v.estimate for v in mine)))
            items.append(f'<li><span class="swatch" style="background:{esc(colour)}"></span>'
                         f"<code>{esc(text)}</code>: {n} violating estimate(s), "
                         f"{k} world vertices</li>")
    return ("Coloured: the world vertices in an estimate that violates a stipulation, one "
            "colour per stipulation (split when several)."
            f'<ul class="legend">{"".join(items)}</ul>')


def _find_section(answer, pictures: bool, max_vertices: int) -> str:
    if answer is None:
        return ('<p class="note">find-divulged was not run; <code>synth report PROBLEM '
                "--find</code> runs it.</p>")
    return result_fragment(answer, picture=pictures, max_vertices=max_vertices)
