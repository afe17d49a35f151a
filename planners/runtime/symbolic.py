"""The symbolic controller: a strategy saved as BDDs (``gr1.symbolic_io``), stepped with the runtime's API.

For controllers too large for an explicit file. Each step is a few cofactors of the saved
relations (``SymbolicStrategy.answer``); the memory is the goal counter and the last state's bits.
An input that ``ENV_TRANS`` does not allow is an assumption violation, explained by the model's
``Rules``; under the ``reenter`` policy the controller re-enters the strategy at the input
(``entry_j`` of the goal it pursues) when that state is in the winning region, which a symbolic
controller knows in full.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Mapping

from adlne.errors import BackendError
from adlne.model import Model, Pos
from planners.backends.gr1.symbolic_io import SymbolicStrategy, load_symbolic, save_symbolic
from planners.base import Strategy

from . import core
from .controller import ModelRules
from .errors import AssumptionViolation, ControllerError, ControllerFileError
from .fileformat import check_against, header, load_problem_model, read_signature


def write_symbolic(path: str | Path, strategy: Strategy, model: Model, problem: Mapping[str, Any],
                   synthesis: Mapping[str, Any]) -> Path:
    """Write ``path`` (the controller file) and the BDD file beside it; return the BDD file's path."""
    from adlne.translate_gr1 import action_variable_names

    from .fileformat import write_text

    path = Path(path)
    bdd_path = path.with_name(path.name[: -len(path.suffix)] + ".bdd.json" if path.suffix else path.name + ".bdd.json")
    try:
        varmap = save_symbolic(strategy, bdd_path)  # type: ignore[arg-type]
    except BackendError as exc:
        raise ControllerFileError.at(Pos(str(bdd_path), 0, 0), str(exc)) from None
    import json

    doc = header("symbolic", model, problem, synthesis, action_variable_names(model))
    doc["memory"] = "goal counter and the last state's bits"
    doc["bdd"] = bdd_path.name
    doc["symbolic"] = varmap
    write_text(path, json.dumps(doc, indent=1) + "\n")
    return bdd_path


class SymbolicController(ModelRules):
    """``reset``, ``step``, ``state``, ``enabled_actions``, ``allowed_inputs`` over a ``SymbolicStrategy``."""

    kind = "symbolic"
    Error = ControllerError
    Violation = AssumptionViolation

    def __init__(self, strategy: SymbolicStrategy, model: Model | None = None, recovery: str = "stop",
                 model_loader: Any = None):
        core.check_recovery(recovery)
        self.strategy = strategy
        self.recovery = recovery
        self.variables = strategy.variables
        self.tags = strategy.tags
        self.outputs = tuple(v.name for v in strategy.outputs if v.tag is not None)
        self._model = model
        self._model_loader = model_loader
        self.reset()

    def reset(self) -> None:
        """Back to the start."""
        self._goal = 0
        self._here: dict[str, bool] | None = None
        self._values: dict[str, int] | None = None
        self._outputs: dict[str, int] | None = None
        self._count = 0

    def step(self, inputs: Mapping[str, Any]) -> core.Step:
        """The answer to the world's current values."""
        s = self.strategy
        x = dict(zip(self.variables, core.values_of(self.variables, inputs, self.Error)))
        note = ""
        try:
            if self._here is None:
                ok = s.initial(x)
                found = s.enter(x) if ok else None
                answer = None if found is None else (found[0], 0, found[1])
            else:
                answer = s.answer(self._goal, self._here, x)
                ok = answer is not None or s.allowed(self._here, x)
        except ValueError:
            ok, answer = False, None
        if not ok:
            answer, note = self._unexpected(x, inputs)
        elif answer is None:
            where = "an initial state outside the winning region" if self._here is None else \
                "a state the strategy has no move from"
            raise self.Error(f"{x} is {where}: the controller cannot answer")
        outputs, goal, here = answer
        self._goal, self._here, self._values, self._outputs = goal, here, dict(x), outputs
        self._count += 1
        named = {o: outputs[o] for o in self.outputs}
        return core.Step(s.actions_of(outputs), named, goal, note)

    def _unexpected(self, x: dict[str, Any], inputs: Mapping[str, Any]) -> tuple[Any, str]:
        rules = self.rules
        previous = self._values
        if rules is None:
            reasons = [f"ENV_TRANS does not allow {x} here (loaded without its model, the controller "
                       f"cannot say which assumption was broken)"]
        elif previous is None:
            reasons = rules.init_violations(x) or [f"{x} is not allowed by ENV_INIT"]
        else:
            reasons = rules.move_violations(previous, self.strategy.actions_of(self._outputs or {}), x) \
                or [f"ENV_TRANS does not allow {x} after {previous}"]
        if self.recovery == "stop":
            raise self.Violation(reasons, inputs, previous)
        try:
            found = self.strategy.enter(x, self._goal)
        except ValueError:
            found = None
        if found is None:
            raise self.Violation(reasons + [f"no recovery: {x} is outside the winning region"], inputs, previous)
        return (found[0], self._goal, found[1]), \
            "re-entered the strategy after an assumption violation: " + "; ".join(reasons)

    @property
    def state(self) -> core.ControllerState | None:
        """Where the controller is (None before the first step)."""
        if self._values is None:
            return None
        return core.ControllerState(dict(self._values), self.strategy.actions_of(self._outputs or {}),
                                    self._goal, self._count)

    def enabled_actions(self) -> dict[str, tuple[str, ...]]:
        """For each SYS tag, the actions whose precondition holds in the current state."""
        if self._values is None:
            raise self.Error("no current state: call step first")
        rules = self.rules
        if rules is None:
            raise self.Error("this controller was loaded without its model: it cannot evaluate preconditions")
        return rules.enabled(self._values)

    def allowed_inputs(self, limit: int = 10_000) -> list[dict[str, int]]:
        """The inputs ``ENV_TRANS`` allows next (``Init``'s winning states before the first step)."""
        if self._here is None:
            return [st for st in self.strategy.winning_states(max(limit, 1)) if self.strategy.initial(st)]
        return self.strategy.env_moves(self._here, limit)


def load_symbolic_controller(doc: Mapping[str, Any], path: str, text: str, model: Model | None = None,
                             recovery: str = "stop") -> SymbolicController:
    """A symbolic controller from its parsed file and the BDD file it names."""
    sig = read_signature(doc, path, text)
    bdd_name = doc.get("bdd")
    varmap = doc.get("symbolic")
    if not isinstance(bdd_name, str) or not isinstance(varmap, dict):
        raise ControllerFileError.at(Pos(path, 1, 1), "a symbolic controller names its 'bdd' file and its "
                                     "'symbolic' variable map", "'bdd': FILE, 'symbolic': {...}")
    bdd_path = Path(path).parent / bdd_name
    try:
        strategy = load_symbolic(bdd_path, varmap)
    except BackendError as exc:
        raise ControllerFileError.at(Pos(str(bdd_path), 0, 0), str(exc)) from None
    if model is not None:
        check_against(model, sig, path)
        return SymbolicController(strategy, model, recovery)
    return SymbolicController(strategy, None, recovery, lambda: load_problem_model(doc, path))
