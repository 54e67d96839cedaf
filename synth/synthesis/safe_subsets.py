"""Which subsets of candidate world vertices keep an estimate within the stipulations.

The oracle of the knowledge game (:mod:`synth.synthesis.strategy`, MODEL §4.1,
``encodings/knowledge.md``, *Safe subsets*): given the estimate E0 that a
node's plan part forces and the world vertices T that its decoy part may
add, :class:`SafeSubsets` enumerates the maximal C ⊆ T with every
stipulation true on E0 ∪ C, lazily, with a small SAT solver over classes of
vertices that no stipulation tells apart.

Classes
-------
SafeSubsets
"""

from __future__ import annotations

from typing import Iterator

from synth.encodings.cnf import CnfBuilder
from synth.encodings.gates import require_stipulations
from synth.model.formula import And, Atom, Count, Iff, Implies, Later, Not, Or, SetTest, members, \
    predicate

__all__ = ["SafeSubsets"]

_ORACLE_SOLVER = "minisat22"


def _base_sets(stipulations, groups) -> tuple[list, set]:
    """The sets the formulas test (as frozensets), and the indices of those that
    ``all`` or a count looks at element by element."""
    sets, exact = [], set()
    seen: dict = {}

    def add(s, exact_=False):
        s = frozenset(s)
        if s not in seen:
            seen[s] = len(sets)
            sets.append(s)
        if exact_:
            exact.add(seen[s])

    for stip in stipulations:
        stack = [stip.formula]
        while stack:
            f = stack.pop()
            if isinstance(f, Not):
                stack.append(f.arg)
            elif isinstance(f, (And, Or)):
                stack.extend(f.args)
            elif isinstance(f, (Implies, Iff)):
                stack.extend((f.left, f.right))
            elif isinstance(f, Atom):
                add(groups[f.name] if f.name in groups else {f.name})
            elif isinstance(f, SetTest):
                add(members(f.names, groups), f.kind == "all")
                for n in f.names:
                    add(groups[n] if n in groups else {n})
            elif isinstance(f, Count):
                add(members(f.names, groups), True)
    return sets, exact


class SafeSubsets:
    """Which subsets of candidate world vertices keep an estimate within the stipulations.

    ``holds(E)``: every stipulation holds on E.  ``maximal(E0, T)`` yields
    the maximal C ⊆ T (by inclusion) with every stipulation holding on
    E0 ∪ C, lazily, each once.  Vertices that no stipulation tells apart
    (same membership in every set a formula tests, and in no set that
    ``all`` or a count looks at element by element) are taken or left together, so the enumeration works on
    classes of vertices rather than vertices; a vertex of E0 is always taken
    (it does not change the estimate).

    >>> from synth.model.formula import parse
    >>> from synth.model.problem import Stipulation
    >>> stips = [Stipulation(t, parse(t)) for t in ("not only(g)", "any(y) -> only(y)")]
    >>> oracle = SafeSubsets(stips, {"g": {"a"}, "y": {"b", "c"}})
    >>> sorted(sorted(c) for c in oracle.maximal(frozenset(), frozenset({"b", "c", "d"})))
    [['b', 'c'], ['d']]
    >>> sorted(sorted(c) for c in oracle.maximal(frozenset({"a"}), frozenset({"b", "c", "d"})))
    [['d']]
    >>> oracle.holds(frozenset({"a", "d"})), oracle.holds(frozenset({"a"}))
    (True, False)
    """

    def __init__(self, stipulations, groups):
        self.stipulations = tuple(stipulations)
        if any(isinstance(s.formula, Later) for s in self.stipulations):
            raise ValueError("the knowledge game knows no later(...): give it the present-tense "
                             "problem (synth.inference.hindsight.present_tense)")
        self.groups = groups
        self._tests = [predicate(s.formula, groups) for s in self.stipulations]
        self._sets, exact = _base_sets(self.stipulations, groups)
        self._exact_sets = [self._sets[i] for i in sorted(exact)]
        self._cell: dict = {}
        self._cache: dict = {}

    def holds(self, estimate: frozenset) -> bool:
        return all(t(estimate) for t in self._tests)

    def failing(self, estimate: frozenset) -> list[int]:
        """The indices of the stipulations that fail on ``estimate``."""
        return [i for i, t in enumerate(self._tests) if not t(estimate)]

    def cell(self, w):
        """(signature, exact?) of w: its membership in every tested set, and whether
        it is in a set that ``all`` or a count looks at (then it is its own class)."""
        c = self._cell.get(w)
        if c is None:
            c = self._cell[w] = (tuple(w in s for s in self._sets),
                                 any(w in s for s in self._exact_sets))
        return c

    def maximal(self, E0: frozenset, T: frozenset, only=None) -> Iterator[frozenset]:
        """The maximal C ⊆ T with the stipulations (all, or those in ``only``) on E0 ∪ C."""
        T = frozenset(T)
        free = T - E0
        classes: dict = {}
        singles = []
        for w in free:
            sig, counted = self.cell(w)
            if counted:
                singles.append(w)
            else:
                classes.setdefault(sig, []).append(w)
        present = {self.cell(w)[0] for w in E0 if not self.cell(w)[1]}
        # a class already present in E0 changes nothing: take it whole
        always = set(T & E0)
        units = []
        for sig in sorted(classes):
            if sig in present:
                always.update(classes[sig])
            else:
                units.append(tuple(sorted(classes[sig], key=str)))
        units += [(w,) for w in sorted(singles, key=str)]
        key = None
        if not singles:
            key = (frozenset(self.cell(w)[0] for w in E0 if not self.cell(w)[1]),
                   frozenset(w for w in E0 if self.cell(w)[1]),
                   tuple(self.cell(u[0])[0] for u in units), only)
            hit = self._cache.get(key)
            if hit is not None:
                for pick in hit:
                    yield frozenset(always).union(*(units[i] for i in pick))
                return
        found = []
        for pick in self._enumerate(E0, units, only):
            found.append(pick)
            yield frozenset(always).union(*(units[i] for i in pick))
        if key is not None:
            self._cache[key] = tuple(found)

    def _enumerate(self, E0, units, only) -> Iterator[tuple]:
        picked = range(len(self.stipulations)) if only is None else only
        stips = [self.stipulations[i] for i in picked]
        if not units:
            E = frozenset(E0)
            if all(self._tests[i](E) for i in picked):
                yield ()
            return
        cnf = CnfBuilder(_ORACLE_SOLVER)
        try:
            z = [cnf.new() for _ in units]
            estimate = {w: cnf.TRUE for w in E0}
            for lit, unit in zip(z, units):
                for w in unit:
                    estimate[w] = lit
            selectors: dict = {}
            require_stipulations(cnf, stips, self.groups, estimate, cnf.TRUE, None, selectors,
                                 lambda key: cnf.TRUE)
            solver = cnf.solver
            while solver.solve():
                chosen = _true(solver, z)
                for i in range(len(z)):          # grow to a maximal model
                    if i in chosen:
                        continue
                    if solver.solve(assumptions=[z[j] for j in chosen] + [z[i]]):
                        chosen = _true(solver, z)
                yield tuple(sorted(chosen))
                rest = [z[i] for i in range(len(z)) if i not in chosen]
                if not rest:
                    return
                solver.add_clause(rest)          # the next one is no subset of this one
        finally:
            cnf.close()


def _true(solver, z) -> set:
    """The positions of the variables ``z`` that the solver's model makes true."""
    pos = {l for l in solver.get_model() if l > 0}
    return {i for i, v in enumerate(z) if v in pos}
