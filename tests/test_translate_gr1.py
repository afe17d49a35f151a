"""Spec section 6: the GR(1) translation, against the thesis's Slugs listing of the vault (4.1.2)."""

from __future__ import annotations

import pytest

from adlne.expr import (TRUE, And, Cmp, Const, Implies, Not, Or, Var, conj, holds, to_text, unprime,
                        var_refs)
from adlne.load import load_file
from adlne.model import Action, Clause, Condition, Constraint, Model, Outcome, Variable, VarKind
from adlne.slugs.z3_equivalence_check import equivalent, rename_spec
from adlne.slugs.structured_reader import read_structuredslugs_text
from adlne.translate_gr1 import to_gr1
from tests.helpers import EXAMPLES

N = 5


def line_of(path, text: str) -> int:
    """The 1-based line of ``path`` holding ``text`` (found, never typed in by hand)."""
    for k, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
        if text in line:
            return k
    raise AssertionError(f"{text!r} not in {path}")


# --- the thesis's listing (section 4.1.2) ------------------------------------------------------
# Lines the thesis prints are copied verbatim (only joined onto one line); the lines it elides
# with "....." are completed with the listing's own pattern (its comments: "moveToX effects:
# locationX is set to 1 and others are set to zero. All other variables remain unchanged").
CAB = [f"at_cabinet{x}" for x in range(1, N + 1)]
SURV = [f"cabinet{x}_surveyed" for x in range(1, N + 1)]
ALL = ["docked", "battery_low", "at_dockingArea", *CAB, *SURV]

SHOWN_PRE = {
    1: "(action' = 1 -> ( battery_low' = 0 & docked' = 0 & at_cabinet1' = 0))",
    6: "(action' = 6 -> ( at_dockingArea' = 0))",
    7: "(action' = 7 -> ( battery_low' = 0 & at_cabinet1' = 1 & cabinet1_surveyed' = 0))",
    12: "(action' = 12 -> ( battery_low' = 0 & docked' = 1 ))",
    13: "(action' = 13 -> ( docked' = 0 & at_dockingArea' = 1))",
    14: "(action' = 14 -> ( battery_low' = 1 & docked' = 1))",
}
SHOWN_EFF_1 = ("(action = 1) -> (at_cabinet1' = 1 & at_cabinet2' = 0 & at_cabinet3' = 0 & "
               "at_cabinet4' = 0 & at_cabinet5' = 0 & at_dockingArea' = 0 & "
               "cabinet1_surveyed' = cabinet1_surveyed & cabinet2_surveyed' = cabinet2_surveyed & "
               "cabinet3_surveyed' = cabinet3_surveyed & cabinet4_surveyed' = cabinet4_surveyed & "
               "cabinet5_surveyed' = cabinet5_surveyed & docked' = docked & battery_low' = battery_low)")


def _pre(n: int) -> str:
    if n in SHOWN_PRE:
        return SHOWN_PRE[n]
    if 2 <= n <= 5:
        return f"(action' = {n} -> ( battery_low' = 0 & docked' = 0 & at_cabinet{n}' = 0))"
    x = n - 6
    return f"(action' = {n} -> ( battery_low' = 0 & at_cabinet{x}' = 1 & cabinet{x}_surveyed' = 0))"


def _eff(n: int, sets: dict[str, int]) -> str:
    kept = [f"{v}' = {v}" for v in ALL if v not in sets]
    return f"(action = {n}) -> (" + " & ".join([f"{v}' = {k}" for v, k in sets.items()] + kept) + ")"


def _effects() -> list[str]:
    out = [SHOWN_EFF_1]
    for x in range(2, N + 1):
        out.append(_eff(x, {**{c: int(c == f"at_cabinet{x}") for c in CAB}, "at_dockingArea": 0}))
    out.append(_eff(6, {"at_dockingArea": 1, **{c: 0 for c in CAB}}))
    out += [_eff(6 + x, {f"cabinet{x}_surveyed": 1}) for x in range(1, N + 1)]
    out += [_eff(12, {"docked": 0}), _eff(13, {"docked": 1}), _eff(14, {"battery_low": 0})]
    return out


THESIS_LISTING = "\n".join([
    "[INPUT]", *[f"{v}:0...1" for v in ALL],
    "[OUTPUT]", "action:0...14",
    "[SYS_INIT]", "## No initialization of action",
    "[ENV_INIT]", "docked = 1", *[f"{s} = 0" for s in SURV], *[f"{c} = 0" for c in CAB],
    "at_dockingArea = 1", "battery_low = 0",
    "[SYS_TRANS]", *[_pre(n) for n in range(1, 15)],
    "[SYS_LIVENESS]", " & ".join(f"{s}' = 1" for s in SURV) + " & docked' = 1",
    "[ENV_TRANS]", *_effects(),
])
THESIS_TO_OURS = {"action": "act_SYS", **{f"at_cabinet{x}": f"at_cabinet[{x}]" for x in range(1, N + 1)},
                  **{f"cabinet{x}_surveyed": f"surveyed[{x}]" for x in range(1, N + 1)}}


@pytest.fixture(scope="module")
def vault():
    return to_gr1(load_file(EXAMPLES / "vault.adl"))


@pytest.fixture(scope="module")
def thesis():
    return rename_spec(read_structuredslugs_text(THESIS_LISTING, "thesis-4.1.2"), THESIS_TO_OURS)


def _doms(spec):
    return {v.name: (v.lo, v.hi) for v in spec.variables}


def test_vault_variables_match_the_listing(vault, thesis) -> None:
    assert [(v.name, v.lo, v.hi, v.is_bool) for v in vault.inputs] == [
        ("docked", 0, 1, True), ("battery_low", 0, 1, True), ("at_dockingArea", 0, 1, True),
        *[(f"at_cabinet[{x}]", 0, 1, True) for x in range(1, 6)],
        *[(f"surveyed[{x}]", 0, 1, True) for x in range(1, 6)]]
    assert sorted((v.name, v.lo, v.hi) for v in vault.inputs) == sorted((v.name, v.lo, v.hi) for v in thesis.inputs)
    assert [(v.name, v.lo, v.hi) for v in vault.outputs] == [("act_SYS", 0, 14)]
    assert [(v.name, v.lo, v.hi) for v in thesis.outputs] == [("act_SYS", 0, 14)]


def test_vault_action_numbers_are_the_listings() -> None:
    spec = to_gr1(load_file(EXAMPLES / "vault.adl"))
    table = dict(dict(spec.action_names)["act_SYS"])
    assert table == {1: "moveTo[1]", 2: "moveTo[2]", 3: "moveTo[3]", 4: "moveTo[4]", 5: "moveTo[5]",
                     6: "moveToDockingArea", 7: "survey[1]", 8: "survey[2]", 9: "survey[3]",
                     10: "survey[4]", 11: "survey[5]", 12: "unDock", 13: "dock", 14: "chargeBattery"}
    assert spec.action_name("act_SYS", 13) == "dock" and spec.action_name("act_SYS", 0) is None


@pytest.mark.parametrize("n", range(1, 15))
def test_vault_precondition_n_is_the_listings(vault, thesis, n: int) -> None:
    ours, theirs = vault.sys_trans[n - 1], thesis.sys_trans[n - 1]
    assert ours.formula.left == Cmp("=", Var("act_SYS", True), Const(n))
    assert equivalent(ours.formula, theirs.formula, _doms(vault))


def _frames(spec):
    """The ENV_TRANS parts ``law 2: frame of v`` (translate_gr1's linear frames)."""
    return [p.formula for p in spec.env_trans if p.origin.startswith("law 2: frame of ")]


@pytest.mark.parametrize("n", range(1, 15))
def test_vault_effect_n_is_the_listings_with_its_frame(vault, thesis, n: int) -> None:
    """Action ``n``'s part with the variables' frame parts is the listing's part, where ``act = n``."""
    ours, theirs = vault.env_trans[n - 1], thesis.env_trans[n - 1]
    assert ours.formula.left == Cmp("=", Var("act_SYS"), Const(n))
    chosen = Cmp("=", Var("act_SYS"), Const(n))
    assert equivalent(conj(chosen, ours.formula, *_frames(vault)), conj(chosen, theirs.formula), _doms(vault))
    # every variable is either set by the effect or framed: the next state is fully determined
    framed = {v.name for f in _frames(vault) if chosen not in f.args for v in var_refs(f) if v.primed}
    assert {v.name for v in var_refs(ours.formula.right) if v.primed} | framed \
        == set(THESIS_TO_OURS.get(v, v) for v in ALL)


def test_vault_init_and_goal_are_the_listings(vault, thesis) -> None:
    doms = _doms(vault)
    assert len(vault.env_init) == 1 and vault.env_init[0].origin == "Init"
    assert equivalent(vault.env_init[0].formula, conj(*(p.formula for p in thesis.env_init)), doms)
    # the listing primes its goal; []<> of a state formula is the same on infinite runs
    assert len(vault.sys_liveness) == 1 and len(thesis.sys_liveness) == 1
    assert equivalent(vault.sys_liveness[0].formula, unprime(thesis.sys_liveness[0].formula), doms)
    assert not any(v.primed for v in var_refs(vault.sys_liveness[0].formula))
    assert vault.env_liveness == () and thesis.env_liveness == ()


def test_sys_init_holds_the_preconditions_where_the_thesis_is_empty(vault, thesis) -> None:
    """Settled point 1: the thesis's SYS_INIT is empty; ours checks the first action too."""
    assert thesis.sys_init == ()
    assert len(vault.sys_init) == 14
    for n, part in enumerate(vault.sys_init, 1):
        assert equivalent(part.formula, unprime(thesis.sys_trans[n - 1].formula), _doms(vault))
        assert not any(v.primed for v in var_refs(part.formula))
    assert vault.sys_init[12].origin == "settled point 1: act_SYS = 13 -> PRE*(dock)"


def test_idle_keeps_everything_where_the_listing_says_nothing(vault, thesis) -> None:
    """Beyond the listing: at ``act = 0`` the frame parts (one per variable) keep every variable."""
    assert len(vault.env_trans) == 14 + 13 and len(thesis.env_trans) == 14
    assert [p.origin for p in vault.env_trans[14:16]] == ["law 2: frame of docked", "law 2: frame of battery_low"]
    s = {v.name: 0 for v in vault.variables}
    moved = dict(s, docked=1)
    for_all = conj(*(p.formula for p in thesis.env_trans))
    ours = conj(*(p.formula for p in vault.env_trans))
    assert holds(for_all, s, moved)            # the listing lets the world move while idle
    assert not holds(ours, s, moved)           # ours does not
    assert holds(ours, s, s)
    assert holds(ours, s, moved) is False and holds(ours, dict(s, act_SYS=13), moved)   # dock writes docked


def test_origins_and_positions_name_the_source(vault) -> None:
    path = EXAMPLES / "vault.adl"
    dock = vault.sys_trans[12]
    assert dock.origin == "law 4: act_SYS' = 13 -> PRE*(dock)'"
    assert dock.pos.line == line_of(path, "Action(dock, SYS")
    assert vault.env_trans[12].origin == "laws 2 and 5: act_SYS = 13 -> EFF(dock) & FRAME(SYS)' on W(dock)"
    assert vault.env_trans[14].origin == "law 2: frame of docked"
    assert vault.env_trans[14].pos.line == line_of(path, "var docked")
    assert vault.sys_liveness[0].origin == "Goal" and vault.sys_liveness[0].pos.line == line_of(path, "Goal(")
    assert vault.env_init[0].pos.line == line_of(path, "Init(")


# --- switching protocol (section 4.3) ---------------------------------------------------------
@pytest.fixture(scope="module")
def switching():
    return to_gr1(load_file(EXAMPLES / "switching.adl"))


def test_switching_shape(switching) -> None:
    assert [(v.name, v.lo, v.hi) for v in switching.outputs] == [("act_SYS_1", 0, 12)]
    assert [(v.name, v.lo, v.hi) for v in switching.inputs] == [
        ("o1_y", 4, 10), ("o2_y", 1, 7), ("o1_x", 4, 4), ("o2_x", 6, 6), ("a_x", 0, 11),
        ("a_y", 0, 11), ("battery", 0, 31)]
    assert dict(dict(switching.action_names)["act_SYS_1"])[5] == "north3Steps"
    assert len(switching.sys_init) == 12
    # 12 law-4 parts, 4 obstacle Guarantees, 2 law-3 tags
    assert len(switching.sys_trans) == 18
    assert [p.origin for p in switching.sys_trans[16:]] == [
        "Action minimumBattery (SYS_2, law 3)", "Action noWallCollision (SYS_3, law 3)"]
    # 12 effects + the frames of a_x, a_y + ENV_1, ENV_2, ENV_3 + inertia of o1_x, o2_x
    assert [p.origin.split(":")[0] for p in switching.env_trans[12:]] == [
        "law 2", "law 2", "ENV tag ENV_1", "ENV tag ENV_2", "ENV tag ENV_3", "inertia", "inertia"]
    assert [p.origin for p in switching.env_trans[12:14]] == ["law 2: frame of a_x", "law 2: frame of a_y"]
    assert switching.env_trans[-1].formula == Cmp("=", Var("o2_x", True), Var("o2_x"))


def test_north3steps_has_its_three_outcomes(switching) -> None:
    part = switching.env_trans[4]
    assert part.origin.startswith("laws 2 and 5: act_SYS_1 = 5 -> EFF(north3Steps)")
    assert isinstance(part.formula, Implies) and isinstance(part.formula.right, Or)
    assert len(part.formula.right.args) == 3
    s = {"o1_y": 7, "o2_y": 4, "o1_x": 4, "o2_x": 6, "a_x": 4, "a_y": 4, "battery": 20, "act_SYS_1": 5}
    reached = {(x, y) for x in range(12) for y in range(12)
               if holds(part.formula, s, dict(s, a_x=x, a_y=y))}
    assert reached == {(4, 7), (5, 7), (3, 7)}
    pre = switching.sys_trans[4].formula   # act' = 5 -> PRE*(north3Steps)'
    assert not holds(pre, {}, dict(s, a_y=9)) and holds(pre, {}, dict(s, a_y=8))


def test_env_tags_have_no_action_variable_and_move_with_their_frame(switching) -> None:
    env3 = switching.env_trans[16].formula   # batteryStatus | batteryReset
    home = {"a_x": 2, "a_y": 2, "battery": 10}
    away = {"a_x": 3, "a_y": 2, "battery": 10}
    assert [b for b in range(32) if holds(env3, home, dict(home, battery=b))] == [31]
    assert [b for b in range(32) if holds(env3, away, dict(away, battery=b))] == [9]
    assert {v.name for v in switching.variables} == {"o1_y", "o2_y", "o1_x", "o2_x", "a_x", "a_y", "battery", "act_SYS_1"}


def test_tgrid_env_tag_and_fairness() -> None:
    spec = to_gr1(load_file(EXAMPLES / "tgrid.adl"))
    env = [p for p in spec.env_trans if p.origin.startswith("ENV tag ENV")]
    assert len(env) == 1
    expected = Or((And((Cmp("=", Var("x"), Const(3)), Or((Cmp("=", Var("x", True), Const(1)),
                                                            Cmp("=", Var("x", True), Const(4)))))),
                   And((Cmp("!=", Var("x"), Const(3)), Cmp("=", Var("x", True), Const(3))))))
    assert equivalent(env[0].formula, expected, {"x": (1, 4), "y": (0, 4)})
    assert [to_text(p.formula) for p in spec.env_liveness] == ["x = 4"]
    assert spec.env_liveness[0].origin == "Fairness"
    assert not any(p.origin.startswith("inertia") for p in spec.env_trans)


# --- hand-made models: inputs, Assume, several SYS tags, name clashes --------------------------
def _model() -> Model:
    x, y, k = Var("x"), Var("y"), Var("k")
    return Model(
        domain="hand",
        variables=(Variable("x", 0, 1, True), Variable("y", 0, 1, True), Variable("k", 0, 3),
                   Variable("i", 0, 2, kind=VarKind.INPUT), Variable("act_SYS", 0, 1, True),
                   Variable("z", 0, 1, True)),
        actions=(Action("setX", "SYS", 1, (Clause(Not(x)),), (Outcome(Var("x", True), frozenset({"x"})),)),
                 Action("bump", "SYS", 2, (Clause(TRUE),),
                        (Outcome(Cmp("=", Var("k", True), Const(2)), frozenset({"k"})),)),
                 Action("setY", "SYS_2", 1, (Clause(Not(y)), Clause(x)),
                        (Outcome(Var("y", True), frozenset({"y"})),))),
        init=conj(Not(x), Not(y)),
        goals=(Condition(conj(x, y)),),
        fairness=(Condition(Cmp("=", Var("i"), Const(2))),),
        assumptions=(Constraint(Cmp("!=", Var("i", True), Var("i")), "Assume"),),
        guarantees=(Constraint(Cmp("<=", Var("k", True), Const(2)), "Guarantee"),),
    )


def test_several_sys_tags_inputs_and_assumptions() -> None:
    m = _model()
    spec = to_gr1(m)
    assert [(v.name, v.lo, v.hi) for v in spec.outputs] == [("act_SYS_", 0, 2), ("act_SYS_2", 0, 1)]
    assert dict(spec.action_names) == {"act_SYS_": ((1, "setX"), (2, "bump")), "act_SYS_2": ((1, "setY"),)}
    origins = [p.origin for p in spec.env_trans]
    assert origins == ["laws 2 and 5: act_SYS_ = 1 -> EFF(setX) & FRAME(SYS)' on W(setX)",
                       "laws 2 and 5: act_SYS_ = 2 -> EFF(bump) & FRAME(SYS)' on W(bump)",
                       "law 2: frame of x", "law 2: frame of k",
                       "laws 2 and 5: act_SYS_2 = 1 -> EFF(setY) & FRAME(SYS_2)' on W(setY)",
                       "law 2: frame of y",
                       "inertia: act_SYS' = act_SYS", "inertia: z' = z", "Assume"]
    doms = {v.name: (v.lo, v.hi) for v in spec.variables}
    # setX: x' and the frame of SYS (k) -- not y (SYS_2's), not the input i
    chosen = Cmp("=", Var("act_SYS_"), Const(1))
    assert equivalent(conj(chosen, *(p.formula for p in spec.env_trans[:4])),
                      conj(chosen, Var("x", True), Cmp("=", Var("k", True), Var("k"))), doms)
    # the idle action of SYS_2 keeps y: its frame part, where act_SYS_2 = 0
    idle = Cmp("=", Var("act_SYS_2"), Const(0))
    assert equivalent(conj(idle, spec.env_trans[5].formula), conj(idle, Cmp("=", Var("y", True), Var("y"))), doms)
    # a precondition with two clauses is their disjunction
    assert equivalent(spec.sys_trans[2].formula,
                      Implies(Cmp("=", Var("act_SYS_2", True), Const(1)), Or((Not(Var("y", True)), Var("x", True)))),
                      doms)
    assert [p.origin for p in spec.sys_trans] == [
        "law 4: act_SYS_' = 1 -> PRE*(setX)'", "law 4: act_SYS_' = 2 -> PRE*(bump)'",
        "law 4: act_SYS_2' = 1 -> PRE*(setY)'", "Guarantee"]
    assert [to_text(p.formula) for p in spec.env_liveness] == ["i = 2"]
    assert [to_text(p.formula) for p in spec.sys_liveness] == ["x & y"]
    assert spec.env_trans[-1].formula == Cmp("!=", Var("i", True), Var("i"))


def test_the_frames_share_one_unchanged_node_per_variable() -> None:
    """The frames of all actions use one ``x' = x`` node per variable (the encoding builds each once)."""
    spec = to_gr1(load_file(EXAMPLES / "vault.adl", {"N": 20}))
    seen: dict[str, set[int]] = {}
    stack = [p.formula for p in spec.env_trans]
    while stack:
        node = stack.pop()
        if isinstance(node, Cmp) and isinstance(node.left, Var) and isinstance(node.right, Var) \
                and node.left.primed and node.left.name == node.right.name:
            seen.setdefault(node.right.name, set()).add(id(node))
            continue
        stack.extend(getattr(node, "args", ()))
        stack.extend(x for x in (getattr(node, "left", None), getattr(node, "right", None),
                                 getattr(node, "arg", None)) if x is not None and not isinstance(node, Cmp))
    assert len(seen) == 3 + 2 * 20 and all(len(ids) == 1 for ids in seen.values())
