"""The positional strategy from targets kept as parts (``layers.SplitTargets``) is the one from
the built ``(progress, all)`` transition sets: the same BDD, on random specifications and examples."""

from __future__ import annotations

from dataclasses import replace

import pytest
from hypothesis import HealthCheck, given, settings

from adlne.limits import Deadline
from adlne.load import load_file
from adlne.translate_gr1 import to_gr1
from planners.backends.gr1.game import Stats, build_game, solve_game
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


def _kept_images(spec):
    """The game after the fixpoint, and its split targets (``Z'``, every ``Y'`` and ``X'``)."""
    game = build_game(spec, Manager())
    fix = solve_game(game, Stats(), Deadline.never())
    targets = {t for p in fix.paths if isinstance(p, SplitTargets)
               for t in (p.zp, *(u for row in p.rows for u in row[:2] if u is not None))}
    return game, targets


def _exact(game):
    out = game.enc.next_outputs
    for (rho, target), image in game.images.items():
        assert rho is game.rho_s_out
        assert image == game.mgr.and_exists(rho, target, out)


@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(specs())
def test_kept_images_are_the_products(spec):
    game, _ = _kept_images(spec)
    _exact(game)


def test_navigation_keeps_every_target_image():
    game, targets = _kept_images(to_gr1(load_file(EXAMPLES / "dynamic_navigation.adl")))
    _exact(game)
    assert len(targets) == 70                       # 18 Y' and 52 distinct X' (54 rows); Z' is one of the X'
    assert all((game.rho_s_out, t) in game.images for t in targets)
    copy = replace(game, rho_s_out=game.rho_s_out & game.mgr.true)
    assert copy.images == {} and copy.image(next(iter(targets))) == game.image(next(iter(targets)))
    game.forget_images()
    assert game.images == {}
