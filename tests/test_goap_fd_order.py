"""Fast Downward's successor order in goap (``fd_order``): its parts on hand-checked inputs, and
the expansions it gives (a tiny task where the order decides, and Fast Downward's own counts)."""

from __future__ import annotations

import pytest

from adlne.grounding.task import GroundOperator, GroundTask
from adlne.pddl import load_pddl
from planners.backends.goap import GOAPBackend
from planners.backends.goap import heuristics as H
from planners.backends.goap.bitset import BitTask
from planners.backends.goap.fd_order import (GOAL_WEIGHT, choose_groups, fd_operator_order, in_fd_order,
                                             max_dag, source_key, strongly_connected)
from planners.backends.goap.search import best_first
from planners.base import parse_options, solve
from tests.helpers import SHARED, requires_shared


def op(name: str, pre: set[int], add: set[int], delete: set[int] = frozenset()) -> GroundOperator:
    return GroundOperator(name, name, frozenset(pre), frozenset(), frozenset(add), frozenset(delete))


#: p is true; from p one step to q or to r (a dead end); from q the goal. Our numbering tries
#: r first; Fast Downward's tries q first (same precondition, so by name: a_... before b_...).
P, Q, R, GOAL = range(4)
TINY = GroundTask(("p", "q", "r", "goal"),
                  (op("z_reach_goal", {Q}, {GOAL}), op("b_p_to_r", {P}, {R}, {P}), op("a_p_to_q", {P}, {Q}, {P})),
                  frozenset({P}), frozenset({GOAL}))


def test_the_tiny_task_in_fast_downwards_order():
    # variables: [goal] < [p, q, r] by name; the causal graph {p,q,r} -> goal puts {p,q,r} first;
    # preconditions (0, 0), (0, 0), (0, 1): a_p_to_q, b_p_to_r (by name), then z_reach_goal
    assert fd_operator_order(TINY, {}, {}) == [2, 1, 0]


@pytest.mark.parametrize("kernel", ["python", "numba"])
def test_the_order_decides_the_expansions_of_the_last_layer(kernel):
    # blind search (h = 1 off the goal): p, then r (a dead end) and q in f-layer 2, then the goal;
    # in Fast Downward's order q comes before r, whose expansion is saved
    def expansions(task: GroundTask) -> tuple[int, int | None]:
        bt = BitTask.of(task)
        if kernel == "numba":
            from planners.backends.goap.search import kernel_best_first
            from planners.backends.goap.search_kernel import KernelSearch
            out = kernel_best_first(KernelSearch(bt, "blind"))
        else:
            out = best_first(bt, H.make("blind", bt, "python"))
        return out.stats.expansions, out.cost

    reordered = GroundTask(TINY.atoms, tuple(TINY.operators[j] for j in (2, 1, 0)), TINY.initial, TINY.goal_pos)
    assert expansions(TINY) == (4, 2)
    assert expansions(reordered) == (3, 2)


def test_tarjan_gives_components_in_topological_order_as_stacked():
    # 0 <-> 1 -> 2: {0, 1} before {2}, each component as pushed on the stack
    assert strongly_connected(3, [[1], [0, 2], []]) == [[0, 1], [2]]
    # unrelated components: the last finished first (the translator's ``sccs`` reverses the
    # finishing order; the same on 3000 random graphs, checked once against it)
    assert strongly_connected(4, [[], [2], [3], [1]]) == [[1, 2, 3], [0]]


def test_max_dag_takes_the_least_incoming_weight_and_keeps_goals_last():
    cycle = {0: [(1, 2)], 1: [(2, 1)], 2: [(0, 3)]}
    assert max_dag(cycle, [0, 1, 2]) == [2, 0, 1]
    # 0 a goal variable: its incoming edge weighs 100000 more (and is listed twice, as in FD)
    goal = {0: [(1, 2)], 1: [(2, 1)], 2: [(0, GOAL_WEIGHT + 3), (0, 3)]}
    assert max_dag(goal, [0, 1, 2]) == [2, 1, 0]


def test_the_translators_group_cover_takes_the_last_of_the_largest():
    assert choose_groups([[0, 1], [1, 2]], 3) == [[1, 2], [0]]
    assert choose_groups([[0, 1, 2], [2, 3]], 5) == [[0, 1, 2], [3], [4]]
    assert source_key("(on b a)") == ("on", ("b", "a")) and source_key("(handempty)") == ("handempty", ())


@requires_shared
@pytest.mark.parametrize("task,heuristic,expanded,cost", [
    ("blocks/task03", "blind", 52, 6), ("blocks/task03", "hmax", 15, 6),
    ("blocks/task01", "blind", 85, 6), ("blocks/task05", "hmax", 126, 10)])
def test_fast_downwards_expansions_on_blocks(task, heuristic, expanded, cost):
    """Fast Downward's counts (``python -m benchmarks.goap_expansions``; before, blind 63 and 88,
    h_max 18 and 137)."""
    folder, name = task.split("/")
    model = load_pddl(SHARED / "benchmarks" / "external" / "strips" / folder / "domain.pddl",
                      SHARED / "benchmarks" / "external" / "strips" / folder / f"{name}.pddl")
    for kernel in ("python", "numba"):
        r = solve(GOAPBackend(), model, parse_options(GOAPBackend, {"heuristic": heuristic, "kernel": kernel}))
        assert (r.details["expansions"], r.cost) == (expanded, cost), kernel


@requires_shared
def test_the_reordered_task_has_the_same_operators():
    folder = SHARED / "benchmarks" / "external" / "strips" / "satellite"
    model = load_pddl(folder / "domain.pddl", folder / "task01.pddl")
    from adlne.grounding import ground
    task = ground(model, relevance=True)
    again = in_fd_order(task, model)
    assert sorted(again.operators, key=repr) == sorted(task.operators, key=repr)
    assert again.operators != task.operators and again.atoms == task.atoms


@requires_shared
@pytest.mark.parametrize("task", ["blocks/task03", "gripper/task02", "elevators/task01", "zenotravel/task03"])
def test_the_order_is_the_one_fast_downwards_translator_gives(task):
    from benchmarks.fast_downward import driver
    from benchmarks.goap_expansions import our_order, translator_order

    if driver() is None:
        pytest.skip("up-fast-downward (the peers extra) is not installed")
    folder, name = task.split("/")
    base = SHARED / "benchmarks" / "external" / "strips" / folder
    theirs = translator_order(base / "domain.pddl", base / f"{name}.pddl")
    ours = our_order(base / "domain.pddl", base / f"{name}.pddl")
    # ours may keep operators the translator proves never apply (blocks' stack b b): they go last
    assert [n for n in ours if n in set(theirs)] == theirs
    assert set(ours[:len(theirs)]) == set(theirs)


def test_a_conditional_effects_condition_orders_the_variables_too():
    from adlne.grounding.task import CondEffect

    # "b" (precondition q) adds the goal where p holds, so p's variable matters to the goal and
    # keeps its place in the order (after q's): "b" (q) before "a" (p). Without the condition
    # as a source p's variable would be dropped and "a", with no precondition left, go first.
    a = op("a", {P}, {R})
    b = GroundOperator("b", "b", frozenset({Q}), frozenset(), frozenset(), frozenset(),
                       effects=(CondEffect(frozenset({P}), frozenset(), frozenset({GOAL})),))
    task = GroundTask(("p", "q", "r", "goal"), (b, a), frozenset({P, Q}), frozenset({GOAL}))
    assert fd_operator_order(task, {}, {}) == [0, 1]
