"""What a ground PDDL formula or effect means in a state (MODEL §1–§2: the world's
transitions of an imported task).

Ground formulas are ``True``, ``False``, ``("atom", atom)``, ``("not", f)``,
``("and", (f, …))`` and ``("or", (f, …))``; ground effects are ``("add", atom)``,
``("del", atom)``, ``("and", (e, …))``, ``("oneof", (e, …))`` and ``("when", formula,
e)`` (:mod:`synth.files.pddl.task` builds them); a state is a frozenset of fluent
atoms.

Functions
---------
holds, as_literals, outcomes, successor

Classes
-------
TooManyOutcomes
"""

from __future__ import annotations

from typing import Mapping

__all__ = ["holds", "as_literals", "outcomes", "successor", "TooManyOutcomes"]


class TooManyOutcomes(Exception):
    """Raised by :func:`outcomes` when an effect has more outcomes than its limit."""


def holds(formula: object, state: frozenset) -> bool:
    """Whether the ground formula holds in ``state`` (a set of fluent atoms).

    >>> holds(("or", (("atom", ("p",)), ("not", ("atom", ("q",))))), frozenset({("q",)}))
    False
    """
    if formula is True or formula is False:
        return formula
    kind = formula[0]
    if kind == "atom":
        return formula[1] in state
    if kind == "not":
        return not holds(formula[1], state)
    if kind == "and":
        return all(holds(f, state) for f in formula[1])
    return any(holds(f, state) for f in formula[1])


def as_literals(formula: object) -> tuple[frozenset, frozenset] | None:
    """``(positive, negative)`` atoms if the ground formula is a conjunction of literals
    (conjunctions inside it included), else None.

    Then ``formula`` holds in s iff ``positive <= s`` and ``not (negative & s)``.

    >>> as_literals(("and", (("atom", ("p",)), ("not", ("atom", ("q",))))))
    (frozenset({('p',)}), frozenset({('q',)}))
    >>> as_literals(("and", (("atom", ("p",)), ("and", (("not", ("atom", ("q",))),)))))
    (frozenset({('p',)}), frozenset({('q',)}))
    >>> as_literals(True), as_literals(("or", (("atom", ("p",)), ("atom", ("q",)))))
    ((frozenset(), frozenset()), None)
    """
    pos, neg = set(), set()
    todo = [formula]
    while todo:
        f = todo.pop()
        if f is True:
            continue
        if f is not False and f[0] == "and":         # nested: a forall's body
            todo.extend(f[1])
        elif f is not False and f[0] == "atom":
            pos.add(f[1])
        elif f is not False and f[0] == "not" and f[1][0] == "atom":
            neg.add(f[1][1])
        else:
            return None
    return frozenset(pos), frozenset(neg)


def outcomes(effect: object, state: frozenset, limit: int | None = None) -> list[tuple[frozenset, frozenset]]:
    """The outcomes of a ground effect in ``state``: distinct (adds, deletes) pairs, in order.

    ``and`` combines one outcome of each part (all combinations), ``oneof``
    offers the outcomes of each of its parts, ``when`` applies its effect
    if its condition holds in ``state`` (else it does nothing).

    Parameters
    ----------
    effect : ground effect
    state : frozenset of atoms
        Where the effect is applied (conditions are read there).
    limit : int, optional
        Raise :class:`TooManyOutcomes` as soon as more than ``limit``
        distinct pairs arise at any step.

    Returns
    -------
    list of (frozenset, frozenset)

    Examples
    --------
    >>> e = ("and", (("oneof", (("add", ("p",)), ("add", ("q",)))), ("del", ("r",))))
    >>> [(sorted(a), sorted(d)) for a, d in outcomes(e, frozenset())]
    [([('p',)], [('r',)]), ([('q',)], [('r',)])]
    """
    kind = effect[0]
    if kind == "add":
        return [(frozenset([effect[1]]), frozenset())]
    if kind == "del":
        return [(frozenset(), frozenset([effect[1]]))]
    if kind == "when":
        return outcomes(effect[2], state, limit) if holds(effect[1], state) else \
            [(frozenset(), frozenset())]
    if kind == "oneof":
        found: dict = {}
        for part in effect[1]:
            found.update(dict.fromkeys(outcomes(part, state, limit)))
            _check_limit(found, limit)
        return list(found)
    parts = effect[1]
    if (limit is None or limit >= 1) and all(p[0] == "add" or p[0] == "del" for p in parts):
        # literals only: the one combination below, without building the others
        return [(frozenset([p[1] for p in parts if p[0] == "add"]),
                 frozenset([p[1] for p in parts if p[0] == "del"]))]
    combined: dict = {(frozenset(), frozenset()): None}
    for part in parts:
        options = outcomes(part, state, limit)
        combined = {(a | a2, d | d2): None for a, d in combined for a2, d2 in options}
        _check_limit(combined, limit)
    return list(combined)


def _check_limit(found: Mapping, limit: int | None) -> None:
    if limit is not None and len(found) > limit:
        raise TooManyOutcomes(limit)


def successor(state: frozenset, outcome: tuple[frozenset, frozenset]) -> frozenset:
    """The state after an outcome: deletes first, then adds (an atom both added and deleted stays).

    >>> sorted(successor(frozenset({("p",), ("q",)}), (frozenset({("p",)}), frozenset({("p",), ("q",)}))))
    [('p',)]
    """
    adds, deletes = outcome
    return (state - deletes) | adds
