"""``planners verify``: model-check a controller against its specification on the reference semantics.

Independent of the solver that made the controller: the checker reads the ADLnE model and asks
only ``adlne.semantics`` (initial states, the game's successors, ``PRE*``, guarantees, goals and
fairness) and the controller's own answers. The product of the two is a graph whose nodes are the
controller's states reached from every initial state of the world, and whose edges are, for each
move the environment may make (``successors`` of the reference semantics under the controller's
actions), the controller's answer. On it:

1. **Start**: every state ``Init`` allows is answered, with actions whose ``PRE*`` holds
   (``SYS_INIT``).
2. **Safety**, in every reachable node: every move the assumptions allow is answered; every
   answer's actions are enabled (law 4, ``act' = a -> PRE*(a)'``); every answered transition
   keeps every ``Guarantee``; and the controller answers no input the environment cannot give
   (such a transition would mean it was made for another model).
3. **Liveness** (GR(1): if every ``Fairness`` holds infinitely often then every ``Goal`` does):
   for each ``Goal``, the strongly connected components (Tarjan) of the nodes where it is false;
   a component with a cycle in which every ``Fairness`` holds somewhere is a fair play that
   never visits the ``Goal``. (A cycle through chosen nodes of a component always exists, so
   the test is exact, as in the emptiness check of a generalized Büchi automaton.)
   With fair outcomes (docs/fair.md) a fair play that stays in a component takes, from each
   node it repeats, a successor of every fair group there (``fair_groups`` of the reference
   semantics): nodes with a group that leaves the component are removed and the components of
   the rest are searched again, as in the emptiness check of a Streett automaton.

Every failure comes with a counterexample play: the shortest run from an initial state to the
failing step (breadth first), or for liveness a lasso, its prefix and the cycle that repeats.
"""

from __future__ import annotations

import time
from collections import deque
from dataclasses import dataclass, field
from typing import Any, Hashable, Mapping, Protocol, Sequence

from adlne.expr import current_names, holds, next_names
from adlne.graphs import components
from adlne.limits import Deadline
from adlne.model import Model
from adlne.semantics import State, enabled, initial_states, make_state
from adlne.semantics.game import GameStepper, fair_groups
from adlne.semantics.validate import explain_false, explain_guarantee, explain_precondition

Actions = Mapping[str, "str | None"]
DEFAULT_MAX_STATES = 2_000_000


class Explorable(Protocol):
    """A controller as the checker sees it: pure transitions on an opaque memory."""

    def start(self, state: State) -> tuple[Actions, Hashable] | None:
        """The actions and memory on the first step from ``state`` (None: no answer)."""
        ...

    def answer(self, memory: Hashable, state: State) -> tuple[Actions, Hashable] | None:
        """The actions and memory for the input ``state`` after ``memory`` (None: no answer)."""
        ...

    def expected(self, memory: Hashable) -> Sequence[tuple[int, ...]] | None:
        """The inputs (values in model order) the controller answers from ``memory``; None: unknown."""
        ...

    def describe(self, memory: Hashable) -> str:
        """The memory in words, for plays (``state 3, goal 0``)."""
        ...


@dataclass(frozen=True)
class Play:
    """A counterexample: states and the controller's actions step by step, and how it ends."""

    states: tuple[State, ...]
    actions: tuple[dict[str, str | None], ...]
    memories: tuple[str, ...]         # the controller's memory at each step, in words
    ending: str                       # what goes wrong after the last state
    loop_start: int | None = None     # for a lasso: the index where the repeated cycle begins
    next_state: State | None = None   # the input that fails, if any


@dataclass(frozen=True)
class Failure:
    """One way the controller breaks the specification, with the play that shows it."""

    kind: str        # initial, unanswered, disabled, guarantee, impossible, liveness
    message: str
    play: Play
    goal: int | None = None   # liveness: the index of the Goal the fair cycle avoids


@dataclass(frozen=True)
class Report:
    """The verdict of ``verify``."""

    ok: bool
    nodes: int
    transitions: int
    initial: int
    failures: tuple[Failure, ...]
    counts: Mapping[str, int] = field(default_factory=dict)
    seconds: float = 0.0
    complete: bool = True   # False when the exploration stopped at max_states

    def summary(self) -> str:
        """One line."""
        head = "verified" if self.ok else "REJECTED"
        what = (f"{_count(self.nodes, 'reachable state')} of the controller, "
                f"{_count(self.transitions, 'transition')}, {_count(self.initial, 'initial state')}")
        if self.ok:
            return f"{head}: {what}; every input the assumptions allow is answered, every guarantee kept, " \
                   f"and every fair cycle visits every Goal ({self.seconds:.2f} s)"
        counts = ", ".join(f"{n} {k}" for k, n in self.counts.items())
        return f"{head}: {counts} ({what}; {self.seconds:.2f} s)"


class _Graph:
    """The explored product: nodes ``(state, actions, memory)``, parents for plays, edges."""

    def __init__(self, describe: Any) -> None:
        self.describe = describe
        self.nodes: list[tuple[State, dict[str, str | None], Hashable]] = []
        self.index: dict[tuple[State, tuple, Hashable], int] = {}
        self.parent: list[int] = []
        self.edges: list[list[int]] = []

    def add(self, state: State, actions: Actions, memory: Hashable, parent: int) -> tuple[int, bool]:
        # the answer belongs to the node: a memory can be entered with other actions at the same
        # state (a Mealy machine's merged states, a goal counter moved on), and keyed by (state,
        # memory) alone the second answer was never checked nor its successors explored
        key = (state, tuple(sorted(actions.items(), key=lambda kv: kv[0])), memory)
        found = self.index.get(key)
        if found is not None:
            return found, False
        n = len(self.nodes)
        self.index[key] = n
        self.nodes.append((state, dict(actions), memory))
        self.parent.append(parent)
        self.edges.append([])
        return n, True

    def path_to(self, n: int) -> list[int]:
        out = []
        while n >= 0:
            out.append(n)
            n = self.parent[n]
        return out[::-1]

    def play(self, path: Sequence[int], ending: str, loop_start: int | None = None,
             next_state: State | None = None) -> Play:
        nodes = [self.nodes[i] for i in path]
        return Play(tuple(s for s, _a, _m in nodes), tuple(a for _s, a, _m in nodes),
                    tuple(self.describe(m) for _s, _a, m in nodes), ending, loop_start, next_state)


def _disabled(model: Model, state: State, actions: Actions) -> str:
    for tag, name in actions.items():
        if name is None:
            continue
        if name not in model.action or model.action[name].tag != tag:
            return f"{name} is not an action of {tag}"
        if not enabled(model, state, name):
            act = model.action[name]
            why = explain_precondition(act, state) if not holds(act.pre, state) else \
                f"its domain guard is false: {explain_false(act.domain_guard, state)}"
            return f"{tag} chooses {name}, which is not enabled here: {why}"
    return ""


KINDS = ("initial", "unanswered", "disabled", "guarantee", "impossible", "liveness")


class _Guarantees:
    """``guarantee_violations`` of the reference semantics, remembered per guarantee on the values it reads.

    A guarantee reads a few variables of the two states; its truth on a transition is a function
    of those values only, so each distinct combination is evaluated (by ``adlne.expr.holds``) once.
    """

    def __init__(self, model: Model):
        self.parts = [(g, tuple(sorted(current_names(g.formula))), tuple(sorted(next_names(g.formula))), {})
                      for g in model.guarantees]

    def broken(self, s: State, s2: State) -> list[Any]:
        out = []
        for g, now, nxt, memo in self.parts:
            key = (tuple(s[n] for n in now), tuple(s2[n] for n in nxt))
            ok = memo.get(key)
            if ok is None:
                ok = memo[key] = holds(g.formula, s, s2)
            if not ok:
                out.append(g)
        return out


class _Checker:
    """One run of the checker: the product graph, explored breadth first, and the failures found."""

    def __init__(self, model: Model, ctl: Explorable, max_states: int):
        self.model = model
        self.ctl = ctl
        self.max_states = max_states
        self.names = tuple(v.name for v in model.variables)
        self.stepper = GameStepper(model)
        self.graph = _Graph(ctl.describe)
        self.failures: dict[str, Failure] = {}
        self.counts: dict[str, int] = {}
        self.queue: deque[int] = deque()
        self.moves: dict[tuple[State, tuple], tuple[State, ...]] = {}
        self.transitions = 0
        self.complete = True
        self.guarantees = _Guarantees(model)

    def fail(self, kind: str, message: str, play: Play, goal: int | None = None) -> None:
        self.counts[kind] = self.counts.get(kind, 0) + 1
        self.failures.setdefault(kind, Failure(kind, message, play, goal))

    def start(self, s0: State) -> None:
        """Check 1: the controller's first answer from an initial state."""
        ans = self.ctl.start(s0)
        if ans is None:
            self.fail("initial", f"the initial state {_text(s0)} (allowed by Init) has no answer",
                      Play((s0,), ({},), ("",), "the controller does not start here"))
            return
        self.visit(s0, ans, -1)

    def visit(self, s: State, ans: tuple[Actions, Hashable], parent: int) -> int:
        """Add a node (checking its actions when it is new) and queue it."""
        n, new = self.graph.add(s, ans[0], ans[1], parent)
        if new:
            why = _disabled(self.model, s, ans[0])
            if why:
                self.fail("disabled", why, self.graph.play(self.graph.path_to(n), why))
            if len(self.graph.nodes) >= self.max_states:
                self.complete = False
                self.queue.clear()
            else:
                self.queue.append(n)
        return n

    def env_moves(self, s: State, actions: Actions) -> tuple[State, ...]:
        """The environment's moves by the reference semantics (none after a disabled action)."""
        key = (s, tuple(sorted(actions.items())))
        found = self.moves.get(key)
        if found is None:
            found = () if _disabled(self.model, s, actions) else \
                tuple(sorted(self.stepper.successors(s, actions), key=lambda t: t.key(self.model)))
            self.moves[key] = found
        return found

    def expand(self, n: int) -> None:
        """Check 2 at node ``n``: every allowed input answered, guarantees kept, no impossible input."""
        graph = self.graph
        s, actions, memory = graph.nodes[n]
        moves = self.env_moves(s, actions)
        expected = self.ctl.expected(memory)
        if expected is not None:
            legal = {tuple(m[v] for v in self.names) for m in moves}
            for values in expected:
                if values not in legal:
                    s2 = State(zip(self.names, values))
                    self.fail("impossible", f"the controller answers {_changes(s, s2)} after {_text(s)}, a move "
                              f"the environment cannot make there (was it made for another model?)",
                              graph.play(graph.path_to(n), "the controller expects an impossible input",
                                         next_state=s2))
        for s2 in moves:
            if not self.complete:
                return
            self.transitions += 1
            ans = self.ctl.answer(memory, s2)
            if ans is None:
                self.fail("unanswered", f"after {_text(s)} the environment may move to {_changes(s, s2)} "
                          f"(the assumptions allow it), and the controller has no answer",
                          graph.play(graph.path_to(n), "no answer to this input", next_state=s2))
                continue
            broken = self.guarantees.broken(s, s2)
            if broken:
                why = f"guarantee broken: {explain_guarantee(broken[0], s, s2)}"
                self.fail("guarantee", why, graph.play(graph.path_to(n), why, next_state=s2))
            graph.edges[n].append(self.visit(s2, ans, n))


def verify(model: Model, ctl: Explorable, deadline: Deadline | None = None,
           max_states: int = DEFAULT_MAX_STATES) -> Report:
    """Check ``ctl`` against ``model`` (see the module docstring)."""
    begin = time.perf_counter()
    deadline = deadline or Deadline.never()
    checker = _Checker(model, ctl, max_states)
    starts = initial_states(model)
    for s0 in starts:
        checker.start(s0)
    while checker.queue:
        deadline.progress("verifying the controller", len(checker.graph.nodes), None)
        checker.expand(checker.queue.popleft())
    if checker.complete:
        for k in range(len(model.goals)):
            deadline.check("checking liveness")
            lasso = _fair_cycle_avoiding(model, checker.graph, k, checker.stepper)
            if lasso is not None:
                checker.fail("liveness", lasso.ending, lasso, k)
    ordered = tuple(checker.failures[k] for k in KINDS if k in checker.failures)
    return Report(not ordered and checker.complete, len(checker.graph.nodes), checker.transitions, len(starts),
                  ordered, checker.counts, time.perf_counter() - begin, checker.complete)


def _sccs(members: Sequence[int], edges: Sequence[Sequence[int]], inside: set[int]) -> list[list[int]]:
    """Tarjan's strongly connected components of the subgraph on ``inside``, each from its root
    down (``adlne.graphs.components`` gives them in stack order)."""
    return [comp[::-1] for comp in components(members, edges, inside)]


def _fair_cycle_avoiding(model: Model, graph: _Graph, goal: int,
                         stepper: GameStepper | None = None) -> Play | None:
    """A reachable cycle on which every Fairness holds somewhere and Goal ``goal`` never holds."""
    g = model.goals[goal]
    avoid = [i for i, (s, _a, _m) in enumerate(graph.nodes) if not holds(g.formula, s)]
    for comp in _fair_components(model, graph, avoid, stepper or GameStepper(model)):
        members = set(comp)
        witnesses = []
        for f in model.fairness:
            w = next((i for i in comp if holds(f.formula, graph.nodes[i][0])), None)
            if w is None:
                break
            witnesses.append(w)
        else:
            return _lasso(model, graph, members, witnesses, goal)
    return None


def _fair_components(model: Model, graph: _Graph, nodes: list[int], stepper: GameStepper) -> list[list[int]]:
    """The components (with a cycle) of ``nodes`` that a play fair to every fair outcome can stay in."""
    groups: dict[int, list[set[int]]] = {}

    def node_groups(n: int) -> list[set[int]]:
        if n not in groups:
            s, actions, _m = graph.nodes[n]
            found = fair_groups(model, s, actions, stepper) if model.fair_actions else ()
            groups[n] = [{w for w in graph.edges[n] if graph.nodes[w][0] in group} for group in found]
        return groups[n]

    out, work = [], _sccs(nodes, graph.edges, set(nodes))
    while work:
        comp = work.pop()
        if len(comp) == 1 and comp[0] not in graph.edges[comp[0]]:
            continue
        members = set(comp)
        leaving = {n for n in comp if any(not (group & members) for group in node_groups(n))}
        if not leaving:
            out.append(comp)
            continue
        rest = [n for n in comp if n not in leaving]
        work.extend(_sccs(rest, graph.edges, set(rest)))
    return out


def _path_within(graph: _Graph, members: set[int], src: int, dst: int) -> list[int]:
    """A shortest path of at least one edge from ``src`` to ``dst`` inside ``members`` (breadth first)."""
    parent: dict[int, int] = {}
    queue = deque([src])
    while queue:
        v = queue.popleft()
        for w in graph.edges[v]:
            if w not in members or w in parent:
                continue
            parent[w] = v
            if w == dst:
                path = [dst]
                u = parent[dst]
                while u != src:
                    path.append(u)
                    u = parent[u]
                path.append(src)
                return path[::-1]
            queue.append(w)
    raise AssertionError("a strongly connected component with a cycle is connected")


def _lasso(model: Model, graph: _Graph, members: set[int], witnesses: list[int], goal: int) -> Play:
    """The shortest prefix into the component, then a cycle through every fairness witness."""
    entry = min(members, key=lambda i: (len(graph.path_to(i)), i))
    prefix = graph.path_to(entry)
    cycle = [entry]
    for w in witnesses:
        if w != cycle[-1]:
            cycle += _path_within(graph, members, cycle[-1], w)[1:]
    cycle += _path_within(graph, members, cycle[-1], entry)[1:]
    g = model.goals[goal]
    where = f" ({g.pos})" if g.pos.line else ""
    fair = "every Fairness holds on it" if model.fairness else "no Fairness is needed"
    ending = (f"a cycle that the environment can repeat for ever never visits Goal {goal + 1}{where}, and "
              f"{fair}: the controller does not reach the Goal infinitely often")
    return graph.play(prefix + cycle[1:-1], ending, loop_start=len(prefix) - 1)


# ---------------------------------------------------------------------------------------------
# explorers: how the checker asks each kind of controller


class TableExplorer:
    """An explicit controller table (``core.Machine`` format): memory is the state id."""

    def __init__(self, table: Mapping[str, Any]):
        self.table = table
        self.names = table["variables"]
        self._entry = {table["values"][i]: i for i in table["initial"]}
        self._succ: dict[int, dict[tuple, int]] = {}

    def _actions(self, i: int) -> dict[str, str | None]:
        t = self.table
        return {tag: t["actions"][tag][k] for tag, k in zip(t["tags"], t["choice"][i])}

    def start(self, state: State) -> tuple[Actions, Hashable] | None:
        i = self._entry.get(tuple(state[n] for n in self.names))
        return None if i is None else (self._actions(i), i)

    def answer(self, memory: Hashable, state: State) -> tuple[Actions, Hashable] | None:
        i = int(memory)  # type: ignore[call-overload]
        succ = self._succ.get(i)
        if succ is None:
            vals = self.table["values"]
            succ = self._succ[i] = {vals[m]: m for m in self.table["next"][i]}
        m = succ.get(tuple(state[n] for n in self.names))
        return None if m is None else (self._actions(m), m)

    def expected(self, memory: Hashable) -> Sequence[tuple[int, ...]] | None:
        vals = self.table["values"]
        return [vals[m] for m in self.table["next"][int(memory)]]  # type: ignore[call-overload]

    def describe(self, memory: Hashable) -> str:
        return f"state {memory}, goal {self.table['memory'][int(memory)]}"  # type: ignore[call-overload]


class RuntimeExplorer:
    """Any runtime controller whose memory can be replayed: the symbolic strategy and policies.

    ``first(state)`` and ``after(memory, state)`` return ``(actions, memory)`` or None.
    """

    def __init__(self, first: Any, after: Any, describe: Any = None):
        self._first = first
        self._after = after
        self._describe = describe

    def start(self, state: State) -> tuple[Actions, Hashable] | None:
        return self._first(state)

    def answer(self, memory: Hashable, state: State) -> tuple[Actions, Hashable] | None:
        return self._after(memory, state)

    def expected(self, memory: Hashable) -> None:
        return None

    def describe(self, memory: Hashable) -> str:
        return self._describe(memory) if self._describe is not None else ""


def symbolic_explorer(strategy: Any) -> RuntimeExplorer:
    """A ``gr1.symbolic_io.SymbolicStrategy`` as the checker asks it (its own ``ENV_TRANS`` is not used)."""
    def first(state: State) -> Any:
        try:
            found = strategy.enter(state)
        except ValueError:
            return None
        if found is None:
            return None
        outputs, here = found
        return strategy.actions_of(outputs), (0, tuple(here[b] for b in strategy.cur_bits))

    def after(memory: Any, state: State) -> Any:
        goal, bits = memory
        try:
            ans = strategy.answer(goal, dict(zip(strategy.cur_bits, bits)), state)
        except ValueError:
            return None
        if ans is None:
            return None
        outputs, k, here = ans
        return strategy.actions_of(outputs), (k, tuple(here[b] for b in strategy.cur_bits))

    return RuntimeExplorer(first, after, lambda memory: f"goal {memory[0]}")


def policy_explorer(model: Model, table: Any) -> RuntimeExplorer:
    """A FOND policy (a ``PolicyTable``, or full state -> actions): memory is nothing; a goal state without
    a rule idles; a state whose winning rules disagree has no answer."""
    from .policy import AmbiguousRules, PolicyTable

    rules = table if isinstance(table, PolicyTable) else PolicyTable.of_states(model, table)
    idle = {t: None for t in model.sys_tags}

    def look(state: State) -> Any:
        try:
            found = rules.actions_at(state)
        except AmbiguousRules:
            return None
        if found is None and model.goals and holds(model.goals[0].formula, state):
            found = idle
        return None if found is None else (dict(found), None)

    return RuntimeExplorer(look, lambda _m, state: look(state))


# ---------------------------------------------------------------------------------------------
# text


def _count(n: int, what: str) -> str:
    return f"{n} {what}{'' if n == 1 else 's'}"


def _text(s: Mapping[str, int]) -> str:
    return ", ".join(f"{k}={v}" for k, v in s.items())


def _changes(s: Mapping[str, int], s2: Mapping[str, int]) -> str:
    diff = [f"{k}={v}" for k, v in s2.items() if s.get(k) != v]
    return ", ".join(diff) if diff else "the same state"


def _actions_text(actions: Mapping[str, str | None]) -> str:
    return ", ".join(f"{t}: {a or 'idle'}" for t, a in actions.items()) or "-"


def play_text(play: Play) -> str:
    """A counterexample play, one line per step: the state (then only what changed) and the actions."""
    lines = []
    prev: Mapping[str, int] | None = None
    for i, (s, acts, mem) in enumerate(zip(play.states, play.actions, play.memories)):
        state = _text(s) if prev is None else _changes(prev, s)
        mark = "  <- the cycle starts here" if play.loop_start == i else ""
        memo = f"  [{mem}]" if mem else ""
        lines.append(f"  {i:>3}  {state}  |  {_actions_text(acts)}{memo}{mark}")
        prev = s
    if play.loop_start is not None:
        lines.append(f"  ...  back to step {play.loop_start}, for ever")
    if play.next_state is not None and prev is not None:
        lines.append(f"  {len(play.states):>3}  {_changes(prev, play.next_state)}  |  {play.ending}")
    elif play.loop_start is None:
        lines.append(f"       {play.ending}")
    return "\n".join(lines)


def report_text(report: Report) -> str:
    """The report: the summary, then each failure with its play."""
    lines = [report.summary()]
    if not report.complete:
        lines.append("  the exploration stopped at the state limit (--max-states): nothing is proven")
    for f in report.failures:
        lines.append(f"{f.kind}: {f.message}")
        lines.append("counterexample play:")
        lines.append(play_text(f.play))
    return "\n".join(lines)


def check_model_state(model: Model, values: Mapping[str, int]) -> State:
    """A checked state of ``model`` (helper for callers that build inputs by hand)."""
    return make_state(model, values)
