"""The mirrored attractor of the world form (planners/backends/gr1/layers.py) against the renaming one.

The layers made alternately as sets of worlds and of next worlds must be the layers ``game._attractor``
makes by renaming each one (same sets, same number, same targets), and the readers that take
either form (``LazyTargets.meet``, ``WorldGame.lifters_at``) must agree with the renamed sets.
"""

from __future__ import annotations


import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from adlne.limits import Deadline
from adlne.load import load_file
from adlne.translate_gr1 import to_gr1
from planners.backends.gr1.arena import Stats, build_game
from planners.backends.gr1.layers import LayerView, LazyTargets
from planners.backends.gr1.world import WorldGame, solve_world
from planners.bdd import Manager
from tests.helpers import EXAMPLES
from tests.test_gr1_world import random_worlds, world_specs


def _both(spec):
    """The world fixpoint with the mirrored layers and with the renaming attractor, on one manager."""
    game = build_game(spec, Manager())
    out = []
    try:
        for mirrored in (True, False):
            WorldGame.mirrored_layers = mirrored      # type: ignore[misc]
            out.append(solve_world(game, Stats(), Deadline.never()))
    finally:
        WorldGame.mirrored_layers = True             # type: ignore[misc]
    return game, out


def _assert_same(game, mirrored, renamed):
    assert mirrored.winning == renamed.winning and mirrored.realizable == renamed.realizable
    for j, (a, b) in enumerate(zip(mirrored.ranks, renamed.ranks)):
        assert len(a) == len(b)
        assert list(a) == list(b)                                  # the layers, as sets of worlds
        pa, pb = mirrored.paths[j], renamed.paths[j]
        assert len(pa) == len(pb) and list(pa) == list(pb)         # the (progress, all) targets


@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(world_specs())
def test_mirrored_layers_are_the_renamed_layers(spec):
    game, (mirrored, renamed) = _both(spec)
    if not mirrored.complete:
        assert not renamed.complete and mirrored.winning == renamed.winning
        return
    _assert_same(game, mirrored, renamed)


@pytest.mark.parametrize("n", [1, 4, 9])
def test_mirrored_layers_of_the_vault(n):
    spec = to_gr1(load_file(EXAMPLES / "vault.adl", {"N": n}))
    game, (mirrored, renamed) = _both(spec)
    assert isinstance(mirrored.ranks[0].layers, LayerView)        # the mirrored attractor ran
    _assert_same(game, mirrored, renamed)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(world_specs(), st.integers(0, 2**32 - 1))
def test_readers_of_either_form_agree_with_the_renamed_sets(spec, seed):
    game, wg, worlds, some = random_worlds(spec, seed)
    mgr, enc = game.mgr, game.enc
    fix = solve_world(game, Stats(), Deadline.never())
    for x in worlds:                                               # the lift of next worlds, unrenamed
        plain, primed = wg.lifters_at(x)
        assert primed(wg.prime(some)) == plain(some) == wg.lift_at(some, x)
    few = wg.prime(some)
    for row in fix.paths:
        if not isinstance(row, LazyTargets):
            continue
        for k in range(len(row)):                                  # before and after the target is built
            met = row.meet(k, few, some)
            assert met == row[k][0] & few
            assert row.meet(k, few, some) == met


def test_mirrored_paths_repeat_per_true_assumption():
    """Regression (found by hypothesis): two environment assumptions that are both TRUE give the
    renaming attractor two step paths per rank; the mirrored ones must count (and read) the same."""
    from adlne.expr import And, Cmp, Const, Implies, Not, Or, Var
    from adlne.gr1spec import GR1Spec, GR1Variable, Part

    stay = And((Cmp("=", Var("y0"), Const(0)), Cmp("=", Var("x0"), Const(0))))
    spec = GR1Spec((GR1Variable("x0", 0, 1, True),), (GR1Variable("y0", 0, 2, False),), env_init=(), sys_init=(),
                   env_trans=(Part(Implies(stay, Cmp("=", Var("x0", True), Const(0)))),
                              Part(Implies(Not(stay), Cmp("=", Var("x0", True), Var("x0"))))),
                   sys_trans=(),
                   env_liveness=(Part(Not(And((Var("x0"), Cmp("=", Var("x0"), Const(0)))))),
                                 Part(Or((Cmp("=", Var("x0"), Const(1)), Not(Var("x0")))))),
                   sys_liveness=())
    game, (mirrored, renamed) = _both(spec)
    assert isinstance(mirrored.ranks[0].layers, LayerView) and len(game.fairness) == 2
    assert [len(p) for p in mirrored.paths] == [len(p) for p in renamed.paths] == [2]
    _assert_same(game, mirrored, renamed)
