"""Action elimination (Nakhost & Müller, ICAPS 2010): drop the actions a plan does not need.

A satisficing plan from the ∃-step encoding often carries actions that undo each other or
achieve nothing the goal uses. Greedy action elimination tries each action in turn: remove it,
replay the rest on the grounded task skipping every action that is no longer applicable, and keep
the shorter plan if it still reaches the goal. The result is a subsequence of the plan that is
itself a plan; no claim of optimality is made.
"""

from __future__ import annotations

from adlne.grounding.state import applicable, apply, goal_reached
from adlne.grounding.task import GroundTask
from adlne.limits import Deadline


def _without(task: GroundTask, plan: list[int], drop: int) -> list[int] | None:
    """The plan without step ``drop`` and the steps that then no longer apply, if it reaches the goal."""
    state = task.initial
    kept: list[int] = []
    for k, j in enumerate(plan):
        op = task.operators[j]
        if k == drop or not applicable(op, state):
            continue
        state = apply(op, state)
        kept.append(j)
    return kept if goal_reached(task, state) else None


def eliminate_actions(task: GroundTask, plan: list[int], deadline: Deadline | None = None) -> list[int]:
    """A subsequence of ``plan`` (operator indices, a valid plan of ``task``) that is still a plan
    and from which no single action (with the actions depending on it) can be dropped."""
    k = 0
    while k < len(plan):
        if deadline is not None:
            deadline.check("action elimination")
        shorter = _without(task, plan, k)
        if shorter is not None:
            plan = shorter
        else:
            k += 1
    return plan
