"""The static variable order: hub outputs first, the others placed by the FORCE heuristic.

Each formula of the specification is a hyperedge over the variables it reads, and each
comparison between variables a heavier one; hyperedges over more than a third of the variables
(frame conditions list every variable) carry no locality and are left out. A hub, an output
that shares a formula (any formula, frame conditions included) with at least half of the others (for ADLnE games the action variable),
goes on top: below it each branch is a small relation (with the action variable at the bottom,
sets must remember at its bits every state bit some precondition reads). The others are ordered
by FORCE (F. A. Aloul, I. L. Markov, K. A. Sakallah, "FORCE: a fast and easy-to-implement
variable-ordering heuristic", GLSVLSI 2003): variables move to the mean centre of gravity of
their hyperedges until the total span stops shrinking. Finally integer variables with the same
domain that share a formula become one block with interleaved bits. Booleans that share no
hyperedge with the others (``_loose_flags``) go right below the hub outputs. Measured on the benchmarks
(``benchmarks/gr1_bench.py``): with the action variable last the vault needs a million nodes
where this order needs thousands; the grid game runs five times faster with its three
coordinates interleaved.
"""

from __future__ import annotations

from typing import Any, Iterator

from adlne.expr import Cmp, Const, Var, children
from adlne.gr1spec import GR1Spec
from adlne.limits import Deadline


def _nodes(f: Any) -> Iterator[Any]:
    """Every node of a formula once (formulas read from Slugs files may share sub-trees)."""
    seen: set[int] = set()
    stack = [f]
    while stack:
        n = stack.pop()
        if id(n) in seen:
            continue
        seen.add(id(n))
        yield n
        stack.extend(children(n))


def _names(f: Any) -> frozenset[str]:
    return frozenset(n.name for n in _nodes(f) if isinstance(n, Var))


def _reads(f: Any, known: dict[int, frozenset[str]] | None = None) -> tuple[frozenset[str], list[frozenset[str]]]:
    """A formula's variables and those of each of its comparisons, in one walk over its nodes
    (``known``: each comparison's variables by node, for comparisons that formulas share, such as
    the frames' ``x' = x`` of ``adlne.translate_gr1``)."""
    known = {} if known is None else known
    names: set[str] = set()
    comparisons: list[frozenset[str]] = []
    seen: set[int] = set()
    stack = [f]
    while stack:
        n = stack.pop()
        if id(n) in seen:
            continue
        seen.add(id(n))
        if isinstance(n, Var):
            names.add(n.name)
        elif isinstance(n, Cmp):
            inner = known.get(id(n))
            if inner is None:
                if isinstance(n.left, Var) and isinstance(n.right, (Var, Const)):   # most comparisons
                    inner = frozenset((n.left.name, n.right.name) if isinstance(n.right, Var) else (n.left.name,))
                else:
                    inner = _names(n)            # an integer expression: small
                known[id(n)] = inner
            names |= inner
            comparisons.append(inner)
        else:
            stack.extend(children(n))
    return frozenset(names), comparisons


def _formula_edges(spec: GR1Spec, deadline: Deadline | None = None) -> list[tuple[frozenset[str], list[frozenset[str]]]]:
    """For every formula of the specification: its variables and those of each of its comparisons."""
    out = []
    known: dict[int, frozenset[str]] = {}          # the spec holds the nodes while this runs
    for parts in (spec.env_init, spec.sys_init, spec.env_trans, spec.sys_trans,
                  spec.env_liveness, spec.sys_liveness):
        for p in parts:
            if deadline is not None:
                deadline.check("gr1 variable order")
            out.append(_reads(p.formula, known))
    return out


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


def variable_blocks(spec: GR1Spec, heuristic: bool = True, deadline: Deadline | None = None) -> list[list[str]]:
    """The order as blocks: integer variables with the same domain that share a formula.

    A block's bits are interleaved by significance (bit k of every member, most significant
    first): a grid position and an obstacle row on the same range then compare, add and stay
    equal in linear size.
    """
    edges = _formula_edges(spec, deadline) if heuristic else []
    order = variable_order(spec, heuristic, edges)
    if not heuristic:
        return [[v] for v in order]
    dom = {v.name: (v.lo, v.hi) for v in spec.variables if not v.is_bool and v.hi - v.lo >= 2}
    parent = {v: v for v in dom}

    def find(v: str) -> str:
        while parent[v] != v:
            parent[v] = parent[parent[v]]
            v = parent[v]
        return v

    for formula_names, _ in edges:
        names = formula_names & set(dom)
        if len(names) > 4:
            continue
        for a in names:
            for b in names:
                if a < b and dom[a] == dom[b]:
                    parent[find(b)] = find(a)
    blocks: list[list[str]] = []
    placed: dict[str, int] = {}
    for v in order:
        root = find(v) if v in dom else v
        if root in placed:
            blocks[placed[root]].append(v)
        else:
            placed[root] = len(blocks)
            blocks.append([v])
    return blocks


def _global_variables(edges: list[frozenset[str]], candidates: set[str]) -> list[str]:
    """Variables in at least half of the hyperedges (the vault's ``battery_low``), most frequent first.

    Such a variable is read next to everything, so it carries no locality; left among the
    others it drags every hyperedge's span to itself and FORCE keeps, say, each cabinet's
    ``at_cabinet`` far from its ``surveyed``. On top, like the hub outputs, it costs nothing.
    """
    if len(edges) < 8:
        return []
    count = {v: sum(v in e for e in edges) for v in candidates}
    return sorted((v for v, k in count.items() if 2 * k >= len(edges)), key=lambda v: (-count[v], v))


def variable_order(spec: GR1Spec, heuristic: bool = True,
                   edges: list[tuple[frozenset[str], list[frozenset[str]]]] | None = None) -> list[str]:
    """Variable names, top of the BDD order first."""
    outputs = [v.name for v in spec.outputs]
    inputs = [v.name for v in spec.inputs]
    if not heuristic:
        return outputs + inputs
    names = outputs + inputs
    known = {v.name for v in spec.variables if v.hi > v.lo}
    limit = max(3, len(known) // 3)
    hyper: list[frozenset[str]] = []
    for formula_names, comparisons in (edges if edges is not None else _formula_edges(spec)):
        vs = formula_names & known
        if 2 <= len(vs) <= limit:
            hyper.append(vs)
        for read in comparisons:
            pair = read & known
            if len(pair) >= 2:
                hyper.extend((pair, pair))
    degree = {v: sum(v in e for e in hyper) for v in names}
    near: dict[str, set[str]] = {v: set() for v in outputs}     # only the outputs can be hubs
    for formula_names, _ in (edges if edges is not None else _formula_edges(spec)):
        vs = formula_names & known                # every formula counts here, frames included
        for v in vs & near.keys():
            near[v] |= vs
    hubs = sorted((v for v in outputs if v in known and 2 * len(near[v] - {v}) >= len(known) - 1),
                  key=lambda v: -degree[v])
    inner = [e - set(hubs) for e in hyper]
    inner = [e for e in inner if len(e) >= 2]
    outputs_hubs = list(hubs)
    hubs += _global_variables(inner, known - set(hubs))
    inner = [e - set(hubs) for e in inner]
    inner = [e for e in inner if len(e) >= 2]
    rest = sorted((v for v in names if v in known and v not in hubs), key=lambda v: -degree[v])
    constants = [v for v in names if v not in known]
    starts = [rest, [v for v in names if v in rest]]
    results = [force_order(st, inner) for st in starts]
    best = min(results, key=lambda o: _span(inner, {v: i for i, v in enumerate(o)}) if inner else 0)
    flags = _loose_flags(spec, best, inner)
    globals_ = [v for v in hubs if v not in outputs_hubs]
    return outputs_hubs + flags + globals_ + [v for v in best if v not in flags] + constants


def _loose_flags(spec: GR1Spec, order: list[str], inner: list[frozenset[str]]) -> list[str]:
    """The booleans in no hyperedge with another non-hub variable (in ``order``'s order).

    Such a flag (dynamic navigation's ``taskNDone``, a door) meets the other variables only
    through a hub: its preconditions and effects read the action. FORCE has nothing to place
    it by and leaves it where it started, often below the variables whose sets it splits.
    Right below the hub outputs, each valuation of the flags selects its own sub-diagram over
    the coupled variables, as the action's valuations do. Measured (CPU in process, the
    warm-up on): dynamic navigation 3.8-3.9 -> 3.2-3.4 s, 5.6-5.7 -> 2.2 s with ``reorder=off``;
    the vault (N = 100) 4.2 / 3.8 s and basicEvasion 8.8 / 8.1 s (no loss, the same
    strategies); the grid and the switching cases have no such flag (their order is unchanged).
    """
    linked = set().union(*inner) if inner else set()
    two_valued = {v.name for v in spec.variables if v.hi - v.lo == 1}
    return [v for v in order if v in two_valued and v not in linked]
