"""The least fixpoint of the FOND search as ranks, computed level by level on numpy arrays.

``mu Y. Goal | Pre(Z, Y)`` on the explored AND/OR graph (Cimatti, Pistore, Roveri & Traverso
2003; the fair predecessor mixing fair and adversarial moves of Banerjee et al. 2022) is a
Dijkstra run with unit steps from the goal and the frontier (at its heuristic value, plus the caller's offset): a move
``(node, k)`` inside ``Z`` is ready when one successor (a fair move) or every successor (an
adversarial one) has a rank, and then offers its node the rank of the last of them plus one.
All nodes of one rank are settled together (a level), so each level is a few array operations
over the moves' successor lists instead of a Python loop per edge: the fixpoint is recomputed
after every round of expansions and was most of the search's time (first-responders p18 of the
FOND suite: 349 fixpoints on a graph of 17,000 nodes).

The ranks are those of a node-by-node Dijkstra; the move chosen for a node is, among the moves
that give it its rank, the one with the lowest index in its node's list of moves. A level still
costs ``O(E)``, a fixpoint has as many levels as distinct ranks and a search many fixpoints
(spiky-tireworld p03: 1,451 on up to 15,000 nodes), so a search whose fixpoints have cost enough runs the same
Dijkstra compiled (``ranks_kernel``, ``compiled=True``), one edge at a time: the same ranks and moves.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import numpy as np

INF = float("inf")


@dataclass
class Moves:
    """Every move of the explored graph, numbered as they are made; growable (plain lists)."""

    node: list[int] = field(default_factory=list)       # the node the move leaves
    index: list[int] = field(default_factory=list)      # its position in that node's moves
    need: list[int] = field(default_factory=list)       # successors that must have a rank: 1 if fair
    succ_move: list[int] = field(default_factory=list)  # one entry per (move, successor) ...
    succ_node: list[int] = field(default_factory=list)  # ... and the successor
    _cache: dict[str, np.ndarray] = field(default_factory=dict)

    def add(self, node: int, k: int, fair: bool, succ: tuple[int, ...]) -> None:
        """Record move ``k`` of ``node`` with its successors."""
        e = len(self.node)
        self.node.append(node)
        self.index.append(k)
        self.need.append(1 if fair else len(succ))
        self.succ_move.extend([e] * len(succ))
        self.succ_node.extend(succ)

    def array(self, name: str) -> np.ndarray:
        """Column ``name`` as an array (only the entries added since the last call are converted)."""
        values = getattr(self, name)
        old = self._cache.get(name)
        have = 0 if old is None else len(old)
        if have < len(values):
            tail = np.array(values[have:], dtype=np.int64)
            old = tail if old is None else np.concatenate((old, tail))
            self._cache[name] = old
        return old


def ranks_kernel_cached() -> bool:
    """True when numba's cache holds ``ranks_kernel.dijkstra_ranks`` newer than its source (without importing numba)."""
    source = Path(__file__).with_name("ranks_kernel.py")
    found = source.parent.glob("__pycache__/ranks_kernel.dijkstra_ranks-*.nbi")
    return any(p.stat().st_mtime >= source.stat().st_mtime for p in found)


def warm_ranks_kernel() -> bool:
    """Compile ``ranks_kernel`` into numba's cache once, when it is not there (a campaign does it
    before its workers start, as ``compiled.warm_kernel``); True when it compiled."""
    if ranks_kernel_cached():
        return False
    moves = Moves()
    moves.add(1, 0, True, (0,))
    least_ranks(moves, [0.0, INF], [True, True], compiled=True)
    return True


def least_ranks(moves: Moves, sources: list[float], in_z: list[bool],
                check: Callable[[], None] = lambda: None, compiled: bool = False) -> tuple[list[float], list[int]]:
    """``(rank, best move index)`` per node: the least fixpoint inside ``in_z`` from ``sources``.

    ``sources[i]`` is the rank node ``i`` starts with (0 for the goal, the heuristic for a
    frontier node inside ``Z``, INF for the others); ``check`` is called once per level (the
    deadline). ``compiled``: the same run by ``ranks_kernel`` (numba), one edge at a time.
    """
    rank, best = rank_arrays(moves, np.array(sources, dtype=float), np.array(in_z, dtype=bool), check, compiled)
    return rank.tolist(), best.tolist()


def rank_arrays(moves: Moves, sources: np.ndarray, z: np.ndarray, check: Callable[[], None] = lambda: None,
                compiled: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """``least_ranks`` on arrays: ``sources`` (float) and ``z`` (bool) in, ``(rank, best)`` arrays out."""
    n = len(sources)
    rank = np.array(sources, dtype=float)
    best = np.full(n, -1, dtype=np.int64)
    if not moves.node:
        return rank, best
    if compiled:
        from .ranks_kernel import dijkstra_ranks

        check()
        finite = np.flatnonzero(rank < INF)
        order = finite[np.argsort(rank[finite], kind="stable")]
        dijkstra_ranks(moves.array("node"), moves.array("index"), moves.array("need"),
                       moves.array("succ_move"), moves.array("succ_node"), z, order, rank, best)
        return rank, best
    src, idx, need = moves.array("node"), moves.array("index"), moves.array("need")
    s_move, s_node = moves.array("succ_move"), moves.array("succ_node")
    m = len(src)
    outside = np.bincount(s_move, weights=~z[s_node], minlength=m) > 0
    alive = z[src] & ~outside                       # moves inside Z with every successor inside Z
    keep = alive[s_move]
    s_move, s_node = s_move[keep], s_node[keep]
    got = np.zeros(m, dtype=np.int64)               # successors of each move settled so far
    done = np.zeros(n, dtype=bool)
    big = np.iinfo(np.int64).max
    while True:
        open_ranks = np.where(done, INF, rank)
        r = open_ranks.min()
        if r == INF:
            break
        check()
        level = open_ranks == r
        done |= level
        hit = level[s_node]
        if not hit.any():
            continue
        counts = np.bincount(s_move[hit], minlength=m)
        before = got
        got = got + counts
        ready = np.flatnonzero((counts > 0) & (before < need) & (got >= need))
        if not len(ready):
            continue
        nodes = src[ready]
        better = rank[nodes] > r + 1.0
        if not better.any():
            continue
        ready, nodes = ready[better], nodes[better]
        choice = np.full(n, big, dtype=np.int64)
        np.minimum.at(choice, nodes, idx[ready])
        improved = np.unique(nodes)
        rank[improved] = r + 1.0
        best[improved] = choice[improved]
    return rank, best
