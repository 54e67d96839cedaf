"""The world of a grounded PDDL task: reachable states as a p-graph (MODEL §1–§2).

:func:`explore` searches the states reachable from the initial state,
breadth first, and builds the planning problem (W, V_goal):

- each reachable state s is an ``act`` vertex ``s<i>`` (``s0`` is the
  initial state, the others numbered in breadth-first order);
- each ground action a applicable at s leads, by the event
  ``a`` (``move(hall,kitchen)``), to an ``obs`` vertex ``s<i>.<a>``
  (``s0.move_hall_kitchen``: the action's group-style name);
- each outcome of a's effect (one for a deterministic action, one per
  choice of its ``oneof``\\ s otherwise) leads from that ``obs`` vertex to the
  successor state, labelled by the observation model
  (:mod:`synth.files.pddl.observations`); outcomes reaching the same
  state share one edge;
- V_goal: the ``act`` vertices whose state satisfies the problem's goal;
- each fluent atom that holds in some reachable state is a group (named by
  :func:`synth.files.pddl.names.group_name`, ``at_r_kitchen``) holding the
  ``act`` vertices whose state has the atom and the ``obs`` vertices
  (s, a) after them: while a's outcome is pending the world is still in s.

Vertex names never equal a group name: if a group is called like
``s<digits>`` (or ``s<digits>.…``), the letter is doubled until none is.
The exploration stops with an InputError as soon as more than
``max_states`` states are reached, and when one ground action has more
than ``max_states`` outcomes in one state; with a deadline, with
:class:`~synth.errors.Timeout` once it passes (checked every few hundred
states).  It visits only reachable states and, at each, only the ground
actions whose precondition can hold there: actions are indexed by one
positive precondition atom, so a state looks only at the actions keyed by
its own atoms (and at those without a positive atom).

Functions
---------
explore

Classes
-------
Imported

>>> from synth.files.pddl.task import parse_task
>>> task = parse_task('''(define (domain coin) (:requirements :non-deterministic)
...   (:predicates (heads) (tossed))
...   (:action toss :parameters () :precondition (not (tossed))
...    :effect (and (tossed) (oneof (heads) (not (heads))))))''',
...   "(define (problem once) (:domain coin) (:init) (:goal (heads)))")
>>> imp = explore(task)
>>> imp.world.types["s0"], sorted(imp.world.out("s0.toss")), sorted(imp.goal)
('act', ['[+heads,+tossed]', '[+tossed]'], ['s1'])
"""

from __future__ import annotations

import re
import time
from dataclasses import dataclass, field
from functools import cached_property, lru_cache
from types import MappingProxyType
from typing import Callable, Mapping

from synth.deadline import NO_DEADLINE, Deadline
from synth.errors import InputError
from synth.files.pddl.names import group_name, term_text
from synth.files.limits import checked, on_time
from synth.files.pddl.observations import Sensors, outcome_label
from synth.files.pddl.semantics import TooManyOutcomes, as_literals, holds, outcomes, successor
from synth.files.pddl.task import Task
from synth.model.ops import new_pgraph
from synth.model.pgraph import ACT, OBS, Edge, PGraph

#: States explored between two looks at the clock (deadline and progress).
CHECK_EVERY = 256

__all__ = ["explore", "Imported", "MAX_STATES"]

#: The default bound on the number of reachable states.
MAX_STATES = 100_000


@dataclass(frozen=True, eq=False)
class Imported:
    """A PDDL task as a synth planning problem (W, V_goal) (MODEL §2).

    ``bare`` is W without its groups (state-determined, ``act`` vertices
    first in each state's block), ``goal`` V_goal, ``states`` maps each
    ``act`` vertex to the fluent atoms true in its state, ``task`` is the
    grounded task.  The groups come by blocks (MODEL §5): ``blocks[i]`` is
    state i's act vertex and the obs vertices after it, ``block_groups``
    maps each group to the states (block indices, increasing) where its
    atom holds.  ``renamed``: names of the PDDL files renamed before parsing
    (:mod:`synth.files.pddl.keywords`).  ``world`` is W with the groups, built on first use: a
    group per atom lists every vertex of its states, which on large worlds
    costs more than the rest of the import (``write_imported`` writes the
    blocks instead).
    """

    bare: PGraph
    goal: frozenset
    states: Mapping[str, frozenset] = field(repr=False)
    task: Task = field(repr=False)
    blocks: tuple = field(default=(), repr=False)
    block_groups: Mapping[str, tuple] = field(default_factory=dict, repr=False)
    renamed: Mapping[str, str] = field(default_factory=dict, repr=False)

    @cached_property
    def world(self) -> PGraph:
        """W with its groups (each the union of its blocks)."""
        w, blocks = self.bare, self.blocks
        groups = {name: [v for i in ids for v in blocks[i]]
                  for name, ids in self.block_groups.items()}
        return new_pgraph(dict(w.types), w.initial, w.edges, w.actions, w.observations, groups)

    def summary(self) -> dict:
        """Counts for a report: states, vertices, edges, goal states, groups, events."""
        w = self.bare
        return {"domain": self.task.domain, "problem": self.task.problem,
                "states": len(self.states), "vertices": len(w.vertices), "edges": len(w.edges),
                "goal": len(self.goal), "groups": len(self.block_groups),
                "actions": len(w.actions), "observations": len(w.observations)}


def _describe(state: frozenset, limit: int = 6) -> str:
    atoms = sorted(term_text(a) for a in state)
    shown = ", ".join(atoms[:limit]) + (f", … ({len(atoms)} atoms)" if len(atoms) > limit else "")
    return "{" + shown + "}"


@lru_cache(maxsize=1 << 14)
def _change_label(added: frozenset, deleted: frozenset) -> str:
    """:func:`outcome_label` of a change, cached: few distinct changes recur in many states."""
    return outcome_label(deleted, added)


def explore(task: Task, sensors: Sensors | None = None, *, max_states: int = MAX_STATES,
            deadline: Deadline = NO_DEADLINE,
            progress: Callable[[int, int, float], None] | None = None) -> Imported:
    """The world, goal, groups and states of ``task`` (see the module docstring).

    Parameters
    ----------
    task : Task
        A grounded task (:func:`synth.files.pddl.task.load_task`).
    sensors : Sensors, optional
        The observation model; by default labels observe the outcome.
    max_states : int
        The most reachable states allowed.
    deadline : Deadline, optional
        A :class:`~synth.deadline.Deadline`: past it, :class:`~synth.errors.Timeout`.
    progress : callable, optional
        ``progress(done, found, seconds)``, about once a second: states
        expanded, states found, seconds since the start.

    Returns
    -------
    Imported

    Raises
    ------
    Timeout
        The deadline passed.
    InputError
        More than ``max_states`` reachable states (named with the limit),
        more than ``max_states`` outcomes of one action in one state, or
        a sensor model under which two outcomes of one (s, a) with the same
        label reach different states (naming the state, action and label).
    """
    index: dict[frozenset, int] = {task.initial: 0}
    order: list[frozenset] = [task.initial]
    moves: list[list[tuple]] = []           # per state: (action, {label: state index})
    applicable = _applicability(task)
    fixed: dict = {}                        # action → outcomes, when they do not depend on s
    start = time.monotonic()
    shown = start
    i = 0
    while i < len(order):
        if i % CHECK_EVERY == 0 and (deadline.limited or progress is not None):
            on_time(deadline, f"importing the PDDL problem (exploring: {i} states expanded, "
                              f"{len(order)} found)")
            now = time.monotonic()
            if progress is not None and now - shown >= 1.0:
                progress(i, len(order), now - start)
                shown = now
        s = order[i]
        row = []
        for a in applicable(s):
            try:
                outs = fixed.get(a.term)
                if outs is None:
                    outs = outcomes(a.effect, s, max_states)
                    if not _reads_state(a.effect):
                        fixed[a.term] = outs
            except TooManyOutcomes:
                raise InputError(f"action {a.event} has more than {max_states} outcomes in the "
                                 f"state {_describe(s)} (the limit --max-states {max_states} "
                                 f"bounds them too)", file=task.problem_file, key="--max-states",
                                 value=max_states) from None
            targets: dict[str, frozenset] = {}
            for o in outs:
                t = successor(s, o)
                label = (_change_label(t - s, s - t) if sensors is None
                         else sensors.label(a.term, t))
                other = targets.setdefault(label, t)
                if other != t:
                    differ = ", ".join(sorted(term_text(x) for x in other ^ t)[:6])
                    raise InputError(
                        f"the sensor model makes the world not state-determined: in the state "
                        f"{_describe(s)}, action {a.event} has two outcomes with the same "
                        f"observation {label} that reach different states (they differ in "
                        f"{differ}); reveal an atom that tells them apart",
                        file=sensors.file if sensors else None, value=label)
            succ = {}
            for label, t in targets.items():
                if t not in index:
                    if len(order) >= max_states:
                        raise InputError(f"the problem has more than {max_states} reachable "
                                         f"states (the limit; raise it with --max-states)",
                                         file=task.problem_file, key="--max-states",
                                         value=max_states)
                    index[t] = len(order)
                    order.append(t)
                succ[label] = index[t]
            row.append((a, succ))
        moves.append(row)
        i += 1
    on_time(deadline, "importing the PDDL problem (building the world)")
    return _build(task, order, moves, deadline)


def _reads_state(effect) -> bool:
    """Whether the outcomes of ``effect`` depend on the state (it has a ``when``)."""
    kind = effect[0]
    return kind == "when" or (kind in ("and", "oneof") and any(map(_reads_state, effect[1])))


def _applicability(task: Task):
    """A function from a state to the ground actions applicable there, in ``task`` order.

    Preconditions that are conjunctions of literals are tested as set
    inclusions, and only when one of their positive atoms (the key) is in
    the state; the others are evaluated by :func:`holds`.  The key is the
    positive atom that the fewest actions' preconditions mention (ties: the
    least atom), so an atom most states hold (``(handempty)``) is rarely a
    key and a state wakes few actions that then fail their test.
    """
    literal = [(n, a, as_literals(a.precondition)) for n, a in enumerate(task.actions)]
    uses: dict = {}
    for _, _, lits in literal:
        for atom in (lits[0] if lits else ()):
            uses[atom] = uses.get(atom, 0) + 1
    by_key: dict = {}
    free = []
    for n, a, lits in literal:
        if lits is None:
            free.append((n, a, None))
        elif lits[0]:
            key = min(lits[0], key=lambda x: (uses[x], x))
            by_key.setdefault(key, []).append((n, a, lits))
        else:
            free.append((n, a, lits))

    def applicable(s: frozenset) -> list:
        found = [x for x in free]
        for atom in s:
            found.extend(by_key.get(atom, ()))
        found.sort()                    # by task order: the numbers n are distinct
        return [a for _, a, lits in found
                if (holds(a.precondition, s) if lits is None
                    else lits[0] <= s and not lits[1] & s)]
    return applicable


def _vertex_prefix(groups) -> str:
    prefix = "s"
    while any(re.fullmatch(re.escape(prefix) + r"[0-9]+(\..*)?", g) for g in groups):
        prefix += "s"
    return prefix


def _build(task: Task, order: list[frozenset], moves: list[list[tuple]],
           deadline: Deadline = NO_DEADLINE) -> Imported:
    atoms = sorted({a for s in order for a in s})
    names = {a: group_name(a) for a in atoms}
    prefix = _vertex_prefix(names.values())
    act = [f"{prefix}{i}" for i in range(len(order))]
    types: dict[str, str] = {}
    edges = []
    actions, observations = set(), set()
    members: dict[str, list[int]] = {names[a]: [] for a in atoms}     # group → states
    blocks = []
    suffix = {}
    for i, (s, row) in enumerate(checked(zip(order, moves), deadline, "importing the PDDL "
                                         "problem (building the world)", CHECK_EVERY)):
        types[act[i]] = ACT
        here = [act[i]]
        for a, succ in row:
            tail = suffix.get(a.term)
            if tail is None:
                tail = suffix[a.term] = "." + group_name(a.term)
            o = act[i] + tail
            types[o] = OBS
            here.append(o)
            actions.add(a.event)
            edges.append(Edge(act[i], o, frozenset((a.event,))))
            by_target: dict[int, list[str]] = {}
            for label, j in succ.items():
                by_target.setdefault(j, []).append(label)
                observations.add(label)
            edges.extend(Edge(o, act[j], frozenset(ls)) for j, ls in by_target.items())
        blocks.append(tuple(here))
        for a in s:
            members[names[a]].append(i)
    # one Edge per (source, target) already: no merging needed (the graph is still validated)
    world = new_pgraph(types, [act[0]], edges, actions, observations)
    on_time(deadline, "importing the PDDL problem (building the world)")
    goal = frozenset(act[i] for i, s in enumerate(order) if holds(task.goal, s))
    states = MappingProxyType({act[i]: s for i, s in enumerate(order)})
    return Imported(world, goal, states, task, tuple(blocks),
                    MappingProxyType({g: tuple(ids) for g, ids in members.items()}))
