"""LM-cut's supporter tie orders (``kernels.lmcut_value``'s ``tie``) and the search kernel's lazy
maximum over them (``search_kernel.run``, option ``ties``): every order is admissible on every
state of random tasks; the maximum keeps A*'s costs (the Python loop's and the STRIPS README's
optimal lengths) with fewer expansions on elevators, and is dropped where the raised states
were expanded anyway (gripper)."""

from __future__ import annotations

import pytest

from planners.backends.goap import GOAPBackend
from planners.backends.goap import heuristics as H
from planners.backends.goap.backend import TIES
from planners.backends.goap.bitset import BitTask
from planners.backends.goap.kernels import UNREACHED, FlatRelaxed
from planners.backends.goap.search import best_first, kernel_best_first
from planners.backends.goap.search_kernel import TIES_PROBE, KernelSearch
from planners.base import parse_options, solve
from adlne.pddl import load_pddl
from tests.helpers import SHARED, requires_shared, strips_bittask
from tests.test_goap import perfect, random_task, with_counter


def test_every_tie_order_is_admissible_on_every_state_of_random_tasks():
    """Every ``tie`` (bits 0-1: the exploration's orders; bit 2: the published precondition choice
    instead of goal zone and border detection), and the Python LM-cut the same as the kernel for
    ``tie`` 0 and 4. Regression: a tie that moved a supporter to a fact of the state with h_max 0
    (no root of the cut search) gave 10 on state 40 of ``random_task(0)``, whose h* is 8."""
    differ = 0
    for seed in range(40):
        for task in (random_task(seed), random_task(seed, n_atoms=9, n_ops=30),
                     with_counter(random_task(seed, n_atoms=4, n_ops=6), 4)):
            bt = BitTask.of(task)
            hstar, flat = perfect(bt), FlatRelaxed.of(H.RelaxedTask(bt))
            hmax = H.make("hmax", bt, "python")
            python = {t: H.LMCut(bt, kernel="python", tie=t) for t in H.PYTHON_TIES}
            for s in range(1 << bt.n_atoms):
                values = [flat.lmcut(s, tie) for tie in range(8)]
                if hstar[s] == float("inf") and hmax(s) == H.INF:
                    assert values == [UNREACHED] * 8
                    assert all(lm(s) == H.INF for lm in python.values())
                    continue
                assert [python[t](s) for t in H.PYTHON_TIES] == [values[t] for t in H.PYTHON_TIES]
                for v in values:
                    assert hmax(s) <= v <= hstar[s], (seed, s, values, hstar[s])
                differ += len(set(values)) > 1
    assert differ > 0       # the orders are not all the same function


@requires_shared
def test_the_orders_differ_on_elevators_task04s_initial_state():
    bt = strips_bittask("elevators/task04")
    flat = FlatRelaxed.of(H.RelaxedTask(bt))
    assert [flat.lmcut(bt.initial, tie) for tie in range(8)] == [12, 12, 9, 9, 10, 10, 11, 12]


@pytest.mark.parametrize("ties", sorted(TIES.values()))
def test_the_maximum_keeps_the_costs_of_astar_on_random_tasks(ties):
    for seed in range(40):
        for task in (random_task(seed), random_task(seed, n_atoms=9, n_ops=30)):
            bt = BitTask.of(task)
            expected = best_first(bt, H.make("lmcut", bt, "numba"), "astar")
            out = kernel_best_first(KernelSearch(bt, "lmcut"), "astar", ties=ties)
            assert (out.status, out.cost) == (expected.status, expected.cost), seed
            if not ties:
                assert out.ops == expected.ops and out.stats.expansions == expected.stats.expansions


#: the STRIPS README's optimal lengths
OPTIMAL = {"elevators/task01": 14, "elevators/task02": 9, "satellite/task02": 13,
           "logistics/task01": 20, "gripper/task03": 23}


@requires_shared
@pytest.mark.parametrize("name", sorted(OPTIMAL))
def test_the_maximum_keeps_the_optimal_lengths_of_strips_tasks(name):
    bt = strips_bittask(name)
    ks = KernelSearch(bt, "lmcut")
    one, two = (kernel_best_first(ks, "astar", ties=TIES[k]) for k in ("one", "two"))
    assert one.cost == two.cost == OPTIMAL[name]
    assert two.stats.expansions <= one.stats.expansions + 1


@requires_shared
def test_elevators_expands_fewer_states_and_gripper_drops_the_other_order():
    ks = KernelSearch(strips_bittask("elevators/task01"), "lmcut")
    one, two = (kernel_best_first(ks, "astar", ties=TIES[k]) for k in ("one", "two"))
    assert one.stats.expansions == 438 and two.stats.expansions == 397
    asked, raised, active = ks.tie_probe[0], ks.tie_probe[1], ks.tie_probe[2]
    assert 0 < raised <= asked < TIES_PROBE and active == TIES["two"]   # too short to be probed
    ks = KernelSearch(strips_bittask("gripper/task03"), "lmcut")
    out = kernel_best_first(ks, "astar", ties=TIES["two"])
    assert out.cost == 23 and ks.tie_probe[2] == 0          # dropped, after 4000 states asked
    assert TIES_PROBE <= ks.tie_probe[0] < out.stats.expansions


@requires_shared
def test_the_published_choice_as_a_third_order_keeps_costs_and_expands_fewer():
    """``three`` adds the published precondition choice (tie bit ``PUBLISHED``) to ``two``."""
    assert TIES["three"] == TIES["two"] | 1 << H.PUBLISHED
    folder = SHARED / "benchmarks" / "external" / "ipc-costs" / "elevators-opt08-strips"
    model = load_pddl(folder / "domain.pddl", folder / "p01.pddl")
    got = {t: solve(GOAPBackend(), model, parse_options(GOAPBackend, {"kernel": "numba", "ties": t,
                                                                     "evaluation": "eager"}))
           for t in ("one", "two", "three")}
    assert {t: (r.cost, r.details["expansions"]) for t, r in got.items()} == {
        "one": (42, 749), "two": (42, 538), "three": (42, 418)}
    assert GOAPBackend.options["ties"].default == "three"


@requires_shared
@pytest.mark.parametrize("ties", ["one", "two", "three"])
def test_the_backend_reports_the_tie_orders_of_the_kernel(ties):
    folder = SHARED / "benchmarks" / "external" / "strips" / "elevators"
    model = load_pddl(folder / "domain.pddl", folder / "task01.pddl")
    r = solve(GOAPBackend(), model, parse_options(GOAPBackend, {"kernel": "numba", "ties": ties,
                                                                "evaluation": "eager"}))
    assert r.cost == 14 and r.details["ties"] == ties and r.details["optimal"] is True
    assert r.details["expansions"] == {"one": 393, "two": 382, "three": 323}[ties]
    py = solve(GOAPBackend(), model, parse_options(GOAPBackend, {"kernel": "python", "ties": ties}))
    assert py.cost == 14 and "ties" not in py.details and py.details["expansions"] == 393


@requires_shared
def test_auto_runs_the_kernel_from_the_start_on_a_task_of_50_atoms_or_more():
    from planners.backends.goap.backend import KERNEL_FROM_ATOMS
    from planners.backends.goap.search import loop_cached

    kernel_best_first(KernelSearch(strips_bittask("blocks/task01"), "lmcut"))   # the code cached
    assert loop_cached()
    folder = SHARED / "benchmarks" / "external" / "strips"
    for name, atoms, loop in (("elevators/task01", 61, "numba (auto: a task of 50 atoms or more)"),
                              ("blocks/task01", 29, "python")):
        domain, task = name.split("/")
        assert (strips_bittask(name).n_atoms >= KERNEL_FROM_ATOMS) == (atoms >= 50)
        model = load_pddl(folder / domain / "domain.pddl", folder / domain / f"{task}.pddl")
        r = solve(GOAPBackend(), model, parse_options(GOAPBackend, {}))
        assert r.details["loop"] == loop and r.details["optimal"] is True
