"""The sat encoding without the clauses the groups imply (option ``implied``): the same plans of
every length as the full encoding, and clauses per step linear in the size of a group."""

from __future__ import annotations

import pytest

from adlne import semantics as S
from adlne.grounding import ground, mutex_groups
from adlne.pddl import load_pddl
from planners.backends.sat import SATBackend
from planners.backends.sat.encode import Encoding
from planners.base import Status, solve
from planners.testing import families as F
from tests.helpers import SHARED, requires_shared
from tests.test_sat import bfs_length, random_models

SAT = SATBackend()
STRIPS = SHARED / "benchmarks" / "external" / "strips"


def all_plans(task, mutexes, implied: bool, horizon: int, parallel: bool = False, limit: int = 400):
    """Every plan of exactly ``horizon`` steps (operator indices per step), by blocking clauses."""
    enc = Encoding(task, "cadical195", parallel, "ladder", None, False, mutexes, implied=implied)
    try:
        while enc.horizon < horizon:
            enc.extend()
        goal = enc.goal_literal(horizon)
        plans = set()
        while len(plans) < limit and enc.solver.solve(assumptions=[goal]):
            model = set(x for x in enc.solver.get_model() if x > 0)
            plans.add(tuple(tuple(sorted(j for j, v in ops.items() if v in model)) for ops in enc.op_vars))
            enc.solver.add_clause([-v if v in model else v for ops in enc.op_vars for v in ops.values()])
        return plans
    finally:
        enc.close()


def cases(profile: str):
    """Random problems of ``profile``; with ``vault``, small vaults (a group of N + 1 atoms)."""
    if profile == "vault":
        return [(n, F.vault(n).load()) for n in (2, 3)]
    return random_models(profile, 12)


@pytest.mark.parametrize("profile", ["deterministic", "classical", "vault"])
def test_the_same_plans_of_every_length_with_and_without_the_implied_clauses(profile):
    compared = 0
    for seed, model in cases(profile):
        task = ground(model, costs=False, relevance=True)
        mutexes = mutex_groups(task)
        expected = bfs_length(model)
        for horizon in range(0, (expected or 3) + 2):
            full = all_plans(task, mutexes, False, horizon)
            assert all_plans(task, mutexes, True, horizon) == full, (seed, horizon)
            compared += bool(full)
            if not task.has_conditional_effects:
                assert (all_plans(task, mutexes, True, horizon, parallel=True)
                        == all_plans(task, mutexes, False, horizon, parallel=True)), (seed, horizon)
    assert compared >= 2


def test_random_problems_keep_their_shortest_lengths():
    for seed, model in random_models("classical", 10):
        expected = bfs_length(model)
        for options in ({}, {"implied": "false"}, {"steps": "parallel"}):
            r = solve(SAT, model, options, deadline=60)
            if expected is None:
                assert r.status is Status.NO_PLAN, (seed, options)
            else:
                assert r.status is Status.PLAN and S.validate_plan(model, r.plan).ok, (seed, options)
                if "steps" not in options:
                    assert r.length == expected, (seed, options)


@requires_shared
@pytest.mark.parametrize("domain, task", [("gripper", "task01"), ("blocks", "task02"),
                                          ("logistics", "task01"), ("miconic", "task02")])
def test_strips_tasks_have_the_same_plans_at_their_shortest_length(domain, task):
    model = load_pddl(STRIPS / domain / "domain.pddl", STRIPS / domain / f"{task}.pddl")
    on, off = solve(SAT, model, {}, deadline=120), solve(SAT, model, {"implied": "false"}, deadline=120)
    assert on.status is off.status is Status.PLAN and on.length == off.length
    assert S.validate_plan(model, on.plan).ok and S.validate_plan(model, off.plan).ok
    task = ground(model, costs=False, relevance=True)
    assert steps_size(task, True) < steps_size(task, False)


def steps_size(task, implied: bool, steps: int = 4) -> int:
    """The clauses of the first ``steps`` steps (before any solving: no learned clause counted)."""
    enc = Encoding(task, "cadical195", False, "ladder", None, False, mutex_groups(task), implied=implied)
    try:
        for _ in range(steps):
            enc.extend()
        return enc.size()[1]
    finally:
        enc.close()


def step_clauses(n: int, implied: bool) -> int:
    """Clauses of one late step (all operators reachable) of the vault with ``n`` cabinets."""
    task = ground(F.vault(n).load(), costs=False, relevance=True)
    enc = Encoding(task, "cadical195", False, "ladder", None, False, mutex_groups(task), implied=implied)
    try:
        for _ in range(4):
            enc.extend()
        before = enc.size()[1]
        enc.extend()
        return enc.size()[1] - before
    finally:
        enc.close()


def test_clauses_per_step_grow_linearly_in_the_cabinets():
    small, large = step_clauses(20, True), step_clauses(80, True)
    assert large < 4.2 * small   # linear: 4 times the cabinets, about 4 times the clauses
    full_small, full_large = step_clauses(20, False), step_clauses(80, False)
    assert full_large > 8 * full_small   # the full encoding: a delete clause per (moveTo, cabinet)
    assert large * 4 < full_large


def test_the_vault_with_100_cabinets_is_solved_at_its_optimum():
    r = solve(SAT, F.vault(100).load(), {}, deadline=120)
    assert r.status is Status.PLAN and r.length == 203 and r.optimal == "length"
    assert r.details["clauses"] < 1_000_000


def recorded_clauses(task, shifted: bool, steps: int, landmarks=None) -> tuple[list[list[int]], bool]:
    """Every clause the encoding hands the solver over ``steps`` steps, with the goal literals of
    the second half between them, and whether a template was used (``shifted`` False: every
    step built clause by clause)."""
    enc = Encoding(task, "cadical195", False, "ladder", landmarks, False, mutex_groups(task))
    seen: list[list[int]] = []
    add = enc.solver.append_formula
    enc.solver.append_formula = lambda clauses, **kw: (seen.extend(map(list, clauses)), add(clauses))
    if not shifted:
        enc._shiftable = lambda: False
    try:
        for _ in range(steps):
            enc.extend()
            if enc.horizon >= steps // 2:   # as the horizon loop: goal literals between the steps
                enc.goal_literal(enc.horizon)
        return seen, enc.template is not None
    finally:
        enc.close()


@pytest.mark.parametrize("problem", [F.vault(12), F.vault(3)], ids=["vault 12", "vault 3"])
def test_shifted_steps_are_the_clauses_built_step_by_step(problem):
    from planners.backends.sat.landmarks import find_landmarks
    task = ground(problem.load(), costs=False, relevance=True)
    for landmarks in (None, find_landmarks(task)):
        shifted, used = recorded_clauses(task, True, 30, landmarks)
        built, unused = recorded_clauses(task, False, 30, landmarks)
        assert used and not unused
        assert shifted == built


@requires_shared
def test_shifted_steps_of_a_strips_task():
    from planners.backends.sat.landmarks import find_landmarks
    model = load_pddl(STRIPS / "gripper" / "domain.pddl", STRIPS / "gripper" / "task01.pddl")
    task = ground(model, costs=False, relevance=True)
    shifted, used = recorded_clauses(task, True, 20, find_landmarks(task))
    assert used and shifted == recorded_clauses(task, False, 20, find_landmarks(task))[0]


@requires_shared
@pytest.mark.parametrize("domain", ["blocks", "gripper", "logistics", "miconic", "elevators"])
def test_no_lmcut_order_passes_a_relaxed_plan(domain):
    from planners.backends.sat.landmarks import best_lmcut_landmarks, relaxed_plan_length
    for name in ("task01", "task02"):
        model = load_pddl(STRIPS / domain / "domain.pddl", STRIPS / domain / f"{name}.pddl")
        task = ground(model, costs=False, relevance=True)
        ceiling = relaxed_plan_length(task)
        cuts = best_lmcut_landmarks(task, orders=16)
        assert cuts is not None and 0 < len(cuts) <= ceiling, (domain, name)
        assert best_lmcut_landmarks(task, beat=ceiling) is None


def test_the_vault_runs_no_lmcut_below_its_back_chained_bound():
    from planners.backends.sat.landmarks import best_lmcut_landmarks, find_landmarks, relaxed_plan_length
    task = ground(F.vault(10).load(), costs=False, relevance=True)
    assert (find_landmarks(task).bound, relaxed_plan_length(task)) == (23, 21)
    assert best_lmcut_landmarks(task, beat=23) is None
    r = solve(SAT, F.vault(10).load(), {}, deadline=60)
    assert r.details["lower_bound"] == {"value": 23, "source": "23 disjoint action landmarks"}
