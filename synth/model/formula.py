"""Stipulation formulas: the grammar and semantics of MODEL §3 and §3.1.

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

A whole stipulation may be wrapped as ``later(φ)`` or ``later(k, φ)``
(MODEL §3.1, :class:`Later`): φ must then hold on the hindsight estimates,
which :mod:`synth.inference.hindsight` computes; ``later`` is not nested and
not combined with other formulas.

Parsing (:mod:`synth.model.grammar`) is one left-to-right pass over the tokens
with an explicit stack; the names and sets of names are :mod:`synth.model.names`'s;
and every traversal of a formula (:func:`fold`, :mod:`synth.model.fold`, and through it ``str``,
``repr``, ``==``, :meth:`Formula.names`, :meth:`Formula.evaluate`,
:func:`predicate`) is iterative: there is no limit on nesting depth or length.

Classes
-------
Formula, Const, Atom, Not, And, Or, Implies, Iff, SetTest, Count, Later

Functions
---------
parse, fold, members, check_names, predicate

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
>>> parse("later(3, not only(guest_M))")
Later(arg=Not(arg=SetTest(kind='only', names=('guest_M',))), k=3)
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Iterable, Mapping

from synth.errors import FormulaError, InputError
from synth.model.fold import flatten, fold
from synth.model.grammar import KEYWORDS, Nodes, parse_tokens
from synth.model.names import Names, check_name, members, name_text, set_text

__all__ = ["name_text", "Formula", "Const", "Atom", "Not", "And", "Or", "Implies", "Iff",
           "SetTest", "Count", "Later", "parse", "fold", "members", "check_names", "predicate",
           "KEYWORDS"]

SET_KINDS = ("any", "all", "only")
COUNT_KINDS = ("atleast", "atmost", "exactly")

_EMPTY_GROUPS: Mapping[str, frozenset] = {}

# Binding strength of each node kind, used to decide where ``__str__`` needs
# parentheses (higher binds tighter).
_IFF, _IMP, _OR, _AND, _NOT, _ATOM = range(6)

def _check_args(owner: str, args: Iterable) -> None:
    for a in args:
        if not isinstance(a, Formula):
            raise TypeError(f"an argument of {owner} must be a Formula, not {type(a).__name__}")
        if isinstance(a, Later):
            raise ValueError(f"later(...) wraps a whole stipulation: it cannot be an argument "
                             f"of {owner}")


# ---------------------------------------------------------------------------
# The syntax tree.

class Formula:
    """A stipulation formula (MODEL §3); the subclasses are frozen dataclasses.

    Equality, hashing, ``str``, ``repr`` and pickling work without recursion
    on formulas of any depth (the hash is computed once, at construction).
    """

    __slots__ = ()
    _prec = _ATOM
    _leaf = True

    def children(self) -> tuple["Formula", ...]:
        """The direct sub-formulas, in order (empty for a leaf)."""
        return ()

    def _key(self) -> tuple:
        """The fields that are not sub-formulas."""
        raise NotImplementedError

    @classmethod
    def _make(cls, key: tuple, kids: tuple) -> "Formula":
        """The node of this class with fields ``key`` and sub-formulas ``kids``."""
        return cls(*key)

    def _seal(self, *parts) -> None:
        """Store the hash: of the class and ``parts`` (own fields, children's hashes)."""
        object.__setattr__(self, "_hash", hash((type(self), *parts)))

    def names(self) -> frozenset[str]:
        """Every NAME the formula uses."""
        out: set = set()

        def leaf(f):
            out.update(f._leaf_names())

        fold(self, leaf, _ignore)
        return frozenset(out)

    def _leaf_names(self) -> tuple:
        return ()

    def evaluate(self, estimate: frozenset, groups: Mapping[str, frozenset] = _EMPTY_GROUPS) -> bool:
        """Whether the formula holds on the estimate E (a set of world vertices).

        A name in ``groups`` is a group, any other name a vertex.  A
        :class:`Later` is evaluated as its argument (E is then a hindsight
        estimate).
        """
        return predicate(self, groups)(estimate)

    def __hash__(self) -> int:
        return self._hash

    def __eq__(self, other: object):
        if self is other:
            return True
        if type(other) is not type(self):
            return NotImplemented
        stack = [(self, other)]
        while stack:
            a, b = stack.pop()
            if a is b:
                continue
            if type(a) is not type(b) or a._hash != b._hash or a._key() != b._key():
                return False
            ka, kb = a.children(), b.children()
            if len(ka) != len(kb):
                return False
            stack.extend(zip(ka, kb))
        return True

    def __str__(self) -> str:
        return flatten(fold(self, _text_leaf, _text_node)[1])

    def __repr__(self) -> str:
        return flatten(fold(self, _repr_leaf, _repr_node))

    def __reduce__(self):
        program: list = []

        def emit(f, kids=()):
            program.append((type(f), f._key(), kids))
            return len(program) - 1

        fold(self, emit, emit)
        return _rebuild, (tuple(program),)


def _rebuild(program: tuple) -> Formula:
    """The formula of a ``__reduce__`` program (unpickling)."""
    built: list = []
    for cls, key, kids in program:
        built.append(cls._make(key, tuple(built[i] for i in kids)))
    return built[-1]


def _ignore(f, values) -> None:
    return None


@dataclass(frozen=True, eq=False, repr=False)
class Const(Formula):
    """``true`` or ``false``."""

    value: bool

    def __post_init__(self) -> None:
        self._seal(self.value)

    def _key(self) -> tuple:
        return (self.value,)


@dataclass(frozen=True, eq=False, repr=False)
class Atom(Formula):
    """A NAME: ``name ∈ E`` for a vertex, ``E ∩ group ≠ ∅`` for a group."""

    name: str

    def __post_init__(self) -> None:
        check_name(self.name)
        self._seal(self.name)

    def _key(self) -> tuple:
        return (self.name,)

    def _leaf_names(self) -> tuple:
        return (self.name,)


@dataclass(frozen=True, eq=False, repr=False)
class SetTest(Formula):
    """``any(S)`` (E ∩ S ≠ ∅), ``all(S)`` (S ⊆ E) or ``only(S)`` (E ⊆ S)."""

    kind: str
    names: tuple[str, ...] = field()

    def __post_init__(self) -> None:
        if self.kind not in SET_KINDS:
            raise ValueError(f"kind must be one of {SET_KINDS}, not {self.kind!r}")
        object.__setattr__(self, "names", Names(self.names))
        if not self.names:
            raise ValueError("a set needs at least one name")
        for n in self.names:
            check_name(n)
        self._seal(self.kind, self.names)

    def _key(self) -> tuple:
        return (self.kind, tuple(self.names))

    def _leaf_names(self) -> tuple:
        return self.names


@dataclass(frozen=True, eq=False, repr=False)
class Count(Formula):
    """``atleast(k, S)``, ``atmost(k, S)`` or ``exactly(k, S)`` on |E ∩ S|."""

    kind: str
    k: int
    names: tuple[str, ...] = field()

    def __post_init__(self) -> None:
        if self.kind not in COUNT_KINDS:
            raise ValueError(f"kind must be one of {COUNT_KINDS}, not {self.kind!r}")
        _check_bound(self.k)
        object.__setattr__(self, "names", Names(self.names))
        if not self.names:
            raise ValueError("a set needs at least one name")
        for n in self.names:
            check_name(n)
        self._seal(self.kind, self.k, self.names)

    def _key(self) -> tuple:
        return (self.kind, self.k, tuple(self.names))
    _leaf_names = SetTest._leaf_names


def _check_bound(k: object) -> None:
    if isinstance(k, bool) or not isinstance(k, int) or k < 0:
        raise ValueError(f"k must be a non-negative integer, not {k!r}")


class _Connective(Formula):
    """A node with sub-formulas; its fields are the sub-formulas (by default)."""

    __slots__ = ()
    _leaf = False

    def _key(self) -> tuple:
        return ()

    @classmethod
    def _make(cls, key, kids):
        return cls(*kids)


@dataclass(frozen=True, eq=False, repr=False)
class Not(_Connective):
    """Negation: ``not arg``."""

    arg: Formula
    _prec = _NOT

    def __post_init__(self) -> None:
        _check_args("not", (self.arg,))
        self._seal(self.arg._hash)

    def children(self) -> tuple[Formula, ...]:
        return (self.arg,)


class _NAry(_Connective):
    __slots__ = ()
    _op = ""
    _unit = True

    def __post_init__(self) -> None:
        object.__setattr__(self, "args", tuple(self.args))
        _check_args(self._op, self.args)
        self._seal(*[a._hash for a in self.args])

    def children(self) -> tuple[Formula, ...]:
        return self.args

    @classmethod
    def _make(cls, key, kids):
        return cls(kids)


@dataclass(frozen=True, eq=False, repr=False)
class And(_NAry):
    """Conjunction of ``args`` (true when empty)."""

    args: tuple[Formula, ...]
    _prec = _AND
    _op = "&"
    _unit = True


@dataclass(frozen=True, eq=False, repr=False)
class Or(_NAry):
    """Disjunction of ``args`` (false when empty)."""

    args: tuple[Formula, ...]
    _prec = _OR
    _op = "|"
    _unit = False


@dataclass(frozen=True, eq=False, repr=False)
class Implies(_Connective):
    """``left -> right``, that is ``not left or right``."""

    left: Formula
    right: Formula
    _prec = _IMP

    def __post_init__(self) -> None:
        _check_args("->", (self.left, self.right))
        self._seal(self.left._hash, self.right._hash)

    def children(self) -> tuple[Formula, ...]:
        return (self.left, self.right)


@dataclass(frozen=True, eq=False, repr=False)
class Iff(_Connective):
    """``left <-> right``: both sides have the same truth value."""

    left: Formula
    right: Formula
    _prec = _IFF

    def __post_init__(self) -> None:
        _check_args("<->", (self.left, self.right))
        self._seal(self.left._hash, self.right._hash)

    children = Implies.children


@dataclass(frozen=True, eq=False, repr=False)
class Later(_Connective):
    """``later(arg)`` (``k`` is None) or ``later(k, arg)``: a stipulation in hindsight.

    MODEL §3.1: ``arg`` must hold on every hindsight estimate H(u, u·v) with
    |v| ≤ k (any v when ``k`` is None).  ``arg`` contains no ``Later``; a
    ``Later`` is never the argument of another node.
    """

    arg: Formula
    k: int | None = None

    def __post_init__(self) -> None:
        _check_args("later", (self.arg,))
        if self.k is not None:
            _check_bound(self.k)
        self._seal(self.arg._hash, self.k)

    children = Not.children

    def _key(self) -> tuple:
        return (self.k,)

    @classmethod
    def _make(cls, key, kids):
        return cls(kids[0], *key)


def _text_leaf(f: Formula) -> tuple[int, str]:
    if isinstance(f, Const):
        return _ATOM, "true" if f.value else "false"
    if isinstance(f, Atom):
        return _ATOM, name_text(f.name)
    if isinstance(f, SetTest):
        return _ATOM, f"{f.kind}({set_text(f.names)})"
    return _ATOM, f"{f.kind}({f.k}, {set_text(f.names)})"


def _wrapped(value: tuple, limit: int):
    """A child's text, parenthesised when it binds less tightly than ``limit``."""
    prec, rope = value
    return rope if prec >= limit else ("(", rope, ")")


def _text_node(f: Formula, values: tuple) -> tuple:
    if isinstance(f, Not):
        return _NOT, ("not ", _wrapped(values[0], _NOT))
    if isinstance(f, _NAry):
        if not values:
            return _ATOM, "true" if f._unit else "false"
        if len(values) == 1:
            return values[0]
        # A nested node of the same kind keeps its parentheses, so that the
        # text parses back to the same tree; `&` inside `|` is bracketed too,
        # for the reader.
        parts: list = []
        for v in values:
            parts += (f" {f._op} ", _wrapped(v, _NOT))
        return f._prec, tuple(parts[1:])
    if isinstance(f, Implies):
        return _IMP, (_wrapped(values[0], _IMP + 1), " -> ", _wrapped(values[1], _IMP))
    if isinstance(f, Iff):
        return _IFF, (_wrapped(values[0], _IFF), " <-> ", _wrapped(values[1], _IFF + 1))
    bound = "" if f.k is None else f"{f.k}, "
    return _ATOM, ("later(", bound, values[0][1], ")")


def _repr_leaf(f: Formula) -> str:
    fields = ", ".join(f"{name}={getattr(f, name)!r}" for name in f.__dataclass_fields__)
    return f"{type(f).__name__}({fields})"


def _repr_node(f: Formula, values: tuple):
    name = type(f).__name__
    if isinstance(f, _NAry):
        items: list = []
        for v in values:
            items += (", ", v)
        inner = tuple(items[1:]) + ((",",) if len(values) == 1 else ())
        return (f"{name}(args=(", inner, "))")
    if isinstance(f, (Implies, Iff)):
        return (f"{name}(left=", values[0], ", right=", values[1], ")")
    if isinstance(f, Later):
        return (f"{name}(arg=", values[0], f", k={f.k!r})")
    return (f"{name}(arg=", values[0], ")")


# ---------------------------------------------------------------------------
# Evaluation.

_LEAF, _NEG, _ALL, _ANY, _IMPL, _EQV, _SAME = range(7)


def _leaf_test(f: Formula, groups: Mapping[str, Iterable]) -> Callable[[frozenset], bool]:
    if isinstance(f, Const):
        v = bool(f.value)
        return lambda E: v
    if isinstance(f, Atom):
        name = f.name
        if name in groups:
            g = frozenset(groups[name])
            return lambda E: not E.isdisjoint(g)
        return lambda E: name in E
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


#: Sub-formulas at most this deep become nested closures (fast, short-circuiting);
#: the nodes above them, in deeper formulas, become a straight-line program.
CLOSURE_DEPTH = 50

_OPCODE = {Not: _NEG, And: _ALL, Or: _ANY, Implies: _IMPL, Iff: _EQV, Later: _SAME}


def _closure(f: Formula, tests: list) -> Callable[[frozenset], bool]:
    """The test of node ``f`` from the tests of its children."""
    if isinstance(f, Later):
        return tests[0]
    if isinstance(f, Not):
        a = tests[0]
        return lambda E: not a(E)
    if isinstance(f, And):
        args = tuple(tests)
        return lambda E: all(a(E) for a in args)
    if isinstance(f, Or):
        args = tuple(tests)
        return lambda E: any(a(E) for a in args)
    a, b = tests
    if isinstance(f, Implies):
        return lambda E: (not a(E)) or b(E)
    return lambda E: a(E) == b(E)


def _run_program(code: tuple) -> Callable[[frozenset], bool]:
    def holds(E) -> bool:
        vals: list = []
        push = vals.append
        for op, a in code:
            if op == _LEAF:
                push(a(E))
            elif op == _NEG:
                push(not vals[a[0]])
            elif op == _ALL:
                push(all([vals[i] for i in a]))
            elif op == _ANY:
                push(any([vals[i] for i in a]))
            elif op == _IMPL:
                push((not vals[a[0]]) or vals[a[1]])
            elif op == _EQV:
                push(vals[a[0]] == vals[a[1]])
            else:
                push(vals[a[0]])
        return vals[-1]

    return holds


def predicate(formula: Formula, groups: Mapping[str, Iterable] = _EMPTY_GROUPS
              ) -> Callable[[frozenset], bool]:
    """``formula`` as a function of the estimate, with every set expanded once.

    ``predicate(f, groups)(E) == f.evaluate(E, groups)`` for every E; use it
    to evaluate one formula on many estimates (``check`` does).  Sub-formulas
    up to :data:`CLOSURE_DEPTH` deep are compiled into closures; above that,
    the nodes form a straight-line program (one instruction per node, in
    post-order), so evaluation needs no deep recursion at any depth.

    >>> p = predicate(parse("any(yard) -> only(yard)"), {"yard": {"B", "F"}})
    >>> p(frozenset({"B"})), p(frozenset({"B", "K"})), p(frozenset({"K"}))
    (True, False, True)
    """
    program: list = []
    limit = CLOSURE_DEPTH

    def slot(value) -> int:
        """The program slot of a child value, emitting a test instruction for a closure."""
        depth, test, index = value
        if index is None:
            program.append((_LEAF, test))
            return len(program) - 1
        return index

    def leaf(f):
        return 0, _leaf_test(f, groups), None

    def node(f, values):
        depth = 1 + max((v[0] for v in values), default=0)
        if depth <= limit:
            return depth, _closure(f, [v[1] for v in values]), None
        program.append((_OPCODE[type(f)], tuple(slot(v) for v in values)))
        return depth, None, len(program) - 1

    _, test, index = fold(formula, leaf, node)
    return test if index is None else _run_program(tuple(program))


# ---------------------------------------------------------------------------
# Parsing, by synth.model.grammar with the constructors of this tree.

_NODES = Nodes(Const, Atom, Not, And, Or, Implies, Iff, SetTest, Count, Later)


def parse(text: str) -> Formula:
    """Parse a stipulation (MODEL §3 grammar, and ``later`` of §3.1).

    Parameters
    ----------
    text : str
        The formula, e.g. ``"not only(guest_M)"``.  Whitespace is insignificant.

    Returns
    -------
    Formula
        The syntax tree; chains of ``&`` (``|``) become one :class:`And`
        (:class:`Or`), ``->`` groups to the right and ``<->`` to the left.
        ``later(φ)`` and ``later(k, φ)``, allowed only around a whole
        stipulation, give a :class:`Later`.

    Raises
    ------
    FormulaError
        When ``text`` is not a formula; ``column`` (1-based, counted in
        characters from the start of ``text``) points at the offending
        character, or just past the end when the formula stops too early.

    Notes
    -----
    One pass over the tokens, without recursion: time and memory are linear
    in the length of ``text``, whatever the nesting depth.

    Examples
    --------
    >>> parse("a | b & c")
    Or(args=(Atom(name='a'), And(args=(Atom(name='b'), Atom(name='c')))))
    >>> parse("a -> b -> c") == parse("a -> (b -> c)")
    True
    >>> parse('only("only")')
    SetTest(kind='only', names=('only',))
    >>> parse("later(a)")
    Later(arg=Atom(name='a'), k=None)
    >>> parse("only(")
    Traceback (most recent call last):
    ...
    synth.errors.FormulaError: unexpected end of formula: expected a set after 'only(' (got 'only(') at column 6
        only(
             ^
    >>> parse("a & later(b)")
    Traceback (most recent call last):
    ...
    synth.errors.FormulaError: later(...) wraps a whole stipulation: it cannot be combined with other formulas (write two stipulations) (got 'a & later(b)') at column 5
        a & later(b)
            ^
    """
    if not isinstance(text, str):
        raise TypeError(f"a formula must be a string, not {type(text).__name__}")
    if not text.strip():
        raise FormulaError("empty formula", text=text, column=1)
    formula, error = parse_tokens(text, _NODES)
    if error is not None:
        raise FormulaError(error[0], text=text, column=error[1])
    return formula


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
