"""synth.files.render: DOT text and real Graphviz pictures."""

import re
import shutil
import subprocess

import pytest

from synth.errors import InputError
from synth.model.pgraph import ACT, OBS, Filter, PGraph
from synth.files.render import dot_quote, render, to_dot



def small() -> PGraph:
    return PGraph.build({"a": ACT, "o": OBS, "b": ACT}, ["a"],
                        [("a", "o", ["stay", "go"]), ("o", "b", "ok"), ("b", "o", "go")])


def node_lines(text: str) -> dict[str, str]:
    """label → the attribute text of each declared vertex node."""
    out = {}
    for m in re.finditer(r'^\s*(n\d+) \[label="((?:[^"\\]|\\.)*)", (.*)\];$', text, re.M):
        out[m.group(2)] = m.group(3)
    return out


def test_shapes_act_box_obs_circle():
    text = to_dot(small())
    nodes = node_lines(text)
    assert set(nodes) == {"a", "o", "b"}
    assert "shape=box" in nodes["a"] and "shape=box" in nodes["b"]
    assert "shape=circle" in nodes["o"]
    assert text.startswith("digraph ") and text.rstrip().endswith("}")


def test_edge_labels_sorted_and_joined():
    text = to_dot(small())
    assert 'n0 -> n1 [label="go, stay"];' in text
    assert 'n1 -> n2 [label="ok"];' in text
    assert 'n2 -> n1 [label="go"];' in text


def test_initial_vertices_get_an_arrow_from_an_invisible_point():
    g = PGraph.build({"a": ACT, "c": ACT, "o": OBS}, ["a", "c"], [("a", "o", "x"), ("c", "o", "x")])
    text = to_dot(g)
    inits = re.findall(r"^\s*(init\d+) \[(.*)\];$", text, re.M)
    assert len(inits) == 2
    for name, attrs in inits:
        assert "shape=point" in attrs and "style=invis" in attrs
    assert re.search(r"^\s*init\d+ -> n0;$", text, re.M)
    assert re.search(r"^\s*init\d+ -> n1;$", text, re.M)
    assert not re.search(r"^\s*init\d+ -> n2;$", text, re.M)


def test_odd_names_are_escaped():
    odd = 'say "hi"\\ {x} -> y; [z]'
    g = PGraph.build({odd: ACT, "o\nline": OBS}, [odd], [(odd, "o\nline", 'lab"el')])
    text = to_dot(g)
    assert dot_quote(odd) in text
    assert r'"say \"hi\"\\ {x} -> y; [z]"' in text
    assert r'"o\nline"' in text
    assert r'[label="lab\"el"]' in text
    # node ids stay synthetic, so no name leaks outside a quoted string
    for line in text.splitlines()[4:-1]:
        unquoted = re.sub(r'"(?:[^"\\]|\\.)*"', '""', line)
        assert "hi" not in unquoted and "line" not in unquoted


def test_non_string_vertex_ids_use_io_names():
    g = PGraph.build({("a", 1): ACT, frozenset({"x", "y"}): OBS}, [("a", 1)],
                     [(("a", 1), frozenset({"x", "y"}), "go")])
    from synth.files.io import vertex_names
    names = vertex_names(g)
    nodes = node_lines(to_dot(g))
    assert set(nodes) == set(names.values())


def test_filter_vertices_are_ellipses():
    f = Filter.build(["i", "j"], ["i"], [("i", "j", "x"), ("j", "j", ["y", "x"])])
    text = to_dot(f)
    nodes = node_lines(text)
    assert all("shape=ellipse" in attrs for attrs in nodes.values())
    assert 'label="x, y"' in text


def test_title_and_highlight():
    text = to_dot(small(), title='D "one"', highlight={"o"})
    assert r'label="D \"one\""' in text
    assert "fillcolor" in node_lines(text)["o"]
    assert "fillcolor" not in node_lines(text)["a"]


def test_output_repeats():
    assert to_dot(small()) == to_dot(small())


def test_render_dot_writes_the_text(tmp_path):
    out = tmp_path / "g.dot"
    render(small(), out)
    assert out.read_text(encoding="utf-8") == to_dot(small())


def test_render_unknown_extension(tmp_path):
    with pytest.raises(InputError, match=r"\.svg, \.png or \.dot") as e:
        render(small(), tmp_path / "g.gif")
    assert "g.gif" in str(e.value)


def test_render_without_dot_says_how_to_install(tmp_path, monkeypatch):
    monkeypatch.setattr(shutil, "which", lambda name: None)
    with pytest.raises(InputError, match="apt-get install graphviz"):
        render(small(), tmp_path / "g.svg")
    assert not (tmp_path / "g.svg").exists()


def test_render_reports_a_failing_dot(tmp_path, monkeypatch):
    def failing(*args, **kwargs):
        return subprocess.CompletedProcess(args, 3, b"", b"Error: syntax error in line 1")
    monkeypatch.setattr(shutil, "which", lambda name: "/usr/bin/dot")
    monkeypatch.setattr(subprocess, "run", failing)
    with pytest.raises(InputError, match="syntax error"):
        render(small(), tmp_path / "g.png")


@pytest.mark.needs("dot")
@pytest.mark.parametrize("suffix", [".svg", ".png"])
def test_real_render(tmp_path, suffix, wheelchair):
    from synth.files.io import load_pgraph
    world = load_pgraph(wheelchair / "world-quiet-yard.json")
    odd = PGraph.build({'a "q"\\': ACT, "o{}": OBS}, ['a "q"\\'], [('a "q"\\', "o{}", "x")])
    for name, g in (("world", world), ("odd", odd), ("filter", Filter.build(["i"], ["i"], []))):
        out = tmp_path / f"{name}{suffix}"
        render(g, out)
        data = out.read_bytes()
        if suffix == ".svg":
            assert data.lstrip().startswith(b"<?xml") or b"<svg" in data[:500]
            assert b"</svg>" in data
        else:
            assert data[:8] == b"\x89PNG\r\n\x1a\n"
    svg = (tmp_path / f"world{suffix}").read_bytes()
    if suffix == ".svg":
        assert b"at_L_u" in svg and b"check_M" in svg
        assert b"<polygon" in svg and b"<ellipse" in svg     # boxes and circles


def test_highlight_mapping_fills_stripes_and_wedges():
    g = PGraph.build({"a": ACT, "o": OBS, "b": ACT, "p": OBS}, ["a"],
                     [("a", "o", "go"), ("o", "b", "ok"), ("b", "p", "go")])
    nodes = node_lines(to_dot(g, highlight={"a": "#ff0000", "o": ["red", "blue"],
                                            "b": ("red", "blue", "green"), "p": ()}))
    assert nodes["a"].endswith('style=filled, fillcolor="#ff0000"')
    assert nodes["o"].endswith('style=wedged, fillcolor="red:blue"')       # a circle
    assert nodes["b"].endswith('style=striped, fillcolor="red:blue:green"')  # a box
    assert "fill" not in nodes["p"]                                          # no colour
    f = Filter.build(["i", "j"], ["i"], [("i", "j", "x")])
    assert node_lines(to_dot(f, highlight={"i": ["c", "d"]}))["i"].endswith(
        'style=wedged, fillcolor="c:d"')                                    # an ellipse
    # an iterable keeps the single default colour; a colour with a quote stays quoted
    assert node_lines(to_dot(g, highlight=["a"]))["a"].endswith('fillcolor="#ffd27f"')
    assert node_lines(to_dot(g, highlight={"a": 'x"y'}))["a"].endswith(r'fillcolor="x\"y"')


def test_to_svg_without_dot_is_none(monkeypatch):
    from synth.files.render import to_svg
    monkeypatch.setattr(shutil, "which", lambda name: None)
    assert to_svg(small()) is None


@pytest.mark.needs("dot")
def test_to_svg_draws_the_highlight():
    from synth.files.render import to_svg
    svg = to_svg(small(), highlight={"a": ["#123456", "#654321"], "o": "#abcdef"})
    assert svg.lstrip().startswith("<?xml") and svg.rstrip().endswith("</svg>")
    for colour in ("#123456", "#654321", "#abcdef"):
        assert f'fill="{colour}"' in svg
    assert "<title>T&lt;</title>" in to_svg(small(), title="T<")


def test_render_passes_title_and_highlight(tmp_path):
    out = tmp_path / "g.dot"
    render(small(), out, title="T<", highlight={"a": ["red", "blue"]})
    assert out.read_text(encoding="utf-8") == to_dot(small(), title="T<",
                                                     highlight={"a": ["red", "blue"]})


def test_render_errors_name_the_path(tmp_path, monkeypatch):
    bad = tmp_path / "g.gif"
    with pytest.raises(InputError) as e:
        render(small(), bad)
    assert e.value.key == "output" and e.value.value == str(bad)
    assert e.value.message == "unknown picture format; the output must end in .svg, .png or .dot"
    missing = tmp_path / "nope" / "g.dot"
    with pytest.raises(InputError) as e:
        render(small(), missing)
    assert e.value.file == str(missing)
    assert e.value.message.startswith("cannot write the picture: No such file")
    monkeypatch.setattr(shutil, "which", lambda name: "/usr/bin/dot")
    monkeypatch.setattr(subprocess, "run", lambda *a, **k: subprocess.CompletedProcess(
        a, 3, b"", b"Error: bad"))
    with pytest.raises(InputError) as e:
        render(small(), tmp_path / "g.svg")
    assert e.value.file == str(tmp_path / "g.svg")
