"""Observation labels of an imported PDDL world (MODEL §1: the labels on obs → act edges).

After a ground action a in state s, each outcome leads to a successor
state s'; the edge from the obs vertex (s, a) to s' carries a label:

- by default, *the outcome*: what changed, ``[+at(r,kitchen),-at(r,hall)]``
  (added atoms, then deleted ones, each sorted; ``[]`` when nothing
  changed).  Different successors of one (s, a) always differ in what
  changed, so the world stays state-determined.
- with a sensor file, *what the sensors reveal*: the revealed fluent atoms
  true in s', ``[at(r,kitchen)]`` (the other revealed atoms are false
  there).  Two outcomes of one (s, a) with the same label but different
  successors would make the world non-state-determined:
  :func:`synth.files.pddl.world.explore` refuses that with an error naming
  the state, the action and the label.

Labels start with ``[``, PDDL names never do, so no label is an action.

A sensor file is a JSON object::

    {"reveals": ["at", "door.open_*"],
     "actions": {"sense-door": ["locked"]}}

``reveals`` (optional): patterns of atoms every action's observation
reveals; ``actions`` (optional): action schema → patterns revealed by that
action *in addition*.  A pattern is a shell-style glob (``*``, ``?``,
``[…]``) matched against an atom's predicate name (``at``, every ``at``
atom) and against its group name (``at_r_kitchen``, see
:mod:`synth.files.pddl.names`).  A pattern that matches no fluent atom that
can hold is an error (a typo, or a static predicate, which never changes).

Functions
---------
outcome_label, sensors_from_json, load_sensors

Classes
-------
Sensors

>>> outcome_label(frozenset({("at", "hall")}), frozenset({("at", "kitchen")}))
'[+at(kitchen),-at(hall)]'
"""

from __future__ import annotations

from dataclasses import dataclass, field
from fnmatch import fnmatchcase
from functools import lru_cache
from types import MappingProxyType
from typing import Mapping

from synth.errors import InputError
from synth.files.io import document_kind, read_json
from synth.files.pddl.names import group_name, term_text
from synth.files.pddl.task import Atom, Task

__all__ = ["outcome_label", "Sensors", "sensors_from_json", "load_sensors", "matches"]

SENSOR_KEYS = ("reveals", "actions")


def outcome_label(state: frozenset, succ: frozenset) -> str:
    """The default label of the outcome ``state`` → ``succ``: the atoms added, then deleted.

    >>> outcome_label(frozenset({("p",)}), frozenset({("p",)}))
    '[]'
    """
    added = sorted(term_text(a) for a in succ - state)
    deleted = sorted(term_text(a) for a in state - succ)
    return "[" + ",".join([f"+{a}" for a in added] + [f"-{a}" for a in deleted]) + "]"


def matches(pattern: str, atom: Atom) -> bool:
    """Does the glob ``pattern`` match ``atom``'s predicate name or its group name?"""
    return fnmatchcase(atom[0], pattern) or fnmatchcase(group_name(atom), pattern)


@dataclass(frozen=True)
class Sensors:
    """A sensor model: the patterns every action reveals and those of each schema in addition.

    Build it with :func:`sensors_from_json`.

    >>> s = Sensors(("at",), MappingProxyType({"sense": ("locked",)}))
    >>> s.label(("sense", "d"), frozenset({("at", "hall"), ("locked", "d"), ("lit",)}))
    '[at(hall),locked(d)]'
    >>> s.label(("move", "d"), frozenset({("at", "hall"), ("locked", "d")}))
    '[at(hall)]'
    """

    reveals: tuple[str, ...] = ()
    actions: Mapping[str, tuple[str, ...]] = field(
        default_factory=lambda: MappingProxyType({}))
    file: str | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "_cache", lru_cache(maxsize=None)(self._reveals))

    def _reveals(self, schema: str, atom: Atom) -> bool:
        patterns = self.reveals + self.actions.get(schema, ())
        return any(matches(p, atom) for p in patterns)

    def reveals_atom(self, schema: str, atom: Atom) -> bool:
        """Whether the observation after an action of ``schema`` reveals ``atom``."""
        return self._cache(schema, atom)

    def label(self, action: Atom, succ: frozenset) -> str:
        """The label after ground action ``action`` reaching ``succ``: its revealed true atoms."""
        return "[" + ",".join(sorted(term_text(a) for a in succ
                                     if self.reveals_atom(action[0], a))) + "]"


def _patterns(raw: object, key: str, task: Task, file: str | None) -> tuple[str, ...]:
    if not isinstance(raw, list):
        raise InputError("must be a list of atom patterns (strings)", file=file, key=key,
                         value=raw)
    out = []
    for i, p in enumerate(raw):
        k = f"{key}[{i}]"
        if not isinstance(p, str) or not p:
            raise InputError("an atom pattern must be a non-empty string", file=file, key=k,
                             value=p)
        p = p.lower()
        if not any(matches(p, a) for a in task.atoms):
            preds = ", ".join(sorted({a[0] for a in task.atoms})) or "none"
            raise InputError(f"pattern matches no fluent atom that can hold (fluent "
                             f"predicates: {preds}; static predicates never change, so "
                             f"revealing them tells nothing)", file=file, key=k, value=p)
        out.append(p)
    return tuple(out)


def sensors_from_json(obj: object, task: Task, *, file: str | None = None) -> Sensors:
    """The sensor model described by the JSON value ``obj``, checked against ``task``.

    Parameters
    ----------
    obj : JSON value
        ``{"reveals": [pattern, …], "actions": {schema: [pattern, …]}}``,
        both keys optional.
    task : Task
        The grounded task (for its schemas and atoms).
    file : str, optional
        Named in error messages.

    Returns
    -------
    Sensors

    Raises
    ------
    InputError
        Not an object, an unknown key, a pattern that is no string or
        matches no fluent atom, an action that is no schema of the domain.
    """
    if not isinstance(obj, dict):
        raise InputError("a sensor file must be a JSON object with keys "
                         f"{', '.join(SENSOR_KEYS)}", file=file, value=obj)
    kind = document_kind(obj)
    if kind is not None:
        raise InputError(f"this is a {kind} file, but a sensor file is expected here "
                         f"({{\"reveals\": [...], \"actions\": {{...}}}})", file=file,
                         key=next(k for k in obj if k not in SENSOR_KEYS), value=kind)
    for k in obj:
        if k not in SENSOR_KEYS:
            raise InputError(f"unknown key; allowed keys: {', '.join(SENSOR_KEYS)}", file=file,
                             key=k, value=k)
    reveals = _patterns(obj.get("reveals", []), "reveals", task, file)
    raw = obj.get("actions", {})
    if not isinstance(raw, dict):
        raise InputError("must be an object (action schema → list of atom patterns)",
                         file=file, key="actions", value=raw)
    actions = {}
    for name, pats in raw.items():
        schema = name.lower()
        if schema not in task.schemas:
            raise InputError(f"not an action of the domain (actions: "
                             f"{', '.join(sorted(task.schemas))})", file=file,
                             key=f"actions.{name}", value=name)
        actions[schema] = actions.get(schema, ()) + _patterns(pats, f"actions.{name}", task, file)
    return Sensors(reveals, MappingProxyType(actions), file)


def load_sensors(path, task: Task) -> Sensors:
    """The sensor model in the JSON file ``path`` (see :func:`sensors_from_json`)."""
    return sensors_from_json(read_json(path), task, file=str(path))
