"""The human output of every command: rich on stdout, progress on stderr.

Text from files (vertex names, labels, messages) goes through
:func:`printable`, so a name UTF-8 cannot carry never crashes a report.
Tables print their title on a line of its own and at most :data:`MAX_ROWS`
rows (``--json`` gives every one).  :func:`edge_table` is the one table of a
p-graph's edges (the D, and the P, of the find-* commands); :func:`facts`
the one header-less table of an answer's numbers.
"""

from typing import Any, Iterable, Optional

from rich.console import Console
from rich.table import Table
from rich.text import Text

from synth.files.io import vertex_names
from synth.text import plural

out = Console(highlight=False, soft_wrap=False)
err = Console(stderr=True, highlight=False)

#: Rows a table shows in the human output; past them one row counts the rest
#: (``--json`` gives every one).
MAX_ROWS = 200

_STATUS_STYLES = {"found": "bold green", "none": "bold red"}


def printable(text: str) -> str:
    """``text`` with anything UTF-8 cannot carry (lone surrogates) as backslash escapes."""
    return text.encode("utf-8", "backslashreplace").decode("utf-8")


def show(v: Any) -> str:
    """A vertex id, set or word as short readable text."""
    if isinstance(v, str):
        return v
    if isinstance(v, (set, frozenset)):
        return "{" + ", ".join(sorted(show(x) for x in v)) + "}"
    if isinstance(v, tuple):
        return "(" + ", ".join(show(x) for x in v) + ")"
    return str(v)


def word(w: Optional[Iterable[str]]) -> str:
    """A word (execution, stream) as its letters joined by spaces: ``ε`` when empty,
    ``—`` for none."""
    if w is None:
        return "—"
    w = list(w)
    return " ".join(map(str, w)) if w else "ε"


def estimate(e: Iterable) -> str:
    """An observer's estimate (a set of states) as ``{a, b}``."""
    return "{" + ", ".join(sorted(show(x) for x in e)) + "}"


def summary(G) -> str:
    """``G``'s size: ``3 vertices, 4 edges``."""
    if getattr(G, "arrays", None) is not None:
        # deferred: numpy (about 0.1 s of start-up) is loaded only for an array-backed graph
        from synth.model.arrays import edge_count
        edges = edge_count(G)
    else:
        edges = len(G.edges)
    return f"{plural(len(G.vertices), 'vertex')}, {plural(edges, 'edge')}"


def t(s: Any) -> Text:
    """A table cell holding ``str(s)``, printable and without markup."""
    return Text(printable(str(s)))


def say(text: str, style: Optional[str] = None) -> None:
    """One line (wrapped as needed) on stdout."""
    out.print(Text(printable(text), style=style or ""), soft_wrap=True)


def say_status(text: str, status: str) -> None:
    """The first line of a find-* answer: green for found, red for none, else yellow."""
    say(text, _STATUS_STYLES.get(status, "bold yellow"))


def progress(message: str) -> None:
    """A progress line on stderr (dim)."""
    err.print(Text(printable(str(message)), style="dim"))


def titled(title: str) -> Table:
    """A table whose title is printed on its own line first (never squeezed)."""
    out.print()
    say(title, "bold")
    return Table()


def add_rows(table: Table, rows, total: Optional[int] = None) -> None:
    """Add ``rows`` (tuples of cells) to ``table``: at most :data:`MAX_ROWS`, then one
    row saying how many more there are (a closure of a large world has 10⁵ of them).
    With ``total`` (how many rows there are), only the first :data:`MAX_ROWS` of
    ``rows`` are taken, so the cells of the others are never made."""
    count = 0
    for row in rows:
        if count == MAX_ROWS and total is not None:
            break
        if count < MAX_ROWS:
            table.add_row(*row)
        count += 1
    count = count if total is None else total
    if count > MAX_ROWS:
        more = count - MAX_ROWS
        table.add_row(t(f"… {more} more row{'s' if more > 1 else ''} (--json gives them all)"),
                      *[t("")] * (len(table.columns) - 1))


def columns(table: Table, *names: str) -> Table:
    """``table`` with a left-aligned column per name added."""
    for name in names:
        table.add_column(name)
    return table


def facts(rows) -> None:
    """Print (name, value) rows without a header; None values are left out, booleans
    are yes/no."""
    table = Table(show_header=False, box=None)
    table.add_column()
    table.add_column()
    for k, v in rows:
        if v is not None:
            table.add_row(t(k), t({True: "yes", False: "no"}.get(v, v) if isinstance(v, bool)
                                  else v))
    out.print(table)


def edge_table(title: str, G) -> None:
    """Print the edges of ``G`` (from, labels, to; vertices by their file names and
    types) under ``title (size; initial: ...)``."""
    names = vertex_names(G)
    table = columns(titled(f"{title} ({summary(G)}; initial: "
                           f"{', '.join(sorted(names[v] for v in G.initial))})"),
                    "from", "labels", "to")
    add_rows(table, ((t(f"{names[e.source]} ({G.types[e.source]})"),
                      t(", ".join(sorted(e.labels))),
                      t(f"{names[e.target]} ({G.types[e.target]})")) for e in G.edges))
    out.print(table)
