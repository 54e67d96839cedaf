"""The JSON texts of an imported PDDL problem, made straight from the exploration (MODEL §5).

:func:`lines` is the layout of every file ``import-pddl`` writes: one key a
line, each element of a list or object value on a line of its own, ASCII
(non-ASCII escaped).  :func:`world_text` and :func:`states_text` make
``world.json`` and ``states.json`` of an :class:`~synth.files.pddl.world.Imported`
without building its p-graph: from the states and each state's moves, they
write the same bytes as :func:`lines` of ``pgraph_to_json(imported.bare)``
with the ``blocks`` and ``block_groups`` keys (the order of vertices and
edges of ``bare``, an edge's labels sorted, a single one as a string), in a
fraction of the time (tests/test_pddl_text.py compares the two).  Every loop
looks at the deadline every :data:`WRITE_CHECK_EVERY` elements.

Functions
---------
lines, world_text, states_text
"""

from __future__ import annotations

import json
from json.encoder import encode_basestring_ascii as escape
from typing import Iterable

from synth.deadline import NO_DEADLINE, Deadline
from synth.files.limits import checked
from synth.files.pddl.names import group_name, term_text

__all__ = ["lines", "world_text", "states_text", "WRITE_CHECK_EVERY"]

#: Elements written between two looks at the clock (``--timeout`` while writing).
WRITE_CHECK_EVERY = 4096


def dump(x: object) -> str:
    """``x`` as JSON text on one line: strings by the C escaper, lists element by element
    (a tuple, of strings or numbers, by the C encoder at once)."""
    if isinstance(x, str):
        return escape(x)
    if isinstance(x, list):
        return "[" + ", ".join(map(dump, x)) + "]"
    return json.dumps(x)


def lines(obj: dict, deadline: Deadline = NO_DEADLINE, phase: str = "writing") -> str:
    """``obj`` as JSON text: one key a line, and each element of a list or object value
    on a line of its own (ASCII, non-ASCII escaped; fast on large worlds).  Past
    ``deadline``, :class:`~synth.errors.Timeout` for ``phase`` (checked every
    :data:`WRITE_CHECK_EVERY` elements)."""
    parts = []
    for k, v in obj.items():
        if isinstance(v, dict) and v:
            inner = (f"{dump(x)}: {dump(y)}" for x, y in
                     checked(v.items(), deadline, phase, WRITE_CHECK_EVERY))
            parts.append(_member(k, "{}", inner))
        elif isinstance(v, list) and v:
            parts.append(_member(k, "[]", map(dump, checked(v, deadline, phase,
                                                            WRITE_CHECK_EVERY))))
        else:
            parts.append(f" {dump(k)}: {dump(v)}")
    return _object(parts)


def _member(key: str, brackets: str, items: Iterable[str]) -> str:
    """A key whose value's elements (already JSON text) are one a line; empty: ``[]``/``{}``."""
    inner = ",\n  ".join(items)
    if not inner:
        return f" {escape(key)}: {brackets}"
    return f" {escape(key)}: {brackets[0]}\n  {inner}\n {brackets[1]}"


def _object(parts: list[str]) -> str:
    return "{\n" + ",\n".join(parts) + "\n}\n"


def _strings(xs: Iterable[str]) -> str:
    """A list of strings as ``json.dumps`` writes it (``", "`` between, ASCII)."""
    return "[" + ", ".join(map(escape, xs)) + "]"


def world_text(imported, deadline: Deadline = NO_DEADLINE,
               phase: str = "writing world.json") -> str:
    """``world.json`` of ``imported``: W without groups, then ``blocks`` and ``block_groups``.

    The bytes of ``lines({**pgraph_to_json(imported.bare), "blocks": …,
    "block_groups": …})``: ``bare`` has no groups and every action and
    observation of its alphabets is on an edge, so neither ``groups`` nor
    ``actions``/``observations`` is written.
    """
    prefix, moves = imported.prefix, imported.moves
    tails: dict = {}                        # action → (its event, '.<action>'), escaped
    for row in moves:
        for a, _ in row:
            if a.term not in tails:
                tails[a.term] = (escape(a.event), escape("." + group_name(a.term))[1:-1])
    act = [escape(f"{prefix}{i}")[1:-1] for i in range(len(moves))]

    def vertices():
        for i, row in checked(enumerate(moves), deadline, phase, WRITE_CHECK_EVERY):
            s = act[i]
            yield f'"{s}": "act"'
            for a, _ in row:
                yield f'"{s}{tails[a.term][1]}": "obs"'

    def edges():
        for i, row in checked(enumerate(moves), deadline, phase, WRITE_CHECK_EVERY):
            s = act[i]
            for a, succ in row:
                event, tail = tails[a.term]
                o = f'"{s}{tail}"'
                yield f'["{s}", {o}, {event}]'
                by_target: dict[int, list[str]] = {}
                for label, j in succ.items():
                    by_target.setdefault(j, []).append(label)
                for j, ls in by_target.items():
                    text = escape(ls[0]) if len(ls) == 1 else _strings(sorted(ls))
                    yield f'[{o}, "{act[j]}", {text}]'

    def blocks():
        for i, row in checked(enumerate(moves), deadline, phase, WRITE_CHECK_EVERY):
            s = act[i]
            yield "[" + ", ".join([f'"{s}"'] + [f'"{s}{tails[a.term][1]}"'
                                                 for a, _ in row]) + "]"

    groups = (f"{escape(g)}: [{', '.join(map(str, ids))}]" for g, ids in
              checked(imported.block_groups.items(), deadline, phase, WRITE_CHECK_EVERY))
    return _object([_member("vertices", "{}", vertices()),
                    _member("initial", "[]", [f'"{act[0]}"']),
                    _member("edges", "[]", edges()),
                    _member("blocks", "[]", blocks()),
                    _member("block_groups", "{}", groups)])


def states_text(imported, deadline: Deadline = NO_DEADLINE,
                phase: str = "writing states.json") -> str:
    """``states.json``: domain, problem, and each act vertex's true atoms (sorted texts)."""
    text = {a: term_text(a) for a in imported.atoms}
    quoted = {a: escape(t) for a, t in text.items()}

    def states():
        for v, atoms in checked(imported.states.items(), deadline, phase, WRITE_CHECK_EVERY):
            ordered = sorted(atoms, key=text.__getitem__)
            yield f"{escape(v)}: [{', '.join([quoted[a] for a in ordered])}]"
    return _object([f" \"domain\": {dump(imported.task.domain)}",
                    f" \"problem\": {dump(imported.task.problem)}",
                    _member("states", "{}", states())])
