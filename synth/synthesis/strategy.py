"""The knowledge game: does a divulged plan exist at any size? (perfect observer, MODEL §4.1)

With the perfect observer, the observer's knowledge after a disclosed stream
u is a knowledge node: the (world vertex, plan state) pairs of the
executions of L(W) ∩ L(D) with stream u, the plan state being ⊥ once the
execution has left L(P).  Its plan part (the pairs with a plan state) is the
same for every D that covers P: the plan observer's state q(u)
(:attr:`synth.encodings.instance.Instance.plan_observer`).  What D chooses is
the decoy part F(u), the world vertices of the executions that have left
L(P).  So a node is a pair (q, F), and:

1. From (q, F), the stream may continue with an image x; the next node is
   (q·x, F') for any F' ⊆ T_x(q, F), the world vertices one event with image
   x leads to from F or by an escape from q (the decoy part may keep any of
   its continuations and drop the others, MODEL §4.1: a choice per pair).
   The choices for different images are independent.
2. Monotonicity: if (q, F₁) wins (some strategy keeps every reached estimate
   within the stipulations) and F₁ ⊆ F₂ with (q, F₂) itself safe, then
   (q, F₂) wins (it offers every continuation that F₁ offers).  Hence from
   (q, F) the only successors worth trying are the *maximal* safe subsets
   of T_x(q, F).
3. Images x after which the plan part is empty (q·x = ∅) lead only to pure
   decoy nodes, which the strategy may always stop; they never constrain a
   node, and serve strictness only.
4. A D exists iff the root (q₀, ∅) wins and some reached node has a decoy
   (F ≠ ∅) or offers a pure decoy node that is safe (scope ``divulged``;
   under ``executed`` such nodes are not checked).  Maximal successors are
   non-empty whenever a non-empty safe one exists, so the maximal strategy
   is strict whenever any winning strategy is.

The search explores the nodes that candidate strategies reach, marking a
node lost when some image has no successor left that is not lost (the
greatest fixpoint of safety, computed on the fly), and a lost node makes
every safe node below it at the same q lost too (by 2).  It is exact: a
``found`` comes with a positional strategy, and D is its graph on the
triples (node, world vertex, plan state or ⊥), state-determined, whose
observer's nodes are exactly the strategy's (:func:`strategy_divulged`); a
``none`` means no D of any size.  The node space is finite (q ranges over
the plan observer, F over sets of world vertices), so the search ends; a
budget of explored nodes or a deadline gives ``unknown``.

With stipulations in hindsight (``later``) a node is (q, F, M), M the
observer's delayed knowledge (:mod:`synth.synthesis.delayed`): candidates are
the maximal safe decoy parts whose memory passes the hindsight tests, and a
lost node makes lost the nodes below it whose memory it covers
(``encodings/knowledge.md``, theorem H).  The oracle of safe subsets is
:mod:`synth.synthesis.safe_subsets` (``SafeSubsets`` is importable from here).

Also here: :func:`early_refutation`, the cheap test that runs first: along
each stream of P, the decoy part of any D is contained in that of D = W
(F_max); if no subset of F_max makes the estimate safe, no D exists.

Functions
---------
decide, early_refutation, strategy_divulged, lower_bound, plan_clique

Classes
-------
Strategy, Decision
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Iterator

from synth.deadline import NO_DEADLINE, Deadline
from synth.status import Status
from synth.encodings.instance import Instance
from synth.model.pgraph import PGraph
from synth.model.problem import EXECUTED
from synth.synthesis.delayed import NO_MEMORY, DelayedKnowledge
from synth.synthesis.safe_subsets import SafeSubsets

__all__ = ["SafeSubsets", "Strategy", "Decision", "decide", "early_refutation",
           "strategy_divulged", "lower_bound", "plan_clique", "DEFAULT_NODE_BUDGET"]

#: Explored knowledge nodes after which :func:`decide` answers ``unknown``.
DEFAULT_NODE_BUDGET = 200_000


# --------------------------------------------------------------------- the game

@dataclass(frozen=True)
class Strategy:
    """A positional strategy: its reached nodes and, per node and image, the next node.

    ``nodes[i] = (q, F)`` (``q`` a plan observer state, ``None`` for a pure
    decoy node; ``F`` a frozenset of world vertices); node 0 is the root.
    ``next[i]`` maps an image index to the index of the next node.
    ``stream[i]`` is a shortest stream (image indices) reaching node i.
    """

    nodes: tuple
    next: tuple
    stream: tuple


@dataclass(frozen=True)
class Decision:
    """The answer of :func:`decide`.

    ``status`` is ``found`` (``strategy`` wins, and is strict unless allowed
    otherwise), ``none`` (no D of any size; ``reason`` says why, ``stream``
    and ``stipulations`` locate it when one estimate is to blame) or
    ``unknown`` (budget or deadline; ``explored`` nodes were explored).
    """

    status: Status
    strategy: Strategy | None = None
    reason: str = ""
    stream: tuple | None = None
    stipulations: tuple = ()
    explored: int = 0
    lost: int = 0
    seconds: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "status", Status(self.status))


class _Game:
    def __init__(self, inst: Instance, oracle: SafeSubsets, plausible: bool,
                 delayed: DelayedKnowledge | None = None):
        self.inst = inst
        self.po = inst.plan_observer
        self.oracle = oracle
        self.delayed = delayed if delayed is not None and delayed.active else None
        self.posts = inst.world_posts
        self.green = inst.green if plausible else None
        self.divulged_scope = inst.problem.scope != EXECUTED

    def targets(self, q: int, F: frozenset, x: int) -> frozenset:
        """T_x(q, F): where one event with image x leads from F or by an escape from q."""
        out = set(self.po.escapes[q].get(x, ()))
        posts = self.posts
        for w in F:
            out.update(posts[w].get(x, ()))
        if self.green is not None:
            out &= self.green
        return frozenset(out)

    def pairs(self, q, F) -> list:
        """The pairs of node (q, F) as :class:`DelayedKnowledge` numbers them."""
        plan = self.po.states[q] if q is not None else ()
        return [(0, j) for j in plan] + [(1, w) for w in F]

    def memory(self, key, x: int, C: frozenset):
        """The memory after image x from node ``key`` into decoy part C (None: a hindsight
        estimate fails; the empty memory without stipulations in hindsight)."""
        if self.delayed is None:
            return NO_MEMORY
        q, F, M = key
        return self.delayed.step(M, self.pairs(q, F), x, C)


def early_refutation(inst: Instance, oracle: SafeSubsets, *, plausible: bool = False,
                     deadline: Deadline = NO_DEADLINE, budget: int = DEFAULT_NODE_BUDGET):
    """A stream of P whose estimate fails for every D, or ``None`` (MODEL §4.1).

    Follows each stream of L(P) ∩ L(W) with the largest decoy part any D can
    have (that of D = W, restricted to the closure with ``plausible``).  If
    at some stream no subset of it makes the estimate safe, no D exists.

    Returns
    -------
    (stream, reason, stipulation indices) or None
        ``stream`` as image names; the stipulations form a smallest set that
        already fails there.  ``None`` also when the budget or the deadline
        stops the search before it is complete.
    """
    game = _Game(inst, oracle, plausible)
    po = game.po
    if plausible:
        for q, ws in enumerate(po.world):
            if not ws <= inst.green:
                return (_names(inst, po.stream[q]), "the plan itself leaves the plan closure "
                        "(it reaches a world state from which no plan reaches the goal), so "
                        "no D is plausible", ())
    start = (0, frozenset())
    stream = {start: ()}
    queue = [start]
    for node in queue:
        if len(stream) > budget or deadline.expired():
            return None
        q, F = node
        E0 = po.world[q]
        if next(oracle.maximal(E0, F), None) is None:
            bad = _smallest_failing(oracle, E0, F)
            return (_names(inst, stream[node]), "the estimate here fails whatever D divulges",
                    bad)
        for x in po.images(q):
            child = (po.delta[q, x], game.targets(q, F, x))
            if child not in stream:
                stream[child] = stream[node] + (x,)
                queue.append(child)
    return None


def _smallest_failing(oracle: SafeSubsets, E0, F) -> tuple:
    keep = list(range(len(oracle.stipulations)))
    for i in list(keep):
        trial = tuple(j for j in keep if j != i)
        if next(oracle.maximal(E0, F, only=trial), None) is None:
            keep = list(trial)
    return tuple(keep)


def _names(inst: Instance, stream: tuple) -> tuple:
    return tuple(inst.images[x] for x in stream)


def decide(inst: Instance, oracle: SafeSubsets | None = None, *, plausible: bool = False,
           allow_equal: bool = False, deadline: Deadline = NO_DEADLINE,
           budget: int = DEFAULT_NODE_BUDGET,
           delayed: DelayedKnowledge | None = None) -> Decision:
    """Decide whether a D exists at any size (perfect observer), MODEL §4.1.

    Parameters
    ----------
    inst : Instance
        The problem's views (its observer should be ``perfect``; the game is
        the perfect observer's).
    oracle : SafeSubsets, optional
        Built from the problem's stipulations when not given.
    plausible, allow_equal : bool
        MODEL §4 conditions 4 and 2.
    deadline : Deadline, optional
        Past it the answer is ``unknown``.
    budget : int
        Explored nodes past which the answer is ``unknown``.
    delayed : DelayedKnowledge, optional
        For ``later`` stipulations: nodes carry the observer's delayed knowledge;
        exact when ``delayed.exact`` (``encodings/knowledge.md``, theorem H),
        else a relaxation (its ``none`` holds, its D must be checked).

    Returns
    -------
    Decision
    """
    t0 = time.monotonic()
    problem = inst.problem
    if oracle is None:
        oracle = SafeSubsets(problem.stipulations, problem.groups)
    game = _Game(inst, oracle, plausible, delayed)
    po = game.po

    def answer(status, **kw):
        return Decision(status, seconds=time.monotonic() - t0, **kw)

    if plausible and not all(ws <= inst.green for ws in po.world):
        return answer(Status.NONE, reason="the plan itself leaves the plan closure")
    if not allow_equal and not inst.escapes:
        return answer(Status.NONE, reason="P takes every execution W allows from where it goes")
    E_root = po.world[0]
    if not oracle.holds(E_root):
        return answer(Status.NONE, reason="the initial estimate fails whatever D divulges",
                      stream=(), stipulations=tuple(oracle.failing(E_root)))

    table = _Nodes(game)
    table.node((0, frozenset(), NO_MEMORY))
    while True:
        if deadline.expired():
            return answer(Status.UNKNOWN, reason="time limit", explored=len(table.keys),
                          lost=len(table.lost))
        if len(table.keys) > budget:
            return answer(Status.UNKNOWN, reason=f"more than {budget} knowledge nodes explored",
                          explored=len(table.keys), lost=len(table.lost))
        order, reached, bad = table.reach()
        if bad is None:
            break
        table.lose(table.keys[bad])
        if bad == 0:
            return answer(Status.NONE, reason="every strategy reaches an estimate that fails",
                          explored=len(table.keys), lost=len(table.lost))

    keys, nexts, streams = table.strategy(order, reached)
    nodes = [(q, F) for q, F, _ in keys]
    strict = any(F for _, F in nodes)
    if not strict and not allow_equal:
        decoy = _pure_decoy(game, keys)
        if decoy is None:
            return answer(Status.NONE, reason="no strategy can leave the plan while keeping every "
                          "estimate within the stipulations",
                          explored=len(table.keys), lost=len(table.lost))
        k, x, C = decoy
        nodes.append((None, C))
        nexts.append({})
        nexts[k][x] = len(nodes) - 1
        streams.append(streams[k] + (x,))
    return answer(Status.FOUND, strategy=Strategy(tuple(nodes), tuple(nexts), tuple(streams)),
                  explored=len(table.keys), lost=len(table.lost))


class _Nodes:
    """The knowledge nodes :func:`decide` has explored.

    Node table: key (q, F, memory) -> index; per node: per image, a candidate
    iterator and the candidates produced so far; the current choice is the
    first candidate not lost.
    """

    def __init__(self, game: _Game):
        self.game = game
        self.index: dict = {}
        self.keys: list = []
        self.cands: list = []          # node -> {x: [child keys]}
        self.gens: list = []           # node -> {x: iterator or None when exhausted}
        self.choice: list = []         # node -> {x: position in cands}
        self.lost_at: dict = {}        # q -> list of (F, memory) known to lose (safe)
        self.lost: set = set()

    def node(self, key) -> int:
        """The index of node ``key``, added (with its candidate iterators) if new."""
        i = self.index.get(key)
        if i is None:
            game, keys = self.game, self.keys
            po, oracle = game.po, game.oracle
            i = self.index[key] = len(keys)
            keys.append(key)
            q, F, _ = key
            self.cands.append({})
            self.gens.append({})
            self.choice.append({})
            for x in po.images(q):
                q2 = po.delta[q, x]
                T = game.targets(q, F, x)
                self.gens[i][x] = _children(game, key, x, q2, oracle.maximal(po.world[q2], T))
                self.cands[i][x] = []
                self.choice[i][x] = 0
        return i

    def is_lost(self, key) -> bool:
        if key in self.lost:
            return True
        q, F, M = key
        return any(F <= G and DelayedKnowledge.covers(L, M) for G, L in self.lost_at.get(q, ()))

    def lose(self, key) -> None:
        """Mark node ``key`` lost (its safe set too: every F' ⊆ F at q whose memory the
        lost one covers, facts 3 and H3)."""
        self.lost.add(key)
        self.lost_at.setdefault(key[0], []).append(key[1:])

    def current(self, i: int, x: int):
        """The first candidate of node i for image x that is not lost (None: none left)."""
        lst = self.cands[i][x]
        choice, gens = self.choice[i], self.gens[i]
        k = choice[x]
        while True:
            while k < len(lst):
                if not self.is_lost(lst[k]):
                    choice[x] = k
                    return lst[k]
                k += 1
            gen = gens[x]
            if gen is None:
                choice[x] = k
                return None
            nxt = next(gen, None)
            if nxt is None:
                gens[x] = None
            else:
                lst.append(nxt)

    def reach(self) -> tuple:
        """``(order, reached, bad)``: the nodes the current choices reach from the root,
        breadth first, ``reached[j]`` the (node, image) it was first reached by, and
        ``bad`` the first node with an image whose candidates are all lost (None:
        the choices are a winning strategy)."""
        po = self.game.po
        reached: dict = {0: None}
        order = [0]
        for i in order:
            q = self.keys[i][0]
            for x in po.images(q):
                child = self.current(i, x)
                if child is None:
                    return order, reached, i
                j = self.node(child)
                if j not in reached:
                    reached[j] = (i, x)
                    order.append(j)
        return order, reached, None

    def strategy(self, order: list, reached: dict) -> tuple[list, list, list]:
        """The nodes, next nodes and streams of the strategy: the reached nodes with
        their current choices, renumbered in ``order``."""
        keys, po = self.keys, self.game.po
        remap = {i: k for k, i in enumerate(order)}
        nodes = [keys[i] for i in order]
        nexts = [{x: remap[self.node(self.current(i, x))] for x in po.images(keys[i][0])}
                 for i in order]
        streams = [()] * len(order)
        for i in order[1:]:
            p, x = reached[i]
            streams[remap[i]] = streams[remap[p]] + (x,)
        return nodes, nexts, streams


def _children(game: _Game, key, x: int, q2: int, subsets) -> Iterator[tuple]:
    """The candidate nodes after image x from node ``key``: the maximal safe decoy parts
    whose hindsight estimates hold too (fact H2)."""
    for C in subsets:
        M = game.memory(key, x, C)
        if M is not None:
            yield q2, C, M


def _pure_decoy(game: _Game, keys):
    """(node, image, C): a non-empty safe pure decoy node some reached node can offer."""
    po = game.po
    for k, key in enumerate(keys):
        q, F, _ = key
        for x in sorted(set(po.escapes[q]) | {y for w in F for y in game.posts[w]}):
            if (q, x) in po.delta:
                continue
            T = game.targets(q, F, x)
            if not T:
                continue
            if not game.divulged_scope:
                return k, x, T
            for C in game.oracle.maximal(frozenset(), T):
                if C and game.memory(key, x, C) is not None:
                    return k, x, C
    return None


def strategy_divulged(inst: Instance, strategy: Strategy) -> PGraph:
    """The D of a strategy: its graph on (node, world vertex, plan state or ⊥) (MODEL §4.1).

    D's vertices are ``(i, "p", j)`` for each J state j of node i's plan part
    and ``(i, "d", w)`` for each world vertex w of its decoy part, typed like
    their world vertex; the edges follow P inside the plan part, and leave it
    (escapes) or continue a decoy exactly where the next node's decoy part
    has the world vertex they lead to.  D is state-determined, and the
    observer's knowledge after each stream is the strategy's node.
    """
    J, W = inst.joint, inst.world
    po = inst.plan_observer
    img, events = inst.image_of, inst.events
    escape = set(inst.escapes)
    types: dict = {}
    edges = []
    for i, (q, F) in enumerate(strategy.nodes):
        nxt = strategy.next[i]
        plan = po.states[q] if q is not None else ()
        for j in plan:
            w = J.states[j][1]
            types[(i, "p", j)] = W.types[w]
            for k in J.outgoing[j]:
                _, e, j2 = J.edges[k]
                edges.append(((i, "p", j), (nxt[img[e]], "p", j2), events[e]))
            for e, x, w2 in inst.world_steps[w]:
                if (j, e) in escape and x in nxt and w2 in strategy.nodes[nxt[x]][1]:
                    edges.append(((i, "p", j), (nxt[x], "d", w2), events[e]))
        for w in F:
            types[(i, "d", w)] = W.types[w]
            for e, x, w2 in inst.world_steps[w]:
                if x in nxt and w2 in strategy.nodes[nxt[x]][1]:
                    edges.append(((i, "d", w), (nxt[x], "d", w2), events[e]))
    return PGraph.build(types, [(0, "p", J.initial)], edges)


# --------------------------------------------------------------------- lower bounds

def _post(game: _Game, F, x) -> frozenset:
    out = set()
    for w in F:
        out.update(game.posts[w].get(x, ()))
    if game.green is not None:
        out &= game.green
    return frozenset(out)


def lower_bound(inst: Instance, oracle: SafeSubsets | None = None, *, plausible: bool = False,
                max_executions: int = 80, budget: int = 200_000,
                deadline: Deadline = NO_DEADLINE) -> int:
    """A number of vertices every D needs (perfect observer): the size of
    :func:`plan_clique`, at least 1."""
    return max(1, len(plan_clique(inst, oracle, plausible=plausible,
                                  max_executions=max_executions, budget=budget,
                                  deadline=deadline)))


def plan_clique(inst: Instance, oracle: SafeSubsets | None = None, *, plausible: bool = False,
                max_executions: int = 80, budget: int = 200_000,
                deadline: Deadline = NO_DEADLINE) -> tuple[tuple[int, ...], ...]:
    """Executions of L(P) ∩ L(W) that every D maps to distinct vertices (perfect observer).

    If D maps two executions s₁, s₂ of L(P) ∩ L(W) to one vertex (D is
    state-determined and covers P), then s₁·t is an execution of D for every
    continuation t of s₂ in L(P) ∩ L(W) with s₁·t ∈ L(W), and likewise the
    other way.  Each such forced execution e puts its world vertex in the
    estimate of its stream u = h(e), next to the plan part of u, and nothing
    outside the largest decoy part any D can have there; if no estimate
    between those bounds satisfies the stipulations, s₁ and s₂ are
    *incompatible*.  Executions of different types always are.  A clique of
    pairwise incompatible executions needs one vertex each.

    An execution matters here only through its state (J state, plan part,
    largest decoy part), so the candidates are up to ``max_executions``
    distinct such states, breadth first, and the forced executions of a pair
    are searched over states too (finite, no length limit).  The search
    visits at most ``budget`` states in all; past it, or past ``deadline``,
    the pairs not yet compared count as compatible, so the bound stays sound.
    The clique is the largest of a greedy one from every start and, on graphs
    of at most 40 executions, an exact one.  Returns the executions as words
    of event indices (``inst.events``), breadth first (so the empty word
    first when it is one of them); ``()`` when P has no execution in W.
    """
    problem = inst.problem
    if oracle is None:
        oracle = SafeSubsets(problem.stipulations, problem.groups)
    if not inst.joint.states:
        return ()
    pairs = _Incompatibility(_Game(inst, oracle, plausible), budget)
    execs, words = pairs.execution_states(max_executions)
    adjacent: dict[int, set[int]] = {i: set() for i in range(len(execs))}
    for i in range(len(execs)):
        if pairs.work >= budget or deadline.expired():
            break
        for k in range(i + 1, len(execs)):
            if pairs.incompatible(execs[i], execs[k]):
                adjacent[i].add(k)
                adjacent[k].add(i)
    return tuple(words[i] for i in sorted(_large_clique(adjacent)))


class _Incompatibility:
    """The steps of :func:`plan_clique`: execution states, and whether two are incompatible.

    An execution state is (J state, plan part q or None, largest decoy part F);
    ``work`` counts the states the forced searches visited (at most ``budget``).
    """

    def __init__(self, game: _Game, budget: int):
        self.game, self.budget, self.work = game, budget, 0
        inst = game.inst
        self.J, self.po, self.img = inst.joint, game.po, inst.image_of
        self.divulged = inst.problem.scope != EXECUTED
        self.fails: dict = {}
        self.forced: dict = {}

    def after(self, q, F, x) -> tuple:
        """(q, F) after image x: the plan part (None once it is empty) and F_max."""
        game = self.game
        if q is None:
            return None, _post(game, F, x)
        return self.po.delta.get((q, x)), game.targets(q, F, x)

    def execution_states(self, limit: int) -> tuple[list, list]:
        """Up to ``limit`` distinct execution states of L(P) ∩ L(W), breadth first, with
        a word (event indices) reaching each."""
        J = self.J
        start = (J.initial, 0, frozenset())
        execs, seen, words = [start], {start}, [()]
        for i, (j, q, F) in enumerate(execs):
            if len(execs) >= limit:
                break
            for k in J.outgoing[j]:
                _, e, j2 = J.edges[k]
                nxt = (j2,) + self.after(q, F, self.img[e])
                if nxt not in seen and len(execs) < limit:
                    seen.add(nxt)
                    execs.append(nxt)
                    words.append(words[i] + (e,))
        return execs, words

    def safe_impossible(self, q, F, w) -> bool:
        """Whether no estimate between plan part ∪ {w} and that ∪ F is safe."""
        key = (q, F, w)
        if key not in self.fails:
            game = self.game
            if q is None and not self.divulged:
                self.fails[key] = False
            elif game.green is not None and w not in game.green:
                self.fails[key] = True
            else:
                plan = self.po.world[q] if q is not None else frozenset()
                self.fails[key] = next(game.oracle.maximal(plan | {w}, F), None) is None
        return self.fails[key]

    def world_step(self, w, e):
        for e2, _, w2 in self.game.inst.world_steps[w]:
            if e2 == e:
                return w2
        return None

    def forced_fails(self, w, j, q, F) -> bool:
        """Whether s₁·t fails for some continuation t (≥ 1 event) of J state j, with s₁
        at world vertex w and bounds (q, F)."""
        key = (w, j, q, F)
        if key not in self.forced:
            J, found = self.J, False
            todo, visited = [key], {key}
            while todo and not found and self.work < self.budget:
                w1, j1, q1, F1 = todo.pop()
                self.work += 1
                for k in J.outgoing[j1]:
                    _, e, j2 = J.edges[k]
                    w2 = self.world_step(w1, e)
                    if w2 is None:
                        continue
                    q2, F2 = self.after(q1, F1, self.img[e])
                    if self.safe_impossible(q2, F2, w2):
                        found = True
                        break
                    nxt = (w2, j2, q2, F2)
                    if nxt not in visited:
                        visited.add(nxt)
                        todo.append(nxt)
            self.forced[key] = found
        return self.forced[key]

    def incompatible(self, a, b) -> bool:
        (j1, q1, F1), (j2, q2, F2) = a, b
        w1, w2 = self.J.states[j1][1], self.J.states[j2][1]
        if self.game.inst.world.types[w1] != self.game.inst.world.types[w2]:
            return True
        return self.forced_fails(w1, j2, q1, F1) or self.forced_fails(w2, j1, q2, F2)


def _large_clique(adjacent: dict[int, set[int]], exact_up_to: int = 40) -> frozenset:
    """A clique of the graph ``adjacent`` (vertex → neighbours, symmetric).

    Exact (Bron–Kerbosch with pivoting, pruned by the best size so far) on
    graphs of at most ``exact_up_to`` vertices; otherwise the largest of a
    greedy clique from every vertex, in order of decreasing degree.
    """
    if not adjacent:
        return frozenset()
    if len(adjacent) <= exact_up_to:
        best: frozenset = frozenset()
        todo = [(frozenset(), set(adjacent), set())]
        while todo:
            members, candidates, excluded = todo.pop()
            if not candidates:
                if len(members) > len(best):
                    best = members
                continue
            if len(members) + len(candidates) <= len(best):
                continue
            pivot = max(candidates | excluded, key=lambda u: len(adjacent[u] & candidates))
            for v in list(candidates - adjacent[pivot]):
                todo.append((members | {v}, candidates & adjacent[v], excluded & adjacent[v]))
                candidates = candidates - {v}
                excluded = excluded | {v}
        return best
    order = sorted(adjacent, key=lambda v: len(adjacent[v]), reverse=True)
    best = frozenset()
    for start in order:
        clique = {start}
        for v in order:
            if v not in clique and clique <= adjacent[v]:
                clique.add(v)
        if len(clique) > len(best):
            best = frozenset(clique)
    return best
