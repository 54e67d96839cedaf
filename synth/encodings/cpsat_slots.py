"""The ``cpsat`` encoding's exact model of the perfect observer: knowledge slots with
integer successors (section 11 of ``encodings/cpsat.md``; ``knowledge.md``, *Exact
bounded models*).

:class:`KnowledgeSlots` is a mixin of :class:`synth.encodings.cpsat.CpSatEncoding`:
:meth:`KnowledgeSlots.knowledge_slots` reads the encoding's ``model``, ``N``, ``inst``,
``slots``, ``g``, the literals ``u`` and ``b``, adds the stipulations through
``stipulation_constraints`` (:class:`synth.encodings.bounded.BoundedEncoding`), and
sets ``overflow``, ``_nxt``, ``_T`` and ``_use``; :meth:`KnowledgeSlots.overflowing`
and :meth:`KnowledgeSlots.overflow_in_core` read the last solve (``_solver``,
``_status``).

Classes
-------
KnowledgeSlots
"""

from __future__ import annotations

from ortools.sat.python import cp_model

from synth.model.problem import EXECUTED

__all__ = ["KnowledgeSlots"]


class KnowledgeSlots:
    """Family 11 of :class:`synth.encodings.cpsat.CpSatEncoding`: :meth:`knowledge_slots`,
    :meth:`overflowing`, :meth:`overflow_in_core`."""

    def knowledge_slots(self):
        """Symbolic observer states per stream class, with integer successors (section 11).

        Slot s = (c, i) (``slots[c]`` of them for class c) holds T[s, w, d]
        for w ∈ B_c: the pairs of W ⊗ D in its observer state; the root slot
        holds {(w0, 0)}.  For a used slot and each image x leading to class
        c', ``nxt[s, x]`` ∈ {-2, -1, 0, …} is the slot of the next observer
        state (-1: the stream stops, i.e. the post is empty; -2: overflow, no
        slot holds it); ``nxt[s, x] = j`` enforces T[(c', j), ·] = post(s, x)
        with post(w', d') = max over the steps w –e→ w', h(e) = x, of
        T[s, w, d] ∧ b[d, e, d'].  The stipulations hold on every used slot
        of a checked class.  ``overflow`` is true iff some ``nxt`` is -2: the
        exact model assumes it false, the relaxation does not.
        """
        m, N, inst, g = self.model, self.N, self.inst, self.g
        sc = inst.stream_classes
        checked_all = inst.problem.scope != EXECUTED
        self.overflow = m.new_bool_var("overflow")
        self._nxt = {}
        K = {c: self.slots.get(c, 1) for c in range(len(sc.states))}
        use, T = {}, {}
        for c, (B, _) in enumerate(sc.states):
            for i in range(K[c]):
                use[c, i] = u = m.new_bool_var(f"use{c},{i}")
                if i > 0:
                    m.add_implication(u, use[c, i - 1])
                for w in B:
                    for d in range(N):
                        T[c, i, w, d] = t = m.new_bool_var("")
                        m.add_implication(t, u)
                        m.add_implication(t, self.u[d])
        m.add(use[0, 0] == 1)
        for (c, i, w, d), t in T.items():
            if c == 0 and i == 0:
                m.add(t == int(w == inst.w0 and d == 0))
        overflows = []
        for c, (B, q) in enumerate(sc.states):
            succ = sorted((x, c2) for (c0, x), c2 in sc.delta.items() if c0 == c)
            for i in range(K[c]):
                for x, c2 in succ:
                    step = inst.stream_step([(w, d) for w in B for d in range(N)], x)
                    post = {}
                    for w2, srcs in step.items():
                        for d2 in range(N):
                            post[w2, d2] = g.or_([g.and_([T[c, i, w, d], self.b[d, e, d2]])
                                                  for w, d, e in srcs])
                    nonempty = g.or_(list(post.values()))
                    if nonempty is False:
                        continue
                    nxt = self._nxt[c, i, x] = m.new_int_var(-2, K[c2] - 1, f"nxt{c},{i},{x}")
                    m.add(nxt == -1).only_enforce_if(g.neg(nonempty))
                    if nonempty is not True:
                        m.add(nxt != -1).only_enforce_if(nonempty)
                    else:
                        m.add(nxt != -1)
                    over = m.new_bool_var("")
                    m.add(nxt == -2).only_enforce_if(over)
                    m.add(nxt != -2).only_enforce_if(~over)
                    overflows.append(over)
                    B2 = sc.states[c2][0]
                    for j in range(K[c2]):
                        eq = m.new_bool_var("")
                        m.add(nxt == j).only_enforce_if(eq)
                        m.add(nxt != j).only_enforce_if(~eq)
                        m.add_implication(eq, use[c2, j])
                        for w2 in B2:
                            for d2 in range(N):
                                p = post.get((w2, d2), False)
                                t = T[c2, j, w2, d2]
                                if isinstance(p, bool):
                                    m.add(t == int(p)).only_enforce_if(eq)
                                else:
                                    m.add(t == p).only_enforce_if(eq)
                if checked_all or q is not None:
                    est = {w: g.or_([T[c, i, w, d] for d in range(N)]) for w in B}
                    self.stipulation_constraints(est, use[c, i], ("slot", c, i))
        m.add_max_equality(self.overflow, overflows) if overflows else m.add(self.overflow == 0)
        self._T, self._use = T, use

    def overflow_in_core(self) -> bool:
        """Whether the last infeasible answer needed the assumption "no overflow"."""
        if self.overflow is None or self._solver is None or self._status != cp_model.INFEASIBLE:
            return False
        core = set(self._solver.sufficient_assumptions_for_infeasibility())
        return self.overflow.Not().index in core

    def overflowing(self) -> list:
        """The (class, slot, image, next class) whose post overflowed in the last solution."""
        sc, s = self.inst.stream_classes, self._solver
        return [(c, i, x, sc.delta[c, x]) for (c, i, x), v in self._nxt.items()
                if s.value(v) == -2]
