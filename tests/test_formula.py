"""Tests of synth.model.formula: the stipulation grammar and semantics (MODEL §3)."""

from __future__ import annotations

import itertools

import pytest
from hypothesis import given, settings, strategies as st

from synth.errors import FormulaError, InputError
from synth.model.formula import (KEYWORDS, And, Atom, Const, Count, Formula, Iff, Implies, Not, Or,
                           SetTest, check_names, members, parse)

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
