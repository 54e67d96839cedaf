"""PDDL import: a FOND domain and problem as a synth problem directory (MODEL §1–§2, §5).

:func:`import_pddl` reads a PDDL domain and problem (with the ``pddl``
package), grounds them, explores the reachable states and returns the
world W (``act`` vertices = states, ``obs`` vertices = (state, action),
``oneof`` outcomes = observation edges), the goal vertices and one group
per fluent ground atom; :func:`write_imported` writes ``problem.json``,
``world.json`` and ``states.json`` (each state's true atoms) to a
directory.  The problem has no plan (MODEL §4.3): add stipulations,
disclosure and observer to ``problem.json`` as for any problem.

Modules
-------
names         injective NAMEs for atoms and actions, functional notation for events
task          parse, check and ground a domain and problem
templates     action schemas compiled once into functions of a binding
semantics     what a ground formula or effect means in a state
keywords      names the parser refuses as keywords, renamed before parsing
observations  observation labels: the outcome, or what a sensor file reveals
world         the reachable states as a p-graph with goal and groups
text          the JSON texts written, made straight from the exploration

>>> import synth, tempfile
>>> home = synth.EXAMPLES / "pddl" / "home"
>>> imp = import_pddl(home / "domain.pddl", home / "problem.pddl")
>>> imp.summary()["states"], "at_kitchen" in imp.world.groups
(12, True)
>>> with tempfile.TemporaryDirectory() as tmp:
...     path = write_imported(imp, tmp)
...     sorted(p.name for p in path.parent.iterdir())
['problem.json', 'states.json', 'world.json']
"""

from __future__ import annotations

import gc
import os
import tempfile
from contextlib import contextmanager
from dataclasses import replace
from pathlib import Path
from types import MappingProxyType
from typing import Callable, Iterator

from synth.deadline import NO_DEADLINE, Deadline
from synth.errors import InputError
from synth.files.limits import on_time
from synth.files.pddl.names import group_name as gname
from synth.files.pddl.observations import load_sensors, matches
from synth.files.pddl.keywords import load_renaming
from synth.files.pddl.text import lines, states_text, world_text
from synth.files.pddl.world import MAX_STATES, Imported, explore
from synth.files.writing import file_mode
from synth.model.formula import name_text

__all__ = ["import_pddl", "write_imported", "Imported", "MAX_STATES", "private_stipulations",
           "schema_disclosure"]


def import_pddl(domain: str | os.PathLike, problem: str | os.PathLike, *,
                observations: str | os.PathLike | None = None,
                max_states: int = MAX_STATES, deadline: Deadline = NO_DEADLINE,
                progress: Callable[[int, int, float], None] | None = None) -> Imported:
    """The planning problem (W, V_goal) of a PDDL domain and problem file.

    Parameters
    ----------
    domain, problem : path
        PDDL files (STRIPS/ADL with ``oneof`` effects).
    observations : path, optional
        A sensor file (see :mod:`synth.files.pddl.observations`); by default
        each observation is the outcome itself.
    max_states : int
        Refuse problems with more reachable states than this.
    deadline : Deadline, optional
        A :class:`~synth.deadline.Deadline`; past it, :class:`~synth.errors.Timeout`.
    progress : callable, optional
        ``progress(done, found, seconds)`` about once a second while exploring
        (see :func:`synth.files.pddl.world.explore`).

    Returns
    -------
    Imported
        ``world``, ``goal``, ``states`` (act vertex → true fluent atoms);
        ``renamed``: the names the PDDL parser refuses as keywords and what
        they were renamed to (:mod:`synth.files.pddl.keywords`).

    Raises
    ------
    InputError
        Unreadable or invalid PDDL (file, place and value named), an
        unsupported feature (named), a bad sensor file, more than
        ``max_states`` states, or a sensor model that leaves the world
        not state-determined.
    """
    with _collector_paused():
        task, renamed = load_renaming(domain, problem)
        on_time(deadline, "importing the PDDL problem (grounding)")
        sensors = load_sensors(observations, task) if observations is not None else None
        imported = explore(task, sensors, max_states=max_states, deadline=deadline,
                           progress=progress)
    return replace(imported, renamed=MappingProxyType(renamed)) if renamed else imported


@contextmanager
def _collector_paused() -> Iterator[None]:
    """Python's cyclic garbage collector off for the block (and back as it was after it).

    Grounding and exploring make millions of small tuples that live to the
    end (ground atoms, formulas, moves) and no cycles to speak of; the
    collector, run every few hundred allocations, walks all of them again
    and again: half of the CPU time of an import of 800 000 ground actions
    (rectangle-tireworld p13).  Reference counting still frees the rest."""
    was = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if was:
            gc.enable()


def private_stipulations(imported: Imported, patterns) -> tuple[list[str], list[str]]:
    """``not only(G)`` for the fluent atoms a pattern matches: the observer is never sure of them.

    Each pattern is a shell-style glob over predicate names (``at``) and
    group names (``at_r_*``), as in a sensor file.  Atoms true in the
    initial state are left out: the observer knows the start (MODEL §3:
    the estimate of the empty stream is the initial state), so no D could
    keep it unsure of them there.  Returns (stipulations, the group names
    left out); an InputError names a pattern that matches no atom.
    """

    atoms = sorted({a for state in imported.states.values() for a in state}, key=gname)
    initial = imported.task.initial
    found, skipped = [], []
    for pattern in patterns:
        hits = [a for a in atoms if matches(pattern, a)]
        if not hits:
            raise InputError("the pattern matches no fluent atom of a reachable state",
                             key="--private", value=pattern)
        for a in hits:
            target = skipped if a in initial else found
            if gname(a) not in target:
                target.append(gname(a))
    return [f"not only({name_text(g)})" for g in found], skipped


def schema_disclosure(imported: Imported) -> dict[str, str]:
    """h disclosing each ground action as its schema: ``move(hall,kitchen)`` → ``move`` (MODEL §1)."""
    used = {a.event for row in imported.moves for a, _ in row}
    return {a.event: a.term[0] for a in imported.task.actions if a.event in used}


def write_imported(imported: Imported, directory: str | os.PathLike, *,
                   deadline: Deadline = NO_DEADLINE, stipulations=(),
                   disclosure: dict | None = None) -> Path:
    """Write ``imported`` to ``directory`` (created if missing) as a MODEL §5 problem.

    Parameters
    ----------
    imported : Imported
    directory : path

    Returns
    -------
    Path
        ``directory/problem.json``: ``{"world": "world.json", "goal": […],
        "stipulations": [...]}`` (``stipulations``, and a ``disclosure`` when
        given, e.g. from :func:`private_stipulations` and
        :func:`schema_disclosure`), no plan.  ``world.json`` holds W with its
        groups by blocks (``blocks``: each state's act vertex and the obs
        vertices after it; ``block_groups``: each atom's group as the states
        where it holds, MODEL §5), ``states.json`` the domain and problem names and, for each
        ``act`` vertex, its true fluent atoms in functional notation.
        The texts are made first, then written to temporary files beside
        their targets and renamed over them, so a timeout or an error
        leaves no file half-written (and none written before the texts are
        complete).  Large lists are written one element a line.

    Raises
    ------
    InputError
        ``directory`` exists and is not a directory, or cannot be created.
    Timeout
        ``deadline`` (a :class:`~synth.deadline.Deadline`) passed before the
        files were written; then nothing is written.
    """
    folder = Path(directory)
    if folder.exists() and not folder.is_dir():
        raise InputError("exists and is not a directory", file=str(folder), key="-o")
    with _collector_paused():
        texts = {"world.json": world_text(imported, deadline,
                                          "importing the PDDL problem (writing world.json)"),
                 "states.json": states_text(imported, deadline,
                                            "importing the PDDL problem (writing states.json)")}
    problem: dict = {"world": "world.json", "goal": sorted(imported.goal)}
    if disclosure:
        problem["disclosure"] = dict(sorted(disclosure.items()))
    problem["stipulations"] = list(stipulations)
    texts["problem.json"] = lines(problem)
    on_time(deadline, "importing the PDDL problem (writing the files)")
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise InputError(f"cannot create the directory: {err.strerror or err}",
                         file=str(folder), key="-o") from None
    _write_all(folder, texts)
    return folder / "problem.json"


def _write_all(folder: Path, texts: dict) -> None:
    """Write every ``name: text`` of ``texts`` into ``folder``: all to temporary files
    first, then each renamed over its target (on an error, the temporaries are removed)."""

    done: list[tuple[str, Path]] = []
    try:
        for name, text in texts.items():
            fd, tmp = tempfile.mkstemp(dir=folder, prefix=f".{name}.", suffix=".tmp")
            done.append((tmp, folder / name))
            with os.fdopen(fd, "w", encoding="utf-8") as fh:
                fh.write(text)
            os.chmod(tmp, file_mode(folder / name))
    except BaseException:
        for tmp, _ in done:
            try:
                os.unlink(tmp)
            except OSError:
                pass
        raise
    for tmp, target in done:
        os.replace(tmp, target)
