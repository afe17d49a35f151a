"""Controllers that a simulation runs: a classical plan with interrupts and replanning (thesis
section 4.2.2), or a reactive strategy as it is.

A controller is a pure function of the state and its memory, so that runs can be replayed and
searched (``adversary``): ``start(state)`` gives the memory at the start, ``decide(state, memory)``
the joint choice for this step and the memory after it. A classical controller's memory is what
is left of its plan; its plans are cached by state, so a state it has planned from once costs
nothing the next time (unless the call ran out of time: that state is planned again).
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any, Callable, Hashable, Mapping, Protocol

from adlne.model import Model
from adlne.semantics import State
from planners.base import Backend, Status, Strategy
from planners.runtime.replanning import plan_from

from .world import Choice, World, cached, choice_of, idle_choice


@dataclass(frozen=True)
class Decision:
    """What a controller does in one step, and what it went through to decide."""

    choice: Choice
    memory: Hashable
    interrupted: bool = False
    reason: str = ""          # why the plan was interrupted, or why the controller waits
    replans: int = 0          # planning calls in this step (cached answers included)
    planning_seconds: float = 0.0
    stuck: bool = False       # no plan or no strategy move: the controller idles


class Controller(Protocol):
    """A deterministic controller over the states of one ``World``."""

    name: str
    kind: str  # "plan" (classical, replans) or "strategy" (reactive)
    planning_calls: int    # calls that reached the planner (0 for a strategy)
    failed_replans: int    # of those, calls that gave no plan (a timeout, unknown, no_plan)
    replan_timeouts: int   # of those, calls that ran out of time (never cached: asked again)

    def start(self, state: State) -> Hashable:
        """The memory at the start of a run from ``state``."""
        ...

    def decide(self, state: State, memory: Hashable) -> Decision:
        """The choice for this step from ``state`` with ``memory``."""
        ...


@dataclass(frozen=True)
class PlanAnswer:
    """A planner's answer from one state: a plan, or None and why not (``timed_out``: ask again)."""

    plan: tuple[str, ...] | None
    seconds: float
    reason: str = ""
    timed_out: bool = False


Planner = Callable[[State], PlanAnswer]


def backend_planner(backend: Backend, model: Model, options: Mapping[str, Any] | None = None,
                    timeout: float | None = None) -> Planner:
    """Plans from any state: ``ReplanningBackend.replan`` when the backend has the role, else
    ``solve`` from that state; each call has ``timeout`` seconds."""
    def plan(state: State) -> PlanAnswer:
        start = time.perf_counter()
        result = plan_from(backend, model, state, options or {}, timeout)
        seconds = time.perf_counter() - start
        if result.status is Status.PLAN and result.plan is not None:
            return PlanAnswer(tuple(result.plan), seconds)
        reason = str(result.details.get("reason", "")) or result.status.value
        return PlanAnswer(None, seconds, f"{result.status.value}: {reason}",
                          timed_out=result.status is Status.TIMEOUT)

    return plan


class ClassicalController:
    """A classical plan executed step by step, interrupted and replanned as in thesis 4.2.2.

    Before each step the next action is checked against the world as it is now: it must be
    enabled and must break no guarantee with the environment where it stands (the classical
    step). If not, that is an interrupt: the controller plans again from the current state and
    acts on the new plan's first action in the same step; with no usable plan it waits (idles)
    and tries again next step. A plan that ends before the goal is replanned too (not an
    interrupt).
    """

    kind = "plan"

    def __init__(self, name: str, world: World, planner: Planner):
        self.name = name
        self.world = world
        self.planner = planner
        self._plans: dict[State, PlanAnswer] = {}
        self.planning_calls = 0   # calls that reached the planner (cache misses)
        self.failed_replans = 0   # calls that gave no plan
        self.replan_timeouts = 0  # calls that ran out of time

    def plan_from(self, state: State) -> tuple[PlanAnswer, float]:
        """The (cached) plan from ``state`` and the seconds it cost now (0 when cached).

        An answer that ran out of time is not an answer about the state: it is counted, not
        cached, and the planner is asked again the next time the state is seen.
        """
        found = self._plans.get(state)
        if found is not None:
            return found, 0.0
        answer = self.planner(state)
        self.planning_calls += 1
        if answer.plan is None:
            self.failed_replans += 1
        if answer.timed_out:
            self.replan_timeouts += 1
        else:
            self._plans[state] = answer
        return answer, answer.seconds

    def start(self, state: State) -> Hashable:
        """Nothing planned yet: the first ``decide`` plans from the state it sees."""
        return None

    def decide(self, state: State, memory: Hashable) -> Decision:
        """Follow the plan; replan on an interrupt or when the plan is used up."""
        remaining: tuple[str, ...] | None = memory  # type: ignore[assignment]
        costs: list[float] = []   # the seconds of each planning request of this step (0: cached)
        if not remaining:
            remaining, why = self._ask(state, costs)
            if not remaining:
                return self._wait(f"waits: {why or 'the plan is empty but the goal does not hold'}", False, costs)
        check = self.world.check(state, remaining[0])
        if check.ok:
            return self._act(remaining, False, "", costs)
        remaining, why = self._ask(state, costs)
        if not remaining:
            return self._wait(f"{check.reason}; waits: {why or 'no plan'}", True, costs)
        second = self.world.check(state, remaining[0])
        if not second.ok:
            return self._wait(f"{check.reason}; waits: the new plan's first step {second.reason}", True, costs)
        return self._act(remaining, True, check.reason, costs)

    def _ask(self, state: State, costs: list[float]) -> tuple[tuple[str, ...] | None, str]:
        """The plan from ``state`` and why there is none; its cost joins ``costs``."""
        answer, seconds = self.plan_from(state)
        costs.append(seconds)
        return answer.plan, answer.reason

    def _act(self, plan: tuple[str, ...], interrupted: bool, reason: str, costs: list[float]) -> Decision:
        """Take the plan's first action; the rest is the memory."""
        return Decision(choice_of(self.world.model, plan[0]), tuple(plan[1:]), interrupted, reason,
                        len(costs), sum(costs, 0.0))

    def _wait(self, reason: str, interrupted: bool, costs: list[float]) -> Decision:
        """Idle for want of a usable plan (stuck), with no plan left."""
        return Decision(idle_choice(self.world.model), None, interrupted, reason, len(costs), sum(costs, 0.0), True)


class StrategyController:
    """A reactive strategy (``planners.base.Strategy``) run as it is: ``start``, then ``step``.

    A state the strategy has no move for (outside its winning region) makes the controller
    idle, reported as stuck.
    """

    kind = "strategy"
    planning_calls = failed_replans = replan_timeouts = 0

    def __init__(self, name: str, world: World, strategy: Strategy):
        self.name = name
        self.world = world
        self.strategy = strategy
        self._cache: dict[tuple[State, Hashable], Decision] = {}

    def start(self, state: State) -> Hashable:
        """The strategy's memory at the start of a run from ``state``."""
        return self.strategy.start(state)

    def decide(self, state: State, memory: Hashable) -> Decision:
        """The strategy's move (cached by state and memory: the step is a pure function)."""
        return cached(self._cache, (state, memory), lambda: self._decide(state, memory))

    def _decide(self, state: State, memory: Hashable) -> Decision:
        model = self.world.model
        move = self.strategy.step(state, memory)
        if move is None:
            return Decision(idle_choice(model), memory, False,
                            "the strategy has no move here (outside its winning region)", 0, 0.0, True)
        choice = tuple((t, move.actions.get(t)) for t in model.sys_tags)
        return Decision(choice, move.memory)


def strategy_controller(name: str, world: World, strategy: Strategy) -> StrategyController:
    """A controller over any ``planners.base.Strategy``."""
    return StrategyController(name, world, strategy)
