"""One bounded model's search for a D that passes (MODEL §4): solve, decode, cut
unfounded reachability, trim to L(W), verify, and refine.

:class:`CandidateSearch` runs on a model built by ``find_divulged``'s run
(:mod:`synth.synthesis.divulged`): a candidate that fails its stipulations
is cut out by stream cuts (the perfect observer, CEGAR: at most
:func:`cuts_per_round` per round, chosen by :func:`independent_streams`),
one that fails in hindsight by the exact constraints of its violated pairs of
streams (:func:`add_hindsight_cuts`), and an exact model short of knowledge
slots asks for more (``Outcome.GROW``).
"""

from __future__ import annotations

from synth.encodings.instance import to_pgraph
from synth.errors import VerificationError
from synth.inference.hindsight import hindsight_violations
from synth.inference.verify import trim_to_world, verify
from synth.model.json_form import pgraph_to_json
from synth.synthesis.search import Outcome
from synth.text import plural

__all__ = ["MAX_CUTS_PER_ROUND", "CUT_CHOICE", "WIDE_MODEL", "WIDE_CUTS", "CandidateSearch",
           "cuts_per_round", "independent_streams", "add_hindsight_cuts"]

MAX_CUTS_PER_ROUND = 4    # stream cuts added per rejected candidate (shortest streams first)
#: The check of a rejected candidate looks for up to MAX_CUTS_PER_ROUND ×
#: CUT_CHOICE failing observer states, so that the cuts can skip streams that
#: extend another chosen one by observations alone (:func:`independent_streams`).
CUT_CHOICE = 4
#: On models of WIDE_MODEL vertex slots or more, WIDE_CUTS stream cuts per rejected
#: candidate (:func:`cuts_per_round`): there each solve costs several checks, so fewer,
#: larger rounds pay (``encodings/sat.md``, *Perfect observer*).
WIDE_MODEL = 9
WIDE_CUTS = 8


class CandidateSearch:
    """Solve, decode, cut unfounded reachability, verify; refine (stream cuts) or ask for slots."""

    def __init__(self, run, enc, streams: list, slots: dict):
        self.r, self.enc, self.streams, self.slots = run, enc, streams, slots

    def close(self) -> None:
        self.enc.close()

    def run(self, n, stipulations=None) -> tuple:
        """(FOUND, D) | (NONE, None) | (UNKNOWN, None) | (GROW, None) for exactly n
        vertices (:class:`~synth.synthesis.search.Outcome`).

        ``n`` None: at most N.  ``stipulations`` (indices) switches only those
        on.  GROW: the exact model needs more knowledge slots (``slots``
        has been raised; rebuild the model).
        """
        run, enc, problem = self.r, self.enc, self.r.present
        sub = problem if stipulations is None else problem.with_(
            stipulations=tuple(problem.stipulations[i] for i in stipulations))
        later = run.problem if stipulations is None else run.problem.with_(
            stipulations=tuple(run.problem.stipulations[i] for i in stipulations))
        keys = None if stipulations is None else \
            [k for k in enc.selectors if k[0] in stipulations]
        relax = False
        # refining by stream cuts: the check of a failing candidate may stop at the
        # failing observer states whose streams it cuts (the first, shortest ones)
        cegar = problem.observer.perfect and not run.exact
        cuts = cuts_per_round(enc.N)
        while True:
            if run.timed_out():
                return Outcome.UNKNOWN, None
            if keys is not None:
                keys = [k for k in enc.selectors if k[0] in stipulations]
            r = enc.solve(n, keys, run.deadline, **({"relax": True} if relax else {}))
            if r is False and run.exact and not relax and enc.overflow_in_core():
                relax = True             # exact is unsat, but maybe only for want of slots
                continue
            if r is not True:
                return Outcome.of(r), None
            D = enc.decode()
            if enc.cut_unfounded(D):
                continue
            G = trim_to_world(problem.world, to_pgraph(run.inst, D))
            ver = verify(sub, G, plausible=run.plausible, allow_equal=run.allow_equal,
                         witnesses=False, deadline=run.deadline,
                         first=cuts * CUT_CHOICE if cegar else None)
            if ver.ok and run.decoy:
                from synth.inference.decoy import is_decoy
                if not is_decoy(problem.world, G, problem.goal, problem.solution):
                    raise VerificationError(f"encoding {enc.name} produced a D that is no "
                                            f"decoy cover: {pgraph_to_json(G)}")
            late = hindsight_violations(later, G) if ver.ok and run.hindsight else ()
            if late:
                add_hindsight_cuts(enc, late, later.stipulations, run.hindsight_cuts,
                                   numbering=stipulations)
                where = f"n={n}" if n is not None else f"n≤{enc.N}"
                run.say(f"{where}: candidate fails {plural(len(late), 'estimate')} in "
                        f"hindsight; {plural(len(run.hindsight_cuts), 'hindsight cut')}")
                continue
            if ver.ok:
                return Outcome.FOUND, G
            if relax and ver.failures == ("stipulations",):
                # The relaxation's D has an observer state without a slot, and it
                # fails there.  More slots where it overflowed, and the exact cut of
                # each violated stream (so that this D never comes back: the loop ends).
                for c, i, x, c2 in enc.overflowing():
                    self.slots[c2] = self.slots.get(c2, 1) + 1
                for s in dict.fromkeys(x.stream for x in ver.check.violations):
                    if s not in self.streams:
                        self.streams.append(s)
                return Outcome.GROW, None
            if cegar and ver.failures == ("stipulations",):
                new = list(dict.fromkeys(x.stream for x in ver.check.violations))
                for s in independent_streams(new, cuts, run.inst.observation_images):
                    if run.timed_out():
                        break
                    if s not in self.streams:
                        self.streams.append(s)
                    enc.add_stream(s)
                where = f"n={n}" if n is not None else f"n≤{enc.N}"
                run.say(f"{where}: candidate violates {plural(len(new), 'estimate')} "
                        f"(the check stops at {cuts * CUT_CHOICE}); "
                        f"{plural(len(enc.streams), 'stream cut')}")
                continue
            raise VerificationError(
                f"encoding {enc.name} produced a D that fails {', '.join(ver.failures)}: "
                f"{pgraph_to_json(G)}")

    def run_with(self, stipulations, deadline=None):
        return self.run(None, stipulations)[0].answer()



def cuts_per_round(capacity: int) -> int:
    """Stream cuts per rejected candidate on a model of ``capacity`` vertex slots:
    MAX_CUTS_PER_ROUND, or WIDE_CUTS from WIDE_MODEL slots on.

    >>> cuts_per_round(8), cuts_per_round(9)
    (4, 8)
    """
    return WIDE_CUTS if capacity >= WIDE_MODEL else MAX_CUTS_PER_ROUND


def independent_streams(streams: list, k: int, observations) -> list:
    """Up to ``k`` of ``streams`` (shortest first, as the check lists them) to cut:
    first those that do not extend another chosen one by ``observations``
    (images) alone, then, while fewer than ``k``, the rest in order.

    After a stream x the robot has acted; an observation o that follows only
    selects which of the pairs behind the estimate go on, so when x and x·o
    are both violated they mostly fail for one reason, and a second cut for
    x·o is mostly wasted.  An extension with an action in it reaches a new
    choice of D and is kept.

    >>> obs = {"ok", "bump"}
    >>> independent_streams([("a",), ("b",), ("a", "ok"), ("c", "d"), ("b", "x")], 3, obs)
    [('a',), ('b',), ('c', 'd')]
    >>> independent_streams([("a",), ("a", "ok"), ("a", "ok", "b"), ("c",)], 3, obs)
    [('a',), ('a', 'ok', 'b'), ('c',)]
    >>> independent_streams([("a",), ("a", "ok"), ("a", "bump")], 2, obs)
    [('a',), ('a', 'ok')]
    """
    chosen: list = []
    for s in streams:
        if len(chosen) < k and not any(s[:len(c)] == c and set(s[len(c):]) <= observations
                                       for c in chosen):
            chosen.append(s)
    rest = [s for s in streams if s not in chosen]
    return chosen + rest[:k - len(chosen)]


def add_hindsight_cuts(enc, violations, stipulations, cuts: list, numbering=None) -> None:
    """Cut each violation in hindsight (``hindsight_violations``) out of ``enc`` by the
    exact constraint of its pair of streams, and record the cut in ``cuts`` (to be
    added again to a rebuilt model).  ``stipulations`` are those the violations were
    found with; ``numbering[j]`` is the problem's index of the j-th (default: j), so
    that each cut sits under its own stipulation's selector."""
    index = dict(zip(map(id, stipulations),
                     range(len(stipulations)) if numbering is None else numbering))
    for v in violations:
        cut = (index[id(v.stipulation)], v.earlier_stream, v.stream)
        if cut not in cuts:
            cuts.append(cut)
        enc.add_hindsight(*cut)
