"""The documentation's examples are tests (tests/docs.py): a wrong one fails with its
file and line; times are masked, ``...`` elides, ``<!-- exit: N -->`` sets exit codes."""

import pytest
from sybil.example import SybilFailure

from tests.docs import examples

DOC = '''# A page

```console
$ synth solves examples/wheelchair/problem.json
yes: the plan solves the problem
```

<!-- exit: 1 0 -->
```console
$ synth check examples/wheelchair/problem.json \\
    --divulged plan | tail -1; false
violated: 10 violations
$ synth find-divulged examples/wheelchair/problem-quiet-yard.json -o D.json
any size: 12 knowledge nodes explored, found in 9.99 s
...
 seconds   12.5
 verified  yes
...
wrote D...
```

```console
$ synth solves examples/wheelchair/problem.json
no: it does not
```

```console
$ synth check examples/wheelchair/problem.json
holds
```

```python
>>> import synth
>>> synth.load_problem("examples/wheelchair/problem.json").observer.name
'world'
```

```json
{"vertices": {"a0": "act", "o1": "obs"}, "initial": ["a0"], "edges": [["a0", "o1", "go"]]}
```

```json
{"vertices": {"a0": "act"}, "initial": ["a0"], "edges": [["a0", "a0", "go"]]}
```

```json
{"reveals": ["at"],}
```

```sh
synth this-is-not-run
```
'''


@pytest.fixture(scope="module")
def outcomes(tmp_path_factory):
    """(line, failure text or None) of every example of DOC."""
    folder = tmp_path_factory.mktemp("doc")
    (folder / "page.md").write_text(DOC, encoding="utf-8")
    sybil = examples(["page.md"], folder)
    document = sybil.parse(folder / "page.md")
    sybil.setup(document.namespace)
    try:
        found = []
        for example in document:
            try:
                example.evaluate()
                found.append((example.line, None))
            except SybilFailure as failure:       # a session's or a doctest's
                found.append((example.line, str(failure)))
        return found
    finally:
        sybil.teardown(document.namespace)


def test_each_block_is_one_example_and_sh_blocks_are_not_run(outcomes):
    assert [line for line, _ in outcomes] == [3, 9, 22, 27, 33, 34, 38, 42, 46]


def test_good_sessions_pass_with_times_masked_elisions_and_exit_codes(outcomes):
    assert outcomes[0][1] is None and outcomes[1][1] is None


def test_a_wrong_output_fails_with_file_line_and_both_texts(outcomes):
    failure = outcomes[2][1]
    assert "page.md, line 22" in failure
    assert "expected:\nno: it does not\ngot:\nyes: the plan solves the problem" in failure


def test_a_wrong_exit_code_fails(outcomes):
    assert "exit code 1, expected 0" in outcomes[3][1]


def test_a_json_example_must_parse_and_a_graph_must_load(outcomes):
    assert outcomes[6][1] is None
    wrong_graph = outcomes[7][1]
    assert "page.md, line 42" in wrong_graph and "must join an 'act' and an 'obs'" in wrong_graph
    assert "Expecting property name" in outcomes[8][1]


def test_a_wrong_python_example_fails(outcomes):
    assert outcomes[4][1] is None
    assert "'world'" in outcomes[5][1] and "'perfect'" in outcomes[5][1]
