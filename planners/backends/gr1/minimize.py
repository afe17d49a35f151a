"""Small controllers: the explicit strategy as a Mealy machine, minimised by bisimulation and don't-cares.

The explicit automaton (``export.build_automaton``) has a state per valuation and goal index,
as Slugs' ``--explicitStrategy`` counts them; but a controller needs to remember far less than
the valuation it has just seen. As a Mealy machine, a node is a memory state; on the next
inputs ``x'`` it answers the outputs ``y'`` of the successor and moves to it. A start state
answers each initial input valuation with one winning initial output valuation (the lowest in
the tie-breaking order of the strategy, as ``Controller`` picks).

``bisimulation_quotient`` computes the coarsest bisimulation of that machine by partition
refinement (Moore's algorithm: split blocks by the signature ``{(x', y', block of the
successor)}`` until nothing splits; each round is linear in the transitions): equivalent memory
states answer every input sequence alike, so the quotient plays the same moves and wins exactly
where the automaton does.

The machine is incompletely specified: a memory state (a valuation ``v`` and a goal) has no
transition on the inputs ``x'`` that ``ENV_TRANS`` forbids after ``v``; those are don't-cares.
``merge_compatible`` then merges memory states greedily, as in the minimisation of incompletely
specified machines (Paull and Unger, "Minimizing the number of states in incompletely specified
sequential switching functions", IRE Trans. Electronic Computers, 1959; exact minimisation is
NP-hard, and A. Abel and J. Reineke, "MeMin: SAT-based exact minimization of incompletely
specified Mealy machines", ICCAD 2015, solve it with SAT, as Strix does): two classes merge when
they answer every input both define with the same outputs and, recursively, successors that
merge too (a union-find with a trail, undone on a conflict). A merged class answers each input
as every member that defines it does, so on every run the environment can produce the merged
machine gives the outputs of the state the automaton would be in: it wins wherever the automaton
does (the tests check each merged machine against the game). ``minimize`` runs both.
"""

from __future__ import annotations

from dataclasses import dataclass
from operator import itemgetter
from typing import Any, Mapping

from adlne.limits import Deadline

from .export import Automaton, NodeColumns


@dataclass(frozen=True)
class MealyMachine:
    """A deterministic Mealy machine: ``transitions[q]`` maps next inputs to (outputs, next state)."""

    inputs: tuple[str, ...]
    outputs: tuple[str, ...]
    start: int
    transitions: tuple[tuple[tuple[tuple[int, ...], tuple[int, ...], int], ...], ...]

    @property
    def states(self) -> int:
        """Memory states: the start state counted only when a move re-enters it (Slugs' automaton
        has no start state; a bisimulation quotient may merge it with the one state it goes to)."""
        reentered = any(n == self.start for row in self.transitions for _, _, n in row)
        return len(self.transitions) - (0 if reentered else 1)

    def step(self, state: int, inputs: Mapping[str, int]) -> tuple[dict[str, int], int] | None:
        """The outputs and the next state for the given inputs; None when the machine has no move."""
        key = tuple(int(inputs[n]) for n in self.inputs)
        for x, y, nxt in self.transitions[state]:
            if x == key:
                return dict(zip(self.outputs, y)), nxt
        return None

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready form."""
        return {"inputs": list(self.inputs), "outputs": list(self.outputs), "start": self.start,
                "states": [[{"inputs": list(x), "outputs": list(y), "next": q} for x, y, q in row]
                           for row in self.transitions]}


def mealy_machine(aut: Automaton, inputs: tuple[str, ...], outputs: tuple[str, ...],
                  choice: tuple[str, ...]) -> MealyMachine:
    """The automaton as a Mealy machine, its state ``len(aut.nodes)`` the start state.

    ``choice`` orders the outputs for picking one initial output valuation per initial input
    valuation (the smallest, as the strategy breaks ties).
    """
    nodes = aut.nodes
    if isinstance(nodes, NodeColumns):          # read the columns, not a node object per state
        column = dict(zip(nodes.names, nodes.columns))
        labels = list(zip(zip(*(column[n] for n in inputs)) if inputs else [()] * len(nodes),
                          zip(*(column[n] for n in outputs)) if outputs else [()] * len(nodes)))
        targets, bounds = nodes.targets, nodes.bounds
        rows = [tuple((*labels[m], m) for m in targets[bounds[i]:bounds[i + 1]]) for i in range(len(nodes))]
    else:
        labels = []                              # per node: (input values, output values)
        for node in nodes:
            values = dict(node.values)
            labels.append((tuple(values[n] for n in inputs), tuple(values[n] for n in outputs)))
        rows = [tuple((*labels[m], m) for m in node.successors) for node in nodes]

    def split(node_id: int) -> tuple[tuple[int, ...], tuple[int, ...]]:
        return labels[node_id]

    first: dict[tuple[int, ...], int] = {}
    for k in range(aut.initial):
        x, _ = split(k)
        values = dict(aut.nodes[k].values)
        rank = tuple(values[n] for n in choice)
        if x not in first or rank < tuple(dict(aut.nodes[first[x]].values)[n] for n in choice):
            first[x] = k
    rows.append(tuple((*split(k), k) for _, k in sorted(first.items())))
    return MealyMachine(inputs, outputs, len(aut.nodes), tuple(rows))


def minimize(machine: MealyMachine, deadline: Deadline | None = None) -> MealyMachine:
    """The bisimulation quotient of ``machine``, its compatible states merged (``merge_compatible``)."""
    deadline = deadline or Deadline.never()
    return bisimulation_quotient(merge_compatible(bisimulation_quotient(machine, deadline), deadline), deadline)


#: Fewest reachable states refined in ``numpy`` (below, its import costs more than it saves).
BULK_STATES = 2000


def bisimulation_quotient(machine: MealyMachine, deadline: Deadline | None = None) -> MealyMachine:
    """The quotient of ``machine`` by its coarsest bisimulation (only states reachable from the start).

    Moore's refinement: a state's signature in a round is the set ``{(x', y', block of the
    successor)}`` with its block. From ``BULK_STATES`` states a round is one ``numpy`` pass
    (``_refine_rows``: a frozenset of triples per state and round took 15 s on basicEvasion's
    181,596 states); below, or when a state has one label twice, a dict of signatures."""
    deadline = deadline or Deadline.never()
    reach = _reachable(machine)
    if len(reach) >= BULK_STATES:
        refined = _refine_rows(machine, reach, deadline)
        if refined is not None:
            return _quotient(machine, refined, len(set(refined.values())))
    block = {q: 0 for q in reach}
    count = 1
    rounds = 0
    while True:
        rounds += 1
        deadline.progress("gr1 minimisation (refinement rounds)", rounds, None)
        signatures: dict[tuple[int, frozenset], int] = {}
        new = {}
        for q in reach:
            sig = (block[q], frozenset((x, y, block[n]) for x, y, n in machine.transitions[q]))
            new[q] = signatures.setdefault(sig, len(signatures))
        block = new
        if len(signatures) == count:
            break
        count = len(signatures)
    return _quotient(machine, block, count)


#: Most cells of ``_refine_rows``' matrix (states times the widest row, 160 MB; a round makes
#: two temporaries of its size): basicEvasion's 181,596 states of up to 20 transitions use 4 million.
MATRIX_CELLS = 20_000_000


def _refine_rows(machine: MealyMachine, reach: list[int], deadline: Deadline) -> dict[int, int] | None:
    """Moore's refinement with a round in ``numpy``: per state one row of its block, the id of
    its sorted labels ``(x', y')`` and its successors' blocks in the order of those labels
    (padded with -1); the new blocks are the distinct rows, found by a 64-bit hash of each row
    and checked against the first row of each hash (``np.unique`` over whole rows, exact but
    slow, where two differ). None (the caller refines by dicts) when a state has one label twice
    or the matrix would exceed ``MATRIX_CELLS``. The labels are told apart by their tuples'
    identity first (``mealy_machine`` shares one pair of tuples per target), then by value."""
    import numpy as np

    rows = [machine.transitions[q] for q in reach]
    degree = np.fromiter(map(len, rows), dtype=np.int64, count=len(rows))
    flat = [t for row in rows for t in row]
    position = np.full(len(machine.transitions), -1, dtype=np.int64)
    position[np.array(reach, dtype=np.int64)] = np.arange(len(reach), dtype=np.int64)
    dst_a = position[np.fromiter(map(itemgetter(2), flat), dtype=np.int64, count=len(flat))]
    src_a = np.repeat(np.arange(len(reach), dtype=np.int64), degree)
    xs = np.unique(np.fromiter(map(id, map(itemgetter(0), flat)), dtype=np.uint64, count=len(flat)),
                   return_inverse=True)[1]
    ys = np.unique(np.fromiter(map(id, map(itemgetter(1), flat)), dtype=np.uint64, count=len(flat)),
                   return_inverse=True)[1]
    pair = xs.reshape(-1).astype(np.int64) * (int(ys.max()) + 1 if len(ys) else 1) + ys.reshape(-1)
    _, first, inverse = np.unique(pair, return_index=True, return_inverse=True)
    label_ids: dict[tuple[tuple[int, ...], tuple[int, ...]], int] = {}
    by_value = np.array([label_ids.setdefault((flat[i][0], flat[i][1]), len(label_ids)) for i in first.tolist()],
                        dtype=np.int64)
    lab_a = by_value[inverse.reshape(-1)]
    order = np.lexsort((lab_a, src_a))                        # by state, then label
    src_a, lab_a, dst_a = src_a[order], lab_a[order], dst_a[order]
    if len(src_a) > 1 and ((src_a[1:] == src_a[:-1]) & (lab_a[1:] == lab_a[:-1])).any():
        return None
    width = int(degree.max()) if len(reach) else 0
    if len(reach) * (width + 2) > MATRIX_CELLS:
        return None
    cols = np.arange(len(src_a), dtype=np.int64) - np.repeat(np.cumsum(degree) - degree, degree)
    labels = np.full((len(reach), width + 2), -1, dtype=np.int64)
    labels[src_a, cols + 2] = lab_a
    matrix = np.full((len(reach), width + 2), -1, dtype=np.int64)
    matrix[:, 1] = _distinct_rows(labels)
    del labels
    block = np.zeros(len(reach), dtype=np.int64)
    count, rounds = 1, 0
    while True:
        rounds += 1
        deadline.progress("gr1 minimisation (refinement rounds)", rounds, None)
        matrix[:, 0] = block
        matrix[src_a, cols + 2] = block[dst_a]
        block = _distinct_rows(matrix)
        fresh = int(block.max()) + 1 if len(block) else 0
        if fresh == count:
            break
        count = fresh
    return dict(zip(reach, block.tolist()))


def _distinct_rows(matrix: Any) -> Any:
    """Per row of an int64 matrix, the index of its distinct row (rows equal iff indices equal):
    rows grouped by a 64-bit multiplicative hash, each checked against its group's first row."""
    import numpy as np

    rng = np.random.default_rng(17)
    mix = rng.integers(1, 1 << 62, size=matrix.shape[1], dtype=np.int64) | 1
    with np.errstate(over="ignore"):
        h = (matrix * mix).sum(axis=1, dtype=np.int64)
        h ^= h >> 29
        h *= np.int64(-4658895280553007687)
    keys, first, group = np.unique(h, return_index=True, return_inverse=True)
    group = group.reshape(-1)
    if (matrix == matrix[first[group]]).all():
        return group
    return np.unique(matrix, axis=0, return_inverse=True)[1].reshape(-1)


#: Classes of the same key tried per memory state before it becomes a class of its own.
MERGE_TRIES = 64
#: Up to this many classes after that pass, every pair of classes is tried once more.
MERGE_ALL_PAIRS = 256


def merge_compatible(machine: MealyMachine, deadline: Deadline | None = None,
                     tries: int = MERGE_TRIES) -> MealyMachine:
    """Merge compatible memory states greedily (inputs a state has no transition on are don't-cares).

    States are taken breadth first; each is merged into the first of up to ``tries`` earlier
    classes entered with the same outputs that it is compatible with (``_Classes.union``), or
    opens a class of its own; when at most ``MERGE_ALL_PAIRS`` classes are left, every pair is
    tried once more, whatever their keys. The start state is never merged.
    """
    deadline = deadline or Deadline.never()
    classes = _Classes(machine)
    key: dict[int, tuple[int, ...]] = {}
    order = _reachable(machine)
    for q in order:
        for _, y, n in machine.transitions[q]:
            key.setdefault(n, y)
    buckets: dict[tuple[int, ...], list[int]] = {}
    for done, q in enumerate(order):
        if done % 1024 == 0:
            deadline.progress("gr1 minimisation (don't-care merge)", done, len(order))
        if q == machine.start or classes.find(q) != q:
            continue
        bucket = buckets.setdefault(key.get(q, ()), [])
        roots = list(dict.fromkeys(classes.find(r) for r in bucket))
        bucket[:] = roots
        if not any(classes.union(r, q) for r in roots[:tries]):
            bucket.append(q)
    roots = [q for q in order if q != machine.start and classes.find(q) == q]
    if len(roots) <= MERGE_ALL_PAIRS:
        for i, a in enumerate(roots):
            deadline.check("gr1 minimisation (don't-care merge)")
            for b in roots[i + 1:]:
                classes.union(a, b)
    return classes.machine()


class _Classes:
    """Union-find over memory states, each class with its merged transition table; unions undone on a conflict."""

    def __init__(self, machine: MealyMachine):
        self.source = machine
        self.parent = list(range(len(machine.transitions)))
        self.size = [1] * len(machine.transitions)
        self.table = [{x: (y, n) for x, y, n in row} for row in machine.transitions]

    def find(self, a: int) -> int:
        parent = self.parent
        while parent[a] != a:
            a = parent[a]
        return a

    def union(self, a: int, b: int) -> bool:
        """Merge the classes of ``a`` and ``b`` and, recursively, those of their successors on shared
        inputs; False (and nothing changed) when some shared input gets two different outputs."""
        trail: list[tuple[int, tuple[int, ...] | None]] = []
        work = [(a, b)]
        while work:
            a, b = map(self.find, work.pop())
            if a == b:
                continue
            if self.source.start in (a, b) or not self._absorb(a, b, work, trail):
                self._undo(trail)
                return False
        return True

    def _absorb(self, a: int, b: int, work: list[tuple[int, int]],
                trail: list[tuple[int, tuple[int, ...] | None]]) -> bool:
        if self.size[a] < self.size[b]:
            a, b = b, a
        into = self.table[a]
        for x, (y, n) in self.table[b].items():
            got = into.get(x)
            if got is None:
                into[x] = (y, n)
                trail.append((a, x))
            elif got[0] != y:
                return False
            elif got[1] != n:
                work.append((got[1], n))
        self.parent[b] = a
        self.size[a] += self.size[b]
        trail.append((b, None))
        return True

    def _undo(self, trail: list[tuple[int, tuple[int, ...] | None]]) -> None:
        for c, x in reversed(trail):
            if x is None:
                self.size[self.parent[c]] -= self.size[c]
                self.parent[c] = c
            else:
                del self.table[c][x]

    def machine(self) -> MealyMachine:
        """One state per class reachable from the start's, numbered breadth first."""
        start = self.find(self.source.start)
        number = {start: 0}
        order = [start]
        rows = []
        for c in order:
            row = []
            for x, (y, n) in sorted(self.table[c].items()):
                d = self.find(n)
                if d not in number:
                    number[d] = len(order)
                    order.append(d)
                row.append((x, y, number[d]))
            rows.append(tuple(row))
        src = self.source
        return MealyMachine(src.inputs, src.outputs, 0, tuple(rows))


def _reachable(machine: MealyMachine) -> list[int]:
    seen = {machine.start}
    order = [machine.start]
    for q in order:
        for _, _, n in machine.transitions[q]:
            if n not in seen:
                seen.add(n)
                order.append(n)
    return order


def _quotient(machine: MealyMachine, block: dict[int, int], count: int) -> MealyMachine:
    """One state per block, numbered breadth first from the start's block."""
    rep: dict[int, int] = {}
    for q, b in block.items():
        rep.setdefault(b, q)
    number = {block[machine.start]: 0}
    order = [block[machine.start]]
    rows = []
    for b in order:
        row = []
        for x, y, n in sorted(machine.transitions[rep[b]]):
            nb = block[n]
            if nb not in number:
                number[nb] = len(order)
                order.append(nb)
            row.append((x, y, number[nb]))
        rows.append(tuple(row))
    assert len(rows) == count, "every block is reachable"
    return MealyMachine(machine.inputs, machine.outputs, 0, tuple(rows))


def to_dot(machine: MealyMachine) -> str:
    """Graphviz DOT text: one node per memory state, edges labelled ``inputs / outputs``."""
    def text(names: tuple[str, ...], values: tuple[int, ...]) -> str:
        return ", ".join(f"{n}={v}" for n, v in zip(names, values))

    lines = ["digraph mealy {", '  node [shape=circle, fontname="monospace"];',
             '  edge [fontname="monospace"];', f"  q{machine.start} [shape=doublecircle];"]
    for q, row in enumerate(machine.transitions):
        for x, y, n in row:
            label = f"{text(machine.inputs, x)} / {text(machine.outputs, y)}".replace('"', '\\"')
            lines.append(f'  q{q} -> q{n} [label="{label}"];')
    lines.append("}")
    return "\n".join(lines) + "\n"


def write_machine(machine: MealyMachine, json_path: str, dot_path: str) -> None:
    """Write the machine as JSON (``MealyMachine.as_dict``) and as DOT."""
    import json
    from pathlib import Path

    from adlne.errors import BackendError

    try:
        if json_path:
            Path(json_path).write_text(json.dumps({"mealy": machine.as_dict()}, indent=1) + "\n", encoding="utf-8")
        if dot_path:
            Path(dot_path).write_text(to_dot(machine), encoding="utf-8")
    except OSError as exc:
        raise BackendError(f"cannot write the strategy: {exc}") from None
