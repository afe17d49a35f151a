"""The loader: grounding, numbering per tag, the left-side rule, law 3, PRE* guards, positions."""

from __future__ import annotations

from adlne.expr import (FALSE, TRUE, And, Arith, Cmp, Const, Iff, Implies, Not, Or, Var, conj,
                        to_text)
from adlne.load import load_file, load_text
from adlne.model import Pos, VarKind
from tests.helpers import EXAMPLES

VAULT = EXAMPLES / "vault.adl"
TGRID = EXAMPLES / "tgrid.adl"


def v(name: str, primed: bool = False) -> Var:
    return Var(name, primed)


# --- the vault ---------------------------------------------------------------------------------

VAULT_NUMBERING = [
    (1, "moveTo[1]"), (2, "moveTo[2]"), (3, "moveTo[3]"), (4, "moveTo[4]"), (5, "moveTo[5]"),
    (6, "moveToDockingArea"),
    (7, "survey[1]"), (8, "survey[2]"), (9, "survey[3]"), (10, "survey[4]"), (11, "survey[5]"),
    (12, "unDock"), (13, "dock"), (14, "chargeBattery"),
]


def test_vault_numbering_is_the_thesis_listing() -> None:
    m = load_file(VAULT)
    assert m.domain == "vault"
    assert m.tags == ("SYS",)
    assert [(a.number, a.name) for a in m.actions_of("SYS")] == VAULT_NUMBERING


def test_vault_variables_init_and_goal() -> None:
    m = load_file(VAULT)
    cab = [f"at_cabinet[{i}]" for i in range(1, 6)]
    sur = [f"surveyed[{i}]" for i in range(1, 6)]
    assert [x.name for x in m.variables] == ["docked", "battery_low", "at_dockingArea"] + cab + sur
    assert all(x.is_bool and (x.lo, x.hi) == (0, 1) and x.kind is VarKind.STATE for x in m.variables)
    assert m.init == And((v("docked"), v("at_dockingArea"), Not(v("battery_low")),
                          *(Not(v(c)) for c in cab), *(Not(v(s)) for s in sur)))
    assert [g.formula for g in m.goals] == [And((v("docked"), *(v(s) for s in sur)))]
    assert m.constants == (("N", 5),)
    assert m.guarantees == () and m.fairness == () and m.assumptions == ()


def test_vault_effects_and_writes() -> None:
    m = load_file(VAULT)
    move2 = m.action["moveTo[2]"]
    assert move2.schema == "moveTo[X]" and move2.params == (("X", 2),)
    assert move2.pre == And((Not(v("docked")), Not(v("at_cabinet[2]")), Not(v("battery_low"))))
    (out,) = move2.outcomes
    assert out.formula == And((v("at_cabinet[2]", True), Not(v("at_dockingArea", True)),
                               *(Not(v(f"at_cabinet[{i}]", True)) for i in (1, 3, 4, 5))))
    assert out.writes == frozenset({"at_dockingArea", *(f"at_cabinet[{i}]" for i in range(1, 6))})
    dock_area = m.action["moveToDockingArea"]
    assert dock_area.outcomes[0].formula == And(
        (v("at_dockingArea", True), *(Not(v(f"at_cabinet[{i}]", True)) for i in range(1, 6))))
    assert m.action["chargeBattery"].outcomes[0].formula == Not(v("battery_low", True))
    assert all(a.domain_guard == TRUE and a.cost == Const(1) for a in m.actions)


def test_vault_with_eight_cabinets() -> None:
    m = load_file(VAULT, {"N": 8})
    numbering = [(a.number, a.name) for a in m.actions_of("SYS")]
    assert numbering == ([(i, f"moveTo[{i}]") for i in range(1, 9)] + [(9, "moveToDockingArea")]
                         + [(9 + i, f"survey[{i}]") for i in range(1, 9)]
                         + [(18, "unDock"), (19, "dock"), (20, "chargeBattery")])
    assert len(m.variables) == 3 + 16
    assert m.constants == (("N", 8),)
    (out,) = m.action["moveTo[8]"].outcomes
    assert Not(v("at_cabinet[7]", True)) in out.formula.args  # type: ignore[union-attr]


def test_vault_positions() -> None:
    m = load_file(VAULT)
    text = VAULT.read_text().splitlines()
    move = m.action["moveTo[3]"]
    assert move.pos.file == str(VAULT)
    assert text[move.pos.line - 1].startswith("Action(moveTo[X], SYS,")
    assert move.pos.col == 1
    clause_line = text[move.precondition[0].pos.line - 1]
    assert clause_line[move.precondition[0].pos.col - 1:].startswith("{!docked, !at_cabinet[X]")
    out_line = text[move.outcomes[0].pos.line - 1]
    assert out_line[move.outcomes[0].pos.col - 1:].startswith("{at_cabinet[X], !at_dockingArea")
    cab = m.var["at_cabinet[4]"]
    assert text[cab.pos.line - 1][cab.pos.col - 1:].startswith("at_cabinet[1..N]: bool")
    assert text[m.init_pos.line - 1].startswith("Init(")
    assert text[m.goals[0].pos.line - 1].startswith("Goal(")


# --- the T-grid --------------------------------------------------------------------------------

def test_tgrid_model() -> None:
    m = load_file(TGRID)
    assert [(x.name, x.lo, x.hi) for x in m.variables] == [("y", 0, 4), ("x", 1, 4)]
    assert [(a.number, a.name) for a in m.actions_of("SYS")] == [
        (1, "step[0][1]"), (2, "step[1][0]"), (3, "step[1][2]"), (4, "step[1][3]"),
        (5, "step[2][1]"), (6, "step[3][1]"), (7, "step[3][4]"), (8, "step[4][3]")]
    assert [(a.number, a.name) for a in m.actions_of("ENV")] == [(1, "leaveMiddle"), (2, "backToMiddle")]
    assert m.action["step[1][3]"].pre == Cmp("=", v("y"), Const(1))
    assert m.action["step[1][3]"].outcomes[0].formula == Cmp("=", v("y", True), Const(3))
    assert [o.formula for o in m.action["leaveMiddle"].outcomes] == [
        Cmp("=", v("x", True), Const(1)), Cmp("=", v("x", True), Const(4))]
    assert m.init == And((Cmp("=", v("x"), Const(3)), Cmp("=", v("y"), Const(0))))
    (g,) = m.guarantees
    assert g.formula == And((Cmp("!=", v("x", True), v("y", True)), Cmp("!=", v("x"), v("y", True))))
    assert g.origin == "Guarantee"
    assert [f.formula for f in m.fairness] == [Cmp("=", v("x"), Const(4))]
    assert [c.formula for c in m.goals] == [Cmp("=", v("y"), Const(2))]
    assert m.tag_writes == {"SYS": frozenset({"y"}), "ENV": frozenset({"x"})}


def test_tgrid_without_fairness() -> None:
    m = load_file(TGRID, {"FAIR": 0})
    assert m.fairness == ()
    assert len(m.actions) == 10 and len(m.guarantees) == 1


# --- the left-side rule (spec section 5) -------------------------------------------------------

SWITCHING = """
domain switching
var a_x: 0..11
var a_y: 0..11
var o1_x: 4..4
var o1_y: 4..10
var battery: 0..31
Action(north3Steps, SYS_1,
 PRECOND: {(a_y ≤ 8), (a_x ≥ 1), (a_x ≤ 10)}
 EFFECT: {(a_y = a_y+3), (a_x = a_x)}, {(a_y = a_y+3), (a_x = a_x+1)},
 {(a_y = a_y + 3), (a_x = a_x-1)})
Action(west1Step, SYS_1,
 PRECOND: TRUE,
 EFFECT: {(a_y = a_y), (a_x = a_x - 1)})
Action(moveObstacle1, ENV_1,
 PRECOND: TRUE,
 EFFECT: {(o1_y = o1_y + 1)}, {(o1_y = o1_y)}, {(o1_y = o1_y - 1)})
Action(batteryStatus, ENV_3,
 PRECOND: {¬((a_x = 2), (a_y = 2))},
 EFFECT: {(battery = battery - 1)})
Action(batteryReset, ENV_3,
 PRECOND: {(a_x = 2), (a_y = 2)},
 EFFECT: {(battery = 31)})
Action(minimumBattery, SYS_2,
 PRECOND: TRUE,
 EFFECT: {(battery ≥ 8)})
Action(noWallCollision, SYS_3,
 PRECOND: TRUE,
 EFFECT: {(a_x ≠ 0), (a_x ≠ 11), (a_y ≠ 0), (a_y ≠ 11)})
Action(avoidObstacle, SYS_4,
 PRECOND: TRUE,
 EFFECT: {!(a_x = o1_x & a_y = o1_y)})
Guarantee({!(a_x <= o1_x & a_x' >= o1_x & a_y = o1_y')})
Assume({o1_y = o1_y | o1_y = o1_y + 1})
Goal({(a_x = 9), (a_y = 9)})
"""


def test_left_side_rule_on_the_thesis_effects() -> None:
    m = load_text(SWITCHING, "switching.adl")
    n3 = m.action["north3Steps"]
    assert [o.formula for o in n3.outcomes] == [
        And((Cmp("=", v("a_y", True), Arith("+", v("a_y"), Const(3))), Cmp("=", v("a_x", True), v("a_x")))),
        And((Cmp("=", v("a_y", True), Arith("+", v("a_y"), Const(3))),
             Cmp("=", v("a_x", True), Arith("+", v("a_x"), Const(1))))),
        And((Cmp("=", v("a_y", True), Arith("+", v("a_y"), Const(3))),
             Cmp("=", v("a_x", True), Arith("-", v("a_x"), Const(1))))),
    ]
    assert [o.writes for o in n3.outcomes] == [frozenset({"a_x", "a_y"})] * 3
    assert n3.pre == And((Cmp("<=", v("a_y"), Const(8)), Cmp(">=", v("a_x"), Const(1)),
                          Cmp("<=", v("a_x"), Const(10))))
    battery = m.action["batteryStatus"]
    assert battery.pre == Not(And((Cmp("=", v("a_x"), Const(2)), Cmp("=", v("a_y"), Const(2)))))
    assert battery.outcomes[0].formula == Cmp("=", v("battery", True), Arith("-", v("battery"), Const(1)))


def test_left_side_rule_in_safety_and_literal_clauses() -> None:
    m = load_text(SWITCHING, "switching.adl")
    by_origin = {c.origin: c.formula for c in m.guarantees}
    assert by_origin["Action minimumBattery (SYS_2, law 3)"] == Cmp(">=", v("battery", True), Const(8))
    assert by_origin["Action avoidObstacle (SYS_4, law 3)"] == Not(And((
        Cmp("=", v("a_x", True), v("o1_x")), Cmp("=", v("a_y", True), v("o1_y")))))
    # a clause with an explicit prime is read literally
    assert by_origin["Guarantee"] == Not(And((
        Cmp("<=", v("a_x"), v("o1_x")), Cmp(">=", v("a_x", True), v("o1_x")),
        Cmp("=", v("a_y"), v("o1_y", True)))))
    (assume,) = m.assumptions
    assert assume.formula == Or((Cmp("=", v("o1_y", True), v("o1_y")),
                                 Cmp("=", v("o1_y", True), Arith("+", v("o1_y"), Const(1)))))


def test_literal_effect_writes_its_primed_names() -> None:
    m = load_text("var a: 0..3\nvar b: 0..3\nvar c: bool\n"
                  "Action(x, ENV, PRECOND: TRUE EFFECT: {a' + 1 = a, b = a', c})")
    (out,) = m.action["x"].outcomes
    # literal: `b` and `c` are the current state, `a'` the next
    assert out.formula == And((Cmp("=", Arith("+", v("a", True), Const(1)), v("a")),
                               Cmp("=", v("b"), v("a", True)), v("c")))
    assert out.writes == frozenset({"a"})


def test_boolean_compared_to_integers_and_bare_literals() -> None:
    m = load_text("var task1Done: bool\nvar d: bool\n"
                  "Action(doTask1, SYS, PRECOND: {!task1Done} EFFECT: {(task1Done = 1), !d})\n"
                  "Action(idle, SYS, PRECOND: {d = 0} EFFECT: {d})")
    assert m.action["doTask1"].outcomes[0].formula == And(
        (Cmp("=", v("task1Done", True), Const(1)), Not(v("d", True))))
    assert m.action["idle"].pre == Cmp("=", v("d"), Const(0))


# --- law 3 and PRE* ----------------------------------------------------------------------------

def test_law_3_makes_single_true_sys_tags_guarantees() -> None:
    m = load_text(SWITCHING, "switching.adl")
    assert [c.origin for c in m.guarantees] == [
        "Guarantee", "Action minimumBattery (SYS_2, law 3)",
        "Action noWallCollision (SYS_3, law 3)", "Action avoidObstacle (SYS_4, law 3)"]
    wall = next(c for c in m.guarantees if "noWallCollision" in c.origin)
    assert wall.formula == And(tuple(Cmp("!=", v(n, True), Const(k))
                                     for n, k in (("a_x", 0), ("a_x", 11), ("a_y", 0), ("a_y", 11))))
    assert (wall.pos.line, wall.pos.col) == (27, 1)
    assert "minimumBattery" not in m.action and "noWallCollision" not in m.action
    assert m.sys_tags == ("SYS_1",)
    # an ENV tag with one TRUE action stays an ENV action
    assert m.env_tags == ("ENV_1", "ENV_3")
    assert [a.name for a in m.actions_of("ENV_1")] == ["moveObstacle1"]
    assert m.writer == {"a_x": "SYS_1", "a_y": "SYS_1", "o1_y": "ENV_1", "battery": "ENV_3"}
    assert [(a.tag, a.number, a.name) for a in m.iter_actions()] == [
        ("SYS_1", 1, "north3Steps"), ("SYS_1", 2, "west1Step"), ("ENV_1", 1, "moveObstacle1"),
        ("ENV_3", 1, "batteryStatus"), ("ENV_3", 2, "batteryReset")]


def test_true_action_in_a_tag_with_others_is_an_action() -> None:
    m = load_text("var a: 0..3\nAction(up, SYS_1, PRECOND: TRUE EFFECT: {a = 3})\n"
                  "Action(down, SYS_1, PRECOND: {a > 0} EFFECT: {a = a - 1})")
    assert [a.name for a in m.actions] == ["up", "down"] and m.guarantees == ()


def test_pre_star_domain_guard() -> None:
    m = load_text(SWITCHING, "switching.adl")
    n3 = m.action["north3Steps"]
    a_y3 = Arith("+", v("a_y"), Const(3))
    assert n3.domain_guard == And((Cmp("<=", a_y3, Const(11)),
                                   Cmp("<=", Arith("+", v("a_x"), Const(1)), Const(11)),
                                   Cmp(">=", Arith("-", v("a_x"), Const(1)), Const(0))))
    assert n3.pre_star == conj(n3.pre, n3.domain_guard)
    assert to_text(n3.domain_guard) == "a_y + 3 <= 11 & a_x + 1 <= 11 & a_x - 1 >= 0"
    assert m.action["west1Step"].domain_guard == Cmp(">=", Arith("-", v("a_x"), Const(1)), Const(0))
    assert m.action["moveObstacle1"].domain_guard == And((
        Cmp("<=", Arith("+", v("o1_y"), Const(1)), Const(10)),
        Cmp(">=", Arith("-", v("o1_y"), Const(1)), Const(4))))
    assert m.action["batteryReset"].domain_guard == TRUE
    assert m.action["batteryStatus"].domain_guard == Cmp(
        ">=", Arith("-", v("battery"), Const(1)), Const(0))


def test_non_assignment_outcomes_add_no_guard() -> None:
    m = load_text("var a: 0..3\nvar b: 0..3\n"
                  "Action(x, ENV, PRECOND: TRUE EFFECT: {a >= b + 1}, {a = b + 1, b = 2}, {b' = b' + 0})")
    assert m.action["x"].domain_guard == Cmp("<=", Arith("+", v("b"), Const(1)), Const(3))


# --- grounding ---------------------------------------------------------------------------------

def test_st_grounding_order_and_conditions() -> None:
    m = load_text("var p[1..3][1..3]: bool\n"
                  "Action(move[A][B], SYS, PRECOND: {!p[A][B]} EFFECT: {p[A][B]})\n"
                  "  s.t. A in 1..3, B in 1..3, A != B")
    assert [a.name for a in m.actions] == ["move[1][2]", "move[1][3]", "move[2][1]", "move[2][3]",
                                           "move[3][1]", "move[3][2]"]
    assert [a.number for a in m.actions] == [1, 2, 3, 4, 5, 6]
    assert m.action["move[2][3]"].params == (("A", 2), ("B", 3))
    assert [x.name for x in m.variables][:4] == ["p[1][1]", "p[1][2]", "p[1][3]", "p[2][1]"]


def test_sets_set_difference_and_dependent_ranges() -> None:
    m = load_text("var c[1..5]: bool\n"
                  "Action(a[X][Y], SYS, PRECOND: {c[X]} EFFECT: {c[Y]}) s.t. (X ∈ {4, 2}, Y ∈ {1, 2, 3, 4, 5} \\ X)\n"
                  "Action(b[X][Y], SYS, PRECOND: {c[X]} EFFECT: {!c[Y]}) s.t. X in 1..3, Y in X+1..3")
    names = [a.name for a in m.actions]
    assert names[:8] == ["a[2][1]", "a[2][3]", "a[2][4]", "a[2][5]", "a[4][1]", "a[4][2]", "a[4][3]", "a[4][5]"]
    assert names[8:] == ["b[1][2]", "b[1][3]", "b[2][3]"]


def test_quantifiers_expand_with_conditions() -> None:
    m = load_text("const N = 3\nvar c[1..N]: bool\n"
                  "Init({forall X in 1..N, X != 2: c[X], exists X in 1..N, Y in 1..N, X < Y & Y = 3: !c[X]})\n"
                  "Goal({forall X in 4..N: c[X]})")
    assert m.init == And((v("c[1]"), v("c[3]"), Or((Not(v("c[1]")), Not(v("c[2]"))))))
    assert m.goals[0].formula == TRUE  # an empty forall


def test_constants_depend_on_earlier_ones_and_overrides_propagate() -> None:
    text = "const N = 3\nconst M = 2 * N + 1\nvar x: 0..M\nvar y[N..M]: bool"
    assert load_text(text).constants == (("N", 3), ("M", 7))
    m = load_text(text, defines={"N": 5})
    assert m.constants == (("N", 5), ("M", 11))
    assert m.var["x"].hi == 11 and [x.name for x in m.variables][1] == "y[5]"


def test_inputs_agents_penalties_costs_and_st_on_statements() -> None:
    m = load_text("""domain d
var a_x: 0..4
var a_y: 0..4
var h_x[1..2]: 0..4
input door: bool
agent robot = (a_x, a_y)
agent human[K] = (h_x[K], a_y) s.t. K in 1..2
Action(go, SYS, PRECOND: TRUE EFFECT: {a_x = a_x + 1} COST: 2 * a_y + 1)
Action(pass, SYS, PRECOND: {door} EFFECT: {a_y = 0})
Penalty(30, {a_x = K}) s.t. K in 3..4
Goal({a_x = K}) s.t. K in 1..2
Fairness({door})
""")
    assert m.var["door"].kind is VarKind.INPUT and m.inputs == (m.var["door"],)
    assert [(g.name, g.x, g.y) for g in m.agents] == [
        ("robot", "a_x", "a_y"), ("human[1]", "h_x[1]", "a_y"), ("human[2]", "h_x[2]", "a_y")]
    assert m.action["go"].cost == Arith("+", Arith("*", Const(2), v("a_y")), Const(1))
    assert [(p.weight, p.formula) for p in m.penalties] == [
        (30, Cmp("=", v("a_x"), Const(3))), (30, Cmp("=", v("a_x"), Const(4)))]
    assert [g.formula for g in m.goals] == [Cmp("=", v("a_x"), Const(1)), Cmp("=", v("a_x"), Const(2))]
    assert m.fairness[0].formula == v("door")
    assert m.penalties[0].pos == Pos("<text>", 10, 1)


def test_logic_operators_and_folding() -> None:
    m = load_text("const K = 2\nvar a: bool\nvar b: bool\nvar n: 0..5\n"
                  "Goal({a -> b, a <-> !b, K > 1 | a, n * K = -K + 6, TRUE})\n"
                  "Init(FALSE)")
    assert m.goals[0].formula == And((Implies(v("a"), v("b")), Iff(v("a"), Not(v("b"))),
                                      Cmp("=", Arith("*", v("n"), Const(K := 2)), Const(4))))
    assert K == 2 and m.init == FALSE


def test_init_dnf_and_open_variables() -> None:
    m = load_text("var a: 0..2\nvar b: bool\nInit({a = 0}, {a = 2, b})")
    assert m.init == Or((Cmp("=", v("a"), Const(0)), And((Cmp("=", v("a"), Const(2)), v("b")))))


def test_thesis_spliced_parameters_load() -> None:
    text = """
var docked: bool
var battery_low: bool
var at_cabinet[1..5]: bool
var cabinet1_surveyed: bool
var cabinet2_surveyed: bool
var cabinet3_surveyed: bool
var cabinet4_surveyed: bool
var cabinet5_surveyed: bool
Action(surveyX, SYS
PRECOND: { at_cabinetX, ¬ cabinetX_surveyed, ¬ battery_low }
EFFECT: { cabinetX_surveyed }) s.t. (X ∈ {1, 2, 3, 4, 5})
Action(moveToDockingArea,
PRECOND: { docked }
EFFECT: { ¬ at_cabinetX }) s.t. (X ∈ {1, 2})
"""
    m = load_text(text)
    assert [a.name for a in m.actions] == ["survey1", "survey2", "survey3", "survey4", "survey5",
                                           "moveToDockingArea[1]", "moveToDockingArea[2]"]
    s3 = m.action["survey3"]
    assert s3.pre == And((v("at_cabinet[3]"), Not(v("cabinet3_surveyed")), Not(v("battery_low"))))
    assert s3.outcomes[0].formula == v("cabinet3_surveyed", True)
    assert m.action["moveToDockingArea[2]"].outcomes[0].formula == Not(v("at_cabinet[2]", True))


def test_resolve_context_copies_are_real_copies():
    """Ctx.but/bind copy without dataclasses.replace: same fields, the original untouched."""
    from dataclasses import fields

    from adlne.resolve import Ctx

    writes: dict = {}
    ctx = Ctx(mode="leftside", where="an effect", env={"i": 1}, writes=writes)
    assert ctx.but(mode="leftside", nxt=False) is ctx
    nxt = ctx.but(nxt=True)
    assert nxt is not ctx and nxt.nxt and not ctx.nxt
    assert [getattr(nxt, f.name) for f in fields(Ctx) if f.name != "nxt"] == \
        [getattr(ctx, f.name) for f in fields(Ctx) if f.name != "nxt"]
    assert nxt.writes is writes  # the effect's written names are shared, as replace did
    bound = nxt.bind({"j": 2})
    assert bound.env == {"i": 1, "j": 2} and ctx.env == {"i": 1} and bound.nxt
    assert bound == Ctx(mode="leftside", where="an effect", env={"i": 1, "j": 2}, writes=writes,
                        nxt=True)
