"""``hypothesis`` strategies that write ADLnE problems as ``.adl`` text (so the parser is exercised).

The generator is ``planners.testing.random_adl.generate``; here its two draws come from hypothesis,
so a failing problem shrinks (fewer variables, actions and literals, smaller constants).
"""

from __future__ import annotations

from typing import Sequence, TypeVar

from hypothesis import strategies as st

from planners.testing.families import Problem
from planners.testing.random_adl import GAME_LIMITS, Limits, adl_text, generate, with_fair_outcomes

T = TypeVar("T")

KIND = {"deterministic": "deterministic", "classical": "classical", "game": "game"}


class _Draws:
    """A ``planners.testing.random_adl.Chooser`` on a hypothesis ``draw``."""

    def __init__(self, draw):
        self._draw = draw

    def integer(self, lo: int, hi: int) -> int:
        """An integer in ``lo..hi``; shrinks towards ``lo``."""
        return self._draw(st.integers(lo, hi))

    def choice(self, items: Sequence[T]) -> T:
        """One of ``items``; shrinks towards the first."""
        return self._draw(st.sampled_from(list(items)))


@st.composite
def adl_problems(draw, profile: str = "deterministic", limits: Limits | None = None) -> Problem:
    """A random problem of ``profile`` (``deterministic``, ``classical`` or ``game``) as text."""
    if limits is None:
        limits = GAME_LIMITS if profile == "game" else Limits()
    spec = generate(_Draws(draw), profile, limits, domain=f"hypothesis_{profile}")
    text = adl_text(spec)
    return Problem("hypothesis", len(spec.variables), text, f"<hypothesis {profile}>",
                   kind=KIND[profile], label=f"a random {profile} problem")


@st.composite
def fair_games(draw, limits: Limits | None = None) -> Problem:
    """A random small game whose ``SYS`` actions may slip and have fair outcomes (docs/fair.md)."""
    chooser = _Draws(draw)
    spec = with_fair_outcomes(chooser, generate(chooser, "game", limits or GAME_LIMITS,
                                                domain="hypothesis_game"))
    return Problem("hypothesis", len(spec.variables), adl_text(spec), "<hypothesis fair game>",
                   kind="game", label="a random game with fair outcomes")
