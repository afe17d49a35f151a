"""The two-player game of a model, step by step (docs/architecture.md, reading 4).

From a state ``s`` and the system's joint choice (one action or idle per ``SYS`` tag), the
possible next states are every ``s'`` (all values in their domains) where each chosen ``SYS``
action has ``PRE*`` true at ``s`` and one of its outcomes holds with the tag's frame, each idle
tag keeps what it writes, each ``ENV`` tag performs one action whose ``PRE`` holds at ``s`` with
one of its outcomes and its frame, inertial ``var``s keep their values, inputs are free unless
an outcome or an ``Assume`` restricts them, and every ``Assume`` holds on ``(s, s')``. The
system must then keep every ``Guarantee`` on ``(s, s')``.

Fair outcomes (docs/fair.md): for a chosen ``SYS`` action marked ``fair``, ``fair_groups`` splits
the successors by its outcome; strong fairness grants, from a state and choice repeated for
ever, some successor of each group infinitely often. Everything else stays adversarial.
"""

from __future__ import annotations

from collections import deque
from itertools import product
from typing import Iterator, Mapping

from ..expr import holds
from ..model import Action, Constraint, Model, Outcome, VarKind, is_sys_tag
from .state import NextProblem, SemanticsError, State, check_state, initial_states, prepare

Choice = Mapping[str, "str | int | None"]


def enabled(model: Model, state: Mapping[str, int], action: Action | str) -> bool:
    """``PRE*`` at ``state`` for a ``SYS`` action, ``PRE`` for an ``ENV`` action."""
    act = _action(model, action)
    return holds(act.pre_star if act.is_sys else act.pre, state)


def enabled_actions(model: Model, state: Mapping[str, int], tag: str) -> tuple[Action, ...]:
    """The actions of ``tag`` enabled at ``state``, by number."""
    if tag not in model.tags:
        raise SemanticsError(f"{model.file}: no action has tag {tag}")
    return tuple(a for a in model.actions_of(tag) if enabled(model, state, a))


def _action(model: Model, action: Action | str) -> Action:
    if isinstance(action, Action):
        return action
    try:
        return model.action[action]
    except KeyError:
        raise SemanticsError(f"{model.file}: no action {action!r}") from None


# one way a tag can act in a step: the outcome taken (None: idle) and the variables it fixes
_Option = tuple["Outcome | None", frozenset[str]]


def _tag_options(model: Model, state: State, tag: str, action: Action | None) -> list[_Option]:
    """How ``tag`` may act: ``action``'s outcomes (idle when None) or, for ``ENV``, every enabled one."""
    writes = model.tag_writes.get(tag, frozenset())
    if is_sys_tag(tag):
        if action is None:
            return [(None, frozenset(w for w in writes if model.var[w].kind is VarKind.STATE))]
        return [(o, model.frame(tag, o)) for o in action.outcomes]
    return [(o, model.frame(tag, o))
            for a in model.actions_of(tag) if holds(a.pre, state) for o in a.outcomes]


def resolve_choice(model: Model, state: Mapping[str, int], choice: Choice) -> dict[str, Action | None]:
    """The chosen action (or None) of every ``SYS`` tag; tags left out are idle. Checks ``PRE*``.

    A choice names an action, or gives its number in the tag (0 or None: idle).
    """
    out: dict[str, Action | None] = {t: None for t in model.sys_tags}
    for tag, name in choice.items():
        if tag not in out:
            what = "an ENV tag: the environment chooses its actions" if tag in model.env_tags \
                else "not a SYS tag with actions"
            raise SemanticsError(f"{model.file}: {tag} is {what}")
        if name is None or name == 0:
            continue
        if isinstance(name, int):
            act = next((a for a in model.actions_of(tag) if a.number == name), None)
        else:
            act = model.action.get(name)
        if act is None:
            raise SemanticsError(f"{model.file}: {tag} has no action {name!r}")
        if act.tag != tag:
            raise SemanticsError(f"{model.file}: {name} is an action of {act.tag}, not of {tag}")
        if not holds(act.pre_star, state):
            raise SemanticsError(f"{act.name} is not enabled here (PRE* false)")
        out[tag] = act
    return out


def successors(model: Model, state: Mapping[str, int], choice: Choice) -> frozenset[State]:
    """Every next state the environment may produce from ``state`` under the system's ``choice``.

    ``choice`` maps each ``SYS`` tag to an action name or None (idle; tags left out are idle).
    An ``ENV`` tag with no enabled action leaves no next state (the environment is stuck).
    """
    return GameStepper(model).successors(state, choice)


class GameStepper:
    """Game steps of one model, with the next-value search of each combination prepared once."""

    def __init__(self, model: Model):
        self.model = model
        self._names = tuple(v.name for v in model.variables)
        self._problems: dict[tuple[int, ...], NextProblem] = {}

    def successors(self, state: Mapping[str, int], choice: Choice,
                   outcome: tuple[str, int] | None = None) -> frozenset[State]:
        """Every next state from ``state`` under ``choice`` (see ``successors``).

        ``outcome = (action, k)``: only those in which the chosen ``action`` takes its outcome ``k``.
        """
        model, names = self.model, self._names
        s = check_state(model, state)
        chosen = resolve_choice(model, s, choice)
        per_tag = [_tag_options(model, s, t, chosen.get(t)) for t in model.tags]
        if outcome is not None:
            for i, t in enumerate(model.tags):
                act = chosen.get(t)
                if act is not None and act.name == outcome[0]:
                    per_tag[i] = [per_tag[i][outcome[1]]]
        inertial = {n: s[n] for n in model.inertial}
        found: set[State] = set()
        for combo in product(*per_tag):
            fixed = dict(inertial)
            for outcome, frame in combo:
                fixed.update((n, s[n]) for n in frame)
            key = tuple(id(o) for o, _ in combo)
            problem = self._problems.get(key)
            if problem is None:
                formulas = [c.formula for c in model.assumptions]
                formulas += [o.formula for o, _ in combo if o is not None]
                free = [n for n in names if n not in fixed]
                problem = self._problems[key] = prepare(model, free, formulas)
            for values in problem.solve(s, fixed):
                found.add(State((n, values[n]) for n in names))
        return frozenset(found)


def fair_groups(model: Model, state: Mapping[str, int], choice: Choice,
                stepper: GameStepper | None = None) -> tuple[frozenset[State], ...]:
    """Per chosen fair action and outcome: the successors in which that outcome occurs (non-empty ones)."""
    stepper = stepper or GameStepper(model)
    out = []
    for act in resolve_choice(model, check_state(model, state), choice).values():
        if act is not None and act.fair:
            for k in range(len(act.outcomes)):
                group = stepper.successors(state, choice, (act.name, k))
                if group:
                    out.append(group)
    return tuple(out)


def joint_choices(model: Model, state: Mapping[str, int]) -> Iterator[dict[str, str | None]]:
    """Every joint choice of the ``SYS`` tags enabled at ``state`` (idle included)."""
    per_tag = [[None] + [a.name for a in enabled_actions(model, state, t)] for t in model.sys_tags]
    for combo in product(*per_tag):
        yield dict(zip(model.sys_tags, combo))


def guarantee_violations(model: Model, s: Mapping[str, int], s2: Mapping[str, int]) -> list[Constraint]:
    """The ``Guarantee``s (and ``SYS`` law-3 tags) false on the transition ``(s, s2)``."""
    return [g for g in model.guarantees if not holds(g.formula, s, s2)]


def assumption_violations(model: Model, s: Mapping[str, int], s2: Mapping[str, int]) -> list[Constraint]:
    """The ``Assume``s (and ``ENV`` law-3 tags) false on the transition ``(s, s2)``."""
    return [a for a in model.assumptions if not holds(a.formula, s, s2)]


def goal_holds(model: Model, state: Mapping[str, int], goal_index: int = 0) -> bool:
    """True when ``Goal`` number ``goal_index`` (from 0) holds at ``state``."""
    if not 0 <= goal_index < len(model.goals):
        raise SemanticsError(f"{model.file} has {len(model.goals)} Goal(s); no Goal {goal_index}")
    return holds(model.goals[goal_index].formula, state)


def game_reachable_states(model: Model, limit: int | None = None) -> frozenset[State]:
    """States reachable from some initial state by enabled joint choices and transitions keeping every ``Guarantee``.

    Stops after ``limit`` states when given (the result is then a subset).
    """
    start = initial_states(model)
    stepper = GameStepper(model)
    seen: set[State] = set(start)
    queue = deque(start)
    while queue:
        s = queue.popleft()
        for choice in joint_choices(model, s):
            for s2 in stepper.successors(s, choice):
                if s2 in seen or guarantee_violations(model, s, s2):
                    continue
                seen.add(s2)
                if limit is not None and len(seen) >= limit:
                    return frozenset(seen)
                queue.append(s2)
    return frozenset(seen)
