"""The numba kernels of h_max and LM-cut (``planners.backends.goap.kernels``) give the values of
the Python formulation on every state of random tasks, with projected counters, on the vault and
on states of the STRIPS benchmark tasks; ``auto`` moves to them once Python has spent its budget."""

from __future__ import annotations

import random

import pytest

from adlne.limits import Deadline
from planners.backends.goap import heuristics as H
from planners.backends.goap.bitset import BitTask, SuccessorGenerator
from planners.backends.goap.search import best_first
from tests.helpers import requires_shared, strips_bittask
from tests.test_goap import perfect, random_task, vault_task, with_counter


def pairs(bt: BitTask) -> list[tuple[H.Heuristic, H.Heuristic]]:
    """(Python, numba) for h_max and LM-cut on ``bt``."""
    rt = H.RelaxedTask(bt)
    return [(H.HMax(bt, rt, kernel="python"), H.HMax(bt, rt, kernel="numba")),
            (H.LMCut(bt, rt, kernel="python"), H.LMCut(bt, rt, kernel="numba"))]


def check_every_state(bt: BitTask) -> int:
    """Both kernels agree with Python and are admissible on every state; the states checked."""
    hstar = perfect(bt)
    checked = 0
    for python, compiled in pairs(bt):
        for s in range(1 << bt.n_atoms):
            v = python(s)
            assert compiled(s) == v, (s, v)
            assert v <= hstar[s]
            checked += 1
    return checked


def test_kernels_agree_with_python_on_every_state_of_random_tasks():
    assert sum(check_every_state(BitTask.of(random_task(seed))) for seed in range(40)) > 4000


def test_kernels_agree_with_a_projected_counter():
    checked = sum(check_every_state(BitTask.of(with_counter(random_task(seed, n_atoms=4, n_ops=6), values=4)))
                  for seed in range(20))
    assert checked > 500


def test_lmcut_landmarks_are_a_cost_partitioning():
    for seed in range(20):
        bt = BitTask.of(random_task(seed))
        lmcut = H.LMCut(bt, kernel="python")
        for s in range(1 << bt.n_atoms):
            value, marks = lmcut.landmarks(s)
            if value == H.INF:
                continue
            assert sum(m for m, _ in marks) == value
            paid = [0] * len(lmcut.rt.cost)
            for m, ops in marks:
                for x in ops:
                    paid[x] += m
            assert all(p <= c for p, c in zip(paid, lmcut.rt.cost))


def test_auto_moves_to_the_kernel_once_python_spent_its_budget(monkeypatch):
    bt = BitTask.of(vault_task(20))
    monkeypatch.setattr(H, "COMPILE_AFTER", 1e-9)
    h = H.LMCut(bt)
    assert h.value.compiled is None
    assert h(bt.initial) == 41
    assert h.value.compiled is not None and h(bt.initial) == 41
    with pytest.raises(ValueError, match="unknown kernel 'c' \\(known: auto, numba, python\\)"):
        H.LMCut(bt, kernel="c")


@pytest.mark.parametrize("kernel", ["python", "numba"])
def test_vault_search_is_perfectly_informed(kernel):
    # unDock, then moveTo and survey per cabinet, moveToDockingArea and dock: 2n + 3 actions
    for n in (10, 30):
        bt = BitTask.of(vault_task(n))
        out = best_first(bt, H.make("lmcut", bt, kernel))
        assert (out.status, out.cost, out.stats.expansions) == ("plan", 2 * n + 3, 2 * n + 4)
        assert out.stats.h_init == 2 * n + 1


STRIPS = ["blocks/task03", "elevators/task01", "gripper/task02", "logistics/task02", "miconic/task03",
          "satellite/task02", "zenotravel/task03"]


@requires_shared
@pytest.mark.parametrize("name", STRIPS)
def test_kernels_agree_with_python_on_random_walks_of_strips_tasks(name):
    bt = strips_bittask(name)
    succ, rng = SuccessorGenerator(bt), random.Random(7)
    states = []
    for _ in range(10):
        s = bt.initial
        for _ in range(20):
            states.append(s)
            ops = succ(s)
            if not ops:
                break
            s = bt.apply(s, rng.choice(ops))
    for python, compiled in pairs(bt):
        assert [compiled(s) for s in states] == [python(s) for s in states]


def test_a_first_compilation_waits_for_a_long_python_search_and_keeps_the_deadline(monkeypatch):
    bt = BitTask.of(vault_task(20))
    monkeypatch.setattr(H, "kernels_cached", lambda name: False)
    h = H.LMCut(bt)
    assert h.value.fresh and h.value.budget == H.FRESH_COMPILE
    h.value.budget = 1e-9                   # as if Python had run that long
    h.value.deadline = Deadline(5.0)        # but a compilation could take longer than what is left
    assert h(bt.initial) == 41
    assert h.value.compiled is None and h.value.budget == H.INF


def test_the_cache_of_the_kernels_is_found():
    H.LMCut(BitTask.of(vault_task(3)), kernel="numba")(0)
    assert H.kernels_cached("lmcut")
