"""The generated gripper tasks of the classical scale benchmarks: their optimum as the formula says."""

from __future__ import annotations

import pytest

from adlne.pddl import load_pddl, load_pddl_text
from planners.base import Status, solve
from planners.registry import get
from planners.testing.pddl_families import GRIPPER_DOMAIN, gripper_optimum, gripper_problem, write_gripper


@pytest.mark.parametrize("balls", [1, 2, 3, 4, 5])
def test_gripper_optimum_is_the_shortest_plan(balls):
    model = load_pddl_text(GRIPPER_DOMAIN, gripper_problem(balls))
    result = solve(get("goap"), model)
    assert result.status is Status.PLAN
    assert result.length == gripper_optimum(balls)


def test_write_gripper_writes_a_task_that_loads(tmp_path):
    domain, problem = write_gripper(tmp_path, 3)
    assert (domain.name, problem.name) == ("gripper-domain.pddl", "gripper3.pddl")
    model = load_pddl(domain, problem)
    assert len([a for a in model.actions if a.name.startswith("pick")]) == 3 * 2 * 2
