"""The judge of a controller: does a Mealy machine win an ADLnE model's game, by the reference semantics?

Independent of the BDD code: the machine is handed to ``planners verify``'s checker
(``planners.runtime.verify``), which explores the product of the machine with the game of
``adlne.semantics`` explicitly. The machine wins when, from every initial state, every move it
makes is enabled, it answers every next state the environment can produce, no move lets the
environment break a ``Guarantee``, and no reachable cycle that meets every ``Fairness`` avoids a
``Goal`` for ever.
"""

from __future__ import annotations

from typing import Any, Callable, Hashable, Mapping

from adlne.model import Model
from planners.runtime.verify import Actions, verify

Choice = dict[str, "str | None"]


class MachineExplorer:
    """A ``minimize.MealyMachine`` as the checker asks it: memory is the machine's state."""

    def __init__(self, machine: Any, to_choice: Callable[[Mapping[str, int]], Choice]):
        self.machine = machine
        self.to_choice = to_choice

    def start(self, state: Mapping[str, int]) -> tuple[Actions, Hashable] | None:
        return self.answer(self.machine.start, state)

    def answer(self, memory: Hashable, state: Mapping[str, int]) -> tuple[Actions, Hashable] | None:
        found = self.machine.step(memory, state)
        return None if found is None else (self.to_choice(found[0]), found[1])

    def expected(self, memory: Hashable) -> None:
        return None

    def describe(self, memory: Hashable) -> str:
        return f"memory state {memory}"


def machine_wins(model: Model, machine: Any, to_choice: Callable[[Mapping[str, int]], Choice],
                 limit: int = 200_000) -> str | None:
    """None when ``machine`` wins ``model``'s game; otherwise the first reason it does not."""
    report = verify(model, MachineExplorer(machine, to_choice), max_states=limit)
    if report.ok:
        return None
    if not report.complete:
        return f"more than {limit} product states"
    failure = report.failures[0]
    if failure.kind in ("initial", "unanswered"):
        return f"the machine has no move: {failure.message}"
    if failure.kind == "liveness":
        return f"a fair cycle avoids Goal {failure.goal + 1} for ever: {failure.message}"
    return failure.message
