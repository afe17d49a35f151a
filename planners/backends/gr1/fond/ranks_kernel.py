"""The least fixpoint of ``ranks`` as one node-by-node Dijkstra run, compiled with numba.

``mu Y. Goal | Pre(Z, Y)`` (Cimatti, Pistore, Roveri & Traverso 2003; the fair predecessor of
Banerjee et al. 2022) with unit steps: a node is settled at the least rank left in a binary
heap; each move it is a successor of counts one more settled successor, and when a move has as
many as it needs (one if fair, all if adversarial) it offers its node the settled rank plus one.
This is the same run as ``ranks.least_ranks`` by levels, one edge at a time in compiled code:
``O(E log N)`` for the whole fixpoint, where the levels cost ``O(E)`` per level. It gives the
same ranks and the same choice of move (the lowest index among those giving a node its rank:
all moves offering rank ``r + 1`` become ready while rank ``r`` is being settled, before any
node of rank ``r + 1`` is).
"""

from __future__ import annotations

import heapq

import numpy as np
from numba import njit


@njit(cache=True)
def dijkstra_ranks(src, idx, need, s_move, s_node, z, rank, best):  # pragma: no cover - compiled
    """Settle ``rank`` (in place: the sources on entry) and ``best`` (-1 on entry) inside ``z``."""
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
    got = np.zeros(m, dtype=np.int64)
    done = np.zeros(n, dtype=np.bool_)
    heap = [(rank[0], np.int64(0))]
    heap.pop()
    for i in range(n):
        if rank[i] < np.inf:
            heap.append((rank[i], np.int64(i)))
    heapq.heapify(heap)
    while heap:
        r, u = heapq.heappop(heap)
        if done[u] or r != rank[u]:
            continue
        done[u] = True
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
                heapq.heappush(heap, (c, np.int64(v)))
            elif c == rank[v] and best[v] >= 0 and idx[e] < best[v]:
                best[v] = idx[e]
