"""Words in messages: counts with the right number (``1 vertex``, ``2 vertices``)."""

from __future__ import annotations

__all__ = ["plural"]

_IRREGULAR = {"vertex": "vertices"}


def plural(count: int, noun: str, nouns: str | None = None) -> str:
    """``count`` followed by ``noun``, in the plural unless ``count`` is 1.

    The plural is ``nouns`` if given, else the known irregular one
    (``vertex`` → ``vertices``), else ``noun + "s"``.

    Examples
    --------
    >>> plural(1, "vertex"), plural(2, "vertex"), plural(0, "violation")
    ('1 vertex', '2 vertices', '0 violations')
    >>> plural(1, "stream cut"), plural(3, "run", "runs")
    ('1 stream cut', '3 runs')
    """
    if count == 1:
        return f"{count} {noun}"
    return f"{count} {nouns or _IRREGULAR.get(noun, noun + 's')}"
