"""Names the ``pddl`` package refuses as keywords, renamed before parsing (MODEL §1).

The parser refuses a type, constant, object or predicate named like one of
its keywords (``problem``, ``domain``, ``either``, …): IPC-2008's forest
domain has a type ``problem``, which the collection renamed by hand in its
copy.  :func:`load_renaming` loads a task with :func:`load_task`; when the
parser refuses a name as a keyword, every occurrence of it that is not the
head of a list (``(problem p2)`` stays: it is the syntax) is renamed, in
the domain and the problem alike, to the name with ``-kw`` appended (more
``-kw`` until no name of either file has it), and the task is parsed again.
The renamings are returned, to be reported.

>>> rename("(define (problem p) (:objects g - problem))", "problem", "problem-kw")
'(define (problem p) (:objects g - problem-kw))'
"""

from __future__ import annotations

import re
from pathlib import Path

from synth.errors import InputError
from synth.files.pddl.task import MAX_GROUNDINGS, Task, load_task, parse_task

__all__ = ["load_renaming", "rename", "refused_keyword"]

#: The parser's message for a name that is a keyword.
_REFUSED = re.compile(r"invalid [\w ]+ '([^']+)': it is a keyword")
_TOKEN = re.compile(r"\(|\)|;[^\n]*|[^\s();]+")
#: The most names renamed in one task.
MAX_RENAMED = 8


def refused_keyword(err: InputError) -> str | None:
    """The name ``err`` refuses as a keyword of the parser, or None."""
    m = _REFUSED.search(str(err))
    return m.group(1) if m else None


def rename(text: str, name: str, new: str) -> str:
    """``text`` with each token ``name`` (any case) that does not open a list as ``new``."""
    out, last, opens = [], 0, False
    for m in _TOKEN.finditer(text):
        token = m.group()
        if not opens and token.lower() == name.lower():
            out += [text[last:m.start()], new]
            last = m.end()
        opens = token == "("
    return "".join(out) + text[last:]


def load_renaming(domain_file: str | Path, problem_file: str | Path, *,
                  max_groundings: int = MAX_GROUNDINGS) -> tuple[Task, dict[str, str]]:
    """:func:`load_task`, renaming the names the parser refuses as keywords (module
    docstring): (the task, {old name: new name}).  An error that renaming does not
    cure is raised as the parser gave it."""
    try:
        return load_task(domain_file, problem_file, max_groundings=max_groundings), {}
    except InputError as first:
        if refused_keyword(first) is None:
            raise
        error = first
    texts = [Path(domain_file).read_text(encoding="utf-8"),
             Path(problem_file).read_text(encoding="utf-8")]
    renamed: dict[str, str] = {}
    while len(renamed) < MAX_RENAMED:
        name = refused_keyword(error)
        if name is None or name in renamed:
            raise error
        words = {t.lower() for text in texts for t in _TOKEN.findall(text)}
        new = name + "-kw"
        while new.lower() in words:
            new += "-kw"
        renamed[name] = new
        texts = [rename(text, name, new) for text in texts]
        try:
            return parse_task(*texts, domain_file=str(domain_file), problem_file=str(problem_file),
                              max_groundings=max_groundings), renamed
        except InputError as err:
            error = err
    raise error
