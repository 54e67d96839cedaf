"""Groups by blocks in a p-graph file (MODEL §5): ``blocks`` and ``block_groups``.

A world with many vertices per state and a group per atom (an imported PDDL
problem: a state's act vertex and an obs vertex per applicable action, all
in every group of the state's atoms) would list each vertex in dozens of
groups.  The two optional keys say the same in a fraction of the text:

- ``blocks``: a list of lists of vertex ids;
- ``block_groups``: group name → list of block indices (0-based); the group
  holds every vertex of those blocks.

They add to ``groups`` (a name may not be in both).  :func:`block_groups`
reads them with located errors.

>>> from synth.files.checker import Checker
>>> block_groups(Checker("w.json"), {"blocks": [["s0", "s0.a"], ["s1"]],
...                                  "block_groups": {"at_x": [0, 1]}}, {"s0", "s0.a", "s1"}, {})
{'at_x': ['s0', 's0.a', 's1']}
>>> block_groups(Checker("w.json"), {"blocks": [["s0"]], "block_groups": {"g": [1]}}, {"s0"}, {})
Traceback (most recent call last):
...
synth.errors.InputError: w.json: block_groups.g[0]: names no block: there are 1 (got 1)
"""

from __future__ import annotations

from typing import Mapping

from synth.files.checker import Checker, json_type
from synth.files.limits import member_key

__all__ = ["BLOCK_KEYS", "block_groups"]

#: The p-graph keys of this module.
BLOCK_KEYS = ("blocks", "block_groups")


def block_groups(c: Checker, obj: Mapping, vertices, groups: Mapping) -> dict[str, list[str]]:
    """The groups ``obj["block_groups"]`` gives over ``obj["blocks"]`` (none if absent).

    ``vertices``: the known vertex ids; ``groups``: those given by ``groups``
    (a name in both is an error).  Errors name the key and the value.
    """
    raw_blocks = obj.get("blocks", [])
    if not isinstance(raw_blocks, (list, tuple)):
        c.fail(f"blocks must be a list of lists of vertex ids, not {json_type(raw_blocks)}",
               "blocks", raw_blocks)
    for i, block in enumerate(raw_blocks):
        if not isinstance(block, (list, tuple)):
            c.fail(f"a block must be a list of vertex ids, not {json_type(block)}",
                   f"blocks[{i}]", block)
        for x in block:
            if not isinstance(x, str) or x not in vertices:
                c.fail("a block member must be a known vertex id", f"blocks[{i}]", x)
    raw = obj.get("block_groups", {})
    if not isinstance(raw, Mapping):
        c.fail(f"block_groups must be an object (name → list of block indices), not "
               f"{json_type(raw)}", "block_groups", raw)
    return {name: _members(c, raw_blocks, member_key("block_groups", name), ids)
            for name, ids in raw.items() if name not in groups
            or c.fail("a group is given both in groups and in block_groups",
                      member_key("block_groups", name), name)}


def _members(c: Checker, blocks: list, key: str, ids: object) -> list[str]:
    """The vertices of the blocks ``ids`` lists (``key``: where, for errors)."""
    if not isinstance(ids, (list, tuple)):
        c.fail(f"a block group must be a list of block indices, not {json_type(ids)}", key, ids)
    members = []
    for j, i in enumerate(ids):
        if isinstance(i, bool) or not isinstance(i, int) or not 0 <= i < len(blocks):
            c.fail(f"names no block: there are {len(blocks)}", f"{key}[{j}]", i)
        members.extend(blocks[i])
    return members
