"""The ``sat`` encoding's stream cuts for the perfect observer (family 10 of
``encodings/sat.md``, *Perfect observer*): the layers q of a disclosed stream,
their closure and completion, and the witness runs that bound its estimate
from below.

:class:`StreamCuts` is a mixin of :class:`synth.encodings.sat.SatEncoding`: it
reads the encoding's ``cnf`` (a :class:`synth.encodings.cnf.CnfBuilder`), ``N``,
``inst``, the literals ``delta`` and ``t``, and the memos ``__init__`` sets
(``streams``, ``_layers``, ``_complete``, ``_steps``, ``_witnesses``), and it
adds the constraints through ``stipulation_constraints``
(:class:`synth.encodings.bounded.BoundedEncoding`).

Classes
-------
StreamCuts
"""

from __future__ import annotations

from synth.encodings.gates import BOOLEANS, compile_formula, memoised_layer

__all__ = ["StreamCuts"]


class StreamCuts:
    """The stream cuts of :class:`synth.encodings.sat.SatEncoding` (family 10):
    :meth:`add_stream`, :meth:`witness`, :meth:`stream_layer`."""

    def add_stream(self, stream: tuple) -> None:
        """Exact constraint for one disclosed stream x (perfect observer, CEGAR).

        (sel ∧ active(x)) → Φ(E_x), Φ compiled by polarity (family 10): where Φ
        needs a vertex out of E_x it reads the layers q (their closure), where
        it needs vertices in E_x either witness runs or the layers made exact
        (completion), whichever :meth:`_cheaper_by_witnesses` says is smaller.
        """
        if stream in self.streams:
            return
        self.streams.append(stream)
        cnf = self.cnf
        k = len(self.streams) - 1
        layer = self._closure(stream)
        est = {w: cnf.or_(list(lits.values())) for w, lits in layer.items()}
        active = cnf.or_(list(est.values()))
        lower = _StreamLower(self, stream, est)
        if not self._cheaper_by_witnesses(stream, est):
            self._exact(stream)
            lower = None          # the layers are exact: est is E_x itself
        self.stipulation_constraints(est, active, ("stream", k), lower=lower)

    def _closure(self, stream: tuple) -> dict:
        """q(|x|, ·, ·) with the closure of every layer (an upper bound), memoised by prefix."""
        return memoised_layer(self._layers, stream, self._next_closure)

    def _next_closure(self, layer: dict, prefix: tuple) -> dict:
        """q(i+1, ·, ·) for ``prefix`` = x[:i+1] from ``layer`` = q(i, ·, ·) by the closure
        q(i,w,d) ∧ delta(d,e,d') → q(i+1,w',d') alone: each q is true when some s with
        h(s) = x[:i+1] reaches (w', d'), and may be true when none does.  The W steps
        between the two layers are kept in ``_steps[prefix]``."""
        cnf, N, TRUE = self.cnf, self.N, self.cnf.TRUE
        steps = self._steps[prefix] = self._stream_steps(layer, prefix[-1])
        not_delta = self._not_delta({e for _, e, _ in steps})
        nxt: dict = {}
        clauses: list = []
        for w, e, w2 in steps:
            here, row = layer[w], nxt.setdefault(w2, {})
            if not here:
                continue
            if not row:                 # q(i+1, w2, ·), numbered d2 = 0, 1, …, N-1
                row.update((d2, cnf.new()) for d2 in range(N))
            targets = list(row.values())
            out = not_delta[e]
            for d, q in here.items():
                nd = out[d]
                if q == TRUE:
                    clauses.extend([nd[d2], targets[d2]] for d2 in range(N))
                else:
                    clauses.extend([-q, nd[d2], targets[d2]] for d2 in range(N))
        cnf.add_all(clauses)
        return nxt

    def _not_delta(self, events) -> dict:
        """{e: [[-delta(d, e, d2) for d2] for d]} for each event of ``events``, each
        event's rows read once per model (``_negated``: the cuts ask for them per layer)."""
        N, memo = self.N, self._negated
        for e in events:
            if e not in memo:
                memo[e] = [[-self.delta(d, e, d2) for d2 in range(N)] for d in range(N)]
        return memo

    def _exact(self, stream: tuple) -> None:
        """Make the layers of every prefix of ``stream`` exact: support gates
        g → q(i,w,d) ∧ delta(d,e,d') and the completion q(i+1,w',d') → ∨ g
        (layered, so completion is exact)."""
        cnf, N, TRUE = self.cnf, self.N, self.cnf.TRUE
        self._closure(stream)
        for i in range(1, len(stream) + 1):
            prefix = stream[:i]
            if prefix in self._complete:
                continue
            self._complete.add(prefix)
            layer, nxt = self._layers[prefix[:-1]], self._layers[prefix]
            steps = self._steps[prefix]
            not_delta = self._not_delta({e for _, e, _ in steps})
            support: dict = {}
            clauses: list = []
            for w, e, w2 in steps:
                out, row = not_delta[e], nxt[w2]
                for d, q in layer[w].items():
                    nd = out[d]
                    for d2 in range(N):
                        if q == TRUE:
                            g = -nd[d2]
                        else:
                            g = cnf.new()
                            clauses.append([-g, q]); clauses.append([-g, -nd[d2]])
                        support.setdefault(row[d2], []).append(g)
            clauses.extend([-q2] + gates for q2, gates in support.items())
            cnf.add_all(clauses)

    def _cheaper_by_witnesses(self, stream: tuple, est: dict) -> bool:
        """Whether the witnesses Φ asks for on ``stream`` cost fewer clauses and
        variables than making its layers exact (family 10, *which lower bound*).

        The witnesses are those of the disjunctions a compilation by polarity
        requests (found by compiling over Python booleans); a vertex needed on
        its own needs the exact layers anyway.
        """
        if not stream:
            return True
        wanted, each = set(), False

        class Count:
            def any(self, ws):
                wanted.add(frozenset(ws))
                return True

            def each(self, ws):
                nonlocal each
                each = each or bool(ws)
                return [True] * len(ws)

        problem = self.inst.problem
        for stip in problem.stipulations:
            compile_formula(BOOLEANS, stip.formula, dict.fromkeys(est, True), problem.groups,
                            Count())
        if each:
            return False
        witness = sum(self._witness_size(stream, ws) for ws in wanted)
        exact = self._exact_size(stream) + sum(len(ws) + 2 for ws in wanted)   # + or-gates
        return witness < exact

    def _exact_size(self, stream: tuple) -> int:
        """Variables plus clauses that :meth:`_exact` would add for ``stream``."""
        N, TRUE, size = self.N, self.cnf.TRUE, 0
        self._closure(stream)
        for i in range(len(stream)):
            prefix = stream[:i + 1]
            if prefix not in self._complete:
                layer = self._layers[stream[:i]]
                size += 3 * N * sum(1 for w, _, _ in self._steps[prefix]
                                    for q in layer[w].values() if q != TRUE)
                size += sum(map(len, self._layers[prefix].values()))     # completion
        return size

    def _witness_size(self, stream: tuple, targets) -> int:
        """Variables plus clauses that :meth:`witness` would add (0 if it is a constant
        or built already)."""
        if (stream, frozenset(targets)) in self._witnesses:
            return 0
        rows = self._witness_rows(stream, frozenset(targets))
        if not rows:
            return 0
        N, size, p = self.N, 1, {self.inst.w0}
        for i, row in enumerate(rows):
            ex = {e for _, e, _ in row}
            has: dict = {}
            for w, e, _ in row:
                has.setdefault(w, set()).add(e)
            p2 = {w2 for _, _, w2 in row}
            size += len(ex) + len(p2) + N + 1 + len(row)
            size += sum(len(ex) - len(has.get(w, ())) for w in p)
            size += (1 if i == 0 else N) * len(ex) * (N + 1)
            p = p2
        return size

    def _witness_rows(self, stream: tuple, targets: frozenset):
        """The W steps of each step of ``stream`` from which ``targets`` can still be
        reached, or None when no run of W with image ``stream`` ends in them."""
        self._closure(stream)
        rows = [self._steps[stream[:i + 1]] for i in range(len(stream))]
        good = targets
        for i in range(len(stream) - 1, -1, -1):
            rows[i] = [s for s in rows[i] if s[2] in good]
            good = {w for w, _, _ in rows[i]}
        return rows if self.inst.w0 in good else None

    def _stream_steps(self, layer, x: str) -> list:
        """The W steps (w, e, w') with w in ``layer`` and h(e) = x."""
        W, prob, inst = self.inst.world, self.inst.problem, self.inst
        return [(w, inst.event_index(ename), W.succ(w, ename)[0])
                for w in layer for ename in W.labels_at(w) if prob.h(ename) == x]

    def witness(self, stream: tuple, targets) -> int:
        """A literal that implies a run of W ⊗ D with image ``stream`` ending at a
        world vertex in ``targets``, and can be true whenever D has one (family 10,
        *witness runs*).

        ex(i, e): the run's i-th event is e (at least one per i); p(i, w): the run
        is at w of W after i events, r(i, d) at d of D, p(0, w0) and r(0, 0) the
        literal itself.  p(i,w) ∧ ex(i,e) → p(i+1,w') for each W step w –e→ w'
        from which a target can still be reached, ¬(p(i,w) ∧ ex(i,e)) where there
        is none; r(i,d) ∧ ex(i,e) → t(d,e) and
        r(i,d) ∧ ex(i,e) ∧ delta(d,e,d') → r(i+1,d').  W and D are
        state-determined, so the events chosen fix one run of each.
        """
        cnf, N, TRUE, w0 = self.cnf, self.N, self.cnf.TRUE, self.inst.w0
        targets = frozenset(targets)
        key = (stream, targets)
        if key in self._witnesses:
            return self._witnesses[key]
        steps = self._witness_rows(stream, targets)
        if steps is None:
            self._witnesses[key] = -TRUE
            return -TRUE
        if not stream:
            self._witnesses[key] = TRUE
            return TRUE
        lit = cnf.new()
        p, r = {w0: lit}, [lit] + [None] * (N - 1)
        clauses: list = []
        for row in steps:
            ex = {e: cnf.new() for e in dict.fromkeys(e for _, e, _ in row)}
            clauses.append([-lit] + list(ex.values()))
            p2 = {w2: cnf.new() for w2 in dict.fromkeys(w2 for _, _, w2 in row)}
            has: dict = {}
            for w, e, w2 in row:
                clauses.append([-p[w], -ex[e], p2[w2]])
                has.setdefault(w, set()).add(e)
            for w, pw in p.items():
                for e, v in ex.items():
                    if e not in has.get(w, ()):
                        clauses.append([-pw, -v])
            r2 = [cnf.new() for _ in range(N)]
            not_delta = self._not_delta(ex)
            for d, rd in enumerate(r):
                if rd is None:
                    continue
                for e, v in ex.items():
                    clauses.append([-rd, -v, self.t(d, e)])
                    nd = not_delta[e][d]
                    clauses.extend([-rd, -v, nd[d2], r2[d2]] for d2 in range(N))
            p, r = p2, r2
        cnf.add_all(clauses)
        self._witnesses[key] = lit
        return lit

    def _layer(self, stream: tuple) -> dict:
        """q(len(stream), ·, ·), exact (closure and completion), built once per prefix."""
        self._exact(stream)
        return self._layers[stream]

    def stream_layer(self, prefix: tuple) -> dict:
        """{(w, d): q} of the stream layer after ``prefix`` (the shape other back ends use)."""
        return {(w, d): q for w, lits in self._layer(prefix).items() for d, q in lits.items()}


class _StreamLower:
    """Lower bounds of a stream's estimate (:class:`synth.encodings.gates.Lower`):
    witness runs for a disjunction, the exact layers q for single vertices."""

    def __init__(self, enc: StreamCuts, stream: tuple, estimate: dict):
        self.enc, self.stream, self.estimate = enc, stream, estimate

    def any(self, ws: list) -> int:
        return self.enc.witness(self.stream, ws)

    def each(self, ws: list) -> list:
        self.enc._exact(self.stream)          # the estimate's literals are now exact
        return [self.estimate[w] for w in ws]
