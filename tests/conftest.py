"""Pytest fixtures shared by every test file (the paths themselves live in ``tests/helpers.py``)."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

_ROOT = Path(__file__).resolve().parents[1]
if str(_ROOT) not in sys.path:  # so that `from tests.helpers import ...` works under plain `pytest`
    sys.path.insert(0, str(_ROOT))

from tests.helpers import EXAMPLES, SHARED  # noqa: E402


@pytest.fixture
def shared_dir() -> Path:
    """The shared folder beside the project (spec, thesis, outside suites); skips when absent."""
    if not SHARED.is_dir():
        pytest.skip(f"the shared folder {SHARED} is absent")
    return SHARED


@pytest.fixture
def examples_dir() -> Path:
    """The project's examples folder."""
    return EXAMPLES


def pytest_addoption(parser: pytest.Parser) -> None:
    """``--backend NAME``: run the equivalence suite against one installed backend (repeatable)."""
    parser.addoption(
        "--backend", action="append", default=[], metavar="NAME",
        help="tests/equivalence: check only this backend (an entry point of planners.backends, "
             "or MODULE:FACTORY); repeat for several; default: every installed backend")
