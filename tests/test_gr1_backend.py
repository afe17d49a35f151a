"""The gr1 backend on the examples: answers, plans, controllers, exports, options and witnesses."""

from __future__ import annotations

import json
import random

import pytest

from adlne.errors import OptionError
from adlne.expr import Cmp, Const, Var
from adlne.gr1spec import GR1Spec, GR1Variable, Part
from adlne.load import load_file
from adlne.semantics import successors, validate_game_run, validate_plan
from adlne.translate_gr1 import to_gr1
from planners.base import Status, solve
from planners.backends.gr1 import GR1Backend, StrategyError, build_automaton
from tests.explicit_gr1 import solve_gr1
from tests.helpers import EXAMPLES

VAULT_PLAN = ("unDock", "moveTo[1]", "survey[1]", "moveTo[2]", "survey[2]", "moveTo[3]", "survey[3]",
              "moveTo[4]", "survey[4]", "moveTo[5]", "survey[5]", "moveToDockingArea", "dock")


@pytest.fixture(scope="module")
def backend() -> GR1Backend:
    return GR1Backend()


def test_backend_contract(backend):
    assert backend.name == "gr1"
    caps = backend.capabilities
    assert (caps.environment, caps.nondeterminism, caps.integers, caps.costs,
            caps.several_goals, caps.parallel_sys_tags) == (True, True, True, False, True, True)
    with pytest.raises(OptionError, match="no option 'colour'"):
        solve(backend, load_file(EXAMPLES / "vault.adl"), {"colour": "red"})
    with pytest.raises(OptionError):
        solve(backend, load_file(EXAMPLES / "vault.adl"), {"bdd": "sylvan"})


def test_tgrid_realizable_with_fairness_and_unrealizable_without(backend):
    fair = solve(backend, load_file(EXAMPLES / "tgrid.adl"))
    assert fair.status is Status.REALIZABLE
    assert fair.plan is None          # the obstacle has two moves: the run is not forced
    unfair = solve(backend, load_file(EXAMPLES / "tgrid.adl", {"FAIR": 0}))
    assert unfair.status is Status.UNREALIZABLE
    w = unfair.details["witness"]
    assert w["kind"] == "liveness" and w["defeated"][0].startswith("Goal 1: y = 2")
    # the thesis's losing word: the obstacle shuttles s3, s1, s3, ... and the robot stays at s0
    assert [(s["x"], s["y"]) for s in w["steps"]] == [(3, 0), (1, 0)]
    assert w["loop_start"] == 0
    assert "repeats from step 0" in unfair.details["witness_text"]


def test_vault_plan_is_the_13_actions_and_valid(backend):
    model = load_file(EXAMPLES / "vault.adl")
    result = solve(backend, model)
    assert result.status is Status.REALIZABLE
    assert result.plan == VAULT_PLAN and result.length == 13
    assert validate_plan(model, result.plan).ok
    d = result.details
    assert d["bdd"] == "cudd" and d["cpre_calls"] > 0 and d["winning_initial_states"] == 2
    assert d["strategy_states"] == 15       # 2 initial states (idle, unDock) + 13 along the run
    assert set(d["seconds"]) >= {"encode", "fixpoint", "strategy", "automaton"}


def test_vault_with_more_cabinets_plans_every_survey(backend):
    model = load_file(EXAMPLES / "vault.adl", {"N": 8})
    result = solve(backend, model)
    assert result.length == 2 * 8 + 3 and validate_plan(model, result.plan).ok


def test_controller_steps_the_vault_and_refuses_bad_states(backend):
    model = load_file(EXAMPLES / "vault.adl")
    strategy = backend.synthesize(model)
    ctl = strategy.controller()
    state = {v.name: 0 for v in model.variables} | {"docked": 1, "at_dockingArea": 1}
    names = []
    for _ in range(14):
        choice = ctl.move(state)
        assert set(choice) == {"SYS"}
        if choice["SYS"] is None:
            break
        names.append(choice["SYS"])
        (state,) = successors(model, state, choice)
    assert tuple(names) == VAULT_PLAN
    with pytest.raises(StrategyError, match="unreachable"):
        ctl.move({**state, "docked": 0, "surveyed[1]": 0})
    with pytest.raises(StrategyError, match="outside"):
        strategy.controller().move({v.name: 0 for v in model.variables} | {"battery_low": 5})


@pytest.mark.parametrize("example", ["tgrid.adl", "switching/case1.adl"])
def test_strategy_runs_are_valid_game_runs(backend, example):
    model = load_file(EXAMPLES / example)
    strategy = backend.synthesize(model)
    rng = random.Random(7)
    for _ in range(3):
        ctl = strategy.controller()
        s = {v.name: v.lo for v in model.variables}
        for k, v in {"tgrid.adl": {"x": 3, "y": 0},
                     "switching/case1.adl": {"a_x": 2, "a_y": 2, "battery": 31}}[example].items():
            s[k] = v
        states, choices = [s], []
        for _ in range(25):
            choice = ctl.move(states[-1])
            choices.append(choice)
            states.append(rng.choice(sorted(successors(model, states[-1], choice), key=repr)))
        ctl.move(states[-1])
        verdict = validate_game_run(model, states, choices, goal_index=None)
        assert verdict.ok, verdict.reason


def test_env_move_delays_but_stays_legal(backend):
    model = load_file(EXAMPLES / "tgrid.adl")
    strategy = backend.synthesize(model)
    ctl = strategy.controller()
    ctl.move({"x": 3, "y": 0})
    nxt = ctl.env_move()
    assert nxt["x"] in (1, 4) and nxt["y"] == 0
    assert nxt["x"] == 1       # x = 4 would let the robot through: the adversary blocks at s1


def test_winning_region_states_match_the_explicit_solver(backend):
    model = load_file(EXAMPLES / "tgrid.adl")
    spec = to_gr1(model)
    strategy = backend.synthesize(model)
    explicit = solve_gr1(spec)
    names = [v.name for v in spec.variables]
    expected = sorted({tuple(dict(zip(names, s))[v.name] for v in spec.inputs)
                       for s in explicit.winning_region
                       if all(_holds(p, dict(zip(names, s))) for p in spec.sys_init)})
    got = [tuple(d[v.name] for v in spec.inputs) for d in strategy.winning_states()]
    assert got == expected and len(got) > 0


def _holds(part: Part, values: dict) -> bool:
    from adlne.expr import holds
    return holds(part.formula, values)


def test_domains_that_are_not_powers_of_two_never_give_out_of_range_values(backend):
    y = GR1Variable("y", 0, 2, False)          # 2 bits: the code 3 is not a value
    only_code_3 = GR1Spec((GR1Variable("x", 0, 1, True),), (y,),
                          sys_trans=tuple(Part(Cmp("!=", Var("y", True), Const(k))) for k in range(3)))
    r = backend.solve_spec(only_code_3)
    assert r.status is Status.UNREALIZABLE
    assert r.details["witness"]["kind"] == "safety"      # only the code 3 would satisfy SYS_TRANS
    shifted = GR1Spec((GR1Variable("o", 4, 10, False),), (GR1Variable("a", 1, 6, False),),
                      env_trans=(Part(Cmp("<=", Var("o", True), Const(11))),),
                      sys_trans=(Part(Cmp(">=", Var("a", True), Var("o", True))),),
                      sys_liveness=(Part(Cmp("=", Var("a"), Const(6))),))
    strategy = backend.synthesize(shifted)
    assert not strategy.realizable             # o' = 7..10 leaves no a' in 1..6
    fits = GR1Spec((GR1Variable("o", 4, 10, False),), (GR1Variable("a", 1, 11, False),),
                   sys_trans=(Part(Cmp(">=", Var("a", True), Var("o", True))),),
                   sys_liveness=(Part(Cmp("=", Var("a"), Const(11))),))
    aut = build_automaton(backend.synthesize(fits))
    assert aut.nodes
    for node in aut.nodes:
        values = dict(node.values)
        assert 4 <= values["o"] <= 10 and 1 <= values["a"] <= 11


def test_strategy_json_and_dot_exports(backend, tmp_path):
    model = load_file(EXAMPLES / "tgrid.adl")
    js, dot = tmp_path / "s.json", tmp_path / "s.dot"
    result = solve(backend, model, {"strategy_json": str(js), "strategy_dot": str(dot)})
    data = json.loads(js.read_text())
    assert data["version"] == 0 and data["slugs"] == "0.0.1"
    assert data["variables"] == ["y@0.0.4", "y@1", "y@2", "x@0.1.4", "x@1", "act_SYS@0.0.8", "act_SYS@1",
                                 "act_SYS@2", "act_SYS@3"]
    nodes = data["nodes"]
    assert len(nodes) == result.details["strategy_states"] == 7
    for node in nodes.values():
        assert node["rank"] == 0 and len(node["state"]) == len(data["variables"])
        assert node["trans"] and all(str(t) in nodes for t in node["trans"])
    text = dot.read_text()
    assert text.startswith("digraph strategy {") and text.count("->") == sum(len(n["trans"]) for n in nodes.values())
    assert "act_SYS=idle" in text


def test_export_refused_beyond_max_strategy_states(backend, tmp_path):
    js = tmp_path / "s.json"
    result = solve(backend, load_file(EXAMPLES / "tgrid.adl"),
                   {"strategy_json": str(js), "max_strategy_states": "3"})
    assert result.status is Status.REALIZABLE and not js.exists()
    assert "more than 3 states" in result.details["export_skipped"]


@pytest.mark.parametrize("options", [{"bdd": "autoref"}, {"reorder": "off"}, {"reorder": "on"},
                                     {"recycle": "false"}, {"order": "declaration"}])
def test_options_change_the_work_not_the_answer(backend, options):
    model = load_file(EXAMPLES / "tgrid.adl")
    base = solve(backend, model)
    other = solve(backend, model, options)
    assert other.status is base.status is Status.REALIZABLE
    assert other.details["winning_initial_states"] == base.details["winning_initial_states"]
    assert other.details["strategy_states"] == base.details["strategy_states"]
    if "bdd" in options:
        assert other.details["bdd"] == "autoref"


def test_realizability_only_skips_the_strategy(backend):
    r = solve(backend, load_file(EXAMPLES / "vault.adl"), {"realizability_only": "true"})
    assert r.status is Status.REALIZABLE and r.plan is None and "strategy_states" not in r.details
    u = solve(backend, load_file(EXAMPLES / "tgrid.adl", {"FAIR": 0}), {"realizability_only": "yes"})
    assert u.status is Status.UNREALIZABLE and u.details["witness"]["kind"] == "liveness"


def test_realizability_only_builds_no_targets_and_its_strategy_refuses_moves():
    from planners.backends.gr1.backend import OPTIONS, synthesize_spec
    spec = to_gr1(load_file(EXAMPLES / "vault.adl"))
    opts = {k: o.default for k, o in OPTIONS.items()}
    full = synthesize_spec(spec, opts).strategy
    only = synthesize_spec(spec, dict(opts, realizability_only=True)).strategy
    assert only.fixpoint.paths == () and full.fixpoint.paths
    assert only.winning_initial_count() == full.winning_initial_count() == 2   # initial actions: idle, unDock
    with pytest.raises(StrategyError, match="realizability only"):
        only.moves


def test_time_limit_gives_timeout_with_a_reason(backend):
    r = solve(backend, load_file(EXAMPLES / "switching" / "case1.adl"), deadline=0.0)
    assert r.status is Status.TIMEOUT and "time limit" in r.details["reason"]


def test_solve_spec_reports_errors_as_results(backend):
    bad = GR1Spec((GR1Variable("x", 0, 1, True),), (GR1Variable("y", 0, 1, True),),
                  env_trans=(Part(Var("y", True)),))
    r = backend.solve_spec(bad)
    assert r.status is Status.ERROR and "ENV_TRANS may not read the next value of an output" in r.details["reason"]


def test_counter_controller_plays_the_losing_word_of_the_thesis(backend):
    strategy = backend.synthesize(load_file(EXAMPLES / "tgrid.adl", {"FAIR": 0}))
    assert not strategy.realizable
    with pytest.raises(StrategyError):
        strategy.controller()
    env = strategy.counter_controller()
    x = env.initial()
    assert x == {"y": 0, "x": 3}
    obstacle = [x["x"]]
    for _ in range(4):             # the robot stays at s0 (idle); the obstacle shuttles s3, s1, ...
        x = env.step({"act_SYS": 0})
        obstacle.append(x["x"])
    assert obstacle == [3, 1, 3, 1, 3]
