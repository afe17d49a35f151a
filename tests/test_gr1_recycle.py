"""Fixpoint recycling (``game._Recycler``): the split form's ``nu X`` starts at the previous round's
``X'`` (primed, the form its targets keep); every result equals the one without recycling."""

from __future__ import annotations

from hypothesis import HealthCheck, given, settings

from adlne.expr import Cmp, Const, Var
from adlne.gr1spec import GR1Spec, GR1Variable, Part
from adlne.limits import Deadline
from planners.backends.gr1 import game as game_module
from planners.backends.gr1.arena import Stats, build_game
from planners.backends.gr1.game import solve_game
from planners.backends.gr1.layers import SplitTargets
from planners.bdd import Manager
from tests.test_gr1_explicit import specs


def _solved(game, recycle):
    fix = solve_game(game, Stats(), Deadline.never(), recycle=recycle)
    rows = [tuple(p.rows) if isinstance(p, SplitTargets) else tuple(p) for p in fix.paths]
    return fix.winning, fix.realizable, tuple(tuple(r) for r in fix.ranks), rows


def _same_with_and_without(spec):
    game = build_game(spec, Manager())              # one manager: the two answers compare as BDDs
    assert _solved(game, True) == _solved(game, False)


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(specs())
def test_recycling_changes_no_result(spec):
    _same_with_and_without(spec)


def test_a_recycled_primed_start_is_used(monkeypatch):
    # one goal x0 = x1 and one fairness x0 = 0, both on the state: the split form, over two Z rounds
    x0, x1 = Var("x0"), Var("x1")
    spec = GR1Spec(inputs=(GR1Variable("x0", 0, 2, False), GR1Variable("x1", 0, 1, True)),
                   outputs=(GR1Variable("y0", 0, 1, True),),
                   env_init=(Part(Cmp("=", x0, x1), ""),), sys_init=(), env_trans=(), sys_trans=(),
                   env_liveness=(Part(Cmp("=", x0, Const(0)), ""),),
                   sys_liveness=(Part(Cmp("=", x0, x1), ""),))
    starts = []
    wait_fixpoint = game_module._wait_fixpoint

    def recording(game, x, fixed, wait, stats, deadline, first=None):
        starts.append("Z" if first is not None else "recycled X'")
        if first is None:                       # a recycled start is a set of next states
            assert game.mgr.support(x) <= set(game.enc.next_bits)
        return wait_fixpoint(game, x, fixed, wait, stats, deadline, first)

    monkeypatch.setattr(game_module, "_wait_fixpoint", recording)
    _same_with_and_without(spec)
    assert "recycled X'" in starts
