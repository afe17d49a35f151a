"""What the tests of ``planners explain`` share: the command run at the project's root, its timings masked."""

from __future__ import annotations

import re

import pytest
from click.testing import CliRunner

from planners.cli import main
from tests.helpers import ROOT

_SECONDS = re.compile(r"(\(|, )[0-9.]+ s\)")


def untimed(text: str) -> str:
    """``text`` with its timings (``(0.12 s)``, ``, 0.12 s)``) written ``S s``, for exact comparison."""
    return _SECONDS.sub(r"\1S s)", text)


def run(*args: str) -> tuple[int, str, str]:
    """``planners ARGS`` in this process: the exit code, stdout with its timings masked, and stderr."""
    r = CliRunner().invoke(main, list(args))
    return r.exit_code, untimed(r.stdout), r.stderr


@pytest.fixture
def at_root(monkeypatch: pytest.MonkeyPatch) -> None:
    """Run from the project's root: the expected outputs name the files relative to it."""
    monkeypatch.chdir(ROOT)
