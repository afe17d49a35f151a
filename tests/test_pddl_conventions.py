"""Fast Downward's conventions: a problem named alone, a default backend, IPC plan files, VAL's verdicts."""

from __future__ import annotations

import json
import shutil

import pytest
from click.testing import CliRunner

from adlne.errors import LoadError
from adlne.pddl.discover import domain_candidates, find_domain
from adlne.pddl.validate import read_plan, validate_files
from planners.cli import main
from planners.validate import validate_command
from tests.helpers import SHARED, requires_shared

DOMAIN = """(define (domain blocks) (:requirements :strips :typing) (:types block)
  (:predicates (on ?x - block ?y - block) (ontable ?x - block) (clear ?x - block) (handempty) (holding ?x - block))
  (:action pick-up :parameters (?x - block)
    :precondition (and (clear ?x) (ontable ?x) (handempty))
    :effect (and (not (ontable ?x)) (not (clear ?x)) (not (handempty)) (holding ?x)))
  (:action put-down :parameters (?x - block)
    :precondition (holding ?x)
    :effect (and (not (holding ?x)) (clear ?x) (handempty) (ontable ?x)))
  (:action stack :parameters (?x - block ?y - block)
    :precondition (and (holding ?x) (clear ?y))
    :effect (and (not (holding ?x)) (not (clear ?y)) (clear ?x) (handempty) (on ?x ?y)))
  (:action unstack :parameters (?x - block ?y - block)
    :precondition (and (on ?x ?y) (clear ?x) (handempty))
    :effect (and (holding ?x) (clear ?y) (not (clear ?x)) (not (handempty)) (not (on ?x ?y)))))
"""
PROBLEM = """(define (problem two) (:domain blocks) (:objects a b - block)
  (:init (clear a) (clear b) (ontable a) (ontable b) (handempty))
  (:goal (on b a)))
"""


@pytest.fixture()
def blocks(tmp_path):
    (tmp_path / "domain.pddl").write_text(DOMAIN, encoding="utf-8")
    (tmp_path / "p01.pddl").write_text(PROBLEM, encoding="utf-8")
    return tmp_path


def write_plan(folder, lines):
    path = folder / "plan"
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path


# --- domain discovery ------------------------------------------------------------------------------
def test_domain_candidates_follow_fast_downward_then_pyperplan(tmp_path):
    names = [p.name for p in domain_candidates(tmp_path / "p01-s2-n1.pddl")]
    assert names[:5] == ["domain.pddl", "p01-s2-n1-domain.pddl", "p01-domain.pddl", "domain_p01-s2-n1.pddl",
                         "domain-p01-s2-n1.pddl"]


def test_find_domain_beside_the_problem(blocks, tmp_path):
    assert find_domain(blocks / "p01.pddl") == blocks / "domain.pddl"
    other = tmp_path / "other"
    other.mkdir()
    (other / "p07.pddl").write_text(PROBLEM, encoding="utf-8")
    assert find_domain(other / "p07.pddl") is None
    (other / "p07-domain.pddl").write_text(DOMAIN, encoding="utf-8")
    assert find_domain(other / "p07.pddl") == other / "p07-domain.pddl"
    # a file that is no domain does not count
    (other / "p07-domain.pddl").write_text(PROBLEM, encoding="utf-8")
    assert find_domain(other / "p07.pddl") is None


@requires_shared
def test_psr_small_pairs_by_the_first_three_characters():
    folder = SHARED / "benchmarks" / "external" / "ipc-costs" / "psr-small"
    assert find_domain(folder / "p01-s2-n1-l2-f50.pddl") == folder / "p01-domain.pddl"


# --- planners solve PROBLEM.pddl --plan-file -------------------------------------------------------
def test_solve_a_problem_alone_writes_sas_plan_with_pddl_names(blocks, monkeypatch):
    monkeypatch.chdir(blocks)
    r = CliRunner().invoke(main, ["solve", "p01.pddl", "--plan-file"])
    assert r.exit_code == 0, r.output
    assert "goap: plan, 2 steps, cost 2" in r.output and "(pick-up b)" in r.output
    assert (blocks / "sas_plan").read_text() == "(pick-up b)\n(stack b a)\n; cost = 2 (unit cost)\n"
    r = CliRunner().invoke(validate_command, ["p01.pddl", "sas_plan"])
    assert r.exit_code == 0 and r.output == "Plan valid: 2 steps, cost 2 (unit cost)\n"


def test_plan_files_of_several_inputs_are_numbered(blocks, monkeypatch):
    monkeypatch.chdir(blocks)
    shutil.copy(blocks / "p01.pddl", blocks / "p02.pddl")
    r = CliRunner().invoke(main, ["solve", "p01.pddl", "p02.pddl", "--plan-file", "out", "--json"])
    assert r.exit_code == 0, r.output
    assert [json.loads(x)["backend"] for x in r.output.splitlines()] == ["goap", "goap"]
    assert (blocks / "out.1").is_file() and (blocks / "out.2").is_file()


def test_default_backend_is_gr1_for_games():
    r = CliRunner().invoke(main, ["solve", "examples/tgrid.adl", "--json"])
    assert json.loads(r.output.splitlines()[0])["backend"] == "gr1"


def test_a_problem_without_domain_is_a_clear_error(tmp_path):
    (tmp_path / "lonely.pddl").write_text(PROBLEM, encoding="utf-8")
    r = CliRunner().invoke(main, ["solve", str(tmp_path / "lonely.pddl")])
    assert r.exit_code != 0 and "no domain file found beside this PDDL problem" in r.output


# --- planners validate: VAL's verdicts on hand-broken plans ---------------------------------------
@pytest.mark.parametrize("lines, reason", [
    (["(pick-up b)", "(stack b b)"], "step 2 (stack b b): precondition (clear b) is false"),
    (["(pick-up b)", "(pick-up a)"], "step 2 (pick-up a): precondition (handempty) is false"),
    (["(unstack b a)"], "step 1 (unstack b a): precondition (on b a) is false"),
    (["(pick-up b)"], "the goal is not reached after 1 steps: (on b a) is false"),
    (["(fly b)"], "step 1 (fly b): no action 'fly' in the domain"),
    (["(pick-up b a)"], "step 1 (pick-up b a): action 'pick-up' takes 1 argument(s), 2 given"),
    (["(pick-up z)"], "step 1 (pick-up z): no object 'z'"),
])
def test_validate_names_the_failing_step(blocks, lines, reason):
    verdict = validate_files(blocks / "domain.pddl", blocks / "p01.pddl", write_plan(blocks, lines))
    assert not verdict.valid and verdict.reason == reason
    r = CliRunner().invoke(validate_command, [str(blocks / "domain.pddl"), str(blocks / "p01.pddl"),
                                              str(blocks / "plan")])
    assert r.exit_code == 1 and r.output == f"Plan invalid: {reason}\n"


def test_validate_accepts_comments_case_and_numbered_steps(blocks):
    plan = write_plan(blocks, ["; a comment", "0: (PICK-UP B) [1]", "(stack b a) ; done", "; cost = 2 (unit cost)"])
    verdict = validate_files(blocks / "domain.pddl", blocks / "p01.pddl", plan)
    assert verdict.valid and verdict.cost == 2 and verdict.steps == 2


def test_a_plan_line_that_is_not_a_step_is_located(blocks):
    plan = write_plan(blocks, ["(pick-up b)", "stack b a"])
    with pytest.raises(LoadError) as exc:
        validate_files(blocks / "domain.pddl", blocks / "p01.pddl", plan)
    d = exc.value.diagnostics[0]
    assert (d.pos.line, d.message) == (2, "not a plan step: 'stack b a'")
    r = CliRunner().invoke(validate_command, [str(blocks / "p01.pddl"), str(plan)])
    assert r.exit_code == 33


def test_costs_conditional_effects_and_derived_predicates_in_the_validator(tmp_path):
    domain = """(define (domain lamps) (:requirements :adl :action-costs :derived-predicates)
      (:types lamp) (:predicates (on ?l - lamp) (wired ?l - lamp) (all-on))
      (:functions (total-cost) - number (price ?l - lamp) - number)
      (:derived (all-on) (forall (?l - lamp) (on ?l)))
      (:action flip :parameters (?l - lamp)
        :precondition (not (on ?l))
        :effect (and (on ?l) (forall (?m - lamp) (when (wired ?m) (on ?m))) (increase (total-cost) (price ?l)))))"""
    problem = """(define (problem p) (:domain lamps) (:objects a b c - lamp) (:init (wired c)
      (= (price a) 3) (= (price b) 5) (= (price c) 1) (= (total-cost) 0))
      (:goal (all-on)) (:metric minimize (total-cost)))"""
    (tmp_path / "d.pddl").write_text(domain, encoding="utf-8")
    (tmp_path / "p.pddl").write_text(problem, encoding="utf-8")
    good = validate_files(tmp_path / "d.pddl", tmp_path / "p.pddl", write_plan(tmp_path, ["(flip a)", "(flip b)"]))
    assert good.valid and good.cost == 8 and not good.unit_cost and "general cost" in good.text()
    bad = validate_files(tmp_path / "d.pddl", tmp_path / "p.pddl", write_plan(tmp_path, ["(flip a)", "(flip c)"]))
    assert bad.reason == "step 2 (flip c): precondition (on c) is true"
    from adlne.pddl import load_pddl
    from planners.backends.goap import GOAPBackend
    from planners.backends.sat import SATBackend
    from planners.base import solve

    model = load_pddl(tmp_path / "d.pddl", tmp_path / "p.pddl")
    r = solve(GOAPBackend(), model)
    assert r.cost == 8 and len(r.plan) == 2
    r = solve(SATBackend(), model)
    assert r.length == 2


def test_read_plan_steps():
    steps = read_plan("(a x)\n\n(B Y z)\n")
    assert [(s.name, s.args, s.line) for s in steps] == [("a", ("x",), 1), ("b", ("y", "z"), 3)]


def test_a_missing_pddl_file_does_not_take_the_next_input_as_its_problem(blocks, monkeypatch):
    # regression: "missing.pddl p01.pddl" was read as one DOMAIN PROBLEM pair, one record for two inputs
    monkeypatch.chdir(blocks)
    r = CliRunner().invoke(main, ["solve", "missing.pddl", "p01.pddl", "--json"])
    records = [json.loads(x) for x in r.output.splitlines()]
    assert [(x["file"], x["status"]) for x in records] == [("missing.pddl", "error"), ("p01.pddl", "plan")]
    assert records[0]["details"]["reason"] == "no such file"
    assert records[1]["length"] == 2
