"""An explicit-state fair GR(1) solver on a loaded model, for tests (small models only).

Independent of the translation and of the BDDs: it plays the game of the reference semantics
(``adlne.semantics.game``) position by position. A *position* is a model state ``s`` and the
system's joint choice ``c`` (one enabled action or idle per ``SYS`` tag). From ``(s, c)`` the
environment picks a successor ``s'`` (``successors``); the system loses there when a
``Guarantee`` is false on ``(s, s')``, else it picks the next choice ``c'`` enabled at ``s'``.
Goals and ``Fairness`` are read at ``s``. A fair action ``a`` of tag ``t`` in ``c`` splits the
successors into groups, one per outcome ``k`` (the successors of the model in which ``a`` has
outcome ``k`` only); strong fairness grants, from a position visited infinitely often, some
successor of every non-empty group infinitely often.

Winning region (Banerjee, Majumdar, Mallik, Schmuck and Soudjani 2022, with the GR(1) formula
of Bloem et al. 2012):
``nu Z. AND_j mu Y. (OR_i nu X. cpre((J_j & Z) | Y | (~A_i & X))) | (cpre(Z) & lpre((J_j & Z) | Y))``
where ``lpre(T)`` holds at a position with a non-empty group every successor of which lets the
system move into ``T``. Realizable when every initial state has a choice whose position wins.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from itertools import product
from typing import Callable

from adlne.expr import holds
from adlne.model import Model
from adlne.semantics import State, guarantee_violations, initial_states, joint_choices
from adlne.semantics.game import GameStepper
from adlne.semantics.state import check_state

Position = tuple[State, tuple[tuple[str, "str | None"], ...]]


@dataclass(frozen=True)
class FairResult:
    """Realizability and the model states from which the system wins with some first choice."""

    realizable: bool
    winning_states: frozenset[State]
    positions: int


def _all_states(model: Model) -> list[State]:
    names = [v.name for v in model.variables]
    return [check_state(model, dict(zip(names, vals)))
            for vals in product(*(v.domain for v in model.variables))]


class _Game:
    """Every position, its moves (per environment successor, the positions the system may pick) and groups."""

    def __init__(self, model: Model):
        self.model = model
        stepper = GameStepper(model)
        single = {(a.name, k): GameStepper(_only_outcome(model, a.name, k))
                  for a in model.fair_actions for k in range(len(a.outcomes))}
        self.choices = {s: [tuple(sorted(c.items())) for c in joint_choices(model, s)]
                        for s in _all_states(model)}
        self.positions = [(s, c) for s, cs in self.choices.items() for c in cs]
        self.moves: dict[Position, list[tuple[State, tuple[Position, ...]]]] = {}
        self.groups: dict[Position, list[frozenset[State]]] = {}
        for p in self.positions:
            s, c = p
            nexts = stepper.successors(s, dict(c))
            self.moves[p] = [(s2, self._answers(s, s2)) for s2 in nexts]
            groups = []
            for tag, name in c:
                act = model.action.get(name) if name else None
                if act is not None and act.fair:
                    for k in range(len(act.outcomes)):
                        g = single[(act.name, k)].successors(s, dict(c)) & nexts
                        if g:
                            groups.append(frozenset(g))
            self.groups[p] = groups

    def _answers(self, s: State, s2: State) -> tuple[Position, ...]:
        if guarantee_violations(self.model, s, s2):
            return ()
        return tuple((s2, c) for c in self.choices[s2])

    def cpre(self, target: Callable[[Position, Position], bool], among: list[Position]) -> set[Position]:
        """Positions of ``among`` where every environment move lets the system reach ``target``."""
        return {p for p in among if all(any(target(p, q) for q in answers) for _, answers in self.moves[p])}

    def lpre(self, target: Callable[[Position, Position], bool], among: set[Position]) -> set[Position]:
        """Positions of ``among`` with a fair group every successor of which lets the system reach ``target``."""
        out = set()
        for p in among:
            answers = dict(self.moves[p])
            if any(all(any(target(p, q) for q in answers[s2]) for s2 in g) for g in self.groups[p]):
                out.add(p)
        return out


def _only_outcome(model: Model, name: str, k: int) -> Model:
    """The model in which action ``name`` has only its outcome ``k``."""
    actions = tuple(replace(a, outcomes=(a.outcomes[k],)) if a.name == name else a for a in model.actions)
    return replace(model, actions=actions)


def solve_fair(model: Model) -> FairResult:
    """Solve the fair GR(1) game of a (small) model by enumerating its positions."""
    game = _Game(model)
    m = game.model
    every = game.positions
    goals = [g.formula for g in m.goals] or [None]
    assumptions = [a.formula for a in m.fairness] or [None]

    def at(f, p: Position) -> bool:
        return True if f is None else holds(f, p[0])

    z = set(every)
    while True:
        new_z = set(every)
        for goal in goals:
            y: set[Position] = set()
            while True:
                def live(p, q, y=y, z=z, goal=goal):
                    return (at(goal, p) and q in z) or q in y
                new_y = set(y)
                for a in assumptions:
                    x = set(every)
                    while True:
                        nx = game.cpre(lambda p, q: live(p, q) or (not at(a, p) and q in x), every)
                        if nx == x:
                            break
                        x = nx
                    new_y |= x
                new_y |= game.lpre(live, game.cpre(lambda p, q: q in z, every))
                if new_y == y:
                    break
                y = new_y
            new_z &= y
        if new_z == z:
            break
        z = new_z
    winning = frozenset(s for s, _ in z)
    realizable = all(s in winning for s in initial_states(m))
    return FairResult(realizable, winning, len(every))
