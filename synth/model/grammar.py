"""The parser of stipulations: the grammar of MODEL §3 (and ``later`` of §3.1)
read in one left-to-right pass over the tokens, and its error messages.

:func:`synth.model.formula.parse` is the entry point; it hands
:func:`parse_tokens` the constructors of its syntax tree (:class:`Nodes`), so
this module knows the grammar but not the tree, and imports nothing of
:mod:`synth.model.formula`.  A lexer (one regular expression) feeds a
shift-reduce loop with an explicit stack (one frame per open parenthesis,
:class:`_Frame`): there is no recursion and no limit on nesting depth.  At the
first unexpected token, :func:`_explain` writes one sentence and a column.

Classes
-------
Nodes

Functions
---------
parse_tokens
"""

from __future__ import annotations

import re
from typing import Callable, Iterator, NamedTuple

__all__ = ["KEYWORDS", "Nodes", "parse_tokens"]

#: The reserved words of the grammar.
KEYWORDS = frozenset({"true", "false", "any", "all", "only", "atleast", "atmost",
                      "exactly", "and", "or", "not", "later"})


class Nodes(NamedTuple):
    """The constructors the parser builds a formula with (the classes of
    :mod:`synth.model.formula`, in this order)."""

    const: Callable
    atom: Callable
    not_: Callable
    and_: Callable
    or_: Callable
    implies: Callable
    iff: Callable
    set_test: Callable
    count: Callable
    later: Callable


# ---------------------------------------------------------------------------
# The lexer, the parser states and the frames.


_TOKEN = re.compile(r"""\s*(?:
    (?P<IFF><->) | (?P<IMP>->) | (?P<OR_SYM>\|) | (?P<AND_SYM>&) | (?P<BANG>!) | (?P<TILDE>~)
  | (?P<LPAR>\() | (?P<RPAR>\)) | (?P<LBRACE>\{) | (?P<RBRACE>\}) | (?P<COMMA>,)
  | (?P<QNAME>"[^"]*") | (?P<WORD>[A-Za-z0-9_.]+) | (?P<ERROR>.) )""", re.X | re.S)

_KEYWORD_TYPE = {kw: kw.upper() + ("_KW" if kw in ("and", "or", "not") else "") for kw in KEYWORDS}
_KEYWORD_TERMINALS = frozenset(_KEYWORD_TYPE.values())
_NAME_TERMINALS = frozenset({"NAME", "INT", "QNAME"})
_OPERATORS = frozenset({"IFF", "IMP", "OR_SYM", "OR_KW", "AND_SYM", "AND_KW"})
_PUNCT = {"RPAR": "')'", "RBRACE": "'}'", "COMMA": "','", "LPAR": "'('", "LBRACE": "'{'"}
_SET_TYPES = {"ANY": "any", "ALL": "all", "ONLY": "only"}
_COUNT_TYPES = {"ATLEAST": "atleast", "ATMOST": "atmost", "EXACTLY": "exactly"}
_NOT_TYPES = frozenset({"BANG", "TILDE", "NOT_KW"})
_FORMULA_START = (_NAME_TERMINALS | _NOT_TYPES | {"LPAR", "TRUE", "FALSE"}
                  | set(_SET_TYPES) | set(_COUNT_TYPES))

# Parser states, each with the set of token types it accepts (for messages).
(_START, _OPERAND, _LATER_OPEN, _AFTER, _SET_LPAR, _COUNT_LPAR, _LATER_LPAR, _SET, _INT,
 _COMMA, _BRACE_NAME, _BRACE_AFTER, _SET_RPAR, _DONE) = range(14)
_ACCEPTS = {
    _START: _FORMULA_START | {"LATER"}, _OPERAND: _FORMULA_START, _LATER_OPEN: _FORMULA_START,
    _SET_LPAR: {"LPAR"}, _COUNT_LPAR: {"LPAR"}, _LATER_LPAR: {"LPAR"},
    _SET: _NAME_TERMINALS | {"LBRACE"}, _INT: {"INT"}, _COMMA: {"COMMA"},
    _BRACE_NAME: _NAME_TERMINALS, _BRACE_AFTER: {"COMMA", "RBRACE"}, _SET_RPAR: {"RPAR"},
    _DONE: {"$END"},
}
_TOP, _PAREN, _LATER = range(3)   # frame kinds


def _tokens(text: str) -> Iterator[tuple[str, str, int]]:
    """(type, text, position) of each token, then ``("$END", "", end)``.

    An ``ERROR`` token marks the first character that starts no token; the
    parser stops there (so a syntax error before it is reported first).
    """
    end = len(text.rstrip())
    for m in _TOKEN.finditer(text, 0, end):
        kind = m.lastgroup
        value, start = m.group(kind), m.start(kind)
        if kind == "WORD":
            kind = _KEYWORD_TYPE.get(value) or ("INT" if value.isdigit() else "NAME")
        yield kind, value, start
        if kind == "ERROR":
            return
    yield "$END", "", end


class _Frame:
    """One parenthesised level: the operands of each precedence level so far."""

    __slots__ = ("kind", "nodes", "iff", "imp", "or_", "and_", "nots")

    def __init__(self, kind: int, nodes: Nodes):
        self.kind = kind
        self.nodes = nodes
        self.iff: list = []
        self.imp: list = []
        self.or_: list = []
        self.and_: list = []
        self.nots = 0

    def close_and(self) -> None:
        a = self.and_
        self.or_.append(a[0] if len(a) == 1 else self.nodes.and_(tuple(a)))
        self.and_ = []

    def close_or(self) -> None:
        self.close_and()
        o = self.or_
        self.imp.append(o[0] if len(o) == 1 else self.nodes.or_(tuple(o)))
        self.or_ = []

    def close_imp(self) -> None:
        self.close_or()
        chain = self.imp
        f = chain[-1]
        for g in reversed(chain[:-1]):
            f = self.nodes.implies(g, f)
        self.iff.append(f)
        self.imp = []

    def close(self):
        self.close_imp()
        chain = self.iff
        f = chain[0]
        for g in chain[1:]:
            f = self.nodes.iff(f, g)
        return f


def parse_tokens(text: str, nodes: Nodes) -> tuple:
    """Parse ``text``, building the tree with ``nodes``.

    Returns ``(formula, None)``, or ``(None, (message, column))`` at the first
    error (``column`` 1-based).  :func:`synth.model.formula.parse` calls it and
    raises the error.

    One loop over the states of a shift-reduce automaton, with its six locals
    (the frame stack, the state, the lookahead, the ``later`` bound and the set
    being read): cut into a function per state, each would pass them all back
    and forth, so it stays one function of about 130 lines.
    """
    frame = _Frame(_TOP, nodes)
    frames = [frame]
    state = _START
    tokens = _tokens(text)
    lookahead = None
    later_k: int | None = None
    later_name = None    # position of a name read right after 'later(' (a bad k if ',' follows)
    set_kind = count_k = None
    set_names: list = []
    result = None
    while True:
        if lookahead is not None:
            tok, lookahead = lookahead, None
        else:
            tok = next(tokens)
        kind, value, pos = tok
        if state == _START or state == _OPERAND or state == _LATER_OPEN:
            if kind in _NAME_TERMINALS:
                if kind == "INT" and state == _LATER_OPEN:
                    lookahead = next(tokens)
                    if lookahead[0] == "COMMA":
                        later_k, lookahead, state = int(value), None, _OPERAND
                        continue
                later_name = pos if state == _LATER_OPEN else None
                operand = nodes.atom(value[1:-1] if kind == "QNAME" else value)
            elif kind in _NOT_TYPES:
                frame.nots += 1
                state = _OPERAND
                continue
            elif kind == "LPAR":
                frame = _Frame(_PAREN, nodes)
                frames.append(frame)
                state = _OPERAND
                continue
            elif kind == "TRUE" or kind == "FALSE":
                operand = nodes.const(kind == "TRUE")
            elif kind in _SET_TYPES:
                set_kind, state = _SET_TYPES[kind], _SET_LPAR
                continue
            elif kind in _COUNT_TYPES:
                set_kind, state = _COUNT_TYPES[kind], _COUNT_LPAR
                continue
            elif kind == "LATER" and state == _START:
                state = _LATER_LPAR
                continue
            else:
                break
        elif state == _AFTER:
            if kind == "AND_SYM" or kind == "AND_KW":
                pass
            elif kind == "OR_SYM" or kind == "OR_KW":
                frame.close_and()
            elif kind == "IMP":
                frame.close_or()
            elif kind == "IFF":
                frame.close_imp()
            elif kind == ("$END" if frame.kind == _TOP else "RPAR"):
                operand = frame.close()
                frames.pop()
                if frame.kind == _TOP:
                    return operand, None
                if frame.kind == _LATER:
                    result, state = nodes.later(operand, later_k), _DONE
                    continue
                frame = frames[-1]
            else:
                break
            if kind != "RPAR":
                state = _OPERAND
                later_name = None
                continue
        elif state == _SET_LPAR or state == _COUNT_LPAR or state == _LATER_LPAR:
            if kind != "LPAR":
                break
            if state == _LATER_LPAR:
                frame = _Frame(_LATER, nodes)
                frames.append(frame)
                state = _LATER_OPEN
            else:
                state = _SET if state == _SET_LPAR else _INT
            continue
        elif state == _INT:
            if kind != "INT":
                break
            count_k, state = int(value), _COMMA
            continue
        elif state == _COMMA:
            if kind != "COMMA":
                break
            state = _SET
            continue
        elif state == _SET or state == _BRACE_NAME:
            if kind in _NAME_TERMINALS:
                set_names.append(value[1:-1] if kind == "QNAME" else value)
                state = _SET_RPAR if state == _SET else _BRACE_AFTER
            elif kind == "LBRACE" and state == _SET:
                state = _BRACE_NAME
            else:
                break
            continue
        elif state == _BRACE_AFTER:
            if kind == "COMMA":
                state = _BRACE_NAME
            elif kind == "RBRACE":
                state = _SET_RPAR
            else:
                break
            continue
        elif state == _SET_RPAR:
            if kind != "RPAR":
                break
            names = tuple(set_names)
            set_names = []
            operand = (nodes.set_test(set_kind, names) if count_k is None
                       else nodes.count(set_kind, count_k, names))
            count_k = None
        else:   # _DONE: after the ')' that closes later(...)
            if kind != "$END":
                break
            return result, None
        # An operand is complete: the pending negations apply to it, then it
        # joins the conjunction being built.
        for _ in range(frame.nots):
            operand = nodes.not_(operand)
        frame.nots = 0
        frame.and_.append(operand)
        state = _AFTER
    return None, _explain(text, tok, state, frames, later_name)


# ---------------------------------------------------------------------------
# Error messages: one sentence and a column.

def _expected(state: int, frames: list, later_name) -> frozenset:
    """The token types the parser accepts in ``state``."""
    if state != _AFTER:
        return frozenset(_ACCEPTS[state])
    closer = "$END" if frames[-1].kind == _TOP else "RPAR"
    return _OPERATORS | {closer} | ({"COMMA"} if later_name is not None else set())


def _expected_text(expected: frozenset) -> str:
    if "NAME" in expected and "LPAR" in expected:
        return "a formula"
    if "NAME" in expected and "LBRACE" in expected:
        return "a set"
    if "NAME" in expected:
        return "a name"
    if expected == {"INT"}:
        return "a number"
    parts = []
    if expected & _OPERATORS:
        parts.append("an operator")
    parts += [_PUNCT[t] for t in ("RPAR", "RBRACE", "COMMA", "LPAR", "LBRACE") if t in expected]
    if "$END" in expected:
        parts.append("the end of the formula")
    return " or ".join(parts)


def _context(tokens: list) -> str:
    """The text just before an error, e.g. ``only(`` or ``atleast(2,``."""
    if not tokens:
        return ""
    last = tokens[-1]
    if last[0] == "LPAR" and len(tokens) >= 2 and tokens[-2][0] in _KEYWORD_TERMINALS:
        return f"{tokens[-2][1]}("
    if (last[0] == "COMMA" and len(tokens) >= 4 and tokens[-2][0] == "INT"
            and tokens[-3][0] == "LPAR" and tokens[-4][0] in _KEYWORD_TERMINALS):
        return f"{tokens[-4][1]}({tokens[-2][1]},"
    return last[1]


def _unclosed(tokens: list):
    """The innermost bracket token that is still open after ``tokens``."""
    stack = []
    for tok in tokens:
        if tok[0] in ("LPAR", "LBRACE"):
            stack.append(tok)
        elif tok[0] in ("RPAR", "RBRACE") and stack:
            stack.pop()
    return stack[-1] if stack else None


def _lexical(text: str, pos: int) -> tuple[str, int]:
    char, nxt = text[pos], text[pos + 1:pos + 2]
    if char == '"':
        return "unterminated quoted name (no closing '\"')", pos + 1
    if char == "-" and nxt.isdigit():
        return "unexpected '-': a count is a non-negative integer", pos + 1
    if char == "-":
        return "unexpected '-' (did you mean '->'?)", pos + 1
    if char == "<":
        return "unexpected '<' (did you mean '<->'?)", pos + 1
    return f"unexpected character {char!r}", pos + 1


def _explain(text: str, tok: tuple, state: int, frames: list, later_name) -> tuple[str, int]:
    """A one-sentence message and a 1-based column for the unexpected token ``tok``."""
    kind, value, pos = tok
    if kind == "ERROR":
        return _lexical(text, pos)
    expected = _expected(state, frames, later_name)
    tokens = [t for t in _tokens(text) if t[2] < pos and t[0] not in ("$END", "ERROR")]
    open_tok = _unclosed(tokens)
    if kind == "LATER" and "LPAR" in expected and "NAME" in expected:
        if any(f.kind == _LATER for f in frames):
            return "later(...) cannot be nested", pos + 1
        return ("later(...) wraps a whole stipulation: it cannot be combined with other "
                "formulas (write two stipulations)"), pos + 1
    if state == _DONE and not (kind in ("RPAR", "RBRACE") and open_tok is None):
        return ("later(...) wraps a whole stipulation: nothing can follow its closing ')' "
                "(write two stipulations)"), pos + 1
    if kind == "COMMA" and later_name is not None:
        return ("the step bound k of later(k, φ) must be a non-negative integer",
                later_name + 1)
    what = _expected_text(expected)
    ctx = _context(tokens)
    if kind == "$END":
        closer = {"LPAR": "RPAR", "LBRACE": "RBRACE"}.get(open_tok[0]) if open_tok else None
        if closer in expected and not (expected & _NAME_TERMINALS):
            return f"unclosed {open_tok[1]!r}: missing {_PUNCT[closer]}", open_tok[2] + 1
        got = "unexpected end of formula"
    elif kind in _KEYWORD_TERMINALS and expected & _NAME_TERMINALS:
        return f"{value!r} is a reserved word; write \"{value}\" to use it as a name", pos + 1
    elif kind in ("RPAR", "RBRACE") and open_tok is None:
        return f"unmatched {value!r}", pos + 1
    else:
        got = f"unexpected {value!r}"
    if kind == "COMMA" and expected == {"RPAR"}:
        return (f"{got}: expected ')' after {ctx!r} (write several names as a set, "
                "{a, b})"), pos + 1
    if expected == {"LPAR"} and tokens and tokens[-1][0] in _KEYWORD_TERMINALS:
        kw = tokens[-1][1]
        return (f"{got}: expected '(' after {kw!r} (a reserved word; write \"{kw}\" "
                f"to use it as a name)"), pos + 1
    if ctx and not expected & _OPERATORS:
        return f"{got}: expected {what} after {ctx!r}", pos + 1
    return f"{got}: expected {what}", pos + 1
