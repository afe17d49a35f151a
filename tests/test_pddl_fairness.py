"""FOND games: strong solvability without fairness, exact strong-cyclic solving with
``fairness=outcomes`` (fair outcomes, docs/fair.md), and the sound window encoding ``fairness=window``."""

from __future__ import annotations


from adlne.expr import to_text
from adlne.pddl import load_pddl_text
from planners.base import Status, solve

from planners.backends import gr1

COIN = """(define (domain coin) (:predicates (heads))
  (:action flip :precondition (not (heads)) :effect (oneof (heads) (and))))"""
COIN_PROBLEM = "(define (problem p) (:domain coin) (:init) (:goal (heads)))"

# pouring may fail and loses the water: the retry needs one deterministic step (load) in between
POUR = """(define (domain pour) (:predicates (water) (done))
  (:action load :precondition (not (water)) :effect (water))
  (:action pour :precondition (water) :effect (and (not (water)) (oneof (and) (done)))))"""
POUR_PROBLEM = "(define (problem p) (:domain pour) (:init) (:goal (done)))"

# the retry of `try` needs `clean`, itself non-deterministic: strong-cyclic, but beyond the window
TWO = """(define (domain two) (:predicates (dirty) (done))
  (:action try :precondition (not (dirty)) :effect (oneof (done) (dirty)))
  (:action clean :precondition (dirty) :effect (oneof (not (dirty)) (and))))"""
TWO_PROBLEM = "(define (problem p) (:domain two) (:init) (:goal (done)))"


def realizable(domain: str, problem: str, **opts) -> bool:
    r = solve(gr1.GR1Backend(), load_pddl_text(domain, problem, **opts), {"realizability_only": True},
              deadline=60)
    assert r.status in (Status.REALIZABLE, Status.UNREALIZABLE), r.details.get("reason")
    return r.status is Status.REALIZABLE


def test_window_fairness_adds_record_age_toggle_guarantee_and_one_fairness_per_useful_outcome():
    m = load_pddl_text(COIN, COIN_PROBLEM, fairness="window")
    assert [(v.name, v.lo, v.hi) for v in m.variables] == [
        ("heads", 0, 1), ("last_outcome", 0, 2), ("outcome_age", 0, 2), ("step_toggle", 0, 1)]
    # outcome 2 changes nothing: being fair to it never helps, so it has no Fairness
    assert [to_text(f.formula) for f in m.fairness] == ["last_outcome < 1 | last_outcome > 2 | last_outcome = 1"]
    assert [to_text(g.formula) for g in m.guarantees] == ["step_toggle' != step_toggle | heads"]
    flip = m.action["flip"]
    assert [to_text(o.formula) for o in flip.outcomes] == [
        "heads' & last_outcome' = 1 & outcome_age' = 0 & step_toggle' != step_toggle",
        "last_outcome' = 2 & outcome_age' = 0 & step_toggle' != step_toggle"]
    assert to_text(m.init) == "!heads & last_outcome = 0 & outcome_age = 2 & !step_toggle"


def test_deterministic_actions_age_the_record_and_clear_it_at_the_window():
    m = load_pddl_text(POUR, POUR_PROBLEM, fairness="window", fairness_window="1")
    (o,) = m.action["load"].outcomes
    assert to_text(o.formula) == ("water' & (outcome_age < 1 & last_outcome' = last_outcome & "
                                  "outcome_age' = outcome_age + 1 | outcome_age >= 1 & last_outcome' = 0 & "
                                  "outcome_age' = 1) & step_toggle' != step_toggle")


def test_deterministic_problem_is_unchanged_by_the_option():
    domain = "(define (domain d) (:predicates (p)) (:action a :effect (p)))"
    problem = "(define (problem x) (:domain d) (:init) (:goal (p)))"
    assert load_pddl_text(domain, problem, fairness="outcomes") == load_pddl_text(domain, problem)
    assert load_pddl_text(domain, problem, fairness="window") == load_pddl_text(domain, problem)


def test_outcome_fairness_marks_the_nondeterministic_actions_fair_and_adds_nothing():
    m = load_pddl_text(POUR, POUR_PROBLEM, fairness="outcomes")
    assert [(a.name, a.fair) for a in m.actions] == [("load", False), ("pour", True)]
    plain = load_pddl_text(POUR, POUR_PROBLEM)
    assert (m.variables, m.fairness, m.guarantees, m.init) == (plain.variables, plain.fairness,
                                                               plain.guarantees, plain.init)


def test_retry_until_success_is_strong_cyclic_but_not_strong():
    assert not realizable(COIN, COIN_PROBLEM)
    assert realizable(COIN, COIN_PROBLEM, fairness="outcomes")
    assert realizable(COIN, COIN_PROBLEM, fairness="window")


def test_a_retry_after_a_deterministic_step_is_exact_and_needs_a_window_in_the_old_encoding():
    assert not realizable(POUR, POUR_PROBLEM)
    assert realizable(POUR, POUR_PROBLEM, fairness="outcomes")
    assert not realizable(POUR, POUR_PROBLEM, fairness="window", fairness_window=0)
    assert realizable(POUR, POUR_PROBLEM, fairness="window", fairness_window=1)


def test_the_window_is_incomplete_when_the_retry_passes_another_nondeterministic_action():
    # strong-cyclic (fair outcomes of try and clean reach done): exact with fair outcomes; the
    # window encoding misses it, as `clean` overwrites the record between two tries
    assert realizable(TWO, TWO_PROBLEM, fairness="outcomes")
    assert not realizable(TWO, TWO_PROBLEM, fairness="window", fairness_window=4)


def test_a_dead_end_outcome_is_not_strong_cyclic():
    domain = """(define (domain d) (:predicates (broken) (g))
      (:action go :precondition (not (broken)) :effect (oneof (g) (broken))))"""
    problem = "(define (problem x) (:domain d) (:init) (:goal (g)))"
    assert not realizable(domain, problem, fairness="outcomes")


def test_the_window_option_needs_the_window_encoding():
    import pytest
    from adlne.errors import OptionError

    with pytest.raises(OptionError, match="fairness_window applies to fairness=window, not fairness=outcomes"):
        load_pddl_text(COIN, COIN_PROBLEM, fairness="outcomes", fairness_window="3")


def test_strong_problem_stays_realizable_with_fairness():
    domain = """(define (domain d) (:predicates (a) (b) (g))
      (:action go :precondition (not (g)) :effect (oneof (a) (b)))
      (:action fin :precondition (or (a) (b)) :effect (g)))"""
    problem = "(define (problem x) (:domain d) (:init) (:goal (g)))"
    assert realizable(domain, problem) and realizable(domain, problem, fairness="outcomes")
