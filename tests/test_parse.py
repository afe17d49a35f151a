"""The grammar: the thesis's action snippets parse as written, and the spec's notations."""

from __future__ import annotations

import pytest

from adlne import parse as ast
from adlne.errors import LoadError
from adlne.parse import parse_text

# The thesis's snippets (sections 3.1, 4.1.1, 4.1.2, 4.2.1, 4.3.1) copied from the text, with the
# LaTeX turned into the symbols it prints ($\neg$ -> ¬, \leq -> ≤, \geq -> ≥, \neq -> ≠,
# \in -> ∈, \setminus -> \). Where the text lost a character the fix is named in the comment.
# name: (text, tag as written, number of PRECOND clauses (0: TRUE), number of EFFECT clauses)
SNIPPETS = {
    "moveNorth2Steps (3.1)": ("""
Action(moveNorth2Steps, SYS_1,
PRECOND: {at_x_4_y_4}
EFFECT: {at_x_4_y_6}, {at_x_5_y_6}, {at_x_3_y_6})""", "SYS_1", 1, 3),
    # 4.1.1 is plain ADL: no agent_tag (it loads as SYS).
    "dock (4.1.1)": ("""
Action(dock,
PRECOND: { ¬ docked, at_dockingArea }
EFFECT: { docked })""", None, 1, 1),
    "unDock (4.1.1)": ("""
Action(unDock,
PRECOND: { docked, ¬ battery_low }
EFFECT: { ¬ docked })""", None, 1, 1),
    # the text has no ')' closing the Action; it is put before the side condition
    "moveToX (4.1.1)": ("""
Action(moveToX,
PRECOND: { ¬ docked, ¬ at_cabinetX, ¬ battery_low }
EFFECT: { at_cabinetX, ¬ at_dockingArea, ¬ at_cabinetY })
(Y ∈ {1, 2, 3, 4, 5} \\ X)""", None, 1, 1),
    "moveToDockingArea (4.1.1)": ("""
Action(moveToDockingArea,
PRECOND: { ¬ at_dockingArea }
EFFECT: { at_dockingArea, ¬ at_cabinetX }) s.t. (X ∈ {1, 2, 3, 4, 5})""", None, 1, 1),
    "surveyX (4.1.1)": ("""
Action(surveyX,
PRECOND: { at_cabinetX, ¬ cabinetX_surveyed, ¬ battery_low }
EFFECT: { cabinetX_surveyed }) s.t. (X ∈ {1, 2, 3, 4, 5})""", None, 1, 1),
    "chargeBattery (4.1.1)": ("""
Action(chargeBattery,
PRECOND: { docked, battery_low }
EFFECT: { ¬ battery_low })""", None, 1, 1),
    "dock (4.1.2)": ("""
Action(dock, SYS
PRECOND: { ¬ docked, at_dockingArea }
EFFECT: { docked})""", "SYS", 1, 1),
    "surveyX (4.1.2)": ("""
Action(surveyX, SYS
PRECOND: { at_cabinetX, ¬ cabinetX_surveyed, ¬ battery_low }
EFFECT: { cabinetX_surveyed }) s.t. (X ∈ {1, 2, 3, 4, 5})""", "SYS", 1, 1),
    # the text has no closing ')'
    "chargeBattery (4.1.2)": ("""
Action(chargeBattery, SYS
PRECOND: { docked, battery_low }
EFFECT: { ¬ battery_low })""", "SYS", 1, 1),
    "moveNorth (4.2.1)": ("""
Action(moveNorth, SYS_1,
PRECOND: TRUE
EFFECT: {(a_y = a_y + 1), (a_x = a_x), (step = step + 1)})""", "SYS_1", 0, 1),
    "moveWest (4.2.1)": ("""
Action(moveWest, SYS_1,
PRECOND: TRUE
EFFECT: {(a_y = a_y), (a_x = a_x - 1), (step = step + 1)})""", "SYS_1", 0, 1),
    # the text has a stray ')' after the PRECOND clause
    "doTask1 (4.2.1)": ("""
Action(doTask1, SYS_1,
PRECOND: {(a_y = 3), (a_x = 7)}
EFFECT: {(task1Done = 1)})""", "SYS_1", 1, 1),
    "noWallCollision1 (4.2.1)": ("""
Action(noWallCollision1, SYS_2,
PRECOND: TRUE
EFFECT: { ¬ (a_x = 1), (a_y = 2) })""", "SYS_2", 0, 1),
    "AvoidObstacle1 (4.2.1)": ("""
Action(AvoidObstacle1, SYS_3,
PRECOND: TRUE
EFFECT: { ¬ ((a_x = o1_x), (a_y = o1_y)) })""", "SYS_3", 0, 1),
    # this one and the next two have no closing ')' in the text
    "AvoidObstacle2 (4.2.1)": ("""
Action(AvoidObstacle2, SYS_4,
 PRECOND: TRUE
 EFFECT: { ¬ ((a_x = o2_x), (a_y = o2_y)) })""", "SYS_4", 0, 1),
    "moveObstacle1_1 (4.2.1)": ("""
Action(moveObstacle1_1, ENV_1,
 PRECOND: { (o1_x = 2) }
 EFFECT: { {(o1_x = 1)}, {(o1_x = 3)} })""", "ENV_1", 1, 2),
    "moveObstacle1_2 (4.2.1)": ("""
Action(moveObstacle1_2, ENV_1,
 PRECOND: { {(o1_x = 1)}, {(o1_x = 3)} }
 EFFECT: {(o1_x = 2)})""", "ENV_1", 2, 1),
    "north3Steps (4.3.1)": ("""
Action(north3Steps, SYS_1,
 PRECOND: {(a_y ≤ 8), (a_x ≥ 1), (a_x ≤ 10)}
 EFFECT: {(a_y = a_y+3), (a_x = a_x)}, {(a_y = a_y+3), (a_x = a_x+1)},
 {(a_y = a_y + 3), (a_x = a_x-1)})""", "SYS_1", 1, 3),
    "west1Step (4.3.1)": ("""
Action(west1Step, SYS_1,
 PRECOND: TRUE,
 EFFECT: {(a_y = a_y), (a_x = a_x - 1)})""", "SYS_1", 0, 1),
    "moveObstacle1 (4.3.1)": ("""
Action(moveObstacle1, ENV_1,
 PRECOND: TRUE,
 EFFECT: {(o1_y = o1_y + 1)}, {(o1_y = o1_y)}, {(o1_y = o1_y - 1)})""", "ENV_1", 0, 3),
    "batteryStatus (4.3.1)": ("""
Action(batteryStatus, ENV_3,
 PRECOND: {¬((a_x = 2), (a_y = 2))},
 EFFECT: {(battery = battery - 1)})""", "ENV_3", 1, 1),
    "batteryReset (4.3.1)": ("""
Action(batteryReset, ENV_3,
 PRECOND: {(a_x = 2), (a_y = 2)},
 EFFECT: {(battery = 31)})""", "ENV_3", 1, 1),
    "minimumBattery (4.3.1)": ("""
Action(minimumBattery, SYS_2,
 PRECOND: TRUE,
 EFFECT: {(battery ≥ 8)})""", "SYS_2", 0, 1),
    "noWallCollision (4.3.1)": ("""
Action(noWallCollision, SYS_3,
 PRECOND: TRUE,
 EFFECT: {(a_x ≠ 0), (a_x ≠ 11), (a_y ≠ 0), (a_y ≠ 11)})""", "SYS_3", 0, 1),
}


@pytest.mark.parametrize("key", list(SNIPPETS))
def test_thesis_snippet_parses(key: str) -> None:
    text, tag, n_pre, n_eff = SNIPPETS[key]
    doc = parse_text(text, "snippet.adl")
    (stmt,) = doc.statements
    assert isinstance(stmt, ast.ActionStmt)
    assert stmt.name == key.split(" ")[0]
    assert stmt.tag == tag
    sections = {s.kind: s.value for s in stmt.sections}
    pre, eff = sections["precond"], sections["effect"]
    assert isinstance(pre, ast.ClauseList) and isinstance(eff, ast.ClauseList)
    assert (pre.constant is True) == (n_pre == 0)
    assert len(pre.clauses) == n_pre
    assert len(eff.clauses) == n_eff


def test_thesis_goal_parses() -> None:
    (stmt,) = parse_text("Goal({(a_x = 9), (a_y = 9)})").statements
    assert isinstance(stmt, ast.CondStmt) and stmt.kind == "goal"
    (clause,) = stmt.clauses.clauses
    assert [i.items[0].op for i in clause.items] == ["=", "="]  # type: ignore[union-attr]


def test_comma_inside_parentheses_is_a_group() -> None:
    (stmt,) = parse_text("Goal({¬((a_x = o1_x), (a_y = o1_y))})").statements
    (clause,) = stmt.clauses.clauses  # type: ignore[union-attr]
    (neg,) = clause.items
    assert isinstance(neg, ast.NotE)
    assert isinstance(neg.arg, ast.Group) and len(neg.arg.items) == 2


def test_positions_are_one_based_line_and_column() -> None:
    doc = parse_text("domain d\n\nvar  x: 0..3\nGoal({x = 2})\n", "f.adl")
    var, goal = doc.statements[1], doc.statements[2]
    assert (var.pos.line, var.pos.col) == (3, 1)
    assert (var.name_pos.line, var.name_pos.col) == (3, 6)  # type: ignore[union-attr]
    cmp_ = goal.clauses.clauses[0].items[0]  # type: ignore[union-attr]
    assert (cmp_.op_pos.line, cmp_.op_pos.col) == (4, 9)
    assert goal.clauses.clauses[0].pos == ast.Pos("f.adl", 4, 6)  # type: ignore[union-attr]


def test_keywords_are_case_insensitive_and_unicode_operators() -> None:
    text = ("ACTION(a, sys, precond: true effect: {x ∧ y ∨ z}, cost: 2) S.T. X ∈ 1..2, X ≠ 2\n"
            "goal({∀ K in 1..2: b[K], exists K in 1..2: b[K] → c})")
    act, goal = parse_text(text).statements
    assert isinstance(act, ast.ActionStmt) and act.tag == "sys"
    assert [s.kind for s in act.sections] == ["precond", "effect", "cost"]
    eff = act.sections[1].value.clauses[0].items[0]  # type: ignore[union-attr]
    assert eff.op == "|" and eff.left.op == "&"  # & binds tighter than |
    assert act.st is not None and isinstance(act.st.items[0], ast.Binding)
    assert act.st.items[1].op == "!="  # type: ignore[union-attr]
    forall, exists = goal.clauses.clauses[0].items  # type: ignore[union-attr]
    assert forall.kind == "forall" and exists.kind == "exists"
    assert exists.body.op == "->"


def test_precedence_of_operators() -> None:
    (goal,) = parse_text("Goal({a -> b <-> !c & d | e, x + 2 * y = -3})").statements
    iff, cmp_ = goal.clauses.clauses[0].items  # type: ignore[union-attr]
    assert iff.op == "<->" and iff.left.op == "->"
    assert iff.right.op == "|" and iff.right.left.op == "&"
    assert isinstance(iff.right.left.left, ast.NotE)
    assert cmp_.op == "=" and cmp_.left.op == "+" and cmp_.left.right.op == "*"
    assert isinstance(cmp_.right, ast.Neg)


def test_quantifier_body_extends_to_the_comma() -> None:
    (init,) = parse_text("Init({forall X in 1..3: !a[X] | b, c})").statements
    quant, c = init.clauses.clauses[0].items  # type: ignore[union-attr]
    assert isinstance(quant, ast.Quant) and quant.body.op == "|"
    assert isinstance(c, ast.Ref) and c.name == "c"


def test_declarations() -> None:
    doc = parse_text("const N = 2 * 3\nvar g[1..N][0..2]: bool\ninput o: 0..N-1\n"
                     "agent robot = (a_x, a_y)")
    const, var, inp, agent = doc.statements
    assert isinstance(const, ast.ConstDecl) and const.value.op == "*"  # type: ignore[union-attr]
    assert isinstance(var, ast.VarDecl) and len(var.dims) == 2 and var.type is None
    assert isinstance(inp, ast.VarDecl) and inp.kind == "input" and inp.type is not None
    assert isinstance(agent, ast.AgentDecl) and (agent.x.name, agent.y.name) == ("a_x", "a_y")


def test_a_trailing_comma_and_primes() -> None:
    (act,) = parse_text("Action(a, ENV_2, PRECOND: {x}, EFFECT: {x' = x + 1, y’},)").statements
    eff = act.sections[1].value.clauses[0].items  # type: ignore[union-attr]
    assert eff[0].left.primed and not eff[0].right.left.primed
    assert eff[1].primed


@pytest.mark.parametrize("text, line, col, expected", [
    ("Action(a, SYS PRECOND: {x EFFECT: {y})", 1, 27, "an operator, ',' or '}'"),
    ("domain d\nvar x: 1..", 2, 11, "an expression"),
    ("Goal({x @ y})", 1, 9, "an operator, ',' or '}'"),
    ("Action(a, SYS,\n  PRECOND: {x}\n  EFFECT {y})", 3, 10, "':'"),
    ("var x: bool\nfoo", 2, 1, "a declaration or statement"),
])
def test_syntax_error_positions_and_expected(text: str, line: int, col: int, expected: str) -> None:
    with pytest.raises(LoadError) as info:
        parse_text(text, "bad.adl")
    (d,) = info.value.diagnostics
    assert (d.pos.file, d.pos.line, d.pos.col) == ("bad.adl", line, col)
    assert d.expected == expected
    assert d.message.startswith("syntax error: unexpected")
    assert d.format().splitlines()[2] == "    " + " " * (col - 1) + "^"
