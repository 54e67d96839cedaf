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
actions whose precondition can hold there: a state's applicable actions
are found from those of the state it was first reached from and the atoms
that changed (:mod:`synth.files.pddl.applicable`).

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
from functools import cached_property
from types import MappingProxyType
from typing import Callable, Mapping

from synth.deadline import NO_DEADLINE, Deadline
from synth.errors import InputError
from synth.files.pddl.names import group_name, term_text
from synth.files.limits import checked, on_time
from synth.files.pddl.observations import Sensors, outcome_label
from synth.files.pddl.applicable import Applicability, atoms_of, bits
from synth.files.pddl.semantics import TooManyOutcomes, holds, outcomes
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

    ``goal`` is V_goal, ``states`` maps each ``act`` vertex to the fluent
    atoms true in its state, ``task`` is the grounded task.  ``moves[i]``
    lists state i's applicable ground actions in task order, each with its
    outcomes as ``{label: successor state index}``; ``prefix`` is the
    letter(s) of the vertex names (``s``), ``atoms`` the atoms true in some
    state (sorted).  The groups come by blocks (MODEL §5): ``blocks[i]`` is
    state i's act vertex and the obs vertices after it, ``block_groups``
    maps each group to the states (block indices, increasing) where its
    atom holds.  ``renamed``: names of the PDDL files renamed before parsing
    (:mod:`synth.files.pddl.keywords`).

    ``bare`` (W without its groups, state-determined, ``act`` vertices first
    in each state's block, validated) and ``world`` (W with the groups) are
    built on first use: on large worlds they cost more than the exploration,
    and ``write_imported`` writes the files from ``moves`` instead
    (:mod:`synth.files.pddl.text`).
    """

    goal: frozenset
    states: Mapping[str, frozenset] = field(repr=False)
    task: Task = field(repr=False)
    moves: tuple = field(default=(), repr=False)
    prefix: str = "s"
    atoms: tuple = field(default=(), repr=False)
    block_groups: Mapping[str, tuple] = field(default_factory=dict, repr=False)
    renamed: Mapping[str, str] = field(default_factory=dict, repr=False)

    @cached_property
    def _obs_names(self) -> list[list[str]]:
        """Per state, the names of its obs vertices (in ``moves`` order)."""
        tails: dict = {}
        out = []
        for i, row in enumerate(self.moves):
            s = f"{self.prefix}{i}"
            here = []
            for a, _ in row:
                tail = tails.get(a.term)
                if tail is None:
                    tail = tails[a.term] = "." + group_name(a.term)
                here.append(s + tail)
            out.append(here)
        return out

    @cached_property
    def blocks(self) -> tuple:
        """``blocks[i]``: state i's act vertex and its obs vertices."""
        return tuple((f"{self.prefix}{i}", *obs) for i, obs in enumerate(self._obs_names))

    @cached_property
    def bare(self) -> PGraph:
        """W without its groups (validated as it is built)."""
        act = [f"{self.prefix}{i}" for i in range(len(self.moves))]
        types: dict[str, str] = {}
        edges = []
        actions, observations = set(), set()
        for i, (row, obs) in enumerate(zip(self.moves, self._obs_names)):
            types[act[i]] = ACT
            for (a, succ), o in zip(row, obs):
                types[o] = OBS
                actions.add(a.event)
                edges.append(Edge(act[i], o, frozenset((a.event,))))
                by_target: dict[int, list[str]] = {}
                for label, j in succ.items():
                    by_target.setdefault(j, []).append(label)
                    observations.add(label)
                edges.extend(Edge(o, act[j], frozenset(ls)) for j, ls in by_target.items())
        # one Edge per (source, target) already: no merging needed (the graph is still validated)
        return new_pgraph(types, [act[0]], edges, actions, observations)

    @cached_property
    def world(self) -> PGraph:
        """W with its groups (each the union of its blocks)."""
        w, blocks = self.bare, self.blocks
        groups = {name: [v for i in ids for v in blocks[i]]
                  for name, ids in self.block_groups.items()}
        return new_pgraph(dict(w.types), w.initial, w.edges, w.actions, w.observations, groups)

    def summary(self) -> dict:
        """Counts for a report: states, vertices, edges, goal states, groups, events."""
        actions, observations = set(), set()
        vertices = edges = 0
        for row in self.moves:
            vertices += 1 + len(row)
            edges += len(row)
            for a, succ in row:
                actions.add(a.term)
                observations.update(succ)
                edges += len(set(succ.values()))
        return {"domain": self.task.domain, "problem": self.task.problem,
                "states": len(self.states), "vertices": vertices, "edges": edges,
                "goal": len(self.goal), "groups": len(self.block_groups),
                "actions": len(actions), "observations": len(observations)}


def _describe(state: frozenset, limit: int = 6) -> str:
    atoms = sorted(term_text(a) for a in state)
    shown = ", ".join(atoms[:limit]) + (f", … ({len(atoms)} atoms)" if len(atoms) > limit else "")
    return "{" + shown + "}"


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
    atom_of = sorted(task.atoms)
    bit = {x: 1 << k for k, x in enumerate(atom_of)}
    start_mask = _mask(task.initial, bit)
    index: dict[int, int] = {start_mask: 0}         # state (as a mask) → its number
    order: list[frozenset] = [task.initial]
    masks: list[int] = [start_mask]
    moves: list[list[tuple]] = []           # per state: (action, {label: state index})
    gen = Applicability(task, bit)
    actions = task.actions
    usable: list[list[int]] = [gen.initial(task.initial)]     # per state: applicable actions
    came: list[tuple] = [()]                # per state but s0: (parent, added, deleted masks)
    conditions: dict = {}                   # action → mask of the atoms its whens read
    fixed: dict = {}                        # (action, those atoms of s) → outcomes
    labels: dict = {}                       # (added, deleted) masks → default label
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
        s, S = order[i], masks[i]
        if i:
            parent, added, deleted = came[i]
            usable.append(gen.child(usable[parent], added, deleted, s, S))
        row = []
        for n in usable[i]:
            a = actions[n]
            reads = conditions.get(n)
            if reads is None:
                reads = conditions[n] = _mask(_condition_atoms(a.effect), bit)
            key = (n, S & reads)        # the outcomes depend on these atoms only
            outs = fixed.get(key)
            if outs is None:
                outs = fixed[key] = _outcome_masks(a, s, bit, task, max_states)
            targets: dict[str, tuple] = {}
            for adds, dels, A, D in outs:
                T = (S & ~D) | A                        # semantics.successor
                if sensors is None:
                    change = (A & ~S, D & S & ~A)       # added, deleted
                    label = labels.get(change)
                    if label is None:
                        label = labels[change] = outcome_label(_atoms(change[1], atom_of),
                                                               _atoms(change[0], atom_of))
                else:
                    label = sensors.label(a.term, (s - dels) | adds)
                other = targets.setdefault(label, (T, adds, dels))
                if other[0] != T:
                    _not_determined(s, a, label, other[0] ^ T, atom_of, sensors)
            succ = {}
            for label, (T, adds, dels) in targets.items():
                j = index.get(T)
                if j is None:
                    if len(order) >= max_states:
                        raise InputError(f"the problem has more than {max_states} reachable "
                                         f"states (the limit; raise it with --max-states)",
                                         file=task.problem_file, key="--max-states",
                                         value=max_states)
                    j = index[T] = len(order)
                    order.append((s - dels) | adds)
                    masks.append(T)
                    came.append((i, T & ~S, S & ~T))
                succ[label] = j
            row.append((a, succ))
        moves.append(row)
        i += 1
    on_time(deadline, "importing the PDDL problem (building the world)")
    return _build(task, order, moves, deadline)


def _mask(atoms, bit: dict) -> int:
    """The bit mask of ``atoms`` (those without a bit never hold: left out)."""
    m = 0
    for x in atoms:
        m |= bit.get(x, 0)
    return m


def _atoms(mask: int, atom_of: list) -> frozenset:
    return frozenset(atom_of[b] for b in bits(mask))


def _outcome_masks(a, s: frozenset, bit: dict, task: Task, max_states: int) -> list[tuple]:
    """The outcomes of action ``a`` in ``s``: (adds, deletes, their masks), in order."""
    try:
        pairs = outcomes(a.effect, s, max_states)
    except TooManyOutcomes:
        raise InputError(f"action {a.event} has more than {max_states} outcomes in the "
                         f"state {_describe(s)} (the limit --max-states {max_states} "
                         f"bounds them too)", file=task.problem_file, key="--max-states",
                         value=max_states) from None
    return [(adds, dels, _mask(adds, bit), _mask(dels, bit)) for adds, dels in pairs]


def _not_determined(s: frozenset, a, label: str, differ: int, atom_of: list, sensors) -> None:
    """Raise: two outcomes of ``a`` in ``s`` look alike (``label``) but reach other states."""
    shown = ", ".join(sorted(term_text(atom_of[b]) for b in bits(differ))[:6])
    raise InputError(
        f"the sensor model makes the world not state-determined: in the state "
        f"{_describe(s)}, action {a.event} has two outcomes with the same "
        f"observation {label} that reach different states (they differ in "
        f"{shown}); reveal an atom that tells them apart",
        file=sensors.file if sensors else None, value=label)


def _condition_atoms(effect) -> set:
    """The atoms the ``when`` conditions of ``effect`` read: its outcomes in a state
    depend on those atoms of the state only."""
    out: set = set()
    todo = [effect]
    while todo:
        e = todo.pop()
        if e[0] == "when":
            out.update(atoms_of(e[1]))
            todo.append(e[2])
        elif e[0] in ("and", "oneof"):
            todo.extend(e[1])
    return out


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
    members: dict[str, list[int]] = {names[a]: [] for a in atoms}     # group → states
    where = {a: members[names[a]] for a in atoms}
    for i, s in enumerate(checked(order, deadline, "importing the PDDL problem (building the "
                                  "world)", CHECK_EVERY)):
        for a in s:
            where[a].append(i)
    on_time(deadline, "importing the PDDL problem (building the world)")
    goal = frozenset(act[i] for i, s in enumerate(order) if holds(task.goal, s))
    states = MappingProxyType(dict(zip(act, order)))
    return Imported(goal, states, task, tuple(moves), prefix, tuple(atoms),
                    MappingProxyType({g: tuple(ids) for g, ids in members.items()}))
