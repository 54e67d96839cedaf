"""The JSON form of p-graphs, filters and problems (MODEL §5), as written.

A total function of the model's values, so it lives in the model: every
layer that makes a result can write it (``Result.to_json``,
``PairResult.to_json``, ...).  Reading the form back is another job (checking
untrusted input under the limits, naming the file and key of a fault):
that is :mod:`synth.files.io`, which re-exports these functions.

Functions
---------
vertex_names, pgraph_to_json, filter_to_json, problem_to_json
"""

from __future__ import annotations

from typing import Any, Iterable, Mapping

from synth.model.observer import FilterObserver
from synth.model.pgraph import Filter, PGraph, Vertex
from synth.model.problem import STRONG, Problem

__all__ = ["vertex_names", "pgraph_to_json", "filter_to_json", "problem_to_json"]


def _base_name(v: object) -> str:
    if isinstance(v, str):
        return v
    if isinstance(v, tuple):
        return "|".join(_base_name(x) for x in v)
    if isinstance(v, frozenset):
        return "{" + ",".join(sorted(_base_name(x) for x in v)) + "}"
    return str(v)


def vertex_names(g: PGraph | Filter) -> dict[Vertex, str]:
    """A unique string per vertex of ``g``, in vertex order.

    String ids keep their names; a tuple becomes ``"a|b"`` and a frozenset
    ``"{a,b}"`` (members sorted by name), recursively; other ids (ints)
    become ``str(v)``.  A name already taken gets ``#2``, ``#3``, … (the
    first free one, in vertex order), so the result is deterministic.

    >>> from synth.model.pgraph import Filter
    >>> I = Filter.build([("a", 1), frozenset({"b", "a"}), "a|1", ("a", "1")], [("a", 1)], [])
    >>> list(vertex_names(I).values())
    ['a|1#2', '{a,b}', 'a|1', 'a|1#3']
    """
    names: dict[Vertex, str] = {v: v for v in g.vertices if isinstance(v, str)}
    if len(names) == len(g.vertices):       # every id a string: already in vertex order
        return names
    taken = set(names.values())
    for v in g.vertices:
        if v in names:
            continue
        base = name = _base_name(v)
        k = 2
        while name in taken:
            name = f"{base}#{k}"
            k += 1
        names[v] = name
        taken.add(name)
    return {v: names[v] for v in g.vertices}


def _label_json(labels: Iterable[str]) -> str | list[str]:
    labels = sorted(labels)
    return labels[0] if len(labels) == 1 else labels


def _edges_json(g: PGraph | Filter, names: Mapping, each=iter) -> list:
    return [[names[e.source], names[e.target], _label_json(e.labels)] for e in each(g.edges)]


def pgraph_to_json(g: PGraph, each=iter) -> dict:
    """``g`` as a JSON object in the MODEL §5 format (names from :func:`vertex_names`).

    Vertices keep their order, ``initial`` and group members are sorted, an
    edge's label is a string when single and a sorted list otherwise.
    ``actions`` / ``observations`` are written (whole, sorted) only when the
    alphabet holds an event that no edge carries, so that reading the
    object back gives the same alphabets.  ``each`` wraps the loops over the
    vertices and the edges (e.g. to look at a deadline while a large graph is
    converted).
    """
    names = vertex_names(g)
    out: dict[str, Any] = {
        "vertices": {names[v]: g.types[v] for v in each(g.vertices)},
        "initial": sorted(names[v] for v in g.initial),
        "edges": _edges_json(g, names, each),
    }
    if g.groups:
        out["groups"] = {n: sorted(names[v] for v in vs) for n, vs in g.groups.items()}
    used = g.events
    for key, alphabet in (("actions", g.actions), ("observations", g.observations)):
        if alphabet - used:
            out[key] = sorted(alphabet)
    return out


def filter_to_json(f: Filter) -> dict:
    """``f`` as a JSON object (MODEL §5 filter format); ``alphabet`` only if some event is unused."""
    names = vertex_names(f)
    out: dict[str, Any] = {
        "vertices": [names[v] for v in f.vertices],
        "initial": sorted(names[v] for v in f.initial),
        "edges": _edges_json(f, names),
    }
    if f.alphabet - f.events:
        out["alphabet"] = sorted(f.alphabet)
    return out


def problem_to_json(problem: Problem) -> dict:
    """``problem`` as a JSON object with the world, plan and a filter observer inline.

    The world's groups stay in the inline world; ``groups`` holds the others.
    ``plan`` and ``terminal`` are left out when there is no plan;
    ``disclosure_options`` is written when there are some, an option as its
    bare label when its weight is the default one (1 for the event's own
    name, else 0).  Warnings are not written: reading the object back finds
    them again.
    """
    wnames = vertex_names(problem.world)
    out: dict[str, Any] = {
        "world": pgraph_to_json(problem.world),
        "goal": sorted(wnames[v] for v in problem.goal),
    }
    if problem.plan is not None:
        pnames = vertex_names(problem.plan)
        out["plan"] = pgraph_to_json(problem.plan)
        out["terminal"] = sorted(pnames[v] for v in problem.terminal)
    out["disclosure"] = dict(problem.disclosure)
    if problem.disclosure_options:
        out["disclosure_options"] = {
            e: [x if w == int(x == e) else {"label": x, "weight": w} for x, w in options]
            for e, options in problem.disclosure_options.items()}
    obs = problem.observer
    out["observer"] = filter_to_json(obs.filter) if isinstance(obs, FilterObserver) else obs.name
    out["scope"] = problem.scope
    extra = {n: sorted(wnames[v] for v in vs) for n, vs in problem.groups.items()
             if n not in problem.world.groups}
    if extra:
        out["groups"] = extra
    out["stipulations"] = [s.text for s in problem.stipulations]
    if problem.solution != STRONG:
        out["solution"] = problem.solution
    return out
