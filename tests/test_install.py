"""Installed, not only checked out: a wheel built from this tree, installed in a fresh
virtual environment, works from a directory outside the checkout (README "Set up").

Network-free: the wheel is built with ``--no-build-isolation`` (this environment's
setuptools) and installed with ``--no-deps``; the fresh environment finds the
dependencies in this one's site-packages folders through ``.pth`` lines, which,
unlike site directories, do not run this environment's editable-install hook, so
``import synth`` can only find the wheel's copy.
"""

import json
import shutil
import subprocess
import sys
import venv

import pytest

from tests.conftest import ROOT


def _run(*args, cwd, check=True):
    return subprocess.run([str(a) for a in args], cwd=cwd, capture_output=True, text=True,
                          timeout=600, check=check)


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    """(the fresh environment's bin folder, a directory outside the checkout)."""
    base = tmp_path_factory.mktemp("install")
    source = base / "source"            # a copy, so no build/ of an older tree leaks in
    shutil.copytree(ROOT, source, symlinks=True, ignore=shutil.ignore_patterns(
        ".git", ".venv", "build", "*.egg-info", "__pycache__", ".hypothesis", ".pytest_cache"))
    _run(sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "-q",
         "-w", base / "wheel", source, cwd=base)
    wheel, = (base / "wheel").glob("synth-*.whl")
    venv.create(base / "env", with_pip=False)
    purelib = _run(base / "env" / "bin" / "python", "-c",
                   "import sysconfig; print(sysconfig.get_paths()['purelib'])", cwd=base)
    deps = [p for p in sys.path if p.endswith("site-packages")]
    (base / purelib.stdout.strip() / "deps.pth").write_text("\n".join(deps) + "\n")
    _run(sys.executable, "-m", "pip", "--python", base / "env" / "bin" / "python", "install",
         "--no-deps", "--no-index", "-q", wheel, cwd=base)
    away = base / "elsewhere"
    away.mkdir()
    return base / "env" / "bin", away


@pytest.mark.slow
def test_the_wheel_works_from_another_directory(installed):
    bin_, away = installed
    r = _run(bin_ / "python", "-c", "import synth, json; print(json.dumps("
             "[synth.__file__, str(synth.EXAMPLES)]))", cwd=away)
    module, examples = json.loads(r.stdout)
    assert str(bin_.parent) in module and str(ROOT) not in module
    assert examples.startswith(str(bin_.parent)) and examples.endswith("synth/examples")

    assert _run(bin_ / "synth", "--version", cwd=away).stdout.strip() == "synth 0.1.0"
    assert _run(bin_ / "synth", "examples", cwd=away).stdout.strip() == examples
    r = _run(bin_ / "synth", "find-divulged", "--json",
             f"{examples}/wheelchair/problem-quiet-yard.json", cwd=away)
    answer = json.loads(r.stdout)
    assert (answer["status"], answer["states"], answer["verified"]) == ("found", 2, True)

    _run(bin_ / "synth", "examples", "--copy", "mine", cwd=away)
    r = _run(bin_ / "synth", "check", "mine/wheelchair/problem.json", cwd=away, check=False)
    assert r.returncode == 1 and "violated" in r.stdout
    assert sorted(p.name for p in (away / "mine").iterdir()) == ["pddl", "wheelchair"]
