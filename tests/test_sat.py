"""The ``sat`` backend: optimal plans, proofs of unsolvability, SAT and SMT agreeing, ∀-step plans."""

from __future__ import annotations

from collections import deque
from pathlib import Path

import pytest

from adlne import semantics as S
from adlne.errors import OptionError
from adlne.expr import holds
from adlne.load import load_file, load_text
from planners.testing.random_adl import random_problem_text
from planners.backends.sat import SATBackend
from planners.backends.sat import backend as backend_module
from planners.backends.sat.landmarks import find_landmarks
from planners.base import Backend, Status, solve

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"
VAULT = EXAMPLES / "vault.adl"
SAT = SATBackend()
MODES = ({}, {"encoding": "smt"}, {"landmarks": "false", "abstraction": "false"},
         {"encoding": "smt", "landmarks": "false", "abstraction": "false"})


def bfs_length(model, determinisation="first"):
    """Length of a shortest classical plan by breadth-first search, or None."""
    start = S.classical_initial_state(model)[0]
    goal = model.goals[0].formula
    names = [ca.name for ca in S.classical_actions(model, determinisation)]
    depth = {start: 0}
    queue = deque([start])
    while queue:
        s = queue.popleft()
        if holds(goal, s):
            return depth[s]
        for name in names:
            s2 = S.classical_successor(model, s, name, determinisation)
            if s2 is not None and s2 not in depth:
                depth[s2] = depth[s] + 1
                queue.append(s2)
    return None


def test_protocol():
    assert isinstance(SAT, Backend)
    assert SAT.name == "sat"
    caps = SAT.capabilities
    assert caps.determinises and caps.integers
    assert not (caps.environment or caps.nondeterminism or caps.costs)


@pytest.mark.parametrize("options", MODES)
def test_vault_plan_of_13_actions(options):
    model = load_file(VAULT)
    r = solve(SAT, model, options, deadline=60)
    assert r.status is Status.PLAN
    assert r.length == 13 and r.cost == 13
    assert S.validate_plan(model, r.plan).ok
    assert r.plan[0] == "unDock" and r.plan[-2:] == ("moveToDockingArea", "dock")
    d = r.details
    assert d["horizon"] == 13 and d["optimal"] == "shortest plan (fewest actions)"
    assert [t for t, _ in d["steps"]] == list(range(13)) and [a for _, a in d["steps"]] == list(r.plan)
    assert set(d["seconds"]) == {"grounding", "encoding", "solving"}
    assert d["variables"] > 0 and (d.get("clauses", 0) > 0 or d.get("assertions", 0) > 0)
    assert "guarantee" not in d
    if options.get("landmarks") == "false":
        assert d["refuted_horizons"]["by_solver"] >= 1
    else:
        assert d["lower_bound"] == {"value": 13, "source": "13 disjoint action landmarks"}


def test_vault_landmarks_are_the_thesis_actions():
    from adlne.grounding import ground
    task = ground(load_file(VAULT, {"N": 4}))
    lms = find_landmarks(task)
    names = sorted(task.operators[j].name for s in lms.disjoint for j in s)
    assert lms.bound == 11  # 2N + 3: unDock, N moveTo, N survey, moveToDockingArea, dock
    assert names == sorted(["unDock", "dock", "moveToDockingArea"] + [f"moveTo[{i}]" for i in range(1, 5)]
                           + [f"survey[{i}]" for i in range(1, 5)])


@pytest.mark.parametrize("n", [1, 8])
def test_vault_sizes(n):
    r = solve(SAT, load_file(VAULT, {"N": n}), deadline=60)
    assert r.status is Status.PLAN and r.length == 2 * n + 3


def test_options_and_solvers():
    model = load_file(VAULT, {"N": 3})
    r = solve(SAT, model, {"solver": "glucose4", "amo": "seqcounter"}, deadline=60)
    assert r.status is Status.PLAN and r.length == 9 and r.details["solver"] == "glucose4"
    with pytest.raises(OptionError):
        solve(SAT, model, {"solver": "kissat404"})
    with pytest.raises(OptionError):
        solve(SAT, model, {"encoding": "smt", "steps": "parallel"})
    r = solve(SAT, model, {"max_horizon": "4"}, deadline=60)
    assert r.status is Status.UNKNOWN and r.plan is None and r.details["horizon"] == 4
    assert "not proven" in r.details["reason"]
    r = solve(SAT, model, {}, deadline=0.0)
    assert r.status is Status.TIMEOUT and "time limit" in r.details["reason"]


# --- unsolvable tasks ------------------------------------------------------------------------------

RELAXED_UNREACHABLE = """
domain stuck
var a: bool
var b: bool
Init({!a, !b})
Action(seta, SYS, PRECOND: {!a} EFFECT: {a})
Action(unseta, SYS, PRECOND: {a} EFFECT: {!a})
Goal({a, b})
"""

# relaxed-reachable but unsolvable: setting b needs !a and clears nothing, setting a clears b
EXCLUSIVE = """
domain exclusive
var a: bool
var b: bool
var c: 0..3
Init({!a, !b, c = 0})
Action(seta, SYS, PRECOND: {!a} EFFECT: {a, !b})
Action(setb, SYS, PRECOND: {!a, !b} EFFECT: {b})
Action(count, SYS, PRECOND: {c < 3} EFFECT: {c = c + 1})
Action(reset, SYS, PRECOND: {a} EFFECT: {!a})
Goal({a, b})
"""

# the counter abstraction finds a 3-step plan; the counter k (0..2) forbids it
COUNTED = """
domain counted
var x: 0..3
var k: 0..2
Init({x = 0, k = 0})
Action(move, SYS, PRECOND: {k < 2} EFFECT: {x = x + 1, k = k + 1})
Action(back, SYS, PRECOND: {x > 0} EFFECT: {x = x - 1})
Goal({x = 3})
"""


@pytest.mark.parametrize("options", MODES + ({"steps": "parallel"}, {"loopfree": "on"}, {"loopfree": "off"}))
@pytest.mark.parametrize("text", [RELAXED_UNREACHABLE, EXCLUSIVE, COUNTED])
def test_unsolvable_tasks_get_no_plan(text, options):
    model = load_text(text, "<unsolvable>")
    assert bfs_length(model) is None
    r = solve(SAT, model, options, deadline=60)
    assert r.plan is None
    assert r.status is Status.NO_PLAN, r.details
    assert r.details["proof"]


def test_relaxed_proof_and_loopfree_proof(monkeypatch):
    r = solve(SAT, load_text(RELAXED_UNREACHABLE, "<u>"))
    assert "relaxed reachability" in r.details["proof"] and r.details["horizon"] == 0
    # 3 values of (a, b) (never both) times 4 of c: 12 reachable states, counted
    r = solve(SAT, load_text(EXCLUSIVE, "<e>"), {"abstraction": "false", "relevance": "false",
                                                 "order": "off"})
    assert r.details["reachable_states"] == 12 and r.details["horizon"] == 11
    assert "at most 12 reachable states" in r.details["proof"]
    # in lexicographic normal form (count and the toggles of a, b commute), no loop-free path has
    # 10 steps, one fewer than the longest loop-free path
    r = solve(SAT, load_text(EXCLUSIVE, "<e>"), {"abstraction": "false", "relevance": "false",
                                                 "order": "lex"})
    assert r.status is Status.NO_PLAN and "no loop-free path has 10 steps" in r.details["proof"]
    # five bits set once each beside a and b: 3 * 2^5 = 96 reachable states, more than counted
    # here; the longest loop-free path sets every bit and takes two steps on a, b: 7 steps
    monkeypatch.setattr(backend_module, "REACHABLE_LIMIT", 50)
    bits = EXCLUSIVE.replace("var c: 0..3", "var bit[1..5]: bool").replace(
        "c = 0", "forall K in 1..5: !bit[K]").replace(
        "Action(count, SYS, PRECOND: {c < 3} EFFECT: {c = c + 1})",
        "Action(set[K], SYS, PRECOND: {!bit[K]} EFFECT: {bit[K]}) s.t. K in 1..5").replace(
        "Action(reset, SYS, PRECOND: {a} EFFECT: {!a})", "")
    r = solve(SAT, load_text(bits, "<bits>"), {"loopfree": "on", "relevance": "false"})
    assert r.status is Status.NO_PLAN and "reachable_states" not in r.details
    assert "no loop-free path has 8 steps" in r.details["proof"]
    r = solve(SAT, load_text(EXCLUSIVE, "<e>"), {"abstraction": "false", "loopfree": "off"})
    assert r.status is Status.NO_PLAN
    # the counter c is abstracted away: a and b alone have 4 states
    r = solve(SAT, load_text(EXCLUSIVE, "<e>"), {"loopfree": "off", "relevance": "false"})
    assert r.details["abstraction"]["counters"] == ["c"] and "at most 4 states" in r.details["proof"]
    # relevance analysis drops c by itself (no goal needs it)
    r = solve(SAT, load_text(EXCLUSIVE, "<e>"), {"abstraction": "false"})
    assert r.status is Status.NO_PLAN and "at most 4 states" in r.details["proof"]


def test_counter_abstraction():
    r = solve(SAT, load_text(COUNTED, "<c>"))
    assert r.details["abstraction"]["counters"] == ["k"]
    assert "fallback" in r.details["abstraction"] and r.status is Status.NO_PLAN
    model = load_file(EXAMPLES / "dynamic_navigation.adl")
    r = solve(SAT, model, deadline=60)
    assert r.status is Status.PLAN and r.length == len(S.breadth_first_plan(model)) == 28
    assert r.details["abstraction"] == {"counters": ["step"],
                                        "replay": "the plan keeps every condition of the counters"}
    assert S.validate_plan(model, r.plan).ok
    assert r.cost == S.plan_cost(model, r.plan)
    assert r.details["guarantee"] == "none: the environment was assumed static"


# --- agreement on random problems ------------------------------------------------------------------

def random_models(profile, count):
    out = []
    for seed in range(200):
        model = load_text(random_problem_text(seed, profile), f"<{profile} {seed}>")
        if len(model.goals) == 1 and len(model.sys_tags) <= 1:
            out.append((seed, model))
        if len(out) == count:
            break
    return out


@pytest.mark.parametrize("profile", ["deterministic", "classical"])
def test_sat_and_smt_agree_with_breadth_first_search(profile):
    solved = unsolvable = 0
    for seed, model in random_models(profile, 10):
        expected = bfs_length(model)
        for options in MODES:
            r = solve(SAT, model, options, deadline=60)
            assert r.status in (Status.PLAN, Status.NO_PLAN), (seed, options, r.details)
            if expected is None:
                assert r.status is Status.NO_PLAN and r.plan is None, (seed, options)
            else:
                assert r.length == expected, (seed, options)
                assert S.validate_plan(model, r.plan).ok, (seed, options)
        solved += expected is not None
        unsolvable += expected is None
    assert solved >= 3 and unsolvable >= 1


def test_all_outcomes_determinisation():
    for seed, model in random_models("classical", 6):
        expected = bfs_length(model, "all-outcomes")
        for options in ({"determinisation": "all"}, {"determinisation": "all", "encoding": "smt"}):
            r = solve(SAT, model, options, deadline=60)
            if expected is None:
                assert r.status is Status.NO_PLAN, seed
            else:
                assert r.length == expected
                assert S.validate_plan(model, r.plan, determinisation="all-outcomes").ok


# --- ∀-step parallel plans -------------------------------------------------------------------------

SWITCHES = """
domain switches
var a: bool
var b: bool
var c: bool
Init({!a, !b, !c})
Action(seta, SYS, PRECOND: {!a} EFFECT: {a})
Action(setb, SYS, PRECOND: {!b} EFFECT: {b})
Action(setc, SYS, PRECOND: {a, b} EFFECT: {c})
Goal({c})
"""


def test_parallel_steps_group_independent_actions():
    model = load_text(SWITCHES, "<switches>")
    r = solve(SAT, model, {"steps": "parallel"})
    assert r.status is Status.PLAN and r.details["horizon"] == 2
    assert [sorted(g) for g in r.details["parallel_steps"]] == [["seta", "setb"], ["setc"]]
    assert r.length == 3 and S.validate_plan(model, r.plan).ok
    assert [t for t, _ in r.details["steps"]] == [0, 0, 1]
    seq = solve(SAT, model)
    assert seq.details["horizon"] == 3 and seq.length == 3


@pytest.mark.parametrize("name", ["vault.adl", "switching.adl", "tgrid.adl"])
def test_parallel_plans_are_valid_when_serialised(name):
    model = load_file(EXAMPLES / name)
    r = solve(SAT, model, {"steps": "parallel"}, deadline=60)
    assert r.status is Status.PLAN
    assert S.validate_plan(model, r.plan).ok
    assert sum(len(g) for g in r.details["parallel_steps"]) == r.length
    assert r.details["horizon"] <= bfs_length(model) == solve(SAT, model).length


def test_parallel_plans_on_random_problems():
    for seed, model in random_models("deterministic", 10):
        r = solve(SAT, model, {"steps": "parallel"}, deadline=60)
        expected = bfs_length(model)
        if expected is None:
            assert r.status is Status.NO_PLAN
        else:
            assert S.validate_plan(model, r.plan).ok, seed
            assert r.details["horizon"] <= expected


# --- guarantees -------------------------------------------------------------------------------------

FORBIDDEN = """
domain forbidden
var x: 0..3
var y: 0..3
Init({x = 0, y = 0})
Action(east, SYS, PRECOND: TRUE EFFECT: {x = x + 1})
Action(west, SYS, PRECOND: TRUE EFFECT: {x = x - 1})
Action(north, SYS, PRECOND: TRUE EFFECT: {y = y + 1})
Action(south, SYS, PRECOND: TRUE EFFECT: {y = y - 1})
Guarantee({!(x' = 1 & y' <= 2)})
Goal({x = 3, y = 0})
"""


@pytest.mark.parametrize("options", MODES[:2] + ({"steps": "parallel"},))
def test_a_forbidden_cell_is_never_entered(options):
    model = load_text(FORBIDDEN, "<forbidden>")
    r = solve(SAT, model, options)
    assert r.status is Status.PLAN
    # around the wall x = 1, y <= 2: up to y = 3, across, and down again
    assert r.length == 9 == bfs_length(model)
    check = S.validate_plan(model, r.plan)
    assert check.ok
    assert all(not (s["x"] == 1 and s["y"] <= 2) for s in check.states)
