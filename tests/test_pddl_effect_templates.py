"""Grounding effects from per-schema templates (``instantiate._templated_outcomes``) against
grounding each binding's effect from scratch (``_outcomes``): the same ground problem, action by
action and outcome by outcome in the same order, on every domain of the shared FOND suites and
the IPC sets, and on a hand-written effect whose outcomes meet under a binding."""

from __future__ import annotations

from pathlib import Path

import pytest

from adlne.pddl import instantiate as inst
from adlne.pddl.parse import parse_domain, parse_problem
from adlne.pddl.resolve import resolve
from tests.helpers import SHARED, requires_shared

EXTERNAL = SHARED / "benchmarks" / "external"


def _ground(domain: str, problem: str, templated: bool, monkeypatch) -> inst.GroundProblem:
    if not templated:
        monkeypatch.setattr(inst, "_templated_outcomes", lambda act, env, ctx: inst._outcomes(act.effect, env, ctx))
    t = resolve(parse_domain(domain, "d.pddl"), parse_problem(problem, "p.pddl"))
    out = inst.instantiate(t)
    monkeypatch.undo()
    return out


def _same(domain: str, problem: str, monkeypatch) -> None:
    a = _ground(domain, problem, True, monkeypatch)
    b = _ground(domain, problem, False, monkeypatch)
    assert [(g.schema, g.args, g.outcomes) for g in a.actions] == [(g.schema, g.args, g.outcomes) for g in b.actions]
    assert a == b


def _first_problems() -> list[tuple[Path, Path]]:
    pairs = []
    for top in ("fond-suite", "fond", "ipc-costs", "strips"):
        base = EXTERNAL / top
        if not base.is_dir():
            continue
        for dom in sorted(d for d in base.iterdir() if d.is_dir()):
            for domain in sorted(dom.rglob("domain*.pddl"))[:1]:
                probs = sorted(p for p in domain.parent.glob("*.pddl") if "domain" not in p.name)
                if probs:
                    pairs.append((domain, min(probs, key=lambda p: p.stat().st_size)))
    return pairs


@requires_shared
@pytest.mark.parametrize("domain,problem", _first_problems() or [pytest.param(None, None, marks=pytest.mark.skip(
    reason="no PDDL domains under the shared benchmarks"))], ids=lambda p: p and f"{p.parent.name}/{p.name}")
def test_templates_ground_as_the_recursive_grounding(domain, problem, monkeypatch):
    _same(domain.read_text(), problem.read_text(), monkeypatch)


def test_outcomes_that_meet_under_a_binding_are_one_and_keep_their_order(monkeypatch):
    domain = """(define (domain d) (:requirements :non-deterministic)
      (:predicates (p ?x) (q ?x) (r))
      (:action a :parameters (?x ?y) :precondition (r)
        :effect (and (not (r)) (oneof (p ?x) (p ?y) (and (q ?x) (not (q ?y))) (q ?y)))))"""
    problem = "(define (problem p) (:domain d) (:objects o1 o2) (:init (r)) (:goal (p o1)))"
    _same(domain, problem, monkeypatch)
    g = _ground(domain, problem, True, monkeypatch)
    same = [a for a in g.actions if a.args == ("o1", "o1")]
    assert len(same) == 1 and len(same[0].outcomes) == 2       # (p o1) twice; (q o1) added and deleted is (q o1) added
