"""Assumption checks (``planners.backends.gr1.separation``): well-separation and vacuity warnings.

The grid family of ``benchmarks/gr1_families.py`` with the assumption "the obstacle never enters
the robot's cell" lets the robot park in the obstacle's column and win by blocking its Fairness
(the fault the issue names); without it the game is well separated. ``planners check`` and
``planners solve`` print the warnings with the play that shows them.
"""

from __future__ import annotations

import json
from dataclasses import replace

import pytest

from adlne.expr import And, Cmp, Const, Not, Var
from adlne.gr1spec import Part
from benchmarks.gr1_families import grid_game
from planners.backends.gr1 import GR1Backend
from tests.explain_helpers import at_root, run  # noqa: F401 (at_root: a fixture)

pytestmark = pytest.mark.usefixtures("at_root")  # the expected outputs name the files from the root

CASES = "tests/explain_cases"

BLOCK = """\
tests/explain_cases/block.adl:10:1: warning: the system can keep the Fairness at line 10 (o = 1) false for ever: it would win by blocking it, not by its goals
    state 1: r = 0, o = 2, SYS: right
    state 2: r = 1, o = 1, SYS: idle
    state 3: r = 1, o = 0, SYS: idle  <- the cycle starts here
    and back to state 3, for ever: the Fairness never holds
"""

DEADLOCK = """\
tests/explain_cases/deadlock.adl:9:1: warning: the system can force the environment into a state where it has no legal move, violating Assume at line 9 (o' != r'): it would win by that, not by its goals
    state 1: r = 0, o = 2, SYS: idle
    here the environment has no move that satisfies the frame of r at line 3 (it keeps its value unless an action that writes it is taken); the actions of ENV (chase) at line 8; Assume at line 9 (o' != r')
"""

VACUOUS = """\
tests/explain_cases/vacuous.adl:11:1: warning: Guarantee at line 11 (x' <= 3) is vacuous: the other guarantees and the environment's transitions imply it on every reachable step
tests/explain_cases/vacuous.adl:15:1: warning: Goal at line 15 (x >= 2) is vacuous: the Goal at line 14 implies it in every reachable state
tests/explain_cases/vacuous.adl:9:1: warning: Assume at line 9 (o' >= 0) is vacuous: it never forbids a move the rest of the environment's transitions allow from a reachable state
tests/explain_cases/vacuous.adl:10:1: warning: Assume at line 10 (!(o' = x)) is vacuous: it never forbids a move the rest of the environment's transitions allow from a reachable state
tests/explain_cases/vacuous.adl:13:1: warning: Fairness at line 13 (o = 3) is vacuous: it holds in every reachable state
"""


def test_the_grid_robot_that_blocks_the_obstacle_is_not_well_separated():
    spec = grid_game(4)
    never_on_robot = Not(And((Cmp("=", Var("rx"), Const(2)), Cmp("=", Var("oy", True), Var("ry")))))
    bad = replace(spec, env_trans=spec.env_trans + (Part(never_on_robot, "the obstacle never enters the robot's cell"),))
    backend = GR1Backend()
    assert backend.solve_spec(bad).status.value == "realizable"    # it "wins" ...
    (f,) = backend.check_assumptions(bad)                            # ... by blocking the Fairness
    assert f.kind == "well-separation"
    assert f.message == ("the system can keep ENV_LIVENESS 'obstacle visits row 0' (oy = 0) false for ever: "
                         "it would win by blocking it, not by its goals")
    assert f.play[-1] == "and back to state 3, for ever: the Fairness never holds"
    assert f.play[2].startswith("state 3: oy = 1, rx = 2, ry = 0")   # parked in the column
    assert backend.check_assumptions(spec) == ()


def test_check_warns_about_a_blocked_fairness():
    code, out, err = run("check", f"{CASES}/block.adl")
    assert code == 0 and out == f"{CASES}/block.adl: ok (2 variables, 3 actions, 1 warning(s))\n"
    assert err == BLOCK


def test_check_warns_about_an_environment_that_can_be_deadlocked():
    code, out, err = run("check", f"{CASES}/deadlock.adl")
    assert code == 0 and err == DEADLOCK


def test_vacuous_obligations_and_assumptions():
    code, out, err = run("check", f"{CASES}/vacuous.adl")
    assert code == 0 and "5 warning(s)" in out and err == VACUOUS


def test_solve_puts_the_warnings_in_its_json_and_on_stderr():
    code, out, err = run("solve", f"{CASES}/deadlock.adl", "-b", "gr1", "--json")
    d = json.loads(out)
    assert d["status"] == "realizable" and [w["kind"] for w in d["details"]["findings"]] == ["well-separation"]
    assert d["details"]["warnings"][0].startswith(f"{CASES}/deadlock.adl:")
    code, out, err = run("solve", f"{CASES}/deadlock.adl", "-b", "gr1")
    assert err == DEADLOCK and out.startswith(f"{CASES}/deadlock.adl: gr1: realizable")


def test_problems_without_assumptions_are_not_checked():
    code, out, err = run("check", "examples/vault.adl")
    assert code == 0 and err == "" and out == "examples/vault.adl: ok (13 variables, 14 actions)\n"
