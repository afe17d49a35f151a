"""Fair outcomes (docs/fair.md): the language, the checker's messages, the gr1 answers and the exports."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from click.testing import CliRunner

from adlne.errors import LoadError, UnsupportedError
from adlne.load import load_file, load_text
from adlne.slugs import to_structuredslugs
from adlne.translate_gr1 import to_gr1
from planners.backends.gr1.backend import GR1Backend
from planners.base import Status, solve
from planners.cli import main

ROOT = Path(__file__).resolve().parents[1]
SLIPPERY = ROOT / "examples" / "slippery.adl"

SLIP = """domain slip
var x: 0..3
Init({x = 0})
Action(step, SYS, PRECOND: {x < 3} EFFECT: %s {x = x + 1}, {x = x})
Goal({x = 3})
"""


def test_fair_marks_the_action_and_only_it():
    model = load_text(SLIP % "fair")
    assert model.action["step"].fair and model.fair_actions == (model.action["step"],)
    assert not load_text(SLIP % "").action["step"].fair
    assert load_text(SLIP % "FAIR").action["step"].fair          # keywords are case-insensitive


def test_fair_is_a_keyword_only_after_effect():
    text = """domain d
var fair: bool
Init({!fair})
Action(set, SYS, PRECOND: {!fair} EFFECT: fair {fair}, {!fair})
Goal({fair})
"""
    model = load_text(text)
    assert model.var["fair"].is_bool and model.action["set"].fair


def test_fair_on_an_env_action_is_a_located_error():
    text = """domain d
var x: 0..2
var e: bool
Init({x = 0, !e})
Action(a, SYS, PRECOND: {x < 2} EFFECT: {x = x + 1})
Action(flip, ENV, PRECOND: TRUE EFFECT: fair {e}, {!e})
Goal({x = 2})
"""
    with pytest.raises(LoadError) as exc:
        load_text(text, "env.adl")
    (d,) = exc.value.diagnostics
    assert (d.severity, d.pos.line, d.pos.col) == ("error", 6, 33)
    assert d.message == "ENV action flip has fair outcomes: the environment's own choices stay adversarial"
    assert d.expected == "'fair' only on the EFFECT of a SYS action"


def test_fair_on_a_deterministic_effect_is_a_warning_and_no_mark():
    text = SLIP.replace("{x = x + 1}, {x = x}", "{x = x + 1}") % "fair"
    model = load_text(text, "det.adl")
    assert not model.action["step"].fair
    (w,) = [d for d in model.warnings if "fair" in d.message]
    assert (w.severity, w.pos.line, w.pos.col) == ("warning", 4, 36)
    assert w.message == "'fair' on the deterministic effect of step has no meaning and is ignored"


def test_law_3_keeps_a_fair_action_an_action():
    # the only, always enabled action of a tag is a Guarantee (law 3), unless its outcomes are fair
    text = SLIP.replace("PRECOND: {x < 3}", "PRECOND: TRUE").replace("x + 1", "x") % "fair"
    assert [a.name for a in load_text(text).actions] == ["step"]


@pytest.mark.parametrize("mark, status", [("fair", Status.REALIZABLE), ("", Status.UNREALIZABLE)])
def test_gr1_solves_strong_cyclic(mark, status):
    result = solve(GR1Backend(), load_text(SLIP % mark))
    assert result.status is status
    assert ("fair_outcomes" in result.details) == bool(mark)


def test_the_slippery_example_has_no_strong_plan_and_a_strong_cyclic_policy():
    fair = solve(GR1Backend(), load_file(str(SLIPPERY)))
    assert fair.status is Status.REALIZABLE
    assert fair.details["plan"] == "no plan: the environment has 2 moves at step 1: the run is not forced"
    strong = load_text(SLIPPERY.read_text().replace("EFFECT: fair", "EFFECT:"))
    assert solve(GR1Backend(), strong).status is Status.UNREALIZABLE


def test_an_unrealizable_fair_game_has_no_witness_and_says_why():
    text = SLIP.replace("{x = x}", "{x = 0}").replace("x < 3", "x < 2").replace("x = 3", "x = 2")
    text = text.replace("var x: 0..3", "var x: 0..3\nvar broken: bool").replace("{x = 0}", "{broken}")
    text = text.replace("Init({broken})", "Init({x = 0, !broken})").replace("{x < 2}", "{x < 2, !broken}")
    model = load_text(text % "fair")
    result = solve(GR1Backend(), model)
    assert result.status is Status.UNREALIZABLE
    assert result.details["witness"].startswith("none: the environment's counter-strategy under fair")
    assert result.details["winning_initial_states"] == 0


def test_slugs_cannot_state_fair_outcomes():
    with pytest.raises(UnsupportedError, match="strong fairness, which a GR.1. file cannot state"):
        to_structuredslugs(to_gr1(load_text(SLIP % "fair", "slip.adl")))


def test_the_strategy_plays_the_protocol_and_reaches_the_goal_when_outcomes_are_drawn_at_random():
    import random

    from adlne.semantics import successors

    model = load_file(str(SLIPPERY))
    strategy = GR1Backend().synthesize(model)
    rng = random.Random(7)
    steps = []
    for _ in range(50):
        state = {"x": 0, "y": 0, "wet": 0}
        move = strategy.step(state, strategy.start(state))
        for t in range(400):
            assert move is not None and move.actions["SYS"] != "skate"
            if (state["x"], state["y"]) == (4, 4):
                steps.append(t)
                break
            state = dict(rng.choice(sorted(successors(model, state, move.actions), key=lambda s: tuple(s.values()))))
            move = strategy.step(state, move.memory)
        else:
            raise AssertionError("a run of 400 steps did not reach the corner")
    assert min(steps) >= 8
    aut = strategy.as_automaton()
    assert aut.states and all(s.actions for s in aut.states)


def test_export_to_slugs_says_why_on_the_command_line():
    out = CliRunner().invoke(main, ["export", str(SLIPPERY), "--to", "slugs"])
    assert out.exit_code == 34
    assert re.search(r"slippery\.adl:\d+:1: fair outcomes \(fair outcome 1 of east, north, northOnIce\) "
                     r"are strong fairness, which a GR\(1\) file cannot state", out.output)


def test_verify_accepts_the_fair_strategy_and_rejects_it_without_fairness(tmp_path):
    ctl = tmp_path / "slippery.json"
    made = CliRunner().invoke(main, ["synthesize", str(SLIPPERY), "-o", str(ctl)])
    assert made.exit_code == 0, made.output
    fair = CliRunner().invoke(main, ["verify", str(SLIPPERY), str(ctl)])
    assert fair.exit_code == 0 and "verified: 9 reachable states of the controller, 18 transitions" in fair.output
    unfair = tmp_path / "unfair.adl"
    unfair.write_text(SLIPPERY.read_text().replace("EFFECT: fair", "EFFECT:"))
    rejected = CliRunner().invoke(main, ["verify", str(unfair), str(ctl)])
    assert rejected.exit_code != 0
    assert "REJECTED: 1 liveness" in rejected.output
    assert "a cycle that the environment can repeat for ever never visits Goal 1" in rejected.output


def test_fair_groups_split_the_successors_by_outcome():
    from adlne.semantics import fair_groups, successors

    model = load_text(SLIP % "fair")
    state = {"x": 1}
    groups = fair_groups(model, state, {"SYS": "step"})
    assert [sorted(s["x"] for s in g) for g in groups] == [[2], [1]]
    assert frozenset().union(*groups) == successors(model, state, {"SYS": "step"})
    assert fair_groups(load_text(SLIP % ""), state, {"SYS": "step"}) == ()


def test_explain_says_it_does_not_know_fair_outcomes():
    model = load_text(SLIP.replace("{x = x}", "{x = 0}") % "fair", "slip.adl")
    found = GR1Backend().explain(model)
    assert found.status is Status.UNSUPPORTED
    assert found.details["reason"] == ("slip.adl:4:1: explain does not know fair outcomes (docs/fair.md); "
                                       "its cores and stories read every outcome as adversarial")


def test_a_backend_without_fair_outcomes_says_unsupported():
    from planners.base import Capabilities, unsupported_reason

    model = load_text(SLIP % "fair", "slip.adl")
    reason = unsupported_reason(Capabilities(environment=True, nondeterminism=True), model)
    assert reason == ("action step (slip.adl:4:1) has fair outcomes (docs/fair.md); this backend reads "
                      "every outcome as the environment's adversarial choice")
    assert unsupported_reason(Capabilities(determinises=True), model) is None


def test_solve_takes_the_pddl_fairness_option_on_the_command_line(tmp_path):
    (tmp_path / "domain.pddl").write_text("""(define (domain coin) (:predicates (heads))
      (:action flip :precondition (not (heads)) :effect (oneof (heads) (and))))""")
    (tmp_path / "p.pddl").write_text("(define (problem p) (:domain coin) (:init) (:goal (heads)))")
    files = [str(tmp_path / "domain.pddl"), str(tmp_path / "p.pddl")]
    strong = CliRunner().invoke(main, ["solve", *files, "--backend", "gr1", "--opt", "solution=strong"])
    assert strong.exit_code == 11 and "gr1: unrealizable" in strong.output
    cyclic = CliRunner().invoke(main, ["solve", *files, "--backend", "gr1"])   # strong-cyclic: the default
    assert cyclic.exit_code == 0 and "gr1: realizable" in cyclic.output
    game = ["--backend", "gr1", "--opt", "fond=game"]   # the BDD game: the reader's fairness option decides
    adversarial = CliRunner().invoke(main, ["solve", *files, *game])
    assert adversarial.exit_code == 11 and "gr1: unrealizable" in adversarial.output
    fair = CliRunner().invoke(main, ["solve", *files, *game, "--opt", "fairness=outcomes"])
    assert fair.exit_code == 0 and "gr1: realizable" in fair.output
    bad = CliRunner().invoke(main, ["solve", *files, "--opt", "fairness=bogus"])
    assert bad.exit_code == 33
    assert "p.pddl: PDDL option fairness='bogus': expected one of none, outcomes, window" in bad.output


def test_fond_pddl_the_explicit_engine_cannot_take_goes_to_the_fair_game(tmp_path):
    """Regression: a FOND PDDL problem with conditional effects was `unsupported` for strong-cyclic
    policies; the BDD game decides it with fair outcomes (strong: adversarial, whatever the reader marked)."""
    (tmp_path / "domain.pddl").write_text("""(define (domain coinc) (:predicates (heads) (lucky))
      (:action flip :precondition (not (heads))
        :effect (oneof (when (lucky) (heads)) (and (lucky)))))""")
    (tmp_path / "q.pddl").write_text("(define (problem q) (:domain coinc) (:init) (:goal (heads)))")
    files = [str(tmp_path / "domain.pddl"), str(tmp_path / "q.pddl"), "--backend", "gr1"]
    cyclic = CliRunner().invoke(main, ["solve", *files])
    assert cyclic.exit_code == 0 and "gr1: realizable" in cyclic.output
    for extra in ([], ["--opt", "fairness=outcomes"]):
        strong = CliRunner().invoke(main, ["solve", *files, "--opt", "solution=strong", *extra])
        assert strong.exit_code == 11 and "gr1: unrealizable" in strong.output, extra
