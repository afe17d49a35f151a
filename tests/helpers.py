"""Shared test helpers: where the shared folder and the examples are."""

from __future__ import annotations

from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SHARED: Path = Path(__file__).resolve().parents[2] / "shared"
EXAMPLES: Path = ROOT / "examples"

requires_shared = pytest.mark.skipif(
    not SHARED.is_dir(), reason=f"the shared folder {SHARED} (spec, thesis, test suites) is absent")
