"""The judge of a controller: does a Mealy machine win an ADLnE model's game, by the reference semantics?

Independent of the BDD code: the machine is handed to ``planners verify``'s checker
(``planners.runtime.verify``), which explores the product of the machine with the game of
``adlne.semantics`` explicitly. The machine wins when, from every initial state, every move it
makes is enabled, it answers every next state the environment can produce, no move lets the
environment break a ``Guarantee``, and no reachable cycle that meets every ``Fairness`` avoids a
``Goal`` for ever.

``spec_machine_wins`` judges a machine against a ``GR1Spec`` (a Slugs file, a grid game) the same
way, on the formulas themselves (``adlne.expr.holds``) with the turn model of
``tests/explicit_gr1.py``: from every initial input valuation the machine's outputs satisfy
``SYS_INIT``; after every move the environment may make (``ENV_TRANS``) the machine answers with
outputs that satisfy ``SYS_TRANS``; and no reachable cycle of the product that meets every
``ENV_LIVENESS`` on its transitions misses a ``SYS_LIVENESS`` on all of them.
"""

from __future__ import annotations

from itertools import product
from typing import Any, Callable, Hashable, Mapping

from adlne.expr import conj, holds
from adlne.gr1spec import GR1Spec
from adlne.model import Model
from planners.runtime.verify import Actions, verify

Choice = dict[str, "str | None"]


class MachineExplorer:
    """A ``minimize.MealyMachine`` as the checker asks it: memory is the machine's state (the
    checker's product keys a node by state, answer and memory, so a merged memory state entered
    with other outputs is a node of its own)."""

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


def spec_machine_wins(spec: GR1Spec, machine: Any, limit: int = 500_000) -> str | None:
    """None when ``machine`` (inputs and outputs named as ``spec``'s variables) wins ``spec``'s game."""
    ins = [v.name for v in spec.inputs]
    names = ins + [v.name for v in spec.outputs]
    in_vals = list(product(*(range(v.lo, v.hi + 1) for v in spec.inputs)))
    env_init, sys_init = conj(*(p.formula for p in spec.env_init)), conj(*(p.formula for p in spec.sys_init))
    env_trans, sys_trans = conj(*(p.formula for p in spec.env_trans)), conj(*(p.formula for p in spec.sys_trans))
    goals = [p.formula for p in spec.sys_liveness] or [conj()]
    assumptions = [p.formula for p in spec.env_liveness] or [conj()]

    def answer(q: int, x: tuple[int, ...]) -> tuple[tuple[int, ...], int] | None:
        found = machine.step(q, dict(zip(ins, x)))
        if found is None:
            return None
        outs, nxt = found
        return x + tuple(outs[n] for n in names[len(ins):]), nxt

    index: dict[tuple[tuple[int, ...], int], int] = {}
    work: list[tuple[tuple[int, ...], int]] = []
    for x in in_vals:
        if holds(env_init, dict(zip(ins, x))):
            got = answer(machine.start, x)
            if got is None:
                return f"the machine has no move: no initial outputs for inputs {x}"
            if not holds(sys_init, dict(zip(names, got[0]))):
                return f"the initial state {got[0]} breaks SYS_INIT"
            if got not in index:
                index[got] = len(work)
                work.append(got)
    edges: list[list[tuple[int, int]]] = []       # per product state: (successor, label bits)
    for v, q in work:
        if len(work) > limit:
            return f"more than {limit} product states"
        cur = dict(zip(names, v))
        out = []
        for x in in_vals:
            if not holds(env_trans, cur, dict(zip(ins, x))):
                continue
            got = answer(q, x)
            if got is None:
                return f"the machine has no move: memory state {q}, state {v}, next inputs {x}"
            nxt = dict(zip(names, got[0]))
            if not holds(sys_trans, cur, nxt):
                return f"memory state {q}: the move {v} -> {got[0]} breaks SYS_TRANS"
            label = sum(1 << j for j, g in enumerate(goals) if holds(g, cur, nxt))
            label |= sum(1 << (len(goals) + i) for i, a in enumerate(assumptions) if holds(a, cur, nxt))
            if got not in index:
                index[got] = len(work)
                work.append(got)
            out.append((index[got], label))
        edges.append(out)
    return _fair_cycle(edges, len(goals), len(assumptions))


def _fair_cycle(edges: list[list[tuple[int, int]]], goals: int, assumptions: int) -> str | None:
    """A goal that some reachable cycle meeting every assumption avoids for ever, or None.

    Per goal ``j``: drop the edges that meet it; a strongly connected component of what is left
    whose inner edges meet every assumption holds such a cycle (generalised Buechi emptiness)."""
    every = ((1 << assumptions) - 1) << goals
    for j in range(goals):
        kept = [[(w, lab) for w, lab in out if not lab >> j & 1] for out in edges]
        comp = _components(kept)
        seen: dict[int, int] = {}
        for v, out in enumerate(kept):
            for w, lab in out:
                if comp[v] == comp[w]:
                    seen[comp[v]] = seen.get(comp[v], 0) | lab
        if any(bits & every == every for bits in seen.values()):
            return f"a fair cycle avoids SYS_LIVENESS {j + 1} for ever"
    return None


def _components(edges: list[list[tuple[int, int]]]) -> list[int]:
    """Tarjan's strongly connected components, iteratively: the component of each vertex."""
    n = len(edges)
    low, num, comp = [0] * n, [-1] * n, [-1] * n
    stack: list[int] = []
    counter = count = 0
    for root in range(n):
        if num[root] >= 0:
            continue
        call = [(root, 0)]
        num[root] = low[root] = counter
        counter += 1
        stack.append(root)
        while call:
            v, i = call[-1]
            if i < len(edges[v]):
                call[-1] = (v, i + 1)
                w = edges[v][i][0]
                if num[w] < 0:
                    num[w] = low[w] = counter
                    counter += 1
                    stack.append(w)
                    call.append((w, 0))
                elif comp[w] < 0:
                    low[v] = min(low[v], num[w])
                continue
            call.pop()
            if call:
                u = call[-1][0]
                low[u] = min(low[u], low[v])
            if low[v] == num[v]:
                while True:
                    w = stack.pop()
                    comp[w] = count
                    if w == v:
                        break
                count += 1
    return comp
