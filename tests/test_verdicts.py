"""The verdict of ``planners compare``: one unit test per rule of ``comparisons.equivalence.judge``.

The model is issue 11's example: the cheapest plan (7 steps, cost 9) is longer than the
shortest one (6 steps, cost 12), so a cost-optimal and a length-optimal backend are both right.
"""

from __future__ import annotations

import json

from click.testing import CliRunner

from adlne.conditions import corollary_conditions
from adlne.load import load_file
from comparisons.cli import compare_command
from comparisons.equivalence import (EQUIVALENT, INCONCLUSIVE, NOT_APPLICABLE, NOT_EQUIVALENT,
                                     Reference, judge)
from planners.base import Result, Status
from tests.compare_helpers import write_crossing
from tests.helpers import ROOT

COST_FILE = ROOT / "tests" / "data" / "cost_vs_length.adl"
MODEL = load_file(COST_FILE)
SHORT = ("teleport", "walk", "walk", "walk", "walk", "finish")   # 6 steps, cost 12
CHEAP = ("walk",) * 6 + ("finish",)                              # 7 steps, cost 9
REFERENCE = Reference(SHORT, 9)


def plan(name: str, steps: tuple[str, ...], optimal: str | None) -> Result:
    return Result(Status.PLAN, name, plan=steps, length=len(steps), optimal=optimal)


def verdict(*results: Result, reference: Reference = REFERENCE, model=MODEL):
    return judge(model, corollary_conditions(model), {r.backend: r for r in results}, reference)


def test_a_broken_condition_is_not_applicable(tmp_path):
    crossing = load_file(write_crossing(tmp_path))
    v = verdict(plan("a", SHORT, None), model=crossing, reference=Reference(why="not run"))
    assert v.verdict == NOT_APPLICABLE and v.summary.startswith("Corollary 3.1.2 does not apply")


def test_solvability_must_agree_with_the_reference():
    v = verdict(plan("a", SHORT, "length"), Result(Status.NO_PLAN, "b"))
    assert v.verdict == NOT_EQUIVALENT
    assert v.disagreements == ("b: no_plan, but a plan of 6 actions exists (reference breadth-first search)",)


def test_every_plan_must_be_valid():
    v = verdict(plan("a", SHORT, "length"), plan("b", ("finish",), None))
    assert v.verdict == NOT_EQUIVALENT
    assert v.disagreements[0].startswith("b: the plan is not valid: step 1, finish: precondition false")


def test_a_plan_claimed_shortest_must_have_the_shortest_length():
    v = verdict(plan("a", SHORT, "length"), plan("b", CHEAP, "length"))
    assert v.verdict == NOT_EQUIVALENT
    assert v.disagreements == ("b: a plan of 7 actions claimed shortest, the optimum has 6",)


def test_a_plan_claimed_cheapest_must_have_the_cheapest_cost():
    v = verdict(plan("a", CHEAP, "cost"), plan("b", SHORT, "cost"))
    assert v.verdict == NOT_EQUIVALENT
    assert v.disagreements == ("b: a plan of cost 12 claimed cheapest, the optimum costs 9",)


def test_a_plan_that_claims_nothing_is_judged_on_validity_only():
    v = verdict(plan("a", SHORT, "length"), plan("b", CHEAP, None))
    assert v.verdict == EQUIVALENT
    assert v.judged == ("a: length 6", "b: validity (7 actions, no optimality claimed)")


def test_the_cost_example_is_equivalent_and_names_what_was_judged():
    v = verdict(plan("goap", CHEAP, "cost"), plan("sat", SHORT, "length"))
    assert v.verdict == EQUIVALENT
    assert v.judged == ("goap: cost 9", "sat: length 6")
    assert v.summary == ("goap, sat agree: valid plans (goap cost 9, the optimum; "
                         "sat 6 actions, the optimum)")


def test_one_answer_is_not_an_agreement():
    v = verdict(plan("a", SHORT, "length"), Result(Status.TIMEOUT, "b", details={"reason": "late"}))
    assert v.verdict == INCONCLUSIVE
    assert v.summary.startswith("only a answered; equivalence needs at least 2 answering backends")


def test_no_answer_at_all_is_inconclusive():
    v = verdict(Result(Status.TIMEOUT, "b", details={"reason": "late"}))
    assert v.verdict == INCONCLUSIVE and v.summary == "no backend gave an answer to compare"


def test_compare_on_the_cost_example_says_equivalent():
    result = CliRunner().invoke(compare_command, [str(COST_FILE), "--json"], catch_exceptions=False)
    out = json.loads(result.stdout)
    assert result.exit_code == 0 and out["verdict"] == "equivalent"
    assert out["results"]["goap"]["length"] == 7 and out["results"]["goap"]["cost"] == 9
    assert out["results"]["goap"]["optimal"] == "cost"
    assert out["results"]["sat"]["length"] == out["results"]["gr1"]["length"] == 6
    # every installed backend is compared; the symbolic backend's plan is cost-optimal too
    assert out["results"]["symbolic"]["cost"] == 9 and out["results"]["symbolic"]["optimal"] == "cost"
    assert out["equivalence"]["judged"] == ["goap: cost 9", "gr1: length 6", "sat: length 6", "symbolic: cost 9"]
    assert (out["equivalence"]["optimum"], out["equivalence"]["optimum_cost"]) == (6, 9)


def test_greedy_goap_claims_no_optimality():
    result = CliRunner().invoke(compare_command, [str(COST_FILE), "--backends", "goap,sat", "--opt",
                                                  "goap.search=gbfs", "--json"], catch_exceptions=False)
    out = json.loads(result.stdout)
    assert out["results"]["goap"]["optimal"] is None
    assert out["verdict"] == "equivalent"
