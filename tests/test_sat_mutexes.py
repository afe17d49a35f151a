"""The sat backend with the mutex groups of invariant synthesis as at-most-one clauses: the same
shortest plans as without them, on STRIPS tasks and on random ADLnE problems."""

from __future__ import annotations

import pytest

from adlne import semantics as S
from adlne.pddl import load_pddl
from planners.backends.sat import SATBackend
from planners.base import Status, solve
from tests.helpers import SHARED, requires_shared
from tests.test_sat import bfs_length, random_models

STRIPS = SHARED / "benchmarks" / "external" / "strips"
SAT = SATBackend()


@requires_shared
@pytest.mark.parametrize("domain, task, length", [("gripper", "task01", 11), ("blocks", "task02", 10),
                                                  ("logistics", "task01", 20), ("miconic", "task03", 10)])
def test_same_shortest_plans_with_and_without_mutexes(domain, task, length):
    model = load_pddl(STRIPS / domain / "domain.pddl", STRIPS / domain / f"{task}.pddl")
    on = solve(SAT, model, {}, deadline=120)
    off = solve(SAT, model, {"mutexes": "false"}, deadline=120)
    assert (on.status, on.length) == (off.status, off.length) == (Status.PLAN, length)
    assert on.details["mutex_groups"] > 0 and off.details["mutex_groups"] == 0
    assert S.validate_plan(model, on.plan).ok
    par = solve(SAT, model, {"steps": "parallel"}, deadline=120)
    assert par.status is Status.PLAN and S.validate_plan(model, par.plan).ok


def test_random_problems_keep_their_lengths_without_mutexes():
    for seed, model in random_models("classical", 8):
        expected = bfs_length(model)
        r = solve(SAT, model, {"mutexes": "false"}, deadline=60)
        assert r.length == expected, seed
