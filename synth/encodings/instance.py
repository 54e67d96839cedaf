"""The views every encoding and every search starts from (MODEL §4), computed once.

An :class:`Instance` holds the fixed automata that the encodings and the
knowledge game (:mod:`synth.synthesis.strategy`) reason about:

- ``joint``: J, the reachable part of SDE(P) ⊗ W.  Every execution of
  L(P) ∩ L(W) follows J; its ``escapes`` are the (state, event) pairs where W
  allows an event that P does not: the first step of every execution of
  L(W) \\ L(P).
- ``model``: for an explicit or ``world`` observer, M, the reachable part of
  W ⊗ h⁻¹⟨SDE(I)⟩, whose states are (w, B); B is the observer state
  (``frozenset()`` once the stream has left L(I)).  ``None`` for ``perfect``.
- ``green``: the world vertices of the plan closure (for ``--plausible``).
- ``plan_observer``: what the observer knows of the plan part of every
  execution, which no D changes (MODEL §4.1): the subset construction of J
  over disclosed images, with the escape targets of each state.
- ``stream_classes``: the D-independent classes of disclosed streams, the
  reachable states (B, q) of the world observer h⟨W⟩'s subset construction
  paired with the plan observer's state; the exact perfect-observer encodings
  keep one or more symbolic observer states per class.

``StateGraph`` s have numbered states, numbered events and edges as
(source, event, target) integer triples.  W is state-determined, so every
graph here is deterministic.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass
from functools import cached_property

from synth.deadline import NO_DEADLINE, Deadline
from synth.model.closure import closure
from synth.model.observer import Observer
from synth.model.pgraph import ACT, OBS, PGraph
from synth.model.problem import EXECUTED, Problem

__all__ = ["Clock", "StateGraph", "Instance", "PlanObserver", "StreamClasses", "build_instance",
           "plan_in_model", "reached_pairs", "reached_within", "realise_reached_set",
           "used_transitions", "to_pgraph"]


@dataclass(frozen=True)
class StateGraph:
    """A deterministic graph with numbered states and events."""

    states: tuple           # state labels (hashable)
    initial: int
    edges: tuple            # (source, event index, target)

    @cached_property
    def incoming(self) -> tuple:
        inc = [[] for _ in self.states]
        for k, (s, e, t) in enumerate(self.edges):
            inc[t].append(k)
        return tuple(tuple(x) for x in inc)

    @cached_property
    def outgoing(self) -> tuple:
        out = [[] for _ in self.states]
        for k, (s, e, t) in enumerate(self.edges):
            out[s].append(k)
        return tuple(tuple(x) for x in out)

    @cached_property
    def acyclic(self) -> bool:
        """True iff the graph has no cycle (then reachability needs no ranking)."""
        return len(self.topological) == len(self.states)

    @cached_property
    def topological(self) -> tuple:
        """The states in a topological order (Kahn); fewer than all if there is a cycle."""
        indeg = [0] * len(self.states)
        for _, _, t in self.edges:
            indeg[t] += 1
        queue = deque(i for i, d in enumerate(indeg) if d == 0)
        order = []
        while queue:
            s = queue.popleft()
            order.append(s)
            for k in self.outgoing[s]:
                t = self.edges[k][2]
                indeg[t] -= 1
                if indeg[t] == 0:
                    queue.append(t)
        return tuple(order)


class Clock:
    """A deadline checked every ``every`` ticks: past it, :class:`synth.errors.Timeout`.

    Model building calls :meth:`tick` in its loops, so that a time limit is
    honoured while a large model is built, not only while it is solved.

    >>> Clock(NO_DEADLINE, "building").tick()         # no deadline: never raises
    >>> import time
    >>> Clock(Deadline(time.monotonic() - 1), "building", every=1).tick()
    Traceback (most recent call last):
    ...
    synth.errors.Timeout: time limit reached while building
    """

    __slots__ = ("deadline", "phase", "every", "n", "limited")

    def __init__(self, deadline: Deadline | None, phase: str, every: int = 4096):
        self.deadline, self.phase, self.every, self.n = Deadline.of(deadline), phase, every, 0
        self.limited = self.deadline.limited    # read once: tick runs once per clause built

    def tick(self) -> None:
        if not self.limited:
            return
        self.n += 1
        if self.n % self.every == 0:
            self.deadline.check(self.phase)

    def ticks(self, k: int) -> None:
        """``k`` ticks at once (a check if they pass a multiple of ``every``).

        >>> import time
        >>> c = Clock(Deadline(time.monotonic() - 1), "building", every=10)
        >>> c.ticks(9)
        >>> c.ticks(1)
        Traceback (most recent call last):
        ...
        synth.errors.Timeout: time limit reached while building
        """
        if not self.limited:
            return
        before, self.n = self.n, self.n + k
        if before // self.every != self.n // self.every:
            self.deadline.check(self.phase)

    def check(self) -> None:
        """Raise now if the deadline has passed."""
        self.deadline.check(self.phase)


def _explore(start, successors, clock: Clock | None = None) -> tuple[StateGraph, list]:
    """Breadth-first reachable part: ``successors(state)`` yields (event, state|None)."""
    index = {start: 0}
    states = [start]
    edges = []
    misses = []
    queue = deque([start])
    while queue:
        if clock is not None:
            clock.tick()
        s = queue.popleft()
        for e, t in successors(s):
            if t is None:
                misses.append((index[s], e))
                continue
            if t not in index:
                index[t] = len(states)
                states.append(t)
                queue.append(t)
            edges.append((index[s], e, index[t]))
    return StateGraph(tuple(states), 0, tuple(edges)), misses


@dataclass(frozen=True)
class PlanObserver:
    """The plan part of the perfect observer's knowledge (MODEL §4.1).

    State ``q`` is a set of J-state indices: those that the executions of
    L(P) ∩ L(W) with one disclosed stream reach; state 0 is {J's start}.
    ``delta[q, x]`` is the state after image index ``x`` (absent: no
    execution of L(P) ∩ L(W) continues the stream with x).  ``world[q]`` is
    the set of world vertices of q, ``escapes[q]`` maps an image index to the
    world vertices that one escape (a W event P does not take) with that image
    leads to from q.
    """

    states: tuple            # frozensets of joint-state indices
    delta: dict              # (q, image index) -> q'
    world: tuple             # q -> frozenset of world vertices
    escapes: tuple           # q -> {image index: frozenset of world vertices}
    stream: tuple            # q -> a shortest stream (image indices) reaching q

    def images(self, q: int) -> tuple:
        """The image indices x with delta[q, x] defined, sorted."""
        return tuple(sorted(x for (p, x) in self.delta if p == q))


@dataclass(frozen=True)
class StreamClasses:
    """D-independent classes of disclosed streams: (B, q) states (see module docstring).

    ``states[c] = (B, q)``: B the world vertices some execution of L(W) with
    the stream reaches, q the plan observer's state (``None`` when no
    execution of L(P) ∩ L(W) has the stream).  ``delta[c, x]`` the class
    after image index x; ``stream[c]`` a shortest stream (image indices).
    """

    states: tuple
    delta: dict
    stream: tuple


@dataclass(frozen=True, eq=False)
class Instance:
    """Everything fixed about a synthesis problem (see the module docstring)."""

    problem: Problem
    events: tuple            # event names, sorted; index = event number
    is_action: tuple         # per event
    initial_act: bool        # type of W's (and so D's) initial vertex
    w0: object
    joint: StateGraph        # states (frozenset of plan vertices, world vertex)
    escapes: tuple           # (joint state, event) pairs leaving L(P)
    model: StateGraph | None  # states (world vertex, observer state B)
    model_escapes: frozenset  # M states reached first by an execution outside L(P)
    model_plan: frozenset     # M states reached by L(P) ∩ L(W)
    checked: frozenset | None  # observer states B checked (scope executed); None: all
    green: frozenset
    observer: Observer
    arrays: object = None    # W's steps on its arrays (instance_arrays.WorldIndex), or None

    @property
    def world(self) -> PGraph:
        return self.problem.world

    @property
    def perfect(self) -> bool:
        """Whether the observer is the perfect one (no ``model``: the knowledge game and
        the exact or refined bounded models instead, MODEL §4.1)."""
        return self.observer.perfect

    def event_index(self, e: str) -> int:
        return self._event_index[e]

    @cached_property
    def _event_index(self) -> dict:
        return {e: i for i, e in enumerate(self.events)}

    # -- images -----------------------------------------------------------
    @cached_property
    def images(self) -> tuple:
        """The disclosed images h(e) of W's events, sorted; index = image number."""
        return tuple(sorted({self.problem.h(e) for e in self.events}))

    @cached_property
    def observation_images(self) -> frozenset:
        """The images h(o) of W's observations that no action of W shares."""
        W, h = self.problem.world, self.problem.h
        return frozenset(map(h, W.observations)) - frozenset(map(h, W.actions))

    @cached_property
    def image_of(self) -> tuple:
        """Image number of each event number."""
        index = {x: i for i, x in enumerate(self.images)}
        return tuple(index[self.problem.h(e)] for e in self.events)

    @cached_property
    def world_steps(self) -> dict:
        """w → ((event, image, w'), ...): W's transitions, events in index order."""
        if self.arrays is not None:
            return self.arrays.steps
        W, img = self.world, self.image_of
        idx = self._event_index
        return {w: tuple(sorted((idx[e], img[idx[e]], W.succ(w, e)[0]) for e in W.labels_at(w)))
                for w in W.vertices}

    @cached_property
    def world_posts(self) -> dict:
        """w → {image: (w', ...)}: the world vertices one event with that image leads to."""
        if self.arrays is not None:
            return self.arrays.posts
        out = {}
        for w, steps in self.world_steps.items():
            row: dict = {}
            for _, x, w2 in steps:
                row.setdefault(x, []).append(w2)
            out[w] = {x: tuple(ts) for x, ts in row.items()}
        return out

    @cached_property
    def world_graph(self) -> StateGraph:
        """W itself (its reachable part) as a StateGraph, breadth first."""
        if self.arrays is not None:
            from synth.encodings.instance_arrays import explore_world   # numpy: see build_instance
            states, edges = explore_world(self.arrays, Clock(NO_DEADLINE, ""))
            return StateGraph(states, 0, edges)
        steps = self.world_steps
        return _explore(self.w0, lambda w: ((e, w2) for e, _, w2 in steps[w]))[0]

    @cached_property
    def spine(self) -> tuple:
        """One long execution of L(P) ∩ L(W), as event indices: a longest path of J
        from its initial state when J is acyclic, else a shortest path to a state
        that a breadth-first search reaches last (ties: the first edge in J's order).
        Every D that covers P runs along it, which numbers D's vertices (``sat.md``,
        family 3, *Spine numbering*)."""
        J = self.joint
        step: dict = {}                         # state -> (event, next state) on the path
        if J.acyclic:
            longest: dict = {}
            for j in reversed(J.topological):
                longest[j] = 0
                for k in J.outgoing[j]:
                    _, e, j2 = J.edges[k]
                    if longest[j2] + 1 > longest[j]:
                        longest[j], step[j] = longest[j2] + 1, (e, j2)
        else:
            parent: dict = {J.initial: None}
            queue, last = deque([J.initial]), J.initial
            while queue:
                last = queue.popleft()
                for k in J.outgoing[last]:
                    _, e, j2 = J.edges[k]
                    if j2 not in parent:
                        parent[j2] = (last, e)
                        queue.append(j2)
            while parent[last] is not None:
                j, e = parent[last]
                step[j] = (e, last)
                last = j
        word, j = [], J.initial
        while j in step:
            e, j = step[j]
            word.append(e)
        return tuple(word)

    # -- what several encodings read --------------------------------------
    @cached_property
    def estimate_groups(self) -> tuple:
        """((B, ((m, w), ...)), ...): the M states of each checked observer state B ≠ ∅.

        The estimate of B is { w : (w, B) is reached }; scope ``executed``
        keeps only the B that L(P) ∩ L(W) reaches (MODEL §3).
        """
        if self.perfect:
            return ()
        by_b: dict = {}
        for m, (w, B) in enumerate(self.model.states):
            if B and (self.checked is None or B in self.checked):
                by_b.setdefault(B, []).append((m, w))
        return tuple((B, tuple(ms)) for B, ms in by_b.items())

    def off_green(self, g: StateGraph) -> tuple:
        """The states of ``g`` (M, or W's own graph) whose world vertex is not green."""
        if g is self.model:
            return tuple(s for s, (w, _) in enumerate(g.states) if w not in self.green)
        return tuple(s for s, w in enumerate(g.states) if w not in self.green)

    def stream_step(self, pairs, x: int) -> dict:
        """{(w', d'): [(w, d, e), ...]} for one image: the W steps with image ``x``.

        ``pairs`` are (w, d) pairs; every (w, e, w') with h(e) = x is listed
        for every D vertex d' (the encodings guard it with their edge
        literal for d –e→ d').  Used by the stream layers of the perfect
        observer (CEGAR and knowledge slots).
        """
        out: dict = {}
        posts = self.world_steps
        for w, d in pairs:
            for e, xe, w2 in posts[w]:
                if xe == x:
                    out.setdefault(w2, []).append((w, d, e))
        return out

    @cached_property
    def plan_observer(self) -> PlanObserver:
        J, img, steps = self.joint, self.image_of, self.world_steps
        if not J.states:                      # no plan: the observer knows no plan part
            return PlanObserver((), {}, (), (), ())
        escape_events: dict = {}
        for j, e in self.escapes:
            escape_events.setdefault(j, set()).add(e)
        start = frozenset([J.initial])
        index = {start: 0}
        states, stream = [start], [()]
        delta: dict = {}
        queue = deque([start])
        while queue:
            q = queue.popleft()
            qi = index[q]
            nxt: dict = {}
            for j in q:
                for k in J.outgoing[j]:
                    _, e, j2 = J.edges[k]
                    nxt.setdefault(img[e], set()).add(j2)
            for x in sorted(nxt):
                q2 = frozenset(nxt[x])
                if q2 not in index:
                    index[q2] = len(states)
                    states.append(q2)
                    stream.append(stream[qi] + (x,))
                    queue.append(q2)
                delta[qi, x] = index[q2]
        world = tuple(frozenset(J.states[j][1] for j in q) for q in states)
        escapes = []
        for q in states:
            row: dict = {}
            for j in q:
                w = J.states[j][1]
                for e, x, w2 in steps[w]:
                    if e in escape_events.get(j, ()):
                        row.setdefault(x, set()).add(w2)
            escapes.append({x: frozenset(ws) for x, ws in row.items()})
        return PlanObserver(tuple(states), delta, world, tuple(escapes), tuple(stream))

    @cached_property
    def stream_classes(self) -> StreamClasses:
        po, posts = self.plan_observer, self.world_posts
        start = (frozenset([self.w0]), 0 if po.states else None)
        index = {start: 0}
        states, stream = [start], [()]
        delta: dict = {}
        queue = deque([start])
        while queue:
            c = queue.popleft()
            ci = index[c]
            B, q = c
            nxt: dict = {}
            for w in B:
                for x, ws in posts[w].items():
                    nxt.setdefault(x, set()).update(ws)
            for x in sorted(nxt):
                q2 = po.delta.get((q, x)) if q is not None else None
                c2 = (frozenset(nxt[x]), q2)
                if c2 not in index:
                    index[c2] = len(states)
                    states.append(c2)
                    stream.append(stream[ci] + (x,))
                    queue.append(c2)
                delta[ci, x] = index[c2]
        return StreamClasses(tuple(states), delta, tuple(stream))


def reached_pairs(g: StateGraph, delta) -> set:
    """The pairs (state, D vertex) reached in g ⊗ D; ``delta[(d, e)]`` is D's successor."""
    seen = {(g.initial, 0)}
    queue = deque(seen)
    while queue:
        s, d = queue.popleft()
        for k in g.outgoing[s]:
            _, e, t = g.edges[k]
            d2 = delta.get((d, e))
            if d2 is not None and (t, d2) not in seen:
                seen.add((t, d2))
                queue.append((t, d2))
    return seen


def pair_graph(inst: "Instance"):
    """Where find-pair's plans inside D are reached (MODEL §4.3): M for an explicit or
    ``world`` observer, else W; with, per state, whether it is a goal and an ``act`` state."""
    g = inst.world_graph if inst.perfect else inst.model
    world_of = (lambda st: st) if inst.perfect else (lambda st: st[0])
    goal = inst.problem.goal
    return g, [world_of(st) in goal for st in g.states], \
        [inst.world.types[world_of(st)] == "act" for st in g.states]


def to_pgraph(inst: "Instance", D: dict) -> PGraph:
    """The p-graph of a decoded D (``BoundedModel.decode``: ``{"n", "act", "delta"}``),
    its vertices named ``d0``, ``d1``, … (``d0`` initial) and its events ``inst``'s."""
    names = [f"d{i}" for i in range(D["n"])]
    types = {names[i]: (ACT if D["act"][i] else OBS) for i in range(D["n"])}
    edges = [(names[d], names[d2], inst.events[e]) for (d, e), d2 in sorted(D["delta"].items())]
    return PGraph.build(types, [names[0]], edges)


def used_transitions(g: StateGraph, delta) -> list:
    """The (d, e) pairs that g ⊗ D uses: D vertex d reached with a state that has an e-edge.

    Two D that agree on these (the same successor, or none) have the same
    joint executions with g: a cut that asks some of them to differ
    excludes exactly the D with this language inside g (``block``).

    W: w0 –e0→ w1 –e1→ w0; D: d0 –e0→ d1, or nothing.

    >>> g = StateGraph(states=("w0", "w1"), initial=0, edges=((0, 0, 1), (1, 1, 0)))
    >>> used_transitions(g, {(0, 0): 1}), used_transitions(g, {})
    ([(0, 0), (1, 1)], [(0, 0)])
    """
    used = set()
    for s, d in reached_pairs(g, delta):
        for k in g.outgoing[s]:
            used.add((d, g.edges[k][1]))
    return sorted(used)


def realise_reached_set(inst: Instance, R) -> PGraph:
    """The p-graph D_R: the sub-graph of M on the reached set ``R`` (MODEL §4).

    Vertex ids are the M states (w, B) of ``R``; each is typed like its world
    vertex w, the start is M's initial state, and the edges are M's edges
    with both ends in ``R``.  Shared by the reached-set encodings of every
    back end (``SatReachedSets``, ``CpSatReachedSets``, ``IlpReachedSets``).
    """
    g, W = inst.model, inst.world
    types = {g.states[m]: W.types[g.states[m][0]] for m in sorted(R)}
    edges = [(g.states[s], g.states[t], inst.events[e]) for s, e, t in g.edges
             if s in R and t in R]
    return PGraph.build(types, [g.states[g.initial]], edges)


def reached_within(g: StateGraph, R) -> set:
    """The states of ``R`` reached from g's start through states of ``R`` only."""
    seen = {g.initial} if g.initial in R else set()
    stack = list(seen)
    while stack:
        s = stack.pop()
        for k in g.outgoing[s]:
            t = g.edges[k][2]
            if t in R and t not in seen:
                seen.add(t)
                stack.append(t)
    return seen


def _world_succ(W: PGraph, w, e):
    ts = W.succ(w, e)
    return ts[0] if ts else None


def plan_in_model(P: PGraph, events: tuple, moves, clock: Clock) -> tuple[set, set]:
    """SDE(P) ⊗ M: the M states that L(P) ∩ L(W) reaches, and those where it is left first.

    ``moves(m)`` lists the (event, target) pairs of M's state m.
    """
    model_plan: set = set()
    model_escapes: set = set()
    start = (frozenset(P.initial), 0)
    seen = {start}
    queue = deque(seen)
    after: dict = {}
    while queue:
        clock.tick()
        ps, m = queue.popleft()
        model_plan.add(m)
        for e, m2 in moves(m):
            ps2 = after.get((ps, e))
            if ps2 is None:
                ps2 = after[ps, e] = frozenset(q for p in ps for q in P.succ(p, events[e]))
            if not ps2:
                model_escapes.add(m2)
                continue
            if (ps2, m2) not in seen:
                seen.add((ps2, m2))
                queue.append((ps2, m2))
    return model_plan, model_escapes


def _reference_model(problem: Problem, events: tuple, w0, clock: Clock) -> StateGraph:
    """M = W ⊗ h⁻¹⟨SDE(I)⟩'s reachable part, on W's dicts (equal beliefs made one object,
    so that comparing states compares no sets)."""
    W, observer = problem.world, problem.observer
    eidx = {e: i for i, e in enumerate(events)}
    inv: dict = {}
    for e in events:
        inv.setdefault(problem.h(e), []).append(e)
    memo: dict = {}
    canonical: dict = {}

    def b_next(B, e):
        key = (B, problem.h(e))
        out = memo.get(key)
        if out is None:
            out = observer.step(W, B, key[1], inv)
            out = memo[key] = canonical.setdefault(out, out)
        return out

    def model_succ(state):
        w, B = state
        for e in sorted(W.labels_at(w)):
            yield eidx[e], (_world_succ(W, w, e), b_next(B, e) if B else frozenset())

    return _explore((w0, observer.initial(W)), model_succ, clock)[0]


def build_instance(problem: Problem, deadline: Deadline = NO_DEADLINE) -> Instance:
    """Compute J, M, the escapes and the closure's green set for ``problem``.

    Past ``deadline`` (a :class:`~synth.deadline.Deadline`) it raises
    :class:`synth.errors.Timeout`.  An array-backed W (a large world read from
    a file) is explored on its arrays (:mod:`synth.encodings.instance_arrays`),
    with the same results.
    """
    clock = Clock(deadline, "building the instance (the joint graph and the observer's model)")
    W = problem.world
    # Without a plan (find-pair searches one, MODEL §4.3) the joint graph is empty:
    # no execution is the plan's, and nothing is an escape.
    P = problem.plan
    events = tuple(sorted(W.events))
    (w0,) = tuple(W.initial)
    X = None
    if getattr(W, "arrays", None) is not None:
        # deferred: numpy (about 0.1 s of start-up) is loaded only for an array-backed graph
        from synth.encodings.instance_arrays import explore_model, model_moves, world_index
        images = tuple(sorted({problem.h(e) for e in events}))
        image_number = {x: i for i, x in enumerate(images)}
        X = world_index(W, events, images, tuple(image_number[problem.h(e)] for e in events))
    if X is not None:
        steps = X.steps

        def world_moves(w):
            return ((e, w2) for e, _, w2 in steps[w])
    else:
        eidx = {e: i for i, e in enumerate(events)}

        def world_moves(w):
            return ((eidx[e], _world_succ(W, w, e)) for e in sorted(W.labels_at(w)))

    def joint_succ(state):
        ps, w = state
        for e, w2 in world_moves(w):
            ps2 = frozenset(q for p in ps for q in P.succ(p, events[e]))
            yield e, ((ps2, w2) if ps2 else None)

    if P is None:
        joint, escapes = StateGraph((), 0, ()), []
    else:
        joint, escapes = _explore((frozenset(P.initial), w0), joint_succ, clock)

    observer = problem.observer
    model = None
    model_escapes: set = set()
    model_plan: set = set()
    checked = None
    if not observer.perfect:
        if X is not None:
            inv: dict = {}
            for e in events:
                inv.setdefault(problem.h(e), []).append(e)
            states, edges = explore_model(X, W, observer, inv, clock)
            model = StateGraph(states, 0, edges)
            moves = model_moves(edges, len(states))
        else:
            model = _reference_model(problem, events, w0, clock)

            def moves(m):
                return ((model.edges[k][1], model.edges[k][2]) for k in model.outgoing[m])
        if P is not None:
            model_plan, model_escapes = plan_in_model(P, events, moves, clock)
        if problem.scope == EXECUTED:
            checked = frozenset(model.states[m][1] for m in model_plan) - {frozenset()}

    clock.check()
    c = closure(W, problem.goal, problem.solution)
    clock.check()
    return Instance(problem, events, tuple(e in W.actions for e in events),
                    W.types[w0] == ACT, w0, joint, tuple(escapes), model,
                    frozenset(model_escapes), frozenset(model_plan), checked,
                    frozenset(c.green), observer, X)
