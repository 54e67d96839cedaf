"""Shared fixtures: the shipped example files."""

from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = ROOT / "examples"
WHEELCHAIR = EXAMPLES / "wheelchair"


@pytest.fixture
def wheelchair() -> Path:
    return WHEELCHAIR
