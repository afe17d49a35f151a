"""The world form's attractor layers (planners/backends/gr1/world.py), exactly, and the frontier
identity docs/performance/gr1.md states for them (twelfth round, measured and not kept).

A hand-made chain: a counter ``x`` in 0..3 that the system moves up by one with ``y = 1`` and
leaves with ``y = 0``, the goal ``x = 3``: the world layers are ``{3}``, ``{2, 3}``,
``{1, 2, 3}``, ``{0, 1, 2, 3}``. On random deterministic games, each layer is the one two steps
below joined with the pre-image of the difference of the two layers below it (the existential
pre-image of a deterministic world distributes over union), which the frontier form would use.
"""

from __future__ import annotations

from hypothesis import HealthCheck, given, settings

from adlne.expr import And, Cmp, Const, Implies, Var
from adlne.gr1spec import GR1Spec, GR1Variable, Part
from adlne.limits import Deadline
from planners.backends.gr1.arena import Stats, build_game
from planners.backends.gr1.world import applicability, solve_world, world_game
from planners.bdd import Manager
from tests.test_gr1_world import world_specs


def eq(name, value, primed=False):
    return Cmp("=", Var(name, primed), Const(value))


def chain() -> GR1Spec:
    x, y = GR1Variable("x", 0, 3, False), GR1Variable("y", 0, 1, True)
    trans = [Part(Implies(And((eq("x", k), eq("y", 1))), eq("x", min(k + 1, 3), True))) for k in range(4)]
    trans += [Part(Implies(And((eq("x", k), eq("y", 0))), eq("x", k, True))) for k in range(4)]
    return GR1Spec((x,), (y,), env_init=(Part(eq("x", 0)),), env_trans=tuple(trans),
                   sys_liveness=(Part(eq("x", 3)),))


def world_layers(spec):
    """The game, its world form, the fixpoint and the world layers as plain sets of worlds."""
    game = build_game(spec, Manager())
    assert applicability(game, Deadline.of(None)) == ""
    fix = solve_world(game, Stats(), Deadline.of(None))
    return game, world_game(game), fix, list(fix.ranks[0].layers) if fix.ranks else []


def values(game, u):
    return sorted(a["x"] for a in (game.enc.decode(b, game.enc.inputs)
                                   for b in game.mgr.pick_iter(u & game.dom_inputs, game.enc.cur_inputs)))


def test_chain_world_layers_exactly():
    game, _, fix, layers = world_layers(chain())
    assert fix.realizable
    assert [values(game, u) for u in layers] == [[3], [2, 3], [1, 2, 3], [0, 1, 2, 3]]


def frontier_steps_hold(game, wg, layers):
    """Each layer ``k + 1`` (k >= 2) from the two below it: ``Y_(k-1) | (within & wpre(Y_k \\ Y_(k-2)))``
    with ``within = Z & ~J`` (``Z``, the last round's, is the top layer: the loop converged)."""
    mgr, stats = game.mgr, Stats()
    within = layers[-1] & ~game.goals[0]
    checked = 0
    for k in range(2, len(layers) - 1):
        frontier = layers[k] & ~layers[k - 2]
        assert layers[k - 1] | wg.cpre_within(game.prime(frontier), within, stats) == layers[k + 1], k
        checked += 1
    return checked


def test_chain_frontier_step():
    game, wg, _, layers = world_layers(chain())
    assert frontier_steps_hold(game, wg, layers) == 1


@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(world_specs())
def test_layers_are_the_frontier_form(spec):
    game, wg, fix, layers = world_layers(spec)
    if not fix.complete or not layers or any(f != game.mgr.true for f in game.fairness):
        return                              # the mirrored attractor runs without fairness only
    frontier_steps_hold(game, wg, layers)
