"""The input limits of docs/MODEL.md §5 and the checks that enforce them.

Whatever a file holds, reading it ends in a value or an
:class:`~synth.errors.InputError` naming the file, the key and (a prefix of)
the offending value, and a time limit ends it in a
:class:`~synth.errors.Timeout`.  The limits:

- JSON arrays and objects nest at most :data:`MAX_DEPTH` levels deep;
- an integer has at most :data:`MAX_INT_DIGITS` digits, in a file and in a
  formula (where a longer run of digits is a name only when quoted);
  ``NaN`` and ``Infinity`` are not JSON;
- a string is Unicode text: no lone surrogate (``"\\ud800"``);
- a stipulation has at most :data:`MAX_FORMULA_CHARS` characters, all of a
  problem's together at most :data:`MAX_STIPULATION_CHARS`, and a formula
  nests at most :data:`MAX_FORMULA_DEPTH` operators deep.

Functions
---------
read_document, check_document, check_formula_text, check_formula_depth, on_time,
short, member_key, key_text

>>> check_document({"edges": [["a", "b", "\\ud800"]]}, file="g.json")
Traceback (most recent call last):
...
synth.errors.InputError: g.json: edges[0][2]: a string holds a lone surrogate (U+D800), which is not Unicode text (got '\\ud800')
"""

from __future__ import annotations

import json
import math
import re
import time
from dataclasses import fields, is_dataclass
from typing import Any, Callable, Iterable, Iterator, Mapping, TypeVar

from synth.deadline import NO_DEADLINE, Deadline
from synth.errors import InputError

T = TypeVar("T")

__all__ = ["MAX_DEPTH", "MAX_INT_DIGITS", "MAX_FORMULA_CHARS", "MAX_STIPULATION_CHARS",
           "MAX_FORMULA_DEPTH", "SHOWN", "read_document", "check_document", "check_formula_text",
           "check_formula_depth", "on_time", "checked", "short", "member_key", "key_text"]

MAX_DEPTH = 32
MAX_INT_DIGITS = 12
MAX_FORMULA_CHARS = 10_000
MAX_STIPULATION_CHARS = 1_000_000
MAX_FORMULA_DEPTH = 100
SHOWN = 40               # characters of an offending value a message shows at most

_SURROGATE = re.compile("[\ud800-\udfff]")
_PLAIN = re.compile(r"[A-Za-z0-9_\-]+\Z")
_FORMULA_WORD = re.compile(r'"[^"]*"|[A-Za-z0-9_.]+')
_CHECK_EVERY = 8192      # nodes between two looks at the clock


# ----------------------------------------------------------------- messages

class _Text:
    """A value shown in a message by a given text (its repr, cut short)."""

    def __init__(self, text: str):
        self.text = text

    def __repr__(self) -> str:
        return self.text


class _Piece(str):
    """Literal text in :func:`_preview`'s work list (brackets, separators)."""


def _preview(value: object, limit: int) -> tuple[str, bool]:
    """(repr-like text of ``value``, whether it is whole), in bounded work and no recursion."""
    out: list[str] = []
    size = 0
    whole = True
    todo: list[object] = [value]
    while todo and size <= limit:
        item = todo.pop()
        if isinstance(item, _Piece):
            piece = str(item)
        elif isinstance(item, str):
            piece = repr(item[:limit + 1])
        elif isinstance(item, bool) or item is None or isinstance(item, float):
            piece = repr(item)
        elif isinstance(item, int) and item.bit_length() >= 200:
            piece = f"<an integer of about {int(math.log10(abs(item))) + 1} digits>"
            whole = False
        elif isinstance(item, int):
            piece = repr(item)
        elif isinstance(item, (Mapping, list, tuple)):
            is_map = isinstance(item, Mapping)
            opening, closing = ("{", "}") if is_map else ("[", "]") if isinstance(item, list) \
                else ("(", ",)" if len(item) == 1 else ")")
            entries: list[object] = []
            for k, entry in enumerate(item.items() if is_map else item):
                if k > limit:           # the text is cut before these would show
                    break
                if k:
                    entries.append(_Piece(", "))
                entries += [entry[0], _Piece(": "), entry[1]] if is_map else [entry]
            todo.append(_Piece(closing))
            todo.extend(reversed(entries))
            piece = opening
        else:
            piece = repr(item)[:limit + 1]
        out.append(piece)
        size += len(piece)
    text = "".join(out)
    if todo or size > limit:
        return text[:limit - 3] + "...", False
    return text, whole


def short(value: object, limit: int = 80) -> object:
    """``value`` itself when its repr is short, else a stand-in showing a prefix of it.

    Safe for values of any size or depth (no recursion, bounded work).

    >>> short(["a0", "o1"])
    ['a0', 'o1']
    >>> short("x" * 100)
    'xxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxx...
    >>> short([[[[["deep"]]]]], limit=8)
    [[[[[...
    """
    text, whole = _preview(value, limit)
    return value if whole else _Text(text)


def member_key(prefix: str | None, name: object) -> str:
    """The key of member ``name`` of the object at ``prefix``: ``vertices.a0``, ``groups["a b"]``.

    >>> member_key("vertices", "a0"), member_key("vertices", "a b"), member_key(None, "world")
    ('vertices.a0', 'vertices["a b"]', 'world')
    >>> member_key("edges", 3), member_key(None, 0)
    ('edges[3]', '[0]')
    """
    plain = isinstance(name, str) and _PLAIN.match(name)
    if prefix is None:
        return name if plain else f"[{json.dumps(name)}]"
    return f"{prefix}.{name}" if plain else f"{prefix}[{json.dumps(name)}]"


def key_text(path: tuple) -> str | None:
    """The key of a path of member names and list indices: ``("edges", 3, 2)`` → ``edges[3][2]``.

    >>> key_text(("edges", 3, 2)), key_text(()), key_text(("observer", "vertices", 0))
    ('edges[3][2]', None, 'observer.vertices[0]')
    """
    key = None
    for part in path:
        key = member_key(key, part)
    return key


# ----------------------------------------------------------------- JSON documents

class _Refused:
    """What the JSON decoder read in place of a value no file may hold."""

    def __init__(self, text: str, message: str):
        self.text = text
        self.message = message

    def __repr__(self) -> str:
        return repr(short(self.text, SHOWN))


def _parse_int(text: str) -> int | _Refused:
    digits = len(text) - text.startswith("-")
    if digits > MAX_INT_DIGITS:
        return _Refused(text, f"an integer has at most {MAX_INT_DIGITS} digits; this one has "
                              f"{digits}")
    return int(text)


def _parse_constant(text: str) -> _Refused:
    return _Refused(text, f"{text} is not a JSON value (numbers must be finite)")


def read_document(text: str, *, file: str | None = None,
                  object_pairs_hook: Callable | None = None,
                  deadline: Deadline = NO_DEADLINE) -> object:
    """The JSON value in ``text``, checked by :func:`check_document`.

    Raises
    ------
    InputError
        For text nested too deeply for the decoder (and what
        :func:`check_document` refuses); :class:`json.JSONDecodeError`
        propagates for text that is not JSON.

    >>> read_document('{"n": 1234567890123}', file="p.json")
    Traceback (most recent call last):
    ...
    synth.errors.InputError: p.json: n: an integer has at most 12 digits; this one has 13 (got '1234567890123')
    """
    try:
        doc = json.loads(text, object_pairs_hook=object_pairs_hook, parse_int=_parse_int,
                         parse_constant=_parse_constant)
    except RecursionError:
        raise InputError(f"the JSON is nested too deeply (at most {MAX_DEPTH} levels of arrays "
                         f"and objects)", file=file, value=short(text, SHOWN)) from None
    check_document(doc, file=file, deadline=deadline)
    return doc


def check_document(doc: object, *, file: str | None = None,
                   deadline: Deadline = NO_DEADLINE) -> None:
    """Refuse a JSON value that breaks a limit of MODEL §5, naming the key.

    Looks at every value once, without recursion: nesting deeper than
    :data:`MAX_DEPTH`, integers longer than :data:`MAX_INT_DIGITS` digits,
    ``NaN``/``Infinity``, strings (values or member names) with a lone
    surrogate.  Past ``deadline`` (a :class:`~synth.deadline.Deadline`) it raises
    :class:`~synth.errors.Timeout`.

    >>> deep = []
    >>> for _ in range(40):
    ...     deep = [deep]
    >>> check_document({"edges": deep})  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    synth.errors.InputError: edges[0]...[0]: arrays and objects nest at most 32 levels deep (got [[[[[[[[[[]]]]]]]]]])
    """
    limit = 10 ** MAX_INT_DIGITS
    todo: list[tuple[object, tuple, int]] = [(doc, (), 1)]
    seen = 0
    while todo:
        value, path, depth = todo.pop()
        seen += 1
        if deadline.limited and seen % _CHECK_EVERY == 0:
            deadline.check(f"reading {file or 'the input'}")
        if isinstance(value, str):
            _text(value, path, file)
        elif isinstance(value, _Refused):
            raise InputError(value.message, file=file, key=key_text(path), value=value)
        elif value is None or isinstance(value, (bool, float)):
            continue
        elif isinstance(value, int):
            if not -limit < value < limit:
                raise InputError(f"an integer has at most {MAX_INT_DIGITS} digits", file=file,
                                 key=key_text(path), value=short(value))
        # (list, tuple) first: the Mapping check is an ABC's, slow on a large world
        elif (array := isinstance(value, (list, tuple))) or isinstance(value, Mapping):
            if depth > MAX_DEPTH:
                raise InputError(f"arrays and objects nest at most {MAX_DEPTH} levels deep",
                                 file=file, key=key_text(path), value=short(value, SHOWN))
            members = enumerate(value) if array else value.items()
            for name, member in members:
                if isinstance(name, str):
                    _text(name, path, file)
                if type(member) is str:     # a leaf: checked here, not queued
                    if not member.isascii():
                        _text(member, path + (name,), file)
                else:
                    todo.append((member, path + (name,), depth + 1))


def _text(s: str, path: tuple, file: str | None) -> None:
    if s.isascii():             # no surrogate in ASCII: skip the search
        return
    bad = _SURROGATE.search(s)
    if bad:
        raise InputError(f"a string holds a lone surrogate (U+{ord(bad.group()):04X}), which is "
                         f"not Unicode text", file=file, key=key_text(path), value=short(s))


# ----------------------------------------------------------------- formulas

def check_formula_text(text: str) -> None:
    """Refuse a stipulation longer than :data:`MAX_FORMULA_CHARS` or with a too long number.

    A run of digits outside quotes (the ``k`` of ``atleast(k, S)``, or a name
    made of digits) has at most :data:`MAX_INT_DIGITS` digits; quote a longer
    name.  Raises an :class:`InputError` without file and key (the caller
    locates it).

    >>> check_formula_text("atleast(2, {a, b})")
    >>> check_formula_text("atmost(1234567890123, yard)")
    Traceback (most recent call last):
    ...
    synth.errors.InputError: a number in a formula has at most 12 digits (quote a name made of more digits) (got '1234567890123')
    """
    if len(text) > MAX_FORMULA_CHARS:
        raise InputError(f"a stipulation has at most {MAX_FORMULA_CHARS} characters; this one "
                         f"has {len(text)}", value=short(text, SHOWN))
    for word in _FORMULA_WORD.finditer(text):
        w = word.group()
        if len(w) > MAX_INT_DIGITS and w.isdigit() and w.isascii():
            raise InputError(f"a number in a formula has at most {MAX_INT_DIGITS} digits (quote "
                             f"a name made of more digits)", value=short(w, SHOWN))


def _children(formula: object) -> list:
    values = ([getattr(formula, f.name) for f in fields(formula)] if is_dataclass(formula)
              else list(getattr(formula, "__dict__", {}).values()))
    out = []
    for v in values:
        out += [x for x in v if is_dataclass(x)] if isinstance(v, tuple) else \
            [v] if is_dataclass(v) and not isinstance(v, type) else []
    return out


def check_formula_depth(formula: Any, text: str | None = None) -> None:
    """Refuse a formula whose operators nest more than :data:`MAX_FORMULA_DEPTH` deep.

    Walks the syntax tree (dataclasses holding their sub-formulas) without
    recursion; ``a & b & c`` is one operator, parentheses are none.  The
    error shows a prefix of ``text``, the formula as written, if given.

    >>> from synth.model.formula import parse
    >>> check_formula_depth(parse("not " * 100 + "a"))
    >>> check_formula_depth(parse("not " * 101 + "a"))
    Traceback (most recent call last):
    ...
    synth.errors.InputError: a formula nests at most 100 operators deep
    """
    todo = [(formula, 0)]
    while todo:
        f, depth = todo.pop()
        kids = _children(f)
        if kids and depth + 1 > MAX_FORMULA_DEPTH:
            raise InputError(f"a formula nests at most {MAX_FORMULA_DEPTH} operators deep",
                             **({} if text is None else {"value": short(text, SHOWN)}))
        todo.extend((k, depth + 1) for k in kids)


def on_time(deadline: Deadline | None, phase: str) -> None:
    """Raise :class:`~synth.errors.Timeout` for ``phase`` once ``deadline`` has passed
    (:meth:`synth.deadline.Deadline.check`; ``None``: no limit).

    >>> on_time(NO_DEADLINE, "loading")
    >>> on_time(Deadline(time.monotonic() - 1), "loading the problem")
    Traceback (most recent call last):
    ...
    synth.errors.Timeout: time limit reached while loading the problem
    """
    Deadline.of(deadline).check(phase)


def checked(items: Iterable[T], deadline: Deadline | None, phase: str,
            every: int = 4096) -> Iterator[T]:
    """``items``, with :func:`on_time` after every ``every`` of them, so that one long loop
    over a large input honours ``deadline`` while it runs (``Timeout`` for ``phase``).

    >>> list(checked(range(3), NO_DEADLINE, "writing"))
    [0, 1, 2]
    >>> list(checked(range(3), Deadline(time.monotonic() - 1), "writing", every=2))
    Traceback (most recent call last):
    ...
    synth.errors.Timeout: time limit reached while writing
    """
    deadline = Deadline.of(deadline)
    if not deadline.limited:
        yield from items
        return
    for n, x in enumerate(items, 1):
        if n % every == 0:
            deadline.check(phase)
        yield x
