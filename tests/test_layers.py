"""The layers of synth (docs/ARCHITECTURE.md, "Layers"): the import-linter contract of
pyproject.toml, and the module graph of benchmarks/imports.py (every import, those inside
functions too): no cycle, no import up the layers, no private name across modules."""

import importlib.util
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

def _graph():
    spec = importlib.util.spec_from_file_location("synth_import_graph",
                                                  ROOT / "benchmarks" / "imports.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules.setdefault(spec.name, module)       # its dataclass looks itself up there
    spec.loader.exec_module(sys.modules[spec.name])
    return sys.modules[spec.name]


def test_the_import_contract_holds():
    run = subprocess.run(
        [sys.executable, "-c",
         "import sys; from importlinter.cli import lint_imports_command; "
         "sys.exit(lint_imports_command())", "--no-cache", str(ROOT / "pyproject.toml")],
        cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stdout + run.stderr
    assert "0 broken" in run.stdout


def test_the_module_graph_has_no_cycle_and_goes_down_the_layers():
    g = _graph()
    known = g.modules()
    found = g.imports(known)
    assert [m for m in known if m != "synth" and g.layer(m) is None] == []
    assert g.cycles(g.graph(found)) == []
    assert [(i.importer, i.line, i.imported) for i in g.upward(found)] == []


def test_no_private_name_is_taken_from_another_module():
    g = _graph()
    known = g.modules()
    taken = {(user, module, name)
             for user, _, module, name in g.private_names(known, g.imports(known))}
    assert taken == set()


def test_the_graph_script_sees_a_cycle_and_an_upward_import(tmp_path):
    g = _graph()
    pkg = tmp_path / "synth"
    (pkg / "model").mkdir(parents=True)
    (pkg / "files").mkdir()
    for p in (pkg, pkg / "model", pkg / "files"):
        (p / "__init__.py").write_text("")
    (pkg / "model" / "a.py").write_text("def f():\n    from synth.files.b import _g\n")
    (pkg / "files" / "b.py").write_text("from synth.model import a\n")
    known = g.modules(tmp_path)
    found = g.imports(known)
    assert g.cycles(g.graph(found)) == [["synth.files.b", "synth.model.a"]]
    assert [(i.importer, i.imported, i.nested) for i in g.upward(found)] == [
        ("synth.model.a", "synth.files.b", True)]
    assert [(u, m, n) for u, _, m, n in g.private_names(known, found)] == [
        ("synth.model.a", "synth.files.b", "_g")]
