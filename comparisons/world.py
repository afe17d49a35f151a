"""The simulated world: the reference semantics (``adlne.semantics``) of one model, with caches.

Every step of a simulation asks the same questions many times (the environment's possible
moves from a state under a choice, the guarantees a transition breaks, the classical step of
an action with the environment frozen); the answers are pure functions of the model, so they
are computed once by the reference semantics and remembered here. Successors are kept in the
order of the model's declaration (``State.key``), so a seeded run is reproducible.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Hashable, TypeVar

from adlne.model import Agent, Constraint, Model
from adlne.semantics import State, goal_holds, guarantee_violations, initial_states, successors
from adlne.semantics.validate import explain_guarantee
from planners.runtime.replanning import base_action, classical_check

Choice = tuple[tuple[str, "str | None"], ...]
K = TypeVar("K", bound=Hashable)
V = TypeVar("V")


def idle_choice(model: Model) -> Choice:
    """Every ``SYS`` tag idle."""
    return tuple((t, None) for t in model.sys_tags)


def choice_of(model: Model, action: str | None) -> Choice:
    """The joint choice in which the tag of ``action`` performs it and the other tags idle."""
    if action is None:
        return idle_choice(model)
    base = model.action[base_action(action)]
    return tuple((t, base.name if t == base.tag else None) for t in model.sys_tags)


def cached(cache: dict[K, V], key: K, compute: Callable[[], V]) -> V:
    """``cache[key]``, computed by ``compute()`` the first time it is asked for."""
    found = cache.get(key)
    if found is None:
        found = cache[key] = compute()
    return found


@dataclass(frozen=True)
class Check:
    """Whether a classical plan's next action may be executed now, and why not."""

    ok: bool
    reason: str = ""


class World:
    """The reference semantics of one model, asked through caches (one ``World`` per process)."""

    def __init__(self, model: Model):
        self.model = model
        self._succ: dict[tuple[State, Choice], tuple[State, ...]] = {}
        self._viol: dict[tuple[State, State], tuple[Constraint, ...]] = {}
        self._check: dict[tuple[State, str], Check] = {}
        self._goal: dict[State, int] = {}
        self._initial: tuple[State, ...] | None = None
        sys_written = frozenset().union(*(model.tag_writes.get(t, frozenset()) for t in model.sys_tags))
        self.sys_vars = tuple(v.name for v in model.variables if v.name in sys_written)
        self.all_goals = (1 << len(model.goals)) - 1

    # --- states ---------------------------------------------------------------------------
    def initial_states(self, limit: int | None = 100_000) -> tuple[State, ...]:
        """Every state ``Init`` allows, smallest first (at most ``limit``)."""
        if self._initial is None:
            self._initial = tuple(initial_states(self.model, limit=limit))
        return self._initial

    def order(self, states: frozenset[State] | set[State]) -> tuple[State, ...]:
        """States in declaration order (reproducible)."""
        return tuple(sorted(states, key=lambda s: s.key(self.model)))

    # --- the game -------------------------------------------------------------------------
    def moves(self, state: State, choice: Choice) -> tuple[State, ...]:
        """The environment's possible next states under the system's ``choice``."""
        return cached(self._succ, (state, choice), lambda: self.order(successors(self.model, state, dict(choice))))

    def violations(self, s: State, s2: State) -> tuple[Constraint, ...]:
        """The guarantees the transition ``(s, s2)`` breaks."""
        return cached(self._viol, (s, s2), lambda: tuple(guarantee_violations(self.model, s, s2)))

    def explain(self, g: Constraint, s: State, s2: State) -> str:
        """A broken guarantee in words."""
        return explain_guarantee(g, s, s2)

    def goals_met(self, state: State) -> int:
        """A bit mask of the ``Goal``s that hold at ``state``."""
        return cached(self._goal, state, lambda: sum(1 << i for i in range(len(self.model.goals))
                                                     if goal_holds(self.model, state, i)))

    # --- the classical reading, with the environment frozen where it is ---------------------
    def check(self, state: State, action: str) -> Check:
        """May a plan's ``action`` run now: enabled, and no guarantee broken if the environment stays put."""
        def compute() -> Check:
            why = classical_check(self.model, state, action)
            return Check(not why, why)

        return cached(self._check, (state, action), compute)

    def spatial_vars(self, agents: tuple[Agent, ...]) -> tuple[str, ...]:
        """The position variables of the system's agents, else every variable a ``SYS`` tag writes."""
        written = set(self.sys_vars)
        pos = tuple(n for a in agents for n in (a.x, a.y) if a.x in written or a.y in written)
        return pos or self.sys_vars

