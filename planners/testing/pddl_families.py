"""Generated PDDL tasks that scale, for the classical benchmarks: gripper with any number of balls."""

from __future__ import annotations

from pathlib import Path

GRIPPER_DOMAIN = """(define (domain gripper-strips)
  (:predicates (room ?r) (ball ?b) (gripper ?g) (at-robby ?r) (at ?b ?r) (free ?g) (carry ?o ?g))
  (:action move :parameters (?from ?to)
    :precondition (and (room ?from) (room ?to) (at-robby ?from))
    :effect (and (at-robby ?to) (not (at-robby ?from))))
  (:action pick :parameters (?obj ?room ?gripper)
    :precondition (and (ball ?obj) (room ?room) (gripper ?gripper) (at ?obj ?room)
                       (at-robby ?room) (free ?gripper))
    :effect (and (carry ?obj ?gripper) (not (at ?obj ?room)) (not (free ?gripper))))
  (:action drop :parameters (?obj ?room ?gripper)
    :precondition (and (ball ?obj) (room ?room) (gripper ?gripper) (carry ?obj ?gripper)
                       (at-robby ?room))
    :effect (and (at ?obj ?room) (free ?gripper) (not (carry ?obj ?gripper)))))
"""
"""The IPC-1998 gripper domain (STRIPS): a robot with two grippers carries balls between rooms."""


def gripper_problem(balls: int) -> str:
    """The gripper problem with ``balls`` balls in room a, all wanted in room b."""
    names = " ".join(f"ball{i}" for i in range(1, balls + 1))
    init = " ".join(f"(ball ball{i}) (at ball{i} rooma)" for i in range(1, balls + 1))
    goal = " ".join(f"(at ball{i} roomb)" for i in range(1, balls + 1))
    return (f"(define (problem gripper-{balls}) (:domain gripper-strips)\n"
            f"  (:objects rooma roomb {names} left right)\n"
            f"  (:init (room rooma) (room roomb) (gripper left) (gripper right) (at-robby rooma)\n"
            f"         (free left) (free right) {init})\n"
            f"  (:goal (and {goal})))\n")


def gripper_optimum(balls: int) -> int:
    """Two balls a round trip (pick, pick, move, drop, drop, move back), none back at the end."""
    pairs, odd = divmod(balls, 2)
    return 6 * pairs + 4 * odd - 1


def write_gripper(directory: Path, balls: int) -> tuple[Path, Path]:
    """Write ``gripper-domain.pddl`` and ``gripperB.pddl`` into ``directory``; their paths."""
    domain, problem = directory / "gripper-domain.pddl", directory / f"gripper{balls}.pddl"
    domain.write_text(GRIPPER_DOMAIN, encoding="utf-8")
    problem.write_text(gripper_problem(balls), encoding="utf-8")
    return domain, problem
