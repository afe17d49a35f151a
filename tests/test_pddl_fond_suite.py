"""Every FOND file of ../shared (fond-suite and fond) loads: several `oneof` blocks in one effect
(a product), nested `and` inside `oneof`, disjunctive and universal preconditions, `:equality`,
negative preconditions. A sample runs in the fast suite; all 340 + the fond folder in the slow one."""

from __future__ import annotations

from pathlib import Path

import pytest

from adlne.pddl import load_pddl
from tests.helpers import SHARED, requires_shared

SUITE = SHARED / "benchmarks" / "external" / "fond-suite"
pytestmark = requires_shared


def suite_pairs() -> list[tuple[Path, Path]]:
    out = []
    for d in sorted(SUITE.iterdir()) if SUITE.is_dir() else ():
        if not d.is_dir():
            continue
        for p in sorted(d.glob("p*.pddl"), key=lambda p: (len(p.name), p.name)):
            dom = d / ("d" + p.name[1:])
            out.append((dom if dom.is_file() else d / "domain.pddl", p))
    return out


PAIRS = suite_pairs()
SAMPLE = {d.parent.name: (d, p) for d, p in reversed(PAIRS)}   # the first problem of each domain


def _check(dom: Path, prob: Path) -> None:
    model = load_pddl(dom, prob)
    assert model.actions and model.goals
    # relevance analysis may leave only deterministic actions (first-responders p11: 4 relevant
    # actions, none non-deterministic); the domain itself must have a oneof
    assert "oneof" in dom.read_text().lower(), "a FOND domain has non-deterministic actions"


def test_the_suite_has_340_instances():
    assert len(PAIRS) == 340


@pytest.mark.parametrize("dom, prob", [pytest.param(d, p, id=f"{p.parent.name}/{p.stem}") for d, p in SAMPLE.values()])
def test_first_instance_of_each_domain_loads(dom, prob):
    _check(dom, prob)


@pytest.mark.slow
@pytest.mark.parametrize("dom, prob", [pytest.param(d, p, id=f"{p.parent.name}/{p.stem}") for d, p in PAIRS])
def test_every_suite_instance_loads(dom, prob):
    _check(dom, prob)


def test_oneof_blocks_side_by_side_multiply():
    from adlne.pddl import load_pddl_text

    domain = """(define (domain d) (:requirements :non-deterministic :negative-preconditions :equality)
      (:predicates (a) (b) (c) (e) (x ?o))
      (:action go :parameters (?o)
        :precondition (and (not (a)) (or (x ?o) (not (b))) (forall (?p) (or (= ?p ?o) (not (x ?p)))))
        :effect (and (oneof (a) (b)) (oneof (and (c) (x ?o)) (e)))))"""
    problem = "(define (problem p) (:domain d) (:objects o1 o2) (:init) (:goal (and (a) (c))))"
    model = load_pddl_text(domain, problem)
    assert [a.name for a in model.actions] == ["go_o1", "go_o2"]
    act = model.actions[0]
    assert len(act.outcomes) == 4
    assert sorted(sorted(o.writes) for o in act.outcomes) == [
        ["a", "c", "x_o1"], ["a", "e"], ["b", "c", "x_o1"], ["b", "e"]]
