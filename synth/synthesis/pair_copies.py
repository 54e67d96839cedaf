"""The copies of mode ``plan`` on strong-cyclic problems (pair-game.md, theorem SP).

In that mode (D = P) the pair game's positions hold *copies* (role, w): ``GOES``
(S, w) goes on, sending each of its events to a going or an ending copy of the
target; ``ENDS`` (T, w) stops at a goal and elsewhere follows one of (S, w)'s
events to ending copies.  These functions are the parts of the moves and of the
strategy's plan that do not touch the arena (:mod:`synth.synthesis.pair_game`
explores, checks and solves).  MODEL §4.3.

Functions
---------
copy_moves, routings, ending_steps, copy_tokens, copies_pair
"""

from __future__ import annotations

from itertools import product

from synth.model.pgraph import ACT, PGraph
from synth.synthesis.delayed import NO_MEMORY

__all__ = ["GOES", "ENDS", "copy_moves", "routings", "ending_steps", "copy_tokens",
           "copies_pair"]

GOES, ENDS = "S", "T"           # a copy's role


def copy_moves(arena, key):
    """The moves of ``arena`` (a pair-game arena of mode ``plan``, strong-cyclic, built
    with copies) at position ``key`` = (R, E, O, M) (pair-game.md, theorem SP): R holds
    copies (role, w).  A going copy (S, w) takes a non-empty locally valid step set and sends
    each event to a going or a terminating copy of its target; a terminating copy
    (T, w) stops at a goal and elsewhere takes one of the events of (S, w) (every
    observation at ``obs``), sent to (T, ·); a (T, w) away from the goals needs
    (S, w) beside it, and beside (S, w) a (T, w) at a goal is left out (it stops).
    Each token (role, w) follows one event of its copy; (T, w) at a goal is
    discharged.  One option per image: the copies there, checked on their vertices."""
    R, E, O, _ = key
    goal = arena.goal
    going = sorted((c for c in R if c[0] == GOES), key=str)
    ends = sorted((c for c in R if c[0] == ENDS and c[1] not in goal), key=str)
    seen: set = set()
    for sets in product(*([B for B in arena.plan_options(w) if B] for _, w in going)):
        for B in routings(arena.W, arena.h_of, going, sets):
            for move in _with_ends(arena, R, O, B, ends):
                effect = tuple((x, options[0][0]) for x, options in move[1])
                if effect not in seen:          # the same children: the same move
                    seen.add(effect)
                    yield move


def _with_ends(arena, R, O, B, ends):
    """The moves with the going copies' steps ``B``: the steps of the copies (T, w)
    ``ends`` away from the goals, then the options per image."""
    goal = arena.goal
    for steps in product(*(ending_steps(arena.W, B[GOES, w], w) for _, w in ends)):
        arena.charge(1)
        B2 = {**B, **dict(zip(ends, steps))}
        nxt: dict = {}
        for (_, w), evs in B2.items():
            for e, r2 in evs:
                (t,) = arena.W.succ(w, e)
                nxt.setdefault(arena.h_of[e], set()).add((r2, t))
        slots = {}
        for x, Rx in nxt.items():
            Ex = frozenset(t for _, t in Rx)
            if not arena.oracle.holds(Ex) or any(
                    r == ENDS and t not in goal and (GOES, t) not in Rx for r, t in Rx):
                break
            slots[x] = (frozenset(c for c in Rx if not (
                c[0] == ENDS and c[1] in goal and (GOES, c[1]) in Rx)), Ex)
        else:
            yield from _moves(arena, R, O, B2, slots)


def _moves(arena, R, O, B, slots):
    """The moves of the copies' steps ``B``, one per way the tokens may move."""
    goal = arena.goal
    owing = O or frozenset(c for c in R if not (c[0] == ENDS and c[1] in goal))
    for moved in copy_tokens(arena.W, arena.h_of, B, owing):
        yield B, tuple(
            (x, [(arena.position((Rx, Ex, frozenset(
                c for c in moved.get(x, ()) if not (c[0] == ENDS and c[1] in goal)),
                NO_MEMORY)), False, Ex)]) for x, (Rx, Ex) in sorted(slots.items()))


def routings(W: PGraph, h_of: dict, going, sets):
    """The routings of the going copies ``going`` ((S, w), ...) with step sets ``sets``:
    each target copy (S, t) is fed by ONE chosen event (or by none), every other event
    goes to (T, t) (no loss: theorem SP, ⇒).  Yields {(S, w): ((e, role), ...)}."""
    feeds: dict = {}
    for (_, w), B in zip(going, sets):
        for e in sorted(B):
            (t,) = W.succ(w, e)
            feeds.setdefault((h_of[e], t), []).append((w, e))
    groups = sorted(feeds.values(), key=str)
    for chosen in product(*([None] + g for g in groups)):
        fed = set(chosen)
        yield {(GOES, w): tuple((e, GOES if (w, e) in fed else ENDS) for e in sorted(B))
               for (_, w), B in zip(going, sets)}


def ending_steps(W: PGraph, going, w) -> list:
    """The steps of (T, w) away from the goals, given the steps ``going`` of (S, w): one of
    its events at ``act``, every observation at ``obs``, each sent to (T, ·)."""
    events = [e for e, _ in going]
    if W.types[w] == ACT:
        return [((e, ENDS),) for e in events]
    return [tuple((e, ENDS) for e in events)]


def copy_tokens(W: PGraph, h_of: dict, B: dict, owing):
    """The ways the tokens ``owing`` (copies) may move under the copies' steps ``B``: each
    follows one event of its copy to the copy it is sent to.  Yields maps image -> the
    tokens after it."""
    seen = set()
    order = sorted(owing, key=str)
    for combo in product(*(B[c] for c in order)):
        by: dict = {}
        for c, (e, r2) in zip(order, combo):
            (t,) = W.succ(c[1], e)
            by.setdefault(h_of[e], set()).add((r2, t))
        moved = tuple(sorted((x, frozenset(ts)) for x, ts in by.items()))
        if moved not in seen:
            seen.add(moved)
            yield dict(moved)


def copies_pair(W: PGraph, h_of: dict, moves: list, witness: dict, root):
    """(P, P): the plan of a positional strategy on (position, copy), from the root copy
    at position 0; ``moves[i][m]`` is (B, slots) with B the copies' routed steps and each
    slot (x, [(child, strict, E_x)]), ``witness[i]`` = (m, chosen option per slot)."""
    names = {(0, root): "v0"}
    types = {"v0": W.types[root[1]]}
    edges, queue = [], [(0, root)]
    for key in queue:
        i, copy = key
        m, chosen = witness[i]
        B, slots = moves[i][m]
        child = {x: options[o][0] for (x, options), o in zip(slots, chosen)}
        for e, r2 in B.get(copy, ()):          # a (T, w) at a goal left out: it stops
            (t,) = W.succ(copy[1], e)
            nxt = (child[h_of[e]], (r2, t))
            if nxt not in names:
                names[nxt] = f"v{len(names)}"
                types[names[nxt]] = W.types[t]
                queue.append(nxt)
            edges.append((names[key], names[nxt], e))
    return (PGraph.build(types, ["v0"], edges),) * 2
