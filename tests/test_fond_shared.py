"""The labels of ../shared/benchmarks/external/fond/README.md, decided by the gr1 backend's FOND engine.

Strong-cyclic (the default for FOND PDDL) and strong (``solution=strong``) answers agree with the
README's "what we take as known" column, and every policy returned passes the independent judge
(``planners.policy_check``) for the kind it claims.
"""

from __future__ import annotations

import pytest

from adlne.pddl import load_pddl
from planners.base import Status, solve
from planners.policy_check import check_policy, read_policy_file
from planners.registry import get
from tests.helpers import SHARED, requires_shared

FOND = SHARED / "benchmarks" / "external" / "fond"
pytestmark = requires_shared

FR = "first-responders/domain-fixed.pddl"
# (domain, problem): labelled SC in the README
SC = [("faults/d_1_1-fixed.pddl", "faults/p_1_1.pddl"), ("faults/d_2_1-fixed.pddl", "faults/p_2_1.pddl"),
      ("faults/d_2_2-fixed.pddl", "faults/p_2_2.pddl"), ("faults/d_3_1-fixed.pddl", "faults/p_3_1.pddl"),
      ("faults/d_3_2-fixed.pddl", "faults/p_3_2.pddl"),
      (FR, "first-responders/p_1_1.pddl"), (FR, "first-responders/p_1_2.pddl"),
      (FR, "first-responders/p_1_3.pddl"), (FR, "first-responders/p_3_1.pddl"),
      ("acrobatics/domain.pddl", "acrobatics/p1.pddl"), ("acrobatics/domain.pddl", "acrobatics/p2.pddl"),
      ("acrobatics/domain.pddl", "acrobatics/p3.pddl"), ("acrobatics/domain.pddl", "acrobatics/p4.pddl"),
      ("acrobatics/domain.pddl", "acrobatics/p5.pddl"),
      ("beam-walk/domain.pddl", "beam-walk/p1.pddl"), ("beam-walk/domain.pddl", "beam-walk/p2.pddl"),
      ("beam-walk/domain.pddl", "beam-walk/p3.pddl"), ("beam-walk/domain.pddl", "beam-walk/p4.pddl"),
      ("bus-fare/domain.pddl", "bus-fare/p01.pddl")]
SC += [(f"blocksworld/domain-fixed.pddl", f"blocksworld/p{i}.pddl") for i in range(1, 6)]
# labelled SC and S
STRONG = [("triangle-tireworld/domain.pddl", "triangle-tireworld/p1.pddl"),
          ("triangle-tireworld/domain.pddl", "triangle-tireworld/p2.pddl"),
          ("st_faults/d_1_1.pddl", "st_faults/p_1_1.pddl"), ("st_faults/d_2_2.pddl", "st_faults/p_2_2.pddl"),
          ("st_faults/d_3_3.pddl", "st_faults/p_3_3.pddl"), ("climber/domain.pddl", "climber/p01.pddl"),
          ("zenotravel/domain.pddl", "zenotravel/p01.pddl")]
STRONG += [("elevators/domain.pddl", f"elevators/p0{i}.pddl") for i in range(1, 6)]
# labelled SC, not enough time for the fast suite here
SC_SLOW = [("triangle-tireworld/domain.pddl", "triangle-tireworld/p3.pddl"),
           ("triangle-tireworld/domain.pddl", "triangle-tireworld/p4.pddl"),
           ("zenotravel/domain.pddl", "zenotravel/p02.pddl"), ("zenotravel/domain.pddl", "zenotravel/p03.pddl")]


def answer(pair: tuple[str, str], solution: str, tmp_path) -> Status:
    model = load_pddl(FOND / pair[0], FOND / pair[1])
    path = tmp_path / "policy.json"
    r = solve(get("gr1"), model, {"solution": solution, "policy": str(path)}, deadline=120)
    assert r.status in (Status.REALIZABLE, Status.UNREALIZABLE), r.details.get("reason")
    if r.status is Status.REALIZABLE:
        rules, kind = read_policy_file(str(path), model)
        assert kind == solution
        v = check_policy(model, rules, solution)
        assert v.valid, v.reason
        assert v.states == r.details["policy_size"]
    return r.status


@pytest.mark.parametrize("pair", SC + STRONG + [pytest.param(p, marks=pytest.mark.slow) for p in SC_SLOW],
                         ids=lambda p: p[1])
def test_strong_cyclic_solvable(pair, tmp_path):
    assert answer(pair, "strong-cyclic", tmp_path) is Status.REALIZABLE


@pytest.mark.parametrize("pair", STRONG, ids=lambda p: p[1])
def test_strong_solvable(pair, tmp_path):
    assert answer(pair, "strong", tmp_path) is Status.REALIZABLE


@pytest.mark.parametrize("solution", ["strong-cyclic", "strong"])
def test_first_responders_p_2_1_is_proven_unsolvable(solution, tmp_path):
    assert answer((FR, "first-responders/p_2_1.pddl"), solution, tmp_path) is Status.UNREALIZABLE


def test_faults_p_1_1_has_no_strong_policy(tmp_path):
    # the operation can always fault, and repairing it returns to the initial state
    assert answer(("faults/d_1_1-fixed.pddl", "faults/p_1_1.pddl"), "strong", tmp_path) is Status.UNREALIZABLE
