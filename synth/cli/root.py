"""The root of the command line: the typer ``app``, its help and its error style.

Commands are added to :data:`app` by :mod:`synth.cli`; every one gets the
placeholder-free help of :class:`Command`.  :class:`Group` turns a click
usage error into one ``synth: error:`` line (exit 2) and an unexpected
exception into one ``synth: internal error:`` line (exit 4), the traceback
only under ``--debug`` or ``SYNTH_DEBUG=1``.
"""

import os
import re
import sys
import traceback

import typer
from typer.core import TyperCommand, TyperGroup

try:                                    # typer ≥ 0.20 carries its own copy of click
    from typer._click import exceptions as _click_errors
except ImportError:                     # pragma: no cover - older typer runs on click itself
    from click import exceptions as _click_errors

from synth import __version__
from synth.cli.common import EXIT_INTERNAL, EXIT_OK, EXIT_USAGE, line
from synth.errors import InputError
from synth.cli.output import printable

DEBUG_VARIABLE = "SYNTH_DEBUG"

EPILOG = f"""\b
Exit codes:
  0  holds / yes / found (and success for the other commands)
  1  violated / no / none
  2  bad input or usage (a 'synth: error:' message naming file, key, value)
  3  unknown: the time limit passed (find-divulged)
  {EXIT_INTERNAL}  internal error, a bug in synth (--debug or {DEBUG_VARIABLE}=1: the traceback)

The model, the file formats and the input limits: docs/MODEL.md."""

_PLACEHOLDER = re.compile(r" <[^<>\s]*>")


class _Help:
    """Help without typer's type placeholders (``<str>``, ``<bool>``): one name column,
    the option's metavar, its help and its default."""

    def format_options(self, ctx, formatter) -> None:
        rows: dict = {"argument": [], "option": []}
        for param in self.get_params(ctx):
            record = param.get_help_record(ctx)
            if record is not None:
                name, text = record
                shown = getattr(param, "show_default", None)
                if isinstance(shown, str):      # click would write "[default: (text)]"
                    head, found, tail = text.rpartition(f"({shown})")
                    text = head + shown + tail if found else text
                rows.get(param.param_type_name, rows["option"]).append(
                    (_PLACEHOLDER.sub("", name), text))
        for title, kind in (("Arguments", "argument"), ("Options", "option")):
            if rows[kind]:
                with formatter.section(title):
                    formatter.write_dl(rows[kind])
        if isinstance(self, TyperGroup):
            self.format_commands(ctx, formatter)


class Command(_Help, TyperCommand):
    """A command with the placeholder-free help."""


def _debug(ctx=None) -> bool:
    on = os.environ.get(DEBUG_VARIABLE, "").strip() not in ("", "0")
    return on or bool(ctx is not None and ctx.find_root().params.get("debug"))


def _internal_error(error: BaseException, debug: bool) -> int:
    """Report an unexpected exception on one line (the traceback only when debugging)."""
    if debug:
        traceback.print_exception(error, file=sys.stderr)
    first = (str(error).strip().splitlines() or [""])[0]
    detail = f"{type(error).__name__}: {first}" if first else type(error).__name__
    if len(detail) > 200:
        detail = detail[:197] + "..."
    line("internal error", f"{detail} (a bug in synth; run again with --debug "
                           f"or {DEBUG_VARIABLE}=1 for the traceback, and please report it)")
    return EXIT_INTERNAL


def _out_of_memory() -> int:
    """Memory ran out: the input is too large (MODEL §5), exit 2 with the limit named."""
    from synth.files.memory import memory_left
    try:
        room = memory_left()
    except InputError:                    # a SYNTH_MEMORY_LIMIT that is no size
        room = None
    limit = "" if room is None else f" (the limit: {room.source})"
    line("error", f"out of memory: the input is too large for the memory this process may "
                  f"use{limit}; see the memory limit in docs/MODEL.md §5")
    return EXIT_USAGE


def _usage_error(error) -> int:
    """A click usage error as one ``synth: error:`` line (exit 2), like every input error."""
    message = error.format_message().strip().rstrip(".")
    if len(message) > 1 and message[0].isupper() and message[1].islower():
        message = message[0].lower() + message[1:]
    ctx = getattr(error, "ctx", None)
    hint = f" (see '{ctx.command_path} --help')" if ctx is not None else ""
    line("error", message + hint)
    return EXIT_USAGE


_ABORT = tuple({typer.Abort, getattr(_click_errors, "Abort", typer.Abort)})
_PASS_ON = _ABORT + tuple({typer.Exit, getattr(_click_errors, "Exit", typer.Exit),
                           _click_errors.ClickException})


class _Group(_Help, TyperGroup):
    """The root command: one error style, and no traceback unless debugging."""

    def invoke(self, ctx):
        try:
            return super().invoke(ctx)
        except _PASS_ON:
            raise
        except MemoryError:               # the input is too large: refused, not a bug
            raise typer.Exit(_out_of_memory()) from None
        except Exception as error:        # a bug: never a verdict, never 0–3
            raise typer.Exit(_internal_error(error, _debug(ctx))) from None

    def main(self, args=None, prog_name=None, complete_var=None, standalone_mode=True,
             **extra):
        argv = list(sys.argv[1:] if args is None else args)
        try:
            code = super().main(argv, prog_name, complete_var, standalone_mode=False, **extra)
        except getattr(_click_errors, "NoArgsIsHelpError", ()) as shown:
            sys.stderr.write(printable(shown.format_message()) + "\n")
            code = EXIT_USAGE
        except _click_errors.ClickException as error:
            code = _usage_error(error)
        except _ABORT:
            line("error", "aborted")
            code = 130
        except Exception as error:
            code = _internal_error(error, _debug() or "--debug" in argv)
        code = code if isinstance(code, int) else EXIT_OK
        if standalone_mode:
            sys.exit(code)
        return code


class _App(typer.Typer):
    """A Typer whose commands use the placeholder-free help of :class:`Command`."""

    def command(self, *args, cls=None, **kwargs):
        return super().command(*args, cls=cls or Command, **kwargs)


app = _App(
    name="synth",
    cls=_Group,
    help=("Which plan should a robot divulge so that what an observer infers obeys "
          "privacy stipulations?  P-graphs, plan closure, observer estimates and the "
          "synthesis of a divulged plan (see docs/MODEL.md and README.md)."),
    epilog=EPILOG,
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
    rich_markup_mode=None,
    context_settings={"help_option_names": ["-h", "--help"], "max_content_width": 100},
)


def _version(value: bool) -> None:
    if value:
        typer.echo(f"synth {__version__}")
        raise typer.Exit(EXIT_OK)


@app.callback()
def _root(version: bool = typer.Option(False, "--version", callback=_version, is_eager=True,
                                       help="Print the version and exit."),
          debug: bool = typer.Option(False, "--debug",
                                     help=f"On an internal error (exit {EXIT_INTERNAL}), print the "
                                          f"traceback too (or set {DEBUG_VARIABLE}=1).")) -> None:
    """synth: which plan should a robot divulge so that an observer's inferences obey
    privacy stipulations?  See docs/MODEL.md and README.md."""
