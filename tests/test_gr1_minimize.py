"""Minimised controllers: the don't-care merge on hand-checked machines, and on every small Slugs
example, switching case and grid game a machine that wins (judged on the formulas, not the BDDs)
and is no larger than Slugs' explicit strategy (run when ``SLUGS`` names the binary, else as
recorded by ``benchmarks.slugs_bench``)."""

from __future__ import annotations

import json
import random
import re
from dataclasses import replace
from itertools import product
from pathlib import Path

import pytest

from adlne.expr import FALSE, Not, Var, conj, holds
from adlne.gr1spec import Part
from adlne.load import load_file
from adlne.slugs import read_slugs_file
from adlne.slugs.peer import slugs_on_spec, slugs_unavailable
from adlne.translate_gr1 import to_gr1
from benchmarks.gr1_families import grid_game
from planners.backends.gr1 import GR1Backend, build_automaton
from planners.backends.gr1.minimize import (MealyMachine, _reachable, bisimulation_quotient, mealy_machine,
                                           merge_compatible)
from tests.helpers import EXAMPLES
from tests.mealy_check import _InputSearch, compile_formula, spec_machine_wins

SLUGS_EXAMPLES = Path(__file__).resolve().parents[2] / "shared" / "benchmarks" / "external" / "slugs"
#: Every realizable Slugs example (the README's table); fastslow_ICRA's judge (18 inputs) takes seconds.
SMALL_SLUGS = ("fastslow/fastslow_orig.slugsin", "firefighting.slugsin", "maximallyPermissiveTest.structuredslugs",
               "maximallyPermissiveTestPre.structuredslugs", "networks.slugsin", "optimisticRecoveryTest.slugsin",
               "semantics_diference.slugsin", "simple_safety_example.slugsin", "twoDimensionalCost/simple1.slugsin",
               "twoDimensionalCost/simple2.slugsin", "twoDimensionalCost/simple3.slugsin",
               "twoDimensionalCost/simple4.slugsin",
               "twoDimensionalCost/sysInitRoboticsSemanticsTwoDimensionalCostExample.slugsin",
               "specification_debugging_examples/error_resilience_exampleA.structuredslugs",
               "specification_debugging_examples/error_resilience_exampleB.structuredslugs",
               "specification_debugging_examples/multi_robot_scenario.structuredslugs",
               "specification_debugging_examples/single_robot_scenario.structuredslugs",
               "two_customer_waiter.txt", "water_reservoir.structuredslugs")
#: The one whose judge takes several seconds: a slow test.
BIG_SLUGS = ("fastslow/fastslow_ICRA.slugsin",)
EVERY_SLUGS = SMALL_SLUGS + tuple(pytest.param(n, marks=pytest.mark.slow) for n in BIG_SLUGS)

X0, X1 = (0,), (1,)
Y0, Y1 = (0,), (1,)


def _machine(*rows):
    return MealyMachine(("x",), ("y",), 0, tuple(tuple(r) for r in rows))


def test_states_defined_on_disjoint_inputs_merge():
    # start -> 1 on x=0, -> 2 on x=1 (both entered with y=0); state 1 answers only x=0, state 2
    # only x=1 (don't-cares elsewhere), each staying put: bisimulation keeps both, the merge makes one
    m = _machine([(X0, Y0, 1), (X1, Y0, 2)], [(X0, Y0, 1)], [(X1, Y1, 2)])
    assert bisimulation_quotient(m).states == 2
    small = merge_compatible(m)
    assert small.states == 1
    assert small.step(1, {"x": 0}) == ({"y": 0}, 1) and small.step(1, {"x": 1}) == ({"y": 1}, 1)


def test_states_entered_with_different_outputs_are_merged_by_the_all_pairs_pass(monkeypatch):
    # the same machine, 2 entered with y=1: the first pass tries only same-output classes (a
    # heuristic's limit); the pass over every pair of the few classes left merges them
    m = _machine([(X0, Y0, 1), (X1, Y1, 2)], [(X0, Y0, 1)], [(X1, Y1, 2)])
    assert merge_compatible(m).states == 1
    import planners.backends.gr1.minimize as minimize
    monkeypatch.setattr(minimize, "MERGE_ALL_PAIRS", 0)
    assert merge_compatible(m).states == 2


def test_states_with_different_outputs_on_a_shared_input_stay_apart():
    m = _machine([(X0, Y0, 1), (X1, Y1, 2)], [(X0, Y1, 1)], [(X0, Y0, 2)])
    assert merge_compatible(m).states == 2


def test_a_conflict_among_successors_undoes_the_whole_merge():
    # 1 and 2 agree on x=0 (y=0), but their successors 3 and 4 answer x=0 with 1 and 0: merging 1
    # with 2 is undone (3 and 4 too); 3 conflicts with 1 and 2; 4 merges with 2 (it answers as 2)
    m = _machine([(X0, Y0, 1), (X1, Y0, 2)],
                 [(X0, Y0, 3)], [(X0, Y0, 4)],
                 [(X0, Y1, 3)], [(X0, Y0, 4)])
    small = merge_compatible(m)
    assert small.states == 3                  # 1, 3 and {2, 4}

    def run(inputs):
        q, outs = 0, []
        for x in inputs:
            y, q = small.step(q, {"x": x})
            outs.append(y["y"])
        return outs
    assert run([0, 0, 0, 0]) == [0, 0, 1, 1]  # through 1 and 3, as the original machine
    assert run([1, 0, 0, 0]) == [0, 0, 0, 0]  # through 2 and 4


def test_the_start_state_is_never_merged():
    m = _machine([(X0, Y0, 1)], [(X1, Y0, 1)])
    small = merge_compatible(m)
    assert small.states == 1 and small.step(0, {"x": 1}) is None


def _minimised(spec):
    strategy = GR1Backend().synthesize(spec)
    aut = build_automaton(strategy)
    return aut, strategy.minimal_machine(aut)


#: Slugs' ``--explicitStrategy`` sizes as ``benchmarks.slugs_bench`` recorded them (its command and
#: run times are in the file's ``meta``): the comparison where the binary is absent, as in CI.
RECORDED = Path(__file__).resolve().parents[1] / "benchmarks" / "results" / "gr1_slugs.json"


def _slugs_size(spec, source=None, row=""):
    """Slugs' size: from a run of the binary when ``SLUGS`` names one, else the recorded one."""
    why = slugs_unavailable()
    if why:
        rows = {r["name"]: r for r in json.loads(RECORDED.read_text(encoding="utf-8"))["rows"]}
        size = (rows.get(row, {}).get("slugs_strategy") or {}).get("strategy_states")
        if not size:
            pytest.skip(f"Slugs not run ({why}) and no size of {row!r} recorded in {RECORDED.name}")
        return size
    run = slugs_on_spec(spec, True, 60, source)
    if run.status != "realizable":
        pytest.skip(f"Slugs gave no strategy ({run.status}: {run.reason})")
    return run.strategy_states


@pytest.fixture(scope="module")
def slugs_examples():
    if not (SLUGS_EXAMPLES / "README.md").is_file():
        pytest.skip(f"Slugs' examples are not here ({SLUGS_EXAMPLES})")
    return SLUGS_EXAMPLES


@pytest.mark.parametrize("name", EVERY_SLUGS)
def test_minimised_machine_wins_a_slugs_example(slugs_examples, name):
    spec = read_slugs_file(slugs_examples / name)
    aut, machine = _minimised(spec)
    assert 1 <= machine.states <= len(aut.nodes)
    assert spec_machine_wins(spec, machine) is None


def test_every_realizable_slugs_example_is_judged(slugs_examples):
    rows = re.findall(r"^\| `([^`]+)` \| (\w+) \|", (slugs_examples / "README.md").read_text(encoding="utf-8"), re.M)
    realizable = {f for f, answer in rows if answer == "realizable"}
    assert set(SMALL_SLUGS + BIG_SLUGS) == realizable


@pytest.mark.parametrize("name", EVERY_SLUGS)
def test_minimised_machine_is_not_larger_than_slugs(slugs_examples, name):
    spec = read_slugs_file(slugs_examples / name)
    _, machine = _minimised(spec)
    assert machine.states <= _slugs_size(spec, slugs_examples / name, Path(name).name.split(".")[0])


@pytest.mark.parametrize("n", [8, 16])
def test_minimised_grid_machine_wins_and_is_smaller_than_slugs(n):
    spec = grid_game(n)
    aut, machine = _minimised(spec)
    assert machine.states < len(aut.nodes)
    assert spec_machine_wins(spec, machine) is None
    if n == 16:
        assert machine.states <= _slugs_size(spec, row="grid 16")


@pytest.mark.slow
@pytest.mark.parametrize("case", [1, 7])
def test_minimised_switching_machine_wins_and_is_smaller_than_slugs(case):
    spec = to_gr1(load_file(EXAMPLES / "switching" / f"case{case}.adl"))
    aut, machine = _minimised(spec)
    assert spec_machine_wins(spec, machine) is None
    assert machine.states <= _slugs_size(spec, row=f"case {case}")


def test_the_formula_judge_refuses_a_machine_that_loses():
    spec = grid_game(8)
    _, good = _minimised(spec)
    corner = good.transitions[0][0][1]                      # the robot starts at (0, 0)
    stay = MealyMachine(good.inputs, good.outputs, 0,       # and then stays there for ever
                        (good.transitions[0], tuple(((oy,), corner, 1) for oy in range(8))))
    assert spec_machine_wins(spec, stay) == "a fair cycle avoids SYS_LIVENESS 2 for ever"
    east = MealyMachine(good.inputs, good.outputs, 0,       # a jump of two cells
                        (good.transitions[0], tuple(((oy,), (2, 0), 1) for oy in range(8))))
    assert "breaks SYS_TRANS" in spec_machine_wins(spec, east)
    dumb = MealyMachine(good.inputs, good.outputs, 0, (good.transitions[0], ()))
    assert spec_machine_wins(spec, dumb).startswith("the machine has no move")


def _formulas(spec):
    return [p.formula for part in (spec.env_init, spec.sys_init, spec.env_trans, spec.sys_trans,
                                   spec.env_liveness, spec.sys_liveness) for p in part]


@pytest.mark.parametrize("name", ["two_customer_waiter.txt", "fastslow/fastslow_ICRA.slugsin",
                                  "specification_debugging_examples/multi_robot_scenario.structuredslugs"])
def test_compiled_formulas_agree_with_holds(slugs_examples, name):
    spec = read_slugs_file(slugs_examples / name)
    names = [v.name for v in spec.variables]
    rng = random.Random(17)
    for formula in _formulas(spec):
        fn = compile_formula(formula, names, names)
        for _ in range(200):
            c = tuple(rng.randint(v.lo, v.hi) for v in spec.variables)
            n = tuple(rng.randint(v.lo, v.hi) for v in spec.variables)
            assert fn(c, n) == holds(formula, dict(zip(names, c)), dict(zip(names, n)))


def test_a_formula_too_deep_for_python_is_evaluated_by_holds():
    deep = Var("x")
    for _ in range(3000):
        deep = Not(deep)                      # even: x
    fn = compile_formula(deep, ["x"])
    assert fn((1,), ()) is True and fn((0,), ()) is False


@pytest.mark.parametrize("name", ["two_customer_waiter.txt", "fastslow/fastslow_ICRA.slugsin"])
def test_the_input_search_finds_exactly_the_allowed_inputs(slugs_examples, name):
    spec = read_slugs_file(slugs_examples / name)
    names = [v.name for v in spec.variables]
    ins = [v.name for v in spec.inputs]
    env_trans = conj(*(p.formula for p in spec.env_trans))
    search = _InputSearch(spec, names, env_trans)
    full = compile_formula(env_trans, names, ins)
    every = list(product(*(range(v.lo, v.hi + 1) for v in spec.inputs)))
    rng = random.Random(3)
    for _ in range(3):
        v = tuple(rng.randint(x.lo, x.hi) for x in spec.variables)
        expected = [x for x in every if full(v, x)]
        assert search.allowed(v) == expected
        if len(every) <= 64:                  # and by the tree evaluator itself
            assert expected == [x for x in every if holds(env_trans, dict(zip(names, v)), dict(zip(ins, x)))]


def test_the_judge_refuses_losing_machines_of_two_customer_waiter(slugs_examples):
    spec = read_slugs_file(slugs_examples / "two_customer_waiter.txt")
    strategy = GR1Backend().synthesize(spec)
    aut = build_automaton(strategy)
    enc = strategy.game.enc
    outs = tuple(v.name for v in enc.outputs)
    full = mealy_machine(aut, tuple(v.name for v in enc.inputs), outs, outs)
    assert spec_machine_wins(spec, full) is None
    names = [v.name for v in spec.variables]
    sys_trans = conj(*(p.formula for p in spec.sys_trans))
    # one move of a node the machine reaches answered with outputs that break SYS_TRANS (by
    # holds): refused there (the machine reaches one initial node per initial input, not all)
    q = _reachable(full)[40]
    x, _, nxt = full.transitions[q][0]
    v = tuple(dict(aut.nodes[q].values)[n] for n in names)
    bad = next(z for z in product(*(range(o.lo, o.hi + 1) for o in spec.outputs))
               if not holds(sys_trans, dict(zip(names, v)), dict(zip(names, x + z))))
    rows = list(full.transitions)
    rows[q] = ((x, bad, nxt),) + rows[q][1:]
    broken = MealyMachine(full.inputs, full.outputs, full.start, tuple(rows))
    assert spec_machine_wins(spec, broken) == f"memory state {q}: the move {v} -> {x + bad} breaks SYS_TRANS"
    rows[q] = full.transitions[q][1:]                   # that input not answered at all
    mute = MealyMachine(full.inputs, full.outputs, full.start, tuple(rows))
    assert spec_machine_wins(spec, mute).startswith(f"the machine has no move: memory state {q}, state {v}")
    # a goal no play meets: the merged machine's fair cycles are found and it is refused
    merged = strategy.minimal_machine(aut)
    never = replace(spec, sys_liveness=spec.sys_liveness + (Part(FALSE),))
    k = len(never.sys_liveness)
    assert spec_machine_wins(never, merged) == f"a fair cycle avoids SYS_LIVENESS {k} for ever"
    assert spec_machine_wins(spec, merged) is None


@pytest.mark.parametrize("example", ["switching/case7.adl", "tgrid.adl", "dynamic_navigation.adl"])
def test_the_numpy_refinement_is_the_dict_refinement(example, monkeypatch):
    import planners.backends.gr1.minimize as minimize
    strategy = GR1Backend().synthesize(load_file(EXAMPLES / example))
    enc = strategy.game.enc
    outs = tuple(v.name for v in enc.outputs)
    machine = mealy_machine(build_automaton(strategy), tuple(v.name for v in enc.inputs), outs, outs)
    monkeypatch.setattr(minimize, "BULK_STATES", 10 ** 9)                 # a dict of signatures per round
    by_dicts = bisimulation_quotient(machine)
    monkeypatch.setattr(minimize, "BULK_STATES", 0)                       # a numpy pass per round
    assert minimize._refine_rows(machine, _reachable(machine), minimize.Deadline.never()) is not None
    assert bisimulation_quotient(machine) == by_dicts and by_dicts.states < len(machine.transitions) - 1


def test_the_numpy_refinement_leaves_a_label_met_twice_to_the_dicts(monkeypatch):
    import planners.backends.gr1.minimize as minimize
    monkeypatch.setattr(minimize, "BULK_STATES", 0)
    # state 1 has (x=0, y=0) twice, to 2 and to 3, which are bisimilar: they become one block
    m = _machine([(X0, Y0, 1)], [(X0, Y0, 2), (X0, Y0, 3)], [(X0, Y1, 2)], [(X0, Y1, 3)])
    assert minimize._refine_rows(m, _reachable(m), minimize.Deadline.never()) is None
    q = bisimulation_quotient(m)
    assert len(q.transitions) == 3 and q.transitions[1][0] == (X0, Y0, 2) and q.transitions[2] == ((X0, Y1, 2),)


def test_the_mealy_machine_of_a_columns_automaton_is_that_of_its_nodes(monkeypatch):
    import planners.backends.gr1.export as export
    monkeypatch.setattr(export, "BULK_STATES", 0)            # the numpy numbering and its columns
    strategy = GR1Backend().synthesize(load_file(EXAMPLES / "switching/case7.adl"))
    aut = build_automaton(strategy)
    assert isinstance(aut.nodes, export.NodeColumns)
    enc = strategy.game.enc
    ins, outs = tuple(v.name for v in enc.inputs), tuple(v.name for v in enc.outputs)
    as_nodes = export.Automaton(aut.variables, tuple(aut.nodes), aut.initial)
    assert mealy_machine(aut, ins, outs, outs) == mealy_machine(as_nodes, ins, outs, outs)
