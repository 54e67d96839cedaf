"""The options of each search as one frozen value, checked once (MODEL §4, §6).

:class:`DivulgedOptions` (``find_divulged``), :class:`PairOptions`
(``find_pair``) and :class:`DisclosureOptions` (``find_disclosure``) are built
by the CLI, the library functions, the bench runner and the portfolio; each
is validated on construction (an :class:`~synth.errors.InputError` naming the
option, unsupported combinations refused by :mod:`synth.encodings.registry`),
so that a search gets a value that holds.  ``timeout`` is seconds; the search
turns it into a :class:`synth.deadline.Deadline` when its clock starts.

>>> DivulgedOptions(encoding="cpsat").solver_name is None
True
>>> DivulgedOptions(max_states=0)
Traceback (most recent call last):
...
synth.errors.InputError: --max-states: must be at least 1 (got 0)
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field, fields, replace
from pathlib import Path
from typing import Callable

from synth.encodings.policy import ENGINES as OPTIMISERS
from synth.encodings.registry import Backend, Capability, backend, check_solver, require
from synth.errors import InputError

__all__ = ["DivulgedOptions", "PairOptions", "DisclosureOptions", "OBSERVER_ENCODINGS",
           "DEFAULT_OBSERVER_ENCODING", "MODES", "ENGINES", "MODEL_ENGINE", "CUTS",
           "options_from"]

#: How the bounded search models the perfect observer (``ilp`` always refines).
OBSERVER_ENCODINGS = ("exact", "cegar")
DEFAULT_OBSERVER_ENCODING = "cegar"
#: What ``find_pair`` divulges (MODEL §4.3): a cover of P, P itself, or a decoy cover.
MODES = ("cover", "plan", "decoy")


def _at_least_one(max_states: int | None) -> None:
    if max_states is not None and max_states < 1:
        raise InputError("must be at least 1", key="--max-states", value=max_states)


def _observer_encoding(name: str) -> None:
    if name not in OBSERVER_ENCODINGS:
        raise InputError(f"unknown observer encoding; choose one of "
                         f"{', '.join(OBSERVER_ENCODINGS)}", key="--observer-encoding",
                         value=name)


@dataclass(frozen=True)
class DivulgedOptions:
    """The settings of one ``find_divulged`` call; see its docstring for each.

    ``solver_name`` is the python-sat name the search uses (``None`` for an encoding
    with one solver), fixed by validation.
    """

    max_states: int | None = None
    encoding: str = "sat"
    solver: str | None = None
    timeout: float | None = None
    plausible: bool = False
    allow_equal: bool = False
    explain: bool = True
    observer_encoding: str = DEFAULT_OBSERVER_ENCODING
    node_budget: int | None = None
    certify: bool = False
    dimacs: str | os.PathLike | None = None
    decoy: bool = False
    progress: Callable[[str], None] | None = field(default=None, compare=False)
    solver_name: str | None = field(default=None, init=False)

    def __post_init__(self) -> None:
        backend(self.encoding)
        object.__setattr__(self, "solver_name", check_solver(
            self.encoding, self.solver, timed=self.timeout is not None))
        _at_least_one(self.max_states)
        if self.decoy:
            require(self.encoding, Capability.DECOYS)
        if self.certify:
            require(self.encoding, Capability.CERTIFY)
        if self.dimacs is not None:
            require(self.encoding, Capability.DIMACS)
            path = Path(self.dimacs)
            if path.exists() and not path.is_dir():
                raise InputError("exists and is not a directory", key="--dimacs",
                                 value=str(path))
            object.__setattr__(self, "dimacs", path)
        _observer_encoding(self.observer_encoding)

    @property
    def backend(self) -> Backend:
        return backend(self.encoding)

    @property
    def records(self) -> bool:
        """Whether the solver keeps its clauses (``--certify``, ``--dimacs``)."""
        return self.certify or self.dimacs is not None

    def with_(self, **changes) -> "DivulgedOptions":
        """A copy with some options replaced, validated again."""
        return replace(self, **changes)


@dataclass(frozen=True)
class PairOptions:
    """The settings of one ``find_pair`` call; see its docstring for each."""

    divulge: str = "cover"
    max_states: int | None = None
    encoding: str = "sat"
    solver: str | None = None
    timeout: float | None = None
    allow_equal: bool = False
    observer_encoding: str = DEFAULT_OBSERVER_ENCODING
    certify: bool = False
    progress: Callable[[str], None] | None = field(default=None, compare=False)
    solver_name: str | None = field(default=None, init=False)

    def __post_init__(self) -> None:
        if self.divulge not in MODES:
            raise InputError(f"unknown mode; choose one of {', '.join(MODES)}",
                             key="--divulge", value=self.divulge)
        require(self.encoding, Capability.PAIRS)
        object.__setattr__(self, "solver_name", check_solver(
            self.encoding, self.solver, timed=self.timeout is not None))
        _at_least_one(self.max_states)
        if self.certify:
            require(self.encoding, Capability.CERTIFY)

    @property
    def backend(self) -> Backend:
        return backend(self.encoding)


#: The engines of ``find_disclosure``: the optimisers of the cut loop, then the exact
#: model (the first is the default).
MODEL_ENGINE = "cpsat-model"
ENGINES = OPTIMISERS + (MODEL_ENGINE,)
#: Cut strengths, strongest first: ``monotone`` uses ``finer``/``coarser`` where they are sound.
CUTS = ("monotone", "kernel", "assignment")


@dataclass(frozen=True)
class DisclosureOptions:
    """The settings of one ``find_disclosure`` call; see its docstring for each.
    (Whether the problem has ``disclosure_options``, and whether the exact model
    applies to it, are the problem's business: ``find_disclosure`` checks them.)"""

    divulged: object = "plan"
    engine: str = "maxsat"
    cuts: str = "monotone"
    timeout: float | None = None
    max_states: int | None = None
    plausible: bool = False
    allow_equal: bool = False
    certify: bool = False
    progress: Callable[[str], None] | None = field(default=None, compare=False)

    def __post_init__(self) -> None:
        if self.engine not in ENGINES:
            raise InputError(f"unknown engine; choose one of {', '.join(ENGINES)}",
                             key="--engine", value=self.engine)
        if self.cuts not in CUTS:
            raise InputError(f"unknown cut kind; choose one of {', '.join(CUTS)}",
                             key="--cuts", value=self.cuts)
        if self.certify and (self.engine != "maxsat" or self.divulged == "find"):
            raise InputError("certified answers need the maxsat engine and a given D (with "
                             "find, the cuts rest on find-divulged's answers)",
                             key="--certify",
                             value=self.engine if self.engine != "maxsat" else "find")


def options_from(cls, options, given: dict):
    """``options`` if given (then ``given`` must hold only defaults: ``TypeError``
    otherwise), else ``cls(**given)``: how each search takes both ``options=`` and
    its keyword arguments."""
    if options is None:
        return cls(**given)
    defaults = {f.name: f.default for f in fields(cls) if f.init}
    clash = sorted(k for k, v in given.items() if v != defaults[k])
    if clash:
        raise TypeError(f"give options= or keyword options, not both ({', '.join(clash)})")
    if not isinstance(options, cls):
        raise TypeError(f"options must be {cls.__name__}, not {type(options).__name__}")
    return options
