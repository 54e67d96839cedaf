"""Scalable, seeded families of synthesis problems (MODEL §4, §5, §7).

Two hand-made families grow the reference example in one direction each,
a third makes the smallest D grow, plus the random problems of
:mod:`synth.bench.generators`:

- :func:`home_problem`: the wheelchair home of MODEL §7 with k bedrooms (each
  with a motion sensor) and r kitchen-like rooms; the world records what the
  robot has learnt about the guest.  ``home_problem(2, 1)`` *is* the shipped
  ``examples/wheelchair/problem-quiet-yard.json``, up to vertex and edge order.
- :func:`grid_problem`: a robot on a width × height grid whose observer sees
  only whether a move was vertical or horizontal, and whether it bumped.
- :func:`corridor_problem`: two corridors, an observer who sees only that
  time passes, and a plan that waits: the smallest D has 2·(length + waits
  − 1) vertices (every home's has 2; the measured grids' have 5–8).
- ``FAMILIES["feasible"]``: random problems that have a D of some size.
- :data:`FAMILIES`: name → ``f(size, seed)``; :func:`generate` writes a
  family's problems to disk with :func:`write_problem`.

The seed shuffles only choices that do not change the problem's meaning
(vertex and edge order; which of several equivalent rooms or shortest routes
the plan uses; where walls and guarded cells go in a grid; which corridor
the plan takes and which of its cells is guarded): the same
arguments always give the same problem, in every process (no iteration over
hashed sets).

Each generator is built from shared pieces: its world from
:mod:`synth.bench.worlds`, then the shuffled world (``_shuffled_graph``),
a chain plan where the plan is one route (``_chain_plan``) and the problem
around them (``_problem``: the world's groups, the stipulations, a perfect
observer of the divulged plan).  Their code is a few lines; their
docstrings are long because they specify the families (the corridors' one
proves the size of the smallest D).

Functions
---------
home_problem, grid_problem, corridor_problem, corridor_variant, write_problem, generate

>>> from synth.model.solves import solves
>>> p = home_problem(3, 2, seed=1)
>>> len(p.world.vertices), solves(p.world, p.goal, p.plan, p.terminal).ok
(102, True)
>>> sorted(FAMILIES)
['corridors', 'feasible', 'grids', 'homes', 'random']
"""

from __future__ import annotations

import os
import random
from pathlib import Path
from types import MappingProxyType
from typing import Callable, Iterable, Sequence

from synth.bench.worlds import (AXES, GridWorld, HomeWorld, cell_name, corridor_world,
                                 home_names)
from synth.bench.generators import random_problem
from synth.files.io import problem_to_json, save_json
from synth.inference.observers import check
from synth.model.formula import check_names, parse
from synth.model.pgraph import ACT, OBS, PGraph
from synth.model.problem import DIVULGED, PERFECT, Problem, Stipulation

__all__ = ["home_problem", "grid_problem", "corridor_problem", "write_problem", "generate",
           "FAMILIES", "corridor_variant"]


# ------------------------------------------------------------------ helpers

#: The stipulations of the grids and the corridors: the robot is never known to be
#: guarded, and the goal region is known to be reached exactly when it is.
_GUARD_TEXTS = ("not only(guarded)", "any(goal_region) -> only(goal_region)")


def _stipulations(texts: Iterable[str], world: PGraph, groups) -> tuple[Stipulation, ...]:
    out = []
    for text in texts:
        formula = parse(text)
        check_names(formula, world.vertex_set, groups)
        out.append(Stipulation(text, formula))
    return tuple(out)


def _shuffled_graph(types: dict, initial: Sequence, edges: list, groups: dict,
                    rng: random.Random, *, actions=(), observations=()) -> PGraph:
    """A p-graph with its vertex order and edge order shuffled by ``rng``."""
    order = list(types)
    rng.shuffle(order)
    edges = list(edges)
    rng.shuffle(edges)
    return PGraph.build({v: types[v] for v in order}, initial, edges, actions=actions,
                        observations=observations, groups=groups)


def _chain_plan(steps: Sequence[tuple[str, str]]) -> tuple[PGraph, frozenset]:
    """The plan p0 -a1-> p1 -y1-> p2 …: one (action, observation) pair per step."""
    types, edges = {"p0": ACT}, []
    for i, (action, observation) in enumerate(steps):
        types[f"p{2 * i + 1}"] = OBS
        types[f"p{2 * i + 2}"] = ACT
        edges.append((f"p{2 * i}", f"p{2 * i + 1}", action))
        edges.append((f"p{2 * i + 1}", f"p{2 * i + 2}", observation))
    return PGraph.build(types, ["p0"], edges), frozenset({f"p{2 * len(steps)}"})


def _problem(world: PGraph, goal: frozenset, plan: PGraph, terminal: frozenset,
             disclosure: dict, texts: Iterable[str]) -> Problem:
    """A family's problem: the world's groups, the stipulations ``texts`` over them, a
    perfect observer of the divulged plan."""
    groups = MappingProxyType(dict(world.groups))
    return Problem(world=world, goal=goal, plan=plan, terminal=terminal,
                   disclosure=MappingProxyType(disclosure), observer=PERFECT, scope=DIVULGED,
                   groups=groups, stipulations=_stipulations(texts, world, groups))


# ------------------------------------------------------------------ homes

def home_problem(bedrooms: int = 2, rooms: int = 3, *, seed: int = 0, quiet_yard: bool = True,
                 enterable: int = 1) -> Problem:
    """The wheelchair home of MODEL §7 with ``bedrooms`` bedrooms and ``rooms`` kitchens.

    The robot starts in the living room ``L`` and must reach the back yard
    ``B``.  One guest is in exactly one bedroom; every bedroom has a motion
    sensor that the robot reads from ``L`` (action ``check_<bedroom>``,
    observation ``occ`` or ``empty``).  The first ``enterable`` bedrooms are
    passages between ``L`` and ``B`` (like ``M``); the others are never
    entered (like ``S``).  Entering the occupied bedroom is a dead end
    (observation ``intrude``, vertex ``at_<bedroom>_intruded``).  The kitchens
    are passages between ``L`` and ``B`` too, and the front yard ``F`` is
    reached from ``L`` only.  Moves are actions ``go_<room>``; arriving
    emits ``arrive`` (with ``quiet_yard=False``, arriving at a yard emits
    ``fresh_air`` instead).

    World states record what the execution has revealed about the guest:
    the set C of bedrooms the guest may still be in.  A state is named
    ``at_<room>_<C>`` (act) or ``to_<room>_<C>`` / ``sense_<bedroom>_<C>``
    (obs), where ``<C>`` is ``u`` when nothing is known, the bedroom when
    one is left (``at_L_M``: the guest is known to be in M), and the
    candidates joined by ``.`` otherwise (``at_L_S1.S2``).  ``occ`` on a
    candidate makes it known; ``empty`` removes it (so with one candidate
    left, it is known); entering a bedroom that is not a candidate is safe,
    entering a candidate may intrude, and otherwise removes it.  Only
    reachable states are built, so there are up to 2^k − 1 knowledge sets.

    Parameters
    ----------
    bedrooms : int, optional (default 2)
        k ≥ 2.  Named ``M``, ``S`` when k = 2, else ``M``, ``S1`` … ``S{k-1}``.
    rooms : int, optional (default 3)
        r ≥ 1 kitchens: ``K`` when r = 1, else ``K1`` … ``Kr``.
    seed : int, optional (default 0)
        Shuffles vertex and edge order, and chooses the kitchen (and, when
        ``enterable`` > 1, the bedroom) on the plan's route.
    quiet_yard : bool, optional (default True)
        Whether the yards look like any room (``arrive``) or announce
        themselves (``fresh_air``), as ``problem-quiet-yard.json`` vs
        ``problem.json``.
    enterable : int, optional (default 1)
        How many bedrooms (the first ones) are passages; 1 ≤ enterable ≤ k.

    Returns
    -------
    Problem
        Goal: every ``at_B_*``.  Plan (``p0`` … ``p7``, terminal ``p7``):
        check bedroom 1; if empty go through it, else through one kitchen;
        then to ``B`` (it solves the problem).  Disclosure: every action →
        ``act``, ``intrude`` → ``arrive``.  Groups (in the world):
        ``guest_<bedroom>`` (the states where the guest is known to be in
        that bedroom, including ``at_<bedroom>_intruded``), ``yard`` (every
        ``at_B_*`` and ``at_F_*``) and ``back_yard`` (every ``at_B_*``).
        Stipulations: ``not only(guest_<bedroom>)`` for each bedroom, then
        ``any(yard) -> only(yard)``.  Observer ``perfect``, scope
        ``divulged``.

    Raises
    ------
    ValueError
        If ``bedrooms`` < 2, ``rooms`` < 1 or ``enterable`` is out of range.

    Notes
    -----
    ``home_problem(2, 1)`` has exactly the vertices, edges, groups, goal,
    plan, terminal vertices, disclosure and stipulations of the shipped
    ``examples/wheelchair/problem-quiet-yard.json`` (and
    ``home_problem(2, 1, quiet_yard=False)`` those of ``problem.json``);
    only the order of vertices and edges differs (it depends on the seed).
    For k ≥ 3 a knowledge set with several candidates is neither ``u`` nor a
    bedroom: the u/M/S bookkeeping of the example generalised to sets.

    Examples
    --------
    >>> p = home_problem(2, 1)
    >>> len(p.world.vertices), len(p.world.edges)
    (35, 56)
    >>> [s.text for s in p.stipulations]
    ['not only(guest_M)', 'not only(guest_S)', 'any(yard) -> only(yard)']
    >>> sorted(p.groups["back_yard"])
    ['at_B_M', 'at_B_S', 'at_B_u']
    >>> p3 = home_problem(3, 1)
    >>> "at_L_S1.S2" in p3.world.types, len(p3.world.vertices)
    (True, 88)
    """
    if bedrooms < 2:
        raise ValueError(f"a home needs at least 2 bedrooms (got {bedrooms})")
    if rooms < 1:
        raise ValueError(f"a home needs at least 1 kitchen-like room (got {rooms})")
    if not 1 <= enterable <= bedrooms:
        raise ValueError(f"enterable must be between 1 and bedrooms={bedrooms} (got {enterable})")
    rng = random.Random(seed)
    beds, kitchens = home_names(bedrooms, rooms)
    home = HomeWorld(beds, kitchens, beds[:enterable], quiet_yard)
    types, edges, knowledge = home.world()
    back = sorted(v for v in types if v.startswith("at_B_"))
    groups = {f"guest_{b}": sorted(v for v in types if knowledge[v] == (b,)) for b in beds}
    groups["yard"] = sorted(v for v in types if v.startswith(("at_B_", "at_F_")))
    groups["back_yard"] = back
    world = _shuffled_graph(types, [home.name(home.start)], edges, groups, rng)
    bed = rng.choice(home.passages)
    kitchen = rng.choice(kitchens)
    disclosure = {a: "act" for a in sorted(world.actions)}
    disclosure["intrude"] = "arrive"
    texts = [f"not only(guest_{b})" for b in beds] + ["any(yard) -> only(yard)"]
    return _problem(world, frozenset(back), home.plan(bed, kitchen), frozenset({"p7"}),
                    disclosure, texts)


# ------------------------------------------------------------------ grids

def grid_problem(width: int, height: int, *, guarded: int = 2, seed: int = 0,
                 walls: int = 0) -> Problem:
    """A robot crossing a ``width`` × ``height`` grid under a coarse observer.

    Cells are (x, y), x growing east and y north; the robot starts at the
    south-west corner (0, 0) and must reach the north-east corner
    (width−1, height−1).  Actions ``N``, ``S``, ``E``, ``W`` move one cell;
    a move into the border or a wall leaves the robot where it is and emits
    ``bump``, any other emits ``ok``.  World vertices (only reachable ones):
    ``c{x}_{y}`` (act: the robot is in the cell), ``to_c{x}_{y}`` (obs: it
    is moving into the cell, ``ok`` follows) and ``bump_c{x}_{y}`` (obs: it
    bumped and stays in the cell, ``bump`` follows).  The world is
    deterministic, hence state-determined.

    Parameters
    ----------
    width, height : int
        At least 1 each, with at least 2 cells.
    guarded : int, optional (default 2)
        How many cells (never the start or the goal) are guarded.  When the
        plan's route has cells between start and goal, the first guarded
        cell is one of them (so divulging the plan itself reveals it),
        preferably one where the route's disclosed stream also fits another
        cell (so that a decoy may hide it); the others are off the route
        while there are enough such cells.
    seed : int, optional (default 0)
        Chooses the walls, the guarded cells and the plan's shortest route
        (ties), and shuffles vertex and edge order.
    walls : int, optional (default 0)
        Internal walls between neighbouring cells, placed at random without
        disconnecting the grid (fewer when no more fit).

    Returns
    -------
    Problem
        Goal ``{c{w-1}_{h-1}}``; plan ``p0 …``: a shortest route, one
        (move, ``ok``) pair per step, solving the problem.  Disclosure:
        ``N``, ``S`` → ``vertical``; ``E``, ``W`` → ``horizontal``
        (``ok``/``bump`` are seen as they are).  Groups (in the world):
        ``guarded`` and ``goal_region`` (the goal cell), each holding the
        cells' three kinds of vertex.  Stipulations ``not only(guarded)``
        and ``any(goal_region) -> only(goal_region)``.  Observer
        ``perfect``, scope ``divulged``.

    Raises
    ------
    ValueError
        For a grid with fewer than 2 cells, or a negative ``guarded`` or
        ``walls``.

    Examples
    --------
    >>> p = grid_problem(3, 3)
    >>> len(p.world.vertices), len(p.world.edges), len(p.plan.vertices)
    (26, 49, 9)
    >>> p.h("N"), p.h("W"), p.h("ok")
    ('vertical', 'horizontal', 'ok')
    >>> [s.text for s in p.stipulations]
    ['not only(guarded)', 'any(goal_region) -> only(goal_region)']
    """
    if width < 1 or height < 1 or width * height < 2:
        raise ValueError(f"a grid needs at least 2 cells (got {width} x {height})")
    if guarded < 0 or walls < 0:
        raise ValueError(f"guarded and walls cannot be negative (got {guarded}, {walls})")
    rng = random.Random(seed)
    grid = GridWorld(width, height)
    grid.place_walls(walls, rng)
    route = grid.route(rng)
    chosen = set(grid.guarded_cells(route, guarded, rng))
    types, edges, owner = grid.world()
    groups = {"guarded": sorted(v for v in types if owner[v] in chosen),
              "goal_region": sorted(v for v in types if owner[v] == grid.goal)}
    world = _shuffled_graph(types, [cell_name(grid.start)], edges, groups, rng)
    plan, terminal = _chain_plan([(d, "ok") for d in route])
    return _problem(world, frozenset({cell_name(grid.goal)}), plan, terminal, dict(AXES),
                    _GUARD_TEXTS)


# ------------------------------------------------------------------ corridors

def corridor_problem(length: int = 3, waits: int = 1, *, seed: int = 0) -> Problem:
    """Two corridors under an observer who sees time pass but not progress (MODEL §3, §4).

    The robot starts at ``start`` and enters one of two corridors ``A``,
    ``B`` (actions ``enter_A``, ``enter_B``), each a row of cells
    ``X0`` … ``X{length}``.  In a cell ``Xp`` with p < ``length`` it may
    ``move`` (to the next cell) or ``wait`` (stay); every action is
    followed by the observation ``ok``.  The last cell ``X{length}`` is the
    goal and has no action.  World vertices: ``start``, ``X{p}`` (act),
    ``to_X{p}`` (obs: entering the cell, ``ok`` follows) and ``stay_X{p}``
    (obs: waiting in it); 6·length + 5 vertices, 8·length + 4 edges, all
    deterministic.  The observer sees ``enter`` for either entry and
    ``step`` for a move or a wait, so after t steps every execution in
    either corridor has the same stream.

    The plan enters its corridor, moves ``length`` − 1 times, waits
    ``waits`` times, and makes the last move: T = ``length`` + ``waits``
    steps.  One cell of the plan's corridor between its ends is guarded;
    the observer must never be sure the robot is there, and must know that
    the goal is reached exactly when it is.

    Parameters
    ----------
    length : int, optional (default 3)
        Moves from a corridor's first cell to its goal, at least 2.
    waits : int, optional (default 1)
        Waits of the plan, at least 1, all in cell ``length`` − 1.
    seed : int, optional (default 0)
        Chooses the plan's corridor and its guarded cell (one of
        1 … ``length`` − 1), and shuffles vertex and edge order.

    Returns
    -------
    Problem
        Goal ``{A{length}, B{length}}``; plan ``p0 …`` (one (action,
        ``ok``) pair per step, terminal at the goal; it solves the
        problem).  Disclosure: ``enter_A``, ``enter_B`` → ``enter``;
        ``move``, ``wait`` → ``step``.  Groups (in the world): ``guarded``
        (the guarded cell's three vertices) and ``goal_region`` (both goal
        cells and the vertices entering them).  Stipulations
        ``not only(guarded)`` and ``any(goal_region) -> only(goal_region)``.
        Observer ``perfect``, scope ``divulged``.

    Raises
    ------
    ValueError
        If ``length`` < 2 or ``waits`` < 1.

    Notes
    -----
    The smallest state-determined D is **2K vertices, K = length + waits − 1**
    (``FAMILIES["corridors"]``: K = size).  None of the seed's cases works:
    D = P tells where the robot is, so the guarded cell is revealed;
    D = P* and D = W let the robot wait anywhere, so the observer cannot
    tell when the goal is reached.

    *Lower bound.*  Every corridor execution of t steps has the plan's
    stream of t steps, so the estimate after it holds the plan's state.
    Hence, with the goal stipulation, no execution of L(W) ∩ L(D) reaches
    the goal region before the plan's T-th step, and every one that makes
    T steps is at the goal then.  D covers P and is state-determined, so
    each plan vertex ``p1`` … ``p{2K}`` (from the one after ``enter`` to
    the one that takes the last wait) has one D vertex d(p), reached by
    the same prefix.  If d(p_a) = d(p_b) for a < b of one type, D also
    accepts the plan with the steps y between them repeated or left out
    (x·y^k·z for every k ≥ 0).  If y is all waits, leaving it out reaches
    the goal |y| steps early.  If y holds a move, repeating it brings the
    goal early: at step ``length`` if y is all moves; otherwise y ends
    before the last wait, and the first move of its second copy (step
    ≤ T − 1) is the last move needed.  Either way an estimate holds a goal
    and a non-goal state.  So the K act and K obs vertices d(p1) …
    d(p{2K}) are distinct: |D| ≥ 2K.

    *Upper bound.*  The lasso of the plan: ``e0 … e{K-1}`` (act),
    ``o0 … o{K-1}`` (obs), ``e0`` initial, ``e0 –enter_A, enter_B→ o0``,
    ``o_t –ok→ e_t``, ``e_t –(the plan's step t + 1)→ o_{t+1}`` for
    t < K − 1, and ``e{K-1} –wait→ o0``: after the last wait D starts
    over with a move, the plan's last step.  In W its executions are the
    plan's in both corridors, which reach the goal at step T together, and
    the other corridor is never guarded: 2K vertices.

    ``find_divulged`` proves 2K for small K (the tests check K ≤ 4;
    ``benchmarks/README.md`` lists the measured sizes).  The minimum
    exceeds |V(W)| = 6·length + 5, the bound ``find_divulged`` searches
    by default with this observer, when ``waits`` > 2·length + 3.  A
    wait pattern other than one block before the last move would let D
    fold the plan (``M W M W M`` needs only 4 vertices), which is why the
    seed does not move the waits.

    Examples
    --------
    >>> p = corridor_problem(3)
    >>> len(p.world.vertices), len(p.world.edges), len(p.plan.vertices)
    (23, 28, 11)
    >>> p.h("wait"), p.h("enter_B"), p.h("ok")
    ('step', 'enter', 'ok')
    >>> [s.text for s in p.stipulations]
    ['not only(guarded)', 'any(goal_region) -> only(goal_region)']
    >>> from synth.synthesis.divulged import find_divulged
    >>> r = find_divulged(corridor_problem(2, seed=1))
    >>> r.status, r.states, r.optimal
    ('found', 4, True)
    """
    if length < 2:
        raise ValueError(f"a corridor needs at least 2 moves (got length={length})")
    if waits < 1:
        raise ValueError(f"the plan must wait at least once (got waits={waits})")
    rng = random.Random(seed)
    ours = rng.choice(("A", "B"))
    guard = rng.randrange(1, length)
    types, edges = corridor_world(length)
    goal = frozenset({f"A{length}", f"B{length}"})
    groups = {"guarded": sorted({f"{ours}{guard}", f"to_{ours}{guard}", f"stay_{ours}{guard}"}),
              "goal_region": sorted(goal | {f"to_A{length}", f"to_B{length}"})}
    world = _shuffled_graph(types, ["start"], edges, groups, rng)
    schedule = ["move"] * (length - 1) + ["wait"] * waits + ["move"]
    plan, terminal = _chain_plan([(f"enter_{ours}", "ok")] + [(a, "ok") for a in schedule])
    disclosure = {"enter_A": "enter", "enter_B": "enter", "move": "step", "wait": "step"}
    return _problem(world, goal, plan, terminal, disclosure, _GUARD_TEXTS)


# ------------------------------------------------------------------ families

def _homes(size: int, seed: int) -> Problem:
    return home_problem(size, size, seed=seed)


def _grids(size: int, seed: int) -> Problem:
    return grid_problem(size, size, seed=seed)


def _corridors(size: int, seed: int) -> Problem:
    return corridor_problem(size, 1, seed=seed)


def _first_random(size: int, seed: int, *, feasible: bool) -> Problem:
    """The first of the seeds 1000·seed, 1000·seed + 1, … whose random problem is not
    trivial: P leaves part of W out, and D = W (hence the universal two-vertex D, with
    the same L(D) ∩ L(W)) violates the stipulations; with ``feasible``, also a D exists
    at some size (the knowledge game finds one, MODEL §4.1), so the size search runs."""
    from synth.encodings.instance import build_instance     # pysat: deferred, so that the
    from synth.synthesis.strategy import decide             # other families need no solver
    for k in range(1000):
        p = random_problem(1000 * seed + k, world_vertices=size, actions=("a", "b", "c"),
                           disclosure="merge", stipulations=2)
        inst = build_instance(p)
        if inst.escapes and not check(p, p.world, witnesses=False).ok and \
                (not feasible or decide(inst).status == "found"):
            return p
    raise ValueError(f"no {'feasible ' if feasible else ''}non-trivial random problem of "
                     f"size {size} near seed {seed}")


def _random(size: int, seed: int) -> Problem:
    return _first_random(size, seed, feasible=False)


def _feasible(size: int, seed: int) -> Problem:
    return _first_random(size, seed, feasible=True)


_feasible.__doc__ = ("As ``random``, for the first s ≥ 1000·seed whose problem is not trivial "
                     "and has a D of some size (the knowledge game finds one).")
_homes.__doc__ = "``home_problem(size, size, seed=seed)``: size bedrooms and size kitchens."
_grids.__doc__ = "``grid_problem(size, size, seed=seed)``: a size × size grid."
_corridors.__doc__ = ("``corridor_problem(size, 1, seed=seed)``: corridors of size moves, "
                      "one wait; the smallest D has 2·size vertices.")
_random.__doc__ = ("``synth.bench.generators.random_problem(s, world_vertices=size, actions=3, "
                   "merged disclosure, 2 stipulations)`` for the first s ≥ 1000·seed whose "
                   "problem is not trivial (P leaves part of W out, D = W fails).")

FAMILIES: dict[str, Callable[[int, int], Problem]] = {
    "homes": _homes,
    "grids": _grids,
    "corridors": _corridors,
    "random": _random,
    "feasible": _feasible,
}
"""Family name → ``f(size, seed) -> Problem``.

- ``"homes"``: :func:`home_problem` with ``size`` bedrooms (≥ 2) and
  ``size`` kitchens; the world has 2^size − 1 knowledge sets.
- ``"grids"``: :func:`grid_problem` on a ``size`` × ``size`` grid (2 guarded
  cells, no internal walls).
- ``"corridors"``: :func:`corridor_problem` with corridors of ``size``
  moves (≥ 2) and one wait; the smallest D has exactly 2·``size`` vertices
  (4, 6, 8, 10, 12, … for sizes 2, 3, 4, 5, 6, …).
- ``"random"``: :func:`synth.bench.generators.random_problem` with
  ``world_vertices=size``, three actions, merged disclosure and two
  stipulations, at the first seed (from ``1000·seed`` on) whose problem is
  not trivial: P leaves part of W out and D = W violates the stipulations.
- ``"feasible"``: as ``"random"``, at the first such seed where a D exists
  at some size (so the size search runs; ``"random"`` problems are mostly
  refuted before any size is tried).
"""


def write_problem(problem: Problem, directory: str | os.PathLike, name: str) -> Path:
    """Write ``problem`` to ``directory/name/`` as three MODEL §5 files.

    Parameters
    ----------
    problem : Problem
    directory : path
        Created if missing.
    name : str
        The sub-directory holding ``problem.json``, ``world.json`` and
        ``plan.json`` (existing files are replaced atomically).

    Returns
    -------
    Path
        The ``problem.json`` file; it names ``world.json`` and ``plan.json``
        by relative paths, so the directory can be moved, and
        :func:`synth.files.io.load_problem` reads it back.  The world's groups stay
        in ``world.json``; an explicit filter observer stays inline.

    Examples
    --------
    >>> import tempfile
    >>> from synth.files.io import load_problem
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     path = write_problem(home_problem(2, 1), tmp, "home")
    ...     sorted(f.name for f in path.parent.iterdir()), len(load_problem(path).world.vertices)
    (['plan.json', 'problem.json', 'world.json'], 35)
    """

    folder = Path(directory) / name
    folder.mkdir(parents=True, exist_ok=True)
    obj = problem_to_json(problem)
    save_json(obj["world"], folder / "world.json")
    save_json(obj["plan"], folder / "plan.json")
    obj["world"], obj["plan"] = "world.json", "plan.json"
    path = folder / "problem.json"
    save_json(obj, path)
    return path


def generate(family: str, sizes: Iterable[int], seeds: Iterable[int],
             out_dir: str | os.PathLike) -> list[Path]:
    """Write one problem per (size, seed) of a family.

    Parameters
    ----------
    family : str
        A key of :data:`FAMILIES`.
    sizes, seeds : iterables of int
    out_dir : path
        Problems go to ``out_dir/{family}-{size}-{seed}/problem.json``.

    Returns
    -------
    list of Path
        The ``problem.json`` files, sizes outermost, in the order given.

    Raises
    ------
    ValueError
        For an unknown family.

    Examples
    --------
    >>> import tempfile
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     paths = generate("grids", [2, 3], [0], tmp)
    ...     [p.parent.name for p in paths]
    ['grids-2-0', 'grids-3-0']
    """
    if family not in FAMILIES:
        raise ValueError(f"unknown family {family!r}; known: {', '.join(sorted(FAMILIES))}")
    make = FAMILIES[family]
    seeds = list(seeds)
    return [write_problem(make(size, seed), out_dir, f"{family}-{size}-{seed}")
            for size in sizes for seed in seeds]


def corridor_variant(seed: int, *, lengths: tuple[int, int] = (2, 4),
                     waits: tuple[int, int] = (1, 2)) -> Problem:
    """A corridor problem with a random length and number of waits (in the closed
    ranges given), scope and stipulations.

    The first stipulation is one that larger estimates can only break (the goal
    region's ``any(…) -> only(…)``, the same over 1–4 random world vertices, or
    ``atmost(1, …)``), so the lower bound's clique has several executions; 70 %
    of the problems also get ``not only(…)`` of the guarded cell or of 1–3 random
    vertices.  Optima lie at the clique's size, above it, or nowhere.

    >>> p = corridor_variant(0)
    >>> p.observer.name, len(p.stipulations) in (1, 2)
    ('perfect', True)
    """
    rng = random.Random(seed)
    p = corridor_problem(rng.randint(*lengths), rng.randint(*waits), seed=seed)
    ws = sorted(map(str, p.world.vertices))
    S = "{" + ", ".join(rng.sample(ws, rng.randint(1, 4))) + "}"
    T = "{" + ", ".join(rng.sample(ws, rng.randint(1, 3))) + "}"
    texts = [rng.choice(["any(goal_region) -> only(goal_region)", f"any({S}) -> only({S})",
                         f"atmost(1, {S})"])]
    if rng.random() < 0.7:
        texts.append(rng.choice(["not only(guarded)", f"not only({T})"]))
    return p.with_(scope=rng.choice(["divulged", "executed"]),
                   stipulations=tuple(Stipulation(x, parse(x)) for x in texts))
