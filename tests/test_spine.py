"""Spine numbering of D in the ``sat`` encoding (``encodings/sat.md``, family 3).

Without anchors, the ``sat`` model numbers the vertices that D's run on one long
execution of the plan (``Instance.spine``) visits in the order of their first
visit, and only the others breadth first.  Checked here: the spine is an
execution of L(P) ∩ L(W), a longest one when J is acyclic; every D whose
vertices are all reachable has exactly one numbering the model accepts (so no
D is lost and no symmetry is left), on enumerated valid D's and on larger
random ones over branching and cyclic plans; and the search gives the same
answers with and without the spine.
"""

from __future__ import annotations

import random
from collections import Counter

import networkx as nx

import synth.synthesis.divulged as divulged
from synth.bench.families import grid_problem
from synth.encodings.instance import build_instance
from synth.inference.verify import verify
from synth.model.ops import is_execution, product
from synth.synthesis.divulged import find_divulged

from .test_anchors import _accepts, _complete_d, _executions, _valid_ds
from .test_general_plans import general_problem
from .test_synthesis import reproducer, tiny_problem


def test_the_spine_is_a_longest_execution_of_the_plan():
    seen = Counter()
    for seed in range(80):
        problem = (tiny_problem, general_problem)[seed % 2](seed, "perfect", "divulged")
        inst = build_instance(problem)
        spine = inst.spine
        word = tuple(inst.events[e] for e in spine)
        assert is_execution(product(problem.plan, problem.world), word), reproducer(problem)
        J = inst.joint
        if J.acyclic:
            assert max(map(len, _executions(inst, len(J.states)))) == len(spine), reproducer(problem)
            seen["acyclic"] += 1
        else:
            # a shortest path to a state found last, so as far as any state is
            end = _state(J, spine)
            shorter = [w for w in _executions(inst, len(spine) - 1) if _state(J, w) == end]
            assert not shorter, reproducer(problem)
            distance, todo = {J.initial: 0}, [J.initial]
            for j in todo:                                  # breadth first
                for k in J.outgoing[j]:
                    if J.edges[k][2] not in distance:
                        distance[J.edges[k][2]] = distance[j] + 1
                        todo.append(J.edges[k][2])
            assert len(spine) == max(distance.values()), reproducer(problem)
            seen["cyclic"] += 1
        seen["long"] += len(spine) >= 3
    assert seen["acyclic"] >= 20 and seen["cyclic"] >= 10 and seen["long"] >= 10, seen


def _state(J, word):
    j = J.initial
    for e in word:
        j = next(j2 for k in J.outgoing[j] for _, x, j2 in [J.edges[k]] if x == e)
    return j


def _all_reachable(key) -> bool:
    types, edges = key
    graph = nx.DiGraph([(a, b) for a, _, b in edges])
    graph.add_nodes_from(range(len(types)))
    return nx.descendants(graph, 0) | {0} == set(range(len(types)))


def test_every_valid_d_has_exactly_one_spine_numbering():
    """Enumerated valid D's of tiny problems (at most three vertices), with a spare slot
    or none: exactly one placement of D's vertices satisfies the numbering."""
    seen = Counter()
    for seed in range(60):
        problem = tiny_problem(seed, "perfect", ("divulged", "executed")[seed % 2])
        inst = build_instance(problem)
        flags = dict(plausible=bool(seed % 3 == 0), allow_equal=True, spine=inst.spine)
        for key in _valid_ds(problem, flags["plausible"], True)[:4]:
            for spare in (0, 1):
                count = _accepts(inst, key, None, len(key[0]) + spare, flags, count=True)
                assert count == 1, reproducer(problem, D=key, spare=spare, count=count)
                seen[len(key[0])] += 1
                seen["spine off some vertex"] += _off_spine(inst, key) > 0
                seen["every vertex on the spine"] += _off_spine(inst, key) == 0
    assert seen[2] >= 20 and seen[3] >= 20 and seen["spine off some vertex"] >= 10, seen
    assert seen["every vertex on the spine"] >= 10, seen


def _off_spine(inst, key) -> int:
    """How many vertices of D the run on the spine does not visit."""
    edges = {(d, e): d2 for d, e, d2 in key[1]}
    d, visited = 0, {0}
    for e in inst.spine:
        d = edges[d, inst.events[e]]
        visited.add(d)
    return len(key[0]) - len(visited)


def test_larger_ds_over_branching_and_cyclic_plans_have_one_spine_numbering():
    """Random D's of 4–5 vertices that cover every plan (so the run on the spine exists),
    all vertices reachable: exactly one numbering, over acyclic and cyclic J."""
    rng = random.Random(5)
    seen = Counter()
    for seed in range(200):
        problem = general_problem(seed, "perfect", "divulged")
        inst = build_instance(problem)
        key = _complete_d(rng, inst, rng.randint(4, 5))
        if not _all_reachable(key):
            continue
        count = _accepts(inst, key, None, len(key[0]), dict(allow_equal=True, spine=inst.spine),
                         count=True)
        assert count == 1, reproducer(problem, D=key, count=count)
        seen["acyclic" if inst.joint.acyclic else "cyclic"] += 1
        seen["spine off some vertex"] += _off_spine(inst, key) > 0
    assert seen["acyclic"] >= 10 and seen["cyclic"] >= 5 and seen["spine off some vertex"] >= 10, \
        seen


GRIDS = ((3, 3, 0, 0, 2), (3, 3, 1, 0, 2), (3, 3, 2, 0, 2), (2, 4, 0, 0, 2), (4, 2, 1, 0, 1),
         (3, 3, 3, 2, 2), (3, 4, 0, 1, 2), (3, 3, 4, 0, 1), (4, 3, 5, 0, 2), (3, 3, 6, 3, 2))


def test_the_search_agrees_with_and_without_the_spine(monkeypatch):
    """Same status and size with the spine and breadth first alone: random problems of
    both scopes and two flag settings, and small grids (width, height, seed, walls,
    guarded cells) whose optima reach 8 vertices."""
    compared = Counter()
    problems = [((tiny_problem, general_problem)[seed % 2](
        seed, "perfect", ("divulged", "executed")[seed // 2 % 2]), flags)
        for seed in range(40) for flags in ((False, False), (True, True))]
    problems += [(grid_problem(w, h, seed=seed, walls=walls, guarded=guarded), (False, False))
                 for w, h, seed, walls, guarded in GRIDS]
    for problem, (plausible, allow_equal) in problems:
        got = {}
        for spine in (False, True):
            monkeypatch.setattr(divulged, "SPINE", spine)
            r = find_divulged(problem, max_states=8, explain=False, plausible=plausible,
                              allow_equal=allow_equal)
            got[spine] = (r.status, r.states if r.status == "found" else None)
            if r.status == "found":
                assert r.optimal and verify(problem, r.divulged, plausible=plausible,
                                            allow_equal=allow_equal).ok
        assert got[False] == got[True], reproducer(problem, got=got)
        compared[got[True][0]] += 1
        compared["at least 6 vertices"] += (got[True][1] or 0) >= 6
    assert compared["found"] >= 40 and compared["none"] >= 20, compared
    assert compared["at least 6 vertices"] >= 6, compared
