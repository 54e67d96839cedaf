"""The ``sat`` encoding's find-pair families: a plan inside D, or D a plan itself
(families 13 and 14 of ``encodings/sat.md`` and ``pair.md``; MODEL §4.2, §4.3).

:class:`PlanFamilies` is a mixin of :class:`synth.encodings.sat.SatEncoding`: its
methods read the encoding's ``cnf``, ``N``, ``inst``, the literals ``r``, ``t`` and
``delta``, ``pair``, ``allow_equal`` and ``strict_inside``, and
:class:`synth.encodings.bounded.BoundedEncoding`'s ``_pair_graph`` and
``decoy_cover``; they set ``_green``, ``_pol``, ``_S``, ``_terminal`` and
``_pair_cuts`` (which lazy cuts :class:`synth.encodings.sat_loops.LoopCuts` adds).

Classes
-------
PlanFamilies
"""

from __future__ import annotations

from synth.inference.decoy import is_bottom

__all__ = ["PlanFamilies"]


class PlanFamilies:
    """Families 13 and 14 of :class:`synth.encodings.sat.SatEncoding`:
    :meth:`green_policy`, :meth:`plan_inside`, :meth:`solves_itself`."""

    def green_policy(self):
        """green(s, d): a plan inside D from the pair (s, d) reaches the goal (family 13).

        pol(s, d, e): the action it takes at a non-goal act pair (D must have
        it); a green non-goal obs pair needs every observation of W in D, each
        leading to a green pair.  A policy cycle among green pairs is cut
        lazily (:meth:`cut_unfounded`), so green is the plan closure of W ⊗ D (for
        strong-cyclic problems, green pairs that reach no goal pair are cut instead,
        :mod:`synth.encodings.cyclic`).
        """
        cnf, N = self.cnf, self.N
        g, goal, act = self._pair_graph()
        green = lambda s, d: cnf.var("green", s, d)           # noqa: E731
        pol = lambda s, d, e: cnf.var("pol", s, d, e)          # noqa: E731
        self._green, self._pol = green, pol
        self._pair_cuts = "policy"
        for s in range(len(g.states)):
            out = [g.edges[k] for k in g.outgoing[s]]
            for d in range(N):
                G = green(s, d)
                cnf.add([-G, self.r("x", s, d)])
                if goal[s]:
                    continue
                if not out:
                    cnf.add([-G])
                    continue
                if act[s]:
                    choices = []
                    for _, e, t in out:
                        p = pol(s, d, e)
                        choices.append(p)
                        cnf.add([-p, self.t(d, e)])
                        for d2 in range(N):
                            cnf.add([-p, -self.delta(d, e, d2), green(t, d2)])
                    cnf.add([-G] + choices)
                else:
                    for _, e, t in out:
                        cnf.add([-G, self.t(d, e)])
                        for d2 in range(N):
                            cnf.add([-G, -self.delta(d, e, d2), green(t, d2)])

    def plan_inside(self):
        """A solving plan inside D, positional in (state, d) (family 13, ``pair.md``).

        On :meth:`green_policy`: S(s, d), the pairs the plan from the start
        reaches (exact: completion), all green; decoy mode: every reached
        pair is green.  Strictness: D has an event the plan does not take at a
        pair S reaches.
        """
        cnf, N = self.cnf, self.N
        g, goal, act = self._pair_graph()
        self.green_policy()
        green, pol = self._green, self._pol
        S = lambda s, d: cnf.var("S", s, d)                    # noqa: E731
        self._S = S
        for s in range(len(g.states)):
            for d in range(N):
                cnf.add([-S(s, d), green(s, d)])
        cnf.add([S(g.initial, 0)])
        if self.pair == "decoy":
            self.decoy_cover()
        # S: the plan's reached pairs, closure and completion
        support: dict = {}
        for k, (s, e, t) in enumerate(g.edges):
            if goal[s]:
                continue
            for d in range(N):
                for d2 in range(N):
                    via = [S(s, d), self.delta(d, e, d2)] + ([pol(s, d, e)] if act[s] else [])
                    cnf.add([-x for x in via] + [S(t, d2)])
                    sup = cnf.var("S/par", k, d, d2)
                    for x in via:
                        cnf.add([-sup, x])
                    support.setdefault((t, d2), []).append(sup)
        for t in range(len(g.states)):
            for d2 in range(N):
                if (t, d2) != (g.initial, 0):
                    cnf.add([-S(t, d2)] + support.get((t, d2), []))
        if not self.allow_equal:
            beyond = []
            for s in range(len(g.states)):
                for _, e, _t in (g.edges[k] for k in g.outgoing[s]):
                    for d in range(N):
                        if goal[s]:
                            beyond.append(cnf.and_([S(s, d), self.t(d, e)]))
                        elif act[s]:
                            beyond.append(cnf.and_([S(s, d), self.t(d, e), -pol(s, d, e)]))
            cnf.add(beyond or [-cnf.TRUE])

    def solves_itself(self):
        """D is itself a plan that solves the problem (family 14, ``pair.md``).

        At every reached pair (s, d): D takes only actions W allows at s, and
        a non-terminal d at an obs s handles every observation of W there;
        d is terminal (no out-edge) only at the goal, and nowhere but at the
        goal may an execution stop.  Cycles of the reached part are cut
        lazily (:meth:`cut_unfounded`; strong-cyclic problems: reached pairs that
        reach no goal-terminal pair, :mod:`synth.encodings.cyclic`).  With
        ``strict_inside`` some reached
        pair also leaves out an event of the (derived) world that does not
        lead to a vertex named ``⊥``: P strictly inside the D it was derived
        from.
        """
        cnf, N, inst = self.cnf, self.N, self.inst
        g, goal, act = self._pair_graph()
        E = len(inst.events)
        terminal = [cnf.and_([-self.t(d, e) for e in range(E)]) for d in range(N)]
        self._terminal = terminal
        leave_out = []
        for s in range(len(g.states)):
            events = {e: t for _, e, t in (g.edges[k] for k in g.outgoing[s])}
            for d in range(N):
                x = self.r("x", s, d)
                if act[s]:
                    for e in range(E):
                        if inst.is_action[e] and e not in events:
                            cnf.add([-x, -self.t(d, e)])
                else:
                    for e in events:
                        cnf.add([-x, terminal[d], self.t(d, e)])
                    if not events:
                        cnf.add([-x, terminal[d]])
                if not goal[s]:
                    cnf.add([-x, -terminal[d]])
                if self.strict_inside:
                    for e, t in events.items():
                        if not is_bottom(g.states[t]):
                            leave_out.append(cnf.and_([x, -self.t(d, e)]))
        if self.strict_inside:
            cnf.add(leave_out or [-cnf.TRUE])
        self._pair_cuts = "cycles"
