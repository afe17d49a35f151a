"""``benchmarks.classical_bench`` runs the planners of a task in an order rotated by one per task,
so that none is always the first process on a task (which was slower, README round 9)."""

from __future__ import annotations

from benchmarks.classical_bench import run_order


def test_the_planners_take_turns_in_running_first():
    planners = ["goap", "goap@/tmp/main", "fd"]
    orders = [run_order(planners, i) for i in range(4)]
    assert orders == [["goap", "goap@/tmp/main", "fd"], ["goap@/tmp/main", "fd", "goap"],
                      ["fd", "goap", "goap@/tmp/main"], ["goap", "goap@/tmp/main", "fd"]]
    assert all(sorted(o) == sorted(planners) for o in orders)
    assert run_order([], 5) == [] and run_order(["fd"], 7) == ["fd"]
