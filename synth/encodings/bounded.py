"""What every model of the three encodings does, written once (MODEL §4).

The bounded models (``SatEncoding``, ``CpSatEncoding``, ``IlpEncoding``)
and the reached-set models (``SatReachedSets``, ``CpSatReachedSets``,
``IlpReachedSets``) share the families that read the same in the three
write-ups (``encodings/sat.md``, ``cpsat.md``, ``ilp.md``): the stipulations
under their selectors, cover and strictness, which graph the observer's
reachability runs over and how exact it is, plausibility, the stipulations of
an explicit or ``world`` observer, the stream cuts over memoised layers, the
cuts in hindsight, decoding, blocking, the policy plan of find-pair and the
exactness check.  They are written here once over the back end's
:class:`synth.encodings.gates.Gates` and a few literal operations; each back
end keeps its own constraint families (slots, transitions, symmetry
breaking, reachability, the plan families, knowledge slots) and its solving.

The literal operations a back end provides are the abstract methods below:
the gates (``gates``), a fresh selector (``new_selector``), the literals of
the model (``slot``, ``act_lit``, ``step``, ``edge``, ``reached``, and for
find-pair ``policy``, ``green_of``, ``plan_reaches``), two kinds of
constraint (``implies``, ``forbid``) and the value of a literal in the last
model (``value``); the stream layers also need the gate ``or_of_ands`` (cpsat's
``_Lits``, ilp's ``_Mip``; sat keeps its own layers and witnesses).  A back end
whose "d has an e-edge" is no literal (``ilp``: a sum) overrides the few
families that use ``edge``.  A reached-set model gives ``member(m)``, the
literal m ∈ R.

Classes
-------
Model, BoundedEncoding, ReachedSets

Functions
---------
every_observer_state, configured (and the options every bounded model has, ``BoundedConfig``)
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass

from synth.deadline import NO_DEADLINE, Deadline

from synth.encodings.gates import Gates, cut_in_hindsight, memoised_layer, require_stipulations
from synth.encodings.instance import pair_graph, reached_pairs, reached_within, realise_reached_set
from synth.model.problem import EXECUTED

__all__ = ["Model", "BoundedEncoding", "ReachedSets", "every_observer_state", "configured",
           "BoundedConfig"]


@dataclass(frozen=True)
class BoundedConfig:
    """The options every bounded model has (MODEL §4 conditions 4 and 2, the time limit
    of building it, the anchors of the lower bound's clique); a back end's config adds
    its own."""

    plausible: bool = False
    allow_equal: bool = False
    deadline: Deadline = NO_DEADLINE
    anchors: tuple | None = None


def configured(config_class: type, config, options: dict):
    """The options a bounded model is built with, as one frozen value: ``config`` if
    given (then no keyword ``options``: ``TypeError``), else ``config_class(**options)``
    (an unknown keyword is a ``TypeError`` too).  How ``SatEncoding``,
    ``CpSatEncoding`` and ``IlpEncoding`` take ``config=`` or keywords."""
    if config is not None and options:
        raise TypeError(f"give config= or keyword options, not both "
                        f"({', '.join(sorted(options))})")
    return config_class(**options) if config is None else config


def every_observer_state(inst) -> list:
    """[(B, [(m, w), ...]), ...]: the M states of every observer state B ≠ ∅, checked or
    not (find-pair searches the plan, so any B may be checked); in M's order."""
    by_b: dict = {}
    for m, (w, B) in enumerate(inst.model.states):
        if B:
            by_b.setdefault(B, []).append((m, w))
    return list(by_b.items())


class Model(ABC):
    """What both kinds of model do: stipulations under selectors (MODEL §3, §4).

    A subclass has ``inst`` (the :class:`synth.encodings.instance.Instance`)
    and ``selectors`` (``{(stipulation index, where): literal}``).
    """

    @property
    @abstractmethod
    def gates(self) -> Gates:
        """The back end's gates (the literals of this model)."""

    @abstractmethod
    def new_selector(self, key: tuple):
        """A fresh selector literal for the key (stipulation index, where)."""

    def stipulation_constraints(self, estimate: dict, active, where, only=None,
                                lower=None) -> None:
        """sel_(i, where) ∧ active → Φ_i(E) for every stipulation i (in ``only``, if given);
        ``lower``: see :func:`synth.encodings.gates.compile_formula`."""
        problem = self.inst.problem
        require_stipulations(self.gates, problem.stipulations, problem.groups, estimate, active,
                             where, self.selectors, self.new_selector, only=only, lower=lower)


class BoundedEncoding(Model):
    """The families every bounded model of D (at most ``N`` vertices) shares.

    A subclass has ``inst``, ``N``, ``plausible``, ``allow_equal``,
    ``streams``, ``hindsight_cuts``, ``exact`` (the (tag, StateGraph) whose
    reachability is exact), ``_layers`` (the memoised stream layers) and
    builds its families in the order of its write-up.
    """

    #: find-pair mode ("cover", "decoy", "plan") or None; decoy: D a decoy cover of P
    pair = None
    decoy = False
    strict_inside = False
    #: perfect observer, exact: the knowledge slots per stream class (sat, cpsat)
    slots = None
    #: reachability in J ⊗ D exact even with ``allow_equal`` (cpsat: no cover needs it
    #: exact then, but its exactness check covers every exact tag)
    joint_always_exact = False

    def build(self) -> None:
        """Every family, in the order of the write-ups: D itself (the back end's
        :meth:`d_families`), then cover and strictness (given P), the observer's
        reachability and plausibility, the find-pair or decoy families, the
        observer's stipulations, the knowledge slots."""
        self.d_families()
        if self.pair is None:
            self.joint_reachability()
            self.cover()
            self.strictness()
        self.observer_reachability()
        self.plausibility()
        if self.pair in ("cover", "decoy"):
            self.plan_inside()
        elif self.pair == "plan":
            self.solves_itself()
        elif self.decoy:
            self.green_policy()
            self.decoy_cover()
        self.observer_stipulations()
        if self.slots is not None:
            self.knowledge_slots()

    def d_families(self) -> None:
        """The back end's families of D itself: vertex slots, transitions (typed), and
        its numbering, by BFS or by anchors (``sat`` and ``ilp``: families 1–3 under
        these names; ``cpsat`` splits transitions into successors and typing)."""
        self.vertex_slots()
        self.transitions()
        if self.anchors is None:
            self.bfs_symmetry_breaking()
        else:
            self.anchored_executions()

    # -- the literal operations of a back end ----------------------------------
    @abstractmethod
    def slot(self, d: int):
        """The literal "vertex slot d is used"."""

    @abstractmethod
    def act_lit(self, d: int):
        """The literal "vertex d is an act vertex"."""

    @abstractmethod
    def step(self, d: int, e: int, d2: int):
        """The literal "D has the transition d –e→ d2"."""

    @abstractmethod
    def edge(self, d: int, e: int):
        """The literal "d has an e-edge"."""

    @abstractmethod
    def reached(self, tag: str, s: int, d: int):
        """The literal "(s, d) is reached in graph ⊗ D" of the reachability ``tag``."""

    @abstractmethod
    def implies(self, a, b) -> None:
        """Require a → b."""

    @abstractmethod
    def forbid(self, a) -> None:
        """Require ¬a."""

    @abstractmethod
    def value(self, lit) -> bool:
        """The value of ``lit`` in the last model."""

    def policy(self, s: int, d: int, e: int):
        """find-pair: the literal "the plan takes action e at the pair (s, d)"."""
        raise NotImplementedError

    def green_of(self, s: int, d: int):
        """find-pair: the literal "the pair (s, d) is green" (the plan closure of W ⊗ D)."""
        raise NotImplementedError

    def plan_reaches(self, s: int, d: int):
        """find-pair: the literal "the plan inside D reaches the pair (s, d)"."""
        raise NotImplementedError

    def read_model(self) -> None:
        """Fetch the last model before :meth:`value` is asked (nothing by default)."""

    # -- cover and strictness (MODEL §4 conditions 1 and 2) ---------------------
    def joint_reachability(self):
        """y: reachability in J ⊗ D (J = SDE(P) ⊗ W); exact unless ``allow_equal``."""
        W = self.inst.world
        self.y = self.reachability("y", self.inst.joint, lambda st: W.types[st[1]] == "act",
                                   exact=self.joint_always_exact or not self.allow_equal)

    def cover(self):
        """L(P) ∩ L(W) ⊆ L(D): a reached joint pair (j, d), a J edge (j, e, ·) → d has e."""
        for s, e, _ in self.inst.joint.edges:
            for d in range(self.N):
                self.implies_edge(self.reached("y", s, d), d, e)

    def strictness(self):
        """L(D) ∩ L(W) ⊋ L(P) ∩ L(W): some escape (j, e) reached with some d that has e."""
        if self.allow_equal:
            return
        self.some([self.escape(s, e, d) for s, e in self.inst.escapes for d in range(self.N)])

    def implies_edge(self, a, d: int, e: int) -> None:
        """Require a → d has an e-edge."""
        self.implies(a, self.edge(d, e))

    def escape(self, s: int, e: int, d: int):
        """A literal that implies "the escape (s, e) is taken at d"."""
        return self.gates.and_([self.reached("y", s, d), self.edge(d, e)])

    def some(self, lits: list) -> None:
        """Require some of ``lits`` (none: unsatisfiable)."""
        self.gates.clause(lits or [self.gates.const(False)])

    # -- the observer (MODEL §3, §4 condition 4) --------------------------------
    def observer_reachability(self):
        """x: exact in M ⊗ D (explicit/world observer); closure in W ⊗ D (perfect observer,
        for plausibility and the decoy and find-pair families: exact for find-pair)."""
        inst, W = self.inst, self.inst.world
        self.x = None
        if not inst.perfect:
            self.x = self.reachability("x", inst.model, lambda st: W.types[st[0]] == "act",
                                       exact=True)
        elif self.plausible or self.pair is not None or self.decoy:
            self._world = inst.world_graph
            self.x = self.reachability("x", self._world, lambda w: W.types[w] == "act",
                                       exact=self.pair is not None)

    def plausibility(self):
        """L(D) ∩ L(W) ⊆ L(P*): no reached pair on a world vertex outside the closure."""
        if not self.plausible:
            return
        inst = self.inst
        g = self._world if inst.perfect else inst.model
        for s in inst.off_green(g):
            for d in range(self.N):
                self.forbid(self.reached("x", s, d))

    def observer_stipulations(self):
        """Explicit or world observer: Φ on E_B = { w : (w, B) reached with some d }.

        find-pair searches the plan too: every B ≠ ∅ may be checked, and in
        scope ``executed`` (modes cover, decoy) B is checked iff the plan
        reaches some (w, B).
        """
        inst, g, N = self.inst, self.gates, self.N
        if inst.perfect:
            return
        groups = inst.estimate_groups if self.pair is None else every_observer_state(inst)
        executed = self.pair in ("cover", "decoy") and inst.problem.scope == EXECUTED
        for B, ms in groups:
            est = {w: g.or_([self.reached("x", s, d) for d in range(N)]) for s, w in ms}
            if executed:
                seen = g.or_([self.plan_reaches(s, d) for s, _ in ms for d in range(N)])
                active = g.and_([g.or_(list(est.values())), seen])
            else:
                active = g.or_(list(est.values()))
            self.stipulation_constraints(est, active, B)

    # -- the perfect observer: stream cuts, hindsight -----------------------------
    def add_stream(self, stream: tuple) -> None:
        """Stream cut (perfect observer): layered unrolling of W ⊗ D over the stream x.

        q(i, w, d) ⇔ some s with h(s) = x[:i] reaches (w, d); E_x(w) = ∨_d q(|x|, w, d);
        active = ∨_w E_x(w); sel_i ∧ active → Φ_i(E_x).  Layers are shared between
        streams with a common prefix (the unrolling of a prefix does not depend on
        what follows it).
        """
        stream = tuple(stream)
        if stream in self.streams:
            return
        self.streams.append(stream)
        k = len(self.streams) - 1
        g = self.gates
        per_w: dict = {}
        for (w, d), q in self.stream_layer(stream).items():
            per_w.setdefault(w, []).append(q)
        est = {w: g.or_(qs) for w, qs in self.estimate_order(per_w)}
        self.stipulation_constraints(est, g.or_(list(est.values())), ("stream", k))

    def estimate_order(self, per_w: dict):
        """The (w, layer literals) of a stream's estimate, in the order its gates are made."""
        return per_w.items()

    def stream_layer(self, prefix: tuple) -> dict:
        """{(w, d): q} for the pairs some s with h(s) = ``prefix`` may reach (memoised)."""
        return memoised_layer(self._layers, prefix, self._next_layer)

    def _next_layer(self, before: dict, prefix: tuple) -> dict:
        """The stream layer of ``prefix``, one image after ``before``: q' ⇔ ∨ (q ∧ step)."""
        x, inst = prefix[-1], self.inst
        W, prob = inst.world, inst.problem
        incoming: dict = {}
        for (w, d), q in before.items():
            for ename in sorted(W.labels_at(w)):
                if prob.h(ename) != x:
                    continue
                e = inst.event_index(ename)
                w2 = W.succ(w, ename)[0]
                for d2 in range(self.N):
                    incoming.setdefault((w2, d2), []).append((q, self.step(d, e, d2)))
        return {key: self.gates.or_of_ands(pairs) for key, pairs in incoming.items()}

    def add_hindsight(self, index: int, earlier: tuple, stream: tuple) -> None:
        """Stipulation ``index`` in hindsight on the pair of streams u = ``earlier``,
        u·v = ``stream``: (sel ∧ H ≠ ∅) → φ(H(u, u·v)) (``sat.md``, family 10)."""
        cut_in_hindsight(self, self.gates, self.step, index, earlier, stream)

    # -- find-pair and decoys ---------------------------------------------------
    def _pair_graph(self):
        return pair_graph(self.inst)

    def decoy_cover(self):
        """D is a decoy cover (MODEL §4.2): every pair W ⊗ D reaches is green."""
        g, _, _ = self._pair_graph()
        for s in range(len(g.states)):
            for d in range(self.N):
                self.implies(self.reached("x", s, d), self.green_of(s, d))

    def policy_plan(self, D: dict):
        """The plan inside D of the last model: from the start, the policy's action at each
        non-goal act pair, every observation at a non-goal obs pair, stopping at goals.

        Vertex ids are (state of the pair graph, D vertex); a PGraph over W's events.
        """
        from synth.model.pgraph import PGraph
        g, goal, act = self._pair_graph()
        inst, delta = self.inst, D["delta"]
        world_of = (lambda st: st) if inst.perfect else (lambda st: st[0])
        start = (g.initial, 0)
        types, edges, stack, seen = {}, [], [start], {start}
        while stack:
            s, d = stack.pop()
            types[(s, d)] = inst.world.types[world_of(g.states[s])]
            if goal[s]:
                continue
            for _, e, t in (g.edges[k] for k in g.outgoing[s]):
                if act[s] and not self.value(self.policy(s, d, e)):
                    continue
                d2 = delta.get((d, e))
                if d2 is None:
                    continue
                edges.append(((s, d), (t, d2), inst.events[e]))
                if (t, d2) not in seen:
                    seen.add((t, d2))
                    stack.append((t, d2))
        return PGraph.build(types, [start], edges)

    # -- the answer -------------------------------------------------------------
    def decode(self) -> dict:
        """The last model's D: {'n', 'act': [..], 'delta': {(d, e): d2}}; the pairs its
        exact reachabilities claim are kept for :meth:`cut_unfounded`."""
        self.read_model()
        value, N = self.value, self.N
        n = sum(1 for d in range(N) if value(self.slot(d)))
        act = [value(self.act_lit(d)) for d in range(n)]
        delta = {}
        for d in range(n):
            for e in range(len(self.inst.events)):
                for d2 in range(n):
                    if value(self.step(d, e, d2)):
                        delta[d, e] = d2
        self._claimed = {tag: {(s, d) for s in range(len(g.states)) for d in range(N)
                               if value(self.reached(tag, s, d))}
                         for tag, g in self.exact}
        return {"n": n, "act": act, "delta": delta}

    def cut_unfounded(self, D: dict) -> int:
        """0: reachability is exact by construction (checked here against D)."""
        for tag, g in self.exact:
            real = reached_pairs(g, D["delta"])
            if self._claimed[tag] != real:   # pragma: no cover - would be a bug
                bad = sorted(self._claimed[tag] ^ real)[:5]  # pragma: no mutate
                raise RuntimeError(f"{self.name}: inexact {tag}: {bad}")  # pragma: no mutate
        return 0

    def block(self, D: dict, used) -> None:
        """Exclude the decoded D: some transition among ``used`` (d, e) must differ."""
        g, delta = self.gates, D["delta"]
        g.clause([self.edge(d, e) if delta.get((d, e)) is None
                  else g.neg(self.step(d, e, delta[d, e])) for d, e in used])


class ReachedSets(Model):
    """What every reached-set model shares: R of M = W ⊗ h⁻¹⟨SDE(I)⟩ (MODEL §4's facts).

    A subclass has ``inst``, ``selectors``, ``R`` (the last model's set, or
    None) and ``member(m)``, the literal m ∈ R.
    """

    @abstractmethod
    def member(self, m: int):
        """The literal "state m of M is in R"."""

    def observer_stipulations(self) -> None:
        """sel ∧ active_B → Φ(E_B) with E_B(w) = [(w, B) ∈ R] for every checked B ≠ ∅."""
        g = self.gates
        for B, ms in self.inst.estimate_groups:
            est = {w: self.member(m) for m, w in ms}
            self.stipulation_constraints(est, g.or_(list(est.values())), B)

    def _check_founded(self) -> None:
        """Every state of R is reached from the start through R (exact by the ranks)."""
        R = self.R
        seen = reached_within(self.inst.model, R)
        if seen != R:   # pragma: no cover - would be a bug
            bad = sorted(R - seen)[:5]  # pragma: no mutate
            raise RuntimeError(f"{self.name} reached sets: unfounded {bad}")  # pragma: no mutate

    def realise(self):
        """The p-graph D_R: the sub-graph of M on R (vertex ids are M states)."""
        return realise_reached_set(self.inst, self.R)
