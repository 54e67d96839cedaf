"""The answer of ``find_divulged`` (MODEL §4, §6): :class:`Result` and its JSON.

Also importable from :mod:`synth.synthesis.divulged`.
"""

from __future__ import annotations

from dataclasses import dataclass

from synth.model.json_form import pgraph_to_json
from synth.model.pgraph import PGraph
from synth.status import Status

__all__ = ["Result"]


@dataclass(frozen=True)
class Result:
    """The answer of :func:`~synth.synthesis.divulged.find_divulged` (MODEL §4, §6).

    ``status`` is ``found``, ``none`` or ``unknown``.  ``states`` is the size
    of D (found) or of the smallest verified D known (unknown); ``optimal``
    means no D with one fewer vertex exists; ``within`` is, for ``none``, the
    vertex bound it was proven for or ``"any"``; ``impossible_below``: no D
    with fewer vertices exists.  ``explanation`` (for ``none``): a smallest
    set of (stipulation, where) that cannot hold together.
    """

    status: Status
    states: int | None
    optimal: bool
    divulged: PGraph | None
    within: int | str | None
    encoding: str
    seconds: float
    verified: bool
    impossible_below: int = 1
    explanation: tuple = ()
    steps: tuple = ()
    message: str = ""
    certified: bool | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "status", Status(self.status))

    def to_json(self) -> dict:
        return {
            "status": self.status,
            "states": self.states,
            "optimal": self.optimal,
            "divulged": None if self.divulged is None else pgraph_to_json(self.divulged),
            "within": self.within,
            "encoding": self.encoding,
            "seconds": round(self.seconds, 4),
            "verified": self.verified,
            "impossible_below": self.impossible_below,
            "explanation": [dict(e) for e in self.explanation],
            "steps": [dict(s) for s in self.steps],
            "message": self.message,
            "certified": self.certified,
        }
