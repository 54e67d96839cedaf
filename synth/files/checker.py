"""The located checks of one JSON document (MODEL §5): :class:`Checker`.

Each check raises an :class:`~synth.errors.InputError` that names the file,
the key (``edges[3]``, ``groups.yard``) and the offending value (shortened);
:mod:`synth.files.io` reads p-graphs, filters and problems with them.

>>> Checker("w.json").strings(["a", 1], "initial", "vertex ids")
Traceback (most recent call last):
...
synth.errors.InputError: w.json: initial[1]: must be a list of vertex ids; this item is a number (got 1)
"""

from __future__ import annotations

from typing import Mapping

from synth.errors import InputError
from synth.files.limits import member_key, short

__all__ = ["Checker", "json_type"]


def json_type(value: object) -> str:
    """What a JSON value is, in words for a message (``a list``, ``null``, ...)."""
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "a boolean"
    if isinstance(value, (int, float)):
        return "a number"
    if isinstance(value, str):
        return "a string"
    if isinstance(value, (list, tuple)):
        return "a list"
    if isinstance(value, Mapping):
        return "an object"
    return type(value).__name__


class Checker:
    """Raises located :class:`InputError`\\ s for one JSON document (file)."""

    def __init__(self, file: str | None):
        self.file = file

    def fail(self, message: str, key: str | None = None, value: object = InputError._UNSET):
        if value is not InputError._UNSET:
            value = short(value)
        raise InputError(message, file=self.file, key=key, value=value)

    def obj(self, obj: object, what: str, allowed: tuple[str, ...],
            required: tuple[str, ...]) -> Mapping:
        """``obj`` checked to be a JSON object with only ``allowed`` and all ``required`` keys."""
        if not isinstance(obj, Mapping):
            self.fail(f"{what} must be a JSON object, not {json_type(obj)}", None, obj)
        for k in obj:
            if k not in allowed:
                self.fail(f"unknown key; allowed keys: {', '.join(allowed)}", k, k)
        for k in required:
            if k not in obj:
                self.fail(f"missing key '{k}' (required: {', '.join(required)})")
        return obj

    def strings(self, value: object, key: str, what: str) -> list[str]:
        """A JSON list of non-empty strings (``what`` names them in messages)."""
        if not isinstance(value, (list, tuple)):
            self.fail(f"must be a list of {what}, not {json_type(value)}", key, value)
        for i, x in enumerate(value):
            if not isinstance(x, str):
                self.fail(f"must be a list of {what}; this item is {json_type(x)}",
                          f"{key}[{i}]", x)
            if not x:
                self.fail(f"{what} cannot be empty strings", f"{key}[{i}]", x)
        return list(value)

    def members(self, value: object, key: str, vertices: Mapping | set, owner: str) -> list[str]:
        """A JSON list of ids of vertices of ``owner`` (``vertices``)."""
        if not isinstance(value, (list, tuple)):
            self.fail(f"must be a list of vertex ids, not {json_type(value)}", key, value)
        for i, x in enumerate(value):
            if not isinstance(x, str):
                self.fail(f"must be a list of vertex ids (strings); this item is {json_type(x)}",
                          f"{key}[{i}]", x)
            if x not in vertices:
                self.fail(f"not a vertex of the {owner}", f"{key}[{i}]", x)
        return list(value)

    def labels(self, raw: object, key: str) -> list[str]:
        """An edge label: a non-empty string or a non-empty list of them."""
        if isinstance(raw, str):
            raw = [raw]
        elif not isinstance(raw, (list, tuple)):
            self.fail(f"an edge label must be a string or a list of strings, not {json_type(raw)}",
                      key, raw)
        if not raw:
            self.fail("an edge needs at least one label (the label list is empty)", key, [])
        for x in raw:
            if not isinstance(x, str):
                self.fail(f"a label must be a string, not {json_type(x)}", key, x)
            if not x:
                self.fail("a label cannot be the empty string", key, x)
        return list(raw)

    def edge(self, e: object, i: int, vertices: Mapping | set) -> tuple[str, str, list[str]]:
        """Edge ``i``: ``[from, to, label or [labels]]`` between known vertices."""
        key = f"edges[{i}]"
        if not isinstance(e, (list, tuple)) or len(e) != 3:
            self.fail("an edge must be a list [from, to, label or [labels]]", key, e)
        u, v, raw = e
        for end in (u, v):
            if not isinstance(end, str):
                self.fail(f"an edge end must be a vertex id (a string), not {json_type(end)}",
                          key, end)
            if end not in vertices:
                self.fail("edge names an unknown vertex", key, end)
        return u, v, self.labels(raw, key)

    def groups(self, raw: object, key: str, vertices: Mapping | set) -> dict[str, list[str]]:
        """``groups``: an object of name → list of known vertex ids."""
        if not isinstance(raw, Mapping):
            self.fail(f"groups must be an object (name → list of vertex ids), not {json_type(raw)}",
                      key, raw)
        out = {}
        for name, members in raw.items():
            gkey = member_key(key, name)
            if not isinstance(members, (list, tuple)):
                self.fail(f"a group must be a list of vertex ids, not {json_type(members)}",
                          gkey, members)
            for x in members:
                if not isinstance(x, str):
                    self.fail(f"a group member must be a vertex id (a string), not {json_type(x)}",
                              gkey, x)
                if x not in vertices:
                    self.fail("group names an unknown vertex", gkey, x)
            out[name] = list(members)
        return out
