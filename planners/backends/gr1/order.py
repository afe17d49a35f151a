"""The static variable order: outputs first, then inputs placed by the FORCE heuristic.

Outputs (for ADLnE games the action variables) go on top: every transition formula branches on
them, and below them each branch is a small relation over the state (with outputs at the
bottom the sets must remember, at the action bits, every state bit some precondition reads).
Inputs are ordered by FORCE (F. A. Aloul, I. L. Markov, K. A. Sakallah, "FORCE: a fast and
easy-to-implement variable-ordering heuristic", GLSVLSI 2003): each formula is a hyperedge over
the variables it reads; variables move to the mean centre of gravity of their hyperedges until
the total span stops shrinking. Hyperedges over more than half the inputs (frame conditions
list every variable) carry no locality and are left out.
"""

from __future__ import annotations

from adlne.expr import var_refs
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


def variable_order(spec: GR1Spec, heuristic: bool = True) -> list[str]:
    """Variable names, top of the BDD order first: the outputs, then the inputs."""
    outputs = [v.name for v in spec.outputs]
    inputs = [v.name for v in spec.inputs]
    if not heuristic or len(inputs) < 3:
        return outputs + inputs
    import os
    if os.environ.get("GR1_FORCE_ALL"):
        inputs = outputs + inputs
        outputs = []
    known = set(inputs)
    limit = max(2, len(inputs) // 2)
    edges: list[frozenset[str]] = []
    for parts in (spec.env_init, spec.sys_init, spec.env_trans, spec.sys_trans,
                  spec.env_liveness, spec.sys_liveness):
        for p in parts:
            vs = frozenset(r.name for r in var_refs(p.formula)) & known
            if 2 <= len(vs) <= limit:
                edges.append(vs)
    return outputs + force_order(inputs, edges)
