"""A BDD as flat arrays for walking all its paths top down in ``numpy`` (``Manager.minterm_rows``).

Kept apart from the manager: it holds no BDD, only the rows ``Manager.diagram_table`` read once
from the diagrams, and the two steps of the walk (children of a level's partial paths, and the
free bits of the levels a path skipped, expanded once it reaches TRUE).
"""

from __future__ import annotations

from typing import Any


class PathTable:
    """The diagram as arrays for ``Manager.minterm_rows``, indexed by a *signed node*: twice a
    row plus the parity of the complemented edges above it. Per signed node: its level, whether
    it is FALSE (a terminal of odd parity), and its low and high children as signed nodes."""

    def __init__(self, pos: list[int], low: list[int], high: list[int], neg: list[bool],
                 by_level: list[int], n: int):
        import numpy as np

        signed = np.arange(2 * len(neg), dtype=np.int64)
        row, parity = signed >> 1, (signed & 1).astype(bool)
        node_neg = np.array(neg, dtype=bool)[row]
        node_pos = np.array(pos, dtype=np.int64)[row]
        below = (parity ^ node_neg).astype(np.int64)          # the parity after the node's own edge
        inner = node_pos < n
        self.pos = node_pos
        self.false = ~inner & (parity ^ node_neg)
        self.low = np.where(inner, 2 * np.array(low, dtype=np.int64)[row] + below, 0)
        self.high = np.where(inner, 2 * np.array(high, dtype=np.int64)[row] + below, 0)
        self.by_level, self.n = by_level, n

        self.skips = [0] * (n + 2)                            # skips[k]: the bits of the levels 0 .. k - 1
        for k, w in enumerate(by_level):
            self.skips[k + 1] = self.skips[k] | w

    def descend(self, child: Any, tagged: Any, acc: Any, free: Any, p: int,
                buckets: list[list[tuple[Any, Any, Any]]]) -> None:
        """Partial paths that just left level ``p`` for the signed nodes ``child``: those to FALSE
        dropped, the rest put in their level's bucket with the levels they skip as free bits."""
        import numpy as np

        n = self.n
        keep = ~self.false[child]
        key = tagged | child
        at = self.pos[child]
        if not keep.all():
            key, acc, free, at = key[keep], acc[keep], free[keep], at[keep]
        if not len(key):
            return
        order = np.argsort(at.astype(np.int16) if n < 1 << 15 else at, kind="stable")   # int16: a radix sort
        at = at[order]
        cuts = (np.flatnonzero(at[1:] != at[:-1]) + 1).tolist()
        for lo, hi in zip([0] + cuts, cuts + [len(at)]):
            sel = order[lo:hi]
            q = int(at[lo])
            skipped = self.skips[q] ^ self.skips[p + 1]       # the levels p + 1 .. q - 1
            buckets[q].append((key[sel], acc[sel], free[sel] | skipped if skipped else free[sel]))

    @staticmethod
    def expand(key: Any, acc: Any, free: Any) -> tuple[Any, Any]:
        """Every minterm of the paths ``(key, acc, free)``: each path once per value of its free
        bits, the paths grouped by their free bits (a few hundred groups where there are 10^5 paths)."""
        import numpy as np

        masks, group = np.unique(free, return_inverse=True)
        order = np.argsort(group, kind="stable")
        ends = np.cumsum(np.bincount(group, minlength=len(masks))).tolist()
        keys, accs = [], []
        for g, mask in enumerate(masks.tolist()):
            sel = order[(ends[g - 1] if g else 0):ends[g]]
            weights = [1 << b for b in range(63) if mask >> b & 1]
            if not weights:
                keys.append(key[sel])
                accs.append(acc[sel])
                continue
            choice = np.arange(1 << len(weights), dtype=np.int64)
            subs = np.zeros(len(choice), dtype=np.int64)
            for j, w in enumerate(weights):
                subs |= ((choice >> j) & 1) * w
            accs.append((acc[sel][:, None] | subs[None, :]).ravel())
            keys.append(np.repeat(key[sel], len(choice)))
        return np.concatenate(keys), np.concatenate(accs)

    def walk(self, buckets: list[list[tuple[Any, Any, Any]]], lo: int, hi: int, shift: int) -> None:
        """Follow the partial paths waiting at the levels ``lo .. hi - 1`` down a level at a time,
        until every one is at level ``hi`` or below (the key's low ``shift`` bits: its signed node)."""
        import numpy as np

        mask = (1 << shift) - 1
        for p in range(lo, hi):
            if not buckets[p]:
                continue
            key, acc, free = (np.concatenate(c) for c in zip(*buckets[p]))
            buckets[p] = []
            node = key & mask
            tagged = key ^ node
            self.descend(self.low[node], tagged, acc, free, p, buckets)
            self.descend(self.high[node], tagged, acc | self.by_level[p], free, p, buckets)

    def cut_level(self, heads: Any) -> int:
        """The level at which the walk from the signed nodes ``heads`` is cheapest split in two
        (``joined_rows``): the partial paths above it (each step of each path counted) plus, for
        every distinct node a path first meets at or below it, the steps of its own walk to TRUE.

        Per signed node, from a pass over the levels each way: ``down``, the paths from the
        heads arriving at it, and ``work``, the steps of the walk from it (1 plus its children's;
        FALSE 0). A node is met first below level ``L`` by some path when its highest parent is
        above ``L`` and the node at or below it, so its walk is counted for those ``L``."""
        import numpy as np

        n, pos, low, high = self.n, self.pos, self.low, self.high
        order = np.argsort(pos, kind="stable")
        bounds = np.searchsorted(pos[order], np.arange(n + 1)).tolist()
        down = np.zeros(len(pos))
        np.add.at(down, heads, 1.0)
        for p in range(n):
            v = order[bounds[p]:bounds[p + 1]]
            if len(v):
                np.add.at(down, low[v], down[v])
                np.add.at(down, high[v], down[v])
        work = np.where(self.false, 0.0, 1.0)
        for p in range(n - 1, -1, -1):
            v = order[bounds[p]:bounds[p + 1]]
            if len(v):
                work[v] = 1.0 + work[low[v]] + work[high[v]]
        met = (down > 0) & ~self.false
        above = np.bincount(pos[met], weights=down[met], minlength=n + 1)
        prefix = np.concatenate(([0.0], np.cumsum(above)))[:n + 1]          # prefix[L]: levels < L
        inner = met & (pos < n)
        parent = np.full(len(pos), n + 1, dtype=np.int64)
        np.minimum.at(parent, low[inner], pos[inner])
        np.minimum.at(parent, high[inner], pos[inner])
        parent[heads] = -1
        diff = np.zeros(n + 2)
        np.add.at(diff, parent[met] + 1, work[met] + down[met])
        np.add.at(diff, pos[met] + 1, -(work[met] + down[met]))
        return int(np.argmin(prefix + np.cumsum(diff)[:n + 1]))

    def joined_rows(self, heads: Any, shift: int, cut: int, start: Any = None) -> tuple[Any, Any]:
        """Every minterm of the diagrams at the signed nodes ``heads`` as (head index, bits), by
        two walks that meet at level ``cut``: the paths from the heads to the first node at or
        below it (with the bits above it), and the paths from each distinct such node to TRUE
        (with the bits from ``cut`` down), joined per node. A node met by many paths is walked
        once, not once per path (on a strategy's relation most paths meet few nodes low down).
        A head's bits start as ``start[i]`` (none set when ``start`` is None)."""
        import numpy as np

        n, mask = self.n, (1 << shift) - 1
        buckets: list[list[tuple[Any, Any, Any]]] = [[] for _ in range(n + 1)]
        none = np.zeros(len(heads), dtype=np.int64)
        self.descend(heads, np.arange(len(heads), dtype=np.int64) << shift,
                     none if start is None else start, none, -1, buckets)
        self.walk(buckets, 0, cut, shift)
        met = [piece for q in range(cut, n + 1) for piece in buckets[q]]
        if not met:
            return np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64)
        key, acc, free = (np.concatenate(c) for c in zip(*met))
        node = key & mask
        meets, which = np.unique(node, return_inverse=True)
        pkey, pacc = self.expand((key >> shift) * len(meets) + which, acc, free & self.skips[cut])
        below: list[list[tuple[Any, Any, Any]]] = [[] for _ in range(n + 1)]
        none = np.zeros(len(meets), dtype=np.int64)
        self.descend(meets, np.arange(len(meets), dtype=np.int64) << shift, none, none, cut - 1, below)
        self.walk(below, cut, n, shift)
        skey, sacc = self.expand(*(np.concatenate(c) for c in zip(*below[n])))
        snode = skey >> shift
        sacc = sacc[np.argsort(snode, kind="stable")]
        counts = np.bincount(snode, minlength=len(meets))
        start = np.cumsum(counts) - counts
        pnode = pkey % len(meets)
        reps = counts[pnode]
        ends = np.cumsum(reps)
        pick = np.repeat(start[pnode] - ends + reps, reps) + np.arange(int(ends[-1]) if len(ends) else 0)
        return np.repeat(pkey // len(meets), reps), np.repeat(pacc, reps) | sacc[pick]
