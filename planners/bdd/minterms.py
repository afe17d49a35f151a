"""Enumerating a manager's BDDs in bulk: minterms, cubes and whole tables of transitions.

The explicit automaton and the minimisation read a strategy's transitions as rows of integers,
not one Python ``dict`` per assignment: one memoised walk over the diagram (``cubes``,
``minterms``), or from the terminals up in ``numpy`` for big ones (``minterm_arrays``,
``diagram_table``, ``minterm_rows``; the walks of ``paths.PathTable``). A mixin of
``manager.Manager``: it reads the manager's ``_bdd``, ``false`` and ``support``.
"""

from __future__ import annotations

from typing import Any, Mapping, Sequence

from .paths import PathTable


class MintermWalks:
    """The bulk enumerations of ``Manager`` (see the module docstring)."""

    _bdd: Any   # the manager's dd manager, its FALSE node and ``support`` (``Manager``)
    false: Any

    def minterms(self, u: Any, bits: Sequence[str]) -> list[int]:
        """Every assignment of ``bits`` (a superset of the support of ``u``) satisfying ``u``, as integers.

        Bit ``k`` of ``bits`` is bit ``len(bits) - 1 - k`` of the integer, so sorting the integers
        sorts the assignments lexicographically in the order of ``bits`` (0 before 1). The paths
        to TRUE (``cubes``) with their free bits expanded: the cost is the number of minterms plus
        the paths' nodes, not one cofactor per assignment.
        """
        out: list[int] = []
        for acc, free in self.cubes(u, bits):
            sub = free
            while True:                       # every subset of the free bits
                out.append(acc | sub)
                if not sub:
                    break
                sub = (sub - 1) & free
        return out

    def cubes(self, u: Any, bits: Sequence[str]) -> list[tuple[int, int]]:
        """The paths of ``u`` to TRUE as ``(set bits, free bits)`` integers, numbered as in ``minterms``.

        One depth-first walk (an explicit stack: deep diagrams are fine); the levels a path skips
        are its free bits. A path stands for ``2 ** popcount(free)`` minterms.
        """
        if u == self.false:
            return []
        self._check_care((u,), bits)
        n = len(bits)
        level_of = self._bdd.level_of_var
        by_level = sorted((level_of(b), 1 << (n - 1 - k)) for k, b in enumerate(bits))
        position = {lv: k for k, (lv, _) in enumerate(by_level)}
        weight = {lv: w for lv, w in by_level}
        after = [0] * (n + 1)                 # after[k]: the weights of positions k, k+1, ...
        for k in range(n - 1, -1, -1):
            after[k] = after[k + 1] | by_level[k][1]
        out: list[tuple[int, int]] = []
        stack = [(u, False, 0, 0, 0)]         # node, complemented, next position, bits set, free bits
        while stack:
            v, neg, pos, acc, free = stack.pop()
            if v.var is None:
                out.append((acc, free | after[pos]))
                continue
            lv = v.level
            here = position[lv]
            free |= after[pos] ^ after[here]
            kn = neg != v.negated
            for child, bit in ((v.high, weight[lv]), (v.low, 0)):
                if child.var is None and child.negated != kn:   # the FALSE terminal
                    continue
                stack.append((child, kn, here + 1, acc | bit, free))
        return out

    def minterm_arrays(self, u: Any, parts: Sequence[Sequence[str]]) -> tuple[Any, ...]:
        """The minterms of ``u`` over ``parts[0] + parts[1] + ...`` as one ``numpy`` int64 array per part.

        Row ``r`` of every array is one minterm; each part is numbered as ``minterms`` numbers its
        bits and must have at most 62 of them. One memoised walk from the terminals up: a node's
        minterms (over the bits at and below its level) are its children's, with the skipped
        levels' bits expanded and its own bit set, all in ``numpy``; so Python's work is per
        node of the diagram, not per path or per minterm.
        """
        import numpy as np

        if any(len(p) > 62 for p in parts):
            raise ValueError("minterm_arrays: a part has more than 62 bits")
        bits = [b for p in parts for b in p]
        empty = tuple(np.zeros(0, dtype=np.int64) for _ in parts)
        if u == self.false:
            return empty
        self._check_care((u,), bits)
        level_of = self._bdd.level_of_var
        place = {b: (i, len(p) - 1 - k) for i, p in enumerate(parts) for k, b in enumerate(p)}
        by_level = sorted((level_of(b), place[b]) for b in bits)   # position -> (part, bit)
        position = {lv: k for k, (lv, _) in enumerate(by_level)}
        n = len(by_level)

        def free(lo: int, hi: int, rows: tuple[Any, ...]) -> tuple[Any, ...]:
            """``rows`` with every value of the positions ``lo .. hi - 1`` (all free)."""
            if lo >= hi:
                return rows
            count = 1 << (hi - lo)
            choice = np.arange(count, dtype=np.int64)
            subs = [np.zeros(count, dtype=np.int64) for _ in parts]
            for j, k in enumerate(range(lo, hi)):
                part, bit = by_level[k][1]
                subs[part] |= ((choice >> j) & 1) << bit
            return tuple((r[:, None] | sub[None, :]).ravel() for r, sub in zip(rows, subs))

        one = tuple(np.zeros(1, dtype=np.int64) for _ in parts)
        memo: dict[tuple[Any, bool], tuple[Any, ...]] = {}

        def below(v: Any, neg: bool) -> tuple[Any, ...]:
            """Minterms over the positions from ``v``'s on (``v`` is not the FALSE terminal)."""
            if v.var is None:
                return one
            key = (v, neg)
            got = memo.get(key)
            if got is not None:
                return got
            here = position[v.level]
            kn = neg != v.negated
            pieces = []
            for child, high in ((v.high, True), (v.low, False)):
                if child.var is None and child.negated != kn:     # the FALSE terminal
                    continue
                rows = free(here + 1, n if child.var is None else position[child.level], below(child, kn))
                if high:
                    part, bit = by_level[here][1]
                    rows = tuple(r | (1 << bit) if i == part else r for i, r in enumerate(rows))
                pieces.append(rows)
            got = memo[key] = tuple(np.concatenate(col) for col in zip(*pieces))
            return got

        try:
            return free(0, n if u.var is None else position[u.level], below(u, False))
        finally:
            memo.clear()            # the keys hold diagram nodes; ``below`` is a cycle until collected

    def diagram_table(self, roots: Sequence[Any], bits: Sequence[str]
                      ) -> tuple[list[int], list[int], list[int], list[bool], list[int]]:
        """The nodes under ``roots`` as lists, one visit per node: each node's position in the
        order of ``bits`` sorted by level (``len(bits)`` for a terminal), its low and high child's
        row, whether the node's edge is complemented; and each root's row.

        A child is the regular node's child (``dd.cudd``'s ``low``/``high``), so the polarity of a
        path is the parity of the complemented edges on it, and a terminal row is TRUE on a path
        of even parity (its own edge counted)."""
        level_of = self._bdd.level_of_var
        n = len(bits)
        position = {lv: k for k, lv in enumerate(sorted(level_of(b) for b in bits))}
        index: dict[int, int] = {}
        pos: list[int] = []
        low: list[int] = []
        high: list[int] = []
        neg: list[bool] = []
        stack: list[Any] = []

        def row(f: Any) -> int:
            key = int(f)
            got = index.get(key)
            if got is None:
                got = index[key] = len(neg)
                neg.append(f.negated)
                pos.append(n)
                low.append(-1)
                high.append(-1)
                if f.var is not None:
                    stack.append((got, f))
            return got

        heads = [row(u) for u in roots]
        while stack:
            i, f = stack.pop()
            pos[i] = position[f.level]
            low[i] = row(f.low)
            high[i] = row(f.high)
        return pos, low, high, neg, heads

    def minterm_rows(self, roots: Sequence[Any], parts: Sequence[Sequence[str]]) -> tuple[Any, ...]:
        """The minterms of every ``roots[i]`` over ``parts[0] + parts[1] + ...``: an array of the
        root indices, then one ``numpy`` int64 array per part, numbered as ``minterm_arrays``
        numbers them; rows in no particular order.

        The diagrams' nodes are read once (``diagram_table``); then the paths are followed top
        down in ``numpy``, for all roots at once, a level at a time: the partial paths at the
        nodes of one level go to their children (to the high one with the level's bit set; to
        FALSE not at all), the levels they skip noted as free bits, which are expanded once the
        paths reach TRUE (``PathTable.expand``). Python's work is per node, per level and per set
        of free bits (not per path); ``numpy``'s is per partial path, each held as three
        integers (the root's index and the signed node of ``PathTable``; the bits set so far; the
        free ones), all parts in one when they have at most 62 bits together (else
        ``minterm_arrays`` per root).
        """
        import numpy as np

        widths = [len(p) for p in parts]
        if sum(widths) > 62:
            got = [self.minterm_arrays(u, parts) for u in roots]
            tags = np.repeat(np.arange(len(roots), dtype=np.int64), [len(g[0]) for g in got])
            return (tags, *(np.concatenate([g[i] for g in got]) if got else np.zeros(0, dtype=np.int64)
                            for i in range(len(parts))))
        bits = [b for p in parts for b in p]
        self._check_care(roots, bits)
        n = len(bits)
        level_of = self._bdd.level_of_var
        weight = {b: 1 << (n - 1 - k) for k, b in enumerate(bits)}     # all parts as one integer
        by_level = [weight[b] for _, b in sorted((level_of(b), b) for b in bits)]   # position -> its bit
        pos_l, low_l, high_l, neg_l, heads = self.diagram_table(roots, bits)
        shift = (2 * len(neg_l)).bit_length()       # key = (root index << shift) | signed node
        table = PathTable(pos_l, low_l, high_l, neg_l, by_level, n)
        buckets: list[list[tuple[Any, Any, Any]]] = [[] for _ in range(n + 1)]
        none = np.zeros(len(heads), dtype=np.int64)
        table.descend(2 * np.array(heads, dtype=np.int64), np.arange(len(heads), dtype=np.int64) << shift,
                      none, none, -1, buckets)
        table.walk(buckets, 0, n, shift)
        if not buckets[n]:
            return (np.zeros(0, dtype=np.int64), *(np.zeros(0, dtype=np.int64) for _ in parts))
        key, acc = table.expand(*(np.concatenate(c) for c in zip(*buckets[n])))
        tag = key >> shift
        out, rest = [], n
        for w in widths:                             # part i: the next w bits from the top
            rest -= w
            out.append((acc >> rest) & ((1 << w) - 1))
        return (tag, *out)

    def _check_care(self, roots: Sequence[Any], bits: Sequence[str]) -> None:
        """Refuse roots whose support has bits outside the care set ``bits`` (their minterms would be wrong)."""
        care = set(bits)
        for u in roots:
            missing = self.support(u) - care
            if missing:
                raise ValueError(f"minterms: the support has bits outside the care set: {sorted(missing)}")

    def joined_minterm_rows(self, roots: Sequence[Any], parts: Sequence[Sequence[str]],
                            cut: int | None = None) -> tuple[Any, ...]:
        """``minterm_rows``'s rows (the same rows, in no particular order) by two walks that meet
        at one level (``PathTable.joined_rows``): the paths down to it, and from each distinct
        node they meet there to TRUE, joined per node; the level is the one of least estimated
        work (``PathTable.cut_level``) unless ``cut`` is given. Python's work is per level and
        per node read; ``numpy``'s per partial path above the level and per path below each
        node met, not per path through the whole diagram."""
        widths = [len(p) for p in parts]
        if sum(widths) > 62:
            return self.minterm_rows(roots, parts)
        bits = [b for p in parts for b in p]
        n = len(bits)
        tag, acc = self._joined_walk(roots, {b: 1 << (n - 1 - k) for k, b in enumerate(bits)}, None, cut)
        out, rest = [], n
        for w in widths:
            rest -= w
            out.append((acc >> rest) & ((1 << w) - 1))
        return (tag, *out)

    def joined_minterm_keys(self, roots: Sequence[Any], weights: Mapping[str, int],
                            offsets: Sequence[int], cut: int | None = None) -> Any:
        """Every minterm of every ``roots[i]`` over the bits of ``weights`` as one ``numpy`` int64:
        ``offsets[i]`` plus the weights of its true bits (weights and offsets of distinct bits,
        all below ``2 ** 62``), in no particular order; the walk of ``joined_minterm_rows``. A
        caller lays out its own key (e.g. a transition's source and target state, each with a
        goal) and gets it without splitting and packing rows."""
        return self._joined_walk(roots, weights, offsets, cut)[1]

    def _joined_walk(self, roots: Sequence[Any], weights: Mapping[str, int],
                     offsets: Sequence[int] | None, cut: int | None) -> tuple[Any, Any]:
        """(root index, key) of every minterm: ``joined_minterm_rows``' and ``joined_minterm_keys``' walk."""
        import numpy as np

        bits = list(weights)
        self._check_care(roots, bits)
        n = len(bits)
        level_of = self._bdd.level_of_var
        by_level = [weights[b] for _, b in sorted((level_of(b), b) for b in bits)]
        pos_l, low_l, high_l, neg_l, heads = self.diagram_table(roots, bits)
        table = PathTable(pos_l, low_l, high_l, neg_l, by_level, n)
        signed = 2 * np.array(heads, dtype=np.int64)
        level = table.cut_level(signed) if cut is None else min(max(cut, 0), n)
        start = None if offsets is None else np.array(offsets, dtype=np.int64)
        return table.joined_rows(signed, (2 * len(neg_l)).bit_length(), level, start)
