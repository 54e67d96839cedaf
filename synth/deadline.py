"""A time limit as a value (docs/MODEL.md §6: past it, the answer is ``unknown``).

A :class:`Deadline` is a :func:`time.monotonic` end, or none (no limit).  Every
phase that can run long asks it: :meth:`Deadline.expired`, or
:meth:`Deadline.check`, which raises :class:`synth.errors.Timeout` naming the
phase; the solver wrappers give their solvers :meth:`Deadline.remaining`.

>>> Deadline.after(None).expired(), Deadline.after(None).remaining()
(False, None)
>>> Deadline(time.monotonic() - 1).check("loading the problem")
Traceback (most recent call last):
...
synth.errors.Timeout: time limit reached while loading the problem
"""

from __future__ import annotations

import time
from dataclasses import dataclass

from synth.errors import Timeout

__all__ = ["Deadline", "NO_DEADLINE"]


@dataclass(frozen=True)
class Deadline:
    """The end of a time limit: a :func:`time.monotonic` value, or ``None`` (no limit).

    Each method looks at the clock once, so that a test clock that ticks per
    look sees one tick per question.
    """

    end: float | None = None

    @classmethod
    def after(cls, seconds: float | None) -> "Deadline":
        """A deadline ``seconds`` from now; ``None``: no limit."""
        return cls(None if seconds is None else time.monotonic() + seconds)

    @classmethod
    def of(cls, value: "Deadline | None") -> "Deadline":
        """``value`` itself, or :data:`NO_DEADLINE` for ``None`` (what a solver model's
        ``solve(..., deadline=None)`` means); a ``TypeError`` for anything else, such as a
        bare float.

        >>> Deadline.of(None) == NO_DEADLINE, Deadline.of(Deadline(3.0))
        (True, Deadline(end=3.0))
        """
        if value is None:
            return NO_DEADLINE
        if not isinstance(value, Deadline):
            raise TypeError(f"a deadline is a Deadline or None, not {type(value).__name__}")
        return value

    @property
    def limited(self) -> bool:
        """Whether there is a limit at all."""
        return self.end is not None

    def remaining(self) -> float | None:
        """Seconds left (0.0 once passed); ``None`` without a limit."""
        if self.end is None:
            return None
        return max(0.0, self.end - time.monotonic())

    def expired(self) -> bool:
        """Whether the limit has passed (never, without one)."""
        return self.end is not None and time.monotonic() > self.end

    def check(self, phase: str) -> None:
        """Raise :class:`~synth.errors.Timeout` for ``phase`` once the limit has passed."""
        if self.expired():
            raise Timeout(phase)

    def child(self, seconds: float | None = None, *, fraction: float | None = None) -> "Deadline":
        """The deadline of a phase: ``seconds`` from now, or ``fraction`` of what is
        left, and never past this one.

        >>> Deadline.after(None).child(None) == NO_DEADLINE
        True
        >>> Deadline.after(None).child(fraction=0.5) == NO_DEADLINE
        True
        """
        if seconds is not None and fraction is not None:
            raise ValueError("a child deadline takes seconds or a fraction, not both")
        now = time.monotonic()
        if fraction is not None:
            if not 0 <= fraction <= 1:
                raise ValueError("a fraction is between 0 and 1")
            if self.end is None:
                return self
            return Deadline(now + fraction * max(0.0, self.end - now))
        if seconds is None:
            return self
        end = now + seconds
        return Deadline(end if self.end is None else min(end, self.end))

    def extended(self, seconds: float) -> "Deadline":
        """``seconds`` past this limit, or past now if it has passed already (the
        grace of a last step); still no limit without one."""
        if self.end is None:
            return self
        return Deadline(max(time.monotonic(), self.end) + seconds)


#: No time limit.
NO_DEADLINE = Deadline(None)
