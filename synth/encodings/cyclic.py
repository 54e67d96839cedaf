"""find-pair's plans for strong-cyclic problems (MODEL §2.1, §4.3): the lazy cuts of ``sat``
and the distance ranks of ``cpsat``.

For strong plans the families of find-pair (``encodings/pair.md``: 13, a plan
inside D, and 14, D a plan itself) forbid cycles: lazily in ``sat`` (a policy
cycle among green pairs, a cycle of the reached part), by acyclic integer
ranks in ``cpsat``.  Strong-cyclic plans may cycle; what they need instead
is that every joint state reaches a goal-terminal one along the plan's
edges, with no dead end outside the goal.  The anchor is FOND-SAT (Geffner
and Geffner, "Compact policies for fully observable non-deterministic
planning as SAT", ICAPS 2018): reachability of the goal, not an acyclic
rank.  Here:

- ``sat``, family 13: the green pairs must reach a goal pair along chosen
  edges (the cut of :meth:`synth.encodings.sat_loops.LoopCuts.cut_unfounded`
  that ``find-divulged --decoy`` uses), and S, the pairs the plan reaches
  from the start, is exact: with cycles allowed a set of S pairs could
  support itself, so an unfounded set gets a loop formula (ASSAT, Lin and
  Zhao 2004) — :meth:`CyclicCuts.cut_unfounded_plan`;
- ``sat``, family 14: a reached pair from which no goal-terminal pair is
  reachable is cut by the closed set F it reaches — "if c is reached, some
  transition leaves F or some goal pair of F ends D" holds for every D that
  solves, and fails for this one (:meth:`CyclicCuts.cut_reached_unreaching`);
- ``sat``, the any-size reached-set model: the same two cuts on the states
  of M (:class:`CyclicReachedCuts`);
- ``cpsat``: ranks as distances, :func:`rank_plan_support` (S founded on a
  pair of smaller rank) and :func:`rank_distance_to_terminal` (every reached
  pair but a goal-terminal one has a successor of smaller rank).

Every cut is satisfied by every D (or R) that has a strong-cyclic solution
of the kind the family asks for, and violated by the model it is made from,
so the lazy loop ends and loses no answer.
"""

from __future__ import annotations

from collections import deque

__all__ = ["CyclicCuts", "CyclicReachedCuts", "rank_plan_support", "rank_distance_to_terminal",
           "backward_closure", "forward_closure"]


def backward_closure(nodes, good, succ) -> set:
    """The nodes of ``nodes`` from which ``succ`` reaches a node of ``good``."""
    pred: dict = {}
    for node in nodes:
        for nxt in succ(node):
            pred.setdefault(nxt, []).append(node)
    seen = set(good)
    queue = deque(seen)
    while queue:
        for u in pred.get(queue.popleft(), ()):
            if u not in seen:
                seen.add(u)
                queue.append(u)
    return seen


def forward_closure(start, succ) -> set:
    """The nodes ``succ`` reaches from ``start`` (``start`` included)."""
    seen = {start}
    queue = deque(seen)
    while queue:
        for nxt in succ(queue.popleft()):
            if nxt not in seen:
                seen.add(nxt)
                queue.append(nxt)
    return seen


class CyclicCuts:
    """The strong-cyclic cuts of :class:`synth.encodings.sat.SatEncoding` (a mixin).

    It reads the encoding's ``cnf``, ``N``, ``inst``, ``delta``, ``r``, ``_pair_graph``,
    what families 13 and 14 set (``_green``, ``_pol``, ``_S``, ``_terminal``) and the
    last model ``_val``.
    """

    def _plan_steps(self, D: dict, node):
        """The plan's steps (edge index, next pair) from a pair of family 13."""
        g, goal, act = self._pair_graph()
        s, d = node
        if goal[s]:
            return []
        out = []
        for k in g.outgoing[s]:
            _, e, t = g.edges[k]
            if act[s] and self._pol(s, d, e) not in self._val:
                continue
            d2 = D["delta"].get((d, e))
            if d2 is not None:
                out.append((k, (t, d2)))
        return out

    def cut_unfounded_plan(self, D: dict) -> int:
        """Family 13: S pairs the model claims that the plan does not reach from the start
        get a loop formula (an S pair of the set U needs a support from outside U)."""
        g, goal, _ = self._pair_graph()
        claimed = {(s, d) for s in range(len(g.states)) for d in range(self.N)
                   if self._S(s, d) in self._val}
        real = forward_closure((g.initial, 0),
                               lambda node: [t for _, t in self._plan_steps(D, node)])
        U = claimed - real
        if not U:
            return 0
        external = []
        for t, d2 in sorted(U):
            for k in g.incoming[t]:
                s = g.edges[k][0]
                if goal[s]:         # the plan stops at goals: no support from there
                    continue
                external += [self.cnf.var("S/par", k, d, d2) for d in range(self.N)
                             if (s, d) not in U]
        for t, d2 in sorted(U):
            self.cnf.add([-self._S(t, d2)] + external)
        return len(U)

    def cut_reached_unreaching(self, D: dict) -> int:
        """Family 14: a reached pair c from which no goal-terminal pair is reachable.

        F, the pairs c reaches, is closed in this D and holds no goal pair whose D
        vertex is terminal.  The cut: c unreached, or D has a transition from a pair
        of F to a pair outside it, or some goal pair of F has a terminal D vertex.
        """
        from synth.encodings.instance import reached_pairs
        g, goal, _ = self._pair_graph()
        delta = D["delta"]
        reached = reached_pairs(g, delta)
        ends = {d for d in range(D["n"]) if not any(d == d0 for d0, _ in delta)}

        def succ(node):
            s, d = node
            return [(t, delta[d, e]) for _, e, t in (g.edges[k] for k in g.outgoing[s])
                    if (d, e) in delta]
        good = backward_closure(reached, {(s, d) for s, d in reached if goal[s] and d in ends},
                                succ)
        stuck = sorted(reached - good)
        if not stuck:
            return 0
        c = stuck[0]
        F = forward_closure(c, succ)
        clause = [-self.r("x", *c)]
        for s, d in sorted(F):
            if goal[s]:
                clause.append(self._terminal[d])
            for _, e, t in (g.edges[k] for k in g.outgoing[s]):
                clause += [self.delta(d, e, d2) for d2 in range(self.N) if (t, d2) not in F]
        self.cnf.add(clause)
        return 1


class CyclicReachedCuts:
    """The strong-cyclic cuts of :class:`synth.encodings.sat.SatReachedSets` (a mixin):
    it reads ``g``, ``cnf``, the find-pair literals ``_green``, ``_pol``, ``_S``, the
    state kinds ``_goal``, ``_act`` and the last model ``_val``."""

    def cut_cyclic_pair(self) -> bool:
        """After a model whose R is founded: green states that reach no green goal state
        along chosen edges get a loop formula, then S states the policy plan does not
        reach from the start.  True if a cut was added."""
        return _cut_reached_sets(self)


def _cut_reached_sets(rs) -> bool:
    """:meth:`CyclicReachedCuts.cut_cyclic_pair`."""
    g, val, cnf = rs.g, rs._val, rs.cnf
    green, pol, S, goal, act = rs._green, rs._pol, rs._S, rs._goal, rs._act

    def chosen(m):
        if goal[m]:
            return []
        return [(k, t) for k in g.outgoing[m] for _, e, t in (g.edges[k],)
                if not act[m] or pol(m, e) in val]
    greens = {m for m in range(len(g.states)) if green(m) in val}
    good = backward_closure(greens, {m for m in greens if goal[m]},
                            lambda m: [t for _, t in chosen(m) if t in greens])
    C = greens - good
    if C:
        support = []
        for m in sorted(C):
            for k in g.outgoing[m]:
                _, e, t = g.edges[k]
                if t not in C:
                    support.append(cnf.and_([green(m), green(t)] + ([pol(m, e)] if act[m]
                                                                      else [])))
        for m in sorted(C):
            cnf.add([-green(m)] + support)
        return True
    claimed = {m for m in range(len(g.states)) if S(m) in val}
    U = claimed - forward_closure(g.initial, lambda m: [t for _, t in chosen(m)])
    if not U:
        return False
    external = [cnf.var("S/par", k) for t in sorted(U) for k in g.incoming[t]
                if g.edges[k][0] not in U and not goal[g.edges[k][0]]]
    for t in sorted(U):
        cnf.add([-S(t)] + external)
    return True


def rank_plan_support(m, rank: dict, via: list, source, target) -> object:
    """cpsat, family 13: a literal for the support ``via`` (literals) of the S pair
    ``target`` from ``source`` that holds only when ``source`` has the smaller plan rank
    (``rank``: pair → integer variable), so S is founded on the start although the plan
    may cycle."""
    p = m.new_bool_var("")
    m.add_bool_and(via).only_enforce_if(p)
    m.add(rank[source] < rank[target]).only_enforce_if(p)
    return p


def rank_distance_to_terminal(m, lits, rank: dict, pair, x, steps: list, ends) -> None:
    """cpsat, family 14: the reached pair ``pair`` (literal ``x``) has a step of ``steps``
    ((next pair, transition literal)) to a pair of smaller ``rank`` unless ``ends`` (a
    literal, or False: the pair is a goal pair and D's vertex is terminal), so following
    such steps from every reached pair reaches a goal-terminal pair.  ``lits``: the
    model's :class:`synth.encodings.cpsat.Lits`."""
    near = []
    for nxt, b in steps:
        step = m.new_bool_var("")
        m.add_implication(step, b)
        m.add(rank[nxt] < rank[pair]).only_enforce_if(step)
        near.append(step)
    lits.clause([lits.neg(x), ends] + near)
