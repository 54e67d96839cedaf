"""Exceptions of synth.

One base, :class:`SynthError`; :class:`InputError` is every kind of bad input
(the CLI turns it into exit code 2 and a one-paragraph message, docs/MODEL.md
§6); :class:`Timeout` is a time limit that passed (``find-divulged`` answers
``unknown``, exit 3).

>>> e = InputError("not a vertex type", file="w.json", key="vertices.a0", value="ack")
>>> str(e)
"w.json: vertices.a0: not a vertex type (got 'ack')"
"""

from __future__ import annotations

__all__ = ["SynthError", "InputError", "FormulaError", "VerificationError", "Timeout",
           "located"]

_UNSET = object()
MAX_KEY = 120
MAX_VALUE = 200         # characters of the offending value's repr that an error shows


def located(message: str, *, file: str | None = None, key: str | None = None,
            value: object = _UNSET) -> str:
    """``message`` prefixed by ``file`` and ``key`` and followed by the offending ``value``.

    The one format of every error and warning about an input (docs/MODEL.md §6).  A
    key longer than :data:`MAX_KEY` characters is cut short, and so is a value whose
    repr is longer than :data:`MAX_VALUE` (a name of thousands of characters, say).
    Line breaks and other unprintable characters of the file name and the key are
    shown escaped, as the value's are by its repr: the message stays on one line.

    >>> located("not an event of the world or the plan", file="p.json", key="disclosure.fly",
    ...         value="fly")
    "p.json: disclosure.fly: not an event of the world or the plan (got 'fly')"
    >>> located("missing key 'goal'", file="p.json")
    "p.json: missing key 'goal'"
    >>> len(located("unknown key", key="k" * 5000))
    133
    >>> located("unknown name", value="9" * 5000 + "guest_S")[-12:]
    "9999999...')"
    >>> len(located("unknown name", value="9" * 5000))
    218
    """
    if key and len(key) > MAX_KEY:
        key = key[:MAX_KEY - 3] + "..."
    where = ": ".join(_escaped(p) for p in (file, key) if p)
    text = f"{where}: {message}" if where else message
    if value is not _UNSET:
        shown = repr(value)
        if len(shown) > MAX_VALUE:
            shown = shown[:MAX_VALUE - 5] + "...'" if isinstance(value, str) else \
                shown[:MAX_VALUE - 3] + "..."
        text += f" (got {shown})"
    return text


def _escaped(text: str) -> str:
    r"""``text`` with each character that is not printable (a line break, a control
    character) as its escape, so that a file name or key keeps the message on one line.

    >>> _escaped("wo\rld"), _escaped("édition")
    ('wo\\rld', 'édition')
    """
    if text.isprintable():
        return text
    return "".join(c if c.isprintable() else repr(c)[1:-1] for c in text)


class SynthError(Exception):
    """Base class of every error synth raises on purpose."""


class InputError(SynthError):
    """Bad input: names the file, the key and the offending value (MODEL §5)."""

    _UNSET = _UNSET

    def __init__(self, message: str, *, file: str | None = None, key: str | None = None,
                 value: object = _UNSET):
        self.message = message
        self.file = file
        self.key = key
        self.value = value
        super().__init__(str(self))

    def at(self, *, file: str | None = None, key_prefix: str | None = None) -> "InputError":
        """A copy located in ``file`` and with ``key_prefix`` put before the key."""
        key = self.key
        if key_prefix:
            key = key_prefix if not key else f"{key_prefix}.{key}"
        return type(self)(self.message, file=file or self.file, key=key, value=self.value)

    def __str__(self) -> str:
        return located(self.message, file=self.file, key=self.key, value=self.value)


#: Characters of a formula shown on each side of an error's column.
FORMULA_WINDOW = 60


def _window(text: str, column: int) -> tuple[str, int]:
    """The part of ``text`` around ``column`` (1-based) that an error shows, with "..."
    where it is cut, and the column's place in it (0-based)."""
    start = max(0, column - 1 - FORMULA_WINDOW)
    end = min(len(text), column - 1 + FORMULA_WINDOW)
    head = "..." if start else ""
    tail = "..." if end < len(text) else ""
    return head + text[start:end] + tail, len(head) + column - 1 - start


class FormulaError(InputError):
    """A malformed stipulation; ``column`` is 1-based (MODEL §3 grammar).

    The message shows the formula, or for a long one the part around the
    column (:data:`FORMULA_WINDOW` characters each side), once as the value
    and once with a caret under the column; ``text`` keeps it whole.

    >>> e = FormulaError("unexpected character '['", text="a & " * 500 + "[", column=2001)
    >>> len(str(e)) < 400, str(e).splitlines()[-1].index("^") == str(e).splitlines()[-2].index("[")
    (True, True)
    """

    def __init__(self, message: str, *, text: str = "", column: int | None = None,
                 file: str | None = None, key: str | None = None):
        self.text = text
        self.column = column
        shown = _window(text, column or 1)[0] if text else InputError._UNSET
        super().__init__(message, file=file, key=key, value=shown)

    def at(self, *, file: str | None = None, key_prefix: str | None = None) -> "FormulaError":
        key = self.key
        if key_prefix:
            key = key_prefix if not key else f"{key_prefix}.{key}"
        return FormulaError(self.message, text=self.text, column=self.column,
                            file=file or self.file, key=key)

    def __str__(self) -> str:
        base = super().__str__()
        if self.column is not None:
            base += f" at column {self.column}"
            if self.text:
                shown, at = _window(self.text, self.column)
                base += "\n    " + shown + "\n    " + " " * at + "^"
        return base


class VerificationError(SynthError):
    """A synthesised D failed the section 3 verification: a bug, never an answer."""


class Timeout(SynthError):
    """The time limit passed while ``phase`` ran (docs/MODEL.md §6: the answer is ``unknown``).

    >>> str(Timeout("loading the problem (stipulations[3])"))
    'time limit reached while loading the problem (stipulations[3])'
    """

    def __init__(self, phase: str):
        self.phase = phase
        super().__init__(f"time limit reached while {phase}")
