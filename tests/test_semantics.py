"""The reference semantics on small hand-built models (no loader), and the explicit GR(1) solver."""

from __future__ import annotations

import pytest

from adlne.expr import FALSE, TRUE, And, Arith, Cmp, Const, Implies, Not, Var, conj
from adlne.gr1spec import GR1Spec, GR1Variable, Part
from adlne.model import (Action, Clause, Condition, Constraint, Model, Outcome, Penalty, Pos,
                         Variable, VarKind)
from adlne.semantics import (SemanticsError, State, breadth_first_plan, cheapest_plan,
                             classical_actions, classical_applicable, classical_initial_state,
                             classical_successor, enabled, enabled_actions, game_reachable_states,
                             goal_holds, guarantee_violations, initial_states, make_state,
                             plan_cost, reachable_states, state_formula, successors,
                             validate_game_run, validate_plan)
from explicit_gr1 import solve_gr1


# ---------------------------------------------------------------------------------------------
# a small hand-built model: a robot on a line 0..3 that picks a box at 3, a door the environment
# opens and closes, an inertial lamp and a free input `noise` restricted by an Assume.


def v(name: str) -> Var:
    return Var(name)


def n(name: str) -> Var:
    return Var(name, True)


def eq(a, b) -> Cmp:
    return Cmp("=", a, b if not isinstance(b, int) else Const(b))


def c(k: int) -> Const:
    return Const(k)


POS = Pos("toy.adl", 7, 1)


def toy(init=None) -> Model:
    variables = (
        Variable("pos", 0, 3),
        Variable("carrying", 0, 1, is_bool=True),
        Variable("door", 0, 1, is_bool=True),
        Variable("lamp", 0, 1, is_bool=True),
        Variable("noise", 0, 2, kind=VarKind.INPUT),
    )
    forward = Action(
        "forward", "SYS_1", 1,
        precondition=(Clause(TRUE),),
        outcomes=(Outcome(eq(n("pos"), Arith("+", v("pos"), c(1))), frozenset({"pos"})),
                  Outcome(eq(n("pos"), v("pos")), frozenset({"pos"}))),
        domain_guard=Cmp("<=", Arith("+", v("pos"), c(1)), c(3)),
        cost=Const(2),
    )
    pick = Action(
        "pick", "SYS_1", 2,
        precondition=(Clause(And((eq(v("pos"), 3), Not(v("carrying")), v("door")))),
                      Clause(And((eq(v("pos"), 0), Not(v("carrying")))))),
        outcomes=(Outcome(n("carrying"), frozenset({"carrying"})),),
    )
    open_door = Action("openDoor", "ENV_1", 1, precondition=(Clause(Not(v("door"))),),
                       outcomes=(Outcome(n("door"), frozenset({"door"})),))
    close_door = Action("closeDoor", "ENV_1", 2, precondition=(Clause(v("door")),),
                        outcomes=(Outcome(Not(n("door")), frozenset({"door"})),
                                  Outcome(n("door"), frozenset({"door"}))))
    return Model(
        domain="toy",
        variables=variables,
        actions=(forward, pick, open_door, close_door),
        init=init if init is not None else conj(eq(v("pos"), 0), Not(v("carrying")), v("lamp")),
        goals=(Condition(And((v("carrying"), eq(v("pos"), 3)))),),
        guarantees=(Constraint(Not(And((eq(n("pos"), 2), eq(n("noise"), 1)))), "Guarantee", POS),),
        assumptions=(Constraint(Cmp("<=", n("noise"), c(1)), "Assume"),),
        penalties=(Penalty(5, eq(v("pos"), 2)),),
        file="toy.adl",
    )


def st(m: Model, **values: int) -> State:
    return make_state(m, values)


# ---------------------------------------------------------------------------------------------
# states


def test_state_is_an_immutable_hashable_mapping_in_declaration_order() -> None:
    m = toy()
    s = st(m, noise=0, lamp=1, door=1, carrying=0, pos=2)
    assert list(s) == ["pos", "carrying", "door", "lamp", "noise"]
    assert repr(s) == "State(pos=2, carrying=0, door=1, lamp=1, noise=0)"
    assert s == {"pos": 2, "carrying": 0, "door": 1, "lamp": 1, "noise": 0}
    assert hash(s) == hash(st(m, pos=2, carrying=0, door=1, lamp=1, noise=0))
    assert s.updated({"pos": 3})["pos"] == 3 and s["pos"] == 2
    with pytest.raises(TypeError):
        s["pos"] = 1  # type: ignore[index]


def test_make_state_checks_names_and_domains() -> None:
    m = toy()
    with pytest.raises(SemanticsError, match="noise = 3 is outside its domain 0..2"):
        st(m, pos=0, carrying=0, door=0, lamp=0, noise=3)
    with pytest.raises(SemanticsError, match="needs a value for lamp, noise"):
        st(m, pos=0, carrying=0, door=0)
    with pytest.raises(SemanticsError, match="no variable 'speed'"):
        st(m, pos=0, carrying=0, door=0, lamp=0, noise=0, speed=1)


def test_initial_states_take_every_value_of_open_variables() -> None:
    m = toy()
    states = initial_states(m)
    # door (2 values) and noise (3 values) are open
    assert len(states) == 6
    assert states[0] == {"pos": 0, "carrying": 0, "door": 0, "lamp": 1, "noise": 0}
    assert states[-1] == {"pos": 0, "carrying": 0, "door": 1, "lamp": 1, "noise": 2}
    assert len(initial_states(m, limit=4)) == 4


def test_classical_initial_state_is_the_smallest_and_names_open_variables() -> None:
    s, notes = classical_initial_state(toy())
    assert s == {"pos": 0, "carrying": 0, "door": 0, "lamp": 1, "noise": 0}
    assert notes == ("door is open in Init: the classical reading starts it at 0",
                     "noise is open in Init: the classical reading starts it at 0")


def test_classical_initial_state_respects_constraints_between_variables() -> None:
    # Init: pos + noise = 3 & door: the smallest pos is 1 (noise is at most 2)
    init = conj(eq(Arith("+", v("pos"), v("noise")), 3), v("door"))
    s, notes = classical_initial_state(toy(init))
    assert s == {"pos": 1, "carrying": 0, "door": 1, "lamp": 0, "noise": 2}
    assert [x.split()[0] for x in notes] == ["pos", "carrying", "lamp", "noise"]


def test_state_formula_replans_from_a_given_state() -> None:
    m = toy()
    s = st(m, pos=3, carrying=0, door=1, lamp=0, noise=0)
    again = m.with_init(state_formula(m, s))
    assert initial_states(again) == (s,)
    assert breadth_first_plan(again) == ("pick",)


# ---------------------------------------------------------------------------------------------
# the game step (reading 4)


def test_enabled_uses_pre_star_for_sys_and_pre_for_env() -> None:
    m = toy()
    s = st(m, pos=3, carrying=0, door=1, lamp=0, noise=0)
    assert not enabled(m, s, "forward")  # PRE is TRUE, the domain guard pos + 1 <= 3 is not
    assert enabled(m, s, "pick")
    assert [a.name for a in enabled_actions(m, s, "ENV_1")] == ["closeDoor"]
    assert [a.name for a in enabled_actions(m, s, "SYS_1")] == ["pick"]


def test_successors_combine_outcomes_frames_env_inertia_inputs_and_assumptions() -> None:
    m = toy()
    s = st(m, pos=1, carrying=0, door=1, lamp=1, noise=2)
    got = successors(m, s, {"SYS_1": "forward"})
    # pos: 2 or 1 (two outcomes); carrying kept (frame); door: closeDoor's two outcomes;
    # lamp inertial; noise free but Assume noise' <= 1
    expected = {st(m, pos=p, carrying=0, door=d, lamp=1, noise=k)
                for p in (2, 1) for d in (0, 1) for k in (0, 1)}
    assert got == expected


def test_idle_keeps_what_the_tag_writes() -> None:
    m = toy()
    s = st(m, pos=1, carrying=0, door=0, lamp=0, noise=0)
    got = successors(m, s, {"SYS_1": None})
    assert got == {st(m, pos=1, carrying=0, door=1, lamp=0, noise=k) for k in (0, 1)}
    assert successors(m, s, {}) == got
    assert successors(m, s, {"SYS_1": 0}) == got


def test_a_choice_may_give_the_action_number() -> None:
    m = toy()
    s = st(m, pos=1, carrying=0, door=1, lamp=1, noise=2)
    assert successors(m, s, {"SYS_1": 1}) == successors(m, s, {"SYS_1": "forward"})
    with pytest.raises(SemanticsError, match="SYS_1 has no action 3"):
        successors(m, s, {"SYS_1": 3})


def test_a_choice_that_is_not_enabled_is_an_error() -> None:
    m = toy()
    s = st(m, pos=3, carrying=0, door=1, lamp=0, noise=0)
    with pytest.raises(SemanticsError, match=r"forward is not enabled here \(PRE\* false\)"):
        successors(m, s, {"SYS_1": "forward"})
    with pytest.raises(SemanticsError, match="ENV_1 is an ENV tag"):
        successors(m, s, {"ENV_1": "openDoor"})
    with pytest.raises(SemanticsError, match="SYS_1 has no action 'fly'"):
        successors(m, s, {"SYS_1": "fly"})


def test_guarantees_are_checked_on_transitions() -> None:
    m = toy()
    s = st(m, pos=1, carrying=0, door=1, lamp=1, noise=0)
    bad = st(m, pos=2, carrying=0, door=1, lamp=1, noise=1)
    assert bad in successors(m, s, {"SYS_1": "forward"})
    assert guarantee_violations(m, s, bad) == [m.guarantees[0]]
    assert guarantee_violations(m, s, bad.updated({"noise": 0})) == []


def test_goal_holds() -> None:
    m = toy()
    assert goal_holds(m, st(m, pos=3, carrying=1, door=0, lamp=0, noise=0))
    assert not goal_holds(m, st(m, pos=2, carrying=1, door=0, lamp=0, noise=0))
    with pytest.raises(SemanticsError, match="no Goal 1"):
        goal_holds(m, st(m, pos=2, carrying=1, door=0, lamp=0, noise=0), 1)


def test_game_reachable_states_keep_guarantees() -> None:
    m = toy(conj(eq(v("pos"), 0), Not(v("carrying")), v("lamp"), v("door"), eq(v("noise"), 0)))
    reach = game_reachable_states(m)
    assert all(s["lamp"] == 1 for s in reach)
    assert not any(s["pos"] == 2 and s["noise"] == 1 for s in reach)
    # pos 0..3 x carrying x door x noise 0..1, lamp fixed, minus (pos 2, noise 1)
    assert len(reach) == 4 * 2 * 2 * 2 - 2 * 2


# ---------------------------------------------------------------------------------------------
# the classical reading (reading 5)


def test_classical_successor_keeps_the_first_outcome_and_freezes_the_environment() -> None:
    m = toy()
    s = st(m, pos=1, carrying=0, door=1, lamp=1, noise=2)
    assert classical_successor(m, s, "forward") == s.updated({"pos": 2})
    assert classical_successor(m, s, "forward#2", "all-outcomes") == s
    assert classical_successor(m, s, "pick") is None
    # noise frozen at 1 makes pos 2 break the guarantee
    assert classical_successor(m, s.updated({"noise": 1}), "forward") is None


def test_all_outcomes_determinisation_names() -> None:
    assert [ca.name for ca in classical_actions(toy(), "all-outcomes")] == ["forward#1", "forward#2", "pick#1"]
    assert [ca.name for ca in classical_actions(toy())] == ["forward", "pick"]
    with pytest.raises(SemanticsError, match="determinisation must be one of first, all-outcomes"):
        classical_actions(toy(), "best")


def test_classical_applicable() -> None:
    m = toy()
    s = st(m, pos=0, carrying=0, door=0, lamp=1, noise=0)
    assert classical_applicable(m, s) == ("forward", "pick")
    assert classical_applicable(m, s, "all-outcomes") == ("forward#1", "forward#2", "pick#1")


def test_breadth_first_plan_and_reachable_states() -> None:
    m = toy(conj(eq(v("pos"), 0), Not(v("carrying")), v("lamp"), v("door")))
    assert breadth_first_plan(m) == ("forward", "forward", "forward", "pick")
    # door frozen closed: pick at 3 needs the door, pick at 0 (clause 2) does not
    closed = toy(conj(eq(v("pos"), 0), Not(v("carrying")), v("lamp"), Not(v("door"))))
    assert breadth_first_plan(closed) == ("pick", "forward", "forward", "forward")
    assert len(reachable_states(closed)) == 8  # pos 0..3, carried or not
    # noise frozen at 1: the guarantee forbids pos 2, so pos 3 is out of reach
    noisy = toy(conj(eq(v("pos"), 0), Not(v("carrying")), v("lamp"), v("door"), eq(v("noise"), 1)))
    assert breadth_first_plan(noisy) is None
    assert {(s["pos"], s["carrying"]) for s in reachable_states(noisy)} == {(0, 0), (1, 0), (0, 1), (1, 1)}
    assert breadth_first_plan(m, determinisation="all-outcomes") == ("forward#1", "forward#1", "forward#1", "pick#1")


def test_costs_and_penalties() -> None:
    m = toy(conj(eq(v("pos"), 0), Not(v("carrying")), v("lamp"), v("door")))
    # forward costs 2 (three times), pick 1, entering pos = 2 adds 5
    assert plan_cost(m, ("forward", "forward", "forward", "pick")) == 2 * 3 + 1 + 5
    # picking first (at 0) costs the same: either plan is a cheapest one
    plan, cost = cheapest_plan(m)
    assert cost == 12 and plan_cost(m, plan) == 12 and sorted(plan) == ["forward"] * 3 + ["pick"]
    cheap_forward = toy(m.init)
    assert plan_cost(cheap_forward, ("pick", "forward", "forward", "forward")) == 12


# ---------------------------------------------------------------------------------------------
# the plan validator


@pytest.fixture
def door_open() -> Model:
    return toy(conj(eq(v("pos"), 0), Not(v("carrying")), v("lamp"), v("door")))


def test_validate_plan_ok(door_open: Model) -> None:
    r = validate_plan(door_open, ["forward", "forward", "forward", "pick"])
    assert r.ok and bool(r)
    assert [s["pos"] for s in r.states] == [0, 1, 2, 3, 3]
    assert r.states[-1]["carrying"] == 1


def test_validate_plan_unknown_action(door_open: Model) -> None:
    r = validate_plan(door_open, ["forward", "forwrd"])
    assert (r.ok, r.step, r.action) == (False, 1, "forwrd")
    assert r.reason == "step 2, forwrd: unknown action (did you mean forward?)"
    assert len(r.states) == 2
    r = validate_plan(door_open, ["forward#1"])
    assert r.reason == "step 1, forward#1: unknown action (names a#k need determinisation='all-outcomes')"
    r = validate_plan(door_open, ["openDoor"])
    assert r.reason == "step 1, openDoor: an action of ENV_1: plans list SYS actions only"


def test_validate_plan_precondition_with_several_clauses(door_open: Model) -> None:
    r = validate_plan(door_open, ["forward", "pick"])
    assert r.step == 1
    assert r.reason == "step 2, pick: precondition false: clause 1: pos is 1, not 3; clause 2: pos is 1, not 0"


def test_validate_plan_domain_guard(door_open: Model) -> None:
    r = validate_plan(door_open, ["forward"] * 4)
    assert r.reason == "step 4, forward: domain guard false: pos + 1 <= 3 is false (pos is 3)"


def test_validate_plan_guarantee_broken() -> None:
    m = toy(conj(eq(v("pos"), 0), Not(v("carrying")), v("lamp"), v("door"), eq(v("noise"), 1)))
    r = validate_plan(m, ["forward", "forward"])
    assert (r.step, r.action) == (1, "forward")
    assert r.reason == ("step 2, forward: guarantee broken: !(pos' = 2 & noise' = 1) "
                        "(Guarantee at toy.adl:7:1; pos' is 2, noise' is 1)")


def test_validate_plan_goal_not_reached(door_open: Model) -> None:
    r = validate_plan(door_open, ["forward", "forward"])
    assert (r.ok, r.step, r.action) == (False, 2, None)
    assert r.reason == "after step 2: goal not reached: carrying is 0, pos is 2, not 3"
    assert validate_plan(door_open, []).reason == "after step 0: goal not reached: carrying is 0, pos is 0, not 3"


def test_validate_plan_from_a_given_state(door_open: Model) -> None:
    s = st(door_open, pos=3, carrying=0, door=1, lamp=0, noise=0)
    assert validate_plan(door_open, ["pick"], initial=s).ok
    carried = s.updated({"pos": 1, "carrying": 1})
    r = validate_plan(door_open, ["pick"], initial=carried)
    assert r.reason == "step 1, pick: precondition false: clause 1: pos is 1, not 3, carrying is 1; clause 2: pos is 1, not 0, carrying is 1"


def test_validate_plan_pick_at_start_is_allowed_by_clause_2(door_open: Model) -> None:
    # clause 2 of pick ({pos = 0, !carrying}) holds at the start: the plan then lacks pos = 3
    r = validate_plan(door_open, ["pick"])
    assert r.reason == "after step 1: goal not reached: pos is 0, not 3"


def test_validate_game_run(door_open: Model) -> None:
    m = door_open
    s0 = st(m, pos=0, carrying=0, door=1, lamp=1, noise=0)
    s1 = st(m, pos=0, carrying=0, door=0, lamp=1, noise=1)   # forward slipped, door closed
    s2 = st(m, pos=1, carrying=0, door=1, lamp=1, noise=0)
    ok = validate_game_run(m, [s0, s1, s2], [{"SYS_1": "forward"}, {"SYS_1": "forward"}], goal_index=None)
    assert ok.ok
    r = validate_game_run(m, [s0, s1, s2], [{"SYS_1": "forward"}, {"SYS_1": "forward"}])
    assert r.reason == "after step 2: goal not reached: carrying is 0, pos is 1, not 3"
    jump = st(m, pos=3, carrying=0, door=1, lamp=1, noise=0)
    r = validate_game_run(m, [s0, jump], [{"SYS_1": "forward"}], goal_index=None)
    assert (r.ok, r.step) == (False, 0)
    assert r.reason.startswith("step 1 (SYS_1=forward): State(pos=3, ") and r.reason.endswith("is not a possible next state")
    r = validate_game_run(m, [s0.updated({"lamp": 0})], [], goal_index=None)
    assert r.reason == "the first state is not allowed by Init: lamp is 0"


# ---------------------------------------------------------------------------------------------
# the explicit GR(1) solver on tiny hand-made specifications


B = GR1Variable("b")
O = GR1Variable("o")


def spec(**parts) -> GR1Spec:
    return GR1Spec(inputs=(B,), outputs=(O,),
                   **{k: tuple(Part(f) for f in fs) for k, fs in parts.items()})


def test_explicit_safety_game() -> None:
    # the system loses when its output is 1 at the moment the environment raises b
    s = spec(sys_trans=[Not(And((Var("o"), Var("b", True))))])
    r = solve_gr1(s)
    assert r.realizable
    assert r.winning_region == {(0, 0), (1, 0)}
    assert r.states == 4
    forced_high = spec(sys_trans=[Not(And((Var("o"), Var("b", True))))], sys_init=[Var("o")])
    assert not solve_gr1(forced_high).realizable


def test_explicit_buchi_goal_needs_the_fairness_assumption() -> None:
    # o may be 1 only when the new input is 1; the goal is o infinitely often
    trans = [Implies(Var("o", True), Var("b", True))]
    no_fairness = spec(sys_trans=trans, sys_liveness=[Var("o")])
    r = solve_gr1(no_fairness)
    assert (r.realizable, r.winning_region) == (False, frozenset())
    fair = spec(sys_trans=trans, sys_liveness=[Var("o")], env_liveness=[Var("b")])
    r = solve_gr1(fair)
    assert r.realizable
    assert r.winning_region == {(0, 0), (0, 1), (1, 0), (1, 1)}


def test_explicit_initial_condition_quantifies_over_env_init() -> None:
    # the goal b & o can only be met when b stays 1 (env_trans keeps b); env_init allows b = 0
    s = spec(env_trans=[Cmp("=", Var("b", True), Var("b"))], sys_liveness=[And((Var("b"), Var("o")))])
    r = solve_gr1(s)
    assert r.winning_region == {(1, 0), (1, 1)}
    assert not r.realizable
    only_high = spec(env_init=[Var("b")], env_trans=[Cmp("=", Var("b", True), Var("b"))],
                     sys_liveness=[And((Var("b"), Var("o")))])
    assert solve_gr1(only_high).realizable


def test_explicit_stuck_environment_loses() -> None:
    s = spec(env_trans=[FALSE], sys_liveness=[FALSE])
    assert solve_gr1(s).winning_region == {(0, 0), (0, 1), (1, 0), (1, 1)}


def test_explicit_env_trans_may_not_read_next_outputs() -> None:
    with pytest.raises(ValueError, match="env_trans reads 'o'"):
        solve_gr1(spec(env_trans=[Var("o", True)]))

