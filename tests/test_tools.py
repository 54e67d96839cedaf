"""Tests that need a program (Graphviz's dot, Chromium) skip without it, saying which
program and which Debian package; SYNTH_REQUIRE_TOOLS=1 (.ci/run) makes that a failure."""

import os
import subprocess
import sys

import pytest

from tests.conftest import REQUIRE_TOOLS, ROOT

NEEDS = '''
import pytest

@pytest.mark.needs("chromium")
def test_a_page():
    pass

@pytest.mark.needs("dot")
def test_a_picture():
    pass

def test_plain():
    pass
'''


@pytest.fixture(scope="module")
def hidden(tmp_path_factory):
    """A test file needing both programs, and an environment where neither is found."""
    folder = tmp_path_factory.mktemp("needs")
    (folder / "test_needs.py").write_text(NEEDS)
    env = {**os.environ, "SYNTH_CHROMIUM": str(folder / "no-chromium"),
           "PATH": os.path.dirname(sys.executable)}
    env.pop(REQUIRE_TOOLS, None)
    return folder / "test_needs.py", env


def _pytest(test_file, env):
    return subprocess.run([sys.executable, "-m", "pytest", "-p", "tests.conftest",
                           "-p", "no:cacheprovider", "-o", "addopts=", str(test_file)],
                          cwd=ROOT, env=env, capture_output=True, text=True, timeout=120)


def test_a_missing_program_is_a_skip_with_its_package_and_a_summary(hidden):
    test_file, env = hidden
    r = _pytest(test_file, env)
    assert r.returncode == 0, r.stdout
    assert "1 passed, 2 skipped" in r.stdout
    assert ("1 skipped: needs Chromium ($SYNTH_CHROMIUM or chromium on the PATH), which is "
            "not installed (Debian: apt-get install chromium)") in r.stdout
    assert ("1 skipped: needs Graphviz's dot, which is not installed "
            "(Debian: apt-get install graphviz)") in r.stdout


def test_required_programs_turn_the_skips_into_failures(hidden):
    test_file, env = hidden
    r = _pytest(test_file, {**env, REQUIRE_TOOLS: "1"})
    assert r.returncode == 1, r.stdout
    assert "1 passed, 2 errors" in r.stdout
    assert f"{REQUIRE_TOOLS}=1 forbids skipping it" in r.stdout
    assert "skipped" not in r.stdout.splitlines()[-1]
