"""Tests of synth.files.limits: the input limits of MODEL §5, each at its boundary."""

from __future__ import annotations

from synth.deadline import Deadline

import json
import time

from types import MappingProxyType

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from synth.errors import InputError, Timeout
from synth.files import limits
from synth.files.limits import (MAX_DEPTH, MAX_FORMULA_CHARS, MAX_FORMULA_DEPTH, MAX_INT_DIGITS,
                                check_document, check_formula_depth, check_formula_text,
                                key_text, member_key, on_time, read_document, short)
from synth.model.formula import parse


def refused(fn, *args, **kwargs) -> InputError:
    with pytest.raises(InputError) as info:
        fn(*args, **kwargs)
    return info.value


def nested(depth: int, leaf=None):
    """A list nested ``depth`` deep (the outer list is level 1), built without recursion."""
    value = [] if leaf is None else [leaf]
    for _ in range(depth - 1):
        value = [value]
    return value


# ------------------------------------------------------------------ JSON documents

def test_depth_limit_is_exact():
    check_document(nested(MAX_DEPTH))
    err = refused(check_document, nested(MAX_DEPTH + 1), file="g.json")
    assert err.file == "g.json"
    assert err.key == "[0]" * MAX_DEPTH
    assert f"nest at most {MAX_DEPTH} levels" in str(err)


def test_depth_counts_objects_too():
    doc: object = {}
    for k in range(MAX_DEPTH - 1):
        doc = {f"k{k}": doc}
    check_document(doc)
    err = refused(check_document, {"top": doc})
    assert err.key.startswith("top.k") and err.key.count(".") == MAX_DEPTH - 1


def test_a_document_nested_far_too_deep_is_refused_without_recursion():
    err = refused(check_document, nested(200_000))
    assert len(repr(err.value)) < 100


@pytest.mark.parametrize("value", [10 ** MAX_INT_DIGITS - 1, -(10 ** MAX_INT_DIGITS - 1), 0,
                                   True, 1.5])
def test_integers_within_the_limit_pass(value):
    check_document({"weight": value})


@pytest.mark.parametrize("value", [10 ** MAX_INT_DIGITS, -(10 ** MAX_INT_DIGITS), 10 ** 5000],
                         ids=["limit", "-limit", "5001 digits"])
def test_long_integers_are_refused_with_their_key(value):
    err = refused(check_document, {"edges": [["a", "b", value]]}, file="g.json")
    assert (err.file, err.key) == ("g.json", "edges[0][2]")
    assert f"at most {MAX_INT_DIGITS} digits" in str(err)
    assert len(str(err)) < 200


def test_lone_surrogates_are_refused_in_values_and_member_names():
    err = refused(check_document, {"vertices": {"a": "act", "b\udc80": "obs"}}, file="w.json")
    assert err.key == "vertices" and "U+DC80" in str(err)
    err = refused(check_document, {"groups": {"g": ["\ud800"]}})
    assert err.key == "groups.g[0]" and "U+D800" in str(err)
    str(err).encode("utf-8")          # the message itself is printable


@pytest.mark.parametrize("doc, key", [
    ({"vertices": {"a": "act\udc80"}}, "vertices.a"),            # a member's value
    ("\ud800", None),                                            # the document itself
    ((("a", "b"), ("c", "\udfff")), "[1][1]"),                     # tuples, not lists
    (MappingProxyType({"g": ["x", MappingProxyType({"\ud801": 1})]}), "g[1]"),  # not dicts
], ids=["member value", "root", "tuples", "other mappings"])
def test_lone_surrogates_are_refused_wherever_the_string_is(doc, key):
    err = refused(check_document, doc, file="w.json")
    assert (err.file, err.key) == ("w.json", key) and "surrogate" in str(err), str(err)


@pytest.mark.parametrize("scalar", [None, True, 2.5, 7])
def test_scalars_do_not_end_the_check(scalar):
    """Whatever the check meets first, the rest of the document is still checked."""
    err = refused(check_document, [["\ud800"], scalar, {"k": [10 ** 5000]}, scalar])
    assert err.key in ("[0][0]", "[2].k[0]"), err.key
    assert refused(check_document, [["\ud800"], scalar]).key == "[0][0]"


def test_other_mappings_and_tuples_are_checked_like_objects_and_arrays():
    err = refused(check_document, MappingProxyType({"edges": (("a", "b", 10 ** 5000),)}))
    assert err.key == "edges[0][2]"
    deep: object = 1
    for _ in range(40):
        deep = (deep,)
    assert "nest at most" in str(refused(check_document, {"e": deep}))
    check_document(MappingProxyType({"ok": ("a", 1, 2.5, None, True)}))


def test_surrogate_pairs_and_other_unicode_pass():
    check_document({"vertices": {"😀": "act", "é": "obs", "\u2028": "act"}})
    assert read_document('{"a": "\\ud83d\\ude00"}') == {"a": "😀"}


def test_read_document_refuses_long_integers_at_their_key():
    digits = "9" * (MAX_INT_DIGITS + 1)
    err = refused(read_document, f'{{"edges": [1, {digits}]}}', file="g.json")
    assert (err.file, err.key) == ("g.json", "edges[1]")
    assert read_document(f'[{"9" * MAX_INT_DIGITS}, -{"9" * MAX_INT_DIGITS}]') == \
        [10 ** MAX_INT_DIGITS - 1, -(10 ** MAX_INT_DIGITS - 1)]
    err = refused(read_document, "[" + "1" * 5000 + "]")
    assert err.key == "[0]" and "5000" in str(err)


@pytest.mark.parametrize("constant", ["NaN", "Infinity", "-Infinity"])
def test_read_document_refuses_non_json_constants(constant):
    err = refused(read_document, f'{{"w": [{constant}]}}', file="p.json")
    assert err.key == "w[0]" and constant in str(err)


def test_read_document_refuses_deep_text_that_the_decoder_cannot_follow():
    err = refused(read_document, "[" * 100_000 + "]" * 100_000, file="d.json")
    assert err.file == "d.json" and "nested too deeply" in str(err)


def test_read_document_propagates_invalid_json():
    with pytest.raises(json.JSONDecodeError):
        read_document("{")


def test_the_deadline_stops_a_long_walk():
    with pytest.raises(Timeout):
        check_document(list(range(100_000)), deadline=Deadline(time.monotonic() - 1))
    check_document(list(range(100_000)), deadline=Deadline(time.monotonic() + 600))


# ------------------------------------------------------------------ keys and short values

def test_keys():
    assert key_text(()) is None
    assert key_text((0, "a b", "c")) == '[0]["a b"].c'
    assert key_text(("vertices", "\ud800")) == 'vertices["\\ud800"]'
    assert member_key(None, "a b") == '["a b"]'
    assert member_key("x", "a-b_1") == "x.a-b_1"


json_values = st.recursive(
    st.none() | st.booleans() | st.integers(-10 ** 6, 10 ** 6) | st.text(max_size=30)
    | st.floats(allow_nan=False),
    lambda inner: st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=5), inner,
                                                               max_size=4)
    | st.lists(inner, max_size=3).map(tuple),
    max_leaves=30)


@settings(max_examples=300, deadline=None)
@given(json_values, st.integers(10, 120))
def test_short_is_repr_or_a_prefix_of_it(value, limit):
    text = repr(short(value, limit))
    full = repr(value)
    if len(full) <= limit:
        assert short(value, limit) is value
    else:
        assert len(text) == limit and text.endswith("...")
        assert full.startswith(text[:-3])


def test_short_is_safe_for_huge_and_deep_values():
    assert "digits" in repr(short(10 ** 5000))
    assert repr(short(nested(100_000), 20)).startswith("[[[[")
    assert len(repr(short({"k": "x" * 10 ** 6}))) == 80


# ------------------------------------------------------------------ formulas

def test_formula_length_limit_is_exact():
    check_formula_text("a" * MAX_FORMULA_CHARS)
    err = refused(check_formula_text, "a" * (MAX_FORMULA_CHARS + 1))
    assert str(MAX_FORMULA_CHARS + 1) in str(err)


@pytest.mark.parametrize("text", [f"atleast({'9' * MAX_INT_DIGITS}, S)",
                                  f'any("{"1" * 40}")', "a" + "1" * 40, "1" * 20 + ".5",
                                  "x_" + "1" * 30])
def test_numbers_within_the_limit_and_names_pass(text):
    check_formula_text(text)


@pytest.mark.parametrize("text", [f"atleast({'9' * (MAX_INT_DIGITS + 1)}, S)",
                                  "1" * (MAX_INT_DIGITS + 1), f"exactly(1, {{{'2' * 5000}}})"],
                         ids=["count", "name", "set member"])
def test_long_numbers_in_formulas_are_refused(text):
    err = refused(check_formula_text, text)
    assert f"at most {MAX_INT_DIGITS} digits" in str(err)
    assert len(str(err)) < 200


@pytest.mark.parametrize("make, per_level", [
    (lambda d: "not " * d + "a", 1),
    (lambda d: "a -> " * d + "a", 1),
    (lambda d: "(" * 3 + "!" * d + "a" + ")" * 3, 1),
    (lambda d: "!(a & " * d + "b" + ")" * d, 2),
])
def test_formula_depth_limit_is_exact(make, per_level):
    def error_at(levels):
        text = make(levels)
        try:
            check_formula_depth(parse(text), text)
        except InputError as err:
            return err
        return None

    deepest_ok = MAX_FORMULA_DEPTH // per_level
    assert error_at(deepest_ok) is None
    err = error_at(deepest_ok + 1)
    assert err is not None and f"at most {MAX_FORMULA_DEPTH} operators" in str(err)
    assert repr(err.value).startswith(repr(make(deepest_ok + 1))[:20])


def test_flat_chains_and_parentheses_do_not_nest():
    text = " & ".join(["a"] * 5000)
    check_formula_depth(parse(text))
    check_formula_depth(parse("(" * 2000 + "a" + ")" * 2000))


def test_on_time():
    on_time(None, "x")
    on_time(Deadline(time.monotonic() + 60), "x")
    with pytest.raises(Timeout) as info:
        on_time(Deadline(time.monotonic() - 0.001), "loading the problem (stipulations[2])")
    assert info.value.phase == "loading the problem (stipulations[2])"
    assert "stipulations[2]" in str(info.value)


def test_limits_are_the_documented_ones():
    model = (limits.__file__.rsplit("/synth/", 1)[0]) + "/docs/MODEL.md"
    text = open(model, encoding="utf-8").read()
    for number in (MAX_DEPTH, MAX_INT_DIGITS, MAX_FORMULA_CHARS, limits.MAX_STIPULATION_CHARS,
                   MAX_FORMULA_DEPTH):
        assert f"{number:,}".replace(",", " ") in text or str(number) in text, number


# ------------------------------------------------------------------ what messages show

def test_refusals_show_a_prefix_of_the_value():
    digits = "9" * 5000
    err = refused(read_document, f"[{digits}]")
    assert repr(err.value).startswith("'9999") and len(repr(err.value)) == limits.SHOWN
    err = refused(read_document, "[NaN]")
    assert "(got 'NaN')" in str(err) and "NaN is not a JSON value" in str(err)
    err = refused(read_document, "[" * 100_000)
    assert repr(err.value).startswith("'[[[[") and len(repr(err.value)) == limits.SHOWN
    err = refused(check_document, {"n": 10 ** MAX_INT_DIGITS})
    assert f"(got {10 ** MAX_INT_DIGITS})" in str(err)
    err = refused(check_document, nested(MAX_DEPTH + 40))
    assert len(repr(err.value)) == limits.SHOWN
    err = refused(check_formula_text, "a" * (MAX_FORMULA_CHARS + 1))
    assert repr(err.value).startswith("'aaaa") and len(repr(err.value)) == limits.SHOWN
    err = refused(check_formula_text, "any(" + "7" * 100 + ")")
    assert repr(err.value).startswith("'7777") and len(repr(err.value)) == limits.SHOWN
    text = "!" * (MAX_FORMULA_DEPTH + 50) + "a"
    err = refused(check_formula_depth, parse(text), text)
    assert len(repr(err.value)) == limits.SHOWN
    assert refused(check_formula_depth, parse(text)).value is InputError._UNSET


def test_short_of_other_objects_and_integers_at_the_threshold():
    big = frozenset(range(100))
    assert repr(short(big, 20)) == repr(big)[:17] + "..."
    assert len(repr(short(big))) == 80
    assert short(frozenset({1})) == frozenset({1})
    assert short(2 ** 199 - 1) == 2 ** 199 - 1                  # 199 bits: shown
    assert repr(short(2 ** 199)) == "<an integer of about 60 digits>"
    assert repr(short(10 ** 5000)) == "<an integer of about 5001 digits>"
    assert repr(short([10 ** 70])) == "[<an integer of about 71 digits>]"


def test_the_deadline_is_seen_while_reading_text():
    with pytest.raises(Timeout) as info:
        read_document(json.dumps(list(range(20_000))), file="big.json",
                      deadline=Deadline(time.monotonic() - 1))
    assert info.value.phase == "reading big.json"
    with pytest.raises(Timeout) as info:
        check_document(list(range(20_000)), deadline=Deadline(time.monotonic() - 1))
    assert info.value.phase == "reading the input"


def test_on_time_is_strict(monkeypatch):
    monkeypatch.setattr(limits.time, "monotonic", lambda: 5.0)
    on_time(Deadline(5.0), "x")
    with pytest.raises(Timeout):
        on_time(Deadline(4.999), "x")


class _Node:
    """A formula-like tree that is not a dataclass (the depth check reads its ``__dict__``)."""

    def __init__(self, *kids):
        self.kids = kids


def test_depth_of_trees_that_are_not_dataclasses():
    from synth.model.formula import Atom, Not
    tree = Atom("a")
    for _ in range(MAX_FORMULA_DEPTH):
        tree = Not(tree)
    check_formula_depth(tree)
    check_formula_depth(_Node(_Node(), _Node()))          # no dataclass children: depth 0
    assert refused(check_formula_depth, Not(tree))


def test_depth_is_seen_in_every_operand():
    deep = "!" * MAX_FORMULA_DEPTH + "a"
    for text in (f"({deep}) -> b", f"b -> ({deep})", f"({deep}) <-> b", f"b <-> ({deep})",
                 f"({deep}) & b", f"b | ({deep})"):
        assert refused(check_formula_depth, parse(text)), text
        shallow = text.replace("!" * MAX_FORMULA_DEPTH, "!" * (MAX_FORMULA_DEPTH - 1))
        check_formula_depth(parse(shallow))
