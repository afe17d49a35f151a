"""A controller file as a strategy backend, so ``planners compare`` runs an exported controller in its simulation.

``ControllerBackend`` is a ``planners.base`` backend whose one option ``file`` names a controller
file (explicit or symbolic): ``solve`` checks that the file was made for the model and reports
``realizable`` (with the forced run as a plan when the environment leaves the run no choice);
``synthesize`` returns a ``ControllerStrategy``, the file's controller behind the
``planners.base.Strategy`` protocol (``start``/``step``, a pure function of state and memory) and
behind the ``controller().move(state)`` interface that the simulation uses. It is not registered
as a plugin (it plans nothing); ``planners compare FILE --controller controller.json`` adds it,
or ``--backends exported=planners.runtime.adapter:ControllerBackend --opt exported.file=F``.
"""

from __future__ import annotations

import time
from typing import Any, Hashable, Mapping

from adlne.errors import BackendError, PlannersError, UnsupportedError
from adlne.expr import holds
from adlne.limits import Deadline, LimitLike
from adlne.model import Model
from planners.base import Automaton, AutomatonState, Capabilities, Move, Option, Result, Status, parse_options

from .explicit import ExplicitController
from .symbolic import SymbolicController


def _load(path: str, model: Model) -> ExplicitController | SymbolicController:
    from . import load_controller

    if not path:
        raise BackendError("no controller file: give the option file=PATH")
    try:
        ctl = load_controller(path, model)
    except PlannersError as exc:
        raise BackendError(str(exc).splitlines()[0]) from None
    if not isinstance(ctl, (ExplicitController, SymbolicController)):
        raise UnsupportedError(f"{path}: a {ctl.kind} controller is not a strategy (it has no fixed answers)")
    return ctl


class ControllerStrategy:
    """A loaded controller as a ``planners.base.Strategy``; memory is the controller's own (state id, or goal and bits)."""

    realizable = True

    def __init__(self, ctl: ExplicitController | SymbolicController, model: Model):
        self.ctl = ctl
        self.model = model
        self.names = tuple(v.name for v in model.variables)

    def start(self, state: Mapping[str, int]) -> Hashable:
        """Nothing seen yet."""
        return None

    def step(self, state: Mapping[str, int], memory: Hashable) -> Move | None:
        """The controller's answer to ``state`` after ``memory``; None where it has none."""
        key = tuple(state[n] for n in self.names)
        ctl = self.ctl
        if isinstance(ctl, ExplicitController):
            node = ctl.entry(key) if memory is None else ctl.successor(int(memory), key)  # type: ignore[call-overload]
            if node is None:
                return None
            return Move(dict(ctl.answer(node).actions), node)
        strategy = ctl.strategy
        x = dict(zip(self.names, key))
        try:
            if memory is None:
                found = strategy.enter(x) if strategy.initial(x) else None
                if found is None:
                    return None
                outputs, goal, here = found[0], 0, found[1]
            else:
                goal, bits = memory  # type: ignore[misc]
                here0 = dict(zip(strategy.cur_bits, bits))
                ans = strategy.answer(goal, here0, x)
                if ans is None:
                    return None
                outputs, goal, here = ans
        except ValueError:
            return None
        return Move(strategy.actions_of(outputs), (goal, tuple(here[b] for b in strategy.cur_bits)))

    def winning_states(self, limit: int = 100_000) -> list[dict[str, int]]:
        """A symbolic controller knows its winning region; an explicit one only the states it reaches."""
        if isinstance(self.ctl, SymbolicController):
            return self.ctl.strategy.winning_states(limit)
        raise UnsupportedError("an explicit controller holds only the states its strategy reaches, "
                               "not the whole winning region")

    def as_automaton(self, limit: int = 100_000) -> Automaton:
        """The controller's machine."""
        ctl = self.ctl
        if isinstance(ctl, SymbolicController):
            return ctl.strategy.as_automaton(limit)
        n = len(ctl)
        if n > limit:
            raise PlannersError(f"the controller has more than {limit} states")
        states = []
        for i in range(n):
            step = ctl.answer(i)
            values = tuple(zip(ctl.variables, ctl._values[i]))
            states.append(AutomatonState(i, values, tuple(step.actions.items()), int(step.memory), ctl._next[i]))
        return Automaton(ctl.variables, ctl.tags, tuple(states), ctl._initial)

    def controller(self) -> "MovingController":
        """A fresh controller with ``move(state)`` (the interface ``comparisons`` simulates)."""
        return MovingController(self)


class MovingController:
    """``move(state) -> {tag: action}``, its memory in attributes that each call replaces (a copy is a snapshot)."""

    def __init__(self, strategy: ControllerStrategy):
        self.strategy = strategy
        self.memory: Hashable = None
        self.values: dict[str, Any] | None = None
        self.goal = 0

    def move(self, state: Mapping[str, int]) -> dict[str, str | None]:
        """The actions for ``state``; raises ``PlannersError`` where the controller has no answer."""
        mv = self.strategy.step(state, self.memory)
        if mv is None:
            raise PlannersError(f"the controller has no answer to {dict(state)}")
        self.memory = mv.memory
        self.values = {"__memory__": mv.memory, **{k: v for k, v in state.items()}}
        self.goal = mv.memory if isinstance(mv.memory, int) else mv.memory[0]  # type: ignore[index]
        return dict(mv.actions)


class ControllerBackend:
    """A controller file posing as a strategy backend (see the module docstring)."""

    name = "controller"
    description = "an exported controller file (planners synthesize -o FILE), run as a strategy"
    capabilities = Capabilities(environment=True, nondeterminism=True, integers=True, costs=False,
                                several_goals=True, parallel_sys_tags=True, fair_outcomes=True)
    options = {"file": Option("", str, "the controller file (explicit or symbolic)")}

    def _solve(self, model: Model, options: Mapping[str, Any], deadline: Deadline) -> Result:
        start = time.perf_counter()
        strategy = ControllerStrategy(_load(options["file"], model), model)
        plan = forced_run(strategy, model)
        details = {"controller": options["file"], "kind": strategy.ctl.kind}
        if plan is None:
            details["plan"] = "no plan: the environment has a choice, so the run is not forced"
        return Result(Status.REALIZABLE, self.name, plan=plan, length=None if plan is None else len(plan),
                      seconds=time.perf_counter() - start, details=details, file=model.file)

    def synthesize(self, model: Model, options: Mapping[str, Any] | None = None,
                   deadline: LimitLike = None) -> ControllerStrategy:
        """The controller of the file, as a strategy."""
        opts = parse_options(self, options or {})
        return ControllerStrategy(_load(opts["file"], model), model)


def forced_run(strategy: ControllerStrategy, model: Model, max_steps: int = 100_000) -> tuple[str, ...] | None:
    """The plan of the run from the one initial state while the environment has one move (else None)."""
    from adlne.semantics import initial_states, successors

    starts = initial_states(model, limit=2)
    if len(starts) != 1 or not model.goals:
        return None
    s, memory = starts[0], strategy.start(starts[0])
    plan: list[str] = []
    for _ in range(max_steps):
        if holds(model.goals[0].formula, s):
            return tuple(plan)
        mv = strategy.step(s, memory)
        if mv is None:
            return None
        names = [a for a in mv.actions.values() if a is not None]
        if names:
            plan.append(" || ".join(names))
        nxt = successors(model, s, dict(mv.actions))
        if len(nxt) != 1:
            return None
        s, memory = next(iter(nxt)), mv.memory
    return None
