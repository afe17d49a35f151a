"""LM-cut in a workspace made once and reused (``kernels.lmcut_workspace`` / ``lmcut_into``, the
search kernel's ``_workspace``): the stamps and the unlinked supporter entries carried from one
state to the next change no value, and a workspace too small for a state gives ``OVERFLOW``,
which the search kernel survives with the same plan and counts."""

from __future__ import annotations

import random

import numpy as np

from planners.backends.goap import heuristics as H
from planners.backends.goap import kernels as K
from planners.backends.goap.bitset import BitTask, SuccessorGenerator
from planners.backends.goap.search import kernel_best_first
from planners.backends.goap.search_kernel import KernelSearch
from tests.helpers import requires_shared, strips_bittask
from tests.test_goap import random_task


def _args(flat: K.FlatRelaxed) -> tuple:
    return (flat.n_atoms, flat.fact_i, flat.fact_g, flat.true_atoms, flat.false_atoms, flat.pre_ptr,
            flat.pre_idx, flat.add_ptr, flat.add_idx, flat.preof_ptr, flat.preof_idx, flat.ach_ptr,
            flat.ach_idx, flat.cost)


def _workspace(flat: K.FlatRelaxed, cap: int) -> tuple:
    return K.lmcut_workspace(flat.n_atoms, flat.true_atoms, flat.false_atoms, flat.pre_ptr,
                             flat.add_idx, flat.preof_ptr, cap)


def test_one_workspace_for_every_state_and_tie_order_gives_the_fresh_values():
    rng = random.Random(7)
    checked = 0
    for seed in range(30):
        bt = BitTask.of(random_task(seed, n_atoms=9, n_ops=30))
        flat = K.FlatRelaxed.of(H.RelaxedTask(bt))
        args, cap = _args(flat), 4 * flat.cap[0]
        ws = _workspace(flat, cap)
        for s in rng.sample(range(1 << bt.n_atoms), 120):
            tie = rng.randrange(8)
            st = flat.state(s)
            assert K.lmcut_into(ws, st, *args, tie) == K.lmcut_value(st, *args, cap, tie), (seed, s, tie)
            checked += 1
    assert checked == 30 * 120


def test_a_workspace_too_small_says_overflow():
    bt = BitTask.of(random_task(3, n_atoms=9, n_ops=30))
    flat = K.FlatRelaxed.of(H.RelaxedTask(bt))
    assert K.lmcut_value(flat.state(bt.initial), *_args(flat), flat.cap[0], 0) < K.UNREACHED
    ws = _workspace(flat, 1)
    assert K.lmcut_into(ws, flat.state(bt.initial), *_args(flat), 0) == K.OVERFLOW


@requires_shared
def test_reused_workspace_on_a_random_walk_of_elevators_task01():
    """Python's LM-cut (which drops the stale supporter entries where the kernel unlinks them) and
    the reused workspace agree with fresh arrays on 300 states of a real task, in tie orders 0
    and 4 (the ones the Python formulation computes)."""
    bt = strips_bittask("elevators/task01")
    flat = K.FlatRelaxed.of(H.RelaxedTask(bt))
    succ, rng = SuccessorGenerator(bt), random.Random(1)
    args, cap = _args(flat), 4 * flat.cap[0]
    ws = _workspace(flat, cap)
    python = {t: H.LMCut(bt, kernel="python", tie=t) for t in H.PYTHON_TIES}
    s, seen = bt.initial, 0
    for step in range(300):
        ops = succ(s)
        s = bt.initial if not ops or step % 30 == 0 else bt.apply(s, rng.choice(ops))
        st = flat.state(s)
        for tie in H.PYTHON_TIES:
            v = K.lmcut_into(ws, st, *args, tie)
            assert v == K.lmcut_value(st, *args, cap, tie) == python[tie](s)
            seen += v > 0
    assert seen > 100


def test_the_search_kernel_survives_an_overflow_of_its_workspace():
    """``cap0`` 1: every ``run`` starts with a workspace too small, the first evaluation doubles
    ``cap`` in fresh arrays; plan, cost and expansions are those of a roomy start."""
    for seed in range(10):
        bt = BitTask.of(random_task(seed, n_atoms=9, n_ops=30))
        roomy = KernelSearch(bt, "lmcut")
        tight = KernelSearch(bt, "lmcut")
        tight.cap0 = 1
        a, b = (kernel_best_first(ks, "astar", ties=(1 << 3) | (1 << 4)) for ks in (roomy, tight))
        assert (a.status, a.cost, a.ops, a.stats.expansions) == (b.status, b.cost, b.ops,
                                                                b.stats.expansions), seed
        assert np.int64(tight.evaluate(bt.initial)) == np.int64(roomy.evaluate(bt.initial))
