"""The explicit automaton of a strategy and its exports: Slugs' JSON shape and Graphviz DOT.

The automaton holds every state reachable under the strategy from the winning initial states,
numbered as Slugs' ``--explicitStrategy --jsonOutput`` numbers them: initial states first, then
breadth first, successors in Slugs' variable order (0 before 1, least significant bit first).
The JSON is ``{"version": 0, "slugs": "0.0.1", "variables": [...], "nodes": {"0": {"rank": GOAL,
"state": [BITS], "trans": [IDS]}}}`` with Slugs' bit names (``x@0.lo.hi``, ``x@1``, ...).
"""

from __future__ import annotations

import json
from collections import deque
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from adlne.errors import BackendError

from .strategy import Strategy, StrategyError, slugs_state_order


@dataclass(frozen=True)
class AutomatonNode:
    """One state: the goal being pursued, the values of every variable, the successors."""

    id: int
    goal: int
    values: tuple[tuple[str, int], ...]
    bits: tuple[int, ...]
    successors: tuple[int, ...]


@dataclass(frozen=True)
class Automaton:
    """The explicit strategy automaton."""

    variables: tuple[str, ...]   # Slugs bit names, in the order of ``AutomatonNode.bits``
    nodes: tuple[AutomatonNode, ...]
    initial: int                 # the first ``initial`` nodes are the initial states


def build_automaton(strategy: Strategy, max_states: int = 100_000) -> Automaton:
    """Enumerate the automaton breadth first, as Slugs does; refuse beyond ``max_states``."""
    g = strategy.game
    enc, mgr = g.enc, g.mgr
    cur_order = slugs_state_order(g)
    nxt_order = slugs_state_order(g, primed=True)
    everything = enc.inputs + enc.outputs
    steps = strategy.steps
    m = len(g.goals)
    ids: dict[tuple[tuple[int, ...], int], int] = {}
    records: list[list[Any]] = []   # [key bits, goal, successors]
    queue: deque[int] = deque()

    def add(bits: tuple[int, ...], goal: int) -> int:
        key = (bits, goal)
        if key not in ids:
            if len(ids) >= max_states:
                raise StrategyError(f"the strategy automaton has more than {max_states} states")
            ids[key] = len(records)
            records.append([bits, goal, ()])
            queue.append(ids[key])
        return ids[key]

    inits = sorted(tuple(int(a[b]) for b in cur_order)
                   for a in mgr.pick_iter(strategy.initial_states(), enc.cur_bits))
    for bits in inits:
        add(bits, 0)
    while queue:
        n = queue.popleft()
        bits, goal, _ = records[n]
        here = {b: bool(v) for b, v in zip(cur_order, bits)}
        succ = []
        for k in range(m):
            u = mgr.cofactor(steps[goal][k], here)
            for a in mgr.pick_iter(u, enc.next_bits):
                succ.append((tuple(int(a[b]) for b in nxt_order), k))
        succ.sort()
        records[n][2] = tuple(add(s, k) for s, k in succ)
    nodes = []
    for n, (bits, goal, succ) in enumerate(records):
        a = {b: bool(v) for b, v in zip(cur_order, bits)}
        values = enc.decode(a, everything)
        nodes.append(AutomatonNode(n, goal, tuple(values.items()), bits, succ))
    names = tuple(name for v in everything for name in v.slugs_bits())
    return Automaton(names, tuple(nodes), len(inits))


def to_slugs_json(aut: Automaton) -> dict[str, Any]:
    """The automaton in the shape of Slugs' ``--explicitStrategy --jsonOutput``."""
    return {"version": 0, "slugs": "0.0.1", "variables": list(aut.variables),
            "nodes": {str(n.id): {"rank": n.goal, "state": list(n.bits), "trans": list(n.successors)}
                      for n in aut.nodes}}


def to_dot(aut: Automaton, strategy: Strategy) -> str:
    """Graphviz DOT text: one node per state (values, action names, goal), initial states doubled."""
    outputs = {v.name for v in strategy.spec.outputs}
    lines = ["digraph strategy {", '  node [shape=box, fontname="monospace"];']
    for n in aut.nodes:
        parts = []
        for name, value in n.values:
            if name in outputs and strategy.tag_of(name) is not None:
                act = strategy.action_name(name, value)
                parts.append(f"{name}={act or 'idle'}")
            else:
                parts.append(f"{name}={value}")
        label = f"{n.id} (goal {n.goal})\\n" + "\\n".join(parts)
        extra = ", peripheries=2" if n.id < aut.initial else ""
        lines.append(f'  n{n.id} [label="{_escape(label)}"{extra}];')
        for s in n.successors:
            lines.append(f"  n{n.id} -> n{s};")
    lines.append("}")
    return "\n".join(lines) + "\n"


def _escape(text: str) -> str:
    return text.replace('"', '\\"')


def write_exports(strategy: Strategy, json_path: str, dot_path: str, max_states: int) -> Automaton:
    """Build the automaton once and write the requested files."""
    aut = build_automaton(strategy, max_states)
    try:
        if json_path:
            Path(json_path).write_text(json.dumps(to_slugs_json(aut), indent=1) + "\n", encoding="utf-8")
        if dot_path:
            Path(dot_path).write_text(to_dot(aut, strategy), encoding="utf-8")
    except OSError as exc:
        raise BackendError(f"cannot write the strategy: {exc}") from None
    return aut
