"""PDDL to the ADLnE model: grounding, pruning, names, outcomes, Init, Goal, and the .adl round trip."""

from __future__ import annotations

from dataclasses import replace

from adlne.expr import And, Not, Var, holds, to_text
from adlne.load import load_text
from adlne.pddl import load_pddl_text, model_to_adl
from adlne.semantics.classical import breadth_first_plan
from adlne.semantics.validate import validate_plan

TOY_DOMAIN = """(define (domain Toy-World)
  (:requirements :strips :typing :equality :negative-preconditions :non-deterministic)
  (:types room - place box robot)
  (:constants hall - room)
  (:predicates (at ?r - robot ?p - place) (connected ?a ?b - place) (holding ?r - robot ?b - box)
               (in ?b - box ?p - place) (broken ?b - box) (goal) (tagged ?x - (either box robot)))
  (:action move
    :parameters (?r - robot ?from ?to - place)
    :precondition (and (at ?r ?from) (connected ?from ?to) (not (= ?from ?to)))
    :effect (and (at ?r ?to) (not (at ?r ?from))))
  (:action pick-up
    :parameters (?r - robot ?b - box ?p - place)
    :precondition (and (at ?r ?p) (in ?b ?p) (forall (?c - box) (not (holding ?r ?c))))
    :effect (and (not (in ?b ?p)) (oneof (holding ?r ?b) (and (holding ?r ?b) (broken ?b)))
                 (oneof (and) (goal))))
  (:action drop
    :parameters (?r - robot ?b - box)
    :precondition (and (holding ?r ?b)
                       (or (at ?r hall) (exists (?p - room) (and (at ?r ?p) (not (= ?p hall))))))
    :effect (and (not (holding ?r ?b)) (goal)))
  (:action tag
    :parameters (?x - (either box robot))
    :precondition (not (tagged ?x))
    :effect (tagged ?x)))
"""
TOY_PROBLEM = """(define (problem toy-1) (:domain toy-world)
  (:objects kitchen - room yard - place r1 - robot b1 - box)
  (:init (at r1 hall) (in b1 kitchen) (connected hall kitchen) (connected kitchen hall)
         (connected kitchen yard))
  (:goal (and (goal) (not (broken b1)) (tagged r1))))
"""


def toy(**opts):
    return load_pddl_text(TOY_DOMAIN, TOY_PROBLEM, "toy-domain.pddl", "toy-problem.pddl", **opts)


def test_variables_are_the_written_and_goal_atoms_in_declaration_order():
    m = toy()
    assert [v.name for v in m.variables] == [
        "at_r1_hall", "at_r1_kitchen", "at_r1_yard", "holding_r1_b1", "in_b1_kitchen", "broken_b1",
        "goal_", "tagged_r1", "tagged_b1"]
    assert all(v.is_bool for v in m.variables)
    assert m.domain == "toy_world"
    assert m.file == "toy-problem.pddl"


def test_grounding_respects_types_either_equality_statics_and_reachability():
    m = toy()
    # move: only the connected pairs; pick-up: only where the box can be (kitchen); tag: box or robot
    assert [(a.name, a.number, a.tag, a.schema) for a in m.actions] == [
        ("move_r1_hall_kitchen", 1, "SYS", "move"), ("move_r1_kitchen_hall", 2, "SYS", "move"),
        ("move_r1_kitchen_yard", 3, "SYS", "move"), ("pick_up_r1_b1_kitchen", 4, "SYS", "pick-up"),
        ("drop_r1_b1", 5, "SYS", "drop"), ("tag_r1", 6, "SYS", "tag"), ("tag_b1", 7, "SYS", "tag")]


def test_static_atoms_are_folded_out_of_preconditions():
    m = toy()
    (clause,) = m.action["move_r1_kitchen_yard"].precondition
    assert clause.formula == Var("at_r1_kitchen")


def test_forall_precondition_and_exists_or_give_dnf_clauses():
    m = toy()
    (pick,) = m.action["pick_up_r1_b1_kitchen"].precondition
    assert to_text(pick.formula) == "at_r1_kitchen & in_b1_kitchen & !holding_r1_b1"
    drop = [to_text(c.formula) for c in m.action["drop_r1_b1"].precondition]
    assert drop == ["holding_r1_b1 & at_r1_hall", "holding_r1_b1 & at_r1_kitchen"]


def test_nested_oneof_is_the_product_of_outcomes():
    a = toy().action["pick_up_r1_b1_kitchen"]
    assert [to_text(o.formula) for o in a.outcomes] == [
        "holding_r1_b1' & !in_b1_kitchen'",
        "holding_r1_b1' & !in_b1_kitchen' & goal_'",
        "holding_r1_b1' & !in_b1_kitchen' & broken_b1'",
        "holding_r1_b1' & !in_b1_kitchen' & broken_b1' & goal_'"]
    assert a.outcomes[3].writes == {"holding_r1_b1", "in_b1_kitchen", "broken_b1", "goal_"}


def test_init_is_the_closed_world_and_goal_is_one_condition():
    m = toy()
    assert isinstance(m.init, And) and len(m.init.args) == len(m.variables)
    state = {v.name: int(v.name in ("at_r1_hall", "in_b1_kitchen")) for v in m.variables}
    assert holds(m.init, state)
    for v in m.variables:   # Init fixes every variable: flipping any one leaves it
        assert not holds(m.init, {**state, v.name: 1 - state[v.name]}), v.name
    assert Not(Var("goal_")) in m.init.args and Var("at_r1_hall") in m.init.args
    (goal,) = m.goals
    assert to_text(goal.formula) == "goal_ & !broken_b1 & tagged_r1"


def test_classical_reading_plans_with_the_first_outcome():
    m = toy()
    plan = breadth_first_plan(m)
    assert plan is not None and len(plan) == 4
    assert validate_plan(m, plan).ok
    assert validate_plan(m, ("move_r1_hall_kitchen", "pick_up_r1_b1_kitchen", "drop_r1_b1", "tag_r1")).ok


def test_add_wins_over_delete_and_frame_keeps_the_rest():
    domain = """(define (domain d) (:predicates (p) (q) (r))
      (:action a :precondition (q) :effect (and (not (p)) (p) (not (q)))))"""
    problem = "(define (problem x) (:domain d) (:init (q)) (:goal (and (p) (not (q)))))"
    m = load_pddl_text(domain, problem)
    (o,) = m.action["a"].outcomes
    assert to_text(o.formula) == "p' & !q'" and o.writes == {"p", "q"}
    assert [v.name for v in m.variables] == ["p", "q"]   # r is never written nor in the goal


def test_keyword_and_clashing_names_are_escaped():
    domain = """(define (domain d) (:predicates (init) (a-b) (a_b))
      (:action Goal :effect (and (init) (a-b) (a_b))))"""
    m = load_pddl_text(domain, "(define (problem x) (:domain d) (:init) (:goal (init)))")
    assert [v.name for v in m.variables] == ["init_", "a_b", "a_b_2"]
    assert [a.name for a in m.actions] == ["goal_"]


def test_unreachable_goal_keeps_its_atoms_as_variables():
    domain = """(define (domain d) (:predicates (p) (q)) (:action a :precondition (p) :effect (q)))"""
    m = load_pddl_text(domain, "(define (problem x) (:domain d) (:init) (:goal (q)))")
    assert m.actions == () and [v.name for v in m.variables] == ["q"]
    assert breadth_first_plan(m) is None


def test_adl_text_reads_back_to_the_same_model():
    for fairness in ("none", "outcomes"):
        m = toy(fairness=fairness)
        text = model_to_adl(m)
        back = load_text(text, "toy.adl")
        strip = lambda x: replace(x, file="", actions=tuple(replace(a, schema="") for a in x.actions))  # noqa: E731
        assert strip(back) == strip(m), fairness
    assert "Action(pick_up_r1_b1_kitchen, SYS,\n  PRECOND: {at_r1_kitchen, in_b1_kitchen, !holding_r1_b1}" in \
        model_to_adl(toy())
