"""The world form's forced run read off the strategy's steps (planners/backends/gr1/world_run.py).

Every run the steps give must be the controller's run, state for state and with the same
reason where it stops: on the vault (one initial state, a plan of 2N + 3 actions) and on random
deterministic games with one initial world (runs that stop at a cycle, at a stuck environment
or at the step limit). The steps must really be used on the vault, and leave a step they do not
decide (a state they never reached) to the controller.
"""

from __future__ import annotations

from dataclasses import replace

import pytest
from hypothesis import HealthCheck, given, settings

from adlne.expr import And, Cmp, Const, Var, holds
from adlne.gr1spec import Part
from adlne.load import load_file
from adlne.translate_gr1 import to_gr1
from planners.backends.gr1 import world_run
from planners.backends.gr1.backend import OPTIONS, plan_of, synthesize_spec
from tests.helpers import EXAMPLES
from tests.test_gr1_world import world_specs

OPTS = {k: o.default for k, o in OPTIONS.items()}


def runs(strategy, stop_after, max_steps=100_000):
    """The forced run with the steps (and how many steps they decided) and without them."""
    used = []
    step = world_run.step_by_steps

    def counted(s, ctl):
        got = step(s, ctl)
        used.append(got is not None)
        return got

    out = []
    for fast in (True, False):
        with pytest.MonkeyPatch.context() as mp:
            mp.setattr(world_run, "step_by_steps", counted)
            if not fast:
                mp.setattr(world_run, "applies", lambda s: False)
            out.append(strategy.forced_run(stop_after(), max_steps))
    return out[0], out[1], used


def goal_of(model):
    def make():
        pending = [g.formula for g in model.goals]

        def stop(state):
            pending[:] = [g for g in pending if not holds(g, state)]
            return not pending
        return stop
    return make


@pytest.mark.parametrize("n", [3, 5, 8, 20])
def test_vault_run_by_steps_is_the_controller_s(n):
    model = load_file(EXAMPLES / "vault.adl", {"N": n})
    syn = synthesize_spec(to_gr1(model), OPTS)
    assert syn.details["world_form"] == "used"
    fast, slow, used = runs(syn.strategy, goal_of(model))
    assert fast.forced and slow.forced
    assert fast.states == slow.states and fast.reason == slow.reason == ""
    assert len(fast.states) == 2 * n + 4           # 2N + 3 actions, then the goal state
    assert used and all(used)                        # every step read off the steps
    plan, why = plan_of(syn.strategy, model)
    assert why == "" and len(plan) == 2 * n + 3


def test_unreached_state_is_left_to_the_controller():
    model = load_file(EXAMPLES / "vault.adl", {"N": 3})
    strategy = synthesize_spec(to_gr1(model), OPTS).strategy
    ctl = strategy.controller()
    x = {v.name: 0 for v in strategy.game.enc.inputs}    # nothing docked nor surveyed: never reached
    x["battery_low"] = 1
    ctl.step(x)                                            # a winning state the strategy never reaches
    assert world_run.step_by_steps(strategy, ctl) is None


@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(world_specs())
def test_random_world_runs_by_steps_are_the_controller_s(spec):
    pinned = Part(And(tuple(Cmp("=", Var(v.name), Const(v.lo)) for v in spec.inputs)))
    spec = replace(spec, env_init=(pinned,))              # one initial world: the run is forced
    syn = synthesize_spec(spec, OPTS)
    assert syn.details["world_form"] == "used"
    if not syn.strategy.realizable:
        return
    fast, slow, _ = runs(syn.strategy, lambda: (lambda state: False), max_steps=12)
    assert fast.states == slow.states
    assert fast.reason == slow.reason


def test_full_form_runs_by_the_controller_alone():
    model = load_file(EXAMPLES / "vault.adl", {"N": 3})
    syn = synthesize_spec(to_gr1(model), dict(OPTS, world=False))
    assert syn.details.get("world_form") is None and not world_run.applies(syn.strategy)
    fast, slow, used = runs(syn.strategy, goal_of(model))
    assert fast.states == slow.states and len(fast.states) == 2 * 3 + 4 and used == []
