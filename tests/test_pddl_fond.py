"""The strong-solvability labels of ../shared/benchmarks/external/fond/README.md, decided by gr1.

GR(1) realizability of the converted game (no fairness) is strong solvability: the problems the
README knows to be strong-solvable (S) are realizable, and first-responders/p_2_1 (not even
weakly solvable) is unrealizable. With ``fairness="outcomes"`` (fair outcomes, docs/fair.md)
realizable means strong-cyclic solvable and unrealizable means not (exact).
"""

from __future__ import annotations

import pytest

from adlne.pddl import load_pddl
from planners.base import Status, solve
from tests.helpers import SHARED, requires_shared

FOND = SHARED / "benchmarks" / "external" / "fond"

pytestmark = requires_shared
from planners.backends import gr1

# realizability is all these labels speak of (gr1's default variable order, action bits on top,
# keeps the transition relations of these many-action models small)
OPTIONS = {"realizability_only": True, "fond": "game"}   # the BDD game, not the explicit FOND engine

# (domain, problem), all labelled S in the README
STRONG = [("triangle-tireworld/domain.pddl", "triangle-tireworld/p1.pddl"),
          ("triangle-tireworld/domain.pddl", "triangle-tireworld/p2.pddl"),
          ("elevators/domain.pddl", "elevators/p02.pddl"),
          ("st_faults/d_1_1.pddl", "st_faults/p_1_1.pddl"),
          ("st_faults/d_2_2.pddl", "st_faults/p_2_2.pddl"),
          ("climber/domain.pddl", "climber/p01.pddl")]
STRONG_SLOW = [("elevators/domain.pddl", f"elevators/p0{i}.pddl") for i in (1, 3, 4, 5)] + [
    ("st_faults/d_3_3.pddl", "st_faults/p_3_3.pddl"), ("zenotravel/domain.pddl", "zenotravel/p01.pddl")]
# labelled SC, solved with outcome fairness (acrobatics, beam-walk and bus-fare were beyond the window encoding)
STRONG_CYCLIC = [("faults/d_1_1-fixed.pddl", "faults/p_1_1.pddl"), ("faults/d_2_1-fixed.pddl", "faults/p_2_1.pddl"),
                 ("first-responders/domain-fixed.pddl", "first-responders/p_1_1.pddl"),
                 ("first-responders/domain-fixed.pddl", "first-responders/p_1_2.pddl"),
                 ("acrobatics/domain.pddl", "acrobatics/p1.pddl"), ("acrobatics/domain.pddl", "acrobatics/p2.pddl"),
                 ("beam-walk/domain.pddl", "beam-walk/p1.pddl"), ("bus-fare/domain.pddl", "bus-fare/p01.pddl"),
                 ("triangle-tireworld/domain.pddl", "triangle-tireworld/p1.pddl")]
STRONG_CYCLIC_SLOW = [("faults/d_2_2-fixed.pddl", "faults/p_2_2.pddl"),
                      ("faults/d_3_1-fixed.pddl", "faults/p_3_1.pddl"),
                      ("first-responders/domain-fixed.pddl", "first-responders/p_1_3.pddl"),
                      ("triangle-tireworld/domain.pddl", "triangle-tireworld/p2.pddl")]


def status(domain: str, problem: str, **opts) -> Status:
    r = solve(gr1.GR1Backend(), load_pddl(FOND / domain, FOND / problem, **opts), OPTIONS, deadline=120)
    assert r.status in (Status.REALIZABLE, Status.UNREALIZABLE), r.details.get("reason")
    return r.status


@pytest.mark.parametrize("pair", STRONG + [pytest.param(p, marks=pytest.mark.slow) for p in STRONG_SLOW],
                         ids=lambda p: p[1])
def test_strong_solvable_problems_are_realizable(pair):
    assert status(*pair) is Status.REALIZABLE


@pytest.mark.parametrize("fairness", ["none", "outcomes"])
def test_first_responders_p_2_1_is_unrealizable(fairness):
    assert status("first-responders/domain-fixed.pddl", "first-responders/p_2_1.pddl",
                  fairness=fairness) is Status.UNREALIZABLE


def test_faults_p_1_1_is_not_strong_solvable():
    # the operation can always fault, and repairing it returns to the initial state
    assert status("faults/d_1_1-fixed.pddl", "faults/p_1_1.pddl") is Status.UNREALIZABLE


@pytest.mark.parametrize("pair", STRONG_CYCLIC + [pytest.param(p, marks=pytest.mark.slow)
                                                  for p in STRONG_CYCLIC_SLOW], ids=lambda p: p[1])
def test_strong_cyclic_problems_are_realizable_with_outcome_fairness(pair):
    assert status(*pair, fairness="outcomes") is Status.REALIZABLE
