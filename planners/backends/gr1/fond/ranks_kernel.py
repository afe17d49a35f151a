"""The least fixpoint of ``ranks`` as one node-by-node Dijkstra run, compiled with numba.

``mu Y. Goal | Pre(Z, Y)`` (Cimatti, Pistore, Roveri & Traverso 2003; the fair predecessor of
Banerjee et al. 2022) with unit steps: a node is settled at the least rank left; each move it is
a successor of counts one more settled successor, and when a move has as many as it needs (one
if fair, all if adversarial) it offers its node the settled rank plus one. With unit steps the
queue needs no heap: the sources come sorted, and the ranks offered by moves are settled ranks
plus one, so they arrive in order and wait in a first-in first-out queue; the least rank left is
the smaller of the two heads (a node's first offer is its best one, so it enters that queue once).
This is the same run as ``ranks.least_ranks`` by levels, one edge at a time in compiled code:
``O(E)`` for the whole fixpoint after sorting the sources, where the levels cost ``O(E)`` per level. It gives the
same ranks and the same choice of move (the lowest index among those giving a node its rank:
all moves offering rank ``r + 1`` become ready while rank ``r`` is being settled, before any
node of rank ``r + 1`` is).
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def dijkstra_ranks(src, idx, need, s_move, s_node, z, order, rank, best):  # pragma: no cover - compiled
    """Settle ``rank`` (in place: the sources on entry, ``order`` the finite ones sorted) and ``best`` (-1 on entry)."""
    n = rank.shape[0]
    m = src.shape[0]
    alive = np.empty(m, dtype=np.bool_)
    for e in range(m):
        alive[e] = z[src[e]]
    for j in range(s_move.shape[0]):
        if not z[s_node[j]]:
            alive[s_move[j]] = False
    ptr = np.zeros(n + 1, dtype=np.int64)          # for each node, the alive moves it is a successor of
    for j in range(s_move.shape[0]):
        if alive[s_move[j]]:
            ptr[s_node[j] + 1] += 1
    for i in range(n):
        ptr[i + 1] += ptr[i]
    fill = ptr[:-1].copy()
    of = np.empty(ptr[n], dtype=np.int64)
    for j in range(s_move.shape[0]):
        if alive[s_move[j]]:
            of[fill[s_node[j]]] = s_move[j]
            fill[s_node[j]] += 1
    start = rank.copy()
    got = np.zeros(m, dtype=np.int64)
    done = np.zeros(n, dtype=np.bool_)
    fifo = np.empty(n, dtype=np.int64)
    head = 0
    tail = 0
    k = 0
    while True:
        if head < tail and (k == order.shape[0] or rank[fifo[head]] <= start[order[k]]):
            u = fifo[head]
            head += 1
        elif k < order.shape[0]:
            u = order[k]
            k += 1
        else:
            break
        if done[u]:
            continue
        done[u] = True
        r = rank[u]
        for j in range(ptr[u], ptr[u + 1]):
            e = of[j]
            got[e] += 1
            if got[e] != need[e]:
                continue
            v = src[e]
            c = r + 1.0
            if c < rank[v]:
                rank[v] = c
                best[v] = idx[e]
                fifo[tail] = v
                tail += 1
            elif c == rank[v] and best[v] >= 0 and idx[e] < best[v]:
                best[v] = idx[e]
