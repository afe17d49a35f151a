"""A classical planner as a controller: follow the plan, replan when the world interrupts it (thesis 4.2.2).

The same API as a strategy (``reset``, ``step``, ``state``, ``enabled_actions``,
``allowed_inputs``), so a robot program can swap a GR(1) controller for GOAP. Each step checks
the input against the model's assumptions (after the action taken, the world must be one the
model allows), then executes the plan's next action when it is still enabled and breaks no
guarantee with the environment where it is now (the classical step); otherwise it plans again
from the current state, through the backend's ``replan`` when it is a
``planners.base.ReplanningBackend`` (GOAP reuses its grounding) or ``solve`` from that state. With
no plan the robot waits (idles) and says why in ``Step.note``. Once the first ``Goal`` holds it
idles. A classical plan has no guarantee: this controller can collide where a strategy never does
(``planners compare`` counts it).
"""

from __future__ import annotations

from typing import Any, Mapping

from adlne.limits import Deadline, LimitLike
from adlne.model import Model
from adlne.semantics import classical_successor, enabled, goal_holds, make_state, state_formula
from adlne.semantics.state import SemanticsError
from planners.base import Backend, ReplanningBackend, Result, Status, solve

from . import core
from .controller import StateController
from .errors import ControllerError


class ReplanningController(StateController):
    """A classical backend's plans, executed step by step and replanned on interrupts."""

    kind = "replanning"

    def __init__(self, backend: Backend, model: Model, options: Mapping[str, Any] | None = None,
                 recovery: str = "stop", step_timeout: float | None = None):
        if len(model.sys_tags) > 1:
            raise ControllerError(f"a classical plan is sequential; {model.file} has {len(model.sys_tags)} "
                                  f"SYS tags acting in parallel")
        self.backend = backend
        self.options = dict(options or {})
        self.step_timeout = step_timeout
        self.planning_calls = 0
        super().__init__(model, recovery)

    def reset(self) -> None:
        """Back to the start: no plan, no state."""
        self._plan: tuple[str, ...] = ()
        super().reset()

    def _memory(self) -> tuple[str, ...]:
        """The rest of the current plan."""
        return self._plan

    def step(self, inputs: Mapping[str, Any]) -> core.Step:
        """The next action of the plan, replanned when needed."""
        x, note = self._read(inputs, "replanned")
        if note:
            self._plan = ()
        state = make_state(self.model, x)
        action, why = self._next_action(state)
        actions = {t: (action if t == self.tags[0] else None) for t in self.tags}
        return self._take(state, actions, self._plan, "; ".join(p for p in (note, why) if p))

    def _next_action(self, state: Any) -> tuple[str | None, str]:
        """The action to take now (None: idle) and a note (a replanning, a wait)."""
        model = self.model
        if model.goals and goal_holds(model, state, 0):
            self._plan = ()
            return None, ""
        note = ""
        if self._plan and classical_check(model, state, self._plan[0]):
            note = f"interrupted: {self._plan[0]} cannot run here; replanned"
            self._plan = ()
        if not self._plan:
            plan, why = self._replan(state)
            if not plan:
                return None, f"waits: {why}"
            if not note:
                note = "planned"
            self._plan = plan
            if classical_check(model, state, plan[0]):
                self._plan = ()
                return None, f"waits: the new plan's first action {plan[0]} cannot run here"
        action, self._plan = self._plan[0], self._plan[1:]
        return base_action(action), note

    def _replan(self, state: Any) -> tuple[tuple[str, ...], str]:
        self.planning_calls += 1
        result = plan_from(self.backend, self.model, state, self.options, Deadline(self.step_timeout))
        if result.status is Status.PLAN and result.plan is not None:
            return tuple(result.plan), ""
        return (), f"{result.status.value}: {result.details.get('reason', 'no plan from here')}"


def plan_from(backend: Backend, model: Model, state: Mapping[str, int], options: Mapping[str, Any],
              deadline: LimitLike = None) -> Result:
    """A plan from ``state``: ``ReplanningBackend.replan`` when the backend has the role, else ``solve``
    on the model with ``state`` as its ``Init``."""
    if isinstance(backend, ReplanningBackend):
        return backend.replan(model, state, options, Deadline.of(deadline))
    return solve(backend, model.with_init(state_formula(model, state)), options, Deadline.of(deadline))


def base_action(name: str) -> str:
    """``a`` for a classical action name ``a`` or ``a#k`` (all-outcomes determinisation)."""
    return name.split("#", 1)[0]


def determinisation_of(name: str) -> str:
    """The determinisation a classical action name belongs to."""
    return "all-outcomes" if "#" in name else "first"


def classical_check(model: Model, state: Mapping[str, int], action: str) -> str:
    """Why a plan's next ``action`` cannot run now with the environment where it is ("": it can).

    The classical step of thesis 4.2.2: the action is enabled, and its effect breaks no guarantee
    while the environment stays put.
    """
    base = base_action(action)
    if base not in model.action:
        return f"{action} is not an action of the model"
    try:
        if not enabled(model, state, base):
            return f"{action} is not enabled"
        if classical_successor(model, state, action, determinisation_of(action)) is None:
            return f"{action} would break a guarantee where the environment is now"
    except SemanticsError as exc:
        return f"{action} cannot run here: {exc}"
    return ""
