"""Reading a large p-graph file straight into arrays (MODEL §5), or declining to.

:func:`pgraph_arrays` reads the bytes of a p-graph file with numpy and
returns its :class:`~synth.model.arrays.GraphArrays` without making a
Python object per vertex, edge or label: the strings are located by their
quotes, the structure between them is matched by regular expressions over
a skeleton (each string one ``"``), and vertex names are interned by
packing each name's bytes into 64-bit words and sorting.  Groups given by
``blocks`` and ``block_groups`` (:mod:`synth.files.blocks`, as ``import-pddl``
writes them) are read too: the blocks off the skeleton, the block indices by
``json``.

It only ever says yes to a file that the reference reader
(:func:`synth.files.io.load_pgraph`) accepts, with the same graph.  It
returns None, and the caller reads the file the reference way (which then
names the file, key and value of any fault), whenever the file is smaller
than ``min_bytes``, is not plain ASCII, holds a backslash escape, a number
(but the block indices of ``block_groups``) or a literal, a key given
twice, a name longer than :data:`MAX_NAME_BYTES`, or anything the
reference would refuse: the limits of :mod:`synth.files.limits` hold
because nothing outside them gets this far.

Functions
---------
pgraph_arrays
"""

from __future__ import annotations

import json
import os
import re
from pathlib import Path

import numpy as np
from numpy.lib.stride_tricks import as_strided

from synth.files.blocks import BLOCK_KEYS
from synth.files.limits import check_document
from synth.model.arrays import INDEX, GraphArrays
from synth.model.pgraph import ACT, OBS

__all__ = ["pgraph_arrays", "MAX_NAME_BYTES"]

#: Longer strings send the file to the reference reader.
MAX_NAME_BYTES = 128

_KEYS = ("vertices", "initial", "edges", "groups", "actions", "observations") + BLOCK_KEYS
_Q = ord('"')
_OPEN = np.zeros(256, np.int8)
_OPEN[[ord("{"), ord("[")]] = 1
_OPEN[[ord("}"), ord("]")]] = -1
_VERTICES = re.compile(rb'\{(?:":"(?:,":")*)?\}')
_EDGE = rb'\[",",(?:"|\[(?:"(?:,")*)\])\]'
_EDGES = re.compile(rb'\[(?:' + _EDGE + rb'(?:,' + _EDGE + rb')*)?\]')
_BLOCK = rb'\[(?:"(?:,")*)?\]'
_BLOCKS = re.compile(rb'\[(?:' + _BLOCK + rb'(?:,' + _BLOCK + rb')*)?\]')


class _Decline(Exception):
    """The file is not for this reader (the reference one decides)."""


def pgraph_arrays(path: str | os.PathLike, min_bytes: int = 0) -> GraphArrays | None:
    """The p-graph in the file ``path`` as arrays, or None to leave it to the reference reader.

    When it returns arrays, ``load_pgraph(path)`` would return a PGraph with
    the same vertices (in file order), types, initial vertices, edges
    (merged as :meth:`PGraph.build` merges them), alphabets and groups.
    """
    try:
        with open(path, "rb") as f:
            data = f.read()
        if len(data) < min_bytes:
            return None
        return _read(data)
    except (_Decline, OSError, ValueError, KeyError, TypeError, IndexError):
        return None


_CHUNK = 1 << 21
_FEW_LABELS = 64         # distinct labels found by comparison rather than by sorting


class _Strings:
    """Strings of the buffer ``buf``: where each starts (after its quote) and its length."""

    def __init__(self, buf: np.ndarray, starts: np.ndarray, lens: np.ndarray):
        self.buf, self.starts, self.lens = buf, starts, lens

    def take(self, which: np.ndarray) -> "_Strings":
        return _Strings(self.buf, self.starts[which], self.lens[which])

    def words(self, width: int) -> np.ndarray:
        """Each string's bytes, zero-padded to ``8 * width``, as ``width`` uint64 words
        (big-endian, so they compare as the strings do)."""
        if len(self.lens) and int(self.lens.max()) > 8 * width:
            raise _Decline("a string too long")
        buf, n = self.buf, len(self.buf)
        rows = as_strided(buf, shape=(n - 7, 8), strides=(1, 1))
        out = np.empty((len(self.starts), width), np.uint64)
        for j in range(width):
            pos = self.starts + 8 * j
            at = np.minimum(pos, n - 8)
            w = rows[at].view(">u8")[:, 0].astype(np.uint64)
            w <<= ((pos - at) * 8).astype(np.uint64)
            keep = np.clip(self.lens - 8 * j, 0, 8)
            mask = np.where(keep > 0, np.uint64(0xFFFFFFFFFFFFFFFF)
                            << ((8 - np.maximum(keep, 1)) * 8).astype(np.uint64), np.uint64(0))
            out[:, j] = w & mask
        return out

    def text(self) -> list[str]:
        """The strings themselves (ASCII)."""
        if not len(self.starts):
            return []
        step = self.lens + 1
        sep = np.repeat(self.starts, step) + (
            np.arange(int(step.sum())) - np.repeat(np.cumsum(step) - step, step))
        chars = self.buf[sep]
        chars[np.cumsum(step) - 1] = ord("\n")
        return chars.tobytes().decode("ascii").split("\n")[:-1]


class _Quoted(_Strings):
    """The strings of a file, by their quotes (int32 positions); ``take`` makes the
    starts and lengths of the ones asked for only."""

    def __init__(self, buf: np.ndarray, opens: np.ndarray, closes: np.ndarray):
        self.buf, self.opens, self.closes = buf, opens, closes

    def take(self, which: np.ndarray) -> _Strings:
        o = self.opens[which]
        return _Strings(self.buf, o + 1, self.closes[which] - o - 1)


def _fold(words: np.ndarray) -> np.ndarray:
    """One 64-bit key per row of words (the word itself when there is one)."""
    h = words[:, 0].copy()
    for j in range(1, words.shape[1]):
        h = h * np.uint64(0x9E3779B97F4A7C15) + words[:, j]
    return h


class _Interned:
    """Distinct strings with an exact lookup: an open-addressing hash table of 64-bit keys
    (linear probing, filled and probed a round at a time with numpy), each hit checked
    word by word."""

    def __init__(self, strings: _Strings, width: int, unique: bool):
        self.width = width
        self.words = strings.words(width)
        self.key = key = _fold(self.words)
        bits = max(4, (2 * len(key)).bit_length())
        self.mask = (1 << bits) - 1
        self.shift = np.uint64(64 - bits)
        self.table = table = np.full(1 << bits, -1, INDEX)
        todo = np.arange(len(key), dtype=INDEX)
        slot = self._home(key)
        while len(todo):
            held = table[slot]
            free = held < 0
            if unique and (self.key[held[~free]] == key[todo[~free]]).any():
                raise _Decline("a name twice, or two names with one key")
            won = np.zeros(len(todo), bool)
            _, first = np.unique(slot[free], return_index=True)
            won[np.flatnonzero(free)[first]] = True
            table[slot[won]] = todo[won]
            slot = np.where(free, slot, (slot + 1) & self.mask)[~won]
            todo = todo[~won]

    def _home(self, key: np.ndarray) -> np.ndarray:
        return ((key * np.uint64(0x9E3779B97F4A7C15)) >> self.shift).astype(INDEX)

    def find(self, strings: _Strings) -> np.ndarray:
        """The index of each string; _Decline if one is not among them."""
        if len(strings.lens) and int(strings.lens.max()) > 8 * self.width:
            raise _Decline("an unknown name")
        words = strings.words(self.width)
        key = _fold(words)
        out = np.empty(len(key), INDEX)
        todo = np.arange(len(key), dtype=INDEX)
        slot = self._home(key)
        while len(todo):
            held = self.table[slot]
            if (held < 0).any():
                raise _Decline("an unknown name")
            hit = self.key[held] == key[todo]
            out[todo[hit]] = held[hit]
            todo, slot = todo[~hit], (slot[~hit] + 1) & self.mask
        if self.width > 1 and not (self.words[out] == words).all():   # one word: the key
            raise _Decline("an unknown name")
        return out


def _width(*lens: np.ndarray) -> int:
    longest = max((int(x.max()) for x in lens if len(x)), default=1)
    if longest > MAX_NAME_BYTES:
        raise _Decline("a long name")
    return max(1, -(-longest // 8))


def _scan(data: bytes, buf: np.ndarray) -> tuple[np.ndarray, np.ndarray, bytes]:
    """(opening quotes, closing quotes, skeleton): the skeleton is the bytes outside
    strings but whitespace, each string as its opening ``"``.  Chunk by chunk."""
    opens, closes, skel = [], [], []
    inside_at_start = False
    spaces = 0
    for a in range(0, len(buf), _CHUNK):
        c = buf[a:a + _CHUNK]
        q = np.flatnonzero(c == _Q)
        op, cl = (q[1::2], q[0::2]) if inside_at_start else (q[0::2], q[1::2])
        marks = np.zeros(len(c) + 1, np.int8)
        marks[0] = inside_at_start
        marks[op] += 1
        marks[cl + 1] -= 1
        inside = np.cumsum(marks[:-1], dtype=np.int8).view(bool)   # quotes and strings
        keep = c > 0x20                 # not whitespace (nor another control character)
        spaces += len(c) - np.count_nonzero(keep)
        if (inside & (c < 0x20)).any():
            raise _Decline("a control character in a string")
        keep &= ~inside
        keep[op] = True
        skel.append(c[keep].tobytes())
        opens.append((op + a).astype(np.int32))
        closes.append((cl + a).astype(np.int32))
        inside_at_start ^= bool(len(q) % 2)
    if inside_at_start:
        raise _Decline("an unterminated string")
    if spaces != sum(data.count(w) for w in (b" ", b"\t", b"\n", b"\r")):
        raise _Decline("a control character outside strings")
    opens, closes = np.concatenate(opens), np.concatenate(closes)
    if (opens[1:] == closes[:-1] + 1).any():
        raise _Decline("two strings without a separator")
    return opens, closes, b"".join(skel)


_BRACKET = re.compile(rb"[\[\]{}]")


_ITEM = {"vertices": (b"{", b'":"', b"}"), "edges": (b"[", b'[",","]', b"]")}
_SHAPES = {"vertices": _VERTICES, "edges": _EDGES, "blocks": _BLOCKS}


def _plain_end(text: bytes, a: int, key: str) -> int | None:
    """The end of a vertices object or an edges list at ``a`` when it is laid out the
    common way (no label lists): compared with that layout byte for byte."""
    opening, item, closing = _ITEM[key]
    stop = text.find(closing * 2, a) + 1 if key == "edges" else text.find(closing, a)
    if stop <= 0 or text[a:a + 1] != opening:
        return None
    m = (stop - a) // (len(item) + 1)
    if m < 1 or text[a:stop + 1] != opening + b",".join([item] * m) + closing:
        return None
    return stop + 1


def _end(text: bytes, a: int, key: str) -> int:
    """Where the value of top-level ``key`` that starts at ``a`` ends (skeleton positions)."""
    if key in _SHAPES:
        plain = _plain_end(text, a, key) if key in _ITEM else None
        if plain is not None:
            return plain
        m = _SHAPES[key].match(text, a)
        if m is None:
            raise _Decline(key)
        return m.end()
    if text[a:a + 1] not in (b"[", b"{"):
        raise _Decline(key)
    depth = 0
    for m in _BRACKET.finditer(text, a):
        depth += 1 if m.group() in (b"[", b"{") else -1
        if depth == 0:
            return m.end()
    raise _Decline(key)


def _read(data: bytes) -> GraphArrays:
    if b"\\" in data:
        raise _Decline("escapes")
    buf = np.frombuffer(data, np.uint8)
    if buf.max() >= 128:
        raise _Decline("not ASCII")
    opens, closes, text = _scan(data, buf)
    strings = _Quoted(buf, opens, closes)
    if text[:1] != b"{" or text[-1:] != b"}":
        raise _Decline("not one object")
    spans: dict = {}
    pos, counted, quotes = 1, 0, 0      # quotes: the strings before position ``counted``
    while True:
        if text[pos:pos + 2] != b'":':
            raise _Decline("not one object")
        quotes += text.count(b'"', counted, pos)
        k, counted = quotes, pos
        (key,) = strings.take(np.array([k])).text()
        if key in spans or key not in _KEYS:
            raise _Decline("keys")
        end = _end(text, pos + 2, key)
        spans[key] = (pos + 2, end, k + 1, k)
        if text[end:end + 1] == b"," and end + 1 < len(text) - 1:
            pos = end + 1
        elif end == len(text) - 1:
            break
        else:
            raise _Decline("not one object")
    if not {"vertices", "initial", "edges"} <= set(spans):
        raise _Decline("keys")
    a, z = spans.get("block_groups", (0, 0))[:2]      # numbers only there (block indices)
    if text[:a].translate(None, b'"{}[]:,') or text[z:].translate(None, b'"{}[]:,'):
        raise _Decline("a number or a literal")
    return _graph(data, np.frombuffer(text, np.uint8), text, strings, opens, spans)


def _small(data: bytes, strings: "_Quoted", opens: np.ndarray, spans: dict, key: str,
           checked: bool = True):
    """A small section (initial, groups, alphabets, block groups) read by ``json`` with the
    limits held: the bytes after its key's colon up to the next key (or the closing
    brace).  ``checked=False`` leaves the limits to the caller, which then accepts only
    a shape within them (the file is ASCII without escapes, so no string breaks one)."""
    k = spans[key][3]
    after = int(strings.closes[k]) + 1
    nxt = [int(opens[s[3]]) for s in spans.values() if s[3] > k]
    stop = min(nxt) if nxt else data.rindex(b"}")
    raw = data[after:stop].decode("ascii").strip()
    if not raw.startswith(":"):
        raise _Decline(key)
    raw = raw[1:].strip()
    if nxt:
        if not raw.endswith(","):
            raise _Decline(key)
        raw = raw[:-1]

    def no_twice(pairs):
        out = dict(pairs)
        if len(out) != len(pairs):
            raise _Decline("a key twice")
        return out

    value = json.loads(raw, object_pairs_hook=no_twice, parse_constant=_no_constant)
    if checked:
        check_document(value)
    return value


def _no_constant(name: str):
    raise _Decline(name)


def _strings_of(values: list) -> _Strings:
    """Python strings as a _Strings (for lookups); each must be a non-empty string."""
    if not all(type(v) is str and v for v in values):
        raise _Decline("not a list of names")
    joined = np.frombuffer(("\n".join(values) + "\n" + "\0" * 8).encode("ascii"), np.uint8)
    lens = np.fromiter(map(len, values), INDEX, len(values))
    starts = np.cumsum(lens + 1) - lens - 1
    return _Strings(joined, starts, lens)


def _edge_tokens(skel: np.ndarray, text: bytes, a: int, z: int, k0: int):
    """(source, target, label) string numbers and the edge of each label, of the edges
    section ``a:z`` of the skeleton whose first string is number ``k0``."""
    m = text.count(b"[", a, z) - 1
    plain = b"[" + b",".join([b'[",","]'] * m) + b"]" if m > 0 else b"[]"
    if text[a:z] == plain:                          # one label per edge: triples
        first = np.arange(k0, k0 + 3 * m, 3, dtype=np.int32)
        return first, first + 1, first + 2, np.arange(m, dtype=np.int32)
    sk = skel[a:z]
    depth = np.cumsum(_OPEN[sk], dtype=np.int8)     # a string's depth: 2 in an edge, 3 in a list
    tpos = np.flatnonzero(sk == _Q).astype(np.int32)
    is_src = depth[tpos] == 2
    tpos -= 1
    is_src &= sk[tpos] == ord("[")
    del tpos, depth
    is_dst = np.r_[False, is_src[:-1]]              # the string after a source
    is_lab = ~(is_src | is_dst)
    et = np.arange(k0, k0 + len(is_src), dtype=np.int32)
    edge = np.cumsum(is_src, dtype=np.int32) - 1
    return et[is_src], et[is_dst], et[is_lab], edge[is_lab]


def _labels(strings: _Strings) -> tuple[list[str], np.ndarray]:
    """(the distinct labels, sorted; the index of each string among them).  A few
    distinct labels are found by comparing every key with each in turn; many, by sorting."""
    words = strings.words(_width(strings.lens))
    key = _fold(words)
    first: list[int] = []
    inverse = np.full(len(key), -1, INDEX)
    unknown = np.ones(len(key), bool)
    for k in range(_FEW_LABELS):
        i = int(np.argmax(unknown)) if len(key) else 0
        if not len(key) or not unknown[i]:
            break
        same = key == key[i]
        inverse[same] = k
        unknown &= ~same
        first.append(i)
    else:
        _, first, inverse = np.unique(key, return_index=True, return_inverse=True)
        first, inverse = first.tolist(), inverse.ravel()
    if len(key) and words.shape[1] > 1 and not (words[np.array(first)][inverse] == words).all():
        raise _Decline("two labels with one key")
    found = strings.take(np.array(first, INDEX)).text()
    labels = sorted(found)
    at = {x: k for k, x in enumerate(labels)}
    relabel = np.array([at[x] for x in found], INDEX)
    return labels, relabel[inverse] if len(inverse) else np.zeros(0, INDEX)


def _graph(data, skel, text, strings, opens, spans) -> GraphArrays:
    a, z, k0, _ = spans["vertices"]
    nv = (z - a - 1) // 4
    if nv < 1:
        raise _Decline("no vertex")
    vt = k0 + 2 * np.arange(nv, dtype=INDEX)
    keys, values = strings.take(vt), strings.take(vt + 1)
    if not keys.lens.min() > 0:
        raise _Decline("an empty name")
    if (values.lens != 3).any():
        raise _Decline("a vertex type")
    kinds = values.words(1)[:, 0]
    act_word, obs_word = (np.frombuffer(t.encode().ljust(8, b"\0"), ">u8").astype(np.uint64)[0]
                          for t in (ACT, OBS))
    act = kinds == act_word
    if not (act | (kinds == obs_word)).all():
        raise _Decline("a vertex type")

    a, z, k0, _ = spans["edges"]
    ends_u, ends_v, lab_tok, lab_edge = _edge_tokens(skel, text, a, z, k0)
    lab_strings = strings.take(lab_tok)
    if len(lab_strings.lens) and not lab_strings.lens.min() > 0:
        raise _Decline("an empty label")
    us, vs = strings.take(ends_u), strings.take(ends_v)
    del ends_u, ends_v, lab_tok
    vertices = _Interned(keys, _width(keys.lens, us.lens, vs.lens), unique=True)
    src = vertices.find(us)
    del us
    dst = vertices.find(vs)
    del vs
    if (act[src] == act[dst]).any():
        raise _Decline("an edge joins two vertices of one type")
    names = keys.text()
    labels, lab = _labels(lab_strings)
    del lab_strings
    lsrc, ldst = src[lab_edge], dst[lab_edge]
    del src, dst, lab_edge
    kind = act[lsrc]
    as_action = set(np.flatnonzero(np.bincount(lab[kind], minlength=len(labels))).tolist())
    as_observation = set(np.flatnonzero(np.bincount(lab[~kind],
                                                    minlength=len(labels))).tolist())
    if as_action & as_observation:
        raise _Decline("an event both an action and an observation")
    acts = {labels[k] for k in as_action}
    obss = {labels[k] for k in as_observation}

    declared = {}
    for k in ("actions", "observations"):
        if k in spans:
            value = _small(data, strings, opens, spans, k)
            if not isinstance(value, list):
                raise _Decline(k)
            _strings_of(value)
            declared[k] = set(value)
    da, do = declared.get("actions", set()), declared.get("observations", set())
    if ("actions" in declared and not acts <= da) or \
            ("observations" in declared and not obss <= do) or acts & do or obss & da or da & do:
        raise _Decline("the declared alphabets")
    lookup = _Lookup(vertices)
    initial = _small(data, strings, opens, spans, "initial")
    if not isinstance(initial, list) or not initial:
        raise _Decline("initial")
    init = np.unique(lookup(initial))
    if len(np.unique(act[init])) != 1:
        raise _Decline("initial vertices of two types")
    groups = {}
    if "groups" in spans:
        raw = _small(data, strings, opens, spans, "groups")
        if not isinstance(raw, dict):
            raise _Decline("groups")
        for g, members in raw.items():
            if not isinstance(members, list):
                raise _Decline("a group")
            groups[g] = np.unique(lookup(members)) if members else np.zeros(0, INDEX)
    if "blocks" in spans or "block_groups" in spans:
        groups.update(_block_groups(data, skel, strings, opens, spans, vertices, groups))
    return GraphArrays(names, act, init.astype(INDEX), labels, lsrc.astype(INDEX), lab,
                       ldst.astype(INDEX), frozenset(acts | da), frozenset(obss | do), groups)


def _block_groups(data, skel, strings, opens, spans, vertices, groups) -> dict:
    """The groups of ``block_groups`` over ``blocks`` (MODEL §5, :mod:`synth.files.blocks`):
    each a sorted array of the vertices of its blocks.  The blocks are read off the
    skeleton (block i's members are the strings after its (i+2)-th ``[``); anything
    the reference would refuse (an unknown member, a block index that is no int in
    range, a name also in ``groups``) declines."""
    blocks, block, members = 0, np.zeros(0, INDEX), np.zeros(0, INDEX)
    if "blocks" in spans:
        a, z, k0, _ = spans["blocks"]
        sk = skel[a:z]
        brackets = np.flatnonzero(sk == ord("["))
        quotes = np.flatnonzero(sk == _Q)
        blocks = len(brackets) - 1
        block = np.searchsorted(brackets, quotes) - 2   # the outer list's [ comes first
        members = vertices.find(strings.take(np.arange(k0, k0 + len(quotes))))
    raw = {}                # checked here: a flat object of lists of block indices in range
    if "block_groups" in spans:
        raw = _small(data, strings, opens, spans, "block_groups", checked=False)
    if not isinstance(raw, dict) or set(raw) & set(groups):
        raise _Decline("block_groups")
    out = {}
    for g, ids in raw.items():
        if not isinstance(ids, list) or not all(type(i) is int for i in ids):
            raise _Decline("a block group")
        ids = np.array(ids, INDEX)
        if len(ids) and not (0 <= ids.min() and ids.max() < blocks):
            raise _Decline("a block index")
        chosen = np.zeros(blocks, bool)
        chosen[ids] = True
        mask = np.zeros(len(vertices.key), bool)
        mask[members[chosen[block]]] = True
        out[g] = np.flatnonzero(mask).astype(INDEX)
    return out


class _Lookup:
    """Vertex indices of a list of Python strings (each must name a vertex)."""

    def __init__(self, vertices: _Interned):
        self.vertices = vertices

    def __call__(self, values: list) -> np.ndarray:
        return self.vertices.find(_strings_of(values))
