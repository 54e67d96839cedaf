"""The ``sat`` encoding's lazy cuts after each model: the loop formulas that make
reachability exact (ASSAT, Lin & Zhao 2004; ``encodings/sat.md``, *Exactness of
reachability*) and the cycle cuts of the find-pair families 13 and 14.

:class:`LoopCuts` is a mixin of :class:`synth.encodings.sat.SatEncoding`: its
:meth:`LoopCuts.cut_unfounded` reads the encoding's ``cnf``, ``N``, ``inst``,
the literals ``delta``, ``r`` and ``_par``, ``_pair_graph`` (of
:class:`synth.encodings.bounded.BoundedEncoding`), and what the families set
(``exact``, ``_claimed``, ``_pair_cuts``, ``_world``, ``_green``, ``_pol``, the
last model ``_val``).  :func:`find_cycle` also serves
:class:`synth.encodings.sat.SatReachedSets`.

Classes
-------
LoopCuts

Functions
---------
find_cycle
"""

from __future__ import annotations

from synth.encodings.cyclic import backward_closure
from synth.encodings.instance import reached_pairs
from synth.model.problem import STRONG_CYCLIC

__all__ = ["LoopCuts", "find_cycle"]


class LoopCuts:
    """The lazy cuts of :class:`synth.encodings.sat.SatEncoding`: :meth:`cut_unfounded`."""

    def cut_unfounded(self, D: dict) -> int:
        """Add loop formulas for reached pairs the model claims but D does not reach.

        Returns the number of unfounded pairs found (0: the model's exact
        reachability is the real one).  For find-pair, also the lazy cycle
        cuts of families 13 and 14.
        """
        total = self._loop_cuts(D)
        if total:
            return total
        cuts = self._pair_cuts
        cyclic = self.inst.problem.solution == STRONG_CYCLIC
        if cuts == "policy" and cyclic:     # strong-cyclic: synth.encodings.cyclic
            return self._cut_unreaching(D) or (self._S is not None
                                               and self.cut_unfounded_plan(D))
        if cuts == "policy":
            return self._cut_policy_cycle(D)
        if cuts == "cycles" and cyclic:
            return self.cut_reached_unreaching(D)
        if cuts == "cycles":
            return self._cut_reached_cycle(D)
        return 0

    def _green_steps(self, D: dict):
        """(green pairs, succ): a green non-goal pair's chosen steps (event, pair) into green."""
        g, goal, act = self._pair_graph()
        val, delta = self._val, D["delta"]
        green = {(s, d) for s in range(len(g.states)) for d in range(D["n"])
                 if self._green(s, d) in val}

        def succ(node):
            s, d = node
            if goal[s]:
                return []
            out = []
            for _, e, t in (g.edges[k] for k in g.outgoing[s]):
                if act[s] and self._pol(s, d, e) not in val:
                    continue
                d2 = delta.get((d, e))
                if d2 is not None and (t, d2) in green:
                    out.append((e, (t, d2)))
            return out
        return green, succ

    def _cut_policy_cycle(self, D: dict) -> int:
        """Family 13: a cycle of the policy among green pairs (a plan that never ends)."""
        g, goal, act = self._pair_graph()
        green, succ = self._green_steps(D)
        cycle = find_cycle(green, succ)
        if cycle is None:
            return 0
        clause = []
        for (s, d), e, (t, d2) in cycle:
            clause += [-self._green(s, d), -self.delta(d, e, d2)]
            if act[s]:
                clause.append(-self._pol(s, d, e))
        self.cnf.add(clause)
        return 1

    def _cut_unreaching(self, D: dict) -> int:
        """Family 13 for strong-cyclic plans (MODEL §2.1): green pairs that reach no goal.

        Green then means the strong-cyclic closure of W ⊗ D: cycles are
        allowed, but from every green pair a goal pair must be reachable
        along chosen edges among green pairs.  C, the green pairs that
        reach none, gets a loop formula: a pair of C is green only if some
        green pair of C has a chosen edge to a green pair outside C (the
        least fixpoint of reachability, cut lazily as for reached pairs).
        """
        g, goal, act = self._pair_graph()
        green, succ = self._green_steps(D)
        good = backward_closure(green, {(s, d) for s, d in green if goal[s]},
                                lambda node: [t for _, t in succ(node)])
        C = green - good
        if not C:
            return 0
        cnf = self.cnf
        support = []
        for s, d in sorted(C):
            for _, e, t in (g.edges[k] for k in g.outgoing[s]):
                for d2 in range(self.N):
                    if (t, d2) in C:
                        continue
                    via = [self._green(s, d), self.delta(d, e, d2), self._green(t, d2)]
                    if act[s]:
                        via.append(self._pol(s, d, e))
                    support.append(cnf.and_(via))
        for s, d in sorted(C):
            cnf.add([-self._green(s, d)] + support)
        return len(C)

    def _cut_reached_cycle(self, D: dict) -> int:
        """Family 14: a cycle of W ⊗ D that D reaches (a plan that never ends)."""
        g = self._world if self.inst.perfect else self.inst.model
        delta = D["delta"]
        reached = reached_pairs(g, delta)

        def succ(node):
            s, d = node
            out = []
            for _, e, t in (g.edges[k] for k in g.outgoing[s]):
                d2 = delta.get((d, e))
                if d2 is not None:
                    out.append((e, (t, d2)))
            return out

        cycle = find_cycle(reached, succ, roots=[(g.initial, 0)])
        if cycle is None:
            return 0
        self.cnf.add([l for (s, d), e, (t, d2) in cycle
                      for l in (-self.r("x", s, d), -self.delta(d, e, d2))])
        return 1

    def _loop_cuts(self, D: dict) -> int:
        total = 0
        for tag, g in self.exact:
            unfounded = self._claimed[tag] - reached_pairs(g, D["delta"])
            if not unfounded:
                continue
            total += len(unfounded)
            external = []
            for (t, d2) in unfounded:
                for k in g.incoming[t]:
                    s = g.edges[k][0]
                    for d in range(self.N):
                        if (s, d) not in unfounded:
                            external.append(self._par(tag, k, d, d2))
            for (t, d2) in unfounded:
                self.cnf.add([-self.r(tag, t, d2)] + external)
        return total


def find_cycle(nodes, succ, roots=None):
    """A cycle [(node, event, next node), ...] of the graph ``succ`` reachable from
    ``roots`` (default: every node), or None.  Iterative depth-first search."""
    colour: dict = {}
    for root in (sorted(nodes, key=str) if roots is None else roots):
        if root in colour:
            continue
        stack = [(root, iter(succ(root)))]
        path = [root]
        via: list = []
        colour[root] = 1
        while stack:
            node, it = stack[-1]
            step = next(it, None)
            if step is None:
                colour[node] = 2
                stack.pop()
                path.pop()
                if via:
                    via.pop()
                continue
            e, nxt = step
            if colour.get(nxt) == 1:
                i = path.index(nxt)
                edges = list(zip(path[i:], via[i:] + [e], path[i + 1:] + [nxt]))
                return edges
            if nxt not in colour:
                colour[nxt] = 1
                path.append(nxt)
                via.append(e)
                stack.append((nxt, iter(succ(nxt))))
    return None
