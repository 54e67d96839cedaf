"""synth.files.report and ``synth report``: the HTML page, in a parser and in Chromium."""

from __future__ import annotations

import io as _io
import json
import os
import shutil
from pathlib import Path

import pytest
from hypothesis import given, settings, strategies as st
from typer.testing import CliRunner

from synth.cli import app
from synth.errors import InputError
from synth.files.display import PALETTE, stipulation_colours
from synth.files.io import load_pgraph, load_problem
from synth.files.report import (build_report, check_output, report_html, violation_highlight,
                                write_report)
from synth.inference.observers import check
from synth.model.formula import parse as parse_formula
from synth.model.ops import reached
from synth.model.pgraph import ACT, Filter
from synth.model.problem import Problem, Stipulation
from synth.synthesis.divulged import Result, find_divulged

from tests import chromium
from tests.html_tree import outline, parse
from tests.strategies import pgraphs

HAVE_DOT = shutil.which("dot") is not None
SECTIONS = ["summary", "problem", "pictures", "estimates", "violations", "find"]
ODD = '<b>&"x'

ODD_PROBLEM = {
    "world": {"vertices": {ODD: "act", "o<1>": "obs", "g&'2": "act", "o2": "obs", "end": "act"},
              "initial": [ODD],
              "edges": [[ODD, "o<1>", "go<&>"], ["o<1>", "g&'2", 's"een'],
                        ["o<1>", "end", "other"], [ODD, "o2", "stay"], ["o2", "end", "other"]]},
    "goal": ["g&'2", "end"],
    "plan": {"vertices": {"p0": "act", "p1": "obs", "p2": "act", "p3": "act"},
             "initial": ["p0"],
             "edges": [["p0", "p1", "go<&>"], ["p1", "p2", 's"een'], ["p1", "p3", "other"]]},
    "groups": {"secret": ["g&'2"]},
    "stipulations": ["not any(secret)", "not \"g&'2\" & true"],
}


@pytest.fixture(scope="module")
def wheelchair_answer():
    """problem.json and its find-divulged answer (the search runs once)."""
    prob = load_problem(Path(__file__).parent.parent / "examples/wheelchair/problem.json")
    return prob, find_divulged(prob)


@pytest.fixture
def wheelchair_report(wheelchair_answer):
    """The report on problem.json, D = plan, with the find-divulged answer."""
    prob, answer = wheelchair_answer
    return prob, build_report(prob, find=answer)


@pytest.fixture
def odd_problem(tmp_path) -> Problem:
    path = tmp_path / "odd <&> problem.json"
    path.write_text(json.dumps(ODD_PROBLEM), encoding="utf-8")
    return load_problem(path)


def section(tree, key):
    return tree.find("section", id=key)


# ---------------------------------------------------------------- the page

def test_page_is_one_well_nested_document_with_every_section(wheelchair_report):
    _, rep = wheelchair_report
    tree = parse(rep.html)
    assert tree.attrs["doctype"].lower() == "doctype html"
    main = tree.find("main")
    assert [s.attrs["id"] for s in main.find_all("section")] == SECTIONS
    assert [a.attrs["href"] for a in tree.find("nav").find_all("a")] == \
        [f"#{k}" for k in SECTIONS]


def test_section_titles_nav_and_footer(wheelchair_report):
    import synth
    tree = parse(wheelchair_report[1].html)
    titles = ["Summary", "Problem", "Pictures", "Estimates", "Violations", "Find-divulged"]
    assert [s.find("h2").text() for s in tree.find("main").find_all("section")] == titles
    assert [a.text() for a in tree.find("nav").find_all("a")] == titles
    assert tree.find("footer").text().strip() == (
        f"Written by synth {synth.__version__}; the model is docs/MODEL.md.")


def test_page_is_self_contained(wheelchair_report):
    _, rep = wheelchair_report
    tree = parse(rep.html)
    assert not tree.find_all("script") and not tree.find_all("link")
    assert not tree.find_all("img") and not tree.find_all("iframe")
    for node in tree.iter():
        for k, v in node.attrs.items():
            if k in ("src", "href", "xlink:href") and v:
                assert v.startswith("#"), (node.tag, k, v)     # in-page links only
    csp = [m.attrs["content"] for m in tree.find_all("meta")
           if m.attrs.get("http-equiv") == "Content-Security-Policy"]
    assert csp and "default-src 'none'" in csp[0]


def test_violations_of_the_wheelchair_plan(wheelchair_report):
    """MODEL §7: divulging the plan gives the guest's room away, not the yard."""
    prob, rep = wheelchair_report
    tree = parse(rep.html)
    rows = section(tree, "violations").find("table", cls="violations").rows()
    assert rows, "D = plan violates the stipulations"
    assert {r[0] for r in rows} == {"not only(guest_M)", "not only(guest_S)"}
    W, P = prob.world, prob.plan
    seen = set()
    for stip, stream, estimate, executions in rows:
        seen.add((stip, stream))
        members = estimate.strip("{}").split(", ")
        guest = "guest_M" if stip.endswith("(guest_M)") else "guest_S"
        assert set(members) <= prob.groups[guest], "the estimate is sure of the room"
        words = stream.split(" ")
        execs = list(_executions_in(tree, stip, stream))
        assert execs, "every violation lists the executions behind its stream"
        for s in execs:     # independent oracle: s ∈ L(W) ∩ L(P) and h(s) is the stream
            assert reached(W, s) and reached(P, s)
            assert [prob.h(e) for e in s] == words
            assert reached(W, s) <= set(members)
    assert len(seen) == len(rows) == len(rep.check.violations)


def _executions_in(tree, stip, stream):
    table = section(tree, "violations").find("table", cls="violations")
    for tr in table.find("tbody").find_all("tr"):
        cells = tr.find_all("td")
        if cells[0].text() == stip and cells[1].text() == stream:
            yield from (tuple(c.text().split(" ")) for c in cells[3].find_all("code"))


def test_estimates_table_lists_every_observer_state(wheelchair_report):
    _, rep = wheelchair_report
    rows = section(parse(rep.html), "estimates").find("table", cls="estimates").rows()
    assert len(rows) == len(rep.check.observer_states)
    broken = {(v.stipulation.text, v.stream) for v in rep.check.violations}
    for row, o in zip(rows, rep.check.observer_states):
        assert row[1] == (" ".join(o.stream) or "ε")
        assert row[3] == "{" + ", ".join(sorted(o.estimate)) + "}"
        assert bool(row[5]) == any(s == o.stream for _, s in broken)


def test_closure_holds_and_nothing_is_coloured(wheelchair):
    """MODEL §7: divulging the closure of problem.json satisfies every stipulation."""
    prob = load_problem(wheelchair / "problem.json")
    rep = build_report(prob, ["closure"])
    tree = parse(rep.html)
    assert rep.check.ok
    assert not section(tree, "violations").find_all("table", cls="violations")
    assert "No violations" in section(tree, "violations").text()
    assert "no world vertex is coloured" in section(tree, "pictures").text()
    assert "holds" in section(tree, "summary").text()
    assert "D = closure" in section(tree, "estimates").text()


def test_find_answer_is_reported(wheelchair_report):
    prob, rep = wheelchair_report
    a = rep.answer
    assert a.status == "found" and a.divulged is not None
    fields = dict(section(parse(rep.html), "find").find("table", cls="answer").rows())
    assert fields["status"] == "found"
    assert fields["states"] == str(len(a.divulged.vertices))
    assert fields["optimal"] == "yes" and fields["verified"] == "yes"
    assert fields["within"] == "—"
    assert fields["seconds"] == f"{a.seconds:.2f}"
    D_rows = section(parse(rep.html), "find").find("table", cls="edges").rows()
    assert len(D_rows) == len(a.divulged.edges)
    # what the page reports holds: the D found satisfies the stipulations
    assert check(prob, a.divulged).ok


def test_find_none_with_an_explanation_and_odd_names(odd_problem):
    rep = build_report(odd_problem, find=True, find_options={"max_states": 3})
    assert rep.answer.status == "none"
    find = section(parse(rep.html), "find")
    fields = dict(find.find("table", cls="answer").rows())
    assert fields["status"] == "none" and fields["within"] == str(rep.answer.within)
    assert fields["states"] == "—" and fields["verified"] == "no"
    assert rep.answer.message in find.text()
    for item in rep.answer.explanation:
        assert item["stipulation"] in find.find("ul", cls="explanation").text()


def test_a_given_result_is_reported_as_it_is(wheelchair):
    prob = load_problem(wheelchair / "problem.json")
    answer = Result("unknown", None, False, None, None, "cpsat", 1.5, False,
                    message="time <limit> & more")
    tree = parse(report_html(prob, find=answer, pictures=False))
    fields = dict(section(tree, "find").find("table", cls="answer").rows())
    assert fields["status"] == "unknown" and fields["encoding"] == "cpsat"
    assert "time <limit> & more" in section(tree, "find").text()


def test_without_find_the_section_says_so(wheelchair):
    prob = load_problem(wheelchair / "problem.json")
    tree = parse(report_html(prob, pictures=False))
    assert section(tree, "find").find("p").text() == (
        "find-divulged was not run; synth report PROBLEM --find runs it.")
    with pytest.raises(InputError, match="find"):
        report_html(prob, find_options={"timeout": 1})


def _items(node):
    return [li.text() for li in node.find_all("li")]


def test_summary_lines(wheelchair_report):
    prob, rep = wheelchair_report
    assert _items(section(parse(rep.html), "summary")) == [
        f"D = plan: violated {len(rep.check.violations)} violation(s) (observer perfect, "
        f"scope divulged, {len(rep.check.observer_states)} observer states)",
        f"find-divulged: found, {rep.answer.states} states (optimal)"]
    holds = build_report(prob, "world", pictures=False)
    assert _items(section(parse(holds.html), "summary")) == [
        "D = world: holds every stipulation holds on every checked estimate (observer "
        f"perfect, scope divulged, {len(holds.check.observer_states)} observer states)",
        "find-divulged: not run"]
    unproven = Result("found", 3, False, None, None, "sat", 1.0, True)
    unknown = Result("unknown", None, False, None, None, "sat", 1.0, False)
    for answer, line in ((unproven, "find-divulged: found, 3 states"),
                         (unknown, "find-divulged: unknown")):
        tree = parse(report_html(prob, find=answer, pictures=False))
        assert _items(section(tree, "summary"))[1] == line
        badge = section(tree, "summary").find_all("span", cls="verdict")[-1]
        assert badge.attrs["class"] == f"verdict {answer.status}"


def test_problem_section(wheelchair_report):
    prob, rep = wheelchair_report
    sec = section(parse(rep.html), "problem")
    W, P = prob.world, prob.plan
    assert sec.find("table", cls="problem").rows() == [
        ["world W", f"{len(W.vertices)} vertices, {len(W.edges)} edges; start {{at_L_u}}"],
        ["goal", "{at_B_M, at_B_S, at_B_u}"],
        ["plan P", f"{len(P.vertices)} vertices, {len(P.edges)} edges"], ["terminal", "{p7}"],
        ["observer", "perfect"], ["scope", "divulged"]]
    count = {s.text: sum(v.stipulation.text == s.text for v in rep.check.violations)
             for s in prob.stipulations}
    assert count["any(yard) -> only(yard)"] == 0 and count["not only(guest_M)"] > 0
    assert _items(sec.find("ol", cls="stipulations")) == [
        f"{t} — violated ({n}×)" if n else f"{t} — holds" for t, n in count.items()]
    renamed = sorted((e, x) for e, x in prob.disclosure.items() if x != e)
    assert [tuple(r) for r in sec.find("table", cls="disclosure").rows()] == renamed
    same = sorted(e for e in prob.events if prob.h(e) == e)
    assert f"Every other event is disclosed as itself: {', '.join(same)}." in sec.text()
    assert [h.text() for h in sec.find_all("h3")] == ["Stipulations", "Disclosure h", "Groups"]
    assert sec.find("table", cls="groups").rows() == [
        [g, "{" + ", ".join(sorted(vs)) + "}"] for g, vs in sorted(prob.groups.items())]


def test_problem_section_without_renaming_or_groups_and_with_a_filter():
    from synth.model.pgraph import PGraph
    W = PGraph.build({"a": ACT, "o": "obs"}, ["a"], [("a", "o", "go")])
    I = Filter.build(["i", "j"], ["i"], [("i", "j", "go")])
    prob = Problem(W, frozenset({"o"}), W, frozenset({"o"}), observer=I, scope="executed")
    tree = parse(report_html(prob, pictures=False))
    sec = section(tree, "problem")
    assert dict(sec.find("table", cls="problem").rows())["observer"] == "filter (2 states)"
    assert dict(sec.find("table", cls="problem").rows())["scope"] == "executed"
    assert not sec.find_all("table", cls="disclosure") and not sec.find_all("table", cls="groups")
    assert "Every event is disclosed as itself: go." in sec.text()
    assert _items(sec.find("ol", cls="stipulations")) == ["none"]
    pictures = section(tree, "pictures")
    assert [h.text() for h in pictures.find_all("h3")] == [
        "World W", "Plan P", "Divulged plan (D = plan)", "Observer filter I"]
    assert "D is P, drawn above." in pictures.text()
    assert len(pictures.find_all("table", cls="vertices")) == 3     # W, P, I


def test_pictures_and_legend(wheelchair_report, wheelchair):
    prob, rep = wheelchair_report
    pictures = section(parse(rep.html), "pictures")
    assert [h.text() for h in pictures.find_all("h3")] == [
        "World W", "Plan P", "Divulged plan (D = plan)"]
    assert len(pictures.find_all("figure")) == 2                    # D = P is not drawn again
    assert "D is P, drawn above." in pictures.text()
    expected = []
    for s in prob.stipulations:
        mine = [v for v in rep.check.violations if v.stipulation.text == s.text]
        if mine:
            k = len(set().union(*(v.estimate for v in mine)))
            expected.append(f"{s.text}: {len(mine)} violating estimate(s), {k} world vertices")
    assert len(expected) == 2
    assert _items(pictures.find("ul", cls="legend")) == expected
    world = section(parse(report_html(prob, "world", pictures=False)), "pictures")
    assert "D is W, drawn above." in world.text() and not world.find_all("figure")
    closure = section(parse(report_html(prob, "closure")), "pictures")
    assert len(closure.find_all("figure")) == 3 and "drawn above" not in closure.text()


def test_world_highlight_is_passed_to_the_picture(wheelchair_report, monkeypatch):
    import synth.files.display as display
    seen = []
    monkeypatch.setattr(display, "to_svg",
                        lambda G, title=None, highlight=None: seen.append(highlight) or None)
    prob, rep = wheelchair_report
    report_html(prob, find=rep.answer)
    marks = violation_highlight(rep.check, stipulation_colours(
        s.text for s in prob.stipulations))
    assert seen[0] == marks and marks
    assert all(h is None for h in seen[1:])


def _swatch_colour(node) -> str:
    return node.find("span", cls="swatch").attrs["style"].removeprefix("background:")


def test_one_colour_per_stipulation_across_the_page(wheelchair_report):
    """Legend, estimates and violations agree, in the problem's order of stipulations
    (the first violation, on guest_S, comes before the first on guest_M)."""
    prob, rep = wheelchair_report
    assert rep.check.violations[0].stipulation.text == "not only(guest_S)"
    tree = parse(rep.html)
    legend = {li.find("code").text(): _swatch_colour(li)
              for li in section(tree, "pictures").find("ul", cls="legend").find_all("li")}
    order = stipulation_colours(s.text for s in prob.stipulations)
    assert legend == {t: c for t, c in order.items() if t in legend}
    for tr in section(tree, "violations").find("tbody").find_all("tr"):
        cell = tr.find("td")
        assert _swatch_colour(cell) == legend[cell.text()]
    marked = 0
    for tr in section(tree, "estimates").find("tbody").find_all("tr"):
        cell = tr.find_all("td")[5]
        texts = [t for t in cell.text().split("\n") if t]
        swatches = [sw.attrs["style"].removeprefix("background:")
                    for sw in cell.find_all("span", cls="swatch")]
        assert swatches == [legend[t] for t in texts]
        marked += bool(texts)
    assert marked == len({v.state for v in rep.check.violations})


def test_violation_counts_per_stipulation(wheelchair):
    prob = load_problem(wheelchair / "problem.json")
    extra = Stipulation("not at_L_u", parse_formula("not at_L_u"))
    prob = prob.with_(stipulations=prob.stipulations + (extra,))
    rep = build_report(prob, pictures=False)
    items = _items(section(parse(rep.html), "problem").find("ol", cls="stipulations"))
    assert items[3] == "not at_L_u — violated (1×)"
    assert sum(v.stipulation.text == "not at_L_u" for v in rep.check.violations) == 1
    n = sum(v.stipulation.text == "not only(guest_M)" for v in rep.check.violations)
    assert items[0] == f"not only(guest_M) — violated ({n}×)"


def test_legend_and_captions_read_as_they_should(wheelchair_report, wheelchair):
    _, rep = wheelchair_report
    caption = section(parse(rep.html), "pictures").find("figcaption")
    assert outline(caption)[0] == ("Coloured: the world vertices in an estimate that violates "
                                   "a stipulation, one colour per stipulation (split when "
                                   "several).")
    prob = load_problem(wheelchair / "problem.json")
    caption = section(parse(report_html(prob, "closure")), "pictures").find("figcaption")
    assert caption.text() == "No estimate violates a stipulation: no world vertex is coloured."


def test_picture_options_reach_every_picture(wheelchair_report, wheelchair, monkeypatch):
    import synth.files.display as display
    monkeypatch.setattr(display, "to_svg", lambda G, **k: "<svg><g></g></svg>")
    prob, rep = wheelchair_report
    on = parse(report_html(prob, "closure", find=rep.answer))
    assert len(section(on, "pictures").find_all("figure")) == 3
    assert len(section(on, "find").find_all("figure")) == 1
    off = parse(report_html(prob, "closure", find=rep.answer, pictures=False))
    assert not off.find_all("figure")
    few = parse(report_html(prob, "closure", find=rep.answer, max_vertices=1))
    assert len(few.find_all("p", cls="picture-missing")) == 4
    I = Filter.build(["i"], ["i"], [("i", "i", "act")])
    filt = parse(report_html(prob.with_(observer=I), find=rep.answer, pictures=False,
                             max_vertices=0))
    assert not filt.find_all("figure")
    assert section(filt, "pictures").find_all("h3")[-1].text() == "Observer filter I"


def test_names_of_unnamed_problems_and_graphs(wheelchair):
    prob = load_problem(wheelchair / "problem.json")
    tree = parse(report_html(prob.with_(source=None), prob.plan, pictures=False))
    assert tree.find("title").text() == "synth report: problem"
    assert outline(tree.find("header"))[:2] == ["synth report",
                                                "Problem problem, D = the given p-graph."]


def test_bad_requests(wheelchair):
    prob = load_problem(wheelchair / "problem.json")
    with pytest.raises(InputError) as e:
        report_html(prob.with_(plan=None))
    assert str(e.value) == f"{prob.source}: plan: a report needs the problem's plan"
    with pytest.raises(InputError) as e:
        report_html(prob, find_options={"timeout": 1, "encoding": "sat"})
    assert str(e.value) == ("find_options: search options need find "
                            "(got ['encoding', 'timeout'])")


# ---------------------------------------------------------------- escaping

def test_every_odd_name_is_escaped(odd_problem):
    page = report_html(odd_problem, find=False)
    tree = parse(page)              # a name that broke out would unbalance the tags
    assert not tree.find_all("b"), "a vertex named <b>… must not become an element"
    text = tree.text()
    for name in (ODD, "o<1>", "g&'2", "go<&>", 's"een'):
        assert name in text, name
    assert "odd <&> problem.json" in tree.find("title").text()
    vertices = section(tree, "pictures").find("table", cls="vertices").rows()
    assert {r[0] for r in vertices} == set(ODD_PROBLEM["world"]["vertices"])
    est = section(tree, "estimates").find("table", cls="estimates").rows()
    assert est[0][3] == "{" + ODD + "}"
    stips = {r[0] for r in section(tree, "violations").find("table", cls="violations").rows()}
    assert stips == set(ODD_PROBLEM["stipulations"])


@pytest.mark.needs("dot")
def test_odd_names_in_the_pictures(odd_problem):
    tree = parse(report_html(odd_problem))
    svg = section(tree, "pictures").find("svg")
    labels = {t.text() for t in svg.find_all("text")}
    assert {ODD, "o<1>", "g&'2", "go<&>", 's"een'} <= labels


# ---------------------------------------------------------------- the highlight on W

@pytest.mark.needs("dot")
def test_world_picture_colours_exactly_the_violating_vertices(wheelchair_report):
    prob, rep = wheelchair_report
    colours = stipulation_colours(s.text for s in prob.stipulations)
    expected = {}
    for v in rep.check.violations:
        for w in v.estimate:
            expected.setdefault(w, set()).add(colours[v.stipulation.text])
    svg = section(parse(rep.html), "pictures").find("figure").find("svg")
    got = {}
    for g in svg.find_all("g", cls="node"):
        fills = {n.attrs["fill"] for n in g.iter() if n.attrs.get("fill") in PALETTE}
        if fills:
            got[g.find("text").text()] = fills
    assert got == expected
    legend = section(parse(rep.html), "pictures").find("ul", cls="legend").text()
    assert "not only(guest_M)" in legend and "any(yard)" not in legend


@settings(max_examples=40, deadline=None)
@given(W=pgraphs(max_vertices=6, state_determined=True, acyclic=True, initial_type=ACT),
       picks=st.lists(st.lists(st.integers(0, 5), min_size=1, max_size=3), min_size=1,
                      max_size=3))
def test_highlight_is_the_union_of_violating_estimates(W, picks):
    """Law: w gets the colour of stipulation s iff w is in an estimate violating s.

    Oracle: 'not only(S)' fails on E iff E ⊆ S, evaluated on the estimates
    directly (no formula code)."""
    sets = [sorted({W.vertices[i % len(W.vertices)] for i in p}) for p in picks]
    texts = [f"not only({{{', '.join(s)}}})" for s in sets]
    prob = Problem(W, frozenset(), W, frozenset(),
                   stipulations=tuple(Stipulation(t, parse_formula(t)) for t in texts))
    result = check(prob, W)
    colours = stipulation_colours(texts)
    marks = violation_highlight(result, colours)
    expected = {}
    for o in result.observer_states:
        for t, s in zip(texts, sets):
            if o.estimate <= set(s):
                for w in o.estimate:
                    expected.setdefault(w, set()).add(colours[t])
    assert {w: set(c) for w, c in marks.items()} == expected
    order = list(colours.values())
    for cs in marks.values():          # always in the stipulations' order
        assert list(cs) == sorted(set(cs), key=order.index)


# ---------------------------------------------------------------- without Graphviz, big graphs

def test_without_graphviz_the_page_says_so_and_keeps_the_tables(wheelchair, monkeypatch):
    monkeypatch.setattr(shutil, "which", lambda name: None)
    prob = load_problem(wheelchair / "problem.json")
    tree = parse(report_html(prob, ["closure"]))
    pictures = section(tree, "pictures")
    assert not tree.find_all("svg")
    notes = pictures.find_all("p", cls="picture-missing")
    assert len(notes) == 3                                          # W, P, D = P*
    assert {p.text() for p in notes} == {
        "Graphviz's dot is not installed (Debian: apt-get install graphviz), so there is no "
        "picture; the tables list the graph."}
    assert all("open" in d.attrs for d in pictures.find_all("details", cls="graph-tables"))
    assert len(pictures.find("table", cls="vertices").rows()) == len(prob.world.vertices)


@pytest.mark.needs("dot")
def test_graphs_above_the_limit_are_listed_not_drawn(wheelchair):
    prob = load_problem(wheelchair / "problem.json")
    tree = parse(report_html(prob, max_vertices=10))
    pictures = section(tree, "pictures")
    notes = pictures.find_all("p", cls="picture-missing")
    n = len(prob.world.vertices)
    assert n > 10 >= len(prob.plan.vertices)
    assert len(notes) == 1                                                   # W, not P
    assert notes[0].text() == (f"{n} vertices are too many to draw (at most 10); the tables "
                               "list them.")
    assert len(pictures.find("table", cls="vertices").rows()) == n


def test_divulged_file_and_union(wheelchair):
    prob = load_problem(wheelchair / "problem-quiet-yard.json")
    rep = build_report(prob, ["decoy-quiet-yard.json", "plan"], pictures=False)
    assert rep.check.ok        # MODEL §7: the plan hidden among the decoy holds
    assert "D = decoy-quiet-yard.json ⊎ plan" in parse(rep.html).find("header").text()
    D = load_pgraph(wheelchair / "decoy-quiet-yard.json")
    rep2 = build_report(prob, D, pictures=False)
    assert "the given p-graph" in parse(rep2.html).find("header").text()


def test_output_path_checks(tmp_path):
    assert check_output(tmp_path / "r.html") == tmp_path / "r.html"
    with pytest.raises(InputError) as e:
        check_output(tmp_path / "nope" / "r.html")
    assert str(e.value) == (f"-o/--output: the folder to write the report in does not exist "
                            f"(got '{tmp_path / 'nope' / 'r.html'}')")
    with pytest.raises(InputError) as e:
        check_output(tmp_path)
    assert str(e.value) == (f"-o/--output: is a directory; give the name of the HTML file to "
                            f"write (got '{tmp_path}')")


def test_the_page_is_utf8_whatever_the_locale(tmp_path):
    import subprocess
    import sys
    out = tmp_path / "r.html"
    import synth
    here = str(Path(synth.__file__).resolve().parent.parent)     # the synth this test imports
    env = {**os.environ, "LC_ALL": "C", "LANG": "C", "PYTHONUTF8": "0",
           "PYTHONCOERCECLOCALE": "0", "PYTHONPATH": here}
    code = ("import sys, locale; from synth.files.report import write_report; "
            "write_report('\\u00e9 \\u2260 e', sys.argv[1]); "
            "print(locale.getpreferredencoding(False))")
    done = subprocess.run([sys.executable, "-c", code, str(out)], env=env, capture_output=True,
                          text=True)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip().lower() in ("ansi_x3.4-1968", "ascii", "us-ascii"), \
        "the test needs an ASCII locale"
    assert out.read_bytes() == "é ≠ e".encode("utf-8")


def test_write_report(tmp_path, monkeypatch):
    out = write_report("<p>é ≠ e</p>", tmp_path / "r.html")
    assert out == tmp_path / "r.html"
    assert out.read_bytes() == "<p>é ≠ e</p>".encode("utf-8")
    with pytest.raises(InputError, match="does not exist"):
        write_report("x", tmp_path / "nope" / "r.html")

    def refuse(self, *a, **k):
        raise PermissionError(13, "Permission denied")
    monkeypatch.setattr(Path, "write_text", refuse)
    with pytest.raises(InputError) as e:
        write_report("x", tmp_path / "r2.html")
    assert str(e.value) == f"{tmp_path / 'r2.html'}: cannot write the report: Permission denied"


# ---------------------------------------------------------------- the command

@pytest.fixture
def run(wheelchair, monkeypatch):
    monkeypatch.chdir(wheelchair)
    runner = CliRunner()
    return lambda *args: runner.invoke(app, [str(a) for a in args], catch_exceptions=False)


def test_cli_help_documents_the_options(run):
    r = run("report", "--help")
    assert r.exit_code == 0
    for opt in ("--output", "--divulged", "--find", "--timeout", "--encoding", "--max-states",
                "--solver", "--plausible", "--allow-equal", "--json"):
        assert opt in r.stdout


def test_cli_writes_the_report(run, tmp_path):
    out = tmp_path / "report.html"
    r = run("report", "problem.json", "-o", out, "--find", "--timeout", "60")
    assert r.exit_code == 0, r.output
    assert f"wrote {out}" in r.stdout and "violated" in r.stdout and "found" in r.stdout
    tree = parse(out.read_text(encoding="utf-8"))
    assert [s.attrs["id"] for s in tree.find_all("section")] == SECTIONS
    assert "found" in section(tree, "find").text()


def test_cli_json_and_divulged(run, tmp_path):
    out = tmp_path / "r.html"
    r = run("report", "problem.json", "-o", out, "--divulged", "world", "--json")
    assert r.exit_code == 0, r.output
    assert json.loads(r.stdout) == {"output": str(out), "ok": True, "violations": 0,
                                    "find": None}
    assert "D = world" in out.read_text(encoding="utf-8")


@pytest.mark.parametrize("where", ["missing-folder", "directory"])
def test_cli_checks_the_output_before_any_work(run, tmp_path, where):
    out = tmp_path / "nope" / "r.html" if where == "missing-folder" else tmp_path
    r = run("report", "no-such-problem.json", "-o", out, "--find")
    assert r.exit_code == 2
    assert "-o/--output" in r.stderr and str(out) in r.stderr
    assert "no-such-problem" not in r.stderr and "Traceback" not in r.output


@pytest.mark.parametrize("args, needle", [
    (["--timeout", "5"], "--timeout"),
    (["--encoding", "ilp"], "--encoding"),
    (["--plausible"], "--plausible"),
    (["--divulged", "nope.json"], "nope.json"),
    (["--find", "--solver", "nosuch"], "--solver"),
])
def test_cli_bad_input_exits_2_and_writes_nothing(run, tmp_path, args, needle):
    out = tmp_path / "r.html"
    r = run("report", "problem.json", "-o", out, *args)
    assert r.exit_code == 2, r.output
    assert needle in r.stderr and "Traceback" not in r.output
    assert not out.exists()


# ---------------------------------------------------------------- in a real browser

def test_the_browser_is_found_from_the_environment(monkeypatch, tmp_path):
    monkeypatch.setenv("SYNTH_CHROMIUM", str(tmp_path / "none"))
    assert chromium.browser() is None
    exe = tmp_path / "chrome"
    exe.write_text("#!/bin/sh\n")
    exe.chmod(0o755)
    monkeypatch.setenv("SYNTH_CHROMIUM", str(exe))
    assert chromium.browser() == str(exe)


PROBE = """({
  sections: Array.from(document.querySelectorAll('main > section')).map(s => s.id),
  svgs: Array.from(document.querySelectorAll('figure svg')).map(s => {
    const r = s.getBoundingClientRect(); return [r.width, r.height]; }),
  fills: Array.from(document.querySelectorAll('#pictures figure svg [fill]'))
    .map(e => e.getAttribute('fill')),
  violations: document.querySelectorAll('#violations table.violations tbody tr').length,
  overflow: document.documentElement.scrollWidth > window.innerWidth,
})"""


def _pixels(png: bytes):
    from matplotlib.image import imread
    return imread(_io.BytesIO(png), format="png")


@pytest.mark.needs("chromium")
@pytest.mark.parametrize("which", ["wheelchair", "odd"])
def test_the_page_in_headless_chromium(which, wheelchair_report, odd_problem, tmp_path):
    import numpy as np
    if which == "wheelchair":
        page, violations = wheelchair_report[1].html, len(wheelchair_report[1].check.violations)
    else:
        page, violations = report_html(odd_problem), 2
    path = tmp_path / "report.html"
    path.write_text(page, encoding="utf-8")
    url = path.as_uri()
    got = chromium.load(url, PROBE, width=1200, height=900)

    assert got.requests == [url], "the page loads nothing but itself"
    assert got.failed == [] and got.exceptions == [] and got.console == []
    assert [e for e in got.log if e[0] == "error"] == []
    v = got.value
    assert v["sections"] == SECTIONS and v["violations"] == violations
    assert not v["overflow"], "nothing is wider than the window"
    if HAVE_DOT:
        assert len(v["svgs"]) >= 2 and all(w > 50 and h > 30 for w, h in v["svgs"])
        assert PALETTE[0] in v["fills"] and PALETTE[1] in v["fills"]
    else:
        assert v["svgs"] == []

    png = got.screenshot
    assert png[:8] == b"\x89PNG\r\n\x1a\n"
    img = _pixels(png)[..., :3]
    assert img.shape[1] == 1200 and img.shape[0] > 900, "the whole page, not the window"
    ink = (img < 0.9).any(axis=2).mean()
    assert ink > 0.02, f"the page looks blank ({ink:.1%} ink)"
    rgb = (img * 255).round().astype(np.int64)
    colours = set(np.unique((rgb[..., 0] << 16) | (rgb[..., 1] << 8) | rgb[..., 2]).tolist())
    assert len(colours) > 50
    assert int(PALETTE[0][1:], 16) in colours, "the first violation colour is drawn"
