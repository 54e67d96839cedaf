"""The back ends: one record per encoding, and what each can do (MODEL §4).

Every command asks this registry which encoding builds the bounded and the
reached-set models (:mod:`synth.encodings.interface`), and whether it
supports what was asked (decoy covers, find-pair, certified answers, …).  An
unsupported combination is refused here, by :func:`require`, with one message
naming the encodings that do support it.  Adding an encoding means one module
and one :class:`Backend` record in :data:`BACKENDS`.

Naming a back end imports no solver: its classes are imported when asked for.

>>> backend("ilp").can(Capability.DECOYS), supporting(Capability.DECOYS)
(False, ('sat', 'cpsat'))
>>> require("ilp", Capability.DECOYS)
Traceback (most recent call last):
...
synth.errors.InputError: --decoy: decoy covers need the sat or cpsat encoding (got 'ilp')
"""

from __future__ import annotations

import importlib
import importlib.util
from dataclasses import dataclass
from enum import Enum

from synth.encodings import DEFAULT_SOLVER
from synth.errors import InputError

__all__ = ["Capability", "Backend", "BACKENDS", "NAMES", "backend", "require", "supporting",
           "solver_names", "check_solver"]


class Capability(Enum):
    """What a back end may do beyond MODEL §4's bounded and any-size searches.

    Each value is (the option that asks for it, what a refusal calls it).
    """

    SOLVERS = ("--solver", "a choice of solver")
    DECOYS = ("--decoy", "decoy covers")
    PAIRS = ("--encoding", "find-pair")
    CYCLIC_PAIRS = ("--encoding", "strong-cyclic find-pair")
    CERTIFY = ("--certify", "certified answers")
    DIMACS = ("--dimacs", "DIMACS files")
    EXACT_OBSERVER = ("--observer-encoding", "the exact observer model")
    SPINE = ("--encoding", "numbering D along the plan's longest execution")
    HINDSIGHT = ("--encoding", "stipulations in hindsight")
    DISCLOSURE = ("--engine", "the exact disclosure model")

    @property
    def option(self) -> str:
        return self.value[0]

    @property
    def what(self) -> str:
        return self.value[1]


@dataclass(frozen=True)
class Backend:
    """One encoding: its ``name``, the ``module`` that implements it, the class names of
    its bounded and reached-set models and of the bounded model's options (a frozen
    value), and the :class:`Capability` set it has."""

    name: str
    module: str
    bounded_name: str
    reached_sets_name: str
    config_name: str
    capabilities: frozenset

    def can(self, capability: Capability) -> bool:
        return capability in self.capabilities

    @property
    def bounded(self) -> type:
        """The bounded model's class (``BoundedModel``), imported now."""
        return getattr(importlib.import_module(self.module), self.bounded_name)

    @property
    def reached_sets(self) -> type:
        """The reached-set model's class (``SolverModel``), imported now."""
        return getattr(importlib.import_module(self.module), self.reached_sets_name)

    @property
    def config(self) -> type:
        """The class of the bounded model's options, imported now."""
        return getattr(importlib.import_module(self.module), self.config_name)

    def configure(self, **options):
        """The bounded model's options as one frozen value (``SatConfig``, ``CpSatConfig``,
        ``IlpConfig``), for ``self.bounded(inst, N, config=...)``; an unknown option is a
        ``TypeError``."""
        return self.config(**options)


_C = Capability
#: Every back end, in the order the CLI lists them (the first is the default).
BACKENDS: tuple[Backend, ...] = (
    Backend("sat", "synth.encodings.sat", "SatEncoding", "SatReachedSets", "SatConfig",
            frozenset({_C.SOLVERS, _C.DECOYS, _C.PAIRS, _C.CYCLIC_PAIRS, _C.CERTIFY, _C.DIMACS,
                       _C.EXACT_OBSERVER, _C.SPINE, _C.HINDSIGHT})),
    Backend("cpsat", "synth.encodings.cpsat", "CpSatEncoding", "CpSatReachedSets", "CpSatConfig",
            frozenset({_C.DECOYS, _C.PAIRS, _C.CYCLIC_PAIRS, _C.EXACT_OBSERVER, _C.HINDSIGHT,
                       _C.DISCLOSURE})),
    Backend("ilp", "synth.encodings.ilp", "IlpEncoding", "IlpReachedSets", "IlpConfig",
            frozenset({_C.HINDSIGHT})),
)
#: The names of :data:`BACKENDS`.
NAMES: tuple[str, ...] = tuple(b.name for b in BACKENDS)


def backend(name: str, key: str = "--encoding") -> Backend:
    """The back end called ``name``; an :class:`InputError` at ``key`` naming them all."""
    for b in BACKENDS:
        if b.name == name:
            return b
    raise InputError(f"unknown encoding; choose one of {', '.join(NAMES)}", key=key,
                     value=name)


def supporting(capability: Capability) -> tuple[str, ...]:
    """The names of the back ends that have ``capability``, in registry order."""
    return tuple(b.name for b in BACKENDS if b.can(capability))


def require(name: str, capability: Capability, key: str | None = None) -> Backend:
    """The back end ``name`` if it has ``capability``; else the one refusal:
    an :class:`InputError` at ``key`` (default: the capability's option) naming the
    back ends that have it."""
    b = backend(name)
    if b.can(capability):
        return b
    names = supporting(capability)
    if capability is Capability.SOLVERS:
        message = f"the {name} encoding has one solver; --solver is for {' and '.join(names)}"
    else:
        message = (f"{capability.what} need{'' if capability.what.endswith('s') else 's'} "
                   f"the {' or '.join(names)} encoding")
    raise InputError(message, key=key or capability.option, value=name)


# ------------------------------------------------------------------ python-sat's solvers

def _solver_groups() -> dict[str, tuple[str, ...]]:
    """python-sat's solvers: group name → the names that select it."""
    from pysat.solvers import SolverNames
    return {g: names for g, names in vars(SolverNames).items() if isinstance(names, tuple)}


def _refusal(group: str) -> str | None:
    """Why the search cannot use a python-sat solver group, or None if it can."""
    if group.startswith("kissat"):
        return "kissat ignores assumptions, which the incremental search needs"
    if group == "cryptosat" and importlib.util.find_spec("pycryptosat") is None:
        return "CryptoMiniSat needs the package pycryptosat, which is not installed"
    return None


def solver_names() -> tuple[str, ...]:
    """The python-sat solver names the ``sat`` encoding accepts, sorted.

    Every name python-sat knows but kissat's (it ignores assumptions, which
    the incremental search needs) and CryptoMiniSat's when pycryptosat is
    not installed.

    >>> "cadical195" in solver_names(), "kissat" in solver_names(), "ks" in solver_names()
    (True, False, False)
    """
    return tuple(sorted(n for g, names in _solver_groups().items() if _refusal(g) is None
                        for n in names))


def check_solver(encoding: str, solver: str | None, timed: bool = False) -> str | None:
    """The solver name ``encoding`` is to use (None: it has one solver); an
    :class:`InputError` for a bad one.  ``timed``: the search has a time limit, so
    the solver must be one that can be stopped.  A name ``A+B`` is a race
    (:mod:`synth.encodings.race`)."""
    if not backend(encoding).can(Capability.SOLVERS):
        if solver is not None:
            require(encoding, Capability.SOLVERS)
        return None
    from synth.encodings.race import RACE_SEPARATOR, interruptible_name, race_members
    name = solver or DEFAULT_SOLVER
    accepted = solver_names()
    members = race_members(name)
    for member in members:
        if member not in accepted:
            why = next((_refusal(g) for g, names in _solver_groups().items()
                        if member in names), "unknown python-sat solver")
            what = f"{why}; choose one of {', '.join(accepted)}"
            if len(members) > 1:
                what = f"{member!r} in the race {name!r}: {what}"
            raise InputError(what, key="--solver", value=name)
    if timed and len(members) == 1:
        from synth.encodings.cnf import UNSTOPPABLE, stoppable_name
        if not stoppable_name(name):
            raise InputError(UNSTOPPABLE, key="--solver", value=name)
    if len(members) > 1:
        if len(set(members)) < len(members):
            raise InputError("a race names each solver once", key="--solver",
                             value=name)
        slow = [m for m in members if not interruptible_name(m)]
        if slow:
            raise InputError(f"a race ({RACE_SEPARATOR}) stops its losers with interrupt(), "
                             f"which python-sat does not have for {', '.join(slow)}",
                             key="--solver", value=name)
    return name
