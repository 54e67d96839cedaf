"""Names of PDDL things inside synth: events, labels, groups (MODEL §1, §3).

PDDL identifiers are case-insensitive, so every name is lowercased first.
A ground atom or ground action is a tuple of names ``(predicate, arg, …)``.

- :func:`term_text` writes it in functional notation, ``at(r,kitchen)``
  (``raining`` when it has no arguments): the action events, the atoms in
  observation labels and in ``states.json``.  No space, so a stream of
  events stays readable when printed with spaces between them.
- :func:`group_name` writes it as a NAME of the stipulation grammar
  (MODEL §3, ``[A-Za-z0-9_.]+``): each name with ``_`` doubled and ``-``
  turned into ``.``, the names joined by a single ``_``.  ``(at r kitchen)``
  is ``at_r_kitchen``, ``(in living-room)`` is ``in_living.room``,
  ``(on_top a)`` is ``on__top_a``.

:func:`group_name` is injective on tuples of PDDL names: a PDDL name is
``[a-z][a-z0-9_-]*`` (after lowercasing), so it never starts with ``_``;
reading a group name from the left, ``__`` is a ``_`` inside a name, a
single ``_`` (always followed by a letter) separates two names, and ``.``
is a ``-``.  :func:`split_group_name` is that inverse.

>>> term_text(("at", "r", "kitchen")), group_name(("at", "r", "kitchen"))
('at(r,kitchen)', 'at_r_kitchen')
>>> group_name(("on_top", "living-room"))
'on__top_living.room'
>>> split_group_name("on__top_living.room")
('on_top', 'living-room')
"""

from __future__ import annotations

import re
from functools import lru_cache
from typing import Sequence

__all__ = ["term_text", "group_name", "split_group_name", "PDDL_NAME"]

#: A PDDL name (lowercased), as the ``pddl`` package's grammar reads it.
PDDL_NAME = re.compile(r"[a-z][a-z0-9_-]*\Z")


@lru_cache(maxsize=1 << 16)
def term_text(term: tuple[str, ...]) -> str:
    """``(name, arg, …)`` in functional notation: ``name(arg,…)``, or ``name`` alone.

    >>> term_text(("wait",)), term_text(("move", "hall", "kitchen"))
    ('wait', 'move(hall,kitchen)')
    """
    head, *args = term
    return f"{head}({','.join(args)})" if args else head


def group_name(term: Sequence[str]) -> str:
    """The NAME of the group of ground atom ``term`` (injective, see the module docstring).

    >>> group_name(("raining",)), group_name(("at_x", "y")), group_name(("at", "x_y"))
    ('raining', 'at__x_y', 'at_x__y')
    """
    return "_".join(part.replace("_", "__").replace("-", ".") for part in term)


def split_group_name(name: str) -> tuple[str, ...]:
    """The tuple of PDDL names that :func:`group_name` turned into ``name``.

    Parameters
    ----------
    name : str
        A value of :func:`group_name`.

    Returns
    -------
    tuple of str

    Raises
    ------
    ValueError
        If ``name`` is not a value of :func:`group_name`.

    Examples
    --------
    >>> split_group_name("at__x_y"), split_group_name("at_x__y")
    (('at_x', 'y'), ('at', 'x_y'))
    """
    parts, current, i = [], [], 0
    while i < len(name):
        if name.startswith("__", i):
            current.append("_")
            i += 2
        elif name[i] == "_":
            parts.append("".join(current))
            current = []
            i += 1
        else:
            current.append("-" if name[i] == "." else name[i])
            i += 1
    parts.append("".join(current))
    if not all(PDDL_NAME.match(p) for p in parts):
        raise ValueError(f"not a group name of ground atoms: {name!r}")
    return tuple(parts)
