"""synth.files.display and the notebook methods ``_repr_html_`` / ``_repr_svg_``."""

from __future__ import annotations

import re
import shutil
import subprocess

import pytest
from hypothesis import given, settings, strategies as st

from synth.errors import InputError
from synth.files import display
from synth.files.display import (MAX_ROWS, PALETTE, check_fragment, esc, graph_fragment,
                                 graph_svg, inline_svg, stipulation_colours)
from synth.files.io import load_problem, vertex_names
from synth.inference.observers import check
from synth.model.formula import parse as parse_formula
from synth.model.pgraph import ACT, OBS, Filter, PGraph
from synth.model.problem import Problem, Stipulation
from synth.synthesis.divulged import Result, find_divulged

from tests.html_tree import outline, parse
from tests.strategies import pgraphs

ODD = '<b>&"x'


def odd_graph() -> PGraph:
    return PGraph.build({ODD: ACT, "o<1>": OBS}, [ODD],
                        [(ODD, "o<1>", "go<&>"), ("o<1>", ODD, "s'")], groups={"g&": [ODD]})


def chain(n: int) -> PGraph:
    names = [f"v{i}" for i in range(n)]
    types = {v: (ACT if i % 2 == 0 else OBS) for i, v in enumerate(names)}
    edges = [(names[i], names[i + 1], "a" if i % 2 == 0 else "x") for i in range(n - 1)]
    return PGraph.build(types, [names[0]], edges)


def no_dot(monkeypatch):
    monkeypatch.setattr(shutil, "which", lambda name: None)


# ---------------------------------------------------------------- p-graphs

def test_pgraph_repr_html_lists_vertices_and_edges():
    g = odd_graph()
    tree = parse(g._repr_html_())
    assert not tree.find_all("b")
    root = tree.find("div", cls="synth")
    assert root.find("style")
    rows = root.find("table", cls="vertices").rows()
    assert rows == [[ODD, "act", "yes", "g&"], ["o<1>", "obs", "", ""]]
    assert root.find("table", cls="edges").rows() == [[ODD, "go<&>", "o<1>"],
                                                       ["o<1>", "s'", ODD]]
    assert root.find("summary").text() == "2 vertices, 2 edges"


@pytest.mark.needs("dot")
def test_pgraph_repr_html_and_svg_draw_it():
    g = odd_graph()
    tree = parse(g._repr_html_())
    svg = tree.find("figure").find("svg")
    assert {t.text() for t in svg.find_all("text")} == {ODD, "o<1>", "go<&>", "s'"}
    assert "open" not in tree.find("details").attrs       # tables fold under the picture
    s = g._repr_svg_()
    assert s.startswith("<svg") and s.endswith("</svg>")
    assert {t.text() for t in parse(s).find_all("text")} == {ODD, "o<1>", "go<&>", "s'"}


@pytest.mark.needs("dot")
def test_filter_repr_svg():
    f = Filter.build(["i", "j<"], ["i"], [("i", "j<", "x")])
    s = f._repr_svg_()
    assert s.startswith("<svg") and "j&lt;" in s and len(parse(s).find_all("ellipse")) == 2


def test_without_graphviz_no_svg_and_a_note(monkeypatch):
    no_dot(monkeypatch)
    g = odd_graph()
    assert g._repr_svg_() is None
    assert Filter.build(["i"], ["i"], [])._repr_svg_() is None
    tree = parse(g._repr_html_())
    assert not tree.find_all("svg")
    assert "Graphviz" in tree.find("p", cls="picture-missing").text()
    assert "open" in tree.find("details").attrs            # the tables are all there is


def test_big_graphs_are_not_drawn_and_tables_are_cut(monkeypatch):
    calls = []
    monkeypatch.setattr(display, "to_svg", lambda *a, **k: calls.append(a) or "<svg></svg>")
    g = chain(display.MAX_PICTURE + 1)
    assert g._repr_svg_() is None and not calls
    tree = parse(g._repr_html_())
    assert "too many to draw" in tree.find("p", cls="picture-missing").text()
    rows = tree.find("table", cls="vertices").rows()
    assert len(rows) == MAX_ROWS + 1
    assert rows[-1] == [f"… and {len(g.vertices) - MAX_ROWS} more"]
    assert chain(display.MAX_PICTURE)._repr_svg_() == "<svg></svg>" and len(calls) == 1
    full = parse(graph_fragment(chain(MAX_ROWS + 3), picture=False)).find("table", cls="vertices")
    assert len(full.rows()) == MAX_ROWS + 3               # the report lists everything


def test_failing_dot_is_an_input_error(monkeypatch):
    monkeypatch.setattr(shutil, "which", lambda name: "/usr/bin/dot")
    monkeypatch.setattr(subprocess, "run", lambda *a, **k: subprocess.CompletedProcess(
        a, 1, b"", b"Error: boom"))
    with pytest.raises(InputError) as e:
        graph_svg(odd_graph())
    assert str(e.value) == "SVG picture: Graphviz's 'dot' failed: Error: boom"


@settings(max_examples=60, deadline=None)
@given(G=pgraphs(max_vertices=6),
       names=st.lists(st.text(min_size=1, max_size=6), min_size=6, max_size=6, unique=True))
def test_tables_read_back_the_graph(G, names):
    """Law: parsing the tables gives back every vertex name, type and edge exactly."""
    rename = dict(zip(G.vertices, names))
    H = PGraph.build({rename[v]: G.types[v] for v in G.vertices}, [rename[v] for v in G.initial],
                     [(rename[e.source], rename[e.target], e.labels) for e in G.edges])
    tree = parse(graph_fragment(H, picture=False))
    got = tree.find("table", cls="vertices").rows()
    assert got == [[v, H.types[v], "yes" if v in H.initial else "", ""] for v in H.vertices]
    edges = tree.find("table", cls="edges").rows()
    names_ = vertex_names(H)
    assert edges == [[names_[e.source], ", ".join(sorted(e.labels)), names_[e.target]]
                     for e in H.edges]


@given(st.text())
def test_escaped_text_reads_back(text):
    """Law: any text, escaped, parses back to itself and opens no element."""
    tree = parse(f"<p>{esc(text)}</p><p title=\"{esc(text)}\"></p>")
    ps = tree.find_all("p")
    assert len(ps) == 2 and len(list(tree.iter())) == 3
    assert ps[0].text() == text
    assert ps[1].attrs["title"] == text


@pytest.mark.needs("dot")
def test_inline_svg_gives_each_picture_its_own_ids():
    a = graph_svg(odd_graph())
    b = graph_svg(chain(3))
    ids_a = set(re.findall(r'\bid="([^"]+)"', a))
    ids_b = set(re.findall(r'\bid="([^"]+)"', b))
    assert ids_a and ids_b and not ids_a & ids_b
    assert "<?xml" not in a and "<!DOCTYPE" not in a and "<!--" not in a
    assert graph_svg(odd_graph()) == a                       # deterministic


def test_inline_svg_prefixes_references():
    svg = '<svg><defs><linearGradient id="l1"/></defs><g fill="url(#l1)"><a href="#x"/></g></svg>'
    out = inline_svg(svg, "p")
    assert 'id="p-l1"' in out and "url(#p-l1)" in out and 'href="#p-x"' in out
    assert inline_svg(svg) == inline_svg(svg) != inline_svg(svg + " ")
    digest = __import__("hashlib").sha1(svg.encode("utf-8")).hexdigest()[:10]
    assert inline_svg(svg) == inline_svg(svg, "g" + digest)
    assert inline_svg("no picture <g/>", "p") == "no picture <g/>"


# ---------------------------------------------------------------- check results

@pytest.fixture(scope="module")
def wheelchair_check():
    from pathlib import Path
    prob = load_problem(Path(__file__).parent.parent / "examples/wheelchair/problem.json")
    return prob, check(prob, prob.plan)


def test_check_result_repr_html(wheelchair_check):
    _, res = wheelchair_check
    tree = parse(res._repr_html_())
    assert "violated" in tree.find("span", cls="verdict").text()
    est = tree.find("table", cls="estimates").rows()
    assert len(est) == len(res.observer_states)
    for row, o in zip(est, res.observer_states):
        assert row[0] == str(res.observer_states.index(o))
        assert row[1] == (" ".join(o.stream) or "ε")
        assert row[4] == ("yes" if o.checked else "no")
    vio = tree.find("table", cls="violations").rows()
    assert [(r[0], r[1], r[2]) for r in vio] == [
        (v.stipulation.text, " ".join(v.stream), "{" + ", ".join(sorted(v.estimate)) + "}")
        for v in res.violations]


def test_one_colour_per_stipulation_in_both_tables(wheelchair_check):
    _, res = wheelchair_check
    tree = parse(check_fragment(res))

    def swatches(table):
        out = []
        for tr in table.find("tbody").find_all("tr"):
            for sw in tr.find_all("span", cls="swatch"):
                colour = sw.attrs["style"].split(":")[1]
                out.append((colour, tr.find_all("td")[0 if table.attrs["class"] == "violations"
                                                       else 5].text()))
        return out

    pairs = swatches(tree.find("table", cls="violations"))
    by_text = {}
    for colour, text in pairs:
        by_text.setdefault(text, set()).add(colour)
    assert all(len(cs) == 1 for cs in by_text.values())
    assert len({c for cs in by_text.values() for c in cs}) == len(by_text) == 2
    est_colours = {c for c, _ in swatches(tree.find("table", cls="estimates"))}
    assert est_colours == {c for cs in by_text.values() for c in cs}
    rows = tree.find("table", cls="estimates").find("tbody").find_all("tr")
    violated = {v.state for v in res.violations}
    assert [tr.attrs.get("class") for tr in rows] == \
        ["violated" if o.state in violated else None for o in res.observer_states]
    assert all(tr.find("td").attrs["class"] == "num" for tr in rows)


def test_check_that_holds_and_outside_the_filter():
    W = PGraph.build({"a": ACT, "o": OBS, "b": ACT}, ["a"], [("a", "o", "go"), ("o", "b", "x")])
    I = Filter.build(["i", "j"], ["i"], [("i", "j", "go")])        # cannot read x
    text = "true"
    prob = Problem(W, frozenset(), W, frozenset(), observer=I,
                   stipulations=(Stipulation(text, parse_formula(text)),))
    res = check(prob, W)
    tree = parse(res._repr_html_())
    assert "holds" in tree.find("span", cls="verdict").text()
    assert "No violations" in tree.text()
    assert "go x" in tree.find("p", cls="outside").text()


def test_stipulation_colours_cycle():
    texts = [f"s{i}" for i in range(len(PALETTE) + 1)]
    c = stipulation_colours(texts)
    assert list(c.values())[:len(PALETTE)] == list(PALETTE)
    assert c[texts[-1]] == PALETTE[0]


# ---------------------------------------------------------------- synthesis results

def test_result_repr_html_found(wheelchair_check):
    prob, _ = wheelchair_check
    r = find_divulged(prob)
    tree = parse(r._repr_html_())
    fields = dict(tree.find("table", cls="answer").rows())
    assert fields["status"] == "found" and fields["states"] == str(r.states)
    assert fields["optimal"] == "yes" and fields["verified"] == "yes"
    assert fields["impossible below"] == str(r.impossible_below)
    assert len(tree.find("table", cls="edges").rows()) == len(r.divulged.edges)
    steps = tree.find("table", cls="steps").rows()
    assert len(steps) == len(r.steps) and steps[0][0] == r.steps[0]["step"]


def test_result_repr_html_none_escapes_the_explanation():
    r = Result("none", None, False, None, "any", "sat", 0.25, False,
               explanation=({"stipulation": "not <x>", "stream": ["a&", "b"]},
                            {"stipulation": "y", "observer_state": ["q"]}),
               message="no D & <that>")
    tree = parse(r._repr_html_())
    assert not tree.find_all("x")
    fields = dict(tree.find("table", cls="answer").rows())
    assert fields["within"] == "any" and fields["states"] == "—"
    assert fields["seconds"] == "0.25"
    items = [li.text() for li in tree.find("ul", cls="explanation").find_all("li")]
    assert items == ["stipulation: not <x>; stream: a& b", "stipulation: y; observer_state: q"]
    assert "no D & <that>" in tree.find("p", cls="message").text()
    assert not tree.find_all("table", cls="edges") and not tree.find_all("details")


# ---------------------------------------------------------------- read-back laws, limits

def _named(item) -> str:
    return "(" + ", ".join(item) + ")" if isinstance(item, list) else item


@settings(max_examples=40, deadline=None)
@given(W=pgraphs(max_vertices=6, state_determined=True, acyclic=True, initial_type=ACT),
       D=pgraphs(max_vertices=4, acyclic=True, initial_type=ACT),
       picks=st.lists(st.integers(0, 5), min_size=1, max_size=3),
       observer=st.sampled_from(["perfect", "world"]))
def test_check_tables_read_back_the_json(W, D, picks, observer):
    """Law: the estimates and violations tables say what ``CheckResult.to_json`` says.

    The JSON names states and estimates by its own code, a second
    implementation of the naming."""
    names = sorted({W.vertices[i % len(W.vertices)] for i in picks})
    text = f"not only({{{', '.join(names)}}})"
    prob = Problem(W, frozenset(), D, frozenset(), observer=observer,
                   stipulations=(Stipulation(text, parse_formula(text)),))
    res = check(prob, D)
    js = res.to_json()
    tree = parse(check_fragment(res))
    rows = tree.find("table", cls="estimates").rows()
    assert len(rows) == len(js["observer_states"])
    for i, (row, o) in enumerate(zip(rows, js["observer_states"])):
        assert row[:5] == [str(i), " ".join(o["stream"]) or "ε",
                           "{" + ", ".join(sorted(_named(x) for x in o["state"])) + "}",
                           "{" + ", ".join(o["estimate"]) + "}", "yes" if o["checked"] else "no"]
        assert row[5] == (text if any(v["state"] == o["state"] for v in js["violations"])
                          else "")
    if js["violations"]:
        vio = tree.find("table", cls="violations").rows()
        assert vio == [[v["stipulation"], " ".join(v["stream"]) or "ε",
                        "{" + ", ".join(v["estimate"]) + "}",
                        "\n".join(" ".join(x) or "ε" for x in v["executions"]) or "—"]
                       for v in js["violations"]]
    else:
        assert not tree.find_all("table", cls="violations")
    assert [h.text() for h in tree.find_all("h3")] == ["Estimates", "Violations"]


def test_check_html_cuts_long_tables_the_fragment_does_not():
    W = chain(MAX_ROWS + 7)
    never = Stipulation("false", parse_formula("false"))
    res = check(Problem(W, frozenset(), W, frozenset(), stipulations=(never,)), W,
                witnesses=False)
    assert len(res.observer_states) == len(res.violations) == len(W.vertices)
    for table in ("estimates", "violations"):
        cut = parse(res._repr_html_()).find("table", cls=table).rows()
        assert len(cut) == MAX_ROWS + 1 and cut[-1] == ["… and 7 more"]
        full = parse(check_fragment(res)).find("table", cls=table).rows()
        assert len(full) == len(W.vertices)


def test_result_html_cuts_long_tables():
    D = chain(MAX_ROWS + 2)
    r = Result("found", len(D.vertices), True, D, None, "sat", 0.5, True)
    tree = parse(r._repr_html_())
    assert tree.find("table", cls="vertices").rows()[-1] == ["… and 2 more"]
    full = parse(display.result_fragment(r, picture=False)).find("table", cls="vertices")
    assert len(full.rows()) == len(D.vertices)
    assert not parse(display.result_fragment(r, picture=False)).find_all("figure")
    assert tree.find("h3").text() == f"D found ({len(D.vertices)} vertices)"


def test_picture_note_at_the_limit(monkeypatch):
    no_dot(monkeypatch)
    g = chain(5)
    note = parse(graph_fragment(g, max_vertices=5)).find("p", cls="picture-missing").text()
    assert note.startswith("Graphviz's dot is not installed")
    note = parse(graph_fragment(g, max_vertices=4)).find("p", cls="picture-missing").text()
    assert note == "5 vertices are too many to draw (at most 4); the tables list them."


def test_result_fragment_plain_explanation_and_no_message():
    r = Result("none", None, False, None, 4, "ilp", 2, False, explanation=("a<b",))
    tree = parse(display.result_fragment(r))
    assert [li.text() for li in tree.find("ul", cls="explanation").find_all("li")] == ["a<b"]
    assert not tree.find_all("p", cls="message")
    fields = dict(tree.find("table", cls="answer").rows())
    assert fields == {"status": "none", "states": "—", "optimal": "no", "within": "4",
                      "impossible below": "1", "encoding": "ilp", "seconds": "2.00",
                      "verified": "no"}
    assert tree.find("span", cls="verdict").attrs["class"] == "verdict none"
    certified = Result("none", None, False, None, 4, "sat", 2, False, certified=True)
    assert dict(parse(display.result_fragment(certified)).find(
        "table", cls="answer").rows())["certified"] == "yes"


def small_check():
    W = PGraph.build({"a": ACT, "o": OBS, "b": ACT, "c": ACT}, ["a"],
                     [("a", "o", "go"), ("o", "b", "x"), ("o", "c", "y")])
    text = "not b"
    prob = Problem(W, frozenset(), W, frozenset(), disclosure={"x": "z", "y": "z"},
                   stipulations=(Stipulation(text, parse_formula(text)),))
    return check(prob, W)


def test_check_fragment_reads_as_it_should():
    """The whole text of a small check, block by block (x and y both look like z)."""
    assert outline(parse(check_fragment(small_check()))) == [
        "violated 1 violation(s) (observer perfect, scope divulged, 3 observer states)",
        "Estimates",
        "# | stream (shortest) | observer state | estimate | checked | violates",
        "0 | ε | {(a, a)} | {a} | yes | ",
        "1 | go | {(o, o)} | {o} | yes | ",
        "2 | go z | {(b, b), (c, c)} | {b, c} | yes | not b",
        "Violations",
        "stipulation | stream | estimate | executions behind the stream",
        "not b | go z | {b, c} | go x go y"]


def test_result_fragment_reads_as_it_should():
    r = Result("none", None, False, None, "any", "sat", 0.125, False, impossible_below=3,
               explanation=({"stipulation": "s", "stream": ["go"]},),
               steps=({"step": "any size", "result": "unsat"},), message="no D")
    assert outline(parse(display.result_fragment(r))) == [
        "status | none", "states | —", "optimal | no", "within | any", "impossible below | 3",
        "encoding | sat", "seconds | 0.12", "verified | no", "no D",
        "Why: these cannot hold together:", "stipulation: s; stream: go",
        "search steps (1)", "step | result", "any size | unsat"]


def test_result_fragment_draws_d_and_cuts_steps(monkeypatch):
    monkeypatch.setattr(display, "to_svg", lambda G, **k: "<svg><g id='x'></g></svg>")
    D = chain(3)
    steps = tuple({"step": f"n={i}"} for i in range(MAX_ROWS + 4))
    r = Result("found", 3, True, D, None, "sat", 1.0, True, steps=steps)
    tree = parse(r._repr_html_())
    assert tree.find("figure").find("svg")
    assert tree.find("table", cls="steps").rows()[-1] == ["… and 4 more"]
    assert len(parse(display.result_fragment(r)).find("table", cls="steps").rows()) == \
        len(steps)
    small = parse(display.result_fragment(r, max_vertices=2))
    assert not small.find_all("svg") and "too many" in small.find("p", cls="picture-missing").text()
