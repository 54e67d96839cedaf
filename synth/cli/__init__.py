"""The ``synth`` command line (MODEL §6): a thin layer over the library.

Each command parses its arguments, calls one library function and formats
the answer: human output with rich on stdout, progress and warnings on
stderr, or, with ``--json``, exactly one JSON object on stdout.  Exit codes
are part of the contract: ``check`` 0 holds / 1 violated, ``solves`` 0 yes /
1 no, ``find-divulged`` 0 found / 1 none / 3 unknown, the others 0; bad input
or usage is always 2 with a one-paragraph ``synth: error:`` message on stderr
and no traceback; an unexpected exception (a bug) is 4 with a one-line
``synth: internal error:`` message, the traceback only under ``--debug`` or
``SYNTH_DEBUG=1``.  Output paths (and Graphviz, for pictures) are checked
before any work.

The package: :mod:`~synth.cli.root` (the typer ``app``, its help and error
style), :mod:`~synth.cli.common` (errors, checked inputs and outputs, loading,
JSON, the time-limit preamble, shared options), :mod:`~synth.cli.output`
(human output, the edge table of a D), and one module per group of
commands: :mod:`~synth.cli.analysis` (check, closure, solves, sde, union,
product, compare), :mod:`~synth.cli.find` (find-divulged, find-pair,
find-disclosure), :mod:`~synth.cli.files` (render, report, import-pddl, examples) and
:mod:`~synth.cli.bench` (bench, generate).  The commands are added to
``app`` here, in the order ``synth --help`` lists them.

Imports are at the top of each module; networkx (about 70 ms) is imported by
:func:`synth.model.solves.solves` when it runs, so ``synth --help`` does not load it.
"""

from synth.cli import analysis, bench, files, find
from synth.cli.common import EXIT_INTERNAL, EXIT_NO, EXIT_OK, EXIT_UNKNOWN, EXIT_USAGE
from synth.cli.root import app
from synth.files.io import tune_collector

__all__ = ["app", "main", "EXIT_OK", "EXIT_NO", "EXIT_USAGE", "EXIT_UNKNOWN", "EXIT_INTERNAL"]


#: The commands in the order ``synth --help`` lists them: each is the function of its
#: name (``find-pair``: ``find_pair``) in the module of its group.
COMMANDS = ((analysis, ("check", "closure", "solves")),
            (find, ("find-divulged", "find-pair", "find-disclosure")),
            (analysis, ("sde", "union", "product", "compare")),
            (files, ("render", "report")),
            (bench, ("bench", "generate")),
            (files, ("import-pddl", "examples")))



def _add_commands() -> None:
    """Add :data:`COMMANDS` to ``app``; those of :mod:`synth.cli.bench` take lists after
    one flag (``--sizes 2 3 4``: :class:`synth.cli.bench.ListOptions`)."""
    for module, names in COMMANDS:
        for name in names:
            app.command(name, cls=bench.ListOptions if module is bench else None)(
                getattr(module, name.replace("-", "_")))


_add_commands()


def main() -> None:
    """Entry point of the ``synth`` console script."""
    tune_collector()
    app(prog_name="synth")
