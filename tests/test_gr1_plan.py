"""The gr1 plan's extraction (issue 17, the vault as a command): the fast paths give what the plain ones give."""

from __future__ import annotations

from pathlib import Path

import pytest

from adlne.limits import Deadline
from adlne.translate_gr1 import to_gr1
from planners.backends.gr1.backend import GR1Backend, plan_of, synthesize_spec
from planners.base import parse_options
from planners.inputs import load_problem

VAULT = Path(__file__).resolve().parents[1] / "examples" / "vault.adl"


def _synthesis(n: int):
    model = load_problem((str(VAULT),), {"N": n}).model
    return model, synthesize_spec(to_gr1(model), parse_options(GR1Backend(), {}), Deadline(None)).strategy


@pytest.mark.parametrize("n", [3, 12])
def test_moves_by_round_are_the_cut_of_the_whole_strategy(n: int) -> None:
    model, strategy = _synthesis(n)
    mgr, enc = strategy.game.mgr, strategy.game.enc
    plan, why = plan_of(strategy, model)
    assert plan is not None and why == "" and strategy.fixpoint.moves.rounds is not None
    ctl = strategy.controller()
    run = strategy.forced_run(lambda state: False, max_steps=len(plan))
    ctl.step(run.states[0])
    for state in run.states[1:]:
        x = enc.cube({v.name: int(state[v.name]) for v in enc.inputs})
        here = dict(ctl.assignment, **{enc.prime_pairs[b]: val for b, val in x.items()})
        assert strategy.choice_at(0, here) == mgr.cofactor(strategy.moves[0], here) != mgr.false
        ctl.step(state)


def test_the_plan_without_rounds_is_the_same() -> None:
    model, strategy = _synthesis(12)
    fast = plan_of(strategy, model)
    strategy.fixpoint.moves.rounds = None          # the plain cut of the whole relation
    assert plan_of(strategy, model) == fast and len(fast[0]) > 12
