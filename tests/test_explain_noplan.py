"""No-plan explanations (``planners.explain.noplan``), with exact expected output.

The vault with faults switched on by ``-D`` (``tests/explain_cases/vault_faults.adl``), IPC-style
STRIPS problems that cannot be solved (the IPC logistics domain with a city that has no airport,
and a goal that asks a package to be in a truck and at an airport at once), and the unsolvable
FOND problem first-responders p_2_1 (no plan even with every outcome going the planner's way).
Each explanation is checked against the reference semantics: no reachable state satisfies a
reported set, and every smaller part of it is satisfied by some reachable state.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from adlne.expr import holds, to_text
from adlne.load import load_file
from adlne.semantics import reachable_states
from planners.base import Status
from planners.explain.noplan import explain_no_plan, goal_conjuncts
from tests.explain_helpers import at_root, run  # noqa: F401 (at_root: a fixture)
from tests.helpers import ExpiresAfter

pytestmark = pytest.mark.usefixtures("at_root")  # the expected outputs name the files from the root

VAULT = "tests/explain_cases/vault_faults.adl"

VAULT_CASES = [
    (('NO_SURVEY=2',), """\
tests/explain_cases/vault_faults.adl: no plan; 1 minimal set of Goal conjuncts that no reachable state satisfies together (S s)
  tests/explain_cases/vault_faults.adl:50:1  Goal conjunct: surveyed[2]
      | Goal({docked, forall X in 1..N: surveyed[X], forall X in 1..N, X = AWAY: at_cabinet[X]})
No plan reaches the Goal at line 50 (20 reachable states, all explored).
- surveyed[2] is never reached:
    no action writes surveyed[2], and surveyed[2] is false from the start
(classical reading: 1 variable(s) no SYS action writes are static: surveyed[2]=0; the goal is a derived atom <goal> kept up to date by every operator; 9 operators grounded (0 without effect dropped), 8 relaxed-reachable)
"""),
    (('NO_MOVE=3',), """\
tests/explain_cases/vault_faults.adl: no plan; 1 minimal set of Goal conjuncts that no reachable state satisfies together (S s)
  tests/explain_cases/vault_faults.adl:50:1  Goal conjunct: surveyed[3]
      | Goal({docked, forall X in 1..N: surveyed[X], forall X in 1..N, X = AWAY: at_cabinet[X]})
No plan reaches the Goal at line 50 (16 reachable states, all explored).
- surveyed[3] is never reached:
    survey[3] (line 32) would make surveyed[3] true, but it needs at_cabinet[3], which is never reached:
      no action makes at_cabinet[3] true, and at_cabinet[3] is false from the start
(classical reading: 9 operators grounded (0 without effect dropped), 7 relaxed-reachable)
"""),
    (('AWAY=1',), """\
tests/explain_cases/vault_faults.adl: no plan; 1 minimal set of Goal conjuncts that no reachable state satisfies together (S s)
  tests/explain_cases/vault_faults.adl:50:1  Goal conjunct: docked
      | Goal({docked, forall X in 1..N: surveyed[X], forall X in 1..N, X = AWAY: at_cabinet[X]})
  tests/explain_cases/vault_faults.adl:50:1  Goal conjunct: at_cabinet[1]
      | Goal({docked, forall X in 1..N: surveyed[X], forall X in 1..N, X = AWAY: at_cabinet[X]})
No plan reaches the Goal at line 50 (40 reachable states, all explored).
- docked and at_cabinet[1] are mutually exclusive in every reachable state (checked in all 40 reachable states)
(classical reading: 10 operators grounded (0 without effect dropped), 9 relaxed-reachable)
"""),
    (('LOW=1',), """\
tests/explain_cases/vault_faults.adl: no plan; 3 minimal sets of Goal conjuncts that no reachable state satisfies together (S s)
set 1:
  tests/explain_cases/vault_faults.adl:50:1  Goal conjunct: surveyed[1]
      | Goal({docked, forall X in 1..N: surveyed[X], forall X in 1..N, X = AWAY: at_cabinet[X]})
set 2:
  tests/explain_cases/vault_faults.adl:50:1  Goal conjunct: surveyed[2]
      | Goal({docked, forall X in 1..N: surveyed[X], forall X in 1..N, X = AWAY: at_cabinet[X]})
set 3:
  tests/explain_cases/vault_faults.adl:50:1  Goal conjunct: surveyed[3]
      | Goal({docked, forall X in 1..N: surveyed[X], forall X in 1..N, X = AWAY: at_cabinet[X]})
No plan reaches the Goal at line 50 (1 reachable state, all explored).
- surveyed[1] is never reached:
    survey[1] (line 32) would make surveyed[1] true, but it needs at_cabinet[1], which is never reached:
      moveTo[1] (line 23) would make at_cabinet[1] true, but it needs !docked, which is never reached:
        unDock (line 37) would make !docked true, but it needs !battery_low, which is never reached:
          no action writes battery_low, and battery_low is true from the start
- surveyed[2] is never reached:
    survey[2] (line 32) would make surveyed[2] true, but it needs at_cabinet[2], which is never reached:
      moveTo[2] (line 23) would make at_cabinet[2] true, but it needs !docked, which is never reached (see above)
- surveyed[3] is never reached:
    survey[3] (line 32) would make surveyed[3] true, but it needs at_cabinet[3], which is never reached:
      moveTo[3] (line 23) would make at_cabinet[3] true, but it needs !docked, which is never reached (see above)
(classical reading: 1 variable(s) no SYS action writes are static: battery_low=1; 2 operators grounded (0 without effect dropped), 0 relaxed-reachable)
"""),
    (('NO_MOVE=2', 'NO_SURVEY=3'), """\
tests/explain_cases/vault_faults.adl: no plan; 2 minimal sets of Goal conjuncts that no reachable state satisfies together (S s)
set 1:
  tests/explain_cases/vault_faults.adl:50:1  Goal conjunct: surveyed[2]
      | Goal({docked, forall X in 1..N: surveyed[X], forall X in 1..N, X = AWAY: at_cabinet[X]})
set 2:
  tests/explain_cases/vault_faults.adl:50:1  Goal conjunct: surveyed[3]
      | Goal({docked, forall X in 1..N: surveyed[X], forall X in 1..N, X = AWAY: at_cabinet[X]})
No plan reaches the Goal at line 50 (8 reachable states, all explored).
- surveyed[2] is never reached:
    survey[2] (line 32) would make surveyed[2] true, but it needs at_cabinet[2], which is never reached:
      no action makes at_cabinet[2] true, and at_cabinet[2] is false from the start
- surveyed[3] is never reached:
    no action writes surveyed[3], and surveyed[3] is false from the start
(classical reading: 1 variable(s) no SYS action writes are static: surveyed[3]=0; the goal is a derived atom <goal> kept up to date by every operator; 8 operators grounded (0 without effect dropped), 6 relaxed-reachable)
"""),
]

ISLAND = """\
(define (problem logistics-island)
(:domain logistics)
(:objects
 apn1 - airplane
 apt1 apt2 - airport
 pos1 pos2 pos3 - location
 cit1 cit2 cit3 - city
 tru1 tru2 tru3 - truck
 obj11 obj31 - package)
(:init (at apn1 apt2) (at tru1 pos1) (at tru2 pos2) (at tru3 pos3) (at obj11 pos1) (at obj31 pos3)
 (in-city pos1 cit1) (in-city apt1 cit1) (in-city pos2 cit2) (in-city apt2 cit2) (in-city pos3 cit3))
(:goal (and (at obj11 apt2) (at obj31 pos1)))
)
"""

BOTH = """\
(define (problem logistics-both)
(:domain logistics)
(:objects
 apn1 - airplane
 apt1 apt2 - airport
 pos1 pos2 - location
 cit1 cit2 - city
 tru1 tru2 - truck
 obj11 - package)
(:init (at apn1 apt2) (at tru1 pos1) (at tru2 pos2) (at obj11 pos1)
 (in-city pos1 cit1) (in-city apt1 cit1) (in-city pos2 cit2) (in-city apt2 cit2))
(:goal (and (at obj11 apt2) (in obj11 tru1)))
)
"""

ISLAND_OUT = """\
{dir}/p.pddl: no plan; 1 minimal set of Goal conjuncts that no reachable state satisfies together (S s)
  {dir}/p.pddl:12:1  Goal conjunct: at_obj31_pos1
      | (:goal (and (at obj11 apt2) (at obj31 pos1)))
No plan reaches the Goal at line 12 (112 reachable states, all explored).
- at_obj31_pos1 is never reached:
    no action writes at_obj31_pos1, and at_obj31_pos1 is false from the start
    (the schemas that add (at ...), unload-truck (line 30), unload-airplane (line 35), drive-truck (line 40), fly-airplane (line 47), have no grounding that adds it and can ever apply: the PDDL grounding keeps only the actions relaxed reachability can apply)
(classical reading: 1 variable(s) no SYS action writes are static: at_obj31_pos1=0; the goal is a derived atom <goal> kept up to date by every operator; 20 operators grounded (7 without effect dropped), 20 relaxed-reachable)
"""

BOTH_OUT = """\
{dir}/q.pddl: no plan; 1 minimal set of Goal conjuncts that no reachable state satisfies together (S s)
  {dir}/q.pddl:12:1  Goal conjunct: at_obj11_apt2
      | (:goal (and (at obj11 apt2) (in obj11 tru1)))
  {dir}/q.pddl:12:1  Goal conjunct: in_obj11_tru1
      | (:goal (and (at obj11 apt2) (in obj11 tru1)))
No plan reaches the Goal at line 12 (56 reachable states, all explored).
- at_obj11_apt2 and in_obj11_tru1 are mutually exclusive in every reachable state (checked in all 56 reachable states)
(classical reading: 18 operators grounded (0 without effect dropped), 18 relaxed-reachable)
"""

FIRST_RESPONDERS_OUT = """\
../shared/benchmarks/external/fond/first-responders/p_2_1.pddl: no plan; 2 minimal sets of Goal conjuncts that no reachable state satisfies together (S s)
set 1:
  ../shared/benchmarks/external/fond/first-responders/p_2_1.pddl:26:2  Goal conjunct: nfire_l1
      | (:goal (and  (nfire l1)  (victim-status v1 healthy)))
set 2:
  ../shared/benchmarks/external/fond/first-responders/p_2_1.pddl:26:2  Goal conjunct: victim_status_v1_healthy
      | (:goal (and  (nfire l1)  (victim-status v1 healthy)))
No plan reaches the Goal at line 26 (4 reachable states, all explored).
- nfire_l1 is never reached:
    no action writes nfire_l1, and nfire_l1 is false from the start
    (the schemas that add (nfire ...), unload-fire-unit (line 54), have no grounding that adds it and can ever apply: the PDDL grounding keeps only the actions relaxed reachability can apply)
- victim_status_v1_healthy is never reached:
    no action writes victim_status_v1_healthy, and victim_status_v1_healthy is false from the start
    (the schemas that add (victim-status ...), treat-victim-on-scene-medical (line 72), treat-victim-on-scene-fire (line 83), treat-victim-at-hospital (line 94), have no grounding that adds it and can ever apply: the PDDL grounding keeps only the actions relaxed reachability can apply)
(classical reading: 2 variable(s) no SYS action writes are static: nfire_l1=0, victim_status_v1_healthy=0; the goal is a derived atom <goal> kept up to date by every operator; 2 operators grounded (2 without effect dropped), 2 relaxed-reachable)
"""


@pytest.mark.parametrize("defines,expected", VAULT_CASES, ids=[" ".join(c) for c, _ in VAULT_CASES])
def test_vault_faults_exact_output(defines, expected):
    args = ["explain", VAULT]
    for d in defines:
        args += ["-D", d]
    code, out, _ = run(*args)
    assert code == 11
    assert out == expected


@pytest.mark.parametrize("defines", [c for c, _ in VAULT_CASES], ids=[" ".join(c) for c, _ in VAULT_CASES])
def test_vault_conflicts_are_confirmed_by_the_reference_semantics(defines):
    model = load_file(VAULT, {k: int(v) for k, v in (d.split("=") for d in defines)})
    e = explain_no_plan(model)
    assert e.status is Status.NO_PLAN and e.minimal and e.complete and e.cores
    states = reachable_states(model)          # the reference semantics' classical reading
    by_text = {to_text(c): c for c in goal_conjuncts(model.goals[0].formula)}
    for core in e.cores:
        fs = [by_text[o.text] for o in core]
        assert not any(all(holds(f, s) for f in fs) for s in states)
        for k in range(len(fs)):
            rest = fs[:k] + fs[k + 1:]
            assert any(all(holds(f, s) for f in rest) for s in states)


def test_the_vault_itself_has_a_plan():
    code, out, _ = run("explain", VAULT)
    assert code == 0 and "a plan exists" in out and "a plan of 9 step(s)" in out


def _logistics(tmp_path: Path, shared: Path, name: str, text: str) -> tuple[str, str]:
    problem = tmp_path / name
    problem.write_text(text)
    return str(shared / "benchmarks" / "external" / "strips" / "logistics" / "domain.pddl"), str(problem)


def test_logistics_with_an_island_city(tmp_path, shared_dir):
    domain, problem = _logistics(tmp_path, shared_dir, "p.pddl", ISLAND)
    code, out, _ = run("explain", domain, problem)
    assert code == 11
    assert out == ISLAND_OUT.replace("{dir}", str(tmp_path))


def test_logistics_package_in_a_truck_and_at_an_airport(tmp_path, shared_dir):
    domain, problem = _logistics(tmp_path, shared_dir, "q.pddl", BOTH)
    code, out, _ = run("explain", domain, problem)
    assert code == 11
    assert out == BOTH_OUT.replace("{dir}", str(tmp_path))


def test_first_responders_p_2_1_has_no_plan_even_with_every_outcome(shared_dir):
    base = "../shared/benchmarks/external/fond/first-responders"
    code, out, _ = run("explain", f"{base}/domain-fixed.pddl", f"{base}/p_2_1.pddl")
    assert code == 11
    assert out == FIRST_RESPONDERS_OUT



def test_the_search_checks_its_deadline_at_every_expansion():
    """Regression: the limit was checked only when the number of states seen was a multiple of
    1,024, which a search adding hundreds of states per expansion skips (gripper with 200 balls:
    ``planners explain --timeout 2`` answered after 4.5-5.8 s)."""
    from adlne.errors import TimeLimitExceeded

    model = load_file(VAULT, {"NO_SURVEY": 2})      # 20 reachable states, never 1,024
    with pytest.raises(TimeLimitExceeded) as info:
        explain_no_plan(model, ExpiresAfter(1))     # the check after grounding passes
    assert info.value.phase == "exploring the reachable states"
