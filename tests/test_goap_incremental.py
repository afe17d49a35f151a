"""Incremental LM-cut (``LMCut.child``): a child keeps its parent's landmarks that do not contain
the operator that reached it, and the values stay admissible; A* with it stays optimal."""

from __future__ import annotations

from planners.backends.goap import heuristics as H
from planners.backends.goap.bitset import BitTask, NaiveSuccessorGenerator
from planners.backends.goap.search import best_first
from tests.test_goap import perfect, random_task, vault_task, with_counter


def check_children(bt: BitTask) -> int:
    """Every child value of every state is admissible and at least its inherited part; the
    number of (state, operator) pairs checked."""
    hstar = perfect(bt)
    lmcut = H.LMCut(bt)
    gen = NaiveSuccessorGenerator(bt)
    checked = 0
    for s in range(1 << bt.n_atoms):
        value, marks = lmcut.landmarks(s)
        assert value == lmcut(s)
        if value == H.INF:
            continue
        assert sum(m for m, _ in marks) == value
        for o in gen(s):
            t = bt.apply(s, o)
            ht, marks_t = lmcut.child(t, marks, o)
            assert ht <= hstar[t], (s, o, ht, hstar[t])
            r = lmcut.rt.relaxed_of[o]
            kept = [lm for lm in marks if r not in lm[1]]
            assert ht == H.INF or marks_t[:len(kept)] == tuple(kept)
            # the costs of the landmarks of t are a cost partitioning: no operator pays more than its cost
            paid = [0] * len(lmcut.rt.cost)
            for m, ops in marks_t:
                for x in ops:
                    paid[x] += m
            assert all(p <= c for p, c in zip(paid, lmcut.rt.cost))
            checked += 1
    return checked


def test_child_values_are_admissible_on_random_tasks():
    assert sum(check_children(BitTask.of(random_task(seed))) for seed in range(40)) > 1000


def test_child_values_are_admissible_with_a_projected_counter():
    checked = 0
    for seed in range(20):
        task = with_counter(random_task(seed, n_atoms=4, n_ops=6), values=4)
        checked += check_children(BitTask.of(task))
    assert checked > 100


def test_a_landmark_that_the_operator_achieves_is_dropped():
    bt = BitTask.of(vault_task(3))
    lmcut = H.LMCut(bt)
    value, marks = lmcut.landmarks(bt.initial)
    assert value == 7                       # unDock, 3 moveTo, 3 survey
    undock = next(i for i, o in enumerate(bt.task.operators) if o.name == "unDock")
    t = bt.apply(bt.initial, undock)
    ht, marks_t = lmcut.child(t, marks, undock)
    # the six moveTo and survey landmarks are kept; docked is now false: {dock} is a new one
    assert ht == 7 and len(marks_t) == 7
    assert all(lmcut.rt.relaxed_of[undock] not in ops for _, ops in marks_t)
    dock = next(i for i, o in enumerate(bt.task.operators) if o.name == "dock")
    kept = tuple(lm for lm in marks if lmcut.rt.relaxed_of[undock] not in lm[1])
    assert len(kept) == 6 and marks_t[:6] == kept
    assert marks_t[6] == (1, frozenset({lmcut.rt.relaxed_of[dock]}))


def test_vault_search_is_perfectly_informed():
    # unDock, then moveTo and survey per cabinet, moveToDockingArea and dock: 2n + 3 actions
    for n in (10, 30):
        bt = BitTask.of(vault_task(n))
        out = best_first(bt, H.make("lmcut", bt))
        assert (out.status, out.cost, out.stats.expansions) == ("plan", 2 * n + 3, 2 * n + 4)
        assert out.stats.h_init == 2 * n + 1
