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
observations  observation labels: the outcome, or what a sensor file reveals
world         the reachable states as a p-graph with goal and groups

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

import os
from pathlib import Path

from synth.errors import InputError
from synth.files.io import pgraph_to_json, save_json
from synth.files.pddl.names import term_text
from synth.files.pddl.observations import load_sensors
from synth.files.pddl.task import load_task
from synth.files.pddl.world import MAX_STATES, Imported, explore

__all__ = ["import_pddl", "write_imported", "Imported", "MAX_STATES"]


def import_pddl(domain: str | os.PathLike, problem: str | os.PathLike, *,
                observations: str | os.PathLike | None = None,
                max_states: int = MAX_STATES) -> Imported:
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

    Returns
    -------
    Imported
        ``world``, ``goal``, ``states`` (act vertex → true fluent atoms).

    Raises
    ------
    InputError
        Unreadable or invalid PDDL (file, place and value named), an
        unsupported feature (named), a bad sensor file, more than
        ``max_states`` states, or a sensor model that leaves the world
        not state-determined.
    """
    task = load_task(domain, problem)
    sensors = load_sensors(observations, task) if observations is not None else None
    return explore(task, sensors, max_states=max_states)


def write_imported(imported: Imported, directory: str | os.PathLike) -> Path:
    """Write ``imported`` to ``directory`` (created if missing) as a MODEL §5 problem.

    Parameters
    ----------
    imported : Imported
    directory : path

    Returns
    -------
    Path
        ``directory/problem.json``: ``{"world": "world.json", "goal": […],
        "stipulations": []}``, no plan.  ``world.json`` holds W with its
        groups, ``states.json`` the domain and problem names and, for each
        ``act`` vertex, its true fluent atoms in functional notation.
        Existing files are replaced atomically.

    Raises
    ------
    InputError
        ``directory`` exists and is not a directory, or cannot be created.
    """
    folder = Path(directory)
    if folder.exists() and not folder.is_dir():
        raise InputError("exists and is not a directory", file=str(folder), key="-o")
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise InputError(f"cannot create the directory: {err.strerror or err}",
                         file=str(folder), key="-o") from None
    save_json(pgraph_to_json(imported.world), folder / "world.json")
    save_json({"domain": imported.task.domain, "problem": imported.task.problem,
               "states": {v: sorted(term_text(a) for a in atoms)
                          for v, atoms in imported.states.items()}},
              folder / "states.json")
    path = folder / "problem.json"
    save_json({"world": "world.json", "goal": sorted(imported.goal), "stipulations": []}, path)
    return path
