"""An independent judge of FOND policies on the reference semantics (``adlne.semantics``).

A policy maps states to actions: full states (a rule names every atom), or partial ones (a rule
names some atoms; a state takes the action of the matching rules that name the most atoms,
``planners.runtime.policy``). It is checked on the model's all-outcomes reading
(``ClassicalStepper``: each outcome of an action is a step of its own, taken where ``PRE*``
holds), never on a solver's data structures:

- *closed*: every state reachable from the initial state under the policy is a goal state or
  has a rule whose action applies there (every outcome has a next state), and no two winning
  rules there disagree;
- *proper*: from every such state a goal state is reachable under the policy (strong-cyclic,
  Cimatti, Pistore, Roveri & Traverso 2003: with fair outcomes, the goal is then reached with
  probability 1);
- *acyclic*, for a strong policy: no state reachable under it comes back to itself, so every run
  reaches the goal within as many steps as there are states.

Full-state rules are checked on full states. Partial ones are checked without enumerating full
states: the judge explores states projected on their *live* atoms (its own relevance analysis,
``planners.policy_live``, whose docstring argues why this is exact: the projection is a
bisimulation that the policy respects once every rule names live atoms only, which is checked
first), one representative full state per projection. Closed, proper and acyclic carry over
both ways: a path of projections lifts to a path of full states from any state of the first
projection, and the reachable full states are finite, so an infinite run of projections is a
cycle of full states.

The first failure is reported with the true atoms of a full state reachable under the policy
(an open state, an action that does not apply, an ambiguous state, a dead end, a cycle), or with
the rule that names a dead atom.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass, field
from pathlib import Path
from typing import Hashable, Mapping, Union

from adlne.errors import LoadError, PlannersError
from adlne.expr import holds
from adlne.limits import Deadline
from adlne.model import Model, Pos
from adlne.semantics.classical import ClassicalStepper
from adlne.semantics.state import State, classical_initial_state
from planners.runtime.policy import AmbiguousRules, PolicyRule, PolicyTable

from .policy_live import Relevance

Rules = Union[PolicyTable, Mapping[tuple[int, ...], Union[str, None]]]


@dataclass(frozen=True)
class PolicyVerdict:
    """The judge's answer: valid or not, why, and what it looked at."""

    valid: bool
    solution: str
    states: int = 0           # non-goal states reachable under the policy (partial rules: up to dead atoms)
    goal_states: int = 0
    reason: str = ""
    failing_state: tuple[str, ...] | None = field(default=None)
    partial: bool = False     # the rules name partial states: states were explored up to their dead atoms
    rules: int = 0

    def text(self) -> str:
        """One line for the command."""
        if self.valid:
            up_to = f" (full states up to their dead atoms; {self.rules} rules)" if self.partial else ""
            return (f"Policy valid ({self.solution}): {self.states} states reachable under it{up_to}, closed and proper"
                    + (", acyclic" if self.solution == "strong" else "")
                    + f"; {self.goal_states} goal states reached")
        return f"Policy invalid ({self.solution}): {self.reason}"


def _atoms(model: Model, s: Mapping[str, int]) -> tuple[str, ...]:
    return tuple(v.name for v in model.variables if v.is_bool and s[v.name])


def _as_table(model: Model, rules: Rules) -> PolicyTable:
    if isinstance(rules, PolicyTable):
        return rules
    tag = model.sys_tags[0] if model.sys_tags else ""
    return PolicyTable.of_states(model, {k: {tag: v} for k, v in rules.items()})


def check_policy(model: Model, rules: Rules, solution: str = "strong-cyclic",
                 deadline: Deadline | None = None) -> PolicyVerdict:
    """Check ``rules`` (a ``PolicyTable``, or full state in declaration order -> action name) on ``model``.

    Full-state rules are checked on full states; partial ones on the states projected on their
    live atoms (``planners.policy_live``), once every rule is known to name live atoms only.
    """
    judge = _Judge(model, _as_table(model, rules), solution, deadline or Deadline.never())
    failure = judge.explore()
    dishonest = judge.dishonest()                 # a rule naming a dead atom voids the exploration
    return dishonest or failure or judge.verdict()


class _Judge:
    """One check: the exploration of the projected states reachable under the policy, and its verdict."""

    def __init__(self, model: Model, table: PolicyTable, solution: str, deadline: Deadline):
        self.model, self.table, self.solution, self.deadline = model, table, solution, deadline
        self.names = tuple(v.name for v in model.variables)
        self.relevance = None if table.full else Relevance(model)
        self.proven: set[tuple[tuple[str, int], ...]] = set()  # projections of explored states
        self.edges: dict[Hashable, tuple[Hashable, ...]] = {}
        self.goals: set[Hashable] = set()
        self.canon: dict[Hashable, Hashable] = {}   # every key seen, to itself (edges share one key object)
        # a representative state per projection (partial rules only: a full state is its own key)
        self.rep: dict[Hashable, tuple[dict[str, int], frozenset[str] | None]] = {}

    def _remember(self, key: Hashable, s: dict[str, int], within: frozenset[str] | None) -> tuple[Hashable, bool]:
        """The canonical object of ``key``, and whether it is new (then ``s`` represents it).

        Full states are not kept beside their keys (``state_of`` rebuilds them): a policy of
        8,191 states over 4,097 atoms (beam-walk p11 of the FOND suite) took 4 GB that way.
        """
        old = self.canon.get(key)
        if old is not None:
            return old, False
        self.canon[key] = key
        if self.relevance is not None:
            self.rep[key] = (s, within)
        return key, True

    def state_of(self, key: Hashable) -> dict[str, int]:
        """The (representative) full state of an explored key."""
        if self.relevance is None:
            return dict(zip(self.names, key))  # type: ignore[call-overload]
        return self.rep[key][0]

    def key_of(self, s: Mapping[str, int]) -> tuple[Hashable, frozenset[str] | None]:
        """The state projected on its live atoms (every atom for full-state rules), and the live atoms."""
        if self.relevance is None:
            return tuple(map(s.__getitem__, self.names)), None
        live = self.relevance.live(s)
        named = tuple((n, s[n]) for n in self.names if n in live)
        self.proven.add(named)   # its own live set, by the exploration's monotonicity (policy_live, 1)
        return (live, named), live

    def bad(self, why: str, s: Mapping[str, int]) -> PolicyVerdict:
        atoms = _atoms(self.model, s)
        return PolicyVerdict(False, self.solution, len(self.edges), len(self.goals),
                             f"{why} in the state {{{', '.join(atoms)}}}", atoms, self.relevance is not None,
                             len(self.table))

    def explore(self) -> PolicyVerdict | None:
        """Breadth first from the initial state under the policy; the first failure (None: closed)."""
        model, table = self.model, self.table
        goal = model.goals[0].formula if model.goals else None
        tag = model.sys_tags[0] if model.sys_tags else None
        stepper = _Steps(model)
        outcomes: dict[str, list] = {}
        for ca in stepper.actions:
            outcomes.setdefault(ca.action.name, []).append(ca)
        init = dict(classical_initial_state(model)[0])
        k0, within0 = self.key_of(init)
        edges = self.edges
        self._remember(k0, init, within0)
        queue = deque([k0])
        while queue:
            key = queue.popleft()
            s = self.state_of(key)
            within = self.rep[key][1] if self.relevance is not None else None
            if goal is not None and holds(goal, s):
                self.goals.add(key)
                continue
            if not (len(edges) + 1) & 255:
                self.deadline.check("checking the policy")
            try:
                actions = table.actions_at(s, within)
            except AmbiguousRules as exc:
                return self.bad(f"ambiguous: the rules {exc} match with different actions", s)
            if actions is None:
                return self.bad("open state: no rule for a state reachable under the policy", s)
            name = actions.get(tag) if tag else None
            if name is None or name not in outcomes:
                return self.bad("the policy idles (or names no action) outside the goal", s)
            succ = []
            for ca in outcomes[name]:
                t = stepper.step(s, ca)
                if t is None:
                    return self.bad(f"the action {name} does not apply", s)
                kt, wt = self.key_of(t)
                kt, new = self._remember(kt, t, wt)
                if new:
                    queue.append(kt)
                succ.append(kt)
            edges[key] = tuple(dict.fromkeys(succ))
        return None

    def dishonest(self) -> PolicyVerdict | None:
        """The first rule that names an atom dead in its own partial state (a rule that is the projection
        of an explored state names its live atoms: it is not explored again)."""
        if self.relevance is None:
            return None
        for k, rule in enumerate(self.table.rules):
            if rule.named in self.proven:
                continue
            if not k & 63:
                self.deadline.check("checking the policy's rules")
            dead = self.relevance.dead_in(dict(rule.named))
            if dead:
                return PolicyVerdict(False, self.solution, reason=(
                    f"the rule at {rule.where or f'rule {k + 1}'} names {dead[0]}, which is dead in its own partial "
                    f"state (no action relaxed-reachable from it reads it, nor the Goal): a rule names live atoms only"),
                    partial=True, rules=len(self.table))
        return None

    def verdict(self) -> PolicyVerdict:
        """Proper (and acyclic for strong) on the explored graph."""
        dead = _dead_end(self.edges, self.goals)
        if dead is not None:
            return self.bad("dead end: no goal state is reachable under the policy", self.state_of(dead))
        if self.solution == "strong":
            loop = _on_cycle(self.edges)
            if loop is not None:
                return self.bad("a cycle (a strong policy must be acyclic)", self.state_of(loop))
        return PolicyVerdict(True, self.solution, len(self.edges), len(self.goals),
                             partial=self.relevance is not None, rules=len(self.table))


class _Steps:
    """The all-outcomes steps of ``ClassicalStepper``, with the literal outcomes (``x'``, ``!x'``) of a
    model without ``Guarantee`` applied directly: ``PRE*`` holds, the written atoms take their
    values, every other variable keeps its value (the same next state, without the general
    next-value search and the copies of ``State``); any other outcome goes to the stepper."""

    def __init__(self, model: Model):
        self.stepper = ClassicalStepper(model, "all-outcomes")
        self.actions = self.stepper.actions
        self.literal: dict[str, dict[str, int] | None] = {}
        for ca in self.actions:
            values = _literal_outcome(ca.outcome.formula) if not model.guarantees else None
            self.literal[ca.name] = values if values is not None and set(values) == set(ca.outcome.writes) else None

    def step(self, s: dict[str, int], ca) -> dict[str, int] | None:
        """The next state of ``s`` by ``ca`` (None where it does not apply)."""
        values = self.literal[ca.name]
        if values is None:
            t = self.stepper.step(State(s), ca)
            return None if t is None else dict(t)
        if not holds(ca.action.pre_star, s):
            return None
        t = dict(s)
        t.update(values)
        return t


def _literal_outcome(f) -> dict[str, int] | None:
    """``x' & !y' & ...``: the values it writes (None for any other formula)."""
    from adlne.expr import And, BoolConst, Not, Var

    parts = list(f.args) if isinstance(f, And) else [f]
    out: dict[str, int] = {}
    for p in parts:
        if isinstance(p, BoolConst) and p.value:
            continue
        if isinstance(p, Var) and p.primed:
            name, value = p.name, 1
        elif isinstance(p, Not) and isinstance(p.arg, Var) and p.arg.primed:
            name, value = p.arg.name, 0
        else:
            return None
        if out.setdefault(name, value) != value:
            return None
        out[name] = value
    return out


def _dead_end(edges: Mapping[Hashable, tuple[Hashable, ...]], goals: set[Hashable]) -> Hashable | None:
    """A non-goal state from which no goal state is reachable along ``edges`` (None: there is none)."""
    back: dict[Hashable, list[Hashable]] = {}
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


def _on_cycle(edges: Mapping[Hashable, tuple[Hashable, ...]]) -> Hashable | None:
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
    back: dict[Hashable, Hashable] = {}
    for s in left:                  # every state left has a predecessor left (its indegree is not 0)
        for t in edges[s]:
            if t in left:
                back.setdefault(t, s)
    s = next(iter(left))
    for _ in range(len(left) + 1):  # walking predecessors inside the remainder ends on a cycle
        s = back[s]
    return s


# --- reading policy files -------------------------------------------------------------------------
def read_policy_file(path: str, model: Model) -> tuple[PolicyTable, str]:
    """The rules of a policy file (``planners-policy`` JSON, or the PRP-style text) and its solution kind."""
    if path.endswith(".json"):
        from planners.runtime.fileformat import read_document
        from planners.runtime.policy import POLICY_FORMAT, read_policy

        document = read_document(path, (POLICY_FORMAT,))      # read once: the rules and the kind
        _, table = read_policy(path, model, document)
        kind = document[0].get("solution", "strong-cyclic")
        return table, str(kind)
    return _read_text(path, model)


def _read_text(path: str, model: Model) -> tuple[PolicyTable, str]:
    """``If holds: ATOMS`` [``If not: ATOMS``] ``Execute: ACTION``; without ``If not:`` the rule is a full state."""
    try:
        text = Path(path).read_text(encoding="utf-8")
    except OSError as exc:
        raise LoadError.at(Pos(path, 0, 0), f"cannot read the file: {exc.strerror}") from None
    bools = {v.name for v in model.variables if v.is_bool}
    if any(not v.is_bool for v in model.variables):
        raise PlannersError(f"{path}: the text policy format is for Boolean models; use JSON")
    kind = "strong" if "(strong)" in text.split("\n", 1)[0] else "strong-cyclic"
    tag = model.sys_tags[0] if model.sys_tags else ""
    rules: list[PolicyRule] = []
    seen: dict[tuple[tuple[str, int], ...], int] = {}
    pairs: dict[tuple[str, int], tuple[str, int]] = {}   # one object per (variable, value): rules share them
    true: set[str] | None = None
    false: set[str] | None = None
    start = 0
    for no, line in enumerate(text.splitlines(), start=1):
        body = line.split(";", 1)[0].strip()
        if not body:
            continue
        if body.startswith(("If holds:", "If not:")):
            head = "If holds:" if body.startswith("If holds:") else "If not:"
            if (true if head == "If holds:" else false) is not None:
                raise LoadError.at(Pos(path, no, 1), f"a second {head!r} before 'Execute:'", "Execute: ACTION")
            if head == "If not:" and true is None:
                raise LoadError.at(Pos(path, no, 1), "'If not:' without 'If holds:' before it", "If holds: ATOMS")
            atoms = body[len(head):].split()
            unknown = [a for a in atoms if a not in bools]
            if unknown:
                raise LoadError.at(Pos(path, no, line.index(unknown[0], len(head)) + 1),
                                   f"{unknown[0]!r} is not an atom of {model.file}")
            if head == "If holds:":
                true, start = set(atoms), no
            else:
                false = set(atoms)
                both = sorted(true & false)  # type: ignore[operator]
                if both:
                    raise LoadError.at(Pos(path, no, line.index(both[0], len(head)) + 1),
                                       f"{both[0]!r} is in both 'If holds:' and 'If not:'")
        elif body.startswith("Execute:"):
            if true is None:
                raise LoadError.at(Pos(path, no, 1), "'Execute:' without 'If holds:' before it", "If holds: ATOMS")
            action = body[len("Execute:"):].strip()
            if action not in model.action:
                raise LoadError.at(Pos(path, no, line.index(action) + 1 if action else 1),
                                   f"{action!r} is not an action of {model.file}")
            named = tuple(pairs.setdefault(x, x) for x in ((v.name, 1 if v.name in true else 0) for v in model.variables
                                                          if false is None or v.name in true or v.name in false))
            rule = PolicyRule(named, ((tag, action),), f"line {start}")
            j = seen.setdefault(named, len(rules))
            if j < len(rules) and rules[j].actions != rule.actions:
                raise LoadError.at(Pos(path, no, 1), "a second rule for the same state with another action",
                                   "one rule per state (a policy is a function)")
            if j == len(rules):
                rules.append(rule)
            true = false = None
        else:
            raise LoadError.at(Pos(path, no, 1), f"unexpected line {body[:40]!r}",
                               "'If holds: ATOMS', 'If not: ATOMS' or 'Execute: ACTION'")
    if true is not None:
        raise LoadError.at(Pos(path, len(text.splitlines()), 1), "the last 'If holds:' has no 'Execute:'")
    return PolicyTable(tuple(v.name for v in model.variables), rules), kind
