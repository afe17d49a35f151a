"""The sat backend's ∃-step satisficing mode, action elimination and the ordering constraints
(commuting operators in index order): valid plans, the same shortest lengths, exact refusals."""

from __future__ import annotations

import pytest

from adlne import semantics as S
from adlne.errors import OptionError
from adlne.grounding import apply, ground
from adlne.grounding.state import applicable
from adlne.load import load_text
from adlne.pddl import load_pddl
from planners.backends.sat import SATBackend
from planners.backends.sat.eliminate import eliminate_actions
from planners.base import Status, solve
from tests.helpers import SHARED, requires_shared
from tests.test_sat import SWITCHES, bfs_length, random_models

STRIPS = SHARED / "benchmarks" / "external" / "strips"
IPC = SHARED / "benchmarks" / "external" / "ipc-costs"
SAT = SATBackend()

DETOUR = """
domain detour
var x: 0..3
var lamp: bool
Init({x = 0, !lamp})
Action(right, SYS, PRECOND: {x < 3} EFFECT: {x = x + 1})
Action(left, SYS, PRECOND: {x > 0} EFFECT: {x = x - 1})
Action(on, SYS, PRECOND: {!lamp} EFFECT: {lamp})
Action(off, SYS, PRECOND: {lamp} EFFECT: {!lamp})
Goal({x = 2})
"""


def _pddl(domain, task):
    return load_pddl(STRIPS / domain / "domain.pddl", STRIPS / domain / f"{task}.pddl")


def test_exists_plans_on_random_problems():
    for seed, model in random_models("deterministic", 10):
        r = solve(SAT, model, {"steps": "exists"}, deadline=60)
        expected = bfs_length(model)
        if expected is None:
            assert r.status in (Status.NO_PLAN, Status.UNKNOWN), seed
        else:
            assert r.status is Status.PLAN and S.validate_plan(model, r.plan).ok, seed
            assert r.length >= expected and r.optimal is None


def test_exists_proves_small_tasks_unsolvable():
    from tests.test_sat import COUNTED, EXCLUSIVE
    for text in (EXCLUSIVE, COUNTED):
        r = solve(SAT, load_text(text, "<unsolvable>"), {"steps": "exists"}, deadline=60)
        assert r.status is Status.NO_PLAN and "∃-step, steps may be empty" in r.details["proof"]


def test_exists_groups_actions_and_claims_no_optimality():
    model = load_text(SWITCHES, "<switches>")
    r = solve(SAT, model, {"steps": "exists"})
    assert r.status is Status.PLAN and r.length == 3 and S.validate_plan(model, r.plan).ok
    assert r.details["optimal"].startswith("none: fewest ∃-step parallel steps")
    assert sum(map(len, r.details["parallel_steps"])) == r.length + r.details["eliminated_actions"]


@requires_shared
@pytest.mark.parametrize("domain, task, optimum", [("logistics", "task04", 27), ("gripper", "task05", 35),
                                                   ("elevators", "task05", 21)])
def test_exists_plans_tasks_the_optimal_mode_cannot(domain, task, optimum):
    model = _pddl(domain, task)
    r = solve(SAT, model, {"steps": "exists"}, deadline=60)
    assert r.status is Status.PLAN and S.validate_plan(model, r.plan).ok
    assert r.length >= optimum and r.details["horizon"] < optimum


def test_exists_refusals():
    model = load_text(SWITCHES, "<switches>")
    with pytest.raises(OptionError, match="steps=exists needs encoding=sat"):
        SAT._solve(model, {**{k: o.default for k, o in SAT.options.items()},
                           "steps": "exists", "encoding": "smt"}, None)


@requires_shared
def test_exists_refuses_conditional_effects():
    folder = IPC / "miconic-simpleadl"
    model = load_pddl(folder / "domain.pddl", folder / "s1-0.pddl")
    r = solve(SAT, model, {"steps": "exists"}, deadline=60)
    assert r.status is Status.UNSUPPORTED
    assert "steps=exists: conditional effects" in r.details["reason"]
    assert "∃-step encoding; use steps=sequential" in r.details["reason"]


def test_action_elimination_drops_detours():
    model = load_text(DETOUR, "<detour>")
    task = ground(model, "first", costs=False, relevance=False)
    plan, state = [], task.initial
    for name in ("on", "right", "right", "right", "left", "off"):
        j = next(j for j, op in enumerate(task.operators) if op.action == name and applicable(op, state))
        plan.append(j)
        state = apply(op=task.operators[j], atoms=state)
    kept = eliminate_actions(task, plan)
    assert [task.operators[j].action for j in kept] == ["right", "right"]
    assert eliminate_actions(task, kept) == kept


@pytest.mark.parametrize("order", ["lex", "adjacent"])
def test_ordering_keeps_shortest_lengths_on_random_problems(order):
    for seed, model in random_models("deterministic", 12):
        r = solve(SAT, model, {"order": order}, deadline=60)
        expected = bfs_length(model)
        assert r.length == expected, seed
        if expected is not None:
            assert S.validate_plan(model, r.plan).ok
        else:
            assert r.status is Status.NO_PLAN


@requires_shared
@pytest.mark.parametrize("order", ["lex", "adjacent"])
@pytest.mark.parametrize("domain, task, length", [("gripper", "task01", 11), ("blocks", "task02", 10),
                                                  ("logistics", "task01", 20), ("zenotravel", "task03", 6)])
def test_ordering_keeps_shortest_lengths_on_strips(order, domain, task, length):
    model = _pddl(domain, task)
    r = solve(SAT, model, {"order": order}, deadline=120)
    assert (r.status, r.length) == (Status.PLAN, length)
    assert S.validate_plan(model, r.plan).ok


def test_unknown_order_is_refused():
    with pytest.raises(OptionError):
        solve(SAT, load_text(SWITCHES, "<switches>"), {"order": "random"})
