"""Shared test helpers: where the shared folder and the examples are."""

from __future__ import annotations

from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SHARED: Path = Path(__file__).resolve().parents[2] / "shared"
EXAMPLES: Path = ROOT / "examples"

requires_shared = pytest.mark.skipif(
    not SHARED.is_dir(), reason=f"the shared folder {SHARED} (spec, thesis, test suites) is absent")


def strips_bittask(name: str):
    """The ``BitTask`` of ``DOMAIN/TASK`` of the shared STRIPS set, grounded with relevance pruning."""
    from adlne.grounding import ground
    from adlne.pddl import load_pddl
    from planners.backends.goap.bitset import BitTask

    domain, task = name.split("/")
    folder = SHARED / "benchmarks" / "external" / "strips" / domain
    return BitTask.of(ground(load_pddl(folder / "domain.pddl", folder / f"{task}.pddl"), relevance=True))
