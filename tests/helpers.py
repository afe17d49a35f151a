"""Shared test helpers: where the shared folder and the examples are, a small game, a limit that passes on cue."""

from __future__ import annotations

from pathlib import Path

import pytest

from adlne.errors import TimeLimitExceeded
from adlne.limits import Deadline

ROOT = Path(__file__).resolve().parents[1]
SHARED: Path = Path(__file__).resolve().parents[2] / "shared"
EXAMPLES: Path = ROOT / "examples"

requires_shared = pytest.mark.skipif(
    not SHARED.is_dir(), reason=f"the shared folder {SHARED} (spec, thesis, test suites) is absent")

SMALL_SLUGSIN = """[INPUT]
req

[OUTPUT]
grant

[ENV_LIVENESS]
req

[SYS_TRANS]
| ! req' grant'

[SYS_LIVENESS]
grant
"""
"""A realizable two-bit game in Slugs' prefix format."""


class ExpiresAfter(Deadline):
    """A limit that passes after ``passing`` checks (``progress`` counts as a check): a test of
    where a long step checks its limit that does not depend on the machine's speed."""

    __slots__ = ("passing", "checks")

    def __init__(self, passing: int):
        super().__init__(600)
        self.passing, self.checks = passing, 0

    def check(self, phase: str = "") -> None:
        self.checks += 1
        if self.checks > self.passing:
            raise TimeLimitExceeded(self.seconds or 0.0, phase)

    def progress(self, phase: str, done: int | None = None, total: int | None = None) -> None:
        self.check(phase)


def strips_bittask(name: str):
    """The ``BitTask`` of ``DOMAIN/TASK`` of the shared STRIPS set, grounded with relevance pruning."""
    from adlne.grounding import ground
    from adlne.pddl import load_pddl
    from planners.backends.goap.bitset import BitTask

    domain, task = name.split("/")
    folder = SHARED / "benchmarks" / "external" / "strips" / domain
    return BitTask.of(ground(load_pddl(folder / "domain.pddl", folder / f"{task}.pddl"), relevance=True))


class ExpiresIn(Deadline):
    """A limit that passes at the first check whose phase contains ``word`` (e.g. ``"gr1 fixpoint"``):
    a test that a step checks its limit there, whatever the machine's speed."""

    __slots__ = ("word", "phases")

    def __init__(self, word: str):
        super().__init__(600)
        self.word, self.phases = word, []

    def check(self, phase: str = "") -> None:
        self.phases.append(phase)
        if self.word in phase:
            raise TimeLimitExceeded(self.seconds or 0.0, phase)

    def progress(self, phase: str, done: int | None = None, total: int | None = None) -> None:
        self.check(phase)
