"""The static variable order: hub variables first, the others placed by the FORCE heuristic.

Each formula of the specification is a hyperedge over the variables it reads; hyperedges over
more than a third of the variables (frame conditions list every variable) carry no locality
and are left out. A hub, a variable that shares a formula with at least half of the others
(for ADLnE games the action variable and the robot's position), goes on top: below it each
branch is a small relation (with the action variable at the bottom, sets must remember at its
bits every state bit some precondition reads). The others are ordered by FORCE (F. A. Aloul,
I. L. Markov, K. A. Sakallah, "FORCE: a fast and easy-to-implement variable-ordering
heuristic", GLSVLSI 2003): variables move to the mean centre of gravity of their hyperedges
until the total span stops shrinking. Both start from the order of decreasing degree.
"""

from __future__ import annotations

from adlne.expr import Cmp, var_refs, walk
from adlne.gr1spec import GR1Spec


def _span(edges: list[frozenset[str]], pos: dict[str, int]) -> int:
    return sum(max(pos[v] for v in e) - min(pos[v] for v in e) for e in edges)


def force_order(names: list[str], edges: list[frozenset[str]], rounds: int = 40) -> list[str]:
    """FORCE: repeatedly sort variables by the mean centre of gravity of their hyperedges."""
    if not edges:
        return list(names)
    pos = {v: i for i, v in enumerate(names)}
    touching: dict[str, list[int]] = {v: [] for v in names}
    for k, e in enumerate(edges):
        for v in e:
            touching[v].append(k)
    best, best_span = list(names), _span(edges, pos)
    stale = 0
    for _ in range(rounds):
        cog = [sum(pos[v] for v in e) / len(e) for e in edges]
        score = {v: (sum(cog[k] for k in touching[v]) / len(touching[v]) if touching[v] else pos[v])
                 for v in names}
        order = sorted(names, key=lambda v: (score[v], pos[v]))
        pos = {v: i for i, v in enumerate(order)}
        span = _span(edges, pos)
        if span < best_span:
            best, best_span, stale = order, span, 0
        else:
            stale += 1
            if stale >= 4:
                break
    return best


def variable_blocks(spec: GR1Spec, heuristic: bool = True, max_block: int = 4) -> list[list[str]]:
    """The order as blocks: integer variables compared with each other share a block.

    A block's bits are interleaved by significance (bit k of every member, most significant
    first), which keeps ``x = y``, ``x < y`` and ``x' = y + c`` linear in size.
    """
    order = variable_order(spec, heuristic)
    import os
    if not heuristic or os.environ.get("GR1_NOBLOCK"):
        return [[v] for v in order]
    ints = {v.name for v in spec.variables if not v.is_bool and v.hi - v.lo >= 2}
    parent = {v: v for v in ints}

    def find(v: str) -> str:
        while parent[v] != v:
            parent[v] = parent[parent[v]]
            v = parent[v]
        return v

    size = {v: 1 for v in ints}
    for parts in (spec.env_trans, spec.sys_trans, spec.env_init, spec.sys_init,
                  spec.env_liveness, spec.sys_liveness):
        for p in parts:
            for node in walk(p.formula):
                if isinstance(node, Cmp):
                    names = sorted({r.name for r in var_refs(node)} & ints)
                    for a, b in zip(names, names[1:]):
                        ra, rb = find(a), find(b)
                        if ra != rb and size[ra] + size[rb] <= max_block:
                            parent[rb] = ra
                            size[ra] += size[rb]
    blocks: list[list[str]] = []
    placed: dict[str, int] = {}
    for v in order:
        root = find(v) if v in ints else v
        if root in placed:
            blocks[placed[root]].append(v)
        else:
            placed[root] = len(blocks)
            blocks.append([v])
    return blocks


def variable_order(spec: GR1Spec, heuristic: bool = True) -> list[str]:
    """Variable names, top of the BDD order first."""
    outputs = [v.name for v in spec.outputs]
    inputs = [v.name for v in spec.inputs]
    import os
    if os.environ.get("GR1_ORDER"):
        return os.environ["GR1_ORDER"].split(",")
    if not heuristic:
        return outputs + inputs
    names = outputs + inputs
    known = {v.name for v in spec.variables if v.hi > v.lo}
    limit = max(3, len(known) // 3)
    edges: list[frozenset[str]] = []
    for parts in (spec.env_init, spec.sys_init, spec.env_trans, spec.sys_trans,
                  spec.env_liveness, spec.sys_liveness):
        for p in parts:
            vs = frozenset(r.name for r in var_refs(p.formula)) & known
            if 2 <= len(vs) <= limit:
                edges.append(vs)
            for node in walk(p.formula):
                if isinstance(node, Cmp):
                    pair = frozenset(r.name for r in var_refs(node)) & known
                    if len(pair) >= 2:
                        edges.extend((pair, pair))
    degree = {v: sum(v in e for e in edges) for v in names}
    near: dict[str, set[str]] = {v: set() for v in names}
    for e in edges:
        for v in e:
            near[v] |= e - {v}
    hubs = sorted((v for v in outputs if v in known and 2 * len(near[v]) >= len(known) - 1),
                  key=lambda v: -degree[v])
    rest = sorted((v for v in names if v in known and v not in hubs), key=lambda v: -degree[v])
    inner = [e - set(hubs) for e in edges]
    inner = [e for e in inner if len(e) >= 2]
    constants = [v for v in names if v not in known]
    starts = [rest, [v for v in names if v in rest]]
    results = [force_order(st, inner) for st in starts]
    best = min(results, key=lambda o: _span(inner, {v: i for i, v in enumerate(o)}) if inner else 0)
    return hubs + best + constants
