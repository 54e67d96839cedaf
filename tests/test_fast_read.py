"""The array reader of p-graph files agrees with the reference reader (MODEL §5).

On every valid file it reads (any layout, single labels and label lists,
groups, declared alphabets) it gives the reference's graph; on a damaged
file it either declines (None: the reference then names the fault) or, if
the damage left a valid file, gives the reference's graph: it never accepts
a file the reference refuses.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from typer.testing import CliRunner

import synth.files.io as io
from synth.cli import app
from synth.errors import InputError
from synth.files.fast_read import pgraph_arrays
from synth.files.io import pgraph_from_json, read_json
from synth.model.arrays import ArrayPGraph
from synth.model.json_form import pgraph_to_json

from tests.strategies import pgraphs
from tests.test_arrays import same_graph

SETTINGS = settings(max_examples=120, deadline=None,
                    suppress_health_check=[HealthCheck.too_slow,
                                           HealthCheck.function_scoped_fixture])


def reference(path):
    """The reference reader, without the array path."""
    return pgraph_from_json(read_json(path), file=str(path))


@st.composite
def documents(draw):
    g = draw(pgraphs(max_vertices=7, actions=("a", "go", "b c"), observations=("x", "y")))
    doc = pgraph_to_json(g)
    if draw(st.booleans()):
        doc["groups"] = {"yard": sorted(draw(st.sets(st.sampled_from(g.vertices), max_size=3))),
                         "empty": []}
    if draw(st.booleans()):
        doc["actions"] = sorted(g.actions | {"spare"})
    if draw(st.booleans()):
        doc["observations"] = sorted(g.observations)
    if draw(st.booleans()):       # groups by blocks, as import-pddl writes them (MODEL §5)
        blocks = draw(st.lists(st.lists(st.sampled_from(g.vertices), max_size=3), max_size=4))
        doc["blocks"] = blocks
        doc["block_groups"] = {"none": []}
        if blocks:
            doc["block_groups"]["at_x"] = draw(st.lists(st.integers(0, len(blocks) - 1),
                                                        max_size=4))
    if draw(st.booleans()):       # some labels as one-element lists, some repeated
        doc["edges"] = [[u, v, [ls] if isinstance(ls, str) else ls + ls[:1]]
                        for u, v, ls in doc["edges"]]
    keys = draw(st.permutations(sorted(doc)))
    indent = draw(st.sampled_from([None, 1, 2]))
    return json.dumps({k: doc[k] for k in keys}, indent=indent)


@SETTINGS
@given(documents())
def test_valid_files_read_as_the_reference_reads_them(tmp_path, text):
    path = tmp_path / "g.json"
    path.write_text(text)
    arrays = pgraph_arrays(path, min_bytes=0)
    assert arrays is not None
    same_graph(ArrayPGraph(arrays), reference(path))


DAMAGE = ["", " ", "\"", ",", "[", "]", "{", "}", ":", "1", "\\n", "\\\"", "é", "null", "\t",
          "\"a0\"", "\"act\"", "\"obs\"", "\"edges\":[]", "\x01", "0", "9", "-1", "1.0",
          "true", "NaN", "\"yard\"", "\"blocks\":[]"]


@SETTINGS
@given(documents(), st.data())
def test_damaged_files_are_declined_or_read_alike(tmp_path, text, data):
    for _ in range(data.draw(st.integers(1, 3))):
        i = data.draw(st.integers(0, len(text)))
        j = data.draw(st.integers(i, min(len(text), i + 6)))
        text = text[:i] + data.draw(st.sampled_from(DAMAGE)) + text[j:]
    path = tmp_path / "g.json"
    path.write_text(text, encoding="utf-8")
    arrays = pgraph_arrays(path, min_bytes=0)
    if arrays is None:
        return
    try:
        ref = reference(path)
    except InputError as err:
        pytest.fail(f"the array reader accepted what the reference refuses: {err}")
    same_graph(ArrayPGraph(arrays), ref)


@pytest.mark.parametrize("text", [
    '{"vertices": {"a": "act", "a": "obs"}, "initial": ["a"], "edges": []}',
    '{"vertices": {"a": "act"}, "initial": ["a"], "edges": [], "edges": []}',
    '{"vertices": {"a": "act", "o": "obs"}, "initial": ["a"], "edges": [["a", "o", []]]}',
    '{"vertices": {"a": "act", "o": "obs"}, "initial": ["a"], "edges": [["a", "a", "x"]]}',
    '{"vertices": {"a": "act", "o": "obs"}, "initial": ["a", "o"], "edges": []}',
    '{"vertices": {"a": "act", "o": "obs"}, "initial": ["z"], "edges": []}',
    '{"vertices": {"a": "act", "o": "obs"}, "initial": ["a"], "edges": [["a", "o", "x"], '
    '["o", "a", "x"]]}',
    '{"vertices": {"a": "act", "o": "obs"}, "initial": ["a"], "edges": [["a", "o", "x"]], '
    '"actions": ["y"]}',
    '{"vertices": {"a": "act", "o": "obs"}, "initial": ["a"], "edges": [], '
    '"groups": {"g": ["a"], "g": ["o"]}}',
    '{"vertices": {"a": "act"}, "initial": ["a"], "edges": [], "groups": {"g": ["q"]}}',
    '{"vertices": {"a": "act"}, "initial": ["a"], "edges": [], "extra": 1}',
    '{"vertices": {"a": "act"}, "initial": ["a"], "edges": [], "actions": [1]}',
    '{"vertices": {"a": "ACT"}, "initial": ["a"], "edges": []}',
    '{"vertices": {}, "initial": [], "edges": []}',
    '{"vertices": {"a": "act"}, "initial": ["a"]}',
    '{"vertices": {"a": "act"}, "initial": ["a"], "edges": []}{"x": 1}',
    '{"vertices": {"a": "act", "o": "obs"}, "initial": ["a"], "edges": [["a", "o", "x", "y"]]}',
    '{"vertices": {"a": "act", "o": "obs"}, "initial": ["a"], "edges": [["a", "o", "x"]], '
    '"actions": ["x"], "observations": ["x"]}',
    *('{"vertices": {"a": "act", "o": "obs"}, "initial": ["a"], "edges": [], ' + blocks + '}'
      for blocks in [
          '"blocks": [["a"]], "block_groups": {"g": [1]}',
          '"blocks": [["a"]], "block_groups": {"g": [-1]}',
          '"blocks": [["a"]], "block_groups": {"g": [true]}',
          '"blocks": [["a"]], "block_groups": {"g": [0.0]}',
          '"blocks": [["a"]], "block_groups": {"g": [NaN]}',
          '"blocks": [["a"]], "block_groups": {"g": 0}',
          '"blocks": [["a"]], "block_groups": {"g": [0], "g": [0]}',
          '"blocks": [["a"]], "block_groups": [0]',
          '"blocks": [["z"]], "block_groups": {}',
          '"blocks": [[""]]',
          '"blocks": [[1]]',
          '"blocks": ["a"]',
          '"blocks": [[["a"]]]',
          '"blocks": {"a": 0}',
          '"block_groups": {"g": [0]}',
          '"blocks": [["a"]], "block_groups": {"g": [0]}, "groups": {"g": ["o"]}',
          '"blocks": [["a"]], "block_groups": {"g": [1234567890123]}',
          '"blocks": [["a"]], "block_groups": {"g": [0]}, "actions": [1]',
          '"blocks": [["a"]], "block_groups": {"g": [0]}, "initial": 1',
      ]),
])
def test_faults_are_left_to_the_reference(tmp_path, text):
    path = tmp_path / "g.json"
    path.write_text(text)
    with pytest.raises(InputError):
        reference(path)
    assert pgraph_arrays(path, min_bytes=0) is None


def test_small_files_are_left_to_the_reference(tmp_path, monkeypatch):
    import synth.files.io as io
    from synth.files.io import load_pgraph
    path = tmp_path / "g.json"
    path.write_text('{"vertices": {"a": "act"}, "initial": ["a"], "edges": []}')
    assert pgraph_arrays(path, min_bytes=1 << 20) is None
    assert not isinstance(load_pgraph(path), ArrayPGraph)
    monkeypatch.setattr(io, "ARRAY_READ_BYTES", 0)
    assert isinstance(load_pgraph(path), ArrayPGraph)


@SETTINGS
@given(documents())
def test_array_graphs_are_written_as_the_reference_writes_them(tmp_path, text):
    from synth.files.fast_write import pgraph_text
    from synth.files.writing import json_text
    from synth.model.ops import product, sde
    path = tmp_path / "g.json"
    path.write_text(text)
    g = ArrayPGraph(pgraph_arrays(path, min_bytes=0))
    d = sde(g)
    for h in (g, d, product(d, d)):
        assert isinstance(h, ArrayPGraph)
        assert pgraph_text(h) == json_text(pgraph_to_json(h))


def _read_alternating(tmp_path, names, edges, every):
    """Write a graph of ``names`` (act, obs, act, ...), ``edges`` and the group of every
    ``every``-th name; read it fast (it must not decline) and compare with the reference."""
    doc = {"vertices": {v: ("act" if i % 2 == 0 else "obs") for i, v in enumerate(names)},
           "initial": [names[0]], "edges": edges, "groups": {"g": names[::every]}}
    path = tmp_path / "g.json"
    path.write_text(json.dumps(doc, indent=1))
    arrays = pgraph_arrays(path, min_bytes=0)
    assert arrays is not None
    same_graph(ArrayPGraph(arrays), reference(path))
    return arrays


@pytest.mark.parametrize("labels, width", [(70, 3), (2, 30), (5, 9)])
def test_many_labels_and_long_names(tmp_path, labels, width):
    """More distinct labels than are found by comparison (72 > 64 with ``labels`` 70);
    names of several words."""
    names = [f"{'v' * width}{i}" for i in range(40)]
    edges = [[names[i], names[i + 1], [f"e{(3 * i + k) % labels}" for k in range(1, 4)]]
             for i in range(0, 39, 2)]
    edges += [[names[i + 1], names[(i + 2) % 40], f"o{i % labels}"] for i in range(0, 39, 2)]
    arrays = _read_alternating(tmp_path, names, edges, 7)
    assert (len(arrays.labels) > 64) == (labels > 64)


def test_names_of_mixed_widths(tmp_path):
    """Names of one word beside names of three: a short name's missing words are zero,
    whatever bytes follow it in the file, so it is found wherever it occurs."""
    names = [f"{'w' * (17 * (i % 2))}{i}" for i in range(30)]
    edges = [[names[i], names[i + 1], "go" if i % 2 == 0 else "see"] for i in range(29)]
    _read_alternating(tmp_path, names, edges, 3)


def test_a_file_of_several_chunks_with_tabs(tmp_path):
    """A file of more than 2 MiB is scanned in chunks: strings that a chunk boundary cuts
    and tabs between tokens are read as the reference reads them."""
    names = [f"{'n' * 100}{i:06d}" for i in range(12_000)]
    edges = [[names[i], names[i + 1], "go" if i % 2 == 0 else "see"]
             for i in range(len(names) - 1)]
    doc = {"vertices": {v: ("act" if i % 2 == 0 else "obs") for i, v in enumerate(names)},
           "initial": [names[0]], "edges": edges}
    path = tmp_path / "g.json"
    path.write_text(json.dumps(doc, indent="\t"))
    assert path.stat().st_size > 2 << 20
    arrays = pgraph_arrays(path, min_bytes=0)
    assert arrays is not None
    same_graph(ArrayPGraph(arrays), reference(path))


def test_escaped_names_are_left_to_the_reference(tmp_path):
    """``\\u0062`` is the name ``b`` to JSON: a file with escapes is declined (the reference
    reads it), never read with the escape as part of a name."""
    path = tmp_path / "g.json"
    path.write_text('{"vertices": {"a": "act", "\\u0062": "obs"}, "initial": ["a"], '
                    '"edges": [["a", "\\u0062", "go"]]}')
    assert set(reference(path).vertices) == {"a", "b"}
    assert pgraph_arrays(path, min_bytes=0) is None


def test_a_pddl_world_reads_as_the_reference_reads_it(tmp_path, monkeypatch):
    """A world of ``import-pddl`` (blocks and block groups, names of several words, one
    label per edge) is read by the array reader, with the reference's groups."""
    pddl = Path(__file__).resolve().parent.parent / "synth" / "examples" / "pddl" / "home"
    out = tmp_path / "home"
    result = CliRunner().invoke(app, ["import-pddl", str(pddl / "domain.pddl"),
                                      str(pddl / "problem.pddl"), "-o", str(out)])
    assert result.exit_code == 0, result.output
    path = out / "world.json"
    assert "block_groups" in json.loads(path.read_text())
    arrays = pgraph_arrays(path, min_bytes=0)
    assert arrays is not None and arrays.groups
    same_graph(ArrayPGraph(arrays), reference(path))
    monkeypatch.setattr(io, "ARRAY_READ_BYTES", 0)
    assert isinstance(io.load_pgraph(path), ArrayPGraph)
