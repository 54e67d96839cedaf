"""Tests of synth.model.formula: the stipulation grammar and semantics (MODEL §3)."""

from __future__ import annotations

import copy
import itertools
import pickle

import pytest
from hypothesis import given, settings, strategies as st

from synth.errors import FormulaError, InputError
from synth.model.formula import (KEYWORDS, And, Atom, Const, Count, Formula, Iff, Implies, Later,
                                 Not, Or, SetTest, check_names, fold, members, parse, predicate)

a, b, c, d = (Atom(x) for x in "abcd")


# ---------------------------------------------------------------- precedence

@pytest.mark.parametrize("text, tree", [
    ("a | b & c", Or((a, And((b, c))))),
    ("a & b | c", Or((And((a, b)), c))),
    ("a & b & c", And((a, b, c))),
    ("a | b | c", Or((a, b, c))),
    ("a and b or c and d", Or((And((a, b)), And((c, d))))),
    ("(a | b) & c", And((Or((a, b)), c))),
    ("a -> b -> c", Implies(a, Implies(b, c))),
    ("(a -> b) -> c", Implies(Implies(a, b), c)),
    ("a <-> b", Iff(a, b)),
    ("a <-> b <-> c", Iff(Iff(a, b), c)),
    ("a <-> (b <-> c)", Iff(a, Iff(b, c))),
    ("a -> b <-> c", Iff(Implies(a, b), c)),
    ("a <-> b -> c", Iff(a, Implies(b, c))),
    ("a | b -> c & d", Implies(Or((a, b)), And((c, d)))),
    ("not a & b", And((Not(a), b))),
    ("not (a & b)", Not(And((a, b)))),
    ("!a | ~b", Or((Not(a), Not(b)))),
    ("!!a", Not(Not(a))),
    ("not not ~a", Not(Not(Not(a)))),
    ("~a -> !b", Implies(Not(a), Not(b))),
    ("((a))", a),
    ("(a & b) & c", And((And((a, b)), c))),
])
def test_precedence_and_associativity(text, tree):
    assert parse(text) == tree


@pytest.mark.parametrize("text, tree", [
    ("true", Const(True)),
    ("false", Const(False)),
    ("yard", Atom("yard")),
    ("any(yard)", SetTest("any", ("yard",))),
    ("all({a, b})", SetTest("all", ("a", "b"))),
    ("only({a})", SetTest("only", ("a",))),
    ("atleast(2, {a, b, c})", Count("atleast", 2, ("a", "b", "c"))),
    ("atmost(0, a)", Count("atmost", 0, ("a",))),
    ("exactly(10, {a,b})", Count("exactly", 10, ("a", "b"))),
])
def test_every_atom_kind(text, tree):
    assert parse(text) == tree


@pytest.mark.parametrize("text, name", [
    ('"only"', "only"),
    ('"not"', "not"),
    ('"a b"', "a b"),
    ('"x->y & (z)"', "x->y & (z)"),
    ('""', ""),
    ("K.1", "K.1"),
    ("guest_M", "guest_M"),
    ("2", "2"),
    ("2.5", "2.5"),
    ("23abc", "23abc"),
    ("...", "..."),
    ("allx", "allx"),
    ("nota", "nota"),
    ("Only", "Only"),
    ("TRUE", "TRUE"),
])
def test_names(text, name):
    assert parse(text) == Atom(name)


def test_quoted_keyword_in_sets():
    assert parse('only({"only", "all", x})') == SetTest("only", ("only", "all", "x"))
    assert parse('atleast(1, "atleast")') == Count("atleast", 1, ("atleast",))


def test_whitespace_is_insignificant():
    assert parse("  atleast ( 2 ,{ a ,b } )\n->\tnot a  ") == parse("atleast(2,{a,b})->not a")
    assert parse("a&b|!c") == Or((And((a, b)), Not(c)))
    assert parse("a<->b->c") == Iff(a, Implies(b, c))


def test_names_method():
    f = parse('any(yard) -> only({yard, L}) & "x y" | atleast(2, {M, K}) <-> not q')
    assert f.names() == frozenset({"yard", "L", "x y", "M", "K", "q"})
    assert parse("true & false").names() == frozenset()
    # the names field of a set test is a plain tuple; calling it gives the frozenset
    s = parse("any({b, a})")
    assert s.names == ("b", "a") and s.names() == frozenset({"a", "b"})


def test_str_is_canonical_and_reparses():
    cases = {
        "a | b & c": "a | (b & c)",
        "a -> b -> c": "a -> b -> c",
        "(a -> b) -> c": "(a -> b) -> c",
        "a <-> b <-> c": "a <-> b <-> c",
        "a <-> (b <-> c)": "a <-> (b <-> c)",
        "!a and ~b": "not a & not b",
        "not (a | b)": "not (a | b)",
        'only({"only", x.1})': 'only({"only", x.1})',
        "atleast(02, a)": "atleast(2, a)",
        '"a b" & "true"': '"a b" & "true"',
    }
    for text, canonical in cases.items():
        assert str(parse(text)) == canonical
        assert parse(canonical) == parse(text)


def test_degenerate_nary_nodes():
    assert And(()).evaluate(frozenset(), {}) is True
    assert Or(()).evaluate(frozenset(), {}) is False
    assert str(And(())) == "true" and str(Or(())) == "false"
    assert str(Not(And((a,)))) == "not a"
    assert And([a, b]).args == (a, b)


def test_constructor_validation():
    with pytest.raises(ValueError):
        SetTest("some", ("a",))
    with pytest.raises(ValueError):
        SetTest("any", ())
    with pytest.raises(ValueError):
        Count("atleast", -1, ("a",))
    with pytest.raises(ValueError):
        Count("many", 1, ("a",))
    with pytest.raises(ValueError):
        Atom('say "hi"')


# ---------------------------------------------------------------- evaluation

V = ["x", "y", "z"]
ESTIMATES = [frozenset(s) for r in range(4) for s in itertools.combinations(V, r)]


@pytest.mark.parametrize("E", ESTIMATES, ids=lambda e: "".join(sorted(e)) or "empty")
def test_evaluation_table(E):
    x, y = "x" in E, "y" in E
    g = {}
    ev = lambda text: parse(text).evaluate(E, g)  # noqa: E731
    assert ev("true") is True and ev("false") is False
    assert ev("x") == x
    assert ev("not x") == (not x)
    assert ev("x & y") == (x and y)
    assert ev("x | y") == (x or y)
    assert ev("x -> y") == ((not x) or y)
    assert ev("x <-> y") == (x == y)
    S = frozenset({"x", "y"})
    assert ev("any({x, y})") == bool(E & S)
    assert ev("all({x, y})") == (S <= E)
    assert ev("only({x, y})") == (E <= S)
    for k in range(4):
        assert ev(f"atleast({k}, {{x, y}})") == (len(E & S) >= k)
        assert ev(f"atmost({k}, {{x, y}})") == (len(E & S) <= k)
        assert ev(f"exactly({k}, {{x, y}})") == (len(E & S) == k)


def test_groups_versus_vertices():
    groups = {"yard": frozenset({"B", "F"}), "rooms": frozenset({"L", "M", "K"})}
    E = frozenset({"B", "L"})
    assert parse("yard").evaluate(E, groups)            # E meets the group
    assert not parse("all(yard)").evaluate(E, groups)   # F missing
    assert parse("all({yard, L})").evaluate(frozenset({"B", "F", "L"}), groups)
    assert not parse("only(yard)").evaluate(E, groups)
    assert parse("only({yard, rooms})").evaluate(E, groups)
    assert parse("exactly(2, {yard, rooms})").evaluate(E, groups)
    assert parse("atmost(1, yard)").evaluate(E, groups)
    assert not parse("F").evaluate(E, groups)
    assert parse("B").evaluate(E, groups)
    # a name not in groups is a vertex
    assert not parse("yard").evaluate(frozenset({"yard"}), {"yard": frozenset()})
    assert parse("yard").evaluate(frozenset({"yard"}), {})
    assert parse("only(yard)").evaluate(frozenset(), groups)  # empty estimate


def test_members():
    groups = {"yard": {"B", "F"}}
    assert members(["yard", "L"], groups) == frozenset({"B", "F", "L"})
    assert members([], groups) == frozenset()
    assert members(("B", "yard"), groups) == frozenset({"B", "F"})


def test_seed_stipulations():
    groups = {"yard": frozenset({"B", "F"})}
    f = parse("any(yard) -> only(yard)")
    assert f.evaluate(frozenset({"B", "F"}), groups)
    assert not f.evaluate(frozenset({"B", "K"}), groups)
    assert f.evaluate(frozenset({"K"}), groups)
    g = parse("not only(guest_M)")
    assert g.evaluate(frozenset({"guest_M", "guest_S"}), {})
    assert not g.evaluate(frozenset({"guest_M"}), {})


# ---------------------------------------------------------------- errors

@pytest.mark.parametrize("text, column, words", [
    ("", 1, "empty"),
    ("   ", 1, "empty"),
    ("a &", 4, "expected a formula after '&'"),
    ("a & ", 4, "expected a formula"),
    ("only(", 6, "expected a set after 'only('"),
    ("atleast(x, a)", 9, "expected a number"),
    ("atleast(2 a)", 11, "expected ','"),
    ("atleast(2,", 11, "expected a set"),
    ("atleast(-1, a)", 9, "non-negative"),
    ("any(not)", 5, "reserved"),
    ("any({a, all})", 9, "reserved"),
    ("a & and", 5, "reserved"),
    ("all", 4, "reserved"),
    ("(a", 1, "unclosed '('"),
    ("((a) & b", 1, "unclosed '('"),
    ("(a & (b)", 1, "unclosed '('"),
    ("any({a, b", 5, "unclosed '{'"),
    ("a)", 2, "unmatched ')'"),
    ("(a))", 4, "unmatched ')'"),
    ("(a & )", 6, "expected a formula after '&'"),
    ("{a,}", 1, "unexpected '{'"),
    ("any({a,})", 8, "expected a name after ','"),
    ("any({})", 6, "expected a name"),
    ("any()", 5, "expected a set"),
    ("any(a, b)", 6, "{a, b}"),
    ('any("abc', 5, "unterminated"),
    ('"abc', 1, "unterminated"),
    ("a b", 3, "unexpected 'b'"),
    ("a & b c", 7, "unexpected 'c'"),
    ("true(", 5, "unexpected '('"),
    ("a - b", 3, "'->'"),
    ("a <- b", 3, "'<->'"),
    ("a é", 3, "unexpected character"),
    ("a &\n &", 6, "unexpected '&'"),
    # later (MODEL §3.1)
    ("a & later(b)", 5, "cannot be combined"),
    ("not later(a)", 5, "cannot be combined"),
    ("(later(a))", 2, "cannot be combined"),
    ("later(a) -> b", 1 + len("later(a) "), "nothing can follow"),
    ("later(a) later(b)", 10, "nothing can follow"),
    ("later(later(a))", 7, "cannot be nested"),
    ("later(1, b | later(a))", 14, "cannot be nested"),
    ("later(a))", 9, "unmatched ')'"),
    ("later", 6, "expected '(' after 'later'"),
    ("later a", 7, "expected '(' after 'later'"),
    ("later(", 7, "expected a formula after 'later('"),
    ("later(a", 6, "unclosed '('"),
    ("later(2, a", 6, "unclosed '('"),
    ("later()", 7, "expected a formula"),
    ("later(2,)", 9, "expected a formula"),
    ("later(-1, a)", 7, "non-negative"),
    ("later(x, a)", 7, "non-negative integer"),
    ("later(1.5, a)", 7, "non-negative integer"),
    ("later(2 a)", 9, "expected an operator or ')' or ','"),
    ("any(later)", 5, "reserved"),
])
def test_errors(text, column, words):
    with pytest.raises(FormulaError) as info:
        parse(text)
    e = info.value
    assert e.column == column, e.message
    assert words in e.message
    assert e.text == text
    assert isinstance(e, InputError)
    assert f"at column {column}" in str(e)


@pytest.mark.parametrize("text, column, message", [
    ('a b', 3,
     "unexpected 'b': expected an operator or the end of the formula"),
    ('a & ', 4,
     "unexpected end of formula: expected a formula after '&'"),
    ('not', 4,
     "unexpected end of formula: expected a formula after 'not'"),
    ('a and', 6,
     "unexpected end of formula: expected a formula after 'and'"),
    ('atleast(2,', 11,
     "unexpected end of formula: expected a set after 'atleast(2,'"),
    ('atleast(2, }', 12,
     "unexpected '}': expected a set after 'atleast(2,'"),
    ('atleast(2 a)', 11,
     "unexpected 'a': expected ',' after '2'"),
    ('atleast(x, a)', 9,
     "unexpected 'x': expected a number after 'atleast('"),
    ('any(2, a)', 6,
     "unexpected ',': expected ')' after '2' (write several names as a set, {a, b})"),
    ('any({a', 5,
     "unclosed '{': missing '}'"),
    ('(any({a', 6,
     "unclosed '{': missing '}'"),
    ('any({a)', 7,
     "unexpected ')': expected '}' or ',' after 'a'"),
    ('any a', 5,
     'unexpected \'a\': expected \'(\' after \'any\' (a reserved word; write "any" to use it as a name)'),
    ('a ( b', 3,
     "unexpected '(': expected an operator or the end of the formula"),
    ('(a b', 4,
     "unexpected 'b': expected an operator or ')'"),
    ('a }', 3,
     "unmatched '}'"),
    ('a )', 3,
     "unmatched ')'"),
    ('any({a,})', 8,
     "unexpected '}': expected a name after ','"),
    ('any({})', 6,
     "unexpected '}': expected a name after '{'"),
    ('any()', 5,
     "unexpected ')': expected a set after 'any('"),
    ('{a}', 1,
     "unexpected '{': expected a formula"),
    ('"abc', 1,
     'unterminated quoted name (no closing \'"\')'),
    ('a - b', 3,
     "unexpected '-' (did you mean '->'?)"),
    ('a -1', 3,
     "unexpected '-': a count is a non-negative integer"),
    ('a <- b', 3,
     "unexpected '<' (did you mean '<->'?)"),
    ('a é', 3,
     "unexpected character 'é'"),
    ('any(not)', 5,
     '\'not\' is a reserved word; write "not" to use it as a name'),
    ('a & or', 5,
     '\'or\' is a reserved word; write "or" to use it as a name'),
    ('true(', 5,
     "unexpected '(': expected an operator or the end of the formula"),
    ('(a', 1,
     "unclosed '(': missing ')'"),
    ('any(a', 4,
     "unclosed '(': missing ')'"),
    ('atleast(2', 10,
     "unexpected end of formula: expected ',' after '2'"),
    ('all', 4,
     'unexpected end of formula: expected \'(\' after \'all\' (a reserved word; write "all" to use it as a name)'),
    ('later(a) }', 10,
     "unmatched '}'"),
    ('later(a) {', 10,
     "later(...) wraps a whole stipulation: nothing can follow its closing ')' (write two stipulations)"),
    ('later(1, a) & b', 13,
     "later(...) wraps a whole stipulation: nothing can follow its closing ')' (write two stipulations)"),
    ('later(a) -> b', 10,
     "later(...) wraps a whole stipulation: nothing can follow its closing ')' (write two stipulations)"),
    ('a & later(b)', 5,
     'later(...) wraps a whole stipulation: it cannot be combined with other formulas (write two stipulations)'),
    ('later(later(a))', 7,
     'later(...) cannot be nested'),
    ('later(x, a)', 7,
     'the step bound k of later(k, φ) must be a non-negative integer'),
    ('later(2 a)', 9,
     "unexpected 'a': expected an operator or ')' or ','"),
    ('later a', 7,
     'unexpected \'a\': expected \'(\' after \'later\' (a reserved word; write "later" to use it as a name)'),
    ('later(', 7,
     "unexpected end of formula: expected a formula after 'later('"),
    ('later()', 7,
     "unexpected ')': expected a formula after 'later('"),
    ('any(later)', 5,
     '\'later\' is a reserved word; write "later" to use it as a name'),
    ('later(a', 6,
     "unclosed '(': missing ')'"),
    ('later(1, ', 9,
     "unexpected end of formula: expected a formula after 'later(1,'"),
    ('(only("q") b', 12,
     "unexpected 'b': expected an operator or ')'"),
    ('exactly(1, {a b})', 15,
     "unexpected 'b': expected '}' or ',' after 'a'"),
    ('any({a, 2 b})', 11,
     "unexpected 'b': expected '}' or ',' after '2'"),
    ('a | | b', 5,
     "unexpected '|': expected a formula after '|'"),
])
def test_exact_error_messages(text, column, message):
    """The whole sentence (these are the messages of the former lark-based parser,
    and its wording for ``later``)."""
    with pytest.raises(FormulaError) as info:
        parse(text)
    assert (info.value.column, info.value.message) == (column, message)


def test_error_is_one_readable_line_with_a_caret():
    with pytest.raises(FormulaError) as info:
        parse("only(")
    lines = str(info.value).splitlines()
    assert lines[0].startswith("unexpected end of formula: expected a set after 'only('")
    assert lines[1].strip() == "only("
    assert lines[2].index("^") == lines[1].index("(") + 1


def test_parse_rejects_non_strings():
    with pytest.raises(TypeError):
        parse(None)  # type: ignore[arg-type]


# ---------------------------------------------------------------- check_names

def test_check_names_ok():
    check_names(parse("L & any(yard) & atleast(1, {B, F})"), ["L", "B", "F"], {"yard": {"B"}})


def test_check_names_unknown():
    with pytest.raises(InputError) as info:
        check_names(parse("L & kitchen"), {"L"}, {})
    assert info.value.value == "kitchen"
    assert info.value.key is None
    assert "unknown name" in info.value.message


def test_check_names_ambiguous():
    with pytest.raises(InputError) as info:
        check_names(parse("only(B)"), {"B", "F"}, {"B": {"F"}})
    assert info.value.value == "B"
    assert "ambiguous" in info.value.message


def test_check_names_reports_first_in_sorted_order():
    with pytest.raises(InputError) as info:
        check_names(parse("zz | aa"), set(), {})
    assert info.value.value == "aa"


# ---------------------------------------------------------------- hypothesis

bare_names = st.from_regex(r"[A-Za-z0-9_.]{1,6}", fullmatch=True)
quoted_names = st.text(st.characters(blacklist_characters='"', blacklist_categories=("Cs",)),
                       max_size=5)
names = st.one_of(bare_names, st.sampled_from(sorted(KEYWORDS)), quoted_names,
                  st.sampled_from(["v0", "v1", "v2", "g", "h"]))
name_tuples = st.lists(names, min_size=1, max_size=3).map(tuple)

leaves = st.one_of(
    st.builds(Const, st.booleans()),
    st.builds(Atom, names),
    st.builds(SetTest, st.sampled_from(["any", "all", "only"]), name_tuples),
    st.builds(Count, st.sampled_from(["atleast", "atmost", "exactly"]),
              st.integers(0, 4), name_tuples),
)


def _extend(children):
    return st.one_of(
        st.builds(Not, children),
        st.builds(And, st.lists(children, min_size=2, max_size=3).map(tuple)),
        st.builds(Or, st.lists(children, min_size=2, max_size=3).map(tuple)),
        st.builds(Implies, children, children),
        st.builds(Iff, children, children),
    )


formulas = st.recursive(leaves, _extend, max_leaves=12)
UNIVERSE = ["v0", "v1", "v2", "g", "h", "a", "0"]


@st.composite
def worlds(draw):
    groups = draw(st.dictionaries(st.sampled_from(["g", "h", "only", "x"]),
                                  st.frozensets(st.sampled_from(UNIVERSE)), max_size=3))
    estimate = draw(st.frozensets(st.sampled_from(UNIVERSE + ["only", "x"])))
    return estimate, groups


@settings(max_examples=300, deadline=None)
@given(formulas, st.lists(worlds(), min_size=1, max_size=5))
def test_round_trip(f, cases):
    text = str(f)
    g = parse(text)
    assert isinstance(g, Formula)
    assert g == f  # the canonical text gives back the very same tree
    assert str(g) == text
    assert g.names() == f.names()
    for estimate, groups in cases:
        assert g.evaluate(estimate, groups) == f.evaluate(estimate, groups)


@settings(max_examples=300, deadline=None)
@given(st.text(max_size=30))
def test_parse_random_text_only_raises_formula_error(text):
    try:
        parse(text)
    except FormulaError as e:
        assert e.column is not None and 1 <= e.column <= max(len(text), 0) + 1
        assert e.message and "\n" not in e.message


grammar_ish = st.lists(st.sampled_from(
    ["a", "b", '"q"', "(", ")", "{", "}", ",", "&", "|", "->", "<->", "!", "not", "and", "or",
     "any", "all", "only", "atleast", "exactly", "2", "true", " ", '"']), max_size=12).map("".join)


@settings(max_examples=500, deadline=None)
@given(grammar_ish)
def test_parse_token_soup_only_raises_formula_error(text):
    try:
        f = parse(text)
    except FormulaError as e:
        assert 1 <= e.column <= len(text) + 1
    else:
        assert parse(str(f)) == f


@settings(max_examples=300, deadline=None)
@given(formulas, st.lists(worlds(), min_size=1, max_size=5))
def test_predicate_agrees_with_evaluate(f, cases):
    from synth.model.formula import predicate
    for estimate, groups in cases:
        assert predicate(f, groups)(estimate) == f.evaluate(estimate, groups)


# ---------------------------------------------------------------- later (MODEL §3.1)

@pytest.mark.parametrize("text, tree", [
    ("later(a)", Later(a)),
    ("later(0, a)", Later(a, 0)),
    ("later(12, a & b)", Later(And((a, b)), 12)),
    ("later(007, a)", Later(a, 7)),
    ("later(2)", Later(Atom("2"))),
    ("later(2 & a)", Later(And((Atom("2"), a)))),
    ("later(2, 3)", Later(Atom("3"), 2)),
    ("later((a -> b) <-> c)", Later(Iff(Implies(a, b), c))),
    (" later ( 3 , not any({a, b}) ) ", Later(Not(SetTest("any", ("a", "b"))), 3)),
    ('later("later")', Later(Atom("later"))),
    ('"later"', Atom("later")),
])
def test_later_forms(text, tree):
    assert parse(text) == tree
    assert parse(str(tree)) == tree


def test_later_constructor_validation():
    with pytest.raises(ValueError, match="whole stipulation"):
        Not(Later(a))
    with pytest.raises(ValueError, match="whole stipulation"):
        And((a, Later(b)))
    with pytest.raises(ValueError, match="whole stipulation"):
        Implies(a, Later(b))
    with pytest.raises(ValueError, match="whole stipulation"):
        Iff(Later(a), b)
    with pytest.raises(ValueError, match="whole stipulation"):
        Later(Later(a))
    with pytest.raises(ValueError):
        Later(a, -1)
    with pytest.raises(ValueError):
        Later(a, True)
    with pytest.raises(TypeError):
        Not("a")
    with pytest.raises(TypeError):
        Or((a, "b"))


def test_later_evaluates_its_argument_and_keeps_its_names():
    f = parse("later(3, any(yard) -> only(yard))")
    groups = {"yard": frozenset({"B", "F"})}
    for E in (frozenset({"B"}), frozenset({"B", "K"}), frozenset({"K"})):
        assert f.evaluate(E, groups) == f.arg.evaluate(E, groups)
    assert f.names() == frozenset({"yard"})
    assert str(f) == "later(3, any(yard) -> only(yard))"
    assert str(Later(a)) == "later(a)"
    assert repr(Later(a, 2)) == "Later(arg=Atom(name='a'), k=2)"
    assert Later(a, 2) != Later(a, 3) and Later(a) != Later(a, 0) and Later(a) != a


# ---------------------------------------------------------------- a reference parser

class _RefError(Exception):
    def __init__(self, pos):
        self.pos = pos


_REF_WORD = set("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789_.")


def _ref_lex(text):
    """Tokens (kind, value, pos) read character by character; ('bad', c, pos) stops it."""
    out, i, n = [], 0, len(text)
    while i < n:
        c = text[i]
        if c.isspace():
            i += 1
        elif text.startswith("<->", i) or text.startswith("->", i):
            op = "<->" if c == "<" else "->"
            out.append((op, op, i))
            i += len(op)
        elif c in "|&!~(){},":
            out.append((c, c, i))
            i += 1
        elif c == '"':
            j = text.find('"', i + 1)
            if j < 0:
                out.append(("bad", c, i))
                return out, n
            out.append(("name", text[i + 1:j], i))
            i = j + 1
        elif c in _REF_WORD:
            j = i
            while j < n and text[j] in _REF_WORD:
                j += 1
            w = text[i:j]
            kind = w if w in KEYWORDS else ("int" if w.isdigit() else "name")
            out.append((kind, w, i))
            i = j
        else:
            out.append(("bad", c, i))
            return out, n
    return out, len(text.rstrip())


def ref_parse(text):
    """A recursive-descent reading of the MODEL §3 grammar (and §3.1's later)."""
    toks, end = _ref_lex(text)
    toks = toks + [("end", "", end)]
    at = [0]

    def peek(k=0):
        return toks[min(at[0] + k, len(toks) - 1)]

    def take(*kinds):
        t = peek()
        if t[0] not in kinds:
            raise _RefError(t[2])
        at[0] += 1
        return t

    def name():
        t = take("name", "int")
        return t[1]

    def a_set():
        if peek()[0] == "{":
            take("{")
            names = [name()]
            while peek()[0] == ",":
                take(",")
                names.append(name())
            take("}")
            return tuple(names)
        return (name(),)

    def atom():
        t = peek()
        if t[0] in ("true", "false"):
            take(t[0])
            return Const(t[0] == "true")
        if t[0] in ("name", "int"):
            take(t[0])
            return Atom(t[1])
        if t[0] == "(":
            take("(")
            f = formula()
            take(")")
            return f
        if t[0] in ("any", "all", "only"):
            take(t[0])
            take("(")
            s = a_set()
            take(")")
            return SetTest(t[0], s)
        if t[0] in ("atleast", "atmost", "exactly"):
            take(t[0])
            take("(")
            k = int(take("int")[1])
            take(",")
            s = a_set()
            take(")")
            return Count(t[0], k, s)
        raise _RefError(t[2])

    def unary():
        if peek()[0] in ("!", "~", "not"):
            take(peek()[0])
            return Not(unary())
        return atom()

    def chain(sub, ops, build):
        args = [sub()]
        while peek()[0] in ops:
            take(peek()[0])
            args.append(sub())
        return args[0] if len(args) == 1 else build(tuple(args))

    def conj():
        return chain(unary, ("&", "and"), And)

    def disj():
        return chain(conj, ("|", "or"), Or)

    def imp():
        left = disj()
        if peek()[0] == "->":
            take("->")
            return Implies(left, imp())
        return left

    def formula():
        f = imp()
        while peek()[0] == "<->":
            take("<->")
            f = Iff(f, imp())
        return f

    if peek()[0] == "later":
        take("later")
        take("(")
        k = None
        if peek()[0] == "int" and peek(1)[0] == ",":
            k = int(take("int")[1])
            take(",")
        f = Later(formula(), k)
        take(")")
    else:
        f = formula()
    take("end")
    return f


SOUP = ["a", "b", '"q"', '"', "(", ")", "{", "}", ",", "&", "|", "->", "<->", "!", "~", "not",
        "and", "or", "any", "all", "only", "atleast", "atmost", "exactly", "later", "2", "0",
        "true", "false", " ", "\n", "-", "<", "é", "x.1", "-1", "<-"]
soups = st.lists(st.sampled_from(SOUP), min_size=1, max_size=16).map("".join)


@settings(max_examples=1500, deadline=None)
@given(soups)
def test_parser_agrees_with_the_reference(text):
    """Same trees, same accepted texts, errors at the token the reference stops at."""
    if not text.strip():
        return
    try:
        expected, stop = ref_parse(text), None
    except _RefError as e:
        expected, stop = None, e.pos
    try:
        got = parse(text)
    except FormulaError as e:
        assert expected is None, f"rejected {text!r}: {e.message}"
        if e.message.startswith("unclosed"):
            assert stop == len(text.rstrip())        # the end; the column shows the bracket
            assert text[e.column - 1] in "({"
        elif "step bound" in e.message:
            assert e.column - 1 < stop and text[stop] == ","
        else:
            assert e.column == stop + 1, e.message
    else:
        assert got == expected
        assert str(got) == str(expected)


@settings(max_examples=200, deadline=None)
@given(st.one_of(st.builds(Later, st.deferred(lambda: formulas), st.none() | st.integers(0, 9)),
                 st.deferred(lambda: formulas)))
def test_reference_reads_the_canonical_text(f):
    assert ref_parse(str(f)) == f == parse(str(f))


long_soups = st.lists(st.sampled_from(SOUP + ["a & ", "not ", "(", "b)", " -> ", " <-> "]),
                      min_size=20, max_size=200).map("".join)


@settings(max_examples=200, deadline=None)
@given(st.one_of(soups, long_soups))
def test_fuzz_parse_returns_a_formula_or_raises_formula_error(text):
    try:
        f = parse(text)
    except FormulaError as e:
        assert 1 <= e.column <= len(text) + 1
        assert e.message and "\n" not in e.message
    else:
        assert isinstance(f, Formula)
        assert parse(str(f)) == f


# ---------------------------------------------------------------- deep and long inputs

def _nots(n):
    return "not " * (n // 2) + "!~" * (n // 4) + "a"


def _chain(step, start, n):
    """The truth value after n steps: value = step(value), from ``start``."""
    value = start
    for _ in range(n):
        value = step(value)
    return value


@pytest.mark.parametrize("text, depth, value", [
    (_nots(100_000), 100_000, lambda a, b, c: a),
    ("(" * 30_000 + "a" + ")" * 30_000, 0, lambda a, b, c: a),
    (" -> ".join(["a"] * 10_000 + ["b"]), 10_000, lambda a, b, c: (not a) or b),
    (" <-> ".join(["a", "b"] * 5_000), 9_999, lambda a, b, c: _iff_chain(a, b)),
    ("not (" * 10_000 + "a | b" + ") & c" * 10_000, 20_001,
     lambda a, b, c: _chain(lambda v: (not v) and c, a or b, 10_000)),
])
def test_deep_inputs_parse_and_evaluate(text, depth, value):
    f = parse(text)
    assert fold(f, lambda g: 0, lambda g, vs: 1 + max(vs, default=0)) == depth
    holds = predicate(f, {})
    for E in (frozenset(), frozenset({"a"}), frozenset({"b", "c"}), frozenset({"a", "c"})):
        assert holds(E) is value("a" in E, "b" in E, "c" in E)
    assert f.evaluate(frozenset({"a"})) is value(True, False, False)


@pytest.mark.parametrize("text", [
    _nots(20_000),
    "(" * 20_000 + "a" + ")" * 20_000,
    " -> ".join(["a"] * 10_000),
    "not (" * 5_000 + "a | b" + ") & c" * 5_000,
])
def test_deep_inputs_print_compare_hash_and_pickle(text):
    f = parse(text)
    again = parse(str(f))
    assert again == f and hash(again) == hash(f) and again is not f
    assert str(again) == str(f) and repr(again) == repr(f)
    assert f.names() == frozenset(n for n in "abc" if n in text)
    assert pickle.loads(pickle.dumps(f)) == f
    assert copy.deepcopy(f) == f
    assert f != parse(text.replace("a", "z", 1))


def _iff_chain(a, b):
    """a <-> b <-> a <-> ... <-> b (10^4 terms), grouped to the left."""
    v = a
    for x in [b, a] * 4_999 + [b]:
        v = v == x
    return v


def test_long_flat_formula_parses_in_linear_time_ish():
    """A 10^5-term conjunction: parse, names, check_names and evaluation all work."""
    n = 100_000
    f = parse(" & ".join(f"any({{v{i}, w{i}}})" for i in range(n)))
    assert isinstance(f, And) and len(f.args) == n
    names = f.names()
    assert len(names) == 2 * n
    check_names(f, names, {})
    assert not f.evaluate(frozenset({"v1"}))
    assert f.evaluate(frozenset(f"w{i}" for i in range(n)))


# ---------------------------------------------------------------- fold

def _ref_post_order(f, out):
    for c in f.children():
        _ref_post_order(c, out)
    out.append(f)
    return out


@settings(max_examples=200, deadline=None)
@given(st.deferred(lambda: formulas))
def test_fold_calls_in_post_order_with_the_children_values(f):
    seen = []

    def leaf(g):
        seen.append(g)
        return (type(g).__name__,)

    def node(g, values):
        seen.append(g)
        assert len(values) == len(g.children())
        return (type(g).__name__, *values)

    def ref(g):
        return (type(g).__name__, *map(ref, g.children())) if not g._leaf else (type(g).__name__,)

    assert fold(f, leaf, node) == ref(f)
    order = _ref_post_order(f, [])
    # each distinct object once, in the order of its first post-order occurrence
    firsts = list({id(g): g for g in reversed(order)}.values())[::-1]
    assert [id(g) for g in seen] == [id(g) for g in sorted(firsts, key=lambda g: next(
        i for i, h in enumerate(order) if h is g))]


def test_fold_folds_a_shared_subformula_once():
    shared = parse("a & b")
    f = Or((shared, Not(shared), Implies(shared, shared)))
    calls = []
    size = fold(f, lambda g: calls.append(g) or 1, lambda g, vs: calls.append(g) or 1 + sum(vs))
    assert size == 1 + 3 + 4 + 7       # the value is reused wherever the object occurs
    assert sum(1 for g in calls if g is shared) == 1
    assert len(calls) == 6              # a, b, shared, Not, Implies, Or


# ---------------------------------------------------------------- equality, hashing, pickling

def _ref_tuple(f):
    if isinstance(f, Const):
        return ("C", f.value)
    if isinstance(f, Atom):
        return ("A", f.name)
    if isinstance(f, SetTest):
        return ("S", f.kind, tuple(f.names))
    if isinstance(f, Count):
        return ("N", f.kind, f.k, tuple(f.names))
    if isinstance(f, Later):
        return ("L", f.k, _ref_tuple(f.arg))
    return (type(f).__name__, *map(_ref_tuple, f.children()))


@settings(max_examples=300, deadline=None)
@given(st.deferred(lambda: formulas), st.deferred(lambda: formulas))
def test_equality_and_hash_are_structural(f, g):
    assert (f == g) == (_ref_tuple(f) == _ref_tuple(g))
    assert (f != g) == (_ref_tuple(f) != _ref_tuple(g))
    assert f == f and not (f != f)
    if f == g:
        assert hash(f) == hash(g)
    twin = parse(str(f))
    assert twin == f and hash(twin) == hash(f)
    assert pickle.loads(pickle.dumps(f)) == f
    assert (f == "a") is False and f != 1


def test_hash_differs_across_kinds_and_fields():
    variants = [Const(True), Const(False), a, b, Not(a), Not(b), And((a, b)), Or((a, b)),
                And((b, a)), And(()), Or(()), Implies(a, b), Implies(b, a), Iff(a, b),
                SetTest("any", ("a",)), SetTest("all", ("a",)), Count("atleast", 1, ("a",)),
                Count("atleast", 2, ("a",)), Count("atmost", 1, ("a",)), Later(a), Later(a, 0),
                Later(a, 1), Later(b)]
    for i, x in enumerate(variants):
        for y in variants[i + 1:]:
            assert x != y
    assert len({hash(x) for x in variants}) >= len(variants) - 1   # collisions are rare


def test_pickle_keeps_degenerate_trees_and_rehashes():
    for f in (And((a,)), And(()), Or((Not(a),)), Later(And((a, b)), 3), Const(True)):
        g = pickle.loads(pickle.dumps(f))
        assert g == f and type(g) is type(f) and repr(g) == repr(f) and hash(g) == hash(f)


# ---------------------------------------------------------------- evaluation, any depth

def _ref_eval(f, E, groups):
    """The MODEL §3 semantics, written out recursively (small formulas only)."""
    def mem(names):
        out = set()
        for n in names:
            out |= set(groups[n]) if n in groups else {n}
        return out
    if isinstance(f, Const):
        return bool(f.value)
    if isinstance(f, Atom):
        return bool(E & set(groups[f.name])) if f.name in groups else f.name in E
    if isinstance(f, Not):
        return not _ref_eval(f.arg, E, groups)
    if isinstance(f, And):
        return all([_ref_eval(x, E, groups) for x in f.args])
    if isinstance(f, Or):
        return any([_ref_eval(x, E, groups) for x in f.args])
    if isinstance(f, Implies):
        return (not _ref_eval(f.left, E, groups)) or _ref_eval(f.right, E, groups)
    if isinstance(f, Iff):
        return _ref_eval(f.left, E, groups) == _ref_eval(f.right, E, groups)
    if isinstance(f, Later):
        return _ref_eval(f.arg, E, groups)
    S = mem(f.names)
    n = len(E & S)
    return {"any": n > 0, "all": S <= E, "only": E <= S, "atleast": n >= getattr(f, "k", 0),
            "atmost": n <= getattr(f, "k", 0), "exactly": n == getattr(f, "k", 0)}[f.kind]


@settings(max_examples=300, deadline=None)
@given(st.deferred(lambda: formulas), st.lists(worlds(), min_size=1, max_size=4),
       st.sampled_from([0, 1, 2, 3, 50]), st.booleans())
def test_evaluation_agrees_with_the_reference_at_every_closure_depth(f, cases, depth, later):
    from synth.model import formula as module
    if later:
        f = Later(f, 1)
    old = module.CLOSURE_DEPTH
    module.CLOSURE_DEPTH = depth
    try:
        for estimate, groups in cases:
            expected = _ref_eval(f, estimate, groups)
            assert predicate(f, groups)(estimate) is expected
            assert f.evaluate(estimate, groups) is expected
    finally:
        module.CLOSURE_DEPTH = old
