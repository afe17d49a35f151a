"""An independent judge of FOND policies on the reference semantics (``adlne.semantics``).

A policy maps states (full valuations) to actions. It is checked on the model's all-outcomes
reading (``ClassicalStepper``: each outcome of an action is a step of its own, taken where
``PRE*`` holds), never on a solver's data structures:

- *closed*: every state reachable from the initial state under the policy is a goal state or
  has a rule whose action applies there (every outcome has a next state);
- *proper*: from every such state a goal state is reachable under the policy (strong-cyclic,
  Cimatti, Pistore, Roveri & Traverso 2003: with fair outcomes, the goal is then reached with
  probability 1);
- *acyclic*, for a strong policy: no state reachable under it comes back to itself, so every run
  reaches the goal within as many steps as there are states.

The first failure is reported with the state's true atoms (an open state, an action that does not
apply, a dead end, a cycle).
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass, field
from pathlib import Path
from typing import Mapping

from adlne.errors import LoadError, PlannersError
from adlne.expr import holds
from adlne.limits import Deadline
from adlne.model import Model, Pos
from adlne.semantics.classical import ClassicalStepper
from adlne.semantics.state import State, classical_initial_state

Rules = Mapping[tuple[int, ...], str | None]


@dataclass(frozen=True)
class PolicyVerdict:
    """The judge's answer: valid or not, why, and what it looked at."""

    valid: bool
    solution: str
    states: int = 0           # non-goal states reachable under the policy
    goal_states: int = 0
    reason: str = ""
    failing_state: tuple[str, ...] | None = field(default=None)

    def text(self) -> str:
        """One line for the command."""
        if self.valid:
            return (f"Policy valid ({self.solution}): {self.states} states reachable under it, closed and proper"
                    + (", acyclic" if self.solution == "strong" else "")
                    + f"; {self.goal_states} goal states reached")
        return f"Policy invalid ({self.solution}): {self.reason}"


def _atoms(model: Model, s: Mapping[str, int]) -> tuple[str, ...]:
    return tuple(v.name for v in model.variables if v.is_bool and s[v.name])


def check_policy(model: Model, rules: Rules, solution: str = "strong-cyclic",
                 deadline: Deadline | None = None) -> PolicyVerdict:
    """Check ``rules`` (full state in declaration order -> action name or None) on ``model``."""
    deadline = deadline or Deadline.never()
    names = tuple(v.name for v in model.variables)
    goal = model.goals[0].formula if model.goals else None
    stepper = ClassicalStepper(model, "all-outcomes")
    outcomes: dict[str, list] = {}
    for ca in stepper.actions:
        outcomes.setdefault(ca.action.name, []).append(ca)
    init, _ = classical_initial_state(model)
    edges: dict[State, tuple[State, ...]] = {}
    goals: set[State] = set()
    queue = deque([init])
    seen = {init}

    def bad(why: str, s: State) -> PolicyVerdict:
        atoms = _atoms(model, s)
        return PolicyVerdict(False, solution, len(edges), len(goals),
                             f"{why} in the state {{{', '.join(atoms)}}}", atoms)

    while queue:
        s = queue.popleft()
        if goal is not None and holds(goal, s):
            goals.add(s)
            continue
        if not (len(edges) + 1) & 255:
            deadline.check("checking the policy")
        key = tuple(s[n] for n in names)
        if key not in rules:
            return bad("open state: no rule for a state reachable under the policy", s)
        name = rules[key]
        if name is None or name not in outcomes:
            return bad("the policy idles (or names no action) outside the goal", s)
        succ = []
        for ca in outcomes[name]:
            t = stepper.step(s, ca)
            if t is None:
                return bad(f"the action {name} does not apply", s)
            succ.append(t)
        edges[s] = tuple(dict.fromkeys(succ))
        for t in edges[s]:
            if t not in seen:
                seen.add(t)
                queue.append(t)
    dead = _dead_end(edges, goals)
    if dead is not None:
        return bad("dead end: no goal state is reachable under the policy", dead)
    if solution == "strong":
        loop = _on_cycle(edges)
        if loop is not None:
            return bad("a cycle (a strong policy must be acyclic)", loop)
    return PolicyVerdict(True, solution, len(edges), len(goals))


def _dead_end(edges: Mapping[State, tuple[State, ...]], goals: set[State]) -> State | None:
    """A non-goal state from which no goal state is reachable along ``edges`` (None: there is none)."""
    back: dict[State, list[State]] = {}
    for s, succ in edges.items():
        for t in succ:
            back.setdefault(t, []).append(s)
    good = set(goals)
    queue = deque(goals)
    while queue:
        t = queue.popleft()
        for s in back.get(t, ()):
            if s not in good:
                good.add(s)
                queue.append(s)
    return next((s for s in edges if s not in good), None)


def _on_cycle(edges: Mapping[State, tuple[State, ...]]) -> State | None:
    """A state on a cycle of ``edges`` (Kahn's algorithm: what cannot be peeled off lies on or before one)."""
    indegree = {s: 0 for s in edges}
    for succ in edges.values():
        for t in succ:
            if t in indegree:
                indegree[t] += 1
    queue = deque(s for s, k in indegree.items() if k == 0)
    peeled = 0
    while queue:
        s = queue.popleft()
        peeled += 1
        for t in edges[s]:
            if t in indegree:
                indegree[t] -= 1
                if indegree[t] == 0:
                    queue.append(t)
    if peeled == len(edges):
        return None
    left = {s for s, k in indegree.items() if k > 0}
    back: dict[State, State] = {}
    for s in left:                  # every state left has a predecessor left (its indegree is not 0)
        for t in edges[s]:
            if t in left:
                back.setdefault(t, s)
    s = next(iter(left))
    for _ in range(len(left) + 1):  # walking predecessors inside the remainder ends on a cycle
        s = back[s]
    return s


# --- reading policy files -------------------------------------------------------------------------
def read_policy_file(path: str, model: Model) -> tuple[dict[tuple[int, ...], str | None], str]:
    """The rules of a policy file (``planners-policy`` JSON, or the PRP-style text) and its solution kind."""
    if path.endswith(".json"):
        from planners.runtime.fileformat import read_document
        from planners.runtime.policy import POLICY_FORMAT, read_policy

        document = read_document(path, (POLICY_FORMAT,))      # read once: the rules and the kind
        _, table = read_policy(path, model, document)
        tag = model.sys_tags[0] if model.sys_tags else None
        kind = document[0].get("solution", "strong-cyclic")
        return {k: (v.get(tag) if tag else None) for k, v in table.items()}, str(kind)
    return _read_text(path, model)


def _read_text(path: str, model: Model) -> tuple[dict[tuple[int, ...], str | None], str]:
    try:
        text = Path(path).read_text(encoding="utf-8")
    except OSError as exc:
        raise LoadError.at(Pos(path, 0, 0), f"cannot read the file: {exc.strerror}") from None
    bools = {v.name for v in model.variables if v.is_bool}
    if any(not v.is_bool for v in model.variables):
        raise PlannersError(f"{path}: the text policy format is for Boolean models; use JSON")
    kind = "strong" if "(strong)" in text.split("\n", 1)[0] else "strong-cyclic"
    rules: dict[tuple[int, ...], str | None] = {}
    state: set[str] | None = None
    for no, line in enumerate(text.splitlines(), start=1):
        body = line.split(";", 1)[0].strip()
        if not body:
            continue
        if body.startswith("If holds:"):
            if state is not None:
                raise LoadError.at(Pos(path, no, 1), "a second 'If holds:' before 'Execute:'", "Execute: ACTION")
            atoms = body[len("If holds:"):].split()
            unknown = [a for a in atoms if a not in bools]
            if unknown:
                raise LoadError.at(Pos(path, no, line.index(unknown[0]) + 1),
                                   f"{unknown[0]!r} is not an atom of {model.file}")
            state = set(atoms)
        elif body.startswith("Execute:"):
            if state is None:
                raise LoadError.at(Pos(path, no, 1), "'Execute:' without 'If holds:' before it", "If holds: ATOMS")
            action = body[len("Execute:"):].strip()
            if action not in model.action:
                raise LoadError.at(Pos(path, no, line.index(action) + 1 if action else 1),
                                   f"{action!r} is not an action of {model.file}")
            key = tuple(1 if v.name in state else 0 for v in model.variables)
            if rules.get(key, action) != action:
                raise LoadError.at(Pos(path, no, 1), "a second rule for the same state with another action",
                                   "one rule per state (a policy is a function)")
            rules[key] = action
            state = None
        else:
            raise LoadError.at(Pos(path, no, 1), f"unexpected line {body[:40]!r}", "'If holds: ATOMS' or 'Execute: ACTION'")
    if state is not None:
        raise LoadError.at(Pos(path, len(text.splitlines()), 1), "the last 'If holds:' has no 'Execute:'")
    return rules, kind
