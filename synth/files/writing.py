"""Writing files (MODEL §5): JSON text, atomic saves, the shipped examples.

:mod:`synth.files.io` re-exports :func:`save_pgraph`, :func:`save_json`,
:func:`json_text`, :func:`copy_examples` and :data:`EXAMPLES`.
"""

from __future__ import annotations

import json
import os
import tempfile
from itertools import chain
from pathlib import Path
from typing import Iterable

from synth.errors import InputError
from synth.model.json_form import filter_to_json, pgraph_to_json
from synth.model.pgraph import Filter, PGraph

__all__ = ["EXAMPLES", "file_mode", "json_text", "save_json", "save_pgraph", "copy_examples"]

#: The example problems, shipped inside the package (``synth examples`` prints this
#: directory or copies it out; in a clone, the top-level ``examples/`` links here).
EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


def file_mode(path: Path) -> int:
    """The mode a rewritten ``path`` should get: its own, or what ``open`` would give."""
    try:
        return path.stat().st_mode & 0o777
    except OSError:
        umask = os.umask(0)
        os.umask(umask)
        return 0o666 & ~umask


def json_text(obj: object, indent: int | None = 1) -> str:
    """``obj`` as JSON text, non-ASCII characters as they are, lone surrogates escaped.

    A string that is not Unicode text (a lone surrogate, from a name built in
    code) cannot be written as UTF-8: then every non-ASCII character is
    written as a ``\\u`` escape, which JSON reads back as the same string.

    >>> json_text(["é", "\\ud800"], indent=None)
    '["\\\\u00e9", "\\\\ud800"]'
    >>> json_text(["é"], indent=None)
    '["é"]'
    """
    text = json.dumps(obj, indent=indent, ensure_ascii=False)
    try:
        text.encode("utf-8")
    except UnicodeEncodeError:
        text = json.dumps(obj, indent=indent, ensure_ascii=True)
    return text


def save_json(obj: object, path: str | os.PathLike) -> None:
    """Write ``obj`` as JSON (indent 1, final newline) to ``path`` atomically (temp file + rename)."""
    _save_text(json_text(obj) + "\n", Path(path))


def _save_text(text: str | Iterable[str], path: Path) -> None:
    """Write ``text`` (or its pieces, in turn) to ``path`` atomically (temp file + rename)."""
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            if isinstance(text, str):
                fh.write(text)
            else:
                fh.writelines(text)
        os.chmod(tmp, file_mode(path))
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise


def save_pgraph(g: PGraph | Filter, path: str | os.PathLike) -> None:
    """Write the p-graph (or filter) ``g`` to ``path`` in the MODEL §5 format, atomically."""
    pieces = None
    if getattr(g, "arrays", None) is not None:
        # deferred: numpy (about 0.1 s of start-up) is loaded only for an array-backed graph
        from synth.files.fast_write import pgraph_pieces
        pieces = pgraph_pieces(g)
    if pieces is not None:
        _save_text(chain(pieces, ["\n"]), Path(path))
        return
    save_json(filter_to_json(g) if isinstance(g, Filter) else pgraph_to_json(g), path)


def copy_examples(directory: str | os.PathLike) -> Path:
    """Copy the shipped examples (``synth.EXAMPLES``: ``wheelchair/``, ``pddl/``) into
    ``directory``, which must not exist yet; returns it."""
    import shutil
    target = Path(directory)
    if target.exists() or target.is_symlink():
        raise InputError("already exists: give a directory that does not exist yet",
                         file=str(target))
    if not target.parent.is_dir():
        raise InputError("no such folder to create it in", file=str(target),
                         value=str(target.parent))
    shutil.copytree(EXAMPLES, target, ignore=shutil.ignore_patterns("__pycache__"))
    return target
