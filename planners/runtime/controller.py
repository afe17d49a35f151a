"""What the runtime's controllers share: the model they were made for, its rules, and stepping on its states.

``ModelRules`` gives a controller its model (loaded from the controller file's embedded problem
when it is first needed) and the model's assumptions compiled to ``core.Rules`` on first use, for
the explicit and symbolic controllers. ``StateController`` is the base of the controllers whose
memory is what they did last (a FOND policy, a classical plan replanned on interrupts): each input
is judged by the rules (``Init``, then ``ENV_TRANS`` after the actions taken), and ``state``,
``enabled_actions`` and ``allowed_inputs`` follow from the last values and actions by the
reference semantics.
"""

from __future__ import annotations

from typing import Any, Callable, Hashable, Mapping

from adlne.model import Model
from adlne.translate_gr1 import action_variable_names

from . import core
from .errors import AssumptionViolation, ControllerError


class ModelRules:
    """The model a controller was made for (loaded on first use by ``_model_loader``) and its ``core.Rules``."""

    _model: Model | None = None
    _model_loader: Callable[[], Model] | None = None
    _rules: core.Rules | None = None

    @property
    def model(self) -> Model | None:
        """The model the controller was made for (loaded from the file on first use)."""
        if self._model is None and self._model_loader is not None:
            self._model = self._model_loader()
            self._model_loader = None
        return self._model

    @property
    def rules(self) -> core.Rules | None:
        """The model's assumptions, compiled on first use (None without a model)."""
        if self._rules is None and self.model is not None:
            from .rules import rules_for

            self._rules = rules_for(self.model)
        return self._rules


class StateController(ModelRules):
    """A controller that steps on the model's states and remembers its last values and actions."""

    Error = ControllerError
    Violation = AssumptionViolation

    def __init__(self, model: Model, recovery: str = "stop"):
        core.check_recovery(recovery)
        self._model = model
        self.recovery = recovery
        self.variables = tuple(v.name for v in model.variables)
        self.tags = model.sys_tags
        self._output = action_variable_names(model)
        self._number = {a.name: a.number for a in model.actions if a.is_sys}
        self.reset()

    def reset(self) -> None:
        """Back to the start: no state seen."""
        self._values: dict[str, int] | None = None
        self._actions: dict[str, str | None] = {t: None for t in self.tags}
        self._count = 0

    def _read(self, inputs: Mapping[str, Any], recovery: str) -> tuple[dict[str, Any], str]:
        """The world's values judged by the rules, and the note of a violation (``recovery``: what was done).

        Under ``stop`` an input that breaks the assumptions raises ``AssumptionViolation``.
        """
        x = dict(zip(self.variables, core.values_of(self.variables, inputs, self.Error)))
        previous = self._values
        rules = self.rules
        assert rules is not None, "a state controller has its model"
        reasons = rules.init_violations(x) if previous is None else rules.move_violations(previous, self._actions, x)
        if not reasons:
            return x, ""
        if self.recovery == "stop":
            raise self.Violation(reasons, inputs, previous)
        return x, f"{recovery} after an assumption violation: " + "; ".join(reasons)

    def _take(self, values: Mapping[str, int], actions: Mapping[str, str | None], memory: Hashable,
              note: str) -> core.Step:
        """Remember this step's values and actions; the ``Step`` that answers them."""
        self._values, self._actions = dict(values), dict(actions)
        self._count += 1
        outputs = {self._output[t]: (self._number[a] if a else 0) for t, a in self._actions.items()}
        return core.Step(self._actions, outputs, memory, note)

    def _memory(self) -> Hashable:
        """What the controller carries from step to step (``ControllerState.memory``)."""
        return None

    @property
    def state(self) -> core.ControllerState | None:
        """Where the controller is (None before the first step)."""
        if self._values is None:
            return None
        return core.ControllerState(dict(self._values), dict(self._actions), self._memory(), self._count)

    def enabled_actions(self) -> dict[str, tuple[str, ...]]:
        """For each SYS tag, the actions whose precondition holds in the current state."""
        if self._values is None:
            raise self.Error("no current state: call step first")
        return self.rules.enabled(self._values)  # type: ignore[union-attr]

    def allowed_inputs(self, limit: int = 10_000) -> list[dict[str, int]]:
        """The states the environment may produce next (by the reference semantics)."""
        from adlne.semantics import initial_states, successors

        if self._values is None:
            return [dict(s) for s in initial_states(self.model, limit)]
        nxt = successors(self.model, self._values, self._actions)
        return [dict(s) for s in sorted(nxt, key=lambda s: s.key(self.model))][:limit]
