"""The positional strategy from targets kept as parts (``layers.SplitTargets``) is the one from
the built ``(progress, all)`` transition sets: the same BDD, on random specifications and examples."""

from __future__ import annotations

import pytest
from hypothesis import HealthCheck, given, settings

from adlne.limits import Deadline
from adlne.load import load_file
from adlne.translate_gr1 import to_gr1
from planners.backends.gr1.arena import Stats, build_game
from planners.backends.gr1.game import solve_game
from planners.backends.gr1.layers import SplitTargets
from planners.backends.gr1.strategy import positional
from planners.bdd import Manager
from tests.helpers import EXAMPLES
from tests.test_gr1_explicit import specs


def _split_and_built(spec):
    """Per goal: (the split positional, the positional on the built pairs), where the targets are split."""
    game = build_game(spec, Manager())
    fix = solve_game(game, Stats(), Deadline.never())
    return [(positional(game, p), positional(game, tuple(p)))
            for p in fix.paths if isinstance(p, SplitTargets)]


@settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(specs())
def test_split_positional_is_the_built_one(spec):
    for split, built in _split_and_built(spec):
        assert split == built


@pytest.mark.parametrize("name", ["dynamic_navigation.adl", "switching/case1.adl", "tgrid.adl", "slippery.adl"])
def test_split_positional_on_the_examples(name):
    pairs = _split_and_built(to_gr1(load_file(EXAMPLES / name)))
    if name == "dynamic_navigation.adl":
        assert len(pairs) == 1                      # one goal, three fairness assumptions on the state
    for split, built in pairs:
        assert split == built
