"""Corollary 3.1.2: which conditions a model meets, and the first place that breaks each."""

from __future__ import annotations

from pathlib import Path

import pytest

from adlne.conditions import ConditionCheck, corollary_conditions, is_deterministic_problem, source_line
from adlne.load import load_file, load_text
from adlne.model import NOWHERE, Pos
from tests.helpers import EXAMPLES

NAMES = ["every action is SYS", "every precondition is a single clause",
         "every effect is a single clause", "no inputs", "no Assume", "no Fairness",
         "at most one SYS tag with actions"]


def checks(model) -> dict[str, ConditionCheck]:
    out = {c.name: c for c in corollary_conditions(model)}
    assert list(out) == NAMES
    return out


def line_of(path: Path, text: str) -> int:
    for k, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
        if text in line:
            return k
    raise AssertionError(f"{text!r} not in {path}")


def test_vault_meets_every_condition() -> None:
    m = load_file(EXAMPLES / "vault.adl")
    c = checks(m)
    assert all(x.holds for x in c.values())
    assert all(x.pos == NOWHERE and x.source_line == "" for x in c.values())
    assert is_deterministic_problem(m)


def test_switching_breaks_env_tags_and_single_effects() -> None:
    path = EXAMPLES / "switching.adl"
    m = load_file(path)
    c = checks(m)
    assert {n for n, x in c.items() if not x.holds} == {"every action is SYS", "every effect is a single clause"}
    env = c["every action is SYS"]
    assert env.pos.line == line_of(path, "Action(moveObstacle1, ENV_1")
    assert env.source_line.startswith("Action(moveObstacle1, ENV_1")
    assert "moveObstacle1 has tag ENV_1" in env.detail and "(4 places in all)" in env.detail
    eff = c["every effect is a single clause"]
    assert "north3Steps has 3 outcomes" in eff.detail
    assert eff.pos.line == line_of(path, "EFFECT: {a_y = a_y + 3, a_x = a_x}, {a_y = a_y + 3, a_x = a_x + 1}")
    assert eff.source_line.lstrip().startswith("EFFECT: {a_y = a_y + 3")
    # a law-3 SYS_k tag (minimumBattery, noWallCollision) is a guarantee, not a second SYS tag
    assert c["at most one SYS tag with actions"].holds
    assert not is_deterministic_problem(m)


def test_tgrid_breaks_env_effects_and_fairness() -> None:
    path = EXAMPLES / "tgrid.adl"
    m = load_file(path)
    c = checks(m)
    assert {n for n, x in c.items() if not x.holds} == {
        "every action is SYS", "every effect is a single clause", "no Fairness"}
    assert c["every action is SYS"].pos.line == line_of(path, "Action(leaveMiddle, ENV")
    assert c["every effect is a single clause"].source_line.strip() == "EFFECT:  {x = s1}, {x = s4})"
    assert c["no Fairness"].pos.line == line_of(path, "Fairness({x = s4})")
    # without the fairness (-D FAIR=0) that condition holds
    c0 = checks(load_file(path, {"FAIR": 0}))
    assert c0["no Fairness"].holds and not c0["every action is SYS"].holds


HAND = """\
domain hand
var x: bool
var y: bool
input i: 0..2
Init({!x, !y})
Action(a, SYS,
  PRECOND: {!x}, {y}
  EFFECT: {x})
Action(b, SYS_2,
  PRECOND: {!y}
  EFFECT: {y})
Assume({i' != i})
Goal({x, y})
"""


def test_inputs_assumptions_clauses_and_parallel_tags_are_found() -> None:
    m = load_text(HAND, "hand.adl")
    c = checks(m)
    assert {n for n, x in c.items() if not x.holds} == {
        "every precondition is a single clause", "no inputs", "no Assume", "at most one SYS tag with actions"}
    assert c["no inputs"].pos.line == 4 and "input i" in c["no inputs"].detail
    pre = c["every precondition is a single clause"]
    assert (pre.pos.line, pre.pos.col) == (7, 18) and "a has 2 precondition clauses" in pre.detail
    assert c["no Assume"].pos.line == 12
    par = c["at most one SYS tag with actions"]
    assert par.pos.line == 9 and "tag SYS_2 acts in parallel with SYS" in par.detail
    assert par.detail.startswith("hand.adl:9:")
    assert c["every action is SYS"].holds and c["every effect is a single clause"].holds


def test_source_line_quotes_the_file(tmp_path: Path) -> None:
    f = tmp_path / "m.adl"
    f.write_text("first\n  second line  \nthird\n", encoding="utf-8")
    assert source_line(Pos(str(f), 2, 3)) == "  second line"
    assert source_line(Pos(str(f), 9, 1)) == ""
    assert source_line(Pos(str(tmp_path / "absent.adl"), 1, 1)) == ""
    assert source_line(NOWHERE) == ""


@pytest.mark.parametrize("name", ["vault", "tgrid", "switching", "dynamic_navigation"])
def test_every_broken_condition_quotes_its_line(name: str) -> None:
    c = checks(load_file(EXAMPLES / f"{name}.adl"))
    for x in c.values():
        assert x.holds == (x.pos == NOWHERE)
        assert x.holds or (x.source_line and x.detail.startswith(f"{x.pos}: "))


def test_dynamic_navigation_breaks_preconditions_too() -> None:
    path = EXAMPLES / "dynamic_navigation.adl"
    c = checks(load_file(path))
    assert {n for n, x in c.items() if not x.holds} == {
        "every action is SYS", "every precondition is a single clause",
        "every effect is a single clause", "no Fairness"}
    pre = c["every precondition is a single clause"]
    m = load_file(path)
    first = min((a for a in m.actions if len(a.precondition) > 1), key=lambda a: a.pos.line)
    assert f"action {first.name} has {len(first.precondition)} precondition clauses" in pre.detail
    assert pre.source_line[pre.pos.col - 1] == "{"   # the caret is on the second clause
    assert pre.pos == first.precondition[1].pos
