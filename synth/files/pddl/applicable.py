"""Which ground actions are applicable in a state, found from a parent state's (MODEL §1–§2).

The exploration of an imported task (:mod:`synth.files.pddl.world`) needs,
at each reachable state, the ground actions whose precondition holds there.
Testing every action at every state costs (actions × states); this module
finds them from the state's parent instead (the state it was first reached
from) and the change between the two, the way incremental successor
generators of planners do:

- an action whose precondition mentions no changed atom holds in the child
  iff it held in the parent;
- a conjunction of literals (``positive <= s`` and ``not negative & s``)
  can only become true when one of its positive atoms is added or one of
  its negative atoms deleted, and it stays true unless a positive atom is
  deleted or a negative one added;
- any other precondition is evaluated again (:func:`holds`) when it
  mentions a changed atom.

So a child looks at its parent's applicable actions and at the actions
indexed by the atoms that changed, not at every action.  The result is in
task order (action numbers increasing), the same list as
:func:`applicable_in` (which tests every action: the reference, used for
the initial state).  tests/test_pddl_applicable.py compares the two on
random tasks.

States are bit masks over the atoms here (a set operation is then an
integer operation).

Functions
---------
applicable_in, atoms_of, bits

Classes
-------
Applicability
"""

from __future__ import annotations

from collections import Counter
from itertools import chain
from typing import Iterable

from synth.files.pddl.semantics import as_literals, holds
from synth.files.pddl.task import Task

__all__ = ["Applicability", "applicable_in", "atoms_of", "bits"]


def applicable_in(task: Task, state: frozenset) -> list[int]:
    """The numbers of the actions of ``task`` whose precondition holds in ``state`` (all tested)."""
    return [n for n, a in enumerate(task.actions) if holds(a.precondition, state)]


def atoms_of(formula: object) -> Iterable[tuple]:
    """Every atom a ground formula mentions."""
    if formula is True or formula is False:
        return
    if formula[0] == "atom":
        yield formula[1]
    elif formula[0] == "not":
        yield from atoms_of(formula[1])
    else:
        for f in formula[1]:
            yield from atoms_of(f)


def bits(mask: int) -> Iterable[int]:
    """The positions of the 1 bits of ``mask``, lowest first."""
    while mask:
        low = mask & -mask
        yield low.bit_length() - 1
        mask ^= low


def _grouped(b: int, actions: list[tuple]) -> list[tuple]:
    """The literal actions ``(n, pos, neg)`` woken by bit ``b``, grouped by one more positive
    atom each must have: ``[(mask of that atom, or 0, [actions])]``.  The atom is, of
    the action's positive atoms other than ``b``, the one fewest of ``actions`` have, so
    a group is skipped whole when its atom is false (one test instead of one per action:
    an atom like ``(next-choose)`` in every precondition wakes hundreds)."""
    others = [list(bits(pos & ~(1 << b))) for _, pos, _ in actions]    # lowest first
    count = Counter(chain.from_iterable(others))
    groups: dict = {}
    for x, rest in zip(actions, others):
        # min keeps the first of equal counts: the lowest bit, as rest is increasing
        c = (1 << min(rest, key=count.__getitem__)) if rest else 0
        groups.setdefault(c, []).append(x)
    return list(groups.items())


class Applicability:
    """The applicable actions (numbers into ``task.actions``) of states, from a parent's.

    States are bit masks over the atoms: ``bit[atom]`` is the mask of an
    atom that can hold (an atom without one never holds).  ``initial(s)``
    tests every action on the state ``s`` (a frozenset); ``child(parent,
    added, deleted, t, mask)`` gives those of the state ``t`` (frozenset and
    ``mask``), reached from a state whose applicable actions are ``parent``
    by adding the atoms of the mask ``added`` and deleting those of
    ``deleted``.
    """

    def __init__(self, task: Task, bit: dict):
        self.task = task
        width = max(bit.values(), default=1).bit_length()
        self.literals: list = []    # per action: (positive mask, negative mask) or None
        self.up: list = [[] for _ in range(width)]      # bit → (n, pos, neg), positive there
        self.down: list = [[] for _ in range(width)]    # bit → (n, pos, neg), negative there
        self.other: list = [[] for _ in range(width)]   # bit → the other actions
        for n, a in enumerate(task.actions):
            lits = as_literals(a.precondition)
            if lits is None:
                self.literals.append(None)
                for atom in set(atoms_of(a.precondition)):
                    if atom in bit:
                        self.other[bit[atom].bit_length() - 1].append(n)
                continue
            if not lits[0] <= bit.keys():           # needs an atom that never holds
                self.literals.append((-1, -1))
                continue
            pos = sum(bit[x] for x in lits[0])
            neg = sum(bit[x] for x in lits[1] if x in bit)
            self.literals.append((pos, neg))
            for b in bits(pos):
                self.up[b].append((n, pos, neg))
            for b in bits(neg):
                self.down[b].append((n, pos, neg))
        self.up = [_grouped(b, xs) for b, xs in enumerate(self.up)]
        self.down = [_grouped(b, xs) for b, xs in enumerate(self.down)]

    def initial(self, state: frozenset) -> list[int]:
        return applicable_in(self.task, state)

    def child(self, parent: list[int], added: int, deleted: int, state: frozenset,
              mask: int) -> list[int]:
        up, down, other, literals = self.up, self.down, self.other, self.literals
        found: set = set()
        retest: set = set()         # the other actions that mention a changed atom
        for b in bits(added):       # literal actions that may have become true
            for c, xs in up[b]:
                if mask & c == c:
                    found.update([n for n, p, q in xs if mask & p == p and not mask & q])
            retest.update(other[b])
        for b in bits(deleted):
            for c, xs in down[b]:
                if mask & c == c:
                    found.update([n for n, p, q in xs if mask & p == p and not mask & q])
            retest.update(other[b])
        for n in parent:            # those that held: do they still?
            lits = literals[n]
            if lits is None:
                if n not in retest:
                    found.add(n)
            elif not (lits[0] & deleted or lits[1] & added):
                found.add(n)
        actions = self.task.actions
        found.update([n for n in retest if holds(actions[n].precondition, state)])
        return sorted(found)
