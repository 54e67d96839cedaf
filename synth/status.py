"""The status of an answer (docs/MODEL.md §6): ``found``, ``none`` or ``unknown``.

>>> Status.FOUND == "found", Status("none") is Status.NONE, Status.UNKNOWN
(True, True, 'unknown')
>>> import json; json.dumps({"status": Status.FOUND})
'{"status": "found"}'
"""

from __future__ import annotations

from enum import StrEnum

__all__ = ["Status"]


class Status(StrEnum):
    """What a search answers.  A ``str``: it equals, hashes, formats and serialises as
    its value, so the JSON, the CLI's maps from status to exit code and
    ``result.status == "found"`` are as they were.

    Its ``repr`` is the value's too (``'found'``, not ``<Status.FOUND: 'found'>``), so
    that the examples in the docs that print ``(result.status, …)`` read as before.
    """

    FOUND = "found"
    NONE = "none"
    UNKNOWN = "unknown"

    def __repr__(self) -> str:
        return repr(self.value)
