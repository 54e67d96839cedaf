"""Stipulation formulas: the grammar and semantics of MODEL §3.

A stipulation is a formula over the estimate E, a set of world vertices.
Lowest precedence first: ``<->`` (a chain, grouped to the left), ``->``
(right-associative), ``|``/``or``, ``&``/``and``, the unary ``!``/``~``/``not``,
then the atoms ``true``, ``false``, a NAME, ``( formula )``, ``any(S)``,
``all(S)``, ``only(S)``, ``atleast(k, S)``, ``atmost(k, S)`` and
``exactly(k, S)``, where a set S is a NAME or ``{NAME, NAME, ...}``.  A NAME is
``[A-Za-z0-9_.]+`` or a double-quoted string; the keywords are reserved, so a
vertex called like one is written quoted (``"only"``).

A NAME is a world vertex (true iff it is in E) or a group (true iff E meets
it).  ``any(S)``: E ∩ S ≠ ∅; ``all(S)``: S ⊆ E; ``only(S)``: E ⊆ S;
``atleast(k, S)``: |E ∩ S| ≥ k, and likewise ``atmost`` and ``exactly``.

Classes
-------
Formula, Const, Atom, Not, And, Or, Implies, Iff, SetTest, Count

Functions
---------
parse, members, check_names

>>> f = parse("any(yard) -> only(yard)")
>>> f
Implies(left=SetTest(kind='any', names=('yard',)), right=SetTest(kind='only', names=('yard',)))
>>> groups = {"yard": frozenset({"B", "F"})}
>>> f.evaluate(frozenset({"B", "F"}), groups), f.evaluate(frozenset({"B", "K"}), groups)
(True, False)
>>> str(parse("not a & b | c -> d"))
'(not a & b) | c -> d'
>>> sorted(parse('atleast(2, {M, "only", K.1})').names())
['K.1', 'M', 'only']
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Iterable, Mapping

import lark
from lark import Lark, Transformer, v_args
from lark.exceptions import LarkError, UnexpectedCharacters, UnexpectedInput, UnexpectedToken

from synth.errors import FormulaError, InputError

__all__ = ["Formula", "Const", "Atom", "Not", "And", "Or", "Implies", "Iff",
           "SetTest", "Count", "parse", "members", "check_names", "predicate", "KEYWORDS"]

#: The reserved words of the grammar.
KEYWORDS = frozenset({"true", "false", "any", "all", "only", "atleast", "atmost",
                      "exactly", "and", "or", "not"})
SET_KINDS = ("any", "all", "only")
COUNT_KINDS = ("atleast", "atmost", "exactly")

_BARE_NAME = re.compile(r"[A-Za-z0-9_.]+")
_EMPTY_GROUPS: Mapping[str, frozenset] = {}

# Binding strength of each node kind, used to decide where ``__str__`` needs
# parentheses (higher binds tighter).
_IFF, _IMP, _OR, _AND, _NOT, _ATOM = range(6)


def _name_text(name: str) -> str:
    """``name`` as it is written in a formula: bare when it can be, else quoted."""
    if _BARE_NAME.fullmatch(name) and name not in KEYWORDS:
        return name
    return f'"{name}"'


def _check_name(name: object) -> None:
    if not isinstance(name, str):
        raise TypeError(f"a name must be a string, not {type(name).__name__}")
    if '"' in name:
        raise ValueError(f"a name cannot contain '\"': {name!r}")


class _Names(tuple):
    """The ``names`` field of :class:`SetTest` and :class:`Count`.

    A plain tuple of strings that can also be called, so that ``f.names()``
    returns the frozenset of names like on every other :class:`Formula`.
    """

    __slots__ = ()

    def __call__(self) -> frozenset[str]:
        return frozenset(self)


def _set_text(names: tuple[str, ...]) -> str:
    if len(names) == 1:
        return _name_text(names[0])
    return "{" + ", ".join(_name_text(n) for n in names) + "}"


def members(names: Iterable[str], groups: Mapping[str, Iterable]) -> frozenset:
    """The vertices a set of names stands for.

    A group name contributes its members, any other name the vertex itself.

    >>> sorted(members(["yard", "L"], {"yard": {"B", "F"}}))
    ['B', 'F', 'L']
    """
    out: set = set()
    for n in names:
        if n in groups:
            out.update(groups[n])
        else:
            out.add(n)
    return frozenset(out)


class Formula:
    """A stipulation formula (MODEL §3); the subclasses are frozen dataclasses."""

    __slots__ = ()
    _prec = _ATOM

    def names(self) -> frozenset[str]:
        """Every NAME the formula uses."""
        raise NotImplementedError

    def evaluate(self, estimate: frozenset, groups: Mapping[str, frozenset] = _EMPTY_GROUPS) -> bool:
        """Whether the formula holds on the estimate E (a set of world vertices).

        A name in ``groups`` is a group, any other name a vertex.
        """
        raise NotImplementedError

    def _wrap(self, limit: int) -> str:
        """``str(self)``, parenthesised when it binds less tightly than ``limit``."""
        text = str(self)
        return f"({text})" if self._prec < limit else text


@dataclass(frozen=True)
class Const(Formula):
    """``true`` or ``false``."""

    value: bool

    def names(self) -> frozenset[str]:
        return frozenset()

    def evaluate(self, estimate, groups=_EMPTY_GROUPS) -> bool:
        return bool(self.value)

    def __str__(self) -> str:
        return "true" if self.value else "false"


@dataclass(frozen=True)
class Atom(Formula):
    """A NAME: ``name ∈ E`` for a vertex, ``E ∩ group ≠ ∅`` for a group."""

    name: str

    def __post_init__(self) -> None:
        _check_name(self.name)

    def names(self) -> frozenset[str]:
        return frozenset((self.name,))

    def evaluate(self, estimate, groups=_EMPTY_GROUPS) -> bool:
        if self.name in groups:
            return not estimate.isdisjoint(groups[self.name])
        return self.name in estimate

    def __str__(self) -> str:
        return _name_text(self.name)


@dataclass(frozen=True)
class Not(Formula):
    """Negation: ``not arg``."""

    arg: Formula
    _prec = _NOT

    def names(self) -> frozenset[str]:
        return self.arg.names()

    def evaluate(self, estimate, groups=_EMPTY_GROUPS) -> bool:
        return not self.arg.evaluate(estimate, groups)

    def __str__(self) -> str:
        return "not " + self.arg._wrap(_NOT)


class _NAry(Formula):
    __slots__ = ()
    _op = ""
    _unit = True

    def __post_init__(self) -> None:
        object.__setattr__(self, "args", tuple(self.args))

    def names(self) -> frozenset[str]:
        return frozenset().union(*(a.names() for a in self.args))

    def __str__(self) -> str:
        if not self.args:
            return str(Const(self._unit))
        if len(self.args) == 1:
            return str(self.args[0])
        # A nested node of the same kind keeps its parentheses, so that the
        # text parses back to the same tree; `&` inside `|` is bracketed too,
        # for the reader.
        return f" {self._op} ".join(a._wrap(_NOT) for a in self.args)

    def _wrap(self, limit: int) -> str:
        if len(self.args) == 1:
            return self.args[0]._wrap(limit)
        if not self.args:
            return str(self)
        return super()._wrap(limit)


@dataclass(frozen=True)
class And(_NAry):
    """Conjunction of ``args`` (true when empty)."""

    args: tuple[Formula, ...]
    _prec = _AND
    _op = "&"
    _unit = True

    def evaluate(self, estimate, groups=_EMPTY_GROUPS) -> bool:
        return all(a.evaluate(estimate, groups) for a in self.args)


@dataclass(frozen=True)
class Or(_NAry):
    """Disjunction of ``args`` (false when empty)."""

    args: tuple[Formula, ...]
    _prec = _OR
    _op = "|"
    _unit = False

    def evaluate(self, estimate, groups=_EMPTY_GROUPS) -> bool:
        return any(a.evaluate(estimate, groups) for a in self.args)


@dataclass(frozen=True)
class Implies(Formula):
    """``left -> right``, that is ``not left or right``."""

    left: Formula
    right: Formula
    _prec = _IMP

    def names(self) -> frozenset[str]:
        return self.left.names() | self.right.names()

    def evaluate(self, estimate, groups=_EMPTY_GROUPS) -> bool:
        return (not self.left.evaluate(estimate, groups)) or self.right.evaluate(estimate, groups)

    def __str__(self) -> str:
        return f"{self.left._wrap(_IMP + 1)} -> {self.right._wrap(_IMP)}"


@dataclass(frozen=True)
class Iff(Formula):
    """``left <-> right``: both sides have the same truth value."""

    left: Formula
    right: Formula
    _prec = _IFF

    def names(self) -> frozenset[str]:
        return self.left.names() | self.right.names()

    def evaluate(self, estimate, groups=_EMPTY_GROUPS) -> bool:
        return self.left.evaluate(estimate, groups) == self.right.evaluate(estimate, groups)

    def __str__(self) -> str:
        return f"{self.left._wrap(_IFF)} <-> {self.right._wrap(_IFF + 1)}"


@dataclass(frozen=True)
class SetTest(Formula):
    """``any(S)`` (E ∩ S ≠ ∅), ``all(S)`` (S ⊆ E) or ``only(S)`` (E ⊆ S)."""

    kind: str
    names: tuple[str, ...] = field()

    def __post_init__(self) -> None:
        if self.kind not in SET_KINDS:
            raise ValueError(f"kind must be one of {SET_KINDS}, not {self.kind!r}")
        object.__setattr__(self, "names", _Names(self.names))
        if not self.names:
            raise ValueError("a set needs at least one name")
        for n in self.names:
            _check_name(n)

    def evaluate(self, estimate, groups=_EMPTY_GROUPS) -> bool:
        s = members(self.names, groups)
        if self.kind == "any":
            return not estimate.isdisjoint(s)
        if self.kind == "all":
            return s <= estimate
        return estimate <= s

    def __str__(self) -> str:
        return f"{self.kind}({_set_text(self.names)})"


@dataclass(frozen=True)
class Count(Formula):
    """``atleast(k, S)``, ``atmost(k, S)`` or ``exactly(k, S)`` on |E ∩ S|."""

    kind: str
    k: int
    names: tuple[str, ...] = field()

    def __post_init__(self) -> None:
        if self.kind not in COUNT_KINDS:
            raise ValueError(f"kind must be one of {COUNT_KINDS}, not {self.kind!r}")
        if isinstance(self.k, bool) or not isinstance(self.k, int) or self.k < 0:
            raise ValueError(f"k must be a non-negative integer, not {self.k!r}")
        object.__setattr__(self, "names", _Names(self.names))
        if not self.names:
            raise ValueError("a set needs at least one name")
        for n in self.names:
            _check_name(n)

    def evaluate(self, estimate, groups=_EMPTY_GROUPS) -> bool:
        n = len(estimate & members(self.names, groups))
        if self.kind == "atleast":
            return n >= self.k
        if self.kind == "atmost":
            return n <= self.k
        return n == self.k

    def __str__(self) -> str:
        return f"{self.kind}({self.k}, {_set_text(self.names)})"


def predicate(formula: Formula, groups: Mapping[str, Iterable] = _EMPTY_GROUPS):
    """``formula`` as a function of the estimate, with every set expanded once.

    ``predicate(f, groups)(E) == f.evaluate(E, groups)`` for every E; use it
    to evaluate one formula on many estimates (``check`` does).

    >>> p = predicate(parse("any(yard) -> only(yard)"), {"yard": {"B", "F"}})
    >>> p(frozenset({"B"})), p(frozenset({"B", "K"})), p(frozenset({"K"}))
    (True, False, True)
    """
    def go(f):
        if isinstance(f, Const):
            v = f.value
            return lambda E: v
        if isinstance(f, Atom):
            name = f.name
            if name in groups:
                g = frozenset(groups[name])
                return lambda E: not E.isdisjoint(g)
            return lambda E: name in E
        if isinstance(f, Not):
            a = go(f.arg)
            return lambda E: not a(E)
        if isinstance(f, And):
            args = [go(x) for x in f.args]
            return lambda E: all(a(E) for a in args)
        if isinstance(f, Or):
            args = [go(x) for x in f.args]
            return lambda E: any(a(E) for a in args)
        if isinstance(f, Implies):
            a, b = go(f.left), go(f.right)
            return lambda E: (not a(E)) or b(E)
        if isinstance(f, Iff):
            a, b = go(f.left), go(f.right)
            return lambda E: a(E) == b(E)
        S = members(f.names, groups)
        if isinstance(f, SetTest):
            if f.kind == "any":
                return lambda E: not E.isdisjoint(S)
            if f.kind == "all":
                return lambda E: S <= E
            return lambda E: E <= S
        k, kind = f.k, f.kind
        if kind == "atleast":
            return lambda E: len(E & S) >= k
        if kind == "atmost":
            return lambda E: len(E & S) <= k
        return lambda E: len(E & S) == k

    return go(formula)


# ---------------------------------------------------------------------------
# The parser.

_GRAMMAR = r"""
start: formula

?formula: imp
        | formula IFF imp             -> iff
?imp: disj
    | disj IMP imp                    -> implies
?disj: conj ((OR_SYM | OR_KW) conj)+  -> or_
     | conj
?conj: unary ((AND_SYM | AND_KW) unary)+ -> and_
     | unary
?unary: (BANG | TILDE | NOT_KW) unary -> not_
      | atom
?atom: TRUE                           -> true
     | FALSE                          -> false
     | name                           -> atom
     | LPAR formula RPAR              -> paren
     | (ANY | ALL | ONLY) LPAR set RPAR -> settest
     | (ATLEAST | ATMOST | EXACTLY) LPAR INT COMMA set RPAR -> count
set: name
   | LBRACE name (COMMA name)* RBRACE
name: NAME | INT | QNAME

IFF: "<->"
IMP: "->"
OR_SYM: "|"
OR_KW: "or"
AND_SYM: "&"
AND_KW: "and"
BANG: "!"
TILDE: "~"
NOT_KW: "not"
TRUE: "true"
FALSE: "false"
ANY: "any"
ALL: "all"
ONLY: "only"
ATLEAST: "atleast"
ATMOST: "atmost"
EXACTLY: "exactly"
LPAR: "("
RPAR: ")"
LBRACE: "{"
RBRACE: "}"
COMMA: ","
INT.2: /[0-9]+(?![A-Za-z0-9_.])/
NAME: /[A-Za-z0-9_.]+/
QNAME: /"[^"]*"/
WS: /\s+/
%ignore WS
"""

# Terminal name -> keyword (``and``/``or``/``not`` are AND_KW, OR_KW, NOT_KW).
_KEYWORD_TERMINALS = {kw.upper() + ("_KW" if kw in ("and", "or", "not") else ""): kw
                      for kw in KEYWORDS}
_NAME_TERMINALS = {"NAME", "INT", "QNAME"}
_OPERATORS = {"IFF", "IMP", "OR_SYM", "OR_KW", "AND_SYM", "AND_KW"}
_PUNCT = {"RPAR": "')'", "RBRACE": "'}'", "COMMA": "','", "LPAR": "'('", "LBRACE": "'{'"}


@v_args(inline=True)
class _ToFormula(Transformer):
    def start(self, f):
        return f

    def iff(self, left, _op, right):
        return Iff(left, right)

    def implies(self, left, _op, right):
        return Implies(left, right)

    def or_(self, *children):
        return Or(children[::2])

    def and_(self, *children):
        return And(children[::2])

    def not_(self, _op, arg):
        return Not(arg)

    def true(self, _tok):
        return Const(True)

    def false(self, _tok):
        return Const(False)

    def atom(self, name):
        return Atom(name)

    def paren(self, _l, f, _r):
        return f

    def settest(self, kind, _l, names, _r):
        return SetTest(str(kind), names)

    def count(self, kind, _l, k, _c, names, _r):
        return Count(str(kind), int(k), names)

    def set(self, *children):
        return tuple(c for c in children if isinstance(c, str) and not isinstance(c, lark.Token))

    def name(self, tok):
        text = str(tok)
        return text[1:-1] if tok.type == "QNAME" else text


@lru_cache(maxsize=1)
def _parser() -> Lark:
    return Lark(_GRAMMAR, parser="lalr", lexer="basic", transformer=_ToFormula(),
                maybe_placeholders=False)


def parse(text: str) -> Formula:
    """Parse a stipulation (MODEL §3 grammar).

    Parameters
    ----------
    text : str
        The formula, e.g. ``"not only(guest_M)"``.  Whitespace is insignificant.

    Returns
    -------
    Formula
        The syntax tree; chains of ``&`` (``|``) become one :class:`And`
        (:class:`Or`), ``->`` groups to the right and ``<->`` to the left.

    Raises
    ------
    FormulaError
        When ``text`` is not a formula; ``column`` (1-based, counted in
        characters from the start of ``text``) points at the offending
        character, or just past the end when the formula stops too early.

    Examples
    --------
    >>> parse("a | b & c")
    Or(args=(Atom(name='a'), And(args=(Atom(name='b'), Atom(name='c')))))
    >>> parse("a -> b -> c") == parse("a -> (b -> c)")
    True
    >>> parse('only("only")')
    SetTest(kind='only', names=('only',))
    >>> parse("only(")
    Traceback (most recent call last):
    ...
    synth.errors.FormulaError: unexpected end of formula: expected a set after 'only(' (got 'only(') at column 6
        only(
             ^
    """
    if not isinstance(text, str):
        raise TypeError(f"a formula must be a string, not {type(text).__name__}")
    if not text.strip():
        raise FormulaError("empty formula", text=text, column=1)
    try:
        return _parser().parse(text)
    except UnexpectedInput as e:
        message, column = _explain(text, e)
    except LarkError as e:  # pragma: no cover - lark raises UnexpectedInput for bad text
        message, column = f"not a formula ({e})", 1
    raise FormulaError(message, text=text, column=column) from None


# ---------------------------------------------------------------------------
# Turning lark's errors into one readable sentence.

def _tokens_before(text: str, pos: int) -> list:
    """The tokens that start before ``pos`` (as far as ``text`` can be lexed)."""
    out = []
    try:
        for tok in _parser().lex(text):
            if tok.start_pos >= pos:
                break
            out.append(tok)
    except UnexpectedInput:
        pass
    return out


def _expected_text(expected: set[str]) -> str:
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
    if not parts:  # pragma: no cover - every parser state expects one of the above
        parts = sorted(expected)
    return " or ".join(parts)


def _context(tokens: list) -> str:
    """The text just before an error, e.g. ``only(`` or ``atleast(2,``."""
    if not tokens:
        return ""
    last = tokens[-1]
    if last.type == "LPAR" and len(tokens) >= 2 and tokens[-2].type in _KEYWORD_TERMINALS:
        return f"{tokens[-2]}("
    if (last.type == "COMMA" and len(tokens) >= 4 and tokens[-2].type == "INT"
            and tokens[-3].type == "LPAR" and tokens[-4].type in _KEYWORD_TERMINALS):
        return f"{tokens[-4]}({tokens[-2]},"
    return str(last)


def _unclosed(tokens: list):
    """The innermost bracket token that is still open after ``tokens``."""
    stack = []
    for tok in tokens:
        if tok.type in ("LPAR", "LBRACE"):
            stack.append(tok)
        elif tok.type in ("RPAR", "RBRACE") and stack:
            stack.pop()
    return stack[-1] if stack else None


def _explain(text: str, e: UnexpectedInput) -> tuple[str, int]:
    """A one-sentence message and a 1-based column for a lark error."""
    if isinstance(e, UnexpectedCharacters):
        pos = e.pos_in_stream
        char = text[pos]
        nxt = text[pos + 1:pos + 2]
        if char == '"':
            return "unterminated quoted name (no closing '\"')", pos + 1
        if char == "-" and nxt.isdigit():
            return "unexpected '-': a count is a non-negative integer", pos + 1
        if char == "-":
            return "unexpected '-' (did you mean '->'?)", pos + 1
        if char == "<":
            return "unexpected '<' (did you mean '<->'?)", pos + 1
        return f"unexpected character {char!r}", pos + 1
    if isinstance(e, UnexpectedToken):
        tok = e.token
        try:
            expected = set(e.interactive_parser.accepts())
        except Exception:  # pragma: no cover - fall back on the LALR lookahead set
            expected = set(e.expected)
        at_end = tok.type == "$END"
        pos = len(text.rstrip()) if at_end else tok.start_pos
        tokens = _tokens_before(text, pos)
        what = _expected_text(expected)
        ctx = _context(tokens)
        if at_end:
            open_tok = _unclosed(tokens)
            closer = {"LPAR": "RPAR", "LBRACE": "RBRACE"}.get(open_tok.type) if open_tok else None
            if closer in expected and not (expected & _NAME_TERMINALS):
                return (f"unclosed {str(open_tok)!r}: missing {_PUNCT[closer]}",
                        open_tok.start_pos + 1)
            got = "unexpected end of formula"
        elif tok.type in _KEYWORD_TERMINALS and expected & _NAME_TERMINALS:
            return (f"{str(tok)!r} is a reserved word; write \"{tok}\" to use it as a name",
                    pos + 1)
        elif tok.type in ("RPAR", "RBRACE") and _unclosed(tokens) is None:
            return f"unmatched {str(tok)!r}", pos + 1
        else:
            got = f"unexpected {str(tok)!r}"
        if tok.type == "COMMA" and expected == {"RPAR"}:
            return (f"{got}: expected ')' after {ctx!r} (write several names as a set, "
                    "{a, b})"), pos + 1
        if expected == {"LPAR"} and tokens and tokens[-1].type in _KEYWORD_TERMINALS:
            kw = str(tokens[-1])
            return (f"{got}: expected '(' after {kw!r} (a reserved word; write \"{kw}\" "
                    f"to use it as a name)"), pos + 1
        if ctx and not expected & _OPERATORS:
            return f"{got}: expected {what} after {ctx!r}", pos + 1
        return f"{got}: expected {what}", pos + 1
    return f"not a formula ({e.__class__.__name__})", getattr(e, "column", 1) or 1  # pragma: no cover


def check_names(formula: Formula, vertices: Iterable, groups: Mapping[str, Iterable]) -> None:
    """Check that every name of ``formula`` is a vertex or a group, not both.

    Raises
    ------
    InputError
        For the first offending name in sorted order (``value`` is the name):
        "ambiguous name" when it is both a vertex and a group, "unknown name"
        when it is neither.

    >>> check_names(parse("L & yard"), {"L", "B"}, {"yard": {"B"}})
    >>> check_names(parse("any(kitchen)"), {"L"}, {})
    Traceback (most recent call last):
    ...
    synth.errors.InputError: unknown name: neither a world vertex nor a group (got 'kitchen')
    """
    vertex_set = vertices if isinstance(vertices, (set, frozenset)) else set(vertices)
    for name in sorted(formula.names()):
        is_vertex, is_group = name in vertex_set, name in groups
        if is_vertex and is_group:
            raise InputError("ambiguous name: both a world vertex and a group", key=None,
                             value=name)
        if not is_vertex and not is_group:
            raise InputError("unknown name: neither a world vertex nor a group", key=None,
                             value=name)
