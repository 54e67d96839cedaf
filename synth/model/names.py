"""The names of a stipulation (MODEL §3): how a NAME is written, which strings may be one,
and the vertices a set of names stands for.

A NAME is ``[A-Za-z0-9_.]+`` or a double-quoted string; the keywords of the grammar
(:data:`synth.model.grammar.KEYWORDS`) are reserved, so a vertex called like one is
written quoted.  A name in ``groups`` is a group, any other name a world vertex.

>>> name_text("yard"), name_text("only"), set_text(("a", "b c"))
('yard', '"only"', '{a, "b c"}')

Classes
-------
Names

Functions
---------
name_text, check_name, set_text, members
"""

from __future__ import annotations

import re
from typing import Iterable, Mapping

from synth.model.grammar import KEYWORDS

__all__ = ["name_text", "check_name", "Names", "set_text", "members"]

_BARE_NAME = re.compile(r"[A-Za-z0-9_.]+")


def name_text(name: str) -> str:
    """``name`` as it is written in a formula: bare when it can be, else quoted."""
    if _BARE_NAME.fullmatch(name) and name not in KEYWORDS:
        return name
    return f'"{name}"'


def check_name(name: object) -> None:
    """A name of a formula is a string without a double quote (``TypeError``,
    ``ValueError`` otherwise)."""
    if not isinstance(name, str):
        raise TypeError(f"a name must be a string, not {type(name).__name__}")
    if '"' in name:
        raise ValueError(f"a name cannot contain '\"': {name!r}")


class Names(tuple):
    """The ``names`` field of :class:`synth.model.formula.SetTest` and ``Count``.

    A plain tuple of strings that can also be called, so that ``f.names()``
    returns the frozenset of names like on every other ``Formula``.
    """

    __slots__ = ()

    def __call__(self) -> frozenset[str]:
        return frozenset(self)


def set_text(names: tuple[str, ...]) -> str:
    """A set S as it is written in a formula: one name, or ``{a, b, ...}``."""
    if len(names) == 1:
        return name_text(names[0])
    return "{" + ", ".join(name_text(n) for n in names) + "}"


def members(names: Iterable[str], groups: Mapping[str, Iterable]) -> frozenset:
    """The vertices a set of names stands for.

    A group name contributes its members, any other name the vertex itself.

    >>> sorted(members(["yard", "L"], {"yard": {"B", "F"}}))
    ['B', 'F', 'L']
    """
    out: set = set()
    for n in names:
        if n in groups:
            out.update(groups[n])
        else:
            out.add(n)
    return frozenset(out)
