"""FF's relaxed exploration of ``compiled.Compiled.analyse`` on flat integer arrays, compiled with numba.

The kernel computes exactly what ``Compiled.analyse`` computes in Python (Hoffmann & Nebel 2001:
the layered exploration of the delete relaxation, a relaxed plan extracted backwards from the
cheapest reached goal clause, its size as the heuristic, its operators applicable in the state
as the helpful ones; and, with liveness, the atoms that some fired unit's operator or the goal
reads). The relaxed units, their preconditions and adds, the facts' waiting lists and the goal
clauses are compressed rows (``FlatAnalysis``); a state reaches the kernel as its bytes
(``int.to_bytes``, little-endian, bit ``i`` = atom ``i``) and the live atoms come back the same way.

The relaxed plan is the closure of the achievers from the chosen goal clause, which does not
depend on the order it is walked in, so h and the helpful operators are the same sets as the
Python formulation's; the goal clause is chosen the same way (the first of least level).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from .compiled import bits


def _rows(lists) -> tuple[np.ndarray, np.ndarray]:
    """``lists`` as compressed rows: ``ptr`` (one more than rows) and ``idx``."""
    ptr = np.zeros(len(lists) + 1, dtype=np.int32)
    ptr[1:] = np.cumsum([len(x) for x in lists])
    idx = np.fromiter((v for x in lists for v in x), dtype=np.int32, count=int(ptr[-1]))
    return ptr, idx


def _atoms(m: int) -> list[int]:
    """The atoms of mask ``m``, lowest first."""
    return list(bits(m))


@dataclass(frozen=True)
class FlatAnalysis:
    """The relaxed-exploration tables of a ``Compiled`` as int32 arrays (see the module docstring)."""

    n_atoms: int
    n_bytes: int
    pos_atoms: np.ndarray       # atoms whose "true" fact some unit or the goal reads
    neg_atoms: np.ndarray       # atoms whose "false" fact some unit or the goal reads
    need: np.ndarray            # per unit, its distinct precondition facts
    free: np.ndarray            # units without a precondition
    wait_ptr: np.ndarray
    wait_idx: np.ndarray
    add_ptr: np.ndarray
    add_idx: np.ndarray
    pre_ptr: np.ndarray
    pre_idx: np.ndarray
    unit_op: np.ndarray
    goal_ptr: np.ndarray
    goal_idx: np.ndarray
    reads_ptr: np.ndarray       # per operator, the atoms it reads
    reads_idx: np.ndarray
    goal_reads: np.ndarray      # the atoms the goal reads
    n_ops: int
    trig_ptr: np.ndarray        # per atom, the precondition clauses it triggers (``Compiled.trigger``)
    trig_op: np.ndarray
    trig_pos_ptr: np.ndarray    # per triggered clause, its positive and negative atoms
    trig_pos: np.ndarray
    trig_neg_ptr: np.ndarray
    trig_neg: np.ndarray
    free_op: np.ndarray         # the clauses without a positive atom: operator and negative atoms
    free_neg_ptr: np.ndarray
    free_neg: np.ndarray

    @classmethod
    def of(cls, c) -> "FlatAnalysis":
        """Flatten the tables of ``c`` (a ``compiled.Compiled``)."""
        n = c.n
        wait_ptr, wait_idx = _rows(c.waiting)
        add_ptr, add_idx = _rows(c.unit_add)
        pre_ptr, pre_idx = _rows(c.unit_pre)
        goal_ptr, goal_idx = _rows(c.goal_units)
        reads_ptr, reads_idx = _rows([_atoms(r) for r in c.reads])
        triggered = [c.trigger.get(a, ()) for a in range(n)]
        trig_ptr = np.zeros(n + 1, dtype=np.int32)
        trig_ptr[1:] = np.cumsum([len(x) for x in triggered])
        flat = [x for row in triggered for x in row]
        trig_pos_ptr, trig_pos = _rows([_atoms(p) for _, p, _ in flat])
        trig_neg_ptr, trig_neg = _rows([_atoms(q) for _, _, q in flat])
        free_neg_ptr, free_neg = _rows([_atoms(q) for _, _, q in c.untriggered])
        return cls(n, max(1, (n + 7) // 8),
                   np.array(_atoms(c.pos_used), dtype=np.int32), np.array(_atoms(c.neg_used), dtype=np.int32),
                   np.array(c.unit_need, dtype=np.int32), np.array(c.free_units, dtype=np.int32),
                   wait_ptr, wait_idx, add_ptr, add_idx, pre_ptr, pre_idx,
                   np.array(c.unit_op, dtype=np.int32), goal_ptr, goal_idx, reads_ptr, reads_idx,
                   np.array(_atoms(c.goal_reads), dtype=np.int32), len(c.reads),
                   trig_ptr, np.array([o for o, _, _ in flat], dtype=np.int32), trig_pos_ptr, trig_pos,
                   trig_neg_ptr, trig_neg, np.array([o for o, _, _ in c.untriggered], dtype=np.int32),
                   free_neg_ptr, free_neg)

    def applicable(self, s: int) -> list[int]:
        """The operators applicable in ``s``, in task order (``Compiled.applicable``)."""
        state = np.frombuffer(s.to_bytes(self.n_bytes, "little"), dtype=np.uint8)
        return applicable_ops(state, self.n_atoms, self.n_ops, self.trig_ptr, self.trig_op, self.trig_pos_ptr,
                              self.trig_pos, self.trig_neg_ptr, self.trig_neg, self.free_op,
                              self.free_neg_ptr, self.free_neg).tolist()

    def analyse(self, s: int, liveness: bool) -> tuple[int, np.ndarray, int]:
        """``(h or -1 for a dead end, helpful operators, live atoms as a mask or -1 without liveness)``."""
        state = np.frombuffer(s.to_bytes(self.n_bytes, "little"), dtype=np.uint8)
        h, helpful, live = ff_analyse(state, self.n_atoms, liveness, self.pos_atoms, self.neg_atoms,
                                      self.need, self.free, self.wait_ptr, self.wait_idx, self.add_ptr,
                                      self.add_idx, self.pre_ptr, self.pre_idx, self.unit_op,
                                      self.goal_ptr, self.goal_idx, self.reads_ptr, self.reads_idx,
                                      self.goal_reads, self.n_ops)
        return int(h), helpful, int.from_bytes(live.tobytes(), "little") if liveness else -1


@njit(cache=True)
def _goal_clause(level, goal_ptr, goal_idx):
    """The first goal clause of least level among those all of whose facts are reached; -1: none."""
    best = -1
    best_level = 0
    for g in range(goal_ptr.shape[0] - 1):
        worst = 0
        ok = True
        for j in range(goal_ptr[g], goal_ptr[g + 1]):
            v = level[goal_idx[j]]
            if v < 0:
                ok = False
                break
            if v > worst:
                worst = v
        if ok and (best < 0 or worst < best_level):
            best = g
            best_level = worst
    return best


@njit(cache=True)
def _relaxed_plan(g, level, achiever, goal_ptr, goal_idx, pre_ptr, pre_idx, unit_op, n_ops):
    """FF's relaxed plan from goal clause ``g``: ``(its operators' number, its helpful operators)``."""
    n_units = pre_ptr.shape[0] - 1
    in_plan = np.zeros(n_units, dtype=np.uint8)
    done = np.zeros(level.shape[0], dtype=np.uint8)
    op_seen = np.zeros(n_ops, dtype=np.uint8)
    helpful_seen = np.zeros(n_ops, dtype=np.uint8)
    helpful = np.empty(n_ops, dtype=np.int32)
    n_helpful = 0
    stack = np.empty(level.shape[0] + pre_idx.shape[0] + 1, dtype=np.int32)
    top = 0
    for j in range(goal_ptr[g], goal_ptr[g + 1]):
        f = goal_idx[j]
        if level[f] > 0:
            stack[top] = f
            top += 1
    h = 0
    while top:
        top -= 1
        f = stack[top]
        if done[f]:
            continue
        done[f] = 1
        u = achiever[f]
        if in_plan[u]:
            continue
        in_plan[u] = 1
        o = unit_op[u]
        if not op_seen[o]:
            op_seen[o] = 1
            h += 1
        applicable = True
        for j in range(pre_ptr[u], pre_ptr[u + 1]):
            q = pre_idx[j]
            if level[q] > 0:
                applicable = False
                if not done[q]:
                    stack[top] = q
                    top += 1
        if applicable and not helpful_seen[o]:
            helpful_seen[o] = 1
            helpful[n_helpful] = o
            n_helpful += 1
    return h, helpful[:n_helpful]


@njit(cache=True)
def ff_analyse(state, n_atoms, liveness, pos_atoms, neg_atoms, need0, free, wait_ptr, wait_idx,
               add_ptr, add_idx, pre_ptr, pre_idx, unit_op, goal_ptr, goal_idx, reads_ptr,
               reads_idx, goal_reads, n_ops):
    """FF's layered exploration of ``state`` (``Compiled.analyse``): ``(h or -1, helpful, live bytes)``."""
    n_facts = 2 * n_atoms
    level = np.full(n_facts, -1, dtype=np.int32)
    achiever = np.full(n_facts, -1, dtype=np.int32)
    need = need0.copy()
    n_units = need.shape[0]
    fired = np.zeros(n_units, dtype=np.uint8)
    layer = np.empty(n_facts, dtype=np.int32)
    nxt = np.empty(n_facts, dtype=np.int32)
    pending = np.empty(n_units, dtype=np.int32)
    n_layer = 0
    for a in pos_atoms:
        if state[a >> 3] >> (a & 7) & 1:
            layer[n_layer] = a
            n_layer += 1
    for a in neg_atoms:
        if not state[a >> 3] >> (a & 7) & 1:
            layer[n_layer] = n_atoms + a
            n_layer += 1
    for k in range(n_layer):
        level[layer[k]] = 0
    n_pending = 0
    for u in free:
        pending[n_pending] = u
        n_pending += 1
    depth = 0
    goal_at = -1
    while True:
        if goal_at < 0 and _goal_clause(level, goal_ptr, goal_idx) >= 0:
            goal_at = depth
            if not liveness:
                break
        for k in range(n_layer):
            f = layer[k]
            for j in range(wait_ptr[f], wait_ptr[f + 1]):
                u = wait_idx[j]
                need[u] -= 1
                if need[u] == 0:
                    pending[n_pending] = u
                    n_pending += 1
        if n_pending == 0:
            break
        depth += 1
        n_next = 0
        for k in range(n_pending):
            u = pending[k]
            fired[u] = 1
            for j in range(add_ptr[u], add_ptr[u + 1]):
                f = add_idx[j]
                if level[f] < 0:
                    level[f] = depth
                    achiever[f] = u
                    nxt[n_next] = f
                    n_next += 1
        n_pending = 0
        layer, nxt = nxt, layer
        n_layer = n_next
    live = np.zeros((n_atoms + 7) // 8 if n_atoms else 1, dtype=np.uint8)
    if liveness:
        for a in goal_reads:
            live[a >> 3] |= np.uint8(1 << (a & 7))
        op_done = np.zeros(n_ops, dtype=np.uint8)
        for u in range(n_units):
            if fired[u] and not op_done[unit_op[u]]:
                o = unit_op[u]
                op_done[o] = 1
                for j in range(reads_ptr[o], reads_ptr[o + 1]):
                    a = reads_idx[j]
                    live[a >> 3] |= np.uint8(1 << (a & 7))
    if goal_at < 0:
        return -1, np.empty(0, dtype=np.int32), live
    g = _goal_clause(level, goal_ptr, goal_idx)
    h, helpful = _relaxed_plan(g, level, achiever, goal_ptr, goal_idx, pre_ptr, pre_idx, unit_op, n_ops)
    return h, helpful, live


@njit(cache=True, inline="always")
def _all_true(state, ptr, idx, k):
    for j in range(ptr[k], ptr[k + 1]):
        a = idx[j]
        if not state[a >> 3] >> (a & 7) & 1:
            return False
    return True


@njit(cache=True, inline="always")
def _all_false(state, ptr, idx, k):
    for j in range(ptr[k], ptr[k + 1]):
        a = idx[j]
        if state[a >> 3] >> (a & 7) & 1:
            return False
    return True


@njit(cache=True)
def applicable_ops(state, n_atoms, n_ops, trig_ptr, trig_op, trig_pos_ptr, trig_pos, trig_neg_ptr,
                   trig_neg, free_op, free_neg_ptr, free_neg):
    """The operators with a precondition clause that holds in ``state``, ascending: each clause is
    looked at only when its trigger atom is true (or it has no positive atom)."""
    found = np.zeros(n_ops, dtype=np.uint8)
    for k in range(free_op.shape[0]):
        if _all_false(state, free_neg_ptr, free_neg, k):
            found[free_op[k]] = 1
    for byte in range(state.shape[0]):
        bits = np.int64(state[byte])
        while bits:
            low = bits & -bits
            a = byte * 8 + _bit_index(low)
            bits ^= low
            if a >= n_atoms:
                break
            for k in range(trig_ptr[a], trig_ptr[a + 1]):
                o = trig_op[k]
                if not found[o] and _all_true(state, trig_pos_ptr, trig_pos, k) \
                        and _all_false(state, trig_neg_ptr, trig_neg, k):
                    found[o] = 1
    return np.flatnonzero(found).astype(np.int32)


@njit(cache=True, inline="always")
def _bit_index(low):
    i = 0
    while low > 1:
        low >>= 1
        i += 1
    return i
