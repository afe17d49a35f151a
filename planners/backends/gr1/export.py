"""The explicit automaton of a strategy and its exports: Slugs' JSON shape and Graphviz DOT.

The automaton holds every state reachable under the strategy from the winning initial states,
numbered as Slugs' ``--explicitStrategy --jsonOutput`` numbers them: initial states first, then
breadth first, successors in Slugs' variable order (0 before 1, least significant bit first).
The JSON is ``{"version": 0, "slugs": "0.0.1", "variables": [...], "nodes": {"0": {"rank": GOAL,
"state": [BITS], "trans": [IDS]}}}`` with Slugs' bit names (``x@0.lo.hi``, ``x@1``, ...).
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Sequence

from adlne.errors import BackendError
from adlne.limits import Deadline

from .strategy import Strategy, StrategyError, slugs_state_order


#: Widest node key (state bits and goal index) numbered in ``numpy`` (int64); wider ones in Python.
BULK_BITS = 62
#: Fewest states numbered in ``numpy`` (below, importing it costs more than it saves).
BULK_STATES = 2000
#: Widest (source, target) key pair walked and sorted as one int64 (wider: rows, then sorted keys).
PACKED_BITS = 62
#: Widest node key whose targets are found by a table over all keys (``_ranks``; 4 MB at 20 bits).
DENSE_BITS = 20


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
    nodes: Sequence[AutomatonNode]
    initial: int                 # the first ``initial`` nodes are the initial states


class NodeColumns(Sequence[AutomatonNode]):
    """The nodes of a big automaton held as columns (state integers, goals, each variable's
    values, successors as one flat list with bounds); an ``AutomatonNode`` is made when it is read.

    Building 20,000 node objects took as long as enumerating the edges; the JSON writer reads
    the columns directly (``slugs_json_text``)."""

    def __init__(self, names: tuple[str, ...], width: int, states: list[int], goals: list[int],
                 columns: list[list[int]], targets: list[int], bounds: list[int]):
        self.names, self.width = names, width
        self.states, self.goals, self.columns = states, goals, columns
        self.targets, self.bounds = targets, bounds

    def __len__(self) -> int:
        return len(self.states)

    def __getitem__(self, i: Any) -> Any:
        if isinstance(i, slice):
            return tuple(self[k] for k in range(*i.indices(len(self))))
        if i < 0:
            i += len(self)
        if not 0 <= i < len(self):
            raise IndexError("automaton node index out of range")
        text = format(self.states[i], f"0{self.width}b") if self.width else ""
        return AutomatonNode(i, self.goals[i], tuple(zip(self.names, (c[i] for c in self.columns))),
                             tuple(map(int, text)), tuple(self.targets[self.bounds[i]:self.bounds[i + 1]]))

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Sequence):
            return NotImplemented
        return len(self) == len(other) and all(a == b for a, b in zip(self, other))

    __hash__ = None  # type: ignore[assignment]

    def json_lines(self) -> list[str]:
        """Each node as ``"ID": {"rank": .., "state": [..], "trans": [..]}`` (``json.dumps``'s text).

        The texts of all states' bits and of all targets are made at once as ``numpy`` arrays of
        characters (``_decimal_text``) and sliced per node: formatting each node's bits and
        targets in Python took 60-70 ms on switching case 9's 19,528 nodes and 232,000 targets,
        more than building the automaton."""
        import numpy as np

        w, count = self.width, len(self.states)
        size = 3 * w - 2 if w else 0                          # "b, b, .., b"
        bits = ""
        if w and count:
            states = np.array(self.states, dtype=np.int64)
            chars = np.full((count, size), ord(" "), dtype=np.uint8)
            chars[:, 0::3] = ((states[:, None] >> np.arange(w - 1, -1, -1, dtype=np.int64)) & 1) + ord("0")
            chars[:, 1::3] = ord(",")
            bits = chars.tobytes().decode("ascii")
        text, at = _decimal_text(np.array(self.targets, dtype=np.int64))
        bounds = np.array(self.bounds, dtype=np.int64)
        lo = at[bounds[:-1]]
        hi = np.where(bounds[1:] > bounds[:-1], at[bounds[1:]] - 2, lo)   # without the last ", "
        return [f'"{i}": {{"rank": {g}, "state": [{bits[i * size:(i + 1) * size]}], "trans": [{text[a:b]}]}}'
                for i, (g, a, b) in enumerate(zip(self.goals, lo.tolist(), hi.tolist()))]


def _decimal_text(values: Any) -> tuple[str, Any]:
    """``"v0, v1, .., vk, "`` for non-negative int64 ``values`` and where each value's text
    starts (one more for the end): the digits written into one array of characters a decimal
    place at a time (``str`` per value took most of the JSON's time)."""
    import numpy as np

    digits = np.searchsorted(10 ** np.arange(1, 19, dtype=np.int64), values, side="right") + 1
    at = np.zeros(len(values) + 1, dtype=np.int64)
    np.cumsum(digits + 2, out=at[1:])
    total = int(at[-1])
    chars = np.full(total + 1, ord(" "), dtype=np.uint8)       # the last one takes the digits a value lacks
    chars[at[1:] - 2] = ord(",")
    last = at[:-1] + digits - 1                                 # where each value's last digit goes
    rest = values.copy()
    for k in range(int(digits.max()) if len(values) else 0):   # the k-th digit from the right
        chars[np.where(digits > k, last - k, total)] = rest % 10 + ord("0")
        rest //= 10
    return chars[:total].tobytes().decode("ascii"), at


def build_automaton(strategy: Strategy, max_states: int = 100_000, deadline: Deadline | None = None) -> Automaton:
    """Enumerate the automaton breadth first, as Slugs does; refuse beyond ``max_states``.

    The reachable states are found symbolically (``Strategy.reachable``), then every transition
    of every goal is enumerated in bulk (no cofactor per state) and the states are numbered
    breadth first from the initial ones: in ``numpy`` (``_breadth_first_bulk``) from
    ``BULK_STATES`` states on, by a queue over Python integers (``_breadth_first_queue``) below
    that or when a node key is wider than ``BULK_BITS``. Both give the same automaton.
    """
    deadline = deadline or Deadline.never()
    g = strategy.game
    cur_order = slugs_state_order(g)
    nxt_order = slugs_state_order(g, primed=True)
    n = len(cur_order)
    reached = strategy.reachable(deadline)       # searched and counted once per strategy
    total = strategy.size(deadline)
    if total > max_states:
        raise StrategyError(f"the strategy automaton has more than {max_states} states ({total})")
    if n + len(g.goals).bit_length() <= BULK_BITS and total >= BULK_STATES:
        return _breadth_first_bulk(strategy, reached, cur_order, nxt_order, deadline)
    order, trans, initial = _breadth_first_queue(strategy, reached, cur_order, nxt_order, deadline)
    return _automaton(g.enc, order, trans, n, initial)


def _breadth_first_queue(strategy: Strategy, reached: list[Any], cur_order: tuple[str, ...],
                         nxt_order: tuple[str, ...], deadline: Deadline
                         ) -> tuple[list[tuple[int, int]], list[tuple[int, ...]], int]:
    """The nodes ``(state, goal)`` in breadth-first order, their successors' ids, the initial count."""
    mgr = strategy.game.mgr
    m = len(strategy.game.goals)
    n = len(cur_order)
    successors = _transitions(strategy, reached, cur_order + nxt_order, n, deadline)
    inits = sorted(mgr.minterms(strategy.initial_states(), cur_order))
    order = [s * m for s in inits]            # a node is state * m + goal
    ids = {key: k for k, key in enumerate(order)}
    trans: list[tuple[int, ...]] = []
    for key in order:                          # grows while it is read: breadth first
        if len(trans) % 4096 == 0:
            deadline.check("gr1 automaton")
        out = []
        for nxt in sorted(successors[key % m].get(key // m, ())):
            ident = ids.get(nxt)
            if ident is None:
                ident = ids[nxt] = len(order)
                order.append(nxt)
            out.append(ident)
        trans.append(tuple(out))
    return [divmod(key, m) for key in order], trans, len(inits)


def _breadth_first_bulk(strategy: Strategy, reached: list[Any], cur_order: tuple[str, ...],
                        nxt_order: tuple[str, ...], deadline: Deadline
                        ) -> tuple[list[tuple[int, int]], list[tuple[int, ...]], int]:
    """The numbering of ``_breadth_first_queue``, in ``numpy``, a layer at a time.

    A node is ``state << g | goal`` (``g`` bits for the goals: the order of ``(state, goal)``); the
    edges of every goal come as one array of packed (source, target) keys (``joined_minterm_keys``:
    the walk down the relations' diagrams split at one level, each node met there walked once),
    sorted by source and then target (a node's successors in increasing key order, as the queue
    reads them). The queue numbers the nodes of each breadth-first layer in the order they first
    occur among the successors of the layer before, which is what one step of the loop does.
    """
    import numpy as np

    mgr = strategy.game.mgr
    steps = strategy.steps
    m = len(steps)
    g = (m - 1).bit_length()                  # a node key is state << g | goal: the order of (state, goal)
    n = len(cur_order)
    width = n + g
    deadline.check("gr1 automaton")
    roots = [reached[j] & rel for j, row in enumerate(steps) for rel in row]
    which = [(j, k) for j, row in enumerate(steps) for k in range(len(row))]
    src = dst = packed = None
    if 2 * width <= PACKED_BITS:              # every edge as its packed (source, target) key pair at once
        weights = {b: 1 << (width + g + n - 1 - i) for i, b in enumerate(cur_order)}
        weights.update({b: 1 << (g + n - 1 - i) for i, b in enumerate(nxt_order)})
        packed = mgr.joined_minterm_keys(roots, weights, [(j << width) | k for j, k in which])
    else:
        tag, cur, nxt = mgr.joined_minterm_rows(roots, (cur_order, nxt_order))
        goal_from = np.array([j for j, _ in which] or [0], dtype=np.int64)
        goal_to = np.array([k for _, k in which] or [0], dtype=np.int64)
        src = (cur << g) | goal_from[tag]
        dst = (nxt << g) | goal_to[tag]
    deadline.check("gr1 automaton")
    (_, inits) = mgr.minterm_rows([strategy.initial_states()], (cur_order,))
    init_keys = np.sort(inits) << g
    keys, start, d_idx = _compact_edges(src, dst, init_keys, width, packed)   # node c's edges: start[c]:start[c+1]
    ident = np.full(len(keys), -1, dtype=np.int64)
    frontier = np.searchsorted(keys, init_keys)
    ident[frontier] = np.arange(len(frontier))
    layers, count = [frontier], len(frontier)
    outs, degrees = [], []                    # each layer's edges, its nodes in id order: all edges once
    while len(frontier):
        deadline.check("gr1 automaton")
        lo, hi = start[frontier], start[frontier + 1]
        sizes = hi - lo
        edge = np.repeat(lo - np.cumsum(sizes) + sizes, sizes) + np.arange(int(sizes.sum()))
        seen = d_idx[edge]
        outs.append(seen)
        degrees.append(sizes)
        frontier = _first_occurrences(seen[ident[seen] < 0], len(keys))
        ident[frontier] = np.arange(count, count + len(frontier))
        count += len(frontier)
        layers.append(frontier)
    nodes = np.concatenate(layers)                                 # compact indices in id order
    targets = ident[np.concatenate(outs)].tolist()
    bounds = np.concatenate(([0], np.cumsum(np.concatenate(degrees)))).tolist()
    node_keys = keys[nodes]
    states = node_keys >> g
    everything = strategy.game.enc.inputs + strategy.game.enc.outputs
    columns = _value_columns(everything, states, len(cur_order))
    return Automaton(tuple(name for v in everything for name in v.slugs_bits()),
                     NodeColumns(tuple(v.name for v in everything), len(cur_order), states.tolist(),
                                 (node_keys & ((1 << g) - 1)).tolist(), columns, targets, bounds), len(init_keys))


def _compact_edges(src: Any, dst: Any, init_keys: Any, width: int, packed: Any = None) -> tuple[Any, Any, Any]:
    """Every node key (sorted), where each node's edges start (one more for the end), and the
    edges' targets as indices into the keys, the edges sorted by source, then target.

    The edges come as ``src``/``dst`` keys of ``width`` bits or, from 31 bits down, as ``packed``
    pairs ``src << width | dst``: one sort of the packed pairs, and the sources' distinct keys are
    all the nodes when every target and initial node has an edge out (a strategy's node always
    has a successor); otherwise all keys are sorted."""
    import numpy as np

    if packed is None and 2 * width <= PACKED_BITS and len(src):
        packed = (src << width) | dst
    if packed is not None:
        packed = np.sort(packed)
        src, dst = packed >> width, packed & ((1 << width) - 1)
    if 2 * width <= PACKED_BITS and len(src):
        first = np.empty(len(src), dtype=bool)
        first[0] = True
        np.not_equal(src[1:], src[:-1], out=first[1:])
        keys = src[first]
        d_idx = _ranks(dst, keys, width)
        i_idx = np.searchsorted(keys, init_keys)
        if d_idx is not None and (keys[np.minimum(i_idx, len(keys) - 1)] == init_keys).all():
            return keys, np.append(np.flatnonzero(first), len(src)), d_idx
    keys = _unique(np.concatenate([src, dst, init_keys]))
    edges = np.sort(np.searchsorted(keys, src) * len(keys) + np.searchsorted(keys, dst))
    s_idx, d_idx = np.divmod(edges, len(keys))
    return keys, np.searchsorted(s_idx, np.arange(len(keys) + 1)), d_idx


def _ranks(values: Any, keys: Any, width: int) -> Any:
    """The index in the sorted ``keys`` of each of ``values`` (keys of ``width`` bits), or None when
    one is not a key: up to ``DENSE_BITS`` by a table over every key (one scatter, one gather;
    ``np.searchsorted`` of two_customer_waiter's 257,000 targets took 11-15 ms, the table under
    1 ms), above by ``np.searchsorted`` (the targets come mostly ascending, sorted within each
    source, and numpy starts each search from the last one's place: on basicEvasion's 2.6 million
    faster than one sort of the targets with their positions)."""
    import numpy as np

    if width <= DENSE_BITS:
        table = np.full(1 << width, -1, dtype=np.int32)
        table[keys] = np.arange(len(keys), dtype=np.int32)
        at = table[values].astype(np.int64)
        return at if not len(at) or at.min() >= 0 else None
    at = np.searchsorted(keys, values)
    return at if (keys[np.minimum(at, len(keys) - 1)] == values).all() else None


def _first_occurrences(values: Any, bound: int) -> Any:
    """The distinct values (below ``bound``) of an int64 array in the order they first occur:
    one sort of the values packed with their positions (``np.unique``'s ``return_index`` sorts
    stably, several times slower on a breadth-first layer)."""
    import numpy as np

    shift = max(len(values), 1).bit_length()
    if not len(values) or max(bound, 1).bit_length() + shift > 62:
        _, first = np.unique(values, return_index=True)
        return values[np.sort(first)]
    packed = np.sort((values << shift) | np.arange(len(values), dtype=np.int64))
    ordered = packed >> shift
    first = np.empty(len(ordered), dtype=bool)
    first[0] = True
    np.not_equal(ordered[1:], ordered[:-1], out=first[1:])
    return values[np.sort(packed[first] & ((1 << shift) - 1))]


def _unique(a: Any) -> Any:
    """The sorted distinct values of an int64 array (``np.unique`` without its ``numpy.ma`` import)."""
    import numpy as np

    a = np.sort(a)
    if len(a) == 0:
        return a
    keep = np.empty(len(a), dtype=bool)
    keep[0] = True
    np.not_equal(a[1:], a[:-1], out=keep[1:])
    return a[keep]


def _value_columns(everything: Any, states: Any, n: int) -> list[list[int]]:
    """Each variable's values over the states (ints of ``n`` Slugs bits, the first most significant)."""
    import numpy as np

    columns, pos = [], 0
    for v in everything:                       # a variable's Slugs bits, least significant first
        value = np.zeros(len(states), dtype=np.int64)
        for k in range(v.width):
            value |= ((states >> (n - 1 - pos - k)) & 1) << k
        columns.append((v.lo + value).tolist())
        pos += v.width
    return columns


def _transitions(strategy: Strategy, reached: list[Any], bits: tuple[str, ...], n: int,
                 deadline: Deadline) -> list[dict[int, list[int]]]:
    """Per goal ``j``: state -> its successors as ``next state * m + next goal``, in bulk."""
    mgr = strategy.game.mgr
    steps = strategy.steps
    m = len(steps)
    mask = (1 << n) - 1
    out: list[dict[int, list[int]]] = [{} for _ in range(m)]
    for j, row in enumerate(steps):
        succ = out[j]
        for k, rel in enumerate(row):
            deadline.check("gr1 automaton")
            for t in mgr.minterms(reached[j] & rel, bits):
                s = t >> n
                lst = succ.get(s)
                if lst is None:
                    lst = succ[s] = []
                lst.append((t & mask) * m + k)
    return out


def _automaton(enc: Any, order: list[tuple[int, int]], trans: list[tuple[int, ...]], n: int,
               initial: int) -> Automaton:
    """The nodes of a small automaton: each state's bits (Slugs' order) and variable values."""
    everything = enc.inputs + enc.outputs
    names = [v.name for v in everything]
    spans, pos = [], 0                         # per variable: its Slugs bits' positions, LSB first
    for v in everything:
        spans.append((v.lo, pos, pos + v.width))
        pos += v.width
    nodes = []
    for ident, ((s, goal), succ) in enumerate(zip(order, trans)):
        text = format(s, f"0{n}b") if n else ""
        values = tuple(lo + (int(text[a:b][::-1], 2) if b > a else 0) for lo, a, b in spans)
        nodes.append(AutomatonNode(ident, goal, tuple(zip(names, values)), tuple(map(int, text)), succ))
    slugs_names = tuple(name for v in everything for name in v.slugs_bits())
    return Automaton(slugs_names, tuple(nodes), initial)


def to_slugs_json(aut: Automaton) -> dict[str, Any]:
    """The automaton in the shape of Slugs' ``--explicitStrategy --jsonOutput``."""
    return {"version": 0, "slugs": "0.0.1", "variables": list(aut.variables),
            "nodes": {str(n.id): {"rank": n.goal, "state": list(n.bits), "trans": list(n.successors)}
                      for n in aut.nodes}}


def slugs_json_text(aut: Automaton) -> str:
    """``to_slugs_json`` as text, one node per line (``json.dumps`` with ``indent`` is pure Python
    and took longer than building the automaton; each line here goes through the C encoder)."""
    head = {k: v for k, v in to_slugs_json(Automaton(aut.variables, (), aut.initial)).items() if k != "nodes"}
    lines = [json.dumps(head)[:-1] + ', "nodes": {']
    if isinstance(aut.nodes, NodeColumns):
        body = aut.nodes.json_lines()
    else:
        body = [f'"{n.id}": ' + json.dumps({"rank": n.goal, "state": list(n.bits), "trans": list(n.successors)})
                for n in aut.nodes]
    if body:
        lines.append(",\n".join(body))
    lines.append("}}")
    return "\n".join(lines) + "\n"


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


def write_exports(strategy: Strategy, json_path: str, dot_path: str, max_states: int,
                  deadline: Deadline | None = None, aut: Automaton | None = None) -> Automaton:
    """Build the automaton once (unless given) and write the requested files."""
    if aut is None:
        aut = build_automaton(strategy, max_states, deadline)
    try:
        if json_path:
            Path(json_path).write_text(slugs_json_text(aut), encoding="utf-8")
        if dot_path:
            Path(dot_path).write_text(to_dot(aut, strategy), encoding="utf-8")
    except OSError as exc:
        raise BackendError(f"cannot write the strategy: {exc}") from None
    return aut
