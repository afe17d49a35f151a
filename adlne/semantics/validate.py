"""Plan and run validation: replay a plan or a game run and say exactly where and why it fails."""

from __future__ import annotations

import difflib
from dataclasses import dataclass
from typing import Mapping, Sequence

from ..expr import Cmp, Const, Formula, Not, Var, holds, to_text, walk
from ..model import Action, Constraint, Model
from .classical import DETERMINISATIONS, ClassicalStepper, classical_actions
from .game import Choice, guarantee_violations, resolve_choice, successors
from .state import SemanticsError, State, check_state, classical_initial_state, conjuncts


@dataclass(frozen=True)
class Validation:
    """The verdict on a plan or run.

    ``states`` are the states visited (the initial one first). On failure ``step`` is the index
    (from 0) of the failing step in the plan (``len(plan)`` when only the goal is missing),
    ``action`` its action name, and ``reason`` the message, which counts steps from 1.
    """

    ok: bool
    states: tuple[State, ...]
    step: int | None = None
    action: str | None = None
    reason: str = ""

    def __bool__(self) -> bool:
        return self.ok


# ---------------------------------------------------------------------------------------------
# explanations


def _values_text(formula: Formula, cur: Mapping[str, int], nxt: Mapping[str, int] | None) -> str:
    seen: dict[Var, None] = {}
    for v in walk(formula):
        if isinstance(v, Var):
            seen.setdefault(v, None)
    parts = []
    for v in seen:
        env = nxt if v.primed else cur
        if env is not None and v.name in env:
            parts.append(f"{v.name}{chr(39) if v.primed else ''} is {env[v.name]}")
    return ", ".join(parts)


def explain_false(formula: Formula, cur: Mapping[str, int], nxt: Mapping[str, int] | None = None) -> str:
    """Why a (conjunctive) formula is false: each false conjunct with the values that make it false."""
    parts = []
    for c in conjuncts(formula):
        if holds(c, cur, nxt):
            continue
        parts.append(_explain_conjunct(c, cur, nxt))
    return ", ".join(parts) if parts else "false"


def _explain_conjunct(c: Formula, cur: Mapping[str, int], nxt: Mapping[str, int] | None) -> str:
    def value(v: Var) -> int:
        env = nxt if v.primed else cur
        assert env is not None
        return env[v.name]

    def name(v: Var) -> str:
        return v.name + ("'" if v.primed else "")

    if isinstance(c, Var):
        return f"{name(c)} is {value(c)}"
    if isinstance(c, Not) and isinstance(c.arg, Var):
        return f"{name(c.arg)} is {value(c.arg)}"
    if isinstance(c, Cmp) and c.op == "=":
        for lhs, rhs in ((c.left, c.right), (c.right, c.left)):
            if isinstance(lhs, Var) and isinstance(rhs, Const):
                return f"{name(lhs)} is {value(lhs)}, not {rhs.value}"
    return f"{to_text(c)} is false ({_values_text(c, cur, nxt)})"


def explain_precondition(action: Action, state: Mapping[str, int]) -> str:
    """Why every precondition clause of ``action`` is false at ``state``."""
    if len(action.precondition) == 1:
        return explain_false(action.precondition[0].formula, state)
    return "; ".join(f"clause {i}: {explain_false(c.formula, state)}"
                     for i, c in enumerate(action.precondition, 1))


def explain_guarantee(g: Constraint, s: Mapping[str, int], s2: Mapping[str, int]) -> str:
    """A broken guarantee: its text, where it comes from, and the values it reads."""
    where = f"{g.origin} at {g.pos}" if g.pos.line else g.origin
    return f"{to_text(g.formula)} ({where}; {_values_text(g.formula, s, s2)})"


def _unknown(model: Model, name: str, determinisation: str) -> str:
    known = [ca.name for ca in classical_actions(model, determinisation)]
    close = difflib.get_close_matches(name, known, n=1)
    hint = f" (did you mean {close[0]}?)" if close else ""
    if "#" in name and determinisation == "first":
        hint = " (names a#k need determinisation='all-outcomes')"
    return f"unknown action{hint}"


# ---------------------------------------------------------------------------------------------
# plans


def validate_plan(model: Model, plan: Sequence[str], initial: Mapping[str, int] | None = None,
                  determinisation: str = "first", goal_index: int = 0) -> Validation:
    """Replay ``plan`` in the classical reading and check that it reaches ``Goal`` number ``goal_index``."""
    if determinisation not in DETERMINISATIONS:
        raise SemanticsError(f"determinisation must be one of {', '.join(DETERMINISATIONS)}")
    if not 0 <= goal_index < len(model.goals):
        raise SemanticsError(f"{model.file} has {len(model.goals)} Goal(s); no Goal {goal_index}")
    s = check_state(model, initial) if initial is not None else classical_initial_state(model)[0]
    stepper = ClassicalStepper(model, determinisation)
    by_name = stepper.by_name
    states = [s]

    def fail(i: int, name: str | None, why: str) -> Validation:
        return Validation(False, tuple(states), i, name, why)

    for i, name in enumerate(plan):
        head = f"step {i + 1}, {name}"
        ca = by_name.get(name)
        if ca is None:
            act = model.action.get(name.split("#")[0])
            if act is not None and not act.is_sys:
                return fail(i, name, f"{head}: an action of {act.tag}: plans list SYS actions only")
            return fail(i, name, f"{head}: {_unknown(model, name, determinisation)}")
        act = ca.action
        if not holds(act.pre, s):
            return fail(i, name, f"{head}: precondition false: {explain_precondition(act, s)}")
        if not holds(act.domain_guard, s):
            return fail(i, name, f"{head}: domain guard false: {explain_false(act.domain_guard, s)}")
        nexts = stepper.outcome_states(s, ca)
        if not nexts:
            loose = stepper.outcome_states(s, ca, keep_guarantees=False)
            if not loose:
                k = ca.outcome_index + 1
                return fail(i, name, f"{head}: outcome {k} ({to_text(ca.outcome.formula)}) "
                                     f"has no next state inside the domains")
            broken = guarantee_violations(model, s, loose[0])
            assert broken, "a next state keeping every guarantee would have been found"
            return fail(i, name, f"{head}: guarantee broken: {explain_guarantee(broken[0], s, loose[0])}")
        s = nexts[0]
        states.append(s)
    goal = model.goals[goal_index]
    if not holds(goal.formula, s):
        return fail(len(plan), None, f"after step {len(plan)}: goal not reached: {explain_false(goal.formula, s)}")
    return Validation(True, tuple(states))


# ---------------------------------------------------------------------------------------------
# game runs


def validate_game_run(model: Model, states: Sequence[Mapping[str, int]], choices: Sequence[Choice],
                      goal_index: int | None = 0, initial: bool = True) -> Validation:
    """Check a run of the game: ``states[0]`` allowed by ``Init`` (when ``initial``), and each
    ``choices[i]`` enabled at ``states[i]`` with ``states[i+1]`` a possible successor that keeps
    every ``Guarantee``; with ``goal_index``, the last state satisfies that ``Goal``.

    ``step`` in the verdict is the index of the failing choice; ``action`` names its actions.
    """
    if len(states) != len(choices) + 1:
        raise SemanticsError(f"a run of {len(choices)} choices has {len(choices) + 1} states, not {len(states)}")
    run = [check_state(model, s) for s in states]
    if initial and not holds(model.init, run[0]):
        return Validation(False, (run[0],), 0, None,
                          f"the first state is not allowed by Init: {explain_false(model.init, run[0])}")
    for i, choice in enumerate(choices):
        s, s2 = run[i], run[i + 1]
        label = ", ".join(f"{t}={n}" for t, n in choice.items() if n is not None) or "idle"
        head = f"step {i + 1} ({label})"
        try:
            resolve_choice(model, s, choice)
        except SemanticsError as exc:
            return Validation(False, tuple(run[: i + 1]), i, label, f"{head}: {exc}")
        if s2 not in successors(model, s, choice):
            return Validation(False, tuple(run[: i + 1]), i, label,
                              f"{head}: {s2!r} is not a possible next state")
        broken = guarantee_violations(model, s, s2)
        if broken:
            return Validation(False, tuple(run[: i + 2]), i, label,
                              f"{head}: guarantee broken: {explain_guarantee(broken[0], s, s2)}")
    if goal_index is not None:
        goal = model.goals[goal_index]
        if not holds(goal.formula, run[-1]):
            return Validation(False, tuple(run), len(choices), None,
                              f"after step {len(choices)}: goal not reached: {explain_false(goal.formula, run[-1])}")
    return Validation(True, tuple(run))
