"""The worlds of the hand-made problem families (:mod:`synth.bench.families`).

- :class:`HomeWorld`: a home's states, what the robot knows about the guest
  (:func:`~synth.bench.families.home_problem`);
- :class:`GridWorld`: a grid's cells, walls, shortest routes and guarded
  cells (:func:`~synth.bench.families.grid_problem`);
- :func:`corridor_world`: two corridors
  (:func:`~synth.bench.families.corridor_problem`).

Each builds vertex types and edges in a fixed order (breadth first, no
iteration over hashed sets) and draws from the ``random.Random`` it is
given in a fixed order, so a family's problems depend only on its arguments.
"""

from __future__ import annotations

import random
from collections import deque

from synth.model.pgraph import ACT, OBS, PGraph

__all__ = ["HomeWorld", "home_names", "GridWorld", "cell_name", "MOVES", "AXES",
           "corridor_world"]


# ------------------------------------------------------------------ homes

def home_names(bedrooms: int, rooms: int) -> tuple[list[str], list[str]]:
    """The bedrooms (``M``, ``S`` or ``M``, ``S1`` …) and kitchens (``K`` or ``K1`` …)."""
    beds = ["M", "S"] if bedrooms == 2 else ["M"] + [f"S{i}" for i in range(1, bedrooms)]
    kitchens = ["K"] if rooms == 1 else [f"K{i}" for i in range(1, rooms + 1)]
    return beds, kitchens


class HomeWorld:
    """The world of :func:`~synth.bench.families.home_problem`: states ``(kind, room, candidates)`` (kind
    ``at``, ``to`` or ``sense``) and ``("intruded", bedroom)``, their names and moves."""

    def __init__(self, beds: list[str], kitchens: list[str], passages: list[str],
                 quiet_yard: bool):
        self.beds, self.passages, self.quiet_yard = beds, passages, quiet_yard
        self.everyone = tuple(beds)
        self.start = ("at", "L", self.everyone)
        self.moves = {"L": passages + kitchens + ["F"], "F": ["L"], "B": passages + kitchens}
        for r in passages + kitchens:
            self.moves[r] = ["L", "B"]

    def arrival(self, room: str) -> str:
        """The observation on arriving in ``room``."""
        return "fresh_air" if not self.quiet_yard and room in ("B", "F") else "arrive"

    def name(self, state) -> str:
        """The vertex of ``state``: ``at_L_u``, ``sense_M_S1.S2``, ``at_M_intruded``."""
        if state[0] == "intruded":
            return f"at_{state[1]}_intruded"
        kind, room, cands = state
        return f"{kind}_{room}_{'u' if cands == self.everyone else '.'.join(cands)}"

    def successors(self, state) -> list:
        """(event, next state) pairs, in a fixed order."""
        kind = state[0]
        if kind == "intruded":
            return []
        _, room, cands = state
        rest = tuple(b for b in cands if b != room)
        if kind == "at":
            out = [(f"go_{r}", ("to", r, cands)) for r in self.moves[room]]
            if room == "L":
                out += [(f"check_{b}", ("sense", b, cands)) for b in self.beds]
            return out
        if kind == "sense":
            return ([("occ", ("at", "L", (room,)))] if room in cands else []) + \
                ([("empty", ("at", "L", rest))] if rest else [])
        # kind == "to": moving into `room`
        if room in self.beds:
            return ([("intrude", ("intruded", room))] if room in cands else []) + \
                ([("arrive", ("at", room, rest))] if rest else [])
        return [(self.arrival(room), ("at", room, cands))]

    def world(self) -> tuple[dict, list, dict]:
        """The reachable states, breadth first: vertex types, edges and, per vertex, the
        bedrooms the guest may be in."""
        types: dict[str, str] = {}
        edges: list[tuple[str, str, str]] = []
        knowledge: dict[str, tuple] = {}
        queue = deque([self.start])
        seen = {self.start}
        while queue:
            s = queue.popleft()
            n = self.name(s)
            types[n] = ACT if s[0] in ("at", "intruded") else OBS
            knowledge[n] = (s[1],) if s[0] == "intruded" else s[2]
            for event, t in self.successors(s):
                edges.append((n, self.name(t), event))
                if t not in seen:
                    seen.add(t)
                    queue.append(t)
        return types, edges, knowledge

    def plan(self, bed: str, kitchen: str) -> PGraph:
        """Check ``bed``; through it if empty, else through ``kitchen``; then to ``B``."""
        return PGraph.build(
            {"p0": ACT, "p1": OBS, "p2": ACT, "p3": ACT, "p4": OBS, "p5": ACT, "p6": OBS,
             "p7": ACT},
            ["p0"],
            [("p0", "p1", f"check_{bed}"), ("p1", "p2", "occ"), ("p1", "p3", "empty"),
             ("p2", "p4", f"go_{kitchen}"), ("p3", "p4", f"go_{bed}"), ("p4", "p5", "arrive"),
             ("p5", "p6", "go_B"), ("p6", "p7", self.arrival("B"))])


# ------------------------------------------------------------------ grids

MOVES = {"N": (0, 1), "S": (0, -1), "E": (1, 0), "W": (-1, 0)}
#: What the observer of a grid sees of each move (the grid's disclosure).
AXES = {"E": "horizontal", "N": "vertical", "S": "vertical", "W": "horizontal"}


def cell_name(c) -> str:
    return f"c{c[0]}_{c[1]}"


class GridWorld:
    """A width × height grid of cells (x, y) with internal walls (``blocked``: the
    pairs of neighbouring cells a wall separates)."""

    def __init__(self, width: int, height: int):
        self.width, self.height = width, height
        self.cells = [(x, y) for y in range(height) for x in range(width)]
        self.start, self.goal = (0, 0), (width - 1, height - 1)
        self.blocked: set[frozenset] = set()

    def inside(self, c) -> bool:
        return 0 <= c[0] < self.width and 0 <= c[1] < self.height

    @staticmethod
    def step(c, d):
        dx, dy = MOVES[d]
        return (c[0] + dx, c[1] + dy)

    def open_moves(self, c) -> list:
        """(direction, cell) of the moves from ``c`` that neither bump nor cross a wall."""
        return [(d, self.step(c, d)) for d in MOVES
                if self.inside(self.step(c, d))
                and frozenset((c, self.step(c, d))) not in self.blocked]

    def connected(self) -> bool:
        seen, todo = {self.start}, [self.start]
        while todo:
            for _, t in self.open_moves(todo.pop()):
                if t not in seen:
                    seen.add(t)
                    todo.append(t)
        return len(seen) == len(self.cells)

    def place_walls(self, walls: int, rng: random.Random) -> None:
        """Add up to ``walls`` walls at random, none disconnecting the grid."""
        candidates = [(c, self.step(c, d)) for c in self.cells for d in ("E", "N")
                      if self.inside(self.step(c, d))]
        rng.shuffle(candidates)
        for a, b in candidates:
            if len(self.blocked) >= walls:
                break
            self.blocked.add(frozenset((a, b)))
            if not self.connected():
                self.blocked.discard(frozenset((a, b)))

    def route(self, rng: random.Random) -> list[str]:
        """The moves of a shortest route from start to goal, ties broken at random."""
        parent: dict = {self.start: None}
        queue = deque([self.start])
        while queue:
            c = queue.popleft()
            nxt = self.open_moves(c)
            rng.shuffle(nxt)
            for d, t in nxt:
                if t not in parent:
                    parent[t] = (c, d)
                    queue.append(t)
        route, c = [], self.goal
        while parent[c] is not None:
            c, d = parent[c]
            route.append(d)
        route.reverse()
        return route

    def guarded_cells(self, route: list[str], guarded: int, rng: random.Random) -> list:
        """``guarded`` cells, never the start or the goal: the first on the route (where
        a decoy could hide the robot, if any), the others off it while there are such."""
        visited, c = [], self.start
        for d in route[:-1]:
            c = self.step(c, d)
            visited.append(c)
        # cells where a decoy could hide the robot: the route's stream, as the
        # observer sees it, also fits another cell there
        hideable, here, c = [], {self.start}, self.start
        for d in route[:-1]:
            c = self.step(c, d)
            here = {t for u in here for e, t in self.open_moves(u) if AXES[e] == AXES[d]}
            if len(here) > 1:
                hideable.append(c)
        chosen: list = []
        if guarded and visited:
            chosen.append(rng.choice(hideable or visited))
        on_route = set(visited)
        off = [c for c in self.cells if c not in (self.start, self.goal) and c not in on_route]
        more = [c for c in visited if c not in chosen]   # only when `off` runs out
        rng.shuffle(off)
        rng.shuffle(more)
        return chosen + (off + more)[:max(0, guarded - len(chosen))]

    def world(self) -> tuple[dict, list, dict]:
        """The reachable vertices, breadth first: types, edges and each vertex's cell."""
        types: dict[str, str] = {}
        edges: list[tuple[str, str, str]] = []
        owner: dict[str, tuple] = {}

        def arrive(o: str, cell, observation: str) -> None:
            if o not in types:
                types[o] = OBS
                owner[o] = cell
                edges.append((o, cell_name(cell), observation))

        queue = deque([self.start])
        seen = {self.start}
        while queue:
            c = queue.popleft()
            types[cell_name(c)] = ACT
            owner[cell_name(c)] = c
            moves = dict(self.open_moves(c))
            for d in MOVES:
                t = moves.get(d, c)
                o = ("to_" if d in moves else "bump_") + cell_name(t)
                arrive(o, t, "ok" if d in moves else "bump")
                edges.append((cell_name(c), o, d))
                if t not in seen:
                    seen.add(t)
                    queue.append(t)
        return types, edges, owner


# ------------------------------------------------------------------ corridors

def corridor_world(length: int) -> tuple[dict, list]:
    """The types and edges of the two corridors ``A``, ``B`` of ``length`` moves."""
    types: dict[str, str] = {"start": ACT}
    edges: list[tuple[str, str, str]] = []
    for x in ("A", "B"):
        types[f"to_{x}0"] = OBS
        edges += [("start", f"to_{x}0", f"enter_{x}"), (f"to_{x}0", f"{x}0", "ok")]
        for p in range(length + 1):
            types[f"{x}{p}"] = ACT
        for p in range(length):
            types[f"to_{x}{p + 1}"] = OBS
            types[f"stay_{x}{p}"] = OBS
            edges += [(f"{x}{p}", f"to_{x}{p + 1}", "move"),
                      (f"to_{x}{p + 1}", f"{x}{p + 1}", "ok"),
                      (f"{x}{p}", f"stay_{x}{p}", "wait"),
                      (f"stay_{x}{p}", f"{x}{p}", "ok")]
    return types, edges
