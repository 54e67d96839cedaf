"""The ``cpsat`` encoding's find-pair and decoy families: plans inside D, and D a plan
itself (sections 13 and 14 of ``encodings/cpsat.md``; MODEL §4.2, §4.3).

:class:`PlanFamilies` is a mixin of :class:`synth.encodings.cpsat.CpSatEncoding`: its
methods read the encoding's ``model``, ``N``, ``E``, ``inst``, ``g`` (the
:class:`synth.encodings.cpsat_lits.Lits`), the successor booleans ``b`` and
``has``, ``pair`` and ``strict_inside``, and :class:`synth.encodings.bounded.BoundedEncoding`'s
``_pair_graph``; they set ``green``, ``pol`` and the plan-inside literals.

Classes
-------
PlanFamilies
"""

from __future__ import annotations

from synth.inference.decoy import is_bottom
from synth.encodings.cyclic import rank_distance_to_terminal, rank_plan_support
from synth.model.problem import STRONG_CYCLIC

__all__ = ["PlanFamilies"]


class PlanFamilies:
    """Sections 13 and 14 of :class:`synth.encodings.cpsat.CpSatEncoding`:
    :meth:`green_policy`, :meth:`plan_inside`, :meth:`solves_itself`."""

    def green_policy(self):
        """green[s, d] with an integer rank: the plan closure of W ⊗ D (section 13).

        A green non-goal act pair picks an action ``pol[s, d, e]`` that D has,
        whose successor is green with a smaller rank; a green non-goal obs pair
        needs every observation of W in D, each successor green with a smaller
        rank.  Ranks make it exact: no cycle of green pairs supports itself.
        For strong-cyclic plans (MODEL §2.1) the rank is a distance to the
        goal instead: every chosen successor is green, and one of them has a
        smaller rank (:meth:`_green_cyclic`).
        """
        if self.inst.problem.solution == STRONG_CYCLIC:
            return self._green_cyclic()
        m, N = self.model, self.N
        act = self._pair_graph()[2]
        for s, d, G, out in self._green_pairs():
            if act[s]:
                choices = []
                for _, e, t in out:
                    p = self.pol[s, d, e] = m.new_bool_var("")
                    choices.append(p)
                    m.add_implication(p, self.has(d, e))
                    for d2 in range(N):
                        both = [p, self.b[d, e, d2]]
                        m.add_implication(self.g.and_(both), self.green[t, d2])
                        m.add(self.grank[t, d2] < self.grank[s, d]).only_enforce_if(both)
                m.add_bool_or(choices).only_enforce_if(G)
            else:
                for _, e, t in out:
                    m.add_implication(G, self.has(d, e))
                    for d2 in range(N):
                        both = [G, self.b[d, e, d2]]
                        m.add_implication(self.g.and_(both), self.green[t, d2])
                        m.add(self.grank[t, d2] < self.grank[s, d]).only_enforce_if(both)

    def _green_vars(self):
        """green[s, d] (implying x[s, d]) and its rank, for every pair; the pair graph."""
        m, N = self.model, self.N
        g, goal, act = self._pair_graph()
        top = len(g.states) * N
        self.green, self.pol, self.grank = {}, {}, {}
        for s in range(len(g.states)):
            for d in range(N):
                self.green[s, d] = G = m.new_bool_var("")
                m.add_implication(G, self.x[s, d])
                self.grank[s, d] = m.new_int_var(0, top, "")
        return g, goal, act

    def _green_pairs(self):
        """The non-goal pairs to constrain, as (s, d, green[s, d], out-edges of s).

        Creates the green variables (:meth:`_green_vars`); a non-goal pair
        without out-edges is not green, and is not yielded.
        """
        m, N = self.model, self.N
        g, goal, _ = self._green_vars()
        for s in range(len(g.states)):
            out = [g.edges[k] for k in g.outgoing[s]]
            for d in range(N):
                self.clock.tick()
                G = self.green[s, d]
                if goal[s]:
                    continue
                if not out:
                    m.add(G == 0)
                    continue
                yield s, d, G, out

    def _green_cyclic(self):
        """green[s, d]: the strong-cyclic closure of W ⊗ D (MODEL §2.1), ranked by distance.

        As :meth:`green_policy`, but a chosen successor need not have a
        smaller rank: it is enough that one does (``near``), so a green pair
        reaches a goal pair along chosen edges, and cycles are allowed.
        """
        m, N = self.model, self.N
        act = self._pair_graph()[2]
        for s, d, G, out in self._green_pairs():
            near = []
            for _, e, t in out:
                if act[s]:
                    p = self.pol[s, d, e] = m.new_bool_var("")
                    m.add_implication(p, self.has(d, e))
                else:
                    p = G
                    m.add_implication(G, self.has(d, e))
                for d2 in range(N):
                    both = [p, self.b[d, e, d2]]
                    m.add_implication(self.g.and_(both), self.green[t, d2])
                    step = m.new_bool_var("")
                    m.add_implication(step, p)
                    m.add_implication(step, self.b[d, e, d2])
                    m.add_implication(step, self.green[t, d2])
                    m.add(self.grank[t, d2] < self.grank[s, d]).only_enforce_if(step)
                    near.append(step)
            m.add_bool_or(near).only_enforce_if(G)

    def plan_inside(self):
        """A solving plan inside D from the start (section 13): S, its reached pairs.

        S[root] and S closed under the policy (non-goal act pairs) and every
        observation (non-goal obs pairs), S → green; exact by supports from a
        pair of smaller rank (the green ranks decrease along the plan; for
        strong-cyclic problems, whose plans may cycle, a rank of S's own,
        :func:`synth.encodings.cyclic.rank_plan_support`).
        Strictness: at a pair S reaches, D has an event the plan does not
        take (an unchosen action, or any event after a goal).
        """
        m, N = self.model, self.N
        g, goal, act = self._pair_graph()
        self.green_policy()
        self.S = S = {(s, d): m.new_bool_var("") for s in range(len(g.states)) for d in range(N)}
        for key, v in S.items():
            m.add_implication(v, self.green[key])
        m.add(S[g.initial, 0] == 1)
        if self.pair == "decoy":
            self.decoy_cover()
        support: dict = {}
        cyclic = self.inst.problem.solution == STRONG_CYCLIC   # the plan may cycle
        srank = {key: m.new_int_var(0, len(S), "") for key in S} if cyclic else None
        for s, e, t in g.edges:
            if goal[s]:
                continue
            for d in range(N):
                for d2 in range(N):
                    via = [S[s, d], self.b[d, e, d2]] + ([self.pol[s, d, e]] if act[s] else [])
                    sup = self.g.and_(via)
                    m.add_implication(sup, S[t, d2])
                    if cyclic:
                        sup = rank_plan_support(m, srank, via, (s, d), (t, d2))
                    support.setdefault((t, d2), []).append(sup)
        for key, v in S.items():
            if key != (g.initial, 0):
                m.add_bool_or(support.get(key, [])).only_enforce_if(v)
        if not self.allow_equal:
            beyond = []
            for s in range(len(g.states)):
                for _, e, _t in (g.edges[k] for k in g.outgoing[s]):
                    for d in range(N):
                        if goal[s]:
                            beyond.append(self.g.and_([S[s, d], self.has(d, e)]))
                        elif act[s]:
                            beyond.append(self.g.and_([S[s, d], self.has(d, e),
                                                       ~self.pol[s, d, e]]))
            m.add_bool_or(beyond)

    def solves_itself(self):
        """D is itself a plan that solves the problem (section 14): at every reached pair,
        only actions W allows, every observation at a non-terminal obs pair, terminal only
        at the goal; the reached part is acyclic by integer ranks (strong-cyclic problems:
        the ranks are distances to a goal-terminal pair instead,
        :func:`synth.encodings.cyclic.rank_distance_to_terminal`).  ``strict_inside``: some
        reached pair leaves out an event that does not lead to ``⊥``."""
        m, N, inst = self.model, self.N, self.inst
        g, goal, act = self._pair_graph()
        terminal = [self.g.and_([self.b[d, e, -1] for e in range(self.E)]) for d in range(N)]
        top = len(g.states) * N
        rank = {(s, d): m.new_int_var(0, top, "") for s in range(len(g.states)) for d in range(N)}
        cyclic = inst.problem.solution == STRONG_CYCLIC
        leave_out = []
        for s in range(len(g.states)):
            events = {e: t for _, e, t in (g.edges[k] for k in g.outgoing[s])}
            for d in range(N):
                self.clock.tick()
                x = self.x[s, d]
                if act[s]:
                    for e in range(self.E):
                        if inst.is_action[e] and e not in events:
                            m.add_implication(x, self.b[d, e, -1])
                else:
                    for e in events:
                        m.add_bool_or([terminal[d], self.has(d, e)]).only_enforce_if(x)
                    if not events:
                        m.add_implication(x, terminal[d])
                if not goal[s]:
                    m.add_implication(x, self.g.neg(terminal[d]))
                steps = [((t, d2), self.b[d, e, d2]) for e, t in events.items()
                         for d2 in range(N)]
                if cyclic:          # a distance to a goal-terminal pair, not acyclicity
                    rank_distance_to_terminal(m, self.g, rank, (s, d), x, steps,
                                              terminal[d] if goal[s] else False)
                else:
                    for (t, d2), b in steps:
                        m.add(rank[t, d2] < rank[s, d]).only_enforce_if([x, b])
                for e, t in events.items():
                    st = g.states[t]
                    bottom = is_bottom(st)
                    if self.strict_inside and not bottom:
                        leave_out.append(self.g.and_([x, self.b[d, e, -1]]))
        if self.strict_inside:
            m.add_bool_or(leave_out)
