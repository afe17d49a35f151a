"""Deferred evaluation in the search kernel's A* with LM-cut (``search_kernel.run``, option
``evaluation``): the bound a successor is opened with (its parent's LM-cut less the cuts holding
the operator, ``_bound``) is at most h* on every state of random tasks; A* keeps the costs of
the eager search and the Python loop on random tasks, the STRIPS tasks and the vault; on the
vault, where every expansion generates a successor per cabinet, it evaluates a few states per
expansion instead of one per successor."""

from __future__ import annotations

import numpy as np
import pytest

from adlne import load
from planners.backends.goap import GOAPBackend
from planners.backends.goap import heuristics as H
from planners.backends.goap import kernels as K
from planners.backends.goap.backend import TIES
from planners.backends.goap.bitset import BitTask, SuccessorGenerator
from planners.backends.goap.search import best_first, kernel_best_first
from planners.backends.goap.search_kernel import DEFER_PROBE, KernelSearch, _bound
from planners.base import parse_options, solve
from tests.helpers import requires_shared, strips_bittask
from tests.test_goap import VAULT, perfect, random_task, with_counter


def _tasks(seeds=range(40)):
    for seed in seeds:
        yield from (random_task(seed), random_task(seed, n_atoms=9, n_ops=30),
                    with_counter(random_task(seed, n_atoms=4, n_ops=6), 4))


def test_the_bound_from_the_parents_cuts_is_at_most_h_star_on_every_state_of_random_tasks():
    """Every state, every LM-cut tie order, every applicable operator: the recorded cuts hold
    each relaxed operator for at most its cost and the value, and the successor's
    bound is at most its h*; the bound is above ``h - c`` somewhere (the cuts tell more)."""
    above = 0
    for task in _tasks():
        bt = BitTask.of(task)
        rt, hstar, succ = H.RelaxedTask(bt), perfect(bt), SuccessorGenerator(bt)
        flat = K.FlatRelaxed.of(rt)
        args = (flat.n_atoms, flat.fact_i, flat.fact_g, flat.true_atoms, flat.false_atoms,
                flat.pre_ptr, flat.pre_idx, flat.add_ptr, flat.add_idx, flat.preof_ptr,
                flat.preof_idx, flat.ach_ptr, flat.ach_idx, flat.cost)
        ws = K.lmcut_workspace(flat.n_atoms, flat.true_atoms, flat.false_atoms, flat.pre_ptr,
                               flat.add_idx, flat.preof_ptr, 4 * flat.cap[0])
        for s in range(1 << bt.n_atoms):
            for tie in range(8):
                v = K.lmcut_into(ws, flat.state(s), *args, tie)
                if v >= K.UNREACHED:
                    assert ws[28][1] == 0
                    continue
                lm = ws[26]
                assert ws[28][1] == 1 and int(lm.max()) <= v
                assert np.all(lm <= flat.cost)
                assert sorted(np.flatnonzero(lm)) == sorted(ws[27][:ws[28][0]])
                for o in succ(s):
                    r = rt.units[o][0] if rt.units[o] else -1
                    b = _bound(np.int64(v), np.int64(bt.cost[o]), True, lm, np.int64(v), r)
                    assert b <= hstar[bt.apply(s, o)], (s, tie, o)
                    above += b > max(v - bt.cost[o], 0)
    assert above > 0


@pytest.mark.parametrize("ties", sorted(set(TIES.values())))
def test_deferred_astar_keeps_the_costs_on_random_tasks(ties):
    for task in _tasks():
        bt = BitTask.of(task)
        ks = KernelSearch(bt, "lmcut")
        eager = best_first(bt, H.make("lmcut", bt, "numba"), "astar")
        lazy = kernel_best_first(ks, "astar", ties=ties, deferred=True)
        assert (lazy.status, lazy.cost) == (eager.status, eager.cost)
        if lazy.status == "plan":
            s = bt.initial
            for o in lazy.ops:
                s = bt.apply(s, o)
            assert bt.is_goal(s) and sum(bt.cost[o] for o in lazy.ops) == lazy.cost


def test_deferred_evaluation_is_astar_only_and_lmcut_only():
    """GBFS, weighted A* and the other heuristics evaluate every generated state as before."""
    bt = BitTask.of(random_task(3, n_atoms=9, n_ops=30))
    for name, search, w in (("lmcut", "gbfs", 1.0), ("lmcut", "wastar", 2.5), ("hmax", "astar", 1.0)):
        ks = KernelSearch(bt, name)
        a, b = kernel_best_first(ks, search, w), kernel_best_first(ks, search, w, deferred=True)
        assert (a.ops, a.cost, a.stats.expansions, a.stats.evaluated) == (
            b.ops, b.cost, b.stats.expansions, b.stats.evaluated), (name, search)


def test_the_vault_costs_a_few_evaluations_per_expansion():
    bt = BitTask.of(_vault_task(40))
    ks = KernelSearch(bt, "lmcut")
    eager = kernel_best_first(ks, "astar")
    lazy = kernel_best_first(ks, "astar", deferred=True)
    assert eager.cost == lazy.cost == 2 * 40 + 3
    assert eager.stats.evaluated > 1600             # about one per cabinet per expansion
    assert lazy.stats.evaluated <= 2 * lazy.stats.expansions
    assert lazy.stats.generated == eager.stats.generated
    kept, opened, popped = ks.defer_probe
    assert kept and opened > 1600 and popped < 2 * lazy.stats.expansions


def _vault_task(n: int):
    from adlne.grounding import ground
    from planners.backends.goap.fd_order import in_fd_order

    model = load.load_file(VAULT, {"N": n})
    return in_fd_order(ground(model, determinisation="first", relevance=True), model, None)


def test_the_backend_defers_by_default_and_says_so():
    model = load.load_file(VAULT, {"N": 30})
    got = {e: solve(GOAPBackend(), model, parse_options(GOAPBackend, {"kernel": "numba", "evaluation": e}))
           for e in ("deferred", "eager")}
    assert GOAPBackend.options["evaluation"].default == "deferred"
    assert {e: (r.cost, r.length, r.details["evaluation"]) for e, r in got.items()} == {
        "deferred": (63, 63, "deferred"), "eager": (63, 63, "eager")}
    assert got["deferred"].details["evaluated"] * 4 < got["eager"].details["evaluated"]
    assert got["deferred"].details["deferred"]["kept"] is True and "deferred" not in got["eager"].details
    py = solve(GOAPBackend(), model, parse_options(GOAPBackend, {"kernel": "python"}))
    assert py.cost == 63 and "evaluation" not in py.details


@requires_shared
@pytest.mark.parametrize("name", ["elevators/task01", "gripper/task02", "logistics/task02",
                                  "blocks/task03"])
def test_deferred_astar_keeps_the_strips_costs(name):
    bt = strips_bittask(name)
    ks = KernelSearch(bt, "lmcut")
    eager = kernel_best_first(ks, "astar", ties=TIES["three"])
    lazy = kernel_best_first(ks, "astar", ties=TIES["three"], deferred=True)
    assert lazy.status == eager.status == "plan" and lazy.cost == eager.cost


@requires_shared
def test_deferred_evaluation_is_dropped_where_the_opened_states_are_popped_anyway():
    """gripper: nearly every state opened is popped (the bound is below h); after
    ``DEFER_PROBE`` opened states the search evaluates eagerly: at most a fifth more evaluations
    than the eager search (15,218 against 13,075: the parents' cuts evaluated again until then)."""
    bt = strips_bittask("gripper/task03")
    ks = KernelSearch(bt, "lmcut")
    eager = kernel_best_first(ks, "astar", ties=TIES["three"])
    lazy = kernel_best_first(ks, "astar", ties=TIES["three"], deferred=True)
    kept, opened, popped = ks.defer_probe
    assert not kept and opened == DEFER_PROBE and 2 * popped >= opened
    assert lazy.cost == eager.cost == 23
    assert eager.stats.evaluated <= lazy.stats.evaluated <= 1.2 * eager.stats.evaluated
