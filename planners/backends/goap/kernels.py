"""h_max and LM-cut on flat integer arrays, compiled with numba (``cache=True``).

The kernels compute exactly what the pure-Python formulation in ``heuristics`` describes
(Bonet and Geffner 2001 for h_max; Helmert and Domshlak 2009 for LM-cut, with Fast Downward's
justification-graph cut, its incremental h_max update and the goal zone and border detection of
Lauer and Fickert 2020 in the precondition choice), on a ``RelaxedTask`` flattened to
compressed rows (``FlatRelaxed``): per operator its preconditions and effects, per fact the
operators it is a precondition of and those that add it. The priority queue is a binary heap
of ``value << 32 | sequence`` keys, which pops equal values first in, first out in the
exploration and last in, first out in the incremental update, as the buckets of the Python
formulation did; the supporter lists are linked lists in insertion order, whose stale entries
(an operator whose supporter moved on) the cut search and the update unlink where the Python
formulation drops them. So ties break the same way and the values are the same, only about a
hundred times faster per evaluation. The search calls ``lmcut_into`` in a workspace made once
(``lmcut_workspace``): the goal zone, the facts reached and the operators entering the zone are
stamps of a round (nothing cleared per round or per state), and the cut search stops when every
operator that can be cut is found.

A state reaches a kernel as its bytes (``int.to_bytes``, little-endian, bit ``i`` = atom ``i``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

#: a value no relaxed cost reaches (dead end)
UNREACHED = np.int64(1) << np.int64(40)
#: what a kernel returns when its queue or supporter lists need more than ``cap`` entries (the
#: caller doubles ``cap`` and calls again: arrays that grow inside a kernel make it ~2.5x slower)
OVERFLOW = np.int64(-2)
_SHIFT = np.int64(32)
_LOW = (np.int64(1) << _SHIFT) - np.int64(1)


@dataclass(frozen=True)
class FlatRelaxed:
    """A ``RelaxedTask`` as int32/int64 arrays in compressed-row form (see the module docstring)."""

    n_atoms: int
    n_facts: int
    fact_i: int
    fact_g: int
    goal_op: int
    true_atoms: np.ndarray      # the atoms whose "true" fact some condition needs
    false_atoms: np.ndarray     # the atoms whose "false" fact some condition needs
    pre_ptr: np.ndarray
    pre_idx: np.ndarray
    add_ptr: np.ndarray
    add_idx: np.ndarray
    preof_ptr: np.ndarray
    preof_idx: np.ndarray
    ach_ptr: np.ndarray
    ach_idx: np.ndarray
    cost: np.ndarray
    n_bytes: int
    cap: list[int]              # the kernels' queue and list room, doubled on ``OVERFLOW``

    @classmethod
    def of(cls, rt) -> "FlatRelaxed":
        """Flatten ``rt`` (a ``heuristics.RelaxedTask``)."""
        def rows(lists) -> tuple[np.ndarray, np.ndarray]:
            ptr = np.zeros(len(lists) + 1, dtype=np.int32)
            ptr[1:] = np.cumsum([len(x) for x in lists])
            idx = np.fromiter((v for x in lists for v in x), dtype=np.int32, count=int(ptr[-1]))
            return ptr, idx

        pre_ptr, pre_idx = rows(rt.pre)
        add_ptr, add_idx = rows(rt.add)
        preof_ptr, preof_idx = rows(rt.pre_of)
        ach_ptr, ach_idx = rows(rt.achievers)
        n = rt.n
        return cls(n, rt.n_facts, rt.fact_i, rt.fact_g, rt.goal_op,
                   np.array([a for a in range(n) if rt.want_true >> a & 1], dtype=np.int32),
                   np.array([a for a in range(n) if rt.want_false >> a & 1], dtype=np.int32),
                   pre_ptr, pre_idx, add_ptr, add_idx, preof_ptr, preof_idx, ach_ptr, ach_idx,
                   np.array(rt.cost, dtype=np.int64), max(1, (n + 7) // 8),
                   [2 * (int(add_ptr[-1]) + rt.n_facts + len(rt.pre)) + 16])

    def state(self, s: int) -> np.ndarray:
        """The bytes of state ``s`` as the kernels read it."""
        return np.frombuffer(s.to_bytes(self.n_bytes, "little"), dtype=np.uint8)

    def hmax(self, s: int) -> int:
        """h_max of ``s`` (``UNREACHED`` for a dead end)."""
        return self.bound("hmax", UNREACHED)(s)

    def lmcut(self, s: int, tie: int = 0) -> int:
        """LM-cut of ``s`` with supporter ties broken as ``tie`` says (``UNREACHED`` for a dead end)."""
        return self.bound("lmcut", UNREACHED, tie)(s)

    def bound(self, name: str, dead_end, tie: int = 0):
        """The kernel called ``name`` (``hmax`` or ``lmcut``) as a one-argument function of a state
        with this task's arrays bound, ``dead_end`` for a dead end: the search calls it once per
        state, so the arrays are not looked up per call (about a tenth of an evaluation); LM-cut
        breaks its supporter ties as ``tie`` says (``lmcut_value``)."""
        if name == "hmax":
            kernel = hmax_value
            args = (self.n_atoms, self.fact_i, self.fact_g, self.goal_op, self.true_atoms,
                    self.false_atoms, self.pre_ptr, self.add_ptr, self.add_idx, self.preof_ptr,
                    self.preof_idx, self.cost)
        elif name == "lmcut":
            kernel = lmcut_value
            args = (self.n_atoms, self.fact_i, self.fact_g, self.true_atoms, self.false_atoms,
                    self.pre_ptr, self.pre_idx, self.add_ptr, self.add_idx, self.preof_ptr,
                    self.preof_idx, self.ach_ptr, self.ach_idx, self.cost)
        else:
            raise ValueError(f"unknown kernel {name!r} (known: hmax, lmcut)")
        cap, n_bytes, frombuffer, u8 = self.cap, self.n_bytes, np.frombuffer, np.uint8
        after = (tie,) if name == "lmcut" else ()     # LM-cut's ``tie`` comes after ``cap``

        def value(s: int):
            st = frombuffer(s.to_bytes(n_bytes, "little"), dtype=u8)
            v = kernel(st, *args, cap[0], *after)
            while v == OVERFLOW:
                cap[0] *= 2
                v = kernel(st, *args, cap[0], *after)
            return dead_end if v >= UNREACHED else int(v)

        return value


# -- a binary min-heap of int64 keys (value << 32 | order) with a payload per key -----------------
@njit(cache=True, inline="always")
def _push(keys, items, size, key, item):
    """Push ``key`` with ``item`` (the caller made room: ``size < len(keys)``); the new size."""
    i = size
    while i > 0:
        parent = (i - 1) >> 1
        if keys[parent] <= key:
            break
        keys[i] = keys[parent]
        items[i] = items[parent]
        i = parent
    keys[i] = key
    items[i] = item
    return size + 1


@njit(cache=True, inline="always")
def _pop(keys, items, size):
    key = keys[0]
    item = items[0]
    size -= 1
    last_key = keys[size]
    last_item = items[size]
    i = 0
    while True:
        child = 2 * i + 1
        if child >= size:
            break
        if child + 1 < size and keys[child + 1] < keys[child]:
            child += 1
        if keys[child] >= last_key:
            break
        keys[i] = keys[child]
        items[i] = items[child]
        i = child
    if size > 0:
        keys[i] = last_key
        items[i] = last_item
    return key, item, size


@njit(cache=True)
def _start_facts(state, n_atoms, fact_i, true_atoms, false_atoms):
    """The relevant facts of ``state`` (true atoms, then false ones, then ``I``) in that order."""
    out = np.empty(true_atoms.shape[0] + false_atoms.shape[0] + 1, dtype=np.int32)
    return out[:_start_into(out, state, n_atoms, fact_i, true_atoms, false_atoms)]


@njit(cache=True)
def _start_into(out, state, n_atoms, fact_i, true_atoms, false_atoms):
    """``_start_facts`` written to ``out`` (room for every relevant fact and ``I``); their number."""
    k = 0
    for a in true_atoms:
        if state[a >> 3] >> (a & 7) & 1:
            out[k] = a
            k += 1
    for a in false_atoms:
        if not state[a >> 3] >> (a & 7) & 1:
            out[k] = n_atoms + a
            k += 1
    out[k] = fact_i
    return k + 1


@njit(cache=True)
def hmax_value(state, n_atoms, fact_i, fact_g, goal_op, true_atoms, false_atoms, pre_ptr,
               add_ptr, add_idx, preof_ptr, preof_idx, cost, cap):
    """h_max of ``state``: a generalised Dijkstra exploration that stops when ``G`` is reached."""
    n_facts = preof_ptr.shape[0] - 1
    hf = np.full(n_facts, UNREACHED, dtype=np.int64)
    unsat = (pre_ptr[1:] - pre_ptr[:-1]).astype(np.int32)
    keys = np.empty(cap, dtype=np.int64)
    items = np.empty(cap, dtype=np.int32)
    size = 0
    order = np.int64(0)
    for f in _start_facts(state, n_atoms, fact_i, true_atoms, false_atoms):
        hf[f] = 0
        if size == cap:
            return OVERFLOW
        size = _push(keys, items, size, order, f)
        order += 1
    while size:
        key, f, size = _pop(keys, items, size)
        v = key >> _SHIFT
        if hf[f] != v:
            continue
        for j in range(preof_ptr[f], preof_ptr[f + 1]):
            o = preof_idx[j]
            unsat[o] -= 1
            if unsat[o]:
                continue
            if o == goal_op:
                return v
            nv = v + cost[o]
            for k in range(add_ptr[o], add_ptr[o + 1]):
                e = add_idx[k]
                if nv < hf[e]:
                    hf[e] = nv
                    if size == cap:
                        return OVERFLOW
                    size = _push(keys, items, size, (nv << _SHIFT) | order, e)
                    order += 1
    return hf[fact_g]


@njit(cache=True, inline="always")
def _sup_append(sup_head, sup_tail, ent_op, ent_next, n_ent, f, o):
    """Append operator ``o`` to fact ``f``'s supporter list (the caller made room); the new count."""
    ent_op[n_ent] = o
    ent_next[n_ent] = -1
    if sup_head[f] < 0:
        sup_head[f] = n_ent
    else:
        ent_next[sup_tail[f]] = n_ent
    sup_tail[f] = n_ent
    return n_ent + 1


@njit(cache=True)
def _new_effects(full_ptr, full_idx, hf, ptr, idx):
    """Each operator's effects without the facts of the state (``hf == 0`` before the
    exploration), written to ``ptr``/``idx``: a fact of the state is reached at cost 0 and is
    never in the goal zone while h_max(G) > 0, so an edge into it changes neither h_max nor a
    cut; on the vault (every move adds "not at" each other cabinet) they are most edges."""
    n_ops = full_ptr.shape[0] - 1
    k = 0
    for o in range(n_ops):
        ptr[o] = k
        for j in range(full_ptr[o], full_ptr[o + 1]):
            e = full_idx[j]
            if hf[e] != 0:
                idx[k] = e
                k += 1
    ptr[n_ops] = k


@njit(cache=True)
def _compute_hmax(start, hf, unsat, supp, cost, preof_ptr, preof_idx, add_ptr, add_idx,
                  sup_head, sup_tail, ent_op, ent_next, keys, items, cap, lifo, ach):
    """h_max of every fact from ``start`` (whose ``hf`` are 0), each reached operator's supporter
    (the precondition that made it applicable), the supporter lists and in ``ach`` the operator
    that last lowered each fact's h_max; the entries used, or -1 when ``cap`` was too small."""
    size = 0
    order = np.int64(0)
    for f in start:
        size = _push(keys, items, size, order, f)
        order += 1
    n_ent = 0
    while size:
        key, f, size = _pop(keys, items, size)
        v = key >> _SHIFT
        if hf[f] != v:
            continue
        for j in range(preof_ptr[f], preof_ptr[f + 1]):
            o = preof_idx[j]
            unsat[o] -= 1
            if unsat[o]:
                continue
            supp[o] = f
            if n_ent == cap:
                return -1
            n_ent = _sup_append(sup_head, sup_tail, ent_op, ent_next, n_ent, f, o)
            nv = v + cost[o]
            for k in range(add_ptr[o], add_ptr[o + 1]):
                e = add_idx[k]
                if nv < hf[e]:
                    hf[e] = nv
                    ach[e] = o
                    if size == cap:
                        return -1
                    size = _push(keys, items, size, (nv << _SHIFT) | (_LOW - order if lifo else order), e)
                    order += 1
    return n_ent


@njit(cache=True)
def _goal_plateau(fact_g, ach_ptr, ach_idx, pre_ptr, pre_idx, cost, hf, supp, supp_cost, zone,
                  enters, mark, zops, n_zops, stack, pos, sup_head, sup_tail, ent_op, ent_next, n_ent,
                  cap, detect):
    """Mark in ``zone`` the facts with a zero-cost path to ``G`` through supporters, depth first
    in the order of Fast Downward's recursive ``mark_goal_plateau``. With ``detect`` (bit 0 goal
    zone, bit 1 border detection; Lauer and Fickert 2020) a zero-cost achiever's supporter moves,
    among its preconditions of the supporter's h_max, to the first one that has no zero-cost
    achiever (border) or is already in the zone. ``zone[f] == mark`` says ``f`` is in the zone
    (a stamp per round: nothing to clear), ``enters[o] == mark`` that operator ``o`` adds a fact of
    the zone (every achiever of a zone fact is visited here, so ``_find_cut`` need not scan the
    effects; they are listed in ``zops``, their number in ``n_zops[0]``). The entries used, or -1
    when ``cap`` was too small."""
    n_zops[0] = 0
    zone[fact_g] = mark
    stack[0] = fact_g
    pos[0] = ach_ptr[fact_g]
    top = 1
    while top:
        f = stack[top - 1]
        j = pos[top - 1]
        if j == ach_ptr[f + 1]:
            top -= 1
            continue
        pos[top - 1] = j + 1
        o = ach_idx[j]
        if enters[o] != mark:
            enters[o] = mark
            zops[n_zops[0]] = o
            n_zops[0] += 1
        if cost[o] != 0:
            continue
        if detect and supp[o] >= 0:
            for k in range(pre_ptr[o], pre_ptr[o + 1]):
                q = pre_idx[k]
                if hf[q] != supp_cost[o]:
                    continue
                chosen = False
                if detect & 2:
                    chosen = True
                    for x in range(ach_ptr[q], ach_ptr[q + 1]):
                        if cost[ach_idx[x]] == 0:
                            chosen = False
                            break
                if not chosen and detect & 1 and zone[q] == mark:
                    chosen = True
                if chosen:
                    if q != supp[o]:
                        supp[o] = q
                        if n_ent == cap:
                            return -1
                        n_ent = _sup_append(sup_head, sup_tail, ent_op, ent_next, n_ent, q, o)
                    break
        p = supp[o]
        if p >= 0 and zone[p] != mark:
            zone[p] = mark
            stack[top] = p
            pos[top] = ach_ptr[p]
            top += 1
    return n_ent


@njit(cache=True, inline="always")
def _unlink(f, prev, nx, sup_head, sup_tail, ent_next):
    """Drop the supporter-list entry between ``prev`` and ``nx`` of fact ``f`` (a stale one)."""
    if prev < 0:
        sup_head[f] = nx
    else:
        ent_next[prev] = nx
    if nx < 0:
        sup_tail[f] = prev


@njit(cache=True)
def _find_cut(start, n_start, roots, n_roots, supp, sup_head, sup_tail, ent_op, ent_next, add_ptr,
              add_idx, enters, mark, reached, in_cut, stack, cut, target):
    """From the state along supporter edges without entering the zone (``enters[o] == mark``,
    from ``_goal_plateau``): the operators whose edge would enter it are written to ``cut`` (in
    the order found); their number. ``reached[f] == mark`` for a fact reached this round. The
    stale entries met (an operator whose supporter moved on) are unlinked from their list, as
    ``heuristics.LMCut.find_cut`` drops them: every round walks these lists again. The walk
    stops once ``target`` operators are cut (``_cut_target``: no other can be found)."""
    for i in range(n_start):
        reached[start[i]] = mark
    top = 0
    for i in range(n_roots):
        stack[top] = roots[i]
        top += 1
    n_cut = 0
    while top:
        top -= 1
        f = stack[top]
        prev = -1
        x = sup_head[f]
        while x >= 0:
            o = ent_op[x]
            nx = ent_next[x]
            if supp[o] != f:
                _unlink(f, prev, nx, sup_head, sup_tail, ent_next)
                x = nx
                continue
            prev = x
            x = nx
            if in_cut[o]:
                continue
            if enters[o] == mark:
                cut[n_cut] = o
                n_cut += 1
                in_cut[o] = 1
                if n_cut == target:
                    while x >= 0:   # the rest of this list's stale entries unlinked too
                        nx = ent_next[x]
                        if supp[ent_op[x]] != f:
                            _unlink(f, prev, nx, sup_head, sup_tail, ent_next)
                        else:
                            prev = x
                        x = nx
                    return n_cut
                continue
            for k in range(add_ptr[o], add_ptr[o + 1]):
                e = add_idx[k]
                if reached[e] != mark:
                    reached[e] = mark
                    stack[top] = e
                    top += 1
    return n_cut


#: how far ``_chain_cut`` follows the achievers back before it leaves the cut to ``_find_cut``
CHAIN_STEPS = 64


@njit(cache=True)
def _chain_cut(zops, n_zops, supp, zone, enters, mark, ach, rootm, root_mark, cut):
    """The cut when only one operator can be in it (``_cut_target`` is 1), found without the
    walk of ``_find_cut``: 1 (the operator in ``cut[0]``) when its supporter is reached from a
    root along achievers (``ach``) that enter no zone fact, each an edge the walk would take (an
    operator is on its supporter's list, and it adds the fact it lowered), so the walk would
    cut that operator and no other; -1 when the chain does not show it (the walk decides). On
    the vault each round's one cut is a move or a survey two or three edges from the state,
    where the walk visits every cabinet first."""
    o = -1
    for i in range(n_zops):
        p = supp[zops[i]]
        if p >= 0 and zone[p] != mark:
            o = zops[i]
            break
    p = supp[o]
    for _ in range(CHAIN_STEPS):
        if rootm[p] == root_mark:
            cut[0] = o
            return 1
        a = ach[p]
        if a < 0 or enters[a] == mark:
            return -1
        p = supp[a]
        if p < 0:
            return -1
    return -1


@njit(cache=True)
def _cut_target(zops, n_zops, supp, zone, mark):
    """How many operators the cut can hold: those adding a zone fact whose supporter is outside
    the zone (a supporter in the zone is never reached by ``_find_cut``)."""
    n = 0
    for i in range(n_zops):
        p = supp[zops[i]]
        if p >= 0 and zone[p] != mark:
            n += 1
    return n


@njit(cache=True)
def _update_hmax(cut, n_cut, hf, supp, supp_cost, cost, pre_ptr, pre_idx, add_ptr, add_idx,
                 sup_head, sup_tail, ent_op, ent_next, n_ent, keys, items, cap, later, ach):
    """h_max after the cut's costs fell: only what got cheaper is propagated (Fast Downward's
    ``first_exploration_incremental``), popping equal values last in, first out (``ach`` kept
    as in ``_compute_hmax``); the entries used, or -1 when ``cap`` was too small."""
    size = 0
    order = np.int64(0)
    for c in range(n_cut):
        o = cut[c]
        nv = supp_cost[o] + cost[o]
        for k in range(add_ptr[o], add_ptr[o + 1]):
            e = add_idx[k]
            if nv < hf[e]:
                hf[e] = nv
                ach[e] = o
                if size == cap:
                    return -1
                size = _push(keys, items, size, (nv << _SHIFT) | (_LOW - order), e)
                order += 1
    while size:
        key, f, size = _pop(keys, items, size)
        v = key >> _SHIFT
        if hf[f] != v:
            continue
        prev = -1
        x = sup_head[f]
        while x >= 0:
            o = ent_op[x]
            nx = ent_next[x]
            if supp[o] != f:    # stale: unlinked (as in ``_find_cut``)
                _unlink(f, prev, nx, sup_head, sup_tail, ent_next)
                x = nx
                continue
            prev = x
            x = nx
            if supp_cost[o] <= v:
                continue
            old = supp_cost[o]
            best = f
            for k in range(pre_ptr[o], pre_ptr[o + 1]):
                q = pre_idx[k]
                # a tie moves the supporter only to a fact of positive h_max: a fact of the
                # state (h_max 0) that supported nothing in the first exploration is no root of
                # ``_find_cut``, so an operator it supported would be missed (and the cut no
                # landmark: LM-cut above h*, found by test_goap_ties)
                if hf[q] > hf[best] or (later and hf[q] == hf[best] and hf[q] > 0):
                    best = q
            if best != f:
                supp[o] = best
                if n_ent == cap:
                    return -1
                n_ent = _sup_append(sup_head, sup_tail, ent_op, ent_next, n_ent, best, o)
            supp_cost[o] = hf[best]
            if supp_cost[o] != old:
                nv = supp_cost[o] + cost[o]
                for k in range(add_ptr[o], add_ptr[o + 1]):
                    e = add_idx[k]
                    if nv < hf[e]:
                        hf[e] = nv
                        ach[e] = o
                        if size == cap:
                            return -1
                        size = _push(keys, items, size, (nv << _SHIFT) | (_LOW - order), e)
                        order += 1
    return n_ent


@njit(cache=True)
def lmcut_workspace(n_atoms, true_atoms, false_atoms, pre_ptr, full_idx, preof_ptr, cap):
    """The arrays one LM-cut evaluation works in, made once per search and passed to
    ``lmcut_into`` for every state (fresh arrays per call were about a tenth of an evaluation):
    ``cap`` entries for the queue and the supporter lists, and ``epoch`` for the stamps of the
    goal zone, the operators entering it and the facts reached, which need no clearing."""
    n_facts = preof_ptr.shape[0] - 1
    n_ops = pre_ptr.shape[0] - 1
    n_start = true_atoms.shape[0] + false_atoms.shape[0] + 1
    return (np.empty(n_ops, dtype=np.int64),            # 0 cost (the cuts lower it)
            np.empty(n_facts, dtype=np.int64),          # 1 hf, h_max per fact
            np.empty(n_ops, dtype=np.int32),            # 2 supp, the supporter per operator
            np.empty(n_facts, dtype=np.int32),          # 3 sup_head
            np.empty(n_facts, dtype=np.int32),          # 4 sup_tail
            np.empty(cap, dtype=np.int32),              # 5 ent_op
            np.empty(cap, dtype=np.int32),              # 6 ent_next
            np.empty(cap, dtype=np.int64),              # 7 keys (the heap)
            np.empty(cap, dtype=np.int32),              # 8 items
            np.empty(n_ops, dtype=np.int32),            # 9 unsat
            np.empty(n_ops, dtype=np.int64),            # 10 supp_cost
            np.zeros(n_facts, dtype=np.int64),          # 11 zone (stamps)
            np.zeros(n_facts, dtype=np.int64),          # 12 reached (stamps)
            np.zeros(n_ops, dtype=np.int64),            # 13 enters (stamps)
            np.zeros(n_ops, dtype=np.uint8),            # 14 in_cut
            np.empty(n_facts + 1, dtype=np.int32),      # 15 stack
            np.empty(n_facts + 1, dtype=np.int32),      # 16 pos
            np.empty(n_ops, dtype=np.int32),            # 17 cut
            np.empty(n_start, dtype=np.int32),          # 18 start
            np.empty(n_start, dtype=np.int32),          # 19 roots
            np.empty(n_ops + 1, dtype=np.int32),        # 20 add_ptr (the new effects)
            np.empty(max(full_idx.shape[0], 1), dtype=np.int32),    # 21 add_idx
            (pre_ptr[1:] - pre_ptr[:-1]).astype(np.int32),          # 22 preconditions per operator
            np.zeros(1, dtype=np.int64),                # 23 epoch, the last stamp used
            np.empty(n_ops, dtype=np.int32),            # 24 zops, the operators entering the zone
            np.zeros(1, dtype=np.int64),                # 25 their number
            np.zeros(n_ops, dtype=np.int64),            # 26 lm, per operator the costs of its cuts
            np.empty(n_ops, dtype=np.int32),            # 27 lm_ops, the operators of positive lm
            np.zeros(2, dtype=np.int64),                # 28 their number; 1 once the value is done
            np.empty(n_facts, dtype=np.int32),          # 29 ach, the operator that set hf last
            np.zeros(n_facts, dtype=np.int64))          # 30 the roots of the cut search (stamps)


@njit(cache=True)
def lmcut_value(state, n_atoms, fact_i, fact_g, true_atoms, false_atoms, pre_ptr, pre_idx,
                full_ptr, full_idx, preof_ptr, preof_idx, ach_ptr, ach_idx, base_cost, cap, tie=0):
    """LM-cut of ``state`` in a workspace of its own (``lmcut_into``)."""
    ws = lmcut_workspace(n_atoms, true_atoms, false_atoms, pre_ptr, full_idx, preof_ptr, cap)
    return lmcut_into(ws, state, n_atoms, fact_i, fact_g, true_atoms, false_atoms, pre_ptr, pre_idx,
                      full_ptr, full_idx, preof_ptr, preof_idx, ach_ptr, ach_idx, base_cost, tie)


@njit(cache=True)
def lmcut_into(ws, state, n_atoms, fact_i, fact_g, true_atoms, false_atoms, pre_ptr, pre_idx,
               full_ptr, full_idx, preof_ptr, preof_idx, ach_ptr, ach_idx, base_cost, tie=0):
    """LM-cut of ``state``: ``_compute_hmax``, then rounds of ``_goal_plateau``, ``_find_cut``, the
    cut's cheapest cost taken off every cut operator, and ``_update_hmax``, until h_max(G) is 0.

    The effects are trimmed to those that are not facts of the state (``_new_effects``). The
    cuts are recorded in the workspace: ``lm[o]`` is the sum of the costs of the cuts holding
    operator ``o`` (so the value less ``lm[o]`` is the cost of the cuts without ``o``, a lower
    bound for the state ``o`` leads to: Pommerening and Helmert 2013), ``lm_n[1]`` is 1 once the
    value is complete (0 after a dead end or an ``OVERFLOW``). ``tie``
    chooses among supporters of equal h_max: 0 as Fast Downward's default (first in, first out
    in the first exploration, a supporter replaced only by a costlier precondition, and goal
    zone and border detection in ``_goal_plateau``); bit 0 last in, first out in the first
    exploration; bit 1 the later of equal preconditions in the update; bit 2 the published
    choice (no detection: Fast Downward before its issue1228). Every choice is a valid h_max
    supporter, so every ``tie`` gives an admissible value (they differ: elevators/task04's
    initial state 12, 12, 9, 9 and 10, 10, 11, 12 with bit 2)."""
    (cost, hf, supp, sup_head, sup_tail, ent_op, ent_next, keys, items, unsat, supp_cost, zone,
     reached, enters, in_cut, stack, pos, cut, start, roots, add_ptr, add_idx, n_pre, epoch, zops,
     n_zops, lm, lm_ops, lm_n, ach, rootm) = ws
    cap = ent_op.shape[0]
    n_ops = pre_ptr.shape[0] - 1
    for i in range(lm_n[0]):
        lm[lm_ops[i]] = 0
    lm_n[0] = 0
    lm_n[1] = 0
    cost[:] = base_cost
    hf[:] = UNREACHED
    supp[:] = -1
    sup_head[:] = -1
    ach[:] = -1
    unsat[:] = n_pre
    n_start = _start_into(start, state, n_atoms, fact_i, true_atoms, false_atoms)
    if n_start > cap:
        return OVERFLOW
    for i in range(n_start):
        hf[start[i]] = 0
    _new_effects(full_ptr, full_idx, hf, add_ptr, add_idx)
    n_ent = _compute_hmax(start[:n_start], hf, unsat, supp, cost, preof_ptr, preof_idx, add_ptr,
                          add_idx, sup_head, sup_tail, ent_op, ent_next, keys, items, cap, tie & 1,
                          ach)
    if n_ent < 0:
        return OVERFLOW
    if hf[fact_g] >= UNREACHED:
        return UNREACHED
    for o in range(n_ops):
        supp_cost[o] = hf[supp[o]] if supp[o] >= 0 else UNREACHED
    detect = 0 if tie & 4 else 3
    # the roots of the cut search: I first on the stack (so popped last), then the state's facts
    n_roots = 0
    for first in (True, False):
        for i in range(n_start):
            f = start[i]
            if (f == fact_i) == first and sup_head[f] >= 0:
                roots[n_roots] = f
                n_roots += 1
    epoch[0] += 1
    root_mark = epoch[0]
    for i in range(n_roots):
        rootm[roots[i]] = root_mark
    total = np.int64(0)
    while hf[fact_g]:
        epoch[0] += 1
        mark = epoch[0]
        n_ent = _goal_plateau(fact_g, ach_ptr, ach_idx, pre_ptr, pre_idx, cost, hf, supp, supp_cost,
                              zone, enters, mark, zops, n_zops, stack, pos, sup_head, sup_tail,
                              ent_op, ent_next, n_ent, cap, detect)
        if n_ent < 0:
            return OVERFLOW
        target = _cut_target(zops, n_zops[0], supp, zone, mark)
        n_cut = _chain_cut(zops, n_zops[0], supp, zone, enters, mark, ach, rootm, root_mark,
                           cut) if target == 1 else -1
        if n_cut < 0:
            n_cut = _find_cut(start, n_start, roots, n_roots, supp, sup_head, sup_tail, ent_op,
                              ent_next, add_ptr, add_idx, enters, mark, reached, in_cut, stack, cut,
                              target)
        m = UNREACHED
        for c in range(n_cut):
            m = min(m, cost[cut[c]])
        total += m
        for c in range(n_cut):
            o = cut[c]
            cost[o] -= m
            in_cut[o] = 0
            if m > 0:
                if lm[o] == 0:
                    lm_ops[lm_n[0]] = o
                    lm_n[0] += 1
                lm[o] += m
        n_ent = _update_hmax(cut, n_cut, hf, supp, supp_cost, cost, pre_ptr, pre_idx, add_ptr, add_idx,
                             sup_head, sup_tail, ent_op, ent_next, n_ent, keys, items, cap,
                             tie & 2, ach)
        if n_ent < 0:
            return OVERFLOW
    lm_n[1] = 1
    return total
