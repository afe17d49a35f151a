"""The sat backend's LM-cut landmarks (the counting constraints' disjoint landmarks and the lower
bound) and the redundant operator pairs: sound (no bound above a shortest plan, no shortest plan
lost) on STRIPS tasks, hand-made tasks and random ADLnE problems."""

from __future__ import annotations

import pytest

from adlne import semantics as S
from adlne.grounding import ground, goal_relaxed_reachable
from adlne.grounding.task import GroundOperator, GroundTask
from adlne.pddl import load_pddl
from planners.backends.sat import SATBackend
from planners.backends.sat.landmarks import best_lmcut_landmarks, lmcut_landmarks
from planners.backends.sat.redundancy import redundant_pairs
from planners.base import Status, solve
from tests.helpers import SHARED, requires_shared
from tests.test_sat import bfs_length, random_models

STRIPS = SHARED / "benchmarks" / "external" / "strips"
SAT = SATBackend()
# the optimal lengths of ../shared/benchmarks/external/strips/README.md (Fast Downward's A*)
OPTIMAL = {"gripper": (11, 17, 23, 29, 35), "blocks": (6, 10, 6, 12, 10), "logistics": (20, 19, 15, 27, 17),
           "elevators": (14, 9, 18, 18, 21), "miconic": (4, 7, 10, 14, 17), "satellite": (9, 13, 11, 17, 15),
           "zenotravel": (1, 6, 6, 8, 11)}


def _op(name, pre=(), add=(), delete=(), neg=()):
    return GroundOperator(name, name, frozenset(pre), frozenset(neg), frozenset(add), frozenset(delete))


def _lift() -> GroundTask:
    """A lift on floors 0-2 that moves between any two floors, and a lamp (atom 3)."""
    ops = [_op(f"move_{i}_{j}", [i], [j], [i]) for i in range(3) for j in range(3) if i != j]
    ops.append(_op("on", add=[3], neg=[3]))
    return GroundTask(("at0", "at1", "at2", "lamp"), tuple(ops), frozenset({0}), frozenset({2, 3}),
                      groups=((0, 1, 2),))


def _without(task: GroundTask, dropped: frozenset[int]) -> GroundTask:
    return GroundTask(task.atoms, tuple(op for j, op in enumerate(task.operators) if j not in dropped),
                      task.initial, task.goal_pos, task.goal_neg, task.groups)


@requires_shared
@pytest.mark.parametrize("domain", sorted(OPTIMAL))
def test_lmcut_cuts_are_disjoint_landmarks_below_the_optimum(domain):
    for k, optimum in enumerate(OPTIMAL[domain], start=1):
        task = ground(load_pddl(STRIPS / domain / "domain.pddl", STRIPS / domain / f"task0{k}.pddl"),
                      "first", costs=False, relevance=True)
        first = lmcut_landmarks(task)
        cuts = best_lmcut_landmarks(task, orders=16)
        assert first and len(first) <= len(cuts) <= optimum, (domain, k)
        assert sum(map(len, cuts)) == len(frozenset().union(*cuts)), "pairwise disjoint"
        for cut in cuts:   # every relaxed plan, so every plan, uses an operator of each cut
            assert not goal_relaxed_reachable(_without(task, cut)), (domain, k, sorted(cut))


@requires_shared
def test_more_tie_breaking_orders_give_more_cuts_on_elevators():
    task = ground(load_pddl(STRIPS / "elevators" / "domain.pddl", STRIPS / "elevators" / "task03.pddl"),
                  "first", costs=False, relevance=True)
    assert len(lmcut_landmarks(task)) == 10
    assert len(best_lmcut_landmarks(task)) == 14 <= OPTIMAL["elevators"][2]


@requires_shared
def test_the_extra_orders_stop_at_their_share_of_the_time_left(monkeypatch):
    """Regression: the orders took 3.6 s of a 2 s limit on the vault with 50 cabinets (no more cuts)."""
    import planners.backends.sat.landmarks as landmarks
    from adlne.limits import Deadline

    task = ground(load_pddl(STRIPS / "elevators" / "domain.pddl", STRIPS / "elevators" / "task03.pddl"),
                  "first", costs=False, relevance=True)
    monkeypatch.setattr(landmarks, "LMCUT_TIME_SHARE", 0.0)
    assert len(best_lmcut_landmarks(task, deadline=Deadline.of(600))) == 10   # the first order only
    assert len(best_lmcut_landmarks(task, deadline=Deadline.never())) == 14   # no limit: every order


def test_lmcut_on_a_hand_made_task():
    task = _lift()
    cuts = lmcut_landmarks(task)
    names = [sorted(task.operators[j].name for j in c) for c in cuts]
    assert sorted(names) == [["move_0_2", "move_1_2"], ["on"]]
    assert lmcut_landmarks(GroundTask(("p",), (_op("a", add=[0]),), frozenset(), frozenset({0}))) == \
        (frozenset({0}),)
    unreachable = GroundTask(("p", "q"), (_op("a", [1], [0]),), frozenset(), frozenset({0}))
    assert lmcut_landmarks(unreachable) is None and best_lmcut_landmarks(unreachable) is None
    assert len(best_lmcut_landmarks(task)) == 2


@requires_shared
@pytest.mark.parametrize("domain, task, length", [("logistics", "task04", 27), ("gripper", "task03", 23),
                                                  ("satellite", "task04", 17)])
def test_lmcut_bound_gives_the_optimal_length(domain, task, length):
    model = load_pddl(STRIPS / domain / "domain.pddl", STRIPS / domain / f"{task}.pddl")
    r = solve(SAT, model, {}, deadline=120)
    assert (r.status, r.length, r.optimal) == (Status.PLAN, length, "length")
    assert "LM-cut" in r.details["lower_bound"]["source"]
    assert S.validate_plan(model, r.plan).ok


def test_random_problems_keep_their_lengths_with_and_without_lmcut():
    for seed, model in random_models("classical", 8) + random_models("deterministic", 6):
        expected = bfs_length(model)
        for opts in ({}, {"lmcut": "false"}, {"redundancy": "true"}):
            r = solve(SAT, model, opts, deadline=60)
            if expected is None:
                assert r.status in (Status.NO_PLAN, Status.UNKNOWN), (seed, opts)
            else:
                assert (r.status, r.length) == (Status.PLAN, expected), (seed, opts)
                assert r.details["lower_bound"]["value"] <= expected, (seed, opts)


def test_redundant_pairs_compose_into_one_operator_or_nothing():
    task = _lift()
    names = {op.name: j for j, op in enumerate(task.operators)}
    pairs = redundant_pairs(task, set(range(len(task.operators))), ())
    after = {task.operators[j].name: sorted(task.operators[k].name for k in ks) for j, ks in pairs.items()}
    # move_0_1; move_1_2 is move_0_2, move_0_1; move_1_0 changes nothing; the lamp composes with nothing
    assert after["move_0_1"] == ["move_1_0", "move_1_2"]
    assert "on" not in after and all("on" not in v for v in after.values())
    without_02 = set(names.values()) - {names["move_0_2"]}
    assert redundant_pairs(task, without_02, ())[names["move_0_1"]] == frozenset({names["move_1_0"]})


def test_redundancy_keeps_the_shortest_plan_of_the_lift():
    from adlne.load import load_text
    text = """
domain lift
var x: 0..2
var lamp: bool
Init({x = 0, !lamp})
Action(go1, SYS, PRECOND: {x = 0} EFFECT: {x = 1})
Action(go2, SYS, PRECOND: {x = 1} EFFECT: {x = 2})
Action(jump, SYS, PRECOND: {x = 0} EFFECT: {x = 2})
Action(flip, SYS, PRECOND: {x = 1, !lamp} EFFECT: {lamp})
Goal({x = 2, lamp})
"""
    model = load_text(text, "<lift>")
    on = solve(SAT, model, {"redundancy": "true"}, deadline=60)
    off = solve(SAT, model, {"redundancy": "false"}, deadline=60)
    assert (on.length, off.length) == (3, 3) == (bfs_length(model),) * 2
    assert on.details["redundant_pairs"] > 0 and "redundant_pairs" not in off.details
    assert S.validate_plan(model, on.plan).ok and on.plan == ("go1", "flip", "go2")
