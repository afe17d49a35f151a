"""The game restricted to the reachable states (``reach.py``, ``--opt reachable=true``): the same
realizability, winning initial states and strategy from them; the winning region becomes ``W & R``."""

from __future__ import annotations

from dataclasses import replace

from hypothesis import HealthCheck, given, settings

from adlne.expr import And, Cmp, Const, Implies, Var
from adlne.gr1spec import GR1Spec, GR1Variable, Part
from adlne.limits import Deadline
from adlne.load import load_text
from planners.base import solve
from planners.backends.gr1 import GR1Backend, build_automaton
from planners.backends.gr1.arena import Stats, build_game
from planners.backends.gr1.game import solve_game
from planners.backends.gr1.reach import reachable, restricted
from planners.backends.gr1.strategy import Strategy
from planners.bdd import Manager
from planners.testing.random_adl import random_problem_text
from tests.test_gr1_explicit import specs


def _automaton(spec, game, fix):
    aut = build_automaton(Strategy(spec, game, fix, Stats()))
    return aut.variables, aut.initial, tuple(aut.nodes)


def _same_answers(spec):
    game = build_game(spec, Manager())               # one manager: the sets compare as BDDs
    region, _ = reachable(game, Deadline.never())
    full = solve_game(game, Stats(), Deadline.never(), stop_early=False)
    stats = Stats()
    cut = solve_game(game, stats, Deadline.never(), stop_early=False, reachable=True)
    assert stats.reachable is not None and stats.reachable["states"] == game.state_count(region)
    assert cut.winning == full.winning & region      # exactly the winning states inside R
    assert cut.realizable == full.realizable
    assert game.theta_e & game.theta_s & game.dom & ~region == game.mgr.false
    quick = solve_game(game, Stats(), Deadline.never(), reachable=True)   # stopping early, as the backend
    assert quick.realizable == full.realizable
    if full.realizable:
        assert _automaton(spec, game, cut) == _automaton(spec, game, full)
        assert _automaton(spec, game, quick) == _automaton(spec, game, full)


@settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(specs())
def test_the_restriction_changes_no_answer_on_random_specifications(spec):
    _same_answers(spec)


def test_random_adl_games_give_the_same_answers_and_controllers():
    backend = GR1Backend()
    checked = 0
    for seed in range(12):
        model = load_text(random_problem_text(seed, "game"), f"<game {seed}>")
        runs = [solve(backend, model, {"reachable": flag}) for flag in ("false", "true")]
        assert runs[0].status == runs[1].status
        assert runs[0].details.get("winning_initial_states") == runs[1].details.get("winning_initial_states")
        assert runs[0].details.get("strategy_states") == runs[1].details.get("strategy_states")
        assert runs[0].plan == runs[1].plan
        if runs[0].details.get("strategy_states"):
            auts = [build_automaton(backend.synthesize(model, {"reachable": flag})) for flag in ("false", "true")]
            assert (auts[0].initial, tuple(auts[0].nodes)) == (auts[1].initial, tuple(auts[1].nodes))
            checked += 1
    assert checked > 0


def _hand_made() -> GR1Spec:
    """x in 0..3 (input), y a Boolean output. The environment starts at x = 0, from there moves to
    0 or 1, is stuck at 1 (no move: the system wins there), and keeps x = 2 or 3 for ever; it
    promises to leave 0 (GF x != 0). The goal GF (x = 2 & y) is met at x = 2 (set y) and never at
    x = 3. So W = {x <= 2} (6 valuations) and R = {x <= 1} (4): R leaves out the winning states
    x = 2 and the losing ones x = 3."""
    x, x_next, y = Var("x"), Var("x", True), Var("y")
    return GR1Spec(inputs=(GR1Variable("x", 0, 3, False),), outputs=(GR1Variable("y", 0, 1, True),),
                   env_init=(Part(Cmp("=", x, Const(0)), ""),), sys_init=(),
                   env_trans=(Part(Implies(Cmp("=", x, Const(0)), Cmp("<=", x_next, Const(1))), ""),
                              Part(Cmp("!=", x, Const(1)), ""),
                              Part(Implies(Cmp(">=", x, Const(2)), Cmp("=", x_next, x)), "")),
                   sys_trans=(),
                   env_liveness=(Part(Cmp("!=", x, Const(0)), ""),),
                   sys_liveness=(Part(And((Cmp("=", x, Const(2)), y)), ""),))


def test_a_hand_made_game_with_winning_and_losing_states_outside_r():
    spec = _hand_made()
    game = build_game(spec, Manager())
    enc = game.enc
    at_most = lambda k: game.dom & enc.formula(Cmp("<=", Var("x"), Const(k)))   # noqa: E731
    region, steps = reachable(game, Deadline.never())
    assert region == at_most(1) and game.state_count(region) == 4 and steps == 2
    full = solve_game(game, Stats(), Deadline.never(), stop_early=False)
    assert full.realizable and full.winning & game.dom == at_most(2) and game.state_count(full.winning) == 6
    cut_game, info = restricted(game, Deadline.never())
    assert cut_game.dom == at_most(1) and info["states"] == 4 and info["domain_states"] == 8
    stats = Stats()
    cut = solve_game(game, stats, Deadline.never(), stop_early=False, reachable=True)
    assert cut.realizable and cut.winning == at_most(1) and stats.reachable["states"] == 4
    strategies = [Strategy(spec, game, fix, Stats()) for fix in (full, cut)]
    assert [s.winning_initial_count() for s in strategies] == [2, 2]        # x = 0, y either
    assert _automaton(spec, game, cut) == _automaton(spec, game, full)


def test_the_option_is_off_by_default_and_reported_when_on():
    spec = _hand_made()
    off = GR1Backend().solve_spec(spec, {})
    on = GR1Backend().solve_spec(spec, {"reachable": "true"})
    assert "reachable" not in off.details
    assert on.details["reachable"]["states"] == 4 and on.details["reachable"]["domain_states"] == 8
    assert on.status == off.status and on.details["strategy_states"] == off.details["strategy_states"]


def test_an_unrealizable_start_gives_the_same_answer_and_witness():
    # started at x >= 2: x = 3 loses (the goal never holds there), x = 2 wins
    spec = replace(_hand_made(), env_init=(Part(Cmp(">=", Var("x"), Const(2)), ""),))
    off = GR1Backend().solve_spec(spec, {})
    on = GR1Backend().solve_spec(spec, {"reachable": "true"})
    assert off.status.value == on.status.value == "unrealizable"
    assert on.details["reachable"]["states"] == 4                       # x in {2, 3}, y either
    assert off.details["winning_initial_states"] == on.details["winning_initial_states"] == 2
    assert off.details["witness"] == on.details["witness"]
    assert on.details["witness"]["steps"] == [{"x": 3, "y": 0}]
