"""Mutex groups (``adlne.grounding.invariants``) and the finite-domain view (``fdr``).

The groups of gripper, blocks and logistics are checked by hand against the domains; on small
tasks every reachable state is enumerated to check that no group ever has two true atoms, that
exactly-one groups always have one, and that the finite-domain view applies every operator as
the atom view does.
"""

from __future__ import annotations

from collections import deque

import pytest

from adlne.errors import TimeLimitExceeded
from adlne.grounding import applicable, apply, ground
from adlne.grounding.fdr import FDTask, finite_domain
from adlne.grounding.invariants import exactly_one, is_mutex_group, mutex_groups
from adlne.grounding.task import CondEffect, GroundOperator, GroundTask
from adlne.limits import Deadline
from adlne.load import load_file, load_text
from adlne.pddl import load_pddl
from planners.testing.random_adl import random_problem_text
from tests.helpers import EXAMPLES, SHARED, requires_shared

STRIPS = SHARED / "benchmarks" / "external" / "strips"


def strips(domain: str, task: str = "task01") -> GroundTask:
    return ground(load_pddl(STRIPS / domain / "domain.pddl", STRIPS / domain / f"{task}.pddl"), relevance=True)


def named(task: GroundTask, groups) -> set[frozenset[str]]:
    return {frozenset(task.atoms[a] for a in g) for g in groups}


def reachable(task: GroundTask, limit: int = 5000) -> list[frozenset[int]]:
    """The reachable states, breadth first (all of them: the test fails if there are more)."""
    seen = {task.initial}
    queue = deque([task.initial])
    while queue:
        s = queue.popleft()
        for op in task.operators:
            if applicable(op, s):
                t = apply(op, s)
                if t not in seen:
                    seen.add(t)
                    queue.append(t)
        assert len(seen) <= limit, "too many states for an exhaustive check"
    return list(seen)


def check_exhaustively(task: GroundTask) -> int:
    """Every group holds in every reachable state and the finite-domain view agrees; the states."""
    groups = mutex_groups(task)
    exact = [exactly_one(task, g) for g in groups]
    fd = finite_domain(task, groups)
    fd_ops = {op.name: op for op in fd.operators}
    states = reachable(task)
    for s in states:
        for g, e in zip(groups, exact):
            assert len(s & g) <= 1, sorted(task.atoms[a] for a in s & g)
            assert not e or len(s & g) == 1, sorted(task.atoms[a] for a in g)
        values = fd.values_of(s)
        assert fd.atoms_of(values) == s
        assert all(0 <= x < v.size for x, v in zip(values, fd.variables))
        assert fd.is_goal(values) == (task.goal_pos <= s and not task.goal_neg & s)
        for op in task.operators:
            fo = fd_ops.get(op.name)
            assert applicable(op, s) == (fo is not None and fd.applicable(fo, values)), op.name
            if applicable(op, s):
                assert fd.atoms_of(fd.apply(fo, values)) == apply(op, s), op.name
    return len(states)


# --- hand-checked groups -------------------------------------------------------------------------

@requires_shared
def test_gripper_groups():
    task = strips("gripper")
    balls = [f"ball{k}" for k in range(1, 5)]
    expected = {frozenset({"at_robby_rooma", "at_robby_roomb"})}
    for g in ("left", "right"):     # a gripper holds one ball or is free
        expected.add(frozenset({f"carry_{b}_{g}" for b in balls} | {f"free_{g}"}))
    for b in balls:                 # a ball is in one room or in one gripper
        expected.add(frozenset({f"at_{b}_rooma", f"at_{b}_roomb", f"carry_{b}_left", f"carry_{b}_right"}))
    groups = mutex_groups(task)
    assert named(task, groups) == expected
    assert all(exactly_one(task, g) for g in groups)
    fd = finite_domain(task, groups)
    # the grippers' groups (5 atoms) first; each ball keeps its two rooms and "carried" (none)
    assert sorted((v.size, v.none) for v in fd.variables) == [(2, False)] + [(3, True)] * 4 + [(5, False)] * 2


@requires_shared
def test_blocks_groups():
    task = strips("blocks")
    blocks = "abcd"
    expected = {frozenset({"handempty"} | {f"holding_{x}" for x in blocks})}
    for x in blocks:
        # what is on x: nothing (clear), a block, or x is in the hand
        expected.add(frozenset({f"clear_{x}", f"holding_{x}"} | {f"on_{y}_{x}" for y in blocks}))
        # where x is: on a block, on the table, or in the hand
        expected.add(frozenset({f"ontable_{x}", f"holding_{x}"} | {f"on_{x}_{y}" for y in blocks}))
    assert named(task, mutex_groups(task)) == expected
    fd = finite_domain(task)
    assert len(fd.variables) == 9             # as Fast Downward's translator: 9 variables
    assert all(fd.fact_of[a][0] >= 0 for a in range(len(task.atoms)))


@requires_shared
def test_logistics_groups():
    task = strips("logistics")
    names = set(task.atoms)
    packages = sorted({a.split("_")[1] for a in names if a.startswith("in_")})
    vehicles = sorted({a.split("_")[2] for a in names if a.startswith("in_")})
    places = sorted({a.split("_")[2] for a in names if a.startswith("at_") and a.split("_")[1] in packages})
    expected = set()
    for p in packages:              # a package is at one place or in one vehicle
        expected.add(frozenset({f"at_{p}_{x}" for x in places} | {f"in_{p}_{v}" for v in vehicles}))
    for v in vehicles:              # a vehicle is at one place (of its city, for a truck)
        expected.add(frozenset(a for a in names if a.startswith(f"at_{v}_")))
    assert named(task, mutex_groups(task)) == expected
    assert len(finite_domain(task).variables) == 7


@requires_shared
def test_a_non_invariant_is_refused():
    task = strips("gripper")
    index = {a: k for k, a in enumerate(task.atoms)}
    assert is_mutex_group(task, {index["at_robby_rooma"], index["at_robby_roomb"]})
    # both true initially
    assert not is_mutex_group(task, {index["at_robby_rooma"], index["free_left"]})
    # picking ball1 with the left gripper makes both true
    assert not is_mutex_group(task, {index["carry_ball1_left"], index["at_robby_rooma"]})
    # a ball may be carried while the other gripper is free
    assert not is_mutex_group(task, {index["carry_ball1_left"], index["free_right"]})


# --- exhaustive checks ---------------------------------------------------------------------------

@requires_shared
@pytest.mark.parametrize("domain, name", [("gripper", "task01"), ("gripper", "task02"), ("blocks", "task01"),
                                          ("blocks", "task04"), ("miconic", "task03"),
                                          ("satellite", "task01"), ("zenotravel", "task01")])
def test_groups_hold_in_every_reachable_state(domain, name):
    assert check_exhaustively(strips(domain, name)) > 100


@pytest.mark.parametrize("name", ["vault.adl", "switching.adl", "tgrid.adl"])
def test_examples_groups_hold(name):
    model = load_file(EXAMPLES / name, {"N": 4}) if name == "vault.adl" else load_file(EXAMPLES / name)
    assert check_exhaustively(ground(model)) > 1


def test_random_problems_groups_hold():
    checked = 0
    for seed in range(40):
        model = load_text(random_problem_text(seed, "classical"), f"<random {seed}>")
        if len(model.goals) != 1 or len(model.sys_tags) > 1:
            continue
        task = ground(model)
        check_exhaustively(task)
        # the integer variables' exactly-one groups are found (or a larger group holding them)
        for g in task.groups:
            if len(g) > 1 and reachable_values(task, g) > 1:
                assert any(set(g) <= h for h in mutex_groups(task)), seed
        checked += 1
    assert checked >= 10


def reachable_values(task: GroundTask, group) -> int:
    return len({frozenset(s & set(group)) for s in reachable(task)})


# --- conditional effects, by hand --------------------------------------------------------------

def token_task(second_effect_cond: frozenset[int]) -> GroundTask:
    """Atoms t0, t1, t2 (a token's place) and a switch s; ``move`` takes the token from t0 to t1
    and, by a second conditional effect, to t2 where ``second_effect_cond`` holds."""
    move = GroundOperator("move", "move", frozenset({0}), frozenset(), frozenset(), frozenset({0}),
                          effects=(CondEffect(frozenset(), frozenset({3}), frozenset({1})),
                                   CondEffect(second_effect_cond, frozenset(), frozenset({2}))))
    back = GroundOperator("back", "back", frozenset({1}), frozenset(), frozenset({0}), frozenset({1}))
    flip = GroundOperator("flip", "flip", frozenset(), frozenset({3}), frozenset({3}), frozenset())
    return GroundTask(("t0", "t1", "t2", "s"), (move, back, flip), frozenset({0}), frozenset({2}))


def test_conditional_effects_that_exclude_each_other_keep_the_group():
    task = token_task(frozenset({3}))       # to t1 where not s, to t2 where s
    assert is_mutex_group(task, {0, 1, 2})
    assert named(task, mutex_groups(task)) == {frozenset({"t0", "t1", "t2"})}
    # one of the two effects always fires, but each alone may not: "none" is kept (conservative)
    assert not exactly_one(task, {0, 1, 2})
    assert check_exhaustively(task) == 5   # t2 only with s


def test_conditional_effects_that_may_fire_together_break_the_group():
    task = token_task(frozenset())          # to t2 always, to t1 where not s: both at once
    assert not is_mutex_group(task, {0, 1, 2})
    assert not any({1, 2} <= g for g in mutex_groups(task))
    check_exhaustively(task)


def test_a_group_with_no_true_atom_gets_a_none_value():
    # a light that is off (no atom) or red or green: "none of those" is a value
    on_red = GroundOperator("red", "red", frozenset(), frozenset({0, 1}), frozenset({0}), frozenset())
    to_green = GroundOperator("green", "green", frozenset({0}), frozenset(), frozenset({1}), frozenset({0}))
    off = GroundOperator("off", "off", frozenset({1}), frozenset(), frozenset(), frozenset({1}))
    task = GroundTask(("red", "green"), (on_red, to_green, off), frozenset(), frozenset({1}))
    assert mutex_groups(task) == (frozenset({0, 1}),)
    assert not exactly_one(task, {0, 1})
    fd = finite_domain(task)
    assert [(v.atoms, v.none) for v in fd.variables] == [((0, 1), True)]
    assert fd.initial == (2,) and fd.goal == ((0, 1),)
    assert check_exhaustively(task) == 3


def test_the_synthesis_keeps_the_deadline():
    task = token_task(frozenset({3}))
    with pytest.raises(TimeLimitExceeded):
        mutex_groups(task, Deadline(0.0))
    with pytest.raises(TimeLimitExceeded):
        finite_domain(task, deadline=Deadline(0.0))


def test_values_translate_both_ways():
    task = token_task(frozenset({3}))
    fd: FDTask = finite_domain(task)
    for atoms in ({0}, {1}, {2, 3}, {0, 3}):
        assert fd.atoms_of(fd.values_of(frozenset(atoms))) == atoms


def test_vault_places_are_one_group():
    # moveTo[X] adds at_cabinet[X] and deletes every other place without needing them: the
    # candidate is what it adds with what it deletes (no exchange pair exists)
    task = ground(load_file(EXAMPLES / "vault.adl", {"N": 4}), relevance=True)
    places = frozenset({"at_dockingArea"} | {f"at_cabinet[{k}]" for k in range(1, 5)})
    assert named(task, mutex_groups(task)) == {places}
    fd = finite_domain(task)
    var = next(v for v in fd.variables if len(v.atoms) == 5)
    assert not var.none and exactly_one(task, var.atoms)
    # every effect of the finite-domain operators is unconditional
    assert all(not e.cond and not e.cond_not for op in fd.operators for e in op.effects)


GRIPPER = """(define (domain gripper-strips)
  (:predicates (room ?r) (ball ?b) (gripper ?g) (at-robby ?r) (at ?b ?r) (free ?g) (carry ?o ?g))
  (:action move :parameters (?from ?to) :precondition (and (room ?from) (room ?to) (at-robby ?from))
    :effect (and (at-robby ?to) (not (at-robby ?from))))
  (:action pick :parameters (?obj ?room ?gripper)
    :precondition (and (ball ?obj) (room ?room) (gripper ?gripper) (at ?obj ?room) (at-robby ?room) (free ?gripper))
    :effect (and (carry ?obj ?gripper) (not (at ?obj ?room)) (not (free ?gripper))))
  (:action drop :parameters (?obj ?room ?gripper)
    :precondition (and (ball ?obj) (room ?room) (gripper ?gripper) (carry ?obj ?gripper) (at-robby ?room))
    :effect (and (at ?obj ?room) (free ?gripper) (not (carry ?obj ?gripper)))))
"""


def test_a_group_larger_than_the_seed_budget_is_found(tmp_path):
    # regression: a refinement adds one atom a step, so "free left or carrying one of 140 balls
    # in it" (141 atoms) needs 140 steps, more than SEED_BUDGET's 128 candidates: the group was
    # missed, and every one of the 280 seeds that lead to it spent its whole budget (gripper with
    # 200 balls: 40 s instead of 0.3)
    from adlne.pddl import load_pddl

    n = 140
    balls = " ".join(f"b{i}" for i in range(n))
    init = " ".join(f"(ball b{i}) (at b{i} ra)" for i in range(n))
    goal = " ".join(f"(at b{i} rb)" for i in range(n))
    (tmp_path / "d.pddl").write_text(GRIPPER, encoding="utf-8")
    (tmp_path / "p.pddl").write_text(
        f"(define (problem g) (:domain gripper-strips) (:objects ra rb {balls} left right)"
        f" (:init (room ra) (room rb) {init} (at-robby ra) (free left) (free right) (gripper left) (gripper right))"
        f" (:goal (and {goal})))", encoding="utf-8")
    task = ground(load_pddl(tmp_path / "d.pddl", tmp_path / "p.pddl", Deadline(60)), relevance=True)
    groups = mutex_groups(task, Deadline(60))
    names = [{task.atoms[a] for a in g} for g in groups]
    left = [g for g in names if any("free" in a and "left" in a for a in g)]
    assert len(left) == 1 and len(left[0]) == n + 1
    assert len(groups) == n + 3     # each ball's place, the robot's room, the two grippers


def _grid(width: int) -> str:
    from benchmarks.loading import grid

    return grid(width)


@pytest.mark.parametrize("source", ["grid", "vault", "random"])
def test_refinement_rechecking_only_what_the_new_atom_changes_finds_the_same_groups(monkeypatch, source):
    """``_Prover.check`` from a parent group skips the operators its new atom cannot change; the
    groups (and their order) are those of checking every operator again, on a grid world whose
    one group of W^2 cells is refined atom by atom, on a large vault and on random problems."""
    from adlne.grounding import invariants

    if source == "grid":
        tasks = [ground(load_text(_grid(9), "grid.adl"))]
    elif source == "vault":
        tasks = [ground(load_file(EXAMPLES / "vault.adl", {"N": 30}))]
    else:
        tasks = []
        for seed in range(40):
            try:
                tasks.append(ground(load_text(random_problem_text(seed, "classical"), f"r{seed}.adl")))
            except Exception:  # noqa: BLE001 - a random problem outside the classical reading
                continue
        assert len(tasks) >= 10
    for task in tasks:
        fast = mutex_groups(task)
        with monkeypatch.context() as mp:
            mp.setattr(invariants._Prover, "incremental", False)
            slow = mutex_groups(task)
        assert fast == slow
    if source == "grid":
        assert [len(g) for g in fast] == [81]
