"""The ``sat`` encoding's exact model of the perfect observer: knowledge slots
(family 11 of ``encodings/sat.md``; ``knowledge.md``, *Exact bounded models*).

:class:`KnowledgeSlots` is a mixin of :class:`synth.encodings.sat.SatEncoding`:
:meth:`KnowledgeSlots.knowledge_slots` reads the encoding's ``cnf``, ``N``,
``inst``, ``slots`` and the literals ``u`` and ``delta``, adds the stipulations
through ``stipulation_constraints``
(:class:`synth.encodings.bounded.BoundedEncoding`), and sets ``overflow``,
``_slot_overflow``, ``_use`` and ``_T``.

Classes
-------
KnowledgeSlots
"""

from __future__ import annotations

from synth.model.problem import EXECUTED

__all__ = ["KnowledgeSlots"]


class KnowledgeSlots:
    """Family 11 of :class:`synth.encodings.sat.SatEncoding`: :meth:`knowledge_slots`,
    :meth:`overflowing`."""

    def knowledge_slots(self):
        """Symbolic observer states, ``slots[c]`` per stream class c (family 11).

        T(s, w, d): pair (w, d) of W ⊗ D is in the observer state of slot s =
        (c, i), over w ∈ B_c.  The root slot holds {(w0, 0)}.  For a used slot
        and an image x leading to class c', post(s, x, w', d') is exactly
        ∨ T(s, w, d) ∧ delta(d, e, d') over the W steps w –e→ w' with
        h(e) = x; when the post is not empty, some slot (c', j) is chosen and
        its T equals the post, pair by pair, or the overflow literal of
        (s, x) is true.  Every used slot of a checked class satisfies the
        stipulations on its estimate E(w) = ∨_d T(s, w, d).  Assuming no
        overflow, a model is a D whose every observer state has a slot: the
        model is exact.  Allowing overflow, it is a relaxation (only the
        states with a slot are checked): unsat then proves that no D with n
        vertices exists.
        """
        cnf, N, inst = self.cnf, self.N, self.inst
        sc = inst.stream_classes
        checked_all = inst.problem.scope != EXECUTED
        TRUE = cnf.TRUE
        self.overflow = cnf.var("overflow")
        self._slot_overflow = {}
        slots = [(c, i) for c in range(len(sc.states)) for i in range(self.slots.get(c, 1))]
        use = {s: cnf.var("use", *s) for s in slots}
        T = {}
        for (c, i) in slots:
            B, _ = sc.states[c]
            for w in B:
                for d in range(N):
                    T[c, i, w, d] = x = cnf.var("T", c, i, w, d)
                    cnf.add([-x, use[c, i]])
                    cnf.add([-x, self.u(d)])
            if i > 0:
                cnf.add([-use[c, i], use[c, i - 1]])
        cnf.add([use[0, 0]])
        for w in sc.states[0][0]:
            for d in range(N):
                cnf.add([T[0, 0, w, d] if (w == inst.w0 and d == 0) else -T[0, 0, w, d]])
        self._use, self._T = use, T
        for (c, i) in slots:
            B, q = sc.states[c]
            by_x: dict = {}
            for (c0, x), c2 in sc.delta.items():
                if c0 == c:
                    by_x[x] = c2
            for x, c2 in sorted(by_x.items()):
                step = inst.stream_step([(w, d) for w in B for d in range(N)], x)
                post = {}
                for w2, srcs in step.items():
                    for d2 in range(N):
                        post[w2, d2] = cnf.or_([cnf.and_([T[c, i, w, d], self.delta(d, e, d2)])
                                                for w, d, e in srcs])
                nonempty = cnf.or_(list(post.values()))
                if cnf.value_of(nonempty) is False:
                    continue
                ovf = cnf.var("ovf", c, i, x)
                self._slot_overflow[ovf] = (c, i, x, c2)
                cnf.add([-ovf, self.overflow])
                choice = [ovf]
                B2, _ = sc.states[c2]
                for j in range(self.slots.get(c2, 1)):
                    sel = cnf.var("next", c, i, x, j)
                    choice.append(sel)
                    cnf.add([-sel, use[c2, j]])
                    for w2 in B2:
                        for d2 in range(N):
                            p = post.get((w2, d2), -TRUE)
                            t = T[c2, j, w2, d2]
                            cnf.add([-sel, -p, t])
                            cnf.add([-sel, p, -t])
                cnf.add([-nonempty] + choice)
            if checked_all or q is not None:
                est = {w: cnf.or_([T[c, i, w, d] for d in range(N)]) for w in B}
                self.stipulation_constraints(est, use[c, i], ("slot", c, i))

    def overflowing(self) -> list:
        """The (class, slot, image, next class) whose post overflowed in the last model."""
        val = set(l for l in self.cnf.solver.get_model() if l > 0)
        return [v for k, v in self._slot_overflow.items() if k in val]
