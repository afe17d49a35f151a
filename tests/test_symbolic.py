"""The ``symbolic`` backend: cheapest plans by BDD search, against h* of random tasks, goap's
optimal costs, the STRIPS optima, in every direction; refusals, no plan and the deadline."""

from __future__ import annotations

import pytest

from adlne import semantics as S
from adlne.errors import TimeLimitExceeded
from adlne.grounding import apply, finite_domain
from adlne.grounding.task import CondEffect, GroundOperator, GroundTask
from adlne.limits import Deadline
from adlne.load import load_file, load_text
from adlne.pddl import load_pddl
from planners.backends.goap import GOAPBackend
from planners.backends.goap.bitset import BitTask
from planners.backends.symbolic import SymbolicBackend
from planners.backends.symbolic.encoding import SymbolicTask
from planners.backends.symbolic.search import DIRECTIONS, SymbolicSearch
from planners.base import Status, solve
from planners.bdd.manager import Manager
from tests.helpers import EXAMPLES, SHARED, requires_shared
from tests.test_goap import perfect, random_task

STRIPS = SHARED / "benchmarks" / "external" / "strips"
SYM = SymbolicBackend()


def search(task: GroundTask, direction: str = "bidirectional", deadline: Deadline | None = None):
    st = SymbolicTask(finite_domain(task), Manager("cudd"))
    return st, SymbolicSearch(st, direction, deadline).run()


def replay_cost(task: GroundTask, fd, ops) -> int | None:
    """The cost of the plan on the grounded task, None if it fails or misses the goal."""
    by_name = {op.name: op for op in task.operators}
    s, cost = task.initial, 0
    for i in ops:
        op = by_name[fd.operators[i].name]
        if not (op.pre_pos <= s and not op.pre_neg & s):
            return None
        s, cost = apply(op, s), cost + op.cost
    return cost if task.goal_pos <= s and not task.goal_neg & s else None


@pytest.mark.parametrize("direction", DIRECTIONS)
def test_random_tasks_get_their_cheapest_plan(direction):
    solved = unsolvable = 0
    for seed in range(60):
        task = random_task(seed, n_atoms=7, n_ops=14)   # costs 0, 1, 2 and 5
        best = perfect(BitTask.of(task))[BitTask.of(task).initial]
        st, out = search(task, direction)
        if best == float("inf"):
            assert out.status == "no_plan", seed
            unsolvable += 1
            continue
        assert (out.status, out.cost) == ("plan", best), seed
        assert replay_cost(task, st.fd, out.ops) == best, seed
        solved += 1
    assert solved > 30 and unsolvable > 3


@requires_shared
@pytest.mark.parametrize("domain, task, optimum", [("gripper", "task03", 23), ("blocks", "task04", 12),
                                                   ("logistics", "task01", 20), ("miconic", "task04", 14),
                                                   ("zenotravel", "task02", 6), ("elevators", "task02", 9)])
def test_strips_optima_and_goap_agree(domain, task, optimum):
    model = load_pddl(STRIPS / domain / "domain.pddl", STRIPS / domain / f"{task}.pddl")
    r = solve(SYM, model, {}, deadline=120)
    assert (r.status, r.cost, r.optimal) == (Status.PLAN, optimum, "cost")
    assert solve(GOAPBackend(), model, {}, deadline=120).cost == optimum
    assert S.validate_plan(model, r.plan).ok
    assert r.details["forward_layers"] > 0 and r.details["backward_layers"] > 0


def test_vault_plan_and_costs():
    model = load_file(EXAMPLES / "vault.adl")
    r = solve(SYM, model, {}, deadline=60)
    assert (r.status, r.length) == (Status.PLAN, 13)
    assert S.validate_plan(model, r.plan).ok
    for direction in ("forward", "backward"):
        assert solve(SYM, model, {"direction": direction}, deadline=60).length == 13


def test_costs_are_minimised():
    text = (EXAMPLES / "vault.adl").read_text(encoding="utf-8")
    goap = solve(GOAPBackend(), load_text(text.replace("const N = 5", "const N = 3"), "<v>"), {}, deadline=60)
    sym = solve(SYM, load_text(text.replace("const N = 5", "const N = 3"), "<v>"), {}, deadline=60)
    assert sym.cost == goap.cost == 9


def test_conditional_effects_are_refused_with_the_operator():
    op = GroundOperator("flip", "flip", frozenset(), frozenset(), frozenset(), frozenset(),
                        effects=(CondEffect(frozenset({0}), frozenset(), frozenset({1})),))
    task = GroundTask(("a", "b"), (op,), frozenset({0}), frozenset({1}))
    with pytest.raises(Exception, match="operator flip has a conditional effect"):
        search(task)


def test_the_deadline_is_kept():
    with pytest.raises(TimeLimitExceeded):
        search(random_task(3, n_atoms=7, n_ops=14), deadline=Deadline(0.0))
