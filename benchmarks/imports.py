"""The import graph of ``synth`` (docs/ARCHITECTURE.md, "Layers").

Walks every module of ``synth/`` with ``ast``, counting every import, those
inside function bodies too, and lists:

1. the cycles of the module graph;
2. the imports that go up the layers (``LAYERS``, lowest first: those of the
   ``layers`` contract in pyproject.toml);
3. the private names (``_name``) imported from, or read off, another module;
4. the imports inside function or class bodies.

``python benchmarks/imports.py [--tests] [--verbose]`` prints the counts (and,
with ``--verbose``, every item); ``--tests`` also counts the private names that
``tests/`` takes from ``synth``.  ``tests/test_layers.py`` checks the first two
(no cycle, no upward import) on every run.
"""

from __future__ import annotations

import argparse
import ast
import re
import tomllib
from dataclasses import dataclass
from pathlib import Path

import networkx as nx

ROOT = Path(__file__).resolve().parent.parent

def contract_layers(pyproject: Path = ROOT / "pyproject.toml") -> tuple:
    """The layers of the ``layers`` contract of ``[tool.importlinter]``, lowest first:
    (name, module prefixes) each."""
    config = tomllib.loads(pyproject.read_text())["tool"]["importlinter"]
    contract = next(c for c in config["contracts"] if c.get("id") == "layers")
    container = contract["containers"][0]
    out = []
    for entry in reversed(contract["layers"]):
        names = [n.strip() for n in re.split(r"[|:]", entry)]
        out.append((names[0], tuple(f"{container}.{n}" for n in names)))
    return tuple(out)


#: The layers, lowest first; a module belongs to the first layer with a prefix
#: of its name (``synth`` itself, the top-level face, is above them all).
LAYERS = contract_layers()


@dataclass(frozen=True)
class Import:
    """One import of a ``synth`` module by another, at a line of the importer."""

    importer: str
    imported: str
    line: int
    nested: bool
    names: tuple[str, ...]


def module_name(path: Path, root: Path = ROOT) -> str:
    """The dotted name of the module in ``path`` (a package for ``__init__.py``)."""
    parts = list(path.relative_to(root).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def modules(root: Path = ROOT, package: str = "synth") -> dict[str, Path]:
    """Every module of ``package`` under ``root``, by name."""
    return {module_name(p, root): p for p in sorted((root / package).rglob("*.py"))}


def _absolute(node: ast.ImportFrom, importer: str, is_package: bool) -> str:
    """The absolute module of a ``from`` import (relative ones resolved)."""
    if not node.level:
        return node.module or ""
    base = importer.split(".")
    base = base[: len(base) - node.level + (1 if is_package else 0)]
    return ".".join(base + ([node.module] if node.module else []))


def _nested_nodes(tree: ast.Module) -> set[int]:
    """The ids of the import nodes inside a function or class body."""
    inner: set[int] = set()
    for node in ast.walk(tree):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef, ast.Lambda)):
            inner.update(id(n) for n in ast.walk(node) if isinstance(n, (ast.Import, ast.ImportFrom)))
    return inner


def imports(known: dict[str, Path]) -> list[Import]:
    """Every import among ``known`` modules (``from a import b`` of a module b is a.b)."""
    found: list[Import] = []
    for name, path in known.items():
        tree = ast.parse(path.read_text(), str(path))
        inner = _nested_nodes(tree)
        for node in ast.walk(tree):
            if isinstance(node, ast.Import):
                targets = [(a.name, ()) for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                base = _absolute(node, name, path.name == "__init__.py")
                targets = []
                for alias in node.names:
                    sub = f"{base}.{alias.name}"
                    targets.append((sub, ()) if sub in known else (base, (alias.name,)))
            else:
                continue
            for target, names in targets:
                while target and target not in known:
                    target = target.rpartition(".")[0]
                if target and target != name:
                    found.append(Import(name, target, node.lineno, id(node) in inner, names))
    return found


def graph(found: list[Import]) -> nx.DiGraph:
    """The module graph: an edge from importer to imported."""
    g = nx.DiGraph()
    g.add_edges_from((i.importer, i.imported) for i in found)
    return g


def cycles(g: nx.DiGraph) -> list[list[str]]:
    """The strongly connected components with more than one module (each holds a cycle)."""
    return sorted(sorted(c) for c in nx.strongly_connected_components(g) if len(c) > 1)


def simple_cycles(g: nx.DiGraph, limit: int = 50) -> list[list[str]]:
    """Up to ``limit`` elementary cycles, shortest first."""
    found = []
    for c in nx.simple_cycles(g):
        found.append(c)
        if len(found) >= limit * 4:
            break
    return sorted(found, key=lambda c: (len(c), c))[:limit]


def layer(module: str) -> int | None:
    """The index of a module's layer in ``LAYERS`` (None: ``synth`` itself)."""
    for index, (_, prefixes) in enumerate(LAYERS):
        if any(module == p or module.startswith(p + ".") for p in prefixes):
            return index
    return None


def upward(found: list[Import]) -> list[Import]:
    """The imports of a module from a higher layer."""
    out = []
    for i in found:
        a, b = layer(i.importer), layer(i.imported)
        if a is not None and b is not None and b > a:
            out.append(i)
    return out


def layer_graph(found: list[Import]) -> nx.DiGraph:
    """The graph of layers: an edge where a module of one imports one of another."""
    g = nx.DiGraph()
    for i in found:
        a, b = layer(i.importer), layer(i.imported)
        if a is not None and b is not None and a != b:
            g.add_edge(LAYERS[a][0], LAYERS[b][0])
    return g


def private_names(known: dict[str, Path], found: list[Import], users: dict[str, Path] | None = None
                  ) -> list[tuple[str, int, str, str]]:
    """(user, line, module, name) for each ``_name`` taken from another module.

    ``from m import _x`` and ``m._x`` (after ``import m`` or ``from p import m``)
    both count; ``users`` (default: ``known``) are the modules searched.
    """
    out = []
    for user, path in (users or known).items():
        tree = ast.parse(path.read_text(), str(path))
        aliases: dict[str, str] = {}
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom) and (node.module or "").startswith("synth"):
                for alias in node.names:
                    sub = f"{node.module}.{alias.name}"
                    if sub in known:
                        aliases[alias.asname or alias.name] = sub
                    elif alias.name.startswith("_") and not alias.name.startswith("__") and node.module != user:
                        out.append((user, node.lineno, node.module, alias.name))
            elif isinstance(node, ast.Import):
                for alias in node.names:
                    if alias.name in known and alias.asname:
                        aliases[alias.asname] = alias.name
        for node in ast.walk(tree):
            if (isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name)
                    and node.value.id in aliases and node.attr.startswith("_")
                    and not node.attr.startswith("__") and aliases[node.value.id] != user):
                out.append((user, node.lineno, aliases[node.value.id], node.attr))
    return sorted(set(out))


def nested_statements(known: dict[str, Path]) -> list[tuple[str, int, str]]:
    """(module, line, imported) for every import inside a function or class body."""
    out = []
    for name, path in known.items():
        tree = ast.parse(path.read_text(), str(path))
        inner = _nested_nodes(tree)
        for node in ast.walk(tree):
            if id(node) in inner:
                what = node.module if isinstance(node, ast.ImportFrom) else node.names[0].name
                out.append((name, node.lineno, what or "."))
    return sorted(out)


def report(verbose: bool = False, tests: bool = False) -> str:
    """The counts (and with ``verbose`` the items) as text."""
    known = modules()
    found = imports(known)
    g = graph(found)
    lines = [f"modules: {len(known)}, imports among them: {len(found)}"]
    comps = cycles(g)
    lines.append(f"cycles (strongly connected groups): {len(comps)}")
    if verbose:
        lines += [f"  {' '.join(c)}" for c in comps]
        lines += [f"  cycle: {' -> '.join(c + c[:1])}" for c in simple_cycles(g, 20)]
    lg = layer_graph(found)
    layer_cycles = list(nx.simple_cycles(lg))
    lines.append(f"cycles between layers: {len(layer_cycles)}")
    if verbose:
        lines += [f"  {' -> '.join(c + c[:1])}" for c in layer_cycles[:10]]
    up = upward(found)
    lines.append(f"upward imports: {len(up)} ({sum(i.nested for i in up)} nested)")
    if verbose:
        lines += [f"  {i.importer}:{i.line} -> {i.imported} {','.join(i.names)}" for i in up]
    priv = private_names(known, found)
    stmts = {(u, line) for u, line, _, _ in priv}
    lines.append(f"private names across modules: {len(priv)} (at {len(stmts)} lines)")
    if verbose:
        lines += [f"  {u}:{line} {m}.{n}" for u, line, m, n in priv]
    if tests:
        users = {f"tests.{p.stem}": p for p in sorted((ROOT / "tests").glob("*.py"))}
        tpriv = private_names(known, found, users)
        lines.append(f"private names taken by tests/: {len(tpriv)}")
        if verbose:
            lines += [f"  {u}:{line} {m}.{n}" for u, line, m, n in tpriv]
    nested = sorted({(i.importer, i.line) for i in found if i.nested})
    every = nested_statements(known)
    lines.append(f"nested import statements: {len(every)} ({len(nested)} of synth modules)")
    if verbose:
        for m in sorted({m for m, _, _ in every}):
            mine = [f"{w}:{line}" for n, line, w in every if n == m]
            lines.append(f"  {m} ({len(mine)}): {' '.join(mine)}")
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--verbose", "-v", action="store_true")
    parser.add_argument("--tests", action="store_true")
    args = parser.parse_args()
    print(report(args.verbose, args.tests))


if __name__ == "__main__":
    main()
