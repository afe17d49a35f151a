"""The A* / weighted A* / greedy best-first loop of ``search.best_first`` as a numba kernel.

The same search as the Python loop (Hart, Nilsson and Raphael 1968; the open list, the lazy
deletion, the reopening, the tie-breaking on priority, then ``h``, then insertion order), on
flat arrays so that one expansion costs what its heuristic evaluation costs:

- a state is ``n_words`` uint64 words (bit ``i`` of word ``i // 64`` is atom ``i``) in one
  growable 2-D array; its best ``g``, parent, operator, ``h`` and closed flag are parallel arrays;
- an open-addressing hash table (linear probing, a power-of-two size kept at most half full)
  maps a state's words to its index;
- the open list is a binary heap of ``(priority, h, order, g, state)`` in parallel arrays;
- successors come from ``bitset.SuccessorGenerator``'s decision tree flattened to arrays
  (Helmert 2006, section 5.3.1), sorted into operator order as the Python generator returns them;
- h_max and LM-cut are ``kernels.hmax_value`` / ``kernels.lmcut_value``, called kernel to kernel
  (the state's words viewed as the bytes those kernels read); blind and goal count inline.

So plans, costs and expansion counts are those of the Python loop (with ``ties`` 0; with other
tie orders of LM-cut, maximised lazily in ``run``, the costs under A* are the same and the
expansions fewer). The kernel returns to Python
every ``SLICE`` expansions (the caller checks its ``Deadline``) and when an array needs more
room (the caller doubles it, in Python, so ``--memory`` stays a ``MemoryError``). Tasks with
conditional effects and the heuristics without a kernel (h_add, h_FF) stay with the Python loop
(``search.kernel_unsupported`` says why).

numba's cache is keyed to this file only, to its text (numba 0.68 hashes the source; a touch
does not do): after a change to ``kernels.py`` raise ``KERNELS_REVISION`` below (its mtime also
tells ``search.loop_cached`` the cache is stale, so ``auto`` waits as for a first compile).
"""

from __future__ import annotations

import time

import numpy as np
from numba import njit

from .bitset import BitTask, SuccessorGenerator
from .heuristics import INF, RelaxedTask
from .search import kernel_unsupported
from .kernels import (OVERFLOW, UNREACHED, FlatRelaxed, hmax_value, lmcut_into, lmcut_value,
                      lmcut_workspace)
from .numba_cache import lean

#: raised with every change to ``kernels.py``, whose code this file's cached kernels contain
KERNELS_REVISION = 2
#: expansions of the first kernel call; later calls double or halve it so that one call takes
#: about ``SLICE_SECONDS`` (the deadline is checked in Python between calls)
SLICE = 16
SLICE_SECONDS = 0.05
#: the heuristics this kernel evaluates itself, by code
KINDS = {"blind": 0, "goalcount": 1, "hmax": 2, "lmcut": 3}
#: what ``run`` returns
PLAN, NO_PLAN, SLICE_DONE, GROW = 0, 1, 2, 3
#: the other LM-cut tie orders are dropped once ``TIES_PROBE`` times a power of two states were
#: asked about if at least ``TIES_WASTED`` (a fraction, numerator and denominator) of the states
#: they raised were expanded anyway (after 1000: gripper/task04 218 of 469, elevators/task01 and
#: task03 72 of 256 and 68 of 296; at the end gripper/task03 3178 of 3179, elevators/task04 and
#: task05 8857 of 28595 and 6212 of 16913)
TIES_PROBE, TIES_WASTED = 1000, (2, 5)
#: deferred evaluation is dropped once ``DEFER_PROBE`` times a power of two states were opened
#: unevaluated if at least ``DEFER_POPPED`` (a fraction) of them were popped (and so evaluated)
#: already: then the bound saves no evaluation (elevators/task03: 7,944 of 8,704; gripper/task03
#: 10,838 of 11,072; the vault, N=50: about 2 of the 50 each expansion opens; N=500: 503 of the
#: first 1000, two expansions, hence a first probe at 4000)
DEFER_PROBE, DEFER_POPPED = 4000, (1, 2)
_M64 = (1 << 64) - 1


def words(x: int, n_words: int) -> np.ndarray:
    """Bit set ``x`` (non-negative) as ``n_words`` little-endian uint64 words."""
    return np.array([(x >> (64 * k)) & _M64 for k in range(n_words)], dtype=np.uint64)


def from_words(w: np.ndarray) -> int:
    """The Python ``int`` of a state's words."""
    return int.from_bytes(w.tobytes(), "little")


def flat_tree(succ: SuccessorGenerator):
    """The decision tree as arrays: per node its immediate operators (compressed rows), the atom
    it tests (-1 at a leaf) and its on/off/always children (-1 for none)."""
    nodes: list[list] = []
    index: dict[int, int] = {}
    stack = [succ.root]
    while stack:
        node = stack.pop()
        index[id(node)] = len(nodes)
        nodes.append(node)
        for child in node[2:5]:
            if child is not None:
                stack.append(child)
    imm = [n[0] for n in nodes]
    ptr = np.zeros(len(nodes) + 1, dtype=np.int32)
    ptr[1:] = np.cumsum([len(x) for x in imm])
    idx = np.array([o for x in imm for o in x], dtype=np.int32)
    atom = np.array([n[1].bit_length() - 1 if n[1] else -1 for n in nodes], dtype=np.int32)
    kids = np.array([[index[id(c)] if c is not None else -1 for c in n[2:5]] for n in nodes],
                    dtype=np.int32).reshape(len(nodes), 3)
    return ptr, idx, atom, kids


class KernelSearch:
    """One task's arrays for ``run``; ``search`` runs a best-first search from a state."""

    def __init__(self, bt: BitTask, heuristic: str, succ: SuccessorGenerator | None = None,
                 rt: RelaxedTask | None = None):
        why = kernel_unsupported(bt, heuristic)
        if why:
            raise ValueError(f"the search kernel cannot run this task: {why}")
        self.bt = bt
        self.kind = KINDS[heuristic]
        nw = max(1, (bt.n_atoms + 63) // 64)
        self.n_words = nw
        full = (1 << (64 * nw)) - 1
        n_ops = len(bt.add)
        self.n_ops = n_ops

        def rows(masks) -> np.ndarray:
            out = np.zeros((max(n_ops, 1), nw), dtype=np.uint64)
            for i, m in enumerate(masks):
                out[i] = words(m & full, nw)
            return out

        tree = flat_tree(succ or SuccessorGenerator(bt))
        self.task = (rows(bt.pre_mask), rows(bt.pre_pos), rows(bt.keep), rows(bt.add),
                     np.array(bt.cost or (0,), dtype=np.int64), words(bt.goal_mask, nw),
                     words(bt.goal_pos, nw), *tree, np.int64(min(bt.cost, default=0)))
        if self.kind >= 2:
            rt = rt or RelaxedTask(bt)
            f = FlatRelaxed.of(rt)
            # per operator its relaxed operator (-1: dropped, it adds nothing needed), for ``_bound``
            relaxed = np.array([u[0] if u else -1 for u in rt.units] or [-1], dtype=np.int32)
            self.rel = (np.int64(f.n_atoms), np.int64(f.fact_i), np.int64(f.fact_g),
                        np.int64(f.goal_op), f.true_atoms, f.false_atoms, f.pre_ptr, f.pre_idx,
                        f.add_ptr, f.add_idx, f.preof_ptr, f.preof_idx, f.ach_ptr, f.ach_idx,
                        f.cost, relaxed)
            self.cap0 = f.cap[0]
        else:
            i32, z = np.zeros(1, dtype=np.int32), np.int64(0)
            self.rel = (z, z, z, z, i32, i32, i32, i32, i32, i32, i32, i32, i32, i32,
                        np.zeros(1, dtype=np.int64), i32)
            self.cap0 = 16

    def evaluate(self, s: int) -> int | float:
        """The heuristic value of state ``s`` as the kernel computes it (``INF`` for a dead end)."""
        cap = np.array([self.cap0], dtype=np.int64)
        v = _evaluate(self.kind, words(s, self.n_words), self.task, self.rel, cap, 0,
                      _workspace(self.rel, cap))
        return INF if v >= UNREACHED else int(v)

    def search(self, s0: int, greedy: bool, weight: float, deadline: float | None,
               ties: int = 0, deferred: bool = False):
        """``(status, ops, cost, counters, h0, seconds)``: status ``plan``, ``no_plan`` or
        ``timeout``; counters ``(expansions, generated, evaluated, reopened, until_last_jump)``;
        ``ties`` and ``deferred`` as in ``run`` (LM-cut under A* only)."""
        t0 = time.perf_counter()
        nw = self.n_words
        ties = ties if self.kind == 3 else 0
        cap = np.array([self.cap0], dtype=np.int64)
        n = 1024
        mem = _memory(n, nw)
        mem[0][0] = words(s0, nw)
        heap = _heap(n)
        # n_states, heap size, counter, expansions, generated, evaluated, reopened, jump, goal,
        # states whose h the other tie orders were asked to raise, those raised, the active orders,
        # raised and expanded, h(s0) to compute (``run`` evaluates it: no second dispatcher to
        # load from numba's cache), h(s0), the states to enter in a new hash table (after a GROW),
        # deferred evaluation, the states opened unevaluated and those of them evaluated when popped
        lazy = int(deferred and self.kind == 3 and not greedy and weight == 1.0)
        ctr = np.array([1, 0, 0, 0, 0, 1, 0, 0, -1, 0, 0, ties, 0, 1, 0, 0, lazy, 0, 0],
                       dtype=np.int64)
        layer = np.zeros(1, dtype=np.float64)
        budget = SLICE
        while True:
            t = time.perf_counter()
            code = run(self.kind, greedy, float(weight), budget, self.n_ops, self.task, self.rel,
                       mem, heap, ctr, layer, cap)
            took = time.perf_counter() - t
            if code == SLICE_DONE:
                if took < SLICE_SECONDS / 2 and budget < 1 << 20:
                    budget *= 2
                elif took > 2 * SLICE_SECONDS and budget > 1:
                    budget //= 2
            if code == GROW:
                if ctr[0] + self.n_ops + 1 > mem[0].shape[0]:
                    mem = _grown_memory(mem)
                    ctr[15] = ctr[0]    # ``run`` rebuilds the hash table first
                if ctr[1] + self.n_ops + 1 > heap[0].shape[0]:
                    heap = tuple(np.concatenate([a, np.empty_like(a)]) for a in heap)
                continue
            counters = (int(ctr[3]), int(ctr[4]), int(ctr[5]), int(ctr[6]), int(ctr[7]))
            self.tie_probe = tuple(int(x) for x in ctr[9:13])
            #: deferred evaluation kept to the end, the states opened unevaluated, those popped
            self.defer_probe = (bool(ctr[16]), int(ctr[17]), int(ctr[18]))
            h0 = int(ctr[14])
            if code == NO_PLAN and h0 >= UNREACHED:
                return "no_plan", None, None, (0, 0, 1, 0, 0), INF, time.perf_counter() - t0
            if code == PLAN:
                goal = int(ctr[8])
                ops = []
                while mem[2][goal] >= 0:
                    ops.append(int(mem[3][goal]))
                    goal = int(mem[2][goal])
                ops.reverse()
                return ("plan", tuple(ops), int(mem[1][int(ctr[8])]), counters, int(h0),
                        time.perf_counter() - t0)
            if code == NO_PLAN:
                return "no_plan", None, None, counters, int(h0), time.perf_counter() - t0
            if deadline is not None and time.perf_counter() > deadline:
                return "timeout", None, None, counters, int(h0), time.perf_counter() - t0


def _memory(n: int, nw: int):
    """State arrays for ``n`` states: words, g, parent, operator, h, closed, hash table."""
    return (np.zeros((n, nw), dtype=np.uint64), np.zeros(n, dtype=np.int64),
            np.zeros(n, dtype=np.int32), np.zeros(n, dtype=np.int32), np.zeros(n, dtype=np.int64),
            np.zeros(n, dtype=np.uint8), np.full(2 * n, -1, dtype=np.int32))


def _grown_memory(mem):
    """``mem`` with twice the room and an empty hash table (``run`` enters the states again)."""
    n = mem[0].shape[0]
    new = _memory(2 * n, mem[0].shape[1])
    for a, b in zip(mem[:6], new[:6]):
        b[:n] = a
    return new


def _heap(n: int):
    """Open-list arrays for ``n`` entries: priority, h, order, g, state."""
    return (np.zeros(n, dtype=np.float64), np.zeros(n, dtype=np.int64), np.zeros(n, dtype=np.int64),
            np.zeros(n, dtype=np.int64), np.zeros(n, dtype=np.int32))


@njit(cache=True, inline="always")
def _hash(w):
    x = np.uint64(14695981039346656037)
    for k in range(w.shape[0]):
        x ^= w[k]
        x *= np.uint64(1099511628211)
        x ^= x >> np.uint64(29)
    return x


@njit(cache=True)
def _find(table, states, w):
    """The slot of ``w`` in ``table``: holding its index, or -1 where it would go."""
    mask = np.uint64(table.shape[0] - 1)
    i = _hash(w) & mask
    while True:
        j = table[i]
        if j < 0:
            return np.int64(i)
        same = True
        for k in range(w.shape[0]):
            if states[j, k] != w[k]:
                same = False
                break
        if same:
            return np.int64(i)
        i = (i + np.uint64(1)) & mask


@njit(cache=True)
def _insert(table, states, j):
    table[_find(table, states, states[j])] = j


@njit(cache=True)
def _rehash(table, states, n):
    for j in range(n):
        _insert(table, states, j)


@njit(cache=True)
def _workspace(rel, cap):
    """LM-cut's arrays (``kernels.lmcut_workspace``) for ``rel``, made once per ``run``."""
    return lmcut_workspace(rel[0], rel[4], rel[5], rel[6], rel[9], rel[10], cap[0])


@njit(cache=True)
def _evaluate(kind, w, task, rel, cap, tie, ws):
    """The heuristic value of the state with words ``w`` (``UNREACHED`` for a dead end); LM-cut
    breaks its supporter ties as ``tie`` says (``kernels.lmcut_value``) and works in ``ws``
    (``_workspace``; when its room is too small, in fresh arrays of twice ``cap`` until the
    next ``run`` makes a larger one)."""
    gmask, gpos, step = task[5], task[6], task[11]
    if kind <= 1:
        miss = 0
        for k in range(w.shape[0]):
            x = (w[k] ^ gpos[k]) & gmask[k]
            while x:
                x &= x - np.uint64(1)
                miss += 1
        if kind == 1:
            return np.int64(miss)
        return np.int64(0) if miss == 0 else step
    (n_atoms, fact_i, fact_g, goal_op, true_atoms, false_atoms, pre_ptr, pre_idx, add_ptr,
     add_idx, preof_ptr, preof_idx, ach_ptr, ach_idx, cost) = rel[:15]
    st = w.view(np.uint8)
    ws[28][1] = 0   # the cuts in ``ws`` are of this state only once ``lmcut_into`` completes here
    if kind == 3 and ws[5].shape[0] >= cap[0]:
        v = lmcut_into(ws, st, n_atoms, fact_i, fact_g, true_atoms, false_atoms, pre_ptr, pre_idx,
                       add_ptr, add_idx, preof_ptr, preof_idx, ach_ptr, ach_idx, cost, tie)
        if v != OVERFLOW:
            return v
        cap[0] *= 2
    while True:
        if kind == 2:
            v = hmax_value(st, n_atoms, fact_i, fact_g, goal_op, true_atoms, false_atoms, pre_ptr,
                           add_ptr, add_idx, preof_ptr, preof_idx, cost, cap[0])
        else:
            v = lmcut_value(st, n_atoms, fact_i, fact_g, true_atoms, false_atoms, pre_ptr,
                            pre_idx, add_ptr, add_idx, preof_ptr, preof_idx, ach_ptr, ach_idx,
                            cost, cap[0], tie)
        if v != OVERFLOW:
            return v
        cap[0] *= 2


@njit(cache=True, inline="always")
def _less(hp, hh, ho, a, b):
    if hp[a] != hp[b]:
        return hp[a] < hp[b]
    if hh[a] != hh[b]:
        return hh[a] < hh[b]
    return ho[a] < ho[b]


@njit(cache=True)
def _swap(heap, i, j):
    """Exchange entries ``i`` and ``j`` of the heap's five parallel arrays."""
    hp, hh, ho, hg, hs = heap
    hp[i], hp[j] = hp[j], hp[i]
    hh[i], hh[j] = hh[j], hh[i]
    ho[i], ho[j] = ho[j], ho[i]
    hg[i], hg[j] = hg[j], hg[i]
    hs[i], hs[j] = hs[j], hs[i]


@njit(cache=True)
def _heap_push(heap, size, prio, h, order, g, s):
    hp, hh, ho, hg, hs = heap
    i = size
    hp[i], hh[i], ho[i], hg[i], hs[i] = prio, h, order, g, s
    while i > 0:
        parent = (i - 1) >> 1
        if not _less(hp, hh, ho, i, parent):
            break
        _swap(heap, i, parent)
        i = parent


@njit(cache=True)
def _heap_pop(heap, size):
    """Remove the least entry (the caller read it at index 0); ``size`` is the size before."""
    hp, hh, ho, hg, hs = heap
    last = size - 1
    hp[0], hh[0], ho[0], hg[0], hs[0] = hp[last], hh[last], ho[last], hg[last], hs[last]
    i = 0
    while True:
        c = 2 * i + 1
        if c >= last:
            break
        if c + 1 < last and _less(hp, hh, ho, c + 1, c):
            c += 1
        if not _less(hp, hh, ho, c, i):
            break
        _swap(heap, i, c)
        i = c


@njit(cache=True)
def _successors(w, tree_ptr, tree_idx, tree_atom, tree_kids, out, stack):
    """The operators applicable in ``w`` written to ``out`` in operator order; their number."""
    n = 0
    top = 1
    stack[0] = 0
    while top:
        top -= 1
        node = stack[top]
        while node >= 0:
            for j in range(tree_ptr[node], tree_ptr[node + 1]):
                out[n] = tree_idx[j]
                n += 1
            a = tree_atom[node]
            if a < 0:
                break
            on = (w[a >> 6] >> np.uint64(a & 63)) & np.uint64(1)
            child = tree_kids[node, 0] if on else tree_kids[node, 1]
            if child >= 0:
                stack[top] = child
                top += 1
            node = tree_kids[node, 2]
    out[:n].sort()
    return n


@njit(cache=True)
def run(kind, greedy, weight, budget, n_ops, task, rel, mem, heap, ctr, layer, cap):
    """Up to ``budget`` expansions of the search in ``mem``/``heap``/``ctr`` (see ``KernelSearch``):
    ``PLAN`` (goal index in ``ctr[8]``), ``NO_PLAN``, ``SLICE_DONE`` or ``GROW``.

    With ``ties`` (``ctr[11]``, a mask of LM-cut tie orders, bit ``t`` for ``tie=t``), a state's
    ``h`` is raised to the maximum over those orders when it is first popped (lazy A*, Tolpin et
    al. 2013): if it grew, the state goes back into the open list with its new priority instead
    of being expanded. A maximum of admissible values is admissible, and each state keeps one
    value, so A* (which reopens) stays optimal. ``ctr[9]`` counts the states asked, ``ctr[10]``
    those raised, ``ctr[12]`` the raised ones expanded later; at ``TIES_PROBE``, twice, four times...
    that many asked, if ``TIES_WASTED`` of the raised were expanded anyway, the other orders are
    dropped (``ctr[11] = 0``).

    With deferred evaluation (``ctr[16]``, LM-cut under A*) a new state is not evaluated when it
    is generated but enters the open list with a lower bound from its parent's cuts (``_bound``)
    and is evaluated when first popped (lazy A* again, the bound as the cheap heuristic): if its
    LM-cut is larger it goes back into the open list. A parent with many successors of which few
    are ever popped (the vault: every move adds the other cabinets' "not at") then costs one
    evaluation per expansion instead of one per successor. The parent's cuts are those of its
    evaluation on this pop (first popped, or the other tie orders asked), else of one more. ``ctr[17]`` counts the states opened unevaluated, ``ctr[18]`` those evaluated
    when popped; at ``DEFER_PROBE``, twice, four times... that many opened, if ``DEFER_POPPED``
    of them were popped, evaluation is eager from then on (``ctr[16] = 0``)."""
    pre_mask, pre_pos, keep, add, cost, gmask, gpos = task[:7]
    tree_ptr, tree_idx, tree_atom, tree_kids = task[7:11]
    states, g_of, parent, op_of, h_of, closed, table = mem
    nw = states.shape[1]
    ops = np.empty(max(n_ops, 1), dtype=np.int32)
    stack = np.empty(tree_atom.shape[0] + 1, dtype=np.int32)
    ws = _workspace(rel, cap)
    lm_state, lm_h = -1, np.int64(0)   # the state whose cuts ``ws`` holds, and its value there
    if ctr[15]:     # the arrays grew: the first ``ctr[15]`` states into the new hash table
        _rehash(table, states, ctr[15])
        ctr[15] = 0
    if ctr[13]:     # the first call: evaluate the initial state (row 0) and open it
        ctr[13] = 0
        h0 = _evaluate(kind, states[0], task, rel, cap, 0, ws)
        ctr[14] = h0
        if h0 >= UNREACHED:
            return NO_PLAN
        closed[0] |= 8
        g_of[0], parent[0], op_of[0], h_of[0] = 0, -1, -1, h0
        _insert(table, states, 0)
        p0 = np.float64(h0) if greedy else weight * h0
        _heap_push(heap, 0, p0, h0, 0, 0, 0)
        ctr[1] = 1
        layer[0] = p0
    for _ in range(budget):
        if ctr[1] == 0:
            return NO_PLAN
        if ctr[0] + n_ops + 1 > states.shape[0] or ctr[1] + n_ops + 1 > heap[0].shape[0]:
            return GROW
        prio, g, s = heap[0][0], heap[3][0], heap[4][0]
        _heap_pop(heap, ctr[1])
        ctr[1] -= 1
        if g_of[s] != g:
            continue
        if not closed[s] & 8:   # opened unevaluated (deferred evaluation)
            closed[s] |= 8
            v = _evaluate(kind, states[s], task, rel, cap, 0, ws)
            ctr[5] += 1
            ctr[18] += 1
            lm_state = -1
            if ws[28][1]:
                lm_state, lm_h = s, v
            if v >= UNREACHED:
                h_of[s] = UNREACHED     # a dead end: never opened again
                continue
            if v > h_of[s]:
                h_of[s] = v
                ctr[2] += 1
                _heap_push(heap, ctr[1], g + np.float64(v), v, ctr[2], g, s)
                ctr[1] += 1
                continue
        ties = ctr[11]
        if ties and not closed[s] & 2:
            closed[s] |= 2
            u = h_of[s]
            for tie in range(1, 8):
                if ties >> tie & 1:
                    v = _evaluate(kind, states[s], task, rel, cap, tie, ws)
                    u = max(u, v)
                    ctr[5] += 1
                    lm_state = -1
                    if ws[28][1]:
                        lm_state, lm_h = s, v
            ctr[9] += 1
            if u > h_of[s]:
                ctr[10] += 1
                closed[s] |= 4
            if (ctr[9] >= TIES_PROBE and ctr[9] % TIES_PROBE == 0
                    and (ctr[9] // TIES_PROBE) & (ctr[9] // TIES_PROBE - 1) == 0
                    and TIES_WASTED[1] * ctr[12] >= TIES_WASTED[0] * ctr[10]):
                ctr[11] = 0     # most raised states were expanded anyway: Fast Downward's alone
            if u > h_of[s]:
                h_of[s] = u
                ctr[2] += 1
                p = np.float64(u) if greedy else g + weight * u
                _heap_push(heap, ctr[1], p, u, ctr[2], g, s)
                ctr[1] += 1
                continue
        if prio > layer[0]:
            layer[0] = prio
            ctr[7] = ctr[3]
        if closed[s] & 4 and not closed[s] & 1:
            ctr[12] += 1
        if closed[s] & 1:
            ctr[6] += 1
        else:
            closed[s] |= 1
        ctr[3] += 1
        w = states[s]
        goal = True
        for k in range(nw):
            if w[k] & gmask[k] != gpos[k]:
                goal = False
                break
        if goal:
            ctr[8] = s
            return PLAN
        # the successors' bound, with the cuts of ``s``: evaluated again when its last evaluation
        # was not just now (popped again, or in an earlier call of ``run``, whose workspace is gone:
        # at N = 500 on the vault a call holds one or two expansions)
        deferred = ctr[16]
        if deferred and lm_state != s:
            v = _evaluate(kind, w, task, rel, cap, 0, ws)
            ctr[5] += 1
            lm_state = -1
            if ws[28][1]:
                lm_state, lm_h = s, v
        lm, have, relaxed = ws[26], lm_state == s, rel[15]
        n = _successors(w, tree_ptr, tree_idx, tree_atom, tree_kids, ops, stack)
        for i in range(n):
            o = ops[i]
            t = ctr[0]
            for k in range(nw):
                states[t, k] = (w[k] & keep[o, k]) | add[o, k]
            ctr[4] += 1
            ng = g + cost[o]
            slot = _find(table, states, states[t])
            old = table[slot]
            if old < 0:
                if deferred:
                    ht = _bound(h_of[s], cost[o], have, lm, lm_h, relaxed[o])
                    ctr[17] += 1
                    if (ctr[17] % DEFER_PROBE == 0
                            and (ctr[17] // DEFER_PROBE) & (ctr[17] // DEFER_PROBE - 1) == 0
                            and DEFER_POPPED[1] * ctr[18] >= DEFER_POPPED[0] * ctr[17]):
                        ctr[16] = deferred = 0  # most were popped anyway: eager from here on
                else:
                    ht = _evaluate(kind, states[t], task, rel, cap, 0, ws)
                    ctr[5] += 1
                    closed[t] |= 8
                table[slot] = t
                ctr[0] += 1
                if 2 * ctr[0] > table.shape[0]:
                    return GROW     # (unreachable while the table is twice the state room)
                target = t
            elif ng < g_of[old]:
                ht = h_of[old]
                if deferred and ht < UNREACHED:
                    ht = max(ht, _bound(h_of[s], cost[o], have, lm, lm_h, relaxed[o]))
                target = old
            else:
                continue
            g_of[target], parent[target], op_of[target], h_of[target] = ng, s, o, ht
            if ht >= UNREACHED:
                continue
            ctr[2] += 1
            p = np.float64(ht) if greedy else ng + weight * ht
            _heap_push(heap, ctr[1], p, ht, ctr[2], ng, target)
            ctr[1] += 1
    return SLICE_DONE


@njit(cache=True, inline="always")
def _bound(h, c, have, lm, lm_h, r):
    """A lower bound on h* of the state an operator of cost ``c`` leads to from a state of value
    ``h``: ``h - c`` (h* falls by at most ``c`` along it) and, when the parent's cuts are at hand
    (``have``: ``lm`` as ``kernels.lmcut_into`` leaves it, of total ``lm_h``), the cost of the
    cuts without its relaxed operator ``r`` (-1: none, it adds nothing a condition needs), which
    are landmarks of the successor too (Pommerening and Helmert 2013: a plan from the successor
    after the operator is one from the parent, so it meets every cut the operator is not in)."""
    b = max(h - c, np.int64(0))
    if have:
        b = max(b, lm_h - (lm[r] if r >= 0 else np.int64(0)))
    return b


# the two entry points called from Python read numba's cache without its full target refresh
run = lean(run)
_evaluate = lean(_evaluate)
