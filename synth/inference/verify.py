"""Verification of a divulged plan by the section 2–3 algorithms (MODEL §4).

Shares no code with the encodings: it uses only products, language
inclusion, the plan closure and :func:`synth.inference.observers.check`.

>>> from pathlib import Path
>>> import synth
>>> from synth.files.io import load_problem
>>> home = Path(synth.__file__).parent.parent / "examples" / "wheelchair"
>>> prob = load_problem(home / "problem.json")
>>> verify(prob, prob.plan).failures       # D = P: no dilution, and the guest's room leaks
('strict', 'stipulations')
"""

from __future__ import annotations

from dataclasses import dataclass

from synth.deadline import NO_DEADLINE, Deadline
from synth.model.closure import closure
from synth.inference.observers import CheckResult, check
from synth.model.ops import inclusion_witness, joint_steps, product
from synth.model.pgraph import PGraph
from synth.model.problem import Problem

__all__ = ["Verification", "verify", "trim_to_world"]


@dataclass(frozen=True)
class Verification:
    """``ok`` iff every condition of MODEL §4 holds; ``failures`` names the others.

    Conditions: ``cover`` (L(P) ∩ L(W) ⊆ L(D)), ``strict``
    (L(D) ∩ L(W) ⊋ L(P) ∩ L(W)), ``plausible`` (L(D) ∩ L(W) ⊆ L(P*), P* of the problem's solution concept,
    MODEL §2.1),
    ``stipulations`` (``check``), ``size`` (at most ``max_states`` vertices).
    """

    ok: bool
    failures: tuple[str, ...]
    check: CheckResult
    witnesses: dict


def verify(problem: Problem, D: PGraph, *, plausible: bool = False, allow_equal: bool = False,
           max_states: int | None = None, witnesses: bool = True,
           deadline: Deadline = NO_DEADLINE, first: int | None = None) -> Verification:
    """Verify D against every condition of MODEL §4; see :class:`Verification`.

    ``witnesses=False`` skips the executions behind each violated stream.
    Past ``deadline`` (a :class:`~synth.deadline.Deadline`) the check of the
    stipulations raises :class:`~synth.errors.Timeout`; ``first`` lets it stop at
    the first failing observer states (see :func:`~synth.inference.observers.check`).
    ``Verification.witnesses`` maps each condition that has one to an
    execution: the one D misses (``cover``), one of D beyond P (``strict``,
    when it holds), one outside P* (``plausible``).
    """
    W, P = problem.world, problem.plan
    failures = []
    found: dict = {}
    joint_p = product(P, W)
    joint_d = product(D, W)
    s = inclusion_witness(joint_p, D)
    if s is not None:
        failures.append("cover")
        found["cover"] = s
    if not allow_equal:
        s = inclusion_witness(joint_d, P)
        if s is None:
            failures.append("strict")
        else:
            found["strict"] = s
    if plausible:
        c = closure(W, problem.goal, problem.solution)
        s = inclusion_witness(joint_d, c.graph) if c.solvable else ()
        if s is not None:
            failures.append("plausible")
            found["plausible"] = s
    result = check(problem, D, witnesses=witnesses, deadline=deadline, first=first)
    if not result.ok:
        failures.append("stipulations")
    if max_states is not None and len(D.vertices) > max_states:
        failures.append("size")
    return Verification(not failures, tuple(failures), result, found)


def trim_to_world(W: PGraph, D: PGraph) -> PGraph:
    """D without the vertices and labels that no execution of L(W) ∩ L(D) uses.

    L(D') ∩ L(W) = L(D) ∩ L(W), and D' is a sub-graph of D.  The pairs of
    W ⊗ D are read off :func:`~synth.model.ops.joint_steps`, the traversal of
    :func:`~synth.model.ops.product`, without building the product.
    """
    if W.initial_type != D.initial_type:
        product(W, D)                      # raises the product's InputError
    used: dict = {}
    used_vertices = set()
    for (_, d), by in joint_steps(W, D):
        used_vertices.add(d)
        for (_, d2), xs in by.items():
            used.setdefault((d, d2), set()).update(xs)
    types = {d: D.types[d] for d in D.vertices if d in used_vertices}
    edges = [(d, d2, sorted(ls)) for (d, d2), ls in used.items()]
    initial = [d for d in D.initial if d in used_vertices]
    return PGraph.build(types, initial, edges)
