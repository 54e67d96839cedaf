"""README.md and docs/*.md: every python and console block is a test (tests/docs.py)."""

from tests.docs import examples

pytest_collect_file = examples().pytest()
