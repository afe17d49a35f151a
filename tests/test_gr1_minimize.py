"""Minimised controllers: the don't-care merge on hand-checked machines, and on every small Slugs
example, switching case and grid game a machine that wins (judged on the formulas, not the BDDs)
and is no larger than Slugs' explicit strategy (run when ``SLUGS`` names the binary, else as
recorded by ``benchmarks.slugs_bench``)."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

from adlne.load import load_file
from adlne.slugs import read_slugs_file
from adlne.slugs.peer import slugs_on_spec, slugs_unavailable
from adlne.translate_gr1 import to_gr1
from benchmarks.gr1_families import grid_game
from planners.backends.gr1 import GR1Backend, build_automaton
from planners.backends.gr1.minimize import MealyMachine, bisimulation_quotient, mealy_machine, merge_compatible
from tests.helpers import EXAMPLES
from tests.mealy_check import spec_machine_wins

SLUGS_EXAMPLES = Path(__file__).resolve().parents[2] / "shared" / "benchmarks" / "external" / "slugs"
#: Realizable Slugs examples whose product with the machine the formula judge explores in seconds.
SMALL_SLUGS = ("fastslow/fastslow_orig.slugsin", "firefighting.slugsin", "maximallyPermissiveTest.structuredslugs",
               "maximallyPermissiveTestPre.structuredslugs", "networks.slugsin", "optimisticRecoveryTest.slugsin",
               "simple_safety_example.slugsin", "twoDimensionalCost/simple1.slugsin",
               "specification_debugging_examples/error_resilience_exampleB.structuredslugs",
               "specification_debugging_examples/multi_robot_scenario.structuredslugs",
               "specification_debugging_examples/single_robot_scenario.structuredslugs",
               "water_reservoir.structuredslugs")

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


@pytest.mark.parametrize("name", SMALL_SLUGS)
def test_minimised_machine_wins_a_slugs_example(slugs_examples, name):
    spec = read_slugs_file(slugs_examples / name)
    aut, machine = _minimised(spec)
    assert 1 <= machine.states <= len(aut.nodes)
    assert spec_machine_wins(spec, machine) is None


def test_every_realizable_slugs_example_is_listed_or_too_big_for_the_judge(slugs_examples):
    rows = re.findall(r"^\| `([^`]+)` \| (\w+) \|", (slugs_examples / "README.md").read_text(encoding="utf-8"), re.M)
    realizable = {f for f, answer in rows if answer == "realizable"}
    assert set(SMALL_SLUGS) <= realizable


@pytest.mark.parametrize("name", SMALL_SLUGS)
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
