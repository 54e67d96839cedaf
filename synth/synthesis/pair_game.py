"""The pair game: does a pair (P, D) exist at any size?  (perfect observer, MODEL §4.3)

The proof is ``encodings/pair-game.md``; this module implements it.  W is
state-determined.  With P and D chosen, every execution s of L(W) ∩ L(D) is
either in L(P) or not, and after a disclosed stream u the perfect observer
(who knows D) holds the estimate E(u) = { w(s) : h(s) = u }.  A *position*
is (Q, E, O):

- E, the estimate after the stream; Q ⊆ E the world vertices of the
  executions of P with that stream;
- O ⊆ E \\ (V_goal ∪ Q), mode ``decoy`` only: the executions outside P that
  still owe a goal (a breakpoint set; O = ∅ means "just discharged").

A *move* at a position chooses P's next events at each w ∈ Q (one action at a
non-goal ``act`` vertex, every observation at a non-goal ``obs`` vertex,
nothing at a goal: the least plan, which is no loss, pair-game.md lemma 3;
in mode ``plan`` any events a solving plan may take) and, per image x, the
next estimate E_x, with Q_x ⊆ E_x ⊆ T_x(E) (Q_x: where P's events with image
x lead; T_x(E): where any event with image x leads from E).  Mode ``cover``
takes the maximal safe E_x only (lemma 4); mode ``decoy`` also names, at each
non-goal ``act`` vertex outside Q, one action whose target E_x must keep
(the witness the owing executions follow).  A position is checked (the
stipulations hold on E) in scope ``divulged`` always, in scope ``executed``
when Q ≠ ∅.

The player wins a play when every position is checked-safe, Q = ∅ from some
point on or the play ends (P is finite), and, in mode ``decoy``, O = ∅
infinitely often (every execution outside P reaches a goal inside D): a
Büchi game with accepting positions Q = ∅ ∧ O = ∅, solved by the nested
fixpoint νZ. μY. Pre((F ∩ Z) ∪ Y); its winning strategies are positional.
Strictness (L(D) ∩ L(W) ⊋ L(P) ∩ L(W)) is a least fixpoint over the winning
moves (a reached move lets an execution of P leave P).  From a winning
strategy, P and D are its graphs on the triples (position and a flag, world
vertex, in P or not): state-determined, and the observer's estimates on D
are the positions' E.  Every pair built is checked by the caller.

Strong-cyclic problems (MODEL §2.1; pair-game.md, theorem SC): O holds tagged
tokens (P, w) for w ∈ Q and, in mode ``decoy``, (⊥, w) for w outside Q; each
follows ONE event (one of P's at w, the witness, one observation), P's is
discharged where P stops, ⊥'s at a goal or in P, and the Büchi set is O = ∅.
Exact in modes ``cover`` and ``decoy``; in mode ``plan`` only its pairs are,
and where it loses a second arena decides (theorem SP): positions hold copies
(S, w) that go on, each event sent to (S, ·) or (T, ·), and (T, w) that stop at
a goal and elsewhere follow one of (S, w)'s events; tokens ride the copies.
With a stipulation in hindsight only the first runs (its ``none`` is marked
not ``exact``).

With stipulations in hindsight (``later``, MODEL §3.1) a position also holds
M, the observer's delayed knowledge (:class:`PairMemory`): for each earlier
moment, the world vertices then behind each vertex of E now.  Moves advance
it along the events D takes, and options whose earlier estimates fail the
increasing tests of :mod:`synth.synthesis.delayed` are not offered: exact
when every conjunct is convex, a relaxation otherwise (pair-game.md,
theorem PH).

Functions
---------
decide_pair, pair_bound

Classes
-------
PairDecision, PairMemory, PairBound
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from itertools import chain, combinations, product

from synth.deadline import NO_DEADLINE, Deadline
from synth.errors import VerificationError
from synth.inference.hindsight import is_hindsight, present_tense
from synth.model.closure import closure
from synth.model.minimise import minimise
from synth.model.pgraph import ACT, PGraph
from synth.model.problem import EXECUTED, STRONG_CYCLIC, Problem
from synth.status import Status
from synth.synthesis.delayed import NO_MEMORY, DelayedKnowledge
from synth.synthesis.pair_copies import ENDS as _T, GOES as _S
from synth.synthesis.pair_copies import copies_pair, copy_moves
from synth.synthesis.safe_subsets import SafeSubsets

__all__ = ["PairDecision", "PairMemory", "PairBound", "decide_pair", "pair_bound",
           "DEFAULT_POSITION_BUDGET"]

#: Explored positions (or move options) after which :func:`decide_pair` answers ``unknown``.
DEFAULT_POSITION_BUDGET = 200_000
_P, _BOT = True, False          # the tag of an execution: in L(P), or not


@dataclass(frozen=True)
class PairDecision:
    """The answer of :func:`decide_pair`.

    ``status``: ``found`` (``plan`` and ``divulged`` are the strategy's pair),
    ``none`` (no pair of any size; ``reason`` says why, ``stipulations`` the
    indices of those that fail on the initial estimate when that is why) or
    ``unknown`` (budget or deadline).  ``positions``: how many were explored.
    ``exact`` False: a ``none`` of the one-copy game in mode ``plan`` on a strong-cyclic
    problem with a stipulation in hindsight, which proves nothing (pair-game.md, SP).
    """

    status: Status
    plan: PGraph | None = None
    divulged: PGraph | None = None
    reason: str = ""
    stipulations: tuple = ()
    positions: int = 0
    seconds: float = 0.0
    inexact: tuple = ()
    exact: bool = True

    def __post_init__(self) -> None:
        object.__setattr__(self, "status", Status(self.status))


@dataclass(frozen=True)
class _WorldSteps:
    """What :class:`DelayedKnowledge` reads of an instance when every pair is a world
    vertex (kind 1): W, its vertices' steps, and no escapes."""

    world: PGraph
    world_steps: dict
    escapes: tuple = ()


class PairMemory(DelayedKnowledge):
    """The observer's delayed knowledge in the pair game (pair-game.md, *in hindsight*).

    A pair is ``(1, w)``: in the pair game an execution's continuation depends on its
    stream and world vertex only (lemma 2), so the memory groups the executions behind
    a stream by their world vertex.  A move from ``(1, w)`` carries the token (w, e) of
    its event: :meth:`DelayedKnowledge.step` takes a move when its token is in the set
    it is given, here the events D takes (every event into the next estimate, or P's
    events in mode ``plan``).
    """

    def __init__(self, world: PGraph, steps: dict, stipulations, groups):
        super().__init__(_WorldSteps(world, steps), stipulations, groups)
        self.steps = steps

    def moves(self, pair, x) -> tuple:
        """((pair', token), ...): where one event with image x leads from ``pair``."""
        _, w = pair
        return tuple(((1, t), (w, e)) for e, t in self.steps[w].get(x, ()))


class _Budget(Exception):
    """The position budget or the deadline ran out."""


def _subsets(items):
    items = list(items)
    return chain.from_iterable(combinations(items, k) for k in range(len(items) + 1))


class _Arena:
    """The positions explored from the start, their moves and the moves' options.

    ``moves[i]`` lists the moves of position i, each (B, slots): B maps each
    w ∈ Q to P's events there, and each slot is (x, options) with options
    (child index or -1 for none, strict, E_x).  A move is played by taking one
    option per slot.
    """

    def __init__(self, problem: Problem, mode: str, allow_equal: bool, deadline: Deadline,
                 budget: int, copies: bool = False):
        W = problem.world
        self.W, self.goal, self.mode = W, problem.goal, mode
        self.green = closure(W, problem.goal, problem.solution).green
        self.cyclic = problem.solution == STRONG_CYCLIC     # tokens (tag, w): pair-game.md
        self.oracle = SafeSubsets(present_tense(problem).stipulations, problem.groups)
        self.divulged = problem.scope != EXECUTED
        self.strict_needed = not allow_equal and mode != "plan"
        self.deadline, self.budget = deadline, budget
        self.steps: dict = {}
        for w in W.vertices:
            by: dict = {}
            for e, targets in W.out(w).items():
                for t in targets:
                    by.setdefault(problem.h(e), []).append((e, t))
            self.steps[w] = {x: tuple(sorted(v, key=str)) for x, v in by.items()}
        self.h_of = {e: problem.h(e) for w in W.vertices for e in W.out(w)}
        self.memory = None              # the delayed knowledge, with a stipulation in hindsight
        if any(is_hindsight(st) for st in problem.stipulations):
            memory = PairMemory(W, self.steps, problem.stipulations, problem.groups)
            self.memory = memory if memory.active else None
            self.inexact = memory.inexact
        else:
            self.inexact = ()
        # mode plan, strong-cyclic: positions hold copies (role, w), theorem SP; with a
        # stipulation in hindsight the one-copy game of theorem SC stays (not a proof)
        self.roles = copies and self.cyclic and mode == "plan" and self.memory is None
        self.keys: list = []
        self.index: dict = {}
        self.moves: list = []
        self.work = 0

    # -- exploration -----------------------------------------------------------
    def explore(self, root) -> None:
        self.position(root)
        i = 0
        while i < len(self.keys):
            if self.deadline.expired():
                raise _Budget("time limit")
            self.moves.append(list(self.moves_of(self.keys[i])))
            i += 1

    def position(self, key) -> int:
        j = self.index.get(key)
        if j is None:
            j = self.index[key] = len(self.keys)
            self.keys.append(key)
            self.charge(1)
        return j

    def charge(self, n: int) -> None:
        """Count explored positions, moves and options against the budget and the deadline."""
        self.work += n
        if self.work > self.budget:
            raise _Budget(f"more than {self.budget} positions and options explored")
        if self.work % 256 < n and self.deadline.expired():
            raise _Budget("time limit")

    def images(self, E) -> list:
        return sorted({x for w in E for x in self.steps[w]})

    def post(self, ws, x, keep=None) -> frozenset:
        """Where events with image x lead from ``ws`` (only events ``keep[w]`` if given)."""
        out = set()
        for w in ws:
            for e, t in self.steps[w].get(x, ()):
                if keep is None or e in keep[w]:
                    out.add(t)
        return frozenset(out)

    def plan_options(self, w, least: bool | None = None) -> list:
        """The events a solving P may take at w in one step (MODEL §2): in mode ``plan``
        every choice, else (or with ``least``) the least ones (one action, every
        observation, or stop)."""
        W, goal, green = self.W, self.goal, self.green
        least = self.mode != "plan" if least is None else least
        events = sorted(W.out(w))
        safe = [e for e in events if all(t in green for t in W.succ(w, e))]
        stop = [frozenset()] if w in goal else []
        if W.types[w] == ACT:
            if not least:
                return [frozenset(s) for s in _subsets(safe) if s or w in goal]
            return stop + [frozenset({e}) for e in safe if w not in goal]
        every = [frozenset(events)] if events and len(safe) == len(events) else []
        if not least or w not in goal:
            return stop + every
        return stop

    def remember(self, E, M, x, Qx, Ex, B=None):
        """The memory after image x when the next estimate is Ex (D takes every event into
        Ex, or in mode ``plan`` P's events B), or None when a hindsight estimate then fails
        (pair-game.md, *in hindsight*).  Unchecked from there on (scope ``executed``,
        Qx = ∅): no memory."""
        if self.memory is None or not (self.divulged or Qx):
            return NO_MEMORY
        taken = frozenset((w, e) for w in E for e, t in self.steps[w].get(x, ())
                          if (e in B[w] if B is not None else t in Ex))
        return self.memory.step(M, [(1, w) for w in E], x, taken)

    def moves_of(self, key):
        if self.roles:
            yield from copy_moves(self, key)
            return
        Q, E, O, M = key
        if self.mode == "cover" and not Q:
            yield {}, ()                # outside P, a cover may stop everything
            return
        qs = sorted(Q, key=str)
        witnesses = []
        if self.mode == "decoy":
            witnesses = sorted((w for w in E - Q if w not in self.goal
                                and self.W.types[w] == ACT), key=str)
        if self.cyclic:
            owing = O or frozenset({(_P, w) for w in Q} | (
                {(_BOT, w) for w in E - Q - self.goal} if self.mode == "decoy" else set()))
        else:
            owing = (O or (E - Q - self.goal)) if self.mode == "decoy" else frozenset()
        wopts = [[e for e in sorted(self.W.out(w))
                  if all(t in self.green for t in self.W.succ(w, e))] for w in witnesses]
        for combo in product(*(self.plan_options(w) for w in qs), *wopts):
            self.charge(1)
            B = dict(zip(qs, combo[:len(qs)]))
            wit = dict(zip(witnesses, combo[len(qs):]))
            for tokens in (self.token_moves(Q, B, wit, owing) if self.cyclic else [None]):
                slots = []
                for x in self.images(E):
                    options = self.options(Q, E, M, B, wit, owing, x, tokens)
                    if options is None:
                        break
                    if options:
                        slots.append((x, options))
                else:
                    yield B, tuple(slots)

    def token_moves(self, Q, B, wit, owing):
        """Strong-cyclic problems: the ways the tokens ``owing`` may move, each a map
        image -> the tokens after it (pair-game.md, *Strong-cyclic plans*).  A token
        (P, w) is discharged where P stops (B(w) = ∅, a goal) and otherwise follows one
        event of B(w); a token (⊥, w) follows the witness at ``act``, one observation at
        ``obs``, and is discharged at a goal or where P reaches."""
        choices = []
        for tag, w in sorted(owing, key=str):
            if tag == _P:
                events = sorted(B[w])
            elif self.W.types[w] == ACT:
                events = [wit[w]]
            else:
                events = sorted(self.W.out(w))
            if events:
                choices.append([(tag, w, e) for e in events])
        seen = set()
        for combo in product(*choices):
            by: dict = {}
            for tag, w, e in combo:
                (t,) = self.W.succ(w, e)
                by.setdefault(self.h_of[e], set()).add((tag, t))
            moved = tuple(sorted((x, frozenset(ts)) for x, ts in by.items()))
            if moved not in seen:
                seen.add(moved)
                yield dict(moved)

    def options(self, Q, E, M, B, wit, owing, x, tokens=None):
        """The options of image x (a list, empty when x needs no slot), None if none works.
        An option whose memory fails in hindsight is left out: the tests are increasing,
        so no smaller estimate would pass them either (pair-game.md, *in hindsight*)."""
        Qx = self.post(Q, x, B)
        O = frozenset()
        if tokens is not None:          # strong-cyclic: (⊥, t) is discharged at goals and in P
            O = frozenset((tag, t) for tag, t in tokens.get(x, ())
                          if tag == _P or not (t in self.goal or t in Qx))
        if self.mode == "plan":
            if not Qx:
                return []
            M2 = self.remember(E, M, x, Qx, Qx, B) if self.oracle.holds(Qx) else None
            return None if M2 is None else [(self.position((Qx, Qx, O, M2)), False, Qx)]
        T = self.post(E, x)
        if self.mode == "decoy":
            return self.decoy_options(Q, E, M, B, wit, owing, x, Qx, T & self.green, O)
        out = []
        if not Qx:
            out.append((-1, False, frozenset()))
            if self.strict_needed and T:
                cands = self.oracle.maximal(frozenset(), T) if self.divulged else [T]
                for C in cands:
                    M2 = self.remember(E, M, x, Qx, C) if C else None
                    if M2 is not None:
                        out.append((self.position((frozenset(), C, frozenset(), M2)), True, C))
            return out
        for C in self.oracle.maximal(Qx, T):
            Ex = Qx | C
            M2 = self.remember(E, M, x, Qx, Ex)
            if M2 is not None:
                out.append((self.position((Qx, Ex, O, M2)),
                            self.strict(Q, B, x, Qx, Ex), Ex))
        self.charge(len(out))
        return out or None

    def decoy_options(self, Q, E, M, B, wit, owing, x, Qx, T, cyclic_tokens=frozenset()):
        W, goal = self.W, self.goal
        forced = set(Qx)
        tokens = set()
        for w in E - goal:
            if W.types[w] == ACT:
                for e, t in self.steps[w].get(x, ()):
                    if w in wit and e == wit[w]:        # the witness keeps its target
                        forced.add(t)
                        if w in owing:
                            tokens.add(t)
            elif w not in Q:
                targets = {t for _, t in self.steps[w].get(x, ())}
                forced |= targets
                if w in owing:
                    tokens |= targets
        if not forced <= T:
            return None
        tokens = cyclic_tokens if self.cyclic else frozenset(tokens - goal - Qx)
        free = sorted(T - forced, key=str)
        if len(free) > 14:
            raise _Budget("too many decoy subsets")
        out = []
        for extra in _subsets(free):
            self.charge(1)
            Ex = frozenset(forced).union(extra)
            if not Ex:
                out.append((-1, False, Ex))
                continue
            if (self.divulged or Qx) and not self.oracle.holds(Ex):
                continue
            M2 = self.remember(E, M, x, Qx, Ex)
            if M2 is None:
                continue
            out.append((self.position((Qx, Ex, tokens, M2)), self.strict(Q, B, x, Qx, Ex),
                        Ex))
        return out or None

    def strict(self, Q, B, x, Qx, Ex) -> bool:
        """Whether the option makes an execution outside P: one of P's leaves P here, or
        the next estimate holds a vertex that P does not reach."""
        if Ex != Qx:
            return True
        return any(e not in B[w] and t in Ex for w in Q for e, t in self.steps[w].get(x, ()))

    # -- the fixpoints -----------------------------------------------------------
    def accepting(self, i: int) -> bool:
        Q, _, O, _ = self.keys[i]
        return not O if self.cyclic else not Q and not O

    def attractor(self, base: set):
        """μY. Pre(base ∪ Y), with a witness move per member: (move, option per slot),
        whose children are in base or entered Y earlier."""
        n = len(self.keys)
        missing = {}                    # (i, m) -> slots not yet met
        met = {}                        # (i, m, s) -> option index
        users: dict = {}                # child -> [(i, m, s, o)]
        witness: dict = {}
        entered: list = []
        good = set(base)
        queue = list(base)

        def enter(i, m):
            if i not in witness:
                witness[i] = (m, tuple(met[i, m, s] for s in range(len(self.moves[i][m][1]))))
                entered.append(i)
                if i not in good:
                    good.add(i)
                    queue.append(i)

        for i in range(n):
            for m, (_, slots) in enumerate(self.moves[i]):
                left = 0
                for s, (_, options) in enumerate(slots):
                    for o, (child, _, _) in enumerate(options):
                        if child == -1 or child in good:
                            met.setdefault((i, m, s), o)
                        else:
                            users.setdefault(child, []).append((i, m, s, o))
                    if (i, m, s) not in met:
                        left += 1
                missing[i, m] = left
        for i in range(n):
            for m in range(len(self.moves[i])):
                if missing[i, m] == 0:
                    enter(i, m)
                    break
        while queue:
            j = queue.pop()
            for i, m, s, o in users.get(j, ()):
                if (i, m, s) in met:
                    continue
                met[i, m, s] = o
                missing[i, m] -= 1
                if missing[i, m] == 0:
                    enter(i, m)
        return set(witness), witness

    def winning(self):
        """The Büchi fixpoint νZ. μY. Pre((F ∩ Z) ∪ Y) and its positional witnesses."""
        Z = set(range(len(self.keys)))
        while True:
            Y, witness = self.attractor({i for i in Z if self.accepting(i)})
            if Y == Z:
                return Z, witness
            Z = Y

    def strict_moves(self, win: set) -> dict:
        """The least fixpoint of "a winning move here, or below, lets P's execution leave
        P": position -> (move, option per slot, designated slot or None)."""
        found: dict = {}
        for i in win:
            Q, E = self.keys[i][:2]
            if E != Q:
                found[i] = None
        changed = True
        while changed:
            changed = False
            for i in win:
                if i in found:
                    continue
                for m, (_, slots) in enumerate(self.moves[i]):
                    ok = [[o for o, (c, _, _) in enumerate(options) if c == -1 or c in win]
                          for _, options in slots]
                    if not all(ok):
                        continue
                    pick = None
                    for s, (_, options) in enumerate(slots):
                        for o in ok[s]:
                            child, strict, _ = options[o]
                            if strict or (child != -1 and child in found):
                                pick = (s, o, not strict)
                                break
                        if pick:
                            break
                    if pick:
                        s, o, down = pick
                        chosen = tuple(o if k == s else ok[k][0] for k in range(len(slots)))
                        found[i] = (m, chosen, s if down else None)
                        changed = True
                        break
        return found

    # -- the pair of a strategy --------------------------------------------------
    def pair(self, witness: dict, strict: dict | None):
        """(P, D): the graphs of the strategy on the triples (position and flag, world
        vertex, tag); the flag marks the one path that leads to a strict move."""
        W = self.W
        (w0,) = W.initial
        start = (0, strict is not None, w0, _P)
        names = {start: "v0"}
        types = {"v0": W.types[w0]}
        p_edges, d_edges = [], []
        queue = [start]
        for key in queue:
            i, flag, w, tag = key
            designated = None
            if flag and strict.get(i) is not None:
                m, chosen, designated = strict[i]
            else:
                m, chosen = witness[i]
            B, slots = self.moves[i][m]
            mine = B.get(w, frozenset()) if tag == _P else frozenset()
            for s, ((x, options), o) in enumerate(zip(slots, chosen)):
                child, _, Ex = options[o]
                if child == -1:
                    continue
                f2 = bool(flag) and designated == s
                for e, t in self.steps[w].get(x, ()):
                    if e in mine:
                        tag2 = _P
                    elif t in Ex and self.mode != "plan":
                        tag2 = _BOT
                    else:
                        continue
                    nxt = (child, f2, t, tag2)
                    if nxt not in names:
                        names[nxt] = f"v{len(names)}"
                        types[names[nxt]] = W.types[t]
                        queue.append(nxt)
                    d_edges.append((names[key], names[nxt], e))
                    if tag2 == _P:
                        p_edges.append((names[key], names[nxt], e))
        D = PGraph.build(types, ["v0"], d_edges)
        in_p = {names[k] for k in names if k[3] == _P}
        P = PGraph.build({v: types[v] for v in in_p}, ["v0"], p_edges)
        return P, D


def decide_pair(problem: Problem, mode: str, *, allow_equal: bool = False,
                deadline: Deadline = NO_DEADLINE,
                budget: int = DEFAULT_POSITION_BUDGET) -> PairDecision:
    """Decide whether a pair (P, D) of any size exists (perfect observer, MODEL §4.3).

    Parameters
    ----------
    problem : Problem
        The world, goal, h, scope and stipulations (``later(φ)`` and
        ``later(k, φ)`` included: the positions then carry the observer's
        delayed knowledge, exact when every conjunct is convex, else a
        relaxation; ``inexact`` names those that are not); its plan is
        ignored.  Strong (MODEL §2) or strong-cyclic (§2.1: the positions then carry
        breakpoint tokens, pair-game.md, *Strong-cyclic plans*).
    mode : {"cover", "plan", "decoy"}
    allow_equal : bool
        In modes ``cover`` and ``decoy``, admit L(D) ∩ L(W) = L(P) ∩ L(W).
    deadline : Deadline, optional
    budget : int
        Explored positions and move options past which the answer is ``unknown``.

    Returns
    -------
    PairDecision
        ``found`` with the strategy's (P, D), ``none`` (no pair of any size,
        ``encodings/pair-game.md``, theorem and theorem PH) or ``unknown``.

    Examples
    --------
    >>> from synth.model.pgraph import ACT, OBS, PGraph
    >>> W = PGraph.build({"s": ACT, "o": OBS, "g": ACT}, ["s"],
    ...                  [("s", "o", ["go", "wait"]), ("o", "g", "ok")])
    >>> d = decide_pair(Problem(W, frozenset({"g"})), "cover")
    >>> d.status, len(d.plan.vertices), sorted(d.divulged.events)
    ('found', 3, ['go', 'ok', 'wait'])
    """
    t0 = time.monotonic()
    if not closure(problem.world, problem.goal, problem.solution).solvable:
        return PairDecision(Status.NONE, reason="no plan solves the problem (the plan "
                                                "closure is empty)",
                            seconds=time.monotonic() - t0)
    d = _play(_Arena(problem, mode, allow_equal, deadline, budget, copies=False), t0)
    if d.status == Status.NONE and not d.exact:     # theorem SC's game lost in mode plan:
        arena = _Arena(problem, mode, allow_equal, deadline, budget, copies=True)
        if arena.roles:                             # the game of theorem SP decides
            d2 = _play(arena, t0)
            d = PairDecision(d2.status, d2.plan, d2.divulged, d2.reason, d2.stipulations,
                             d.positions + d2.positions, d2.seconds, d2.inexact, d2.exact)
    return d


def _play(arena: _Arena, t0: float) -> PairDecision:
    """Explore and solve one arena (the body of :func:`decide_pair`)."""
    inexact, mode = arena.inexact, arena.mode

    def answer(status, **kw):
        return PairDecision(status, seconds=time.monotonic() - t0, inexact=inexact, **kw)

    (w0,) = arena.W.initial
    start = frozenset({w0})
    bad = arena.oracle.failing(start)
    if bad:
        return answer(Status.NONE, stipulations=tuple(bad),
                      reason="the estimate before any event fails whatever P and D are")
    root = (_T if w0 in arena.goal else _S, w0)
    exact = not arena.cyclic or mode != "plan" or arena.roles
    try:
        arena.explore((frozenset({root}) if arena.roles else start, start, frozenset(),
                       NO_MEMORY))
        win, witness = arena.winning()
    except _Budget as e:
        return answer(Status.UNKNOWN, reason=str(e), positions=len(arena.keys))
    n = len(arena.keys)
    if 0 not in win:
        return answer(Status.NONE, positions=n, exact=exact,
                      reason="every plan and D reach an estimate that fails" + (
                          " (now or in hindsight)" if arena.memory else "")
                      + ", or a plan that does not end" + (
                          ", or an execution outside the plan that cannot reach the goal"
                          if mode == "decoy" else ""))
    strict = None
    if arena.strict_needed:
        strict = arena.strict_moves(win)
        if 0 not in strict:
            return answer(Status.NONE, positions=n,
                          reason="no pair lets D divulge more than P while every estimate "
                                 "keeps the stipulations")
    P, D = (copies_pair(arena.W, arena.h_of, arena.moves, witness, root) if arena.roles
            else arena.pair(witness, strict))
    return answer(Status.FOUND, plan=P, divulged=D, positions=n)


@dataclass(frozen=True)
class PairBound:
    """What the game tells ``find_pair`` (MODEL §4.3): ``status`` ``none`` (no pair of any
    size, ``message`` says why), ``found`` (``pair`` = (D minimised, P), a valid pair whose
    D bounds the size search) or ``unknown`` (nothing decided; ``message`` says why).
    ``exact`` False: a ``none`` is no proof (mode ``plan``, strong-cyclic, with a
    stipulation in hindsight: pair-game.md, theorem SP)."""

    status: Status
    pair: tuple | None
    message: str
    step: dict
    exact: bool = True


def pair_bound(problem: Problem, mode: str, allow_equal: bool, deadline: Deadline,
               valid) -> PairBound:
    """Run :func:`decide_pair` (stipulations in hindsight included, pair-game.md,
    theorem PH) and judge its pair with ``valid(P, D)`` (True when the pair passes,
    hindsight included).  A ``none`` is a ``none`` at any size (with a ``later`` conjunct
    that is not convex the game is a relaxation, whose ``none`` still stands).  A pair
    that fails is a bug when the game is exact (:class:`VerificationError`), and
    otherwise bounds nothing."""
    d = decide_pair(problem, mode, allow_equal=allow_equal, deadline=deadline)
    step = {"step": "any size", "positions": d.positions, "seconds": round(d.seconds, 4),
            "result": str(d.status)}         # no SAT call: "found", "none" or "unknown"
    if d.status == Status.NONE:
        why = d.reason
        if d.stipulations:
            why += ": " + ", ".join(problem.stipulations[i].text for i in d.stipulations)
        if not d.exact:
            return PairBound(Status.NONE, None, why, step, exact=False)
        return PairBound(Status.NONE, None, f"no pair of any size: {why}", step)
    if d.status == Status.UNKNOWN:
        return PairBound(Status.UNKNOWN, None, d.reason, step)
    if not valid(d.plan, d.divulged):
        if not d.inexact:
            raise VerificationError("find-pair: the pair game's pair fails a stipulation in "
                                    "hindsight although the game is exact for them")
        return PairBound(Status.UNKNOWN, None, (
            f"the game's pair fails in hindsight, and {', '.join(d.inexact)} is not convex: "
            f"the pair game is exact only for convex ones (encodings/pair-game.md, "
            f"theorem PH)"), step)
    return PairBound(Status.FOUND, (minimise(d.divulged), d.plan), "", step)
