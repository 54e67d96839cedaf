"""Shared fixtures (the shipped example files) and the programs some tests need.

A test marked ``@pytest.mark.needs("dot")`` or ``needs("chromium")`` is skipped,
with a reason naming the program and its Debian package, when the program is
missing; ``SYNTH_REQUIRE_TOOLS=1`` (set by ``.ci/run``) turns every such skip
into a failure.  The end of a run says how many tests were skipped, and why.
"""

import os
import shutil
from collections import Counter
from pathlib import Path

import pytest

from tests import chromium

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = ROOT / "examples"
WHEELCHAIR = EXAMPLES / "wheelchair"

REQUIRE_TOOLS = "SYNTH_REQUIRE_TOOLS"
#: tool -> (what it is, how to find it, its Debian package)
TOOLS = {
    "dot": ("Graphviz's dot", lambda: shutil.which("dot"), "graphviz"),
    "chromium": ("Chromium ($SYNTH_CHROMIUM or chromium on the PATH)", lambda: chromium.browser(),
                 "chromium"),
}


def missing_tool(tool: str) -> str | None:
    """Why a test that needs ``tool`` cannot run here, or None when it can."""
    what, find, package = TOOLS[tool]
    if find():
        return None
    return f"needs {what}, which is not installed (Debian: apt-get install {package})"


def pytest_configure(config):
    config.addinivalue_line("markers", "needs(tool): the test runs the program tool "
                            f"({', '.join(TOOLS)}); skipped without it, failed without it "
                            f"under {REQUIRE_TOOLS}=1")
    config.addinivalue_line("markers", "slow: takes tens of seconds (still run by default)")


def pytest_runtest_setup(item):
    for mark in item.iter_markers("needs"):
        for tool in mark.args:
            reason = missing_tool(tool)
            if reason is None:
                continue
            if os.environ.get(REQUIRE_TOOLS) == "1":
                pytest.fail(f"{reason}; {REQUIRE_TOOLS}=1 forbids skipping it", pytrace=False)
            pytest.skip(reason)


def pytest_terminal_summary(terminalreporter):
    """One line per reason: how many tests were skipped, and why."""
    reasons = Counter()
    for report in terminalreporter.stats.get("skipped", []):
        longrepr = report.longrepr
        reason = longrepr[2] if isinstance(longrepr, tuple) else str(longrepr)
        reasons[reason.removeprefix("Skipped: ")] += 1
    if reasons:
        terminalreporter.write_sep("-", "skipped")
        for reason, count in sorted(reasons.items(), key=lambda rc: (-rc[1], rc[0])):
            terminalreporter.write_line(f"{count} skipped: {reason}")


@pytest.fixture
def wheelchair() -> Path:
    return WHEELCHAIR
