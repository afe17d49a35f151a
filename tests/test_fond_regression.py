"""The dives' two PRP/FF devices: weak plans regressed to partial states, and enforced hill-climbing.

``regression``'s conditions are checked against their meaning (from every state that satisfies
the condition of a node, replaying the route's operators and outcomes reaches the goal); the
search with each device on or off must agree with the explicit reference of
``test_fond_engine`` on random dual FOND tasks; and on blocksworld-new of the FOND suite (which
needed both) the policies found pass the independent judge.
"""

from __future__ import annotations

import random
import tempfile
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings

from adlne.limits import Deadline
from adlne.pddl import load_pddl
from planners.backends.gr1.fond.compiled import Compiled
from planners.backends.gr1.fond.explicit import ExplicitSearch, Solution
from planners.backends.gr1.fond.regression import GOAL_STEP
from planners.base import Status, solve
from planners.policy_check import check_policy, read_policy_file
from planners.registry import get
from tests.helpers import SHARED, requires_shared
from tests.test_fond_engine import _fond, dual_reference, dual_tasks


def _replays_to_goal(c: Compiled, regression, cond, state: int) -> bool:
    """Apply the route of ``cond`` from ``state``: every precondition holds on the way and it ends in a goal."""
    while True:
        if not any(state & p == p and not state & q for p, q in c.clauses[cond.operator]):
            return False
        state = c.outcomes[cond.operator][cond.outcome].apply(state)
        if cond.next == GOAL_STEP:
            return c.is_goal(state)
        cond = regression.by_node[cond.next]


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(dual_tasks())
def test_each_device_on_or_off_agrees_with_the_reference(task):
    expected = dual_reference(task)
    compiled = Compiled(_fond(task))
    for climb in (False, True):
        for regress in (False, True):
            found = ExplicitSearch(compiled, Deadline(30), lazy=False, hill_climb=climb, regress=regress).run()
            assert isinstance(found, Solution) == expected, (task, climb, regress)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(dual_tasks())
def test_a_regressed_condition_closes_every_state_that_satisfies_it(task):
    c = Compiled(_fond(task))
    search = ExplicitSearch(c, Deadline(30), lazy=False)
    search.run()
    regression = search.regression
    rng = random.Random(0)
    for node, cond in regression.by_node.items():
        raw = search.g.raw[node]
        assert raw & cond.pos == cond.pos and not raw & cond.neg, "a node satisfies its own condition"
        free = c.full & ~(cond.pos | cond.neg)
        for _ in range(8):
            state = cond.pos | (rng.getrandbits(c.n) & free)
            assert regression.match(state) is not None
            assert _replays_to_goal(c, regression, cond, state), (task, node, bin(state))


def test_match_returns_the_lowest_ranked_condition_a_state_satisfies():
    task = (3, (((), (((0, True),),)), (((0, True),), (((1, True),),)), (((1, True),), (((2, True),),))),
            frozenset(), ((2, True),), [False, False, False])
    c = Compiled(_fond(task))
    search = ExplicitSearch(c, Deadline(30), lazy=False)
    assert isinstance(search.run(), Solution)
    conds = search.regression.order
    assert [(bin(x.pos), x.operator) for x in conds] == [("0b10", 2), ("0b1", 1), ("0b0", 0)]
    assert search.regression.match(0b011).operator == 2     # a1's condition holds too: the shorter route wins
    assert search.regression.match(0b001).operator == 1
    assert search.regression.match(0b100).operator == 0     # only the empty condition of a0


BW = SHARED / "benchmarks/external/fond-suite/blocksworld-new"


def _solve_checked(problem: str, seconds: float) -> dict:
    model = load_pddl(BW / "domain.pddl", BW / problem)
    with tempfile.TemporaryDirectory() as tmp:
        pol = str(Path(tmp) / "policy.txt")
        r = solve(get("gr1"), model, {"policy": pol}, deadline=seconds)
        assert r.status is Status.REALIZABLE, r.details
        rules, kind = read_policy_file(pol, model)
        verdict = check_policy(model, rules, kind)
        assert verdict.valid, verdict.reason
    return r.details


@requires_shared
def test_blocksworld_new_p12_is_solved_by_the_heuristic_phase_with_a_valid_policy():
    details = _solve_checked("p12.pddl", 60)
    assert details["phase"] == "heuristic"
    assert details["search"]["replayed"] > 0


@pytest.mark.slow
@requires_shared
@pytest.mark.parametrize("problem", ["p20.pddl", "p27.pddl"])
def test_blocksworld_new_lost_before_hill_climbing_and_regression(problem):
    details = _solve_checked(problem, 120)
    assert details["phase"] == "heuristic"
