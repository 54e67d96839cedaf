"""Files: p-graphs, filters and problems as JSON (MODEL §5).

Reading validates everything before anything is built: an unknown key, an
unknown vertex, a mistyped edge, an event that is both an action and an
observation, a malformed stipulation, a value beyond the limits of
:mod:`synth.files.limits` are :class:`~synth.errors.InputError`\\ s that name
the file, the key (``edges[3]``, ``vertices.a0``, ``groups.yard``,
``stipulations[1]``) and the offending value; nothing is half-loaded.
Indices in keys are 0-based positions in the JSON lists.  Loading a problem
takes an optional ``deadline`` (a :class:`~synth.deadline.Deadline`); past it,
:class:`~synth.errors.Timeout`.

Writing turns any vertex ids (pairs after a product, frozensets after SDE)
into unique strings with :func:`vertex_names`, so that
``pgraph_from_json(pgraph_to_json(G))`` has the same vertices (by name),
types, initial vertices, edges, alphabets and groups as ``G``.  The JSON
form itself (``vertex_names``, ``pgraph_to_json``, ``filter_to_json``,
``problem_to_json``) is the model's, :mod:`synth.model.json_form`, so that
every layer can write its results; it is re-exported here.

The located checks of a document are :class:`synth.files.checker.Checker`'s;
the writers (``save_pgraph``, ``save_json``, ``json_text``, ``copy_examples``,
``EXAMPLES``) live in :mod:`synth.files.writing` and are re-exported here too.

Functions
---------
pgraph_from_json, filter_from_json, problem_from_json,
load_pgraph, load_filter, load_problem, read_json, divulged_from_spec,
vertex_names, pgraph_to_json, filter_to_json, problem_to_json,
save_pgraph, save_json, json_text

>>> g = pgraph_from_json({"vertices": {"a0": "act", "o1": "obs"}, "initial": ["a0"],
...                       "edges": [["a0", "o1", ["go", "wait"]], ["o1", "a0", "ok"]]})
>>> sorted(g.actions), sorted(g.observations)
(['go', 'wait'], ['ok'])
>>> pgraph_to_json(g)["edges"]
[['a0', 'o1', ['go', 'wait']], ['o1', 'a0', 'ok']]
>>> pgraph_from_json({"vertices": {"a0": "act"}, "initial": ["a0"],
...                   "edges": [["a0", "a0", "go"]]}, file="w.json")
Traceback (most recent call last):
...
synth.errors.InputError: w.json: edges[0]: an edge must join an 'act' and an 'obs' vertex, both ends are 'act' (got ['a0', 'a0'])
"""

from __future__ import annotations

import gc
import json
import os
from contextlib import contextmanager
from pathlib import Path
from types import MappingProxyType
from typing import Any, Iterable, Mapping

from synth.deadline import NO_DEADLINE, Deadline
from synth.errors import FormulaError, InputError, located
from synth.files.checker import Checker, json_type
from synth.files.limits import (MAX_STIPULATION_CHARS, SHOWN, check_document,
                                check_formula_depth, check_formula_text, member_key, on_time,
                                read_document, short)
from synth.files.blocks import BLOCK_KEYS, block_groups
from synth.files.memory import require_room
from synth.files.writing import EXAMPLES, copy_examples, json_text, save_json, save_pgraph
from synth.model.closure import DIVULGED_NAMES, named_divulged
from synth.model.json_form import filter_to_json, pgraph_to_json, problem_to_json, vertex_names
from synth.model.formula import Later, check_names, parse
from synth.model.ops import reached, state_determined_witness, union
from synth.model.observer import PERFECT, WORLD, FilterObserver, as_observer
from synth.model.pgraph import ACT, OBS, Filter, PGraph
from synth.model.problem import (DIVULGED, EXECUTED, SOLUTIONS, STRONG, STRONG_CYCLIC, Problem,
                                  Stipulation)
from synth.text import plural

__all__ = ["pgraph_from_json", "filter_from_json", "problem_from_json", "load_pgraph",
           "load_filter", "load_problem", "read_json", "divulged_from_spec", "vertex_names",
           "pgraph_to_json", "filter_to_json", "problem_to_json", "save_pgraph", "save_json",
           "json_text", "tune_collector", "document_kind", "copy_examples", "EXAMPLES"]

PGRAPH_KEYS = ("vertices", "initial", "edges", "groups", "actions", "observations") + BLOCK_KEYS
FILTER_KEYS = ("vertices", "initial", "edges", "alphabet")
PROBLEM_KEYS = ("world", "goal", "plan", "terminal", "disclosure", "disclosure_options",
                "observer", "scope", "groups", "stipulations", "solution")
OPTION_KEYS = ("label", "weight")
_PROBLEM_ONLY = frozenset(PROBLEM_KEYS) - {"groups"}
#: What each kind of document holds (MODEL §5), for a file of the wrong kind.
_KINDS = {"problem": "a problem file (world, goal, plan, stipulations, ...)",
          "p-graph": "a p-graph file (vertices typed act or obs, initial, edges)",
          "filter": "a filter file (a list of vertices, initial, edges, alphabet)"}
_REQUIRED = ("vertices", "initial", "edges")
#: P-graph files of at least this many bytes are read into arrays when they can be
#: (:mod:`synth.files.fast_read`); smaller ones the reference way.
ARRAY_READ_BYTES = 1 << 20


# --------------------------------------------------------------------- helpers

def _room_for(path) -> int:
    """The size of the file ``path`` (0 when it cannot be read: the reader names the fault),
    refused when reading it cannot fit in memory (:mod:`synth.files.memory`)."""
    try:
        size = os.stat(path).st_size
    except OSError:
        return 0
    if size >= ARRAY_READ_BYTES:
        require_room(path, size)
    return size


_sub = member_key
_CHECK_EVERY = 4096      # edges between two looks at the clock


#: The collector's thresholds for a process that builds large models (the console
#: script and the portfolio's workers; :func:`tune_collector`); a search by
#: ``find_divulged`` sets them for its own duration
#: (:func:`synth.synthesis.collector.rare_collections`).
LARGE_HEAP_THRESHOLDS = (200_000, 30, 30)


def tune_collector() -> None:
    """Collect cyclic garbage less often, for a whole process (the console script's setting).

    CPython's default thresholds run a collection every 700 new objects, and
    building a large world's graphs and models creates millions that live on:
    collections took about half of the time to load a 40 MB world.  The same
    setting as mypy's (``benchmarks/large_world.py`` measures it).  A library
    user may call it too; it changes the interpreter's global state.
    """
    gc.set_threshold(*LARGE_HEAP_THRESHOLDS)


@contextmanager
def _gc_paused():
    """No cyclic garbage collection inside: what loading builds is trees (JSON values)
    and immutable graphs, so collections find nothing, yet with CPython's default
    thresholds they took about half of the time to load a large world."""
    enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if enabled:
            gc.enable()


# ---------------------------------------------------------------------- reading

@_gc_paused()
def pgraph_from_json(obj: object, *, file: str | None = None) -> PGraph:
    """The p-graph described by the JSON value ``obj`` (MODEL §5); raises located InputErrors.

    Keys: ``vertices`` (id → ``"act"``/``"obs"``), ``initial``, ``edges``
    (``[from, to, label or [labels]]``), optional ``groups`` (name → ids),
    ``actions`` and ``observations`` (declared alphabets: when one is given,
    every label of that kind must be in it).  ``obj`` is first held to the
    limits of :func:`synth.files.limits.check_document`.
    """
    check_document(obj, file=file)
    return _pgraph(obj, file)


def document_kind(obj: object) -> str | None:
    """What the JSON document ``obj`` is (MODEL §5): ``"problem"`` (it has a key only a
    problem has), ``"filter"`` (a plain list of vertices, or an ``alphabet``),
    ``"p-graph"`` (typed vertices), else None.

    >>> document_kind({"world": "world.json", "goal": []})
    'problem'
    >>> document_kind({"vertices": ["i"], "initial": ["i"], "edges": []})
    'filter'
    """
    if not isinstance(obj, Mapping):
        return None
    if set(obj) & _PROBLEM_ONLY:
        return "problem"
    if "alphabet" in obj or isinstance(obj.get("vertices"), list):
        return "filter"
    if isinstance(obj.get("vertices"), Mapping):
        return "p-graph"
    return None


def _kind_key(obj: Mapping, kind: str) -> str:
    """The key of ``obj`` that shows it is a ``kind`` document (see :func:`document_kind`)."""
    if kind == "problem":
        return next(k for k in PROBLEM_KEYS if k in _PROBLEM_ONLY and k in obj)
    return "alphabet" if kind == "filter" and "alphabet" in obj else "vertices"


def _expect(c: Checker, obj: object, kind: str) -> None:
    """Fail, saying what to give instead, when ``obj`` is another kind of document than
    ``kind`` (a problem, a p-graph or a filter swapped for one another, MODEL §5)."""
    found = document_kind(obj)
    if found is None or found == kind:
        return
    if found == "problem":
        named = [f"{obj[k]} ({k})" for k in ("world", "plan") if isinstance(obj.get(k), str)]
        hint = (f"the p-graphs it names, beside it: {', '.join(named)}" if named else
                "its p-graphs are inline") + "; synth render draws its plan or world"
    elif found == "filter":
        hint = "a filter is an observer, which a problem file names at 'observer'"
    else:
        hint = "a problem file names p-graphs at 'world' and 'plan'"
    key = _kind_key(obj, found)
    c.fail(f"this is a {found} file, but {_KINDS[kind]} is expected here; {hint}", key,
           obj[key])


def _pgraph(obj: object, file: str | None, deadline: Deadline = NO_DEADLINE) -> PGraph:
    c = Checker(file)
    _expect(c, obj, "p-graph")
    obj = c.obj(obj, "a p-graph", PGRAPH_KEYS, _REQUIRED)
    raw_types = obj["vertices"]
    if not isinstance(raw_types, Mapping):
        c.fail(f"vertices must be an object (id → 'act' or 'obs'), not {json_type(raw_types)}",
               "vertices", raw_types)
    if not raw_types:
        c.fail("a p-graph needs at least one vertex", "vertices", {})
    for v, t in raw_types.items():
        if not isinstance(v, str) or not v:
            c.fail("vertex ids must be non-empty strings", "vertices", v)
        if t not in (ACT, OBS):
            c.fail("a vertex type must be 'act' or 'obs'", _sub("vertices", v), t)
    types: dict[str, str] = dict(raw_types)

    declared: dict[str, set[str] | None] = {}
    for k in ("actions", "observations"):
        declared[k] = set(c.strings(obj[k], k, "event names")) if k in obj else None
    both = (declared["actions"] or set()) & (declared["observations"] or set())
    if both:
        c.fail("an event cannot be both an action and an observation", "observations",
               sorted(both)[0])

    initial = c.members(obj["initial"], "initial", types, "p-graph")
    if not initial:
        c.fail("a p-graph needs at least one initial vertex", "initial", [])
    init_types = {types[v] for v in initial}
    if len(init_types) > 1:
        c.fail("initial vertices must all have one type (all 'act' or all 'obs')", "initial",
               sorted(set(initial)))

    raw_edges = obj["edges"]
    if not isinstance(raw_edges, (list, tuple)):
        c.fail(f"edges must be a list, not {json_type(raw_edges)}", "edges", raw_edges)
    first_use: dict[str, tuple[str, int]] = {}   # event → (kind, first edge index)
    edges = []
    for i, e in enumerate(raw_edges):
        if i % _CHECK_EVERY == 0:
            on_time(deadline, f"reading the edges of {file or 'a p-graph'}")
        u, v, labels = c.edge(e, i, types)
        key = f"edges[{i}]"
        tu = types[u]
        if tu == types[v]:
            c.fail(f"an edge must join an 'act' and an 'obs' vertex, both ends are '{tu}'",
                   key, [u, v])
        kind, other = ("actions", "observations") if tu == ACT else ("observations", "actions")
        for x in labels:
            if declared[other] is not None and x in declared[other]:
                c.fail(f"an edge leaving an '{tu}' vertex carries a declared {other[:-1]}", key, x)
            if declared[kind] is not None and x not in declared[kind]:
                c.fail(f"label is not in the declared {kind}", key, x)
            seen = first_use.setdefault(x, (kind, i))
            if seen[0] != kind:
                c.fail(f"an event cannot be both an action and an observation: it is one of the "
                       f"{seen[0]} on edges[{seen[1]}] and one of the {kind} here", key, x)
        edges.append((u, v, labels))

    groups = c.groups(obj["groups"], "groups", types) if "groups" in obj else {}
    if "block_groups" in obj or "blocks" in obj:            # groups by blocks (MODEL §5)
        groups.update(block_groups(c, obj, types, groups))
    try:
        return PGraph.build(types, initial, edges, actions=declared["actions"] or (),
                            observations=declared["observations"] or (), groups=groups)
    except InputError as err:   # pragma: no cover - everything is checked above
        raise err.at(file=file) from None


@_gc_paused()
def filter_from_json(obj: object, *, file: str | None = None) -> Filter:
    """The filter described by ``obj`` (MODEL §5); raises located InputErrors.

    Like a p-graph, but ``vertices`` is a plain list of ids (no types, edges
    need not alternate) and the optional ``alphabet`` list declares the image
    alphabet (then every label must be in it).
    """
    check_document(obj, file=file)
    return _filter(obj, file)


def _filter(obj: object, file: str | None, deadline: Deadline = NO_DEADLINE) -> Filter:
    c = Checker(file)
    _expect(c, obj, "filter")
    obj = c.obj(obj, "a filter", FILTER_KEYS, _REQUIRED)
    raw = obj["vertices"]
    vertices = c.strings(raw, "vertices", "vertex ids")
    if not vertices:
        c.fail("a filter needs at least one vertex", "vertices", [])
    seen: set[str] = set()
    for i, v in enumerate(vertices):
        if v in seen:
            c.fail("a vertex is listed twice", f"vertices[{i}]", v)
        seen.add(v)
    alphabet = set(c.strings(obj["alphabet"], "alphabet", "image names")) \
        if "alphabet" in obj else None
    initial = c.members(obj["initial"], "initial", seen, "filter")
    if not initial:
        c.fail("a filter needs at least one initial vertex", "initial", [])
    raw_edges = obj["edges"]
    if not isinstance(raw_edges, (list, tuple)):
        c.fail(f"edges must be a list, not {json_type(raw_edges)}", "edges", raw_edges)
    edges = []
    for i, e in enumerate(raw_edges):
        if i % _CHECK_EVERY == 0:
            on_time(deadline, f"reading the edges of {file or 'a filter'}")
        u, v, labels = c.edge(e, i, seen)
        for x in labels:
            if alphabet is not None and x not in alphabet:
                c.fail("label is not in the declared alphabet", f"edges[{i}]", x)
        edges.append((u, v, labels))
    return Filter.build(vertices, initial, edges, alphabet=alphabet or ())


class _DuplicateKey(Exception):
    pass


def _no_duplicates(pairs: list[tuple[str, Any]]) -> dict:
    out: dict = {}
    for k, v in pairs:
        if k in out:
            raise _DuplicateKey(k)
        out[k] = v
    return out


def read_json(path: str | os.PathLike, *, deadline: Deadline = NO_DEADLINE) -> object:
    """The JSON value in the file ``path``; InputError naming the file if missing or invalid.

    Invalid JSON is reported with its line and column; a key given twice in
    one object is an error too (JSON would silently keep the last one), and
    so is a value beyond the limits of :mod:`synth.files.limits` (nesting,
    integer length, ``NaN``, lone surrogates).  Past ``deadline``,
    :class:`~synth.errors.Timeout`.
    """
    name = str(path)
    on_time(deadline, f"reading {name}")
    _room_for(path)
    try:
        text = Path(path).read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InputError("no such file", file=name) from None
    except IsADirectoryError:
        raise InputError("is a directory, not a file", file=name) from None
    except UnicodeDecodeError as err:
        raise InputError(f"not UTF-8 text ({err.reason} at byte {err.start})", file=name) from None
    except OSError as err:
        raise InputError(f"cannot read the file: {err.strerror or err}", file=name) from None
    on_time(deadline, f"reading {name}")
    try:
        return read_document(text, file=name, object_pairs_hook=_no_duplicates,
                             deadline=deadline)
    except json.JSONDecodeError as err:
        raise InputError(f"invalid JSON: {err.msg} at line {err.lineno}, column {err.colno}",
                         file=name) from None
    except _DuplicateKey as err:
        raise InputError("a key appears twice in one JSON object", file=name,
                         value=short(err.args[0])) from None


@_gc_paused()
def load_pgraph(path: str | os.PathLike, *, deadline: Deadline = NO_DEADLINE) -> PGraph:
    """The p-graph in the JSON file ``path`` (see :func:`pgraph_from_json`).

    A large file that :func:`synth.files.fast_read.pgraph_arrays` reads is an
    :class:`~synth.model.arrays.ArrayPGraph` (the same graph, built from arrays).
    """
    on_time(deadline, f"reading {path}")
    large = _room_for(path) >= ARRAY_READ_BYTES
    if large:
        # deferred: numpy (about 0.1 s of start-up) is loaded only for an array-backed graph
        from synth.files.fast_read import pgraph_arrays
        from synth.model.arrays import ArrayPGraph
        arrays = pgraph_arrays(path)
        if arrays is not None:
            return ArrayPGraph(arrays)
    return _pgraph(read_json(path, deadline=deadline), str(path), deadline)


@_gc_paused()
def load_filter(path: str | os.PathLike, *, deadline: Deadline = NO_DEADLINE) -> Filter:
    """The filter in the JSON file ``path`` (see :func:`filter_from_json`)."""
    return _filter(read_json(path, deadline=deadline), str(path), deadline)


@_gc_paused()
def load_problem(path: str | os.PathLike, *, deadline: Deadline = NO_DEADLINE) -> Problem:
    """The problem in the JSON file ``path``; relative paths inside resolve against its directory.

    Parameters
    ----------
    path : str or os.PathLike
        The problem file (MODEL §5).
    deadline : Deadline, optional
        A :class:`~synth.deadline.Deadline`; loading past it raises
        :class:`~synth.errors.Timeout` (checked between phases, between
        stipulations and every few thousand edges).

    Returns
    -------
    Problem
        With ``warnings`` for accepted oddities (a disclosure key that is no
        event of W or P).

    Raises
    ------
    InputError
        For anything malformed, naming the file, the key and the value.
    Timeout
        When ``deadline`` passes.

    Examples
    --------
    >>> p = load_problem("examples/wheelchair/problem.json")
    >>> len(p.stipulations), p.observer.name, p.warnings
    (3, 'perfect', ())
    """
    return _problem(read_json(path, deadline=deadline), str(path), Path(path).parent, deadline)


def divulged_from_spec(problem: Problem, specs: Iterable[str],
                       base_dir: str | Path | None = None) -> PGraph:
    """The D named by ``--divulged`` values: ``plan``, ``closure``, ``world`` or files.

    Several values give their union (seed case II).  Raises InputError for a
    closure that is empty (no plan solves the problem) or a bad file.  The
    names alone: :func:`synth.model.closure.named_divulged`.
    """
    graphs = []
    for spec in specs:
        if spec in DIVULGED_NAMES:
            graphs.append(named_divulged(problem, [spec]))
        else:
            path = Path(spec)
            if base_dir is not None and not path.is_absolute() and not path.exists():
                path = Path(base_dir) / path
            graphs.append(load_pgraph(path))
    if not graphs:
        raise InputError("name at least one divulged plan", key="--divulged", value=[])
    return graphs[0] if len(graphs) == 1 else union(*graphs)


def _sub_graph(c: Checker, obj: Mapping, key: str, base: Path, loader, build, deadline):
    """The graph at ``key`` of a problem: a path relative to ``base`` or an inline object.

    Returns ``(graph, file_it_came_from)``.
    """
    raw = obj[key]
    on_time(deadline, f"loading the problem ({key})")
    if isinstance(raw, str):
        path = base / raw
        if not path.is_file():
            c.fail(f"no such file: {path}", key, raw)
        return loader(path, deadline=deadline), str(path)
    if isinstance(raw, Mapping):
        try:
            return build(raw, c.file, deadline), c.file
        except InputError as err:
            raise err.at(file=c.file, key_prefix=key) from None
    c.fail(f"must be a file name or an inline object, not {json_type(raw)}", key, raw)


@_gc_paused()
def problem_from_json(obj: object, *, file: str | None = None,
                      base_dir: str | os.PathLike | None = None,
                      deadline: Deadline = NO_DEADLINE) -> Problem:
    """The problem described by ``obj`` (MODEL §4, §5); raises located InputErrors.

    ``world``, ``plan`` (and a filter ``observer``) are file names relative to
    ``base_dir`` (default: the directory of ``file``, else the current one) or
    inline objects; ``plan`` may be omitted (MODEL §4.3).  The world must be
    state-determined; the plan must start at vertices of the world's initial
    type and use no world action as an observation or vice versa.  The
    problem's ``groups`` merge with the world's (a name in both is an
    error); each stipulation is parsed and its names checked against the
    world vertices and the merged groups.  A ``disclosure`` or
    ``disclosure_options`` key that is no event of W or P is a warning
    (``Problem.warnings``), not an error.  Past ``deadline`` (a
    :class:`~synth.deadline.Deadline`), :class:`~synth.errors.Timeout`.
    """
    check_document(obj, file=file, deadline=deadline)
    if base_dir is None:
        base_dir = Path(file).parent if file is not None else Path(".")
    return _problem(obj, file, Path(base_dir), deadline)


def _problem(obj: object, file: str | None, base: Path, deadline: Deadline) -> Problem:

    c = Checker(file)
    _expect(c, obj, "problem")
    obj = c.obj(obj, "a problem", PROBLEM_KEYS, ("world", "goal"))

    world, world_file = _sub_graph(c, obj, "world", base, load_pgraph, _pgraph, deadline)
    on_time(deadline, "loading the problem (checking that the world is state-determined)")
    witness = state_determined_witness(world)
    if witness is not None:
        word = list(witness)
        vertices = tuple(sorted(reached(world, word), key=str))
        raise InputError(f"the world is not state-determined: execution {short(word)} reaches "
                         f"{plural(len(vertices), 'vertex')} {short(vertices)}", file=world_file,
                         key="world")
    goal = c.members(obj["goal"], "goal", world.vertex_set, "world")

    plan, terminal = None, None
    if "plan" in obj:
        plan, plan_file = _sub_graph(c, obj, "plan", base, load_pgraph, _pgraph, deadline)
        _check_plan(c, world, world_file, plan, plan_file)
        if "terminal" in obj:
            terminal = frozenset(c.members(obj["terminal"], "terminal", plan.vertex_set,
                                           "plan"))
    elif "terminal" in obj:
        c.fail("terminal names vertices of the plan, and the problem has no plan", "terminal",
               obj["terminal"])

    events = world.alphabet | (plan.alphabet if plan is not None else frozenset())
    warnings: list[str] = []
    disclosure = _disclosure(c, obj, events, warnings)
    options = _disclosure_options(c, obj, events, warnings)
    observer = _observer(c, obj, base, deadline)

    scope = obj.get("scope", DIVULGED)
    if scope not in (DIVULGED, EXECUTED):
        c.fail(f"scope must be '{DIVULGED}' or '{EXECUTED}'", "scope", scope)
    solution = obj.get("solution", STRONG)
    if solution not in SOLUTIONS:
        c.fail(f"solution must be '{STRONG}' or '{STRONG_CYCLIC}' (MODEL §2.1)", "solution",
               solution)

    groups = {name: frozenset(vs) for name, vs in world.groups.items()}
    if "groups" in obj:
        for name, members in c.groups(obj["groups"], "groups", world.vertex_set).items():
            if name in groups:
                c.fail(f"group is defined both here and in the world ({world_file})",
                       _sub("groups", name), name)
            groups[name] = frozenset(members)

    stipulations = _stipulations(c, obj, world, groups, observer, deadline)
    return Problem(world=world, goal=frozenset(goal), plan=plan, terminal=terminal,
                   disclosure=MappingProxyType(disclosure), observer=observer, scope=scope,
                   groups=MappingProxyType(groups), stipulations=stipulations, source=file,
                   disclosure_options=MappingProxyType(options), warnings=tuple(warnings),
                   solution=solution)


def _check_plan(c: Checker, world: PGraph, world_file, plan: PGraph, plan_file) -> None:
    if plan.initial_type != world.initial_type:
        c.fail(f"the plan starts at '{plan.initial_type}' vertices but the world starts at "
               f"'{world.initial_type}' vertices", "plan", sorted(plan.initial, key=str))
    for mine, theirs, a, b in ((world.actions, plan.observations, "an action", "an observation"),
                               (world.observations, plan.actions, "an observation", "an action")):
        both = mine & theirs
        if both:
            c.fail(f"an event cannot be both an action and an observation: it is {a} of the "
                   f"world ({world_file}) and {b} of the plan ({plan_file})", "plan",
                   sorted(both)[0])


def _foreign_event(c: Checker, key: str, event: str, events: frozenset, warnings: list) -> None:
    """A label-map key that is no event of W or P: kept, with a warning (MODEL §5)."""
    if event not in events:
        warnings.append(located("not an event of the world or the plan; kept, since a "
                                "disclosure policy belongs to the robot, not to one world",
                                file=c.file, key=key, value=short(event)))


def _label(c: Checker, x: object, key: str, what: str) -> str:
    if not isinstance(x, str):
        c.fail(f"{what} must be a string, not {json_type(x)}", key, x)
    if not x:
        c.fail(f"{what} cannot be the empty string", key, x)
    return x


def _disclosure(c: Checker, obj: Mapping, events: frozenset, warnings: list) -> dict[str, str]:
    """``disclosure``: event → image (h of MODEL §1)."""
    raw = obj.get("disclosure", {})
    if not isinstance(raw, Mapping):
        c.fail(f"disclosure must be an object (event → image), not {json_type(raw)}",
               "disclosure", raw)
    out = {}
    for e, x in raw.items():
        key = _sub("disclosure", e)
        _label(c, e, key, "an event")
        out[e] = _label(c, x, key, "an image")
        _foreign_event(c, key, e, events, warnings)
    return out


def _disclosure_options(c: Checker, obj: Mapping, events: frozenset,
                        warnings: list) -> dict[str, tuple[tuple[str, int], ...]]:
    """``disclosure_options``: event → non-empty list of labels or {label, weight} (MODEL §4.4).

    The weight of a bare label is 1 if it is the event's own name, else 0.
    """
    raw = obj.get("disclosure_options", {})
    if not isinstance(raw, Mapping):
        c.fail(f"disclosure_options must be an object (event → list of labels), not "
               f"{json_type(raw)}", "disclosure_options", raw)
    out = {}
    for e, items in raw.items():
        key = _sub("disclosure_options", e)
        _label(c, e, key, "an event")
        if not isinstance(items, (list, tuple)):
            c.fail(f"the options of an event must be a list of labels, not {json_type(items)}",
                   key, items)
        if not items:
            c.fail("an event needs at least one option (the list is empty)", key, [])
        options: dict[str, int] = {}
        for i, item in enumerate(items):
            ikey = f"{key}[{i}]"
            if isinstance(item, Mapping):
                for k in item:
                    if k not in OPTION_KEYS:
                        c.fail(f"unknown key; allowed keys: {', '.join(OPTION_KEYS)}",
                               _sub(ikey, k), k)
                if "label" not in item:
                    c.fail("an option object needs a 'label'", ikey, item)
                label = _label(c, item["label"], _sub(ikey, "label"), "a label")
                weight = _weight(c, item.get("weight", int(label == e)), _sub(ikey, "weight"))
            elif isinstance(item, str):
                label, weight = _label(c, item, ikey, "a label"), int(item == e)
            else:
                c.fail(f"an option must be a label (a string) or an object {{\"label\": ..., "
                       f"\"weight\": ...}}, not {json_type(item)}", ikey, item)
            if label in options:
                c.fail("a label is listed twice for one event", ikey, label)
            options[label] = weight
        out[e] = tuple(options.items())
        _foreign_event(c, key, e, events, warnings)
    return out


def _weight(c: Checker, w: object, key: str) -> int:
    if isinstance(w, bool) or not isinstance(w, int):
        finite = not isinstance(w, float) or w - w == 0
        c.fail(f"a weight must be {'an' if finite else 'a finite'} integer", key, w)
    return w


def _observer(c: Checker, obj: Mapping, base: Path, deadline):
    raw = obj.get("observer", PERFECT.name)
    if raw in (PERFECT.name, WORLD.name):
        return as_observer(raw)
    if isinstance(raw, str):
        if not (base / raw).is_file():
            c.fail(f"must be '{PERFECT.name}', '{WORLD.name}', an inline filter or a filter "
                   f"file (no such file: {base / raw})", "observer", raw)
        return FilterObserver(load_filter(base / raw, deadline=deadline))
    if isinstance(raw, Mapping):
        try:
            return FilterObserver(_filter(raw, c.file, deadline))
        except InputError as err:
            raise err.at(file=c.file, key_prefix="observer") from None
    c.fail(f"must be '{PERFECT.name}', '{WORLD.name}', a filter file name or an inline filter, "
           f"not {json_type(raw)}", "observer", raw)


def _stipulations(c: Checker, obj: Mapping, world: PGraph, groups: Mapping, observer,
                  deadline) -> tuple[Stipulation, ...]:
    """Each stipulation parsed, held to the limits, its names checked (MODEL §3);
    ``later`` only with the perfect observer (MODEL §3.1)."""

    raw = obj.get("stipulations", [])
    if not isinstance(raw, (list, tuple)):
        c.fail(f"stipulations must be a list of formulas (strings), not {json_type(raw)}",
               "stipulations", raw)
    total = 0
    for i, text in enumerate(raw):
        key = f"stipulations[{i}]"
        if not isinstance(text, str):
            c.fail(f"a stipulation must be a string, not {json_type(text)}", key, text)
        total += len(text)
        if total > MAX_STIPULATION_CHARS:
            c.fail(f"the stipulations of a problem have at most {MAX_STIPULATION_CHARS} "
                   f"characters together", key, text)
    out = []
    for i, text in enumerate(raw):
        key = f"stipulations[{i}]"
        on_time(deadline, f"loading the problem (parsing {key})")
        try:
            check_formula_text(text)
            formula = parse(text)
            check_formula_depth(formula, text)
            check_names(formula, world.vertex_set, groups)
        except RecursionError:
            c.fail("the formula is nested too deeply to be read", key, short(text, SHOWN))
        except (FormulaError, InputError) as err:
            raise err.at(file=c.file, key_prefix=key) from None
        if isinstance(formula, Later) and not observer.perfect:
            c.fail(f"later(...) needs the perfect observer (MODEL §3.1), not "
                   f"{observer.described}", key, text)
        out.append(Stipulation(text, formula))
    return tuple(out)
