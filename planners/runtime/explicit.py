"""The explicit controller: built from any ``planners.base.Strategy``, written to and read from a file.

``table_of(strategy, model)`` takes the strategy's explicit Mealy machine
(``Strategy.as_automaton``: every state reachable under it, Slugs' ``--explicitStrategy``) and
chooses, for each initial state of the world, the start the strategy itself takes
(``Strategy.start`` and ``Strategy.step``: for ``gr1`` the lowest attractor rank, then the lowest
action number), where the automaton lists every winning initial choice as Slugs does. It keeps
the states reachable from those starts, numbered breadth first, so that the file holds exactly
the machine a robot runs and ``planners verify`` checks.
"""

from __future__ import annotations

from collections import deque
from pathlib import Path
from typing import Any, Mapping

from adlne.errors import PlannersError, TooLargeError
from adlne.model import Model
from adlne.semantics import initial_states
from adlne.translate_gr1 import action_variable_names
from planners.base import Automaton, Strategy

from . import core
from .controller import ModelRules
from .errors import AssumptionViolation, ControllerError
from .fileformat import check_against, explicit_table, header, load_problem_model, read_signature

DEFAULT_MAX_STATES = 100_000


def table_of(strategy: Strategy, model: Model, max_states: int = DEFAULT_MAX_STATES) -> dict[str, Any]:
    """The ``core.Machine`` table of a strategy (see the module docstring)."""
    try:
        aut = strategy.as_automaton(max_states)
    except PlannersError as exc:  # gr1 says "more than N states"; the protocol names no error type
        if "more than" in str(exc) or "exceed" in str(exc):
            raise TooLargeError(f"the explicit controller has more than {max_states} states "
                                f"(raise --max-states, or save it symbolically: --to symbolic)") from None
        raise
    names = tuple(v.name for v in model.variables)
    if aut.variables != names or aut.tags != model.sys_tags:
        raise ControllerError(f"the strategy's automaton speaks of {aut.variables} and {aut.tags}, "
                              f"not of the model's variables and SYS tags")
    entries = _entries(strategy, model, aut)
    order = _reachable(aut, entries)
    renumber = {old: new for new, old in enumerate(order)}
    number = {t: {a.name: a.number for a in model.actions_of(t)} for t in model.sys_tags}
    values, choice, memory, succ = [], [], [], []
    for old in order:
        st = aut.states[old]
        values.append(tuple(v for _n, v in st.values))
        choice.append(tuple(0 if a is None else number[t][a] for t, a in st.actions))
        memory.append(int(st.memory))
        succ.append(tuple(renumber[s] for s in st.successors))
    outputs = action_variable_names(model)
    return {"variables": names, "tags": model.sys_tags, "outputs": tuple(outputs[t] for t in model.sys_tags),
            "actions": {t: (None,) + tuple(a.name for a in model.actions_of(t)) for t in model.sys_tags},
            "values": tuple(values), "choice": tuple(choice), "memory": tuple(memory), "next": tuple(succ),
            "initial": tuple(renumber[e] for e in entries)}


def _entries(strategy: Strategy, model: Model, aut: Automaton) -> list[int]:
    """For each initial state of the automaton's values, the automaton state the strategy starts in."""
    by_start: dict[tuple, list[int]] = {}
    for i in aut.initial:
        by_start.setdefault(tuple(v for _n, v in aut.states[i].values), []).append(i)
    out = []
    for key, candidates in by_start.items():
        state = dict(zip((v.name for v in model.variables), key))
        move = strategy.step(state, strategy.start(state))
        if move is None:
            continue
        want = tuple((t, move.actions.get(t)) for t in model.sys_tags)
        found = [i for i in candidates if aut.states[i].actions == want]
        if not found:
            raise ControllerError(f"the strategy starts {state} with {dict(want)}, which its automaton "
                                  f"does not list among the initial states")
        out.append(found[0])
    return out


def _reachable(aut: Automaton, entries: list[int]) -> list[int]:
    seen = set(entries)
    order = list(entries)
    queue = deque(entries)
    while queue:
        for s in aut.states[queue.popleft()].successors:
            if s not in seen:
                seen.add(s)
                order.append(s)
                queue.append(s)
    return order


def explicit_header(model: Model, problem: Mapping[str, Any], synthesis: Mapping[str, Any]) -> dict[str, Any]:
    """The header of an explicit controller file for ``model``."""
    return header("explicit", model, problem, synthesis, action_variable_names(model))


class ExplicitController(ModelRules, core.Machine):
    """``core.Machine`` with the project's errors and the model loaded when it is first needed."""

    Error = ControllerError
    Violation = AssumptionViolation

    def __init__(self, table: Mapping[str, Any], model: Model | None = None, recovery: str = "stop",
                 model_loader: Any = None):
        super().__init__(table, None, recovery)
        self._model = model
        self._model_loader = model_loader


def load_explicit(doc: Mapping[str, Any], path: str, text: str, model: Model | None = None,
                  recovery: str = "stop") -> ExplicitController:
    """An explicit controller from its parsed file; checked against ``model`` when one is given."""
    table = explicit_table(doc, path, text)
    if model is not None:
        check_against(model, read_signature(doc, path, text), path)
        return ExplicitController(table, model, recovery)
    return ExplicitController(table, None, recovery, lambda: load_problem_model(doc, path))


def from_strategy(strategy: Strategy, model: Model, recovery: str = "stop",
                  max_states: int = DEFAULT_MAX_STATES) -> ExplicitController:
    """An explicit controller straight from a strategy, in this process."""
    return ExplicitController(table_of(strategy, model, max_states), model, recovery)


def initial_coverage(model: Model, table: Mapping[str, Any]) -> list[dict[str, int]]:
    """The initial states of the world that the table does not start from (empty: all covered)."""
    starts = {table["values"][i] for i in table["initial"]}
    names = table["variables"]
    return [dict(s) for s in initial_states(model) if tuple(s[n] for n in names) not in starts]


def write_explicit(path: str | Path, table: Mapping[str, Any], head: Mapping[str, Any]) -> None:
    """Write an explicit controller file."""
    from .fileformat import explicit_text, write_text

    write_text(path, explicit_text(head, table))
