"""Heuristics on bit-set states: blind, goal count, h_max, LM-cut, h_add and h_FF.

The delete-relaxation heuristics work on the relaxed task of ``RelaxedTask``: one fact per
atom and, for every atom that a precondition or the goal wants false, one fact "atom is
false" (added by the operators that delete the atom). This compilation of negative
conditions keeps the relaxation admissible and informative for ADLnE's Boolean ``!x``
preconditions. Two artificial facts close the task: ``I`` (true in every state, the
precondition of operators without one) and ``G`` (added by a zero-cost goal operator whose
preconditions are the goal facts). Integer variables that only count (the thesis's ``step``)
are projected out of the relaxation and the operator copies they caused are merged, which
keeps every heuristic admissible where it was (a projection of a relaxation is a relaxation).

- h_max and h_add: Bonet and Geffner 2001, "Planning as heuristic search", AIJ 129; computed
  by a generalised Dijkstra exploration (Knuth 1977) with unsatisfied-precondition counters.
- h_FF: Hoffmann and Nebel 2001, "The FF planning system", JAIR 14; the relaxed plan is read
  off h_add's best supporters (Keyder and Geffner 2008).
- LM-cut: Helmert and Domshlak 2009, "Landmarks, critical paths and abstractions: what's the
  difference anyway?", ICAPS. Each round: h_max with each operator's precondition choice
  (the precondition reached last), the goal zone (facts with a zero-cost path to ``G`` in the
  justification graph), and the cut of the justification graph as Fast Downward selects it:
  from the state, edges run from an operator's supporter to its effects; the operators whose
  edge enters the goal zone form the cut (pyperplan's smaller cut needs all preconditions
  reached, which gives lower values, e.g. 10 instead of 13 on elevators/task01). h_max is then
  updated incrementally, as in Fast Downward. Ties among the preconditions of a zero-cost
  operator met while marking the goal zone go to one that no zero-cost operator adds (border
  detection) or one already in the zone (goal zone detection): Lauer and Fickert 2020, "Beating
  LM-cut with LM-cut: quick cutting and practical tie breaking for the precondition choice
  function", HSDIP; Fast Downward's default since its issue1228 (elevators/task01-05 13, 8, 13,
  12, 18 where the published choice gives 10, 7, 11, 10, 14).

h_max and LM-cut are also compiled (``kernels``, numba, the same values); ``Compiled`` runs this
module's formulation until the compiled one pays for its start-up (``KERNELS``).

Every heuristic is a callable from a state to an int, or ``INF`` for a proven dead end.
"""

from __future__ import annotations

import time
from heapq import heappop, heappush
from pathlib import Path
from typing import Callable

from adlne.limits import Deadline

from .bitset import BitTask, bits

INF = float("inf")

Heuristic = Callable[[int], "int | float"]
#: landmarks of a state with their costs: ``(cost, relaxed operator indices)`` each
Landmarks = tuple[tuple[int, frozenset[int]], ...]

#: the most effect lists one operator keeps (``RelaxedTask.new_effects``)
MEMO_LIMIT = 256

ADMISSIBLE = frozenset({"blind", "hmax", "lmcut"})

#: how h_max and LM-cut are evaluated: ``auto`` (this module's Python formulation until it has
#: spent ``COMPILE_AFTER`` seconds, then the numba kernels of ``kernels``, which give the same
#: values), ``numba`` (the kernels from the first state) or ``python``
KERNELS = ("auto", "numba", "python")

#: Python evaluation seconds after which ``auto`` moves to the compiled kernels: a fresh process
#: pays about 1.2 s CPU to import numba and the kernels and load their cached code
#: (``python -m benchmarks.goap_kernels``),
#: which a search that ends sooner would not win back
COMPILE_AFTER = 0.4

#: CPU seconds of a first compilation of the kernels (no cached code yet, e.g. after install): the
#: Python budget of ``auto`` then, and the time a deadline must still leave for compiling at all
#: (the compiler cannot be interrupted)
FRESH_COMPILE = 20.0


def kernels_cached(name: str) -> bool:
    """True when numba's cache holds ``kernels.<name>_value`` newer than ``kernels.py`` (looked up
    without importing numba; a cache elsewhere, ``NUMBA_CACHE_DIR``, counts as missing)."""
    source = Path(__file__).with_name("kernels.py")
    found = source.parent.glob(f"__pycache__/kernels.{name}_value-*.nbi")
    return any(p.stat().st_mtime >= source.stat().st_mtime for p in found)


#: ``kernels.lmcut_value``'s ``tie`` bit for the published precondition choice (no goal zone or
#: border detection while marking the goal zone; Fast Downward's before issue1228)
PUBLISHED = 4
#: the ``tie`` values the Python LM-cut computes (the kernels also take bits 0 and 1)
PYTHON_TIES = (0, PUBLISHED)

#: relaxed tasks whose operator costs sum to this or more stay with the Python formulation (the
#: kernels' queue keys are ``value << 32 | order`` in 64 bits)
KERNEL_COST_LIMIT = 1 << 31


def effective_name(name: str, bt: BitTask) -> str:
    """``name``, or ``hmax`` for ``lmcut`` on a task with conditional effects (see ``make``)."""
    return "hmax" if name == "lmcut" and bt.has_conditional_effects else name
NAMES = ("blind", "goalcount", "hmax", "lmcut", "hadd", "hff")


class Blind:
    """0 at a goal state, else the cheapest operator cost (uniform-cost search under A*)."""

    def __init__(self, bt: BitTask):
        self.gmask, self.gpos = bt.goal_mask, bt.goal_pos
        self.step = min(bt.cost, default=0)

    def __call__(self, s: int) -> int:
        """The heuristic value of ``s``."""
        return 0 if s & self.gmask == self.gpos else self.step


class GoalCount:
    """The number of goal atoms that ``s`` does not meet."""

    def __init__(self, bt: BitTask):
        self.gmask, self.gpos = bt.goal_mask, bt.goal_pos

    def __call__(self, s: int) -> int:
        """The heuristic value of ``s``."""
        return ((s ^ self.gpos) & self.gmask).bit_count()


def counter_atoms(bt: BitTask) -> int:
    """The atoms of integer variables that act as counters, as a mask (see ``RelaxedTask``).

    A variable (an exactly-one group of atoms) is a counter when the goal does not mention it
    and every operator that reads or writes it comes in copies that differ only in it, for all
    but at most two of its values: the thesis's ``step`` counter, which splits every move into
    one operator per value, is one.
    """
    out = 0
    for group in bt.task.groups:
        if len(group) < 4:
            continue
        gm = 0
        for a in group:
            gm |= 1 << a
        if gm & bt.goal_mask:
            continue
        reads: dict[tuple, set[tuple[int, int]]] = {}
        for i in range(len(bt.pre_pos)):
            if not (bt.pre_mask[i] | bt.add[i] | bt.delete[i]) & gm:
                continue
            key = (bt.pre_pos[i] & ~gm, bt.pre_neg[i] & ~gm, bt.add[i] & ~gm, bt.delete[i] & ~gm,
                   bt.cost[i])
            reads.setdefault(key, set()).add((bt.pre_pos[i] & gm, bt.pre_neg[i] & gm))
        if reads and all(len(v) >= len(group) - 2 or v == {(0, 0)} for v in reads.values()):
            out |= gm
    return out


class RelaxedTask:
    """The delete relaxation of a ``BitTask`` with facts for false atoms, ``I`` and ``G``.

    Counter variables (``counter_atoms``) are projected away and operators that become equal
    are merged (keeping the cheapest); operators that add no fact a precondition or the goal
    needs are dropped. A projection of a relaxation is still a relaxation, so every heuristic
    stays admissible where it was, and dead ends stay proven.
    """

    def __init__(self, bt: BitTask, project: bool = True):
        n = bt.n_atoms
        ops = range(len(bt.pre_pos))
        conditional = bt.has_conditional_effects
        keep = ~counter_atoms(bt) if project and not conditional else -1
        want_true = bt.goal_pos
        want_false = bt.goal_mask & ~bt.goal_pos
        for i in ops:
            want_true |= bt.pre_pos[i]
            want_false |= bt.pre_neg[i]
            for m, v, _, _ in (bt.cond[i] or ()) if conditional else ():
                want_true |= v
                want_false |= m & ~v
        want_true &= keep
        want_false &= keep
        self.n = n
        self.want_true, self.want_false = want_true, want_false
        self.fact_i, self.fact_g = 2 * n, 2 * n + 1
        self.n_facts = 2 * n + 2
        merged: dict[tuple[tuple[int, ...], tuple[int, ...]], int] = {}
        unit_keys: list[list[tuple[tuple[int, ...], tuple[int, ...]]]] = [[] for _ in ops]
        for i in ops:
            # the operator's unconditional effects, then one unit per conditional effect
            units = [(bt.pre_pos[i], bt.pre_neg[i], bt.add[i], bt.delete[i])]
            for m, v, ea, ed in (bt.cond[i] or ()) if conditional else ():
                units.append((bt.pre_pos[i] | v, bt.pre_neg[i] | (m & ~v), ea, ed))
            for pp, pn, ad, de in units:
                a = tuple(bits(ad & want_true) + [n + x for x in bits(de & want_false)])
                if not a:
                    continue
                p = tuple(bits(pp & keep) + [n + x for x in bits(pn & keep)])
                key = (p or (self.fact_i,), a)
                unit_keys[i].append(key)
                if key not in merged or bt.cost[i] < merged[key]:
                    merged[key] = bt.cost[i]
        index = {k: r for r, k in enumerate(merged)}
        #: per operator of ``bt`` the relaxed operators of its units (none: it adds nothing needed)
        self.units: tuple[tuple[int, ...], ...] = tuple(tuple(index[k] for k in u) for u in unit_keys)
        pre = [list(k[0]) for k in merged]
        add = [list(k[1]) for k in merged]
        cost = list(merged.values())
        goal = bits(bt.goal_pos) + [n + a for a in bits(bt.goal_mask & ~bt.goal_pos)]
        self.goal_facts = goal
        self.goal_op = len(pre)
        pre.append(goal or [self.fact_i])
        add.append([self.fact_g])
        cost.append(0)
        self.pre, self.add, self.cost = pre, add, cost
        self.add_mask = [sum(1 << f for f in a) for a in add]
        # each operator's effects as atom masks: the atoms it adds, the atoms whose "false" fact it adds
        self.add_true = [sum(1 << f for f in a if f < n) for a in add]
        self.add_false = [sum(1 << (f - n) for f in a if n <= f < 2 * n) for a in add]
        # per operator: its new effects by (added atoms not in s, atoms in s whose "false" fact it adds)
        self._new_effects: list[dict[tuple[int, int], list[int]]] = [{} for _ in add]
        self.n_pre = [len(p) for p in pre]
        self.pre_of: list[list[int]] = [[] for _ in range(self.n_facts)]
        self.achievers: list[list[int]] = [[] for _ in range(self.n_facts)]
        for o, p in enumerate(pre):
            for f in p:
                self.pre_of[f].append(o)
            for f in add[o]:
                self.achievers[f].append(o)
        self.pre_of = [tuple(x) for x in self.pre_of]  # type: ignore[misc]
        self.achievers = [tuple(x) for x in self.achievers]  # type: ignore[misc]

    def new_effects(self, o: int, s: int) -> list[int]:
        """The effects of operator ``o`` that are not facts of ``s`` (a fact of the state is reached
        at cost 0, so an edge into it changes neither h_max nor a cut)."""
        x = self.add_true[o] & ~s
        y = self.add_false[o] & s
        if x == self.add_true[o] and y == self.add_false[o]:
            return self.add[o]          # no effect is true in s (and always the goal operator)
        memo = self._new_effects[o]
        key = (x, y)
        out = memo.get(key)
        if out is None:
            n = self.n
            out = bits(x) + [n + b for b in bits(y)]
            if len(memo) < MEMO_LIMIT:
                memo[key] = out
        return out

    def facts(self, s: int) -> list[int]:
        """The relevant facts true in ``s``, and ``I``."""
        n = self.n
        out = bits(s & self.want_true)
        x = ~s & self.want_false
        while x:
            low = x & -x
            out.append(n + low.bit_length() - 1)
            x ^= low
        out.append(self.fact_i)
        return out


class Compiled:
    """A heuristic that runs its Python formulation ``python`` until ``kernel`` pays, then the
    numba kernel of ``kernels.FlatRelaxed`` called ``name`` (see ``KERNELS``).

    ``deadline`` (set by the caller for each search) keeps ``auto`` in Python when a first
    compilation would not end before it."""

    def __init__(self, rt: RelaxedTask, name: str, python: Heuristic, kernel: str = "auto",
                 tie: int = 0):
        if kernel not in KERNELS:
            raise ValueError(f"unknown kernel {kernel!r} (known: {', '.join(KERNELS)})")
        self.rt, self.name, self.python, self.tie = rt, name, python, tie
        self.spent = 0.0
        self.deadline = Deadline.of(None)
        self.fresh = kernel == "auto" and not kernels_cached(name)
        self.budget = {"auto": FRESH_COMPILE if self.fresh else COMPILE_AFTER, "numba": 0.0,
                       "python": INF}[kernel]
        if sum(rt.cost) >= KERNEL_COST_LIMIT:   # the kernels' queue keys hold values below 2**31
            self.budget = INF
        self.compiled: Heuristic | None = None
        if not self.budget:
            self.compile()

    def compile(self) -> None:
        """Flatten the relaxed task and bind the kernel (imports numba, loads the cached code)."""
        from .kernels import FlatRelaxed

        self.compiled = FlatRelaxed.of(self.rt).bound(self.name, INF, self.tie)

    def __call__(self, s: int) -> int | float:
        """The heuristic value of ``s``."""
        if self.compiled is not None:
            return self.compiled(s)
        t = time.process_time()
        v = self.python(s)
        self.spent += time.process_time() - t
        if self.spent > self.budget:
            left = self.deadline.remaining()
            if self.fresh and left < FRESH_COMPILE:
                self.budget = INF   # compiling now could overrun the deadline
            else:
                self.compile()
        return v


class HMax:
    """h_max: the cost of the most expensive goal fact under the max-cost relaxation."""

    def __init__(self, bt: BitTask, rt: RelaxedTask | None = None, kernel: str = "auto"):
        self.rt = rt or RelaxedTask(bt)
        self.value = Compiled(self.rt, "hmax", self.python_value, kernel)

    def __call__(self, s: int) -> int | float:
        """The heuristic value of ``s``."""
        return self.value(s)

    def python_value(self, s: int) -> int | float:
        """h_max of ``s`` by ``hmax_exploration``."""
        rt = self.rt
        hf, _, _, _ = hmax_exploration(rt, rt.facts(s), rt.cost, stop_at_goal=True)
        return hf[rt.fact_g]


def hmax_exploration(rt: RelaxedTask, start: list[int], cost: list[int], stop_at_goal: bool = False,
                     state: int | None = None):
    """h_max of every fact from ``start``, each reached operator's supporter (else -1), per fact
    the operators it supports (None with ``stop_at_goal``), and per operator its effects.

    With ``stop_at_goal`` the exploration ends once the goal operator applies, when ``G`` is
    final (enough for h_max itself; LM-cut needs the whole justification graph). With ``state``
    (whose facts are ``start``) a reached operator's effects are only those not already true
    (``RelaxedTask.new_effects``; None for operators not reached), which changes no value.
    """
    pre_of, full = rt.pre_of, rt.add
    if state is None:
        add = full
    else:
        add = [None] * len(full)
        new_effects, add_true, add_false = rt.new_effects, rt.add_true, rt.add_false
        not_state = ~state
    hf: list = [INF] * rt.n_facts
    unsat = rt.n_pre[:]
    supp = [-1] * len(unsat)
    sup: list[list[int]] | None = None if stop_at_goal else [[] for _ in range(rt.n_facts)]
    for f in start:
        hf[f] = 0
    buckets: dict[int, list[int]] = {0: list(start)}
    keys = [0]
    goal_op = rt.goal_op if stop_at_goal else -1
    while keys:
        v = heappop(keys)
        b = buckets[v]
        i = 0
        while i < len(b):   # first in, first out within a bucket (breadth first among ties)
            f = b[i]
            i += 1
            if hf[f] != v:
                continue
            for o in pre_of[f]:
                u = unsat[o] - 1
                unsat[o] = u
                if u:
                    continue
                supp[o] = f
                if o == goal_op:
                    hf[rt.fact_g] = v
                    return hf, supp, None, add
                if sup is not None:
                    sup[f].append(o)
                nv = v + cost[o]
                if state is None:
                    effects = full[o]
                elif add_true[o] & state or add_false[o] & not_state:
                    effects = add[o] = new_effects(o, state)
                else:                   # (the common case of new_effects, inline)
                    effects = add[o] = full[o]
                for e in effects:
                    if nv < hf[e]:
                        hf[e] = nv
                        nb = buckets.get(nv)
                        if nb is None:
                            buckets[nv] = [e]
                            heappush(keys, nv)
                        else:
                            nb.append(e)
        del buckets[v]
    return hf, supp, sup, add


class HAdd:
    """h_add: the sum of the goal facts' costs under the additive relaxation."""

    def __init__(self, bt: BitTask, rt: RelaxedTask | None = None):
        self.rt = rt or RelaxedTask(bt)

    def __call__(self, s: int) -> int | float:
        """The heuristic value of ``s``."""
        rt = self.rt
        hf, _ = hadd_exploration(rt, rt.facts(s))
        return hf[rt.fact_g]


def hadd_exploration(rt: RelaxedTask, start: list[int]):
    """h_add of the facts from ``start`` and each fact's best supporter (else -1).

    The exploration ends once the goal operator applies: then every goal fact, and every fact
    on the way to one through best supporters, is final.
    """
    pre_of, add, pre, cost = rt.pre_of, rt.add, rt.pre, rt.cost
    hf: list = [INF] * rt.n_facts
    unsat = rt.n_pre[:]
    best = [-1] * rt.n_facts
    for f in start:
        hf[f] = 0
    buckets: dict[int, list[int]] = {0: list(start)}
    keys = [0]
    goal_op = rt.goal_op
    while keys:
        v = heappop(keys)
        b = buckets[v]
        i = 0
        while i < len(b):
            f = b[i]
            i += 1
            if hf[f] != v:
                continue
            for o in pre_of[f]:
                u = unsat[o] - 1
                unsat[o] = u
                if u:
                    continue
                nv = cost[o]
                for p in pre[o]:
                    nv += hf[p]
                if o == goal_op:
                    hf[rt.fact_g] = nv
                    best[rt.fact_g] = o
                    return hf, best
                for e in add[o]:
                    if nv < hf[e]:
                        hf[e] = nv
                        best[e] = o
                        nb = buckets.get(nv)
                        if nb is None:
                            buckets[nv] = [e]
                            heappush(keys, nv)
                        else:
                            nb.append(e)
        del buckets[v]
    return hf, best


class HFF:
    """h_FF: the cost of a relaxed plan extracted from h_add's best supporters."""

    def __init__(self, bt: BitTask, rt: RelaxedTask | None = None):
        self.rt = rt or RelaxedTask(bt)

    def __call__(self, s: int) -> int | float:
        """The heuristic value of ``s``."""
        rt = self.rt
        hf, best = hadd_exploration(rt, rt.facts(s))
        if hf[rt.fact_g] == INF:
            return INF
        pre, cost = rt.pre, rt.cost
        chosen = set()
        seen = set(rt.goal_facts)
        stack = list(rt.goal_facts)
        total = 0
        while stack:
            f = stack.pop()
            o = best[f]
            if o < 0 or o in chosen:
                continue
            chosen.add(o)
            total += cost[o]
            for p in pre[o]:
                if p not in seen:
                    seen.add(p)
                    stack.append(p)
        return total


class LMCut:
    """LM-cut: the sum of the costs of disjunctive action landmarks found by h_max cuts.

    Each round, as Fast Downward's ``LandmarkCutLandmarks`` does it: ``compute_hmax`` (h_max with
    each operator's supporter, the precondition reached last), ``compute_goal_plateau`` (the facts
    with a zero-cost path to ``G`` through supporters, with goal zone and border detection unless
    ``tie`` is ``PUBLISHED``), ``find_cut`` (from the state, follow the
    justification graph's edges supporter -> effect without entering the plateau; the operators
    whose edge would enter it are the cut, a landmark). The cut's cheapest cost is added and
    subtracted from every cut operator, and h_max is updated incrementally.
    """

    def __init__(self, bt: BitTask, rt: RelaxedTask | None = None, kernel: str = "auto",
                 tie: int = 0):
        if tie not in PYTHON_TIES:
            raise ValueError(f"the Python LM-cut breaks ties as tie={' or '.join(map(str, PYTHON_TIES))}")
        self.rt = rt or RelaxedTask(bt)
        #: goal zone (bit 0) and border (bit 1) detection in ``compute_goal_plateau``
        self.detect = 0 if tie & PUBLISHED else 3
        self.value = Compiled(self.rt, "lmcut", self.python_value, kernel, tie)

    def __call__(self, s: int) -> int | float:
        """The heuristic value of ``s``."""
        return self.value(s)

    def python_value(self, s: int) -> int | float:
        """LM-cut of ``s`` by this class's Python rounds (``landmarks``)."""
        return self.landmarks(s)[0]

    def landmarks(self, s: int) -> tuple[int | float, Landmarks]:
        """The value of ``s`` and its landmarks, each ``(cost, relaxed operators)``: the cuts'
        costs are a cost partitioning (no operator pays more than its cost)."""
        rt = self.rt
        start = rt.facts(s)
        cost = rt.cost[:]
        total = 0
        hf, supp, sup, add = self.compute_hmax(start, cost, s)
        goal = rt.fact_g
        if hf[goal] == INF:
            return INF, ()
        supp_cost = [hf[f] if f >= 0 else INF for f in supp]
        # the state's facts that support an operator (no update makes a fact of h_max 0 a supporter)
        roots = [f for f in start if sup[f]]
        found = []
        while hf[goal]:
            zone = self.compute_goal_plateau(supp, cost, hf, supp_cost, sup)
            cut = self.find_cut(start, supp, sup, zone, add, roots)
            m = min(map(cost.__getitem__, cut))
            assert m > 0, "a cut has positive cost"
            total += m
            for o in cut:
                cost[o] -= m
            found.append((m, frozenset(cut)))
            self.update_hmax(hf, supp, supp_cost, sup, cost, cut, add)
        return total, tuple(found)

    def compute_hmax(self, start: list[int], cost: list[int], s: int):
        """h_max of every fact, each operator's supporter (the precondition reached last) and the
        reached operators' effects that ``s`` does not already make true.

        A fact of the state is never in the goal zone while ``h_max(G) > 0`` (a zero-cost path
        through supporters from it to ``G`` would make ``h_max(G) = 0``), and it is reached at
        cost 0, so edges into it change no cut and no h_max: on the vault they are most edges.
        """
        return hmax_exploration(self.rt, start, cost, state=s)

    def compute_goal_plateau(self, supp: list[int], cost: list[int], hf: list | None = None,
                             supp_cost: list | None = None, sup: list[list[int]] | None = None) -> int:
        """The facts from which ``G`` is reached at zero cost through supporters (the goal zone),
        as a bit mask over the facts, marked depth first as Fast Downward's recursive
        ``mark_goal_plateau``. With ``hf``, ``supp_cost`` and ``sup`` (and ``self.detect``), a
        zero-cost achiever's supporter first moves, among its preconditions of the supporter's
        h_max, to the first with no zero-cost achiever (border detection) or already in the zone
        (goal zone detection): Lauer and Fickert 2020, Fast Downward's default since issue1228."""
        rt = self.rt
        zone = 1 << rt.fact_g
        achievers, pre = rt.achievers, rt.pre
        detect = self.detect if hf is not None else 0
        frames, at = [rt.fact_g], [0]
        while frames:
            ach = achievers[frames[-1]]
            j = at[-1]
            if j == len(ach):
                frames.pop()
                at.pop()
                continue
            at[-1] = j + 1
            o = ach[j]
            if cost[o]:
                continue
            if detect and supp[o] >= 0:
                c = supp_cost[o]
                for q in pre[o]:
                    if hf[q] != c:
                        continue
                    if (detect & 2 and all(cost[x] for x in achievers[q])) or (detect & 1 and zone >> q & 1):
                        if q != supp[o]:
                            supp[o] = q
                            sup[q].append(o)   # the entry under the old supporter is stale now
                        break
            p = supp[o]
            if p >= 0 and not zone >> p & 1:
                zone |= 1 << p
                frames.append(p)
                at.append(0)
        return zone

    def find_cut(self, start: list[int], supp: list[int], sup: list[list[int]], zone: int,
                 add: list, roots: list[int] | None = None) -> list[int]:
        """The operators whose supporter is reached from the state outside the zone and that add a
        zone fact (in the order found); the other operators reached so reach their effects.
        ``roots`` are the facts of ``start`` that support some operator (default: all of them)."""
        rt = self.rt
        add_mask = rt.add_mask
        reached = bytearray(rt.n_facts)
        for f in start:
            reached[f] = 1
        if roots is None:
            roots = start
        stack = [f for f in roots if f == rt.fact_i] + [f for f in roots if f != rt.fact_i]
        cut: list[int] = []
        in_cut = set()
        # the operators the cut can hold (a supporter in the zone is never reached): the walk
        # stops when all are found, as the kernel's ``_find_cut`` does
        entering = {o for p in bits(zone) for o in rt.achievers[p]}
        target = sum(1 for o in entering if supp[o] >= 0 and not zone >> supp[o] & 1)
        while stack:
            f = stack.pop()
            entries = sup[f]
            stale = False
            for o in entries:
                if supp[o] != f:
                    stale = True
                    continue
                if o in in_cut:
                    continue
                if add_mask[o] & zone:
                    cut.append(o)
                    in_cut.add(o)
                    if len(cut) == target:  # (the kernel unlinks the rest of this list too)
                        sup[f] = [x for x in entries if supp[x] == f]
                        return cut
                    continue
                for e in add[o]:
                    if not reached[e]:
                        reached[e] = 1
                        stack.append(e)
            if stale:       # stale entries dropped, as the kernel unlinks them
                sup[f] = [x for x in entries if supp[x] == f]
        return cut

    def update_hmax(self, hf: list, supp: list[int], supp_cost: list, sup: list[list[int]], cost: list[int],
                    cut: list[int], add: list) -> None:
        """h_max after the cut's costs fell: only what got cheaper is propagated (Fast Downward's
        ``first_exploration_incremental``), a supporter moving to a costlier precondition."""
        pre = self.rt.pre
        buckets: dict[int, list[int]] = {}
        keys: list[int] = []

        def push(e: int, v: int) -> None:
            if v < hf[e]:
                hf[e] = v
                b = buckets.get(v)
                if b is None:
                    buckets[v] = [e]
                    heappush(keys, v)
                else:
                    b.append(e)

        for o in cut:
            v = supp_cost[o] + cost[o]
            for e in add[o]:
                push(e, v)
        while keys:
            v = heappop(keys)
            b = buckets[v]
            while b:
                f = b.pop()
                if hf[f] != v:
                    continue
                entries = sup[f]    # not appended to here: an operator moves to best != f
                live = None         # from the first stale entry: those still under f then
                for k, o in enumerate(entries):
                    if supp[o] != f:
                        if live is None:
                            live = entries[:k]
                        continue
                    if live is not None:
                        live.append(o)
                    if supp_cost[o] <= v:
                        continue
                    old = supp_cost[o]
                    best = f
                    for q in pre[o]:
                        if hf[q] > hf[best]:
                            best = q
                    if best != f:
                        supp[o] = best
                        sup[best].append(o)   # the entry under f is stale from now on
                    supp_cost[o] = hf[best]
                    if supp_cost[o] != old:
                        nv = supp_cost[o] + cost[o]
                        for e in add[o]:
                            push(e, nv)
                if live is not None:    # stale entries dropped, as the kernel unlinks them
                    sup[f] = live
            del buckets[v]


def make(name: str, bt: BitTask, kernel: str = "auto") -> Heuristic:
    """The heuristic called ``name`` (one of ``NAMES``) for ``bt``.

    With conditional effects each effect is its own relaxed operator: h_max stays admissible
    (every relaxed path is still paid for), LM-cut would not (one application pays for several
    effects), so ``lmcut`` is refused there (``effective_name`` says what runs instead).
    ``kernel`` says how h_max and LM-cut are evaluated (``KERNELS``).
    """
    name = effective_name(name, bt)
    if name == "blind":
        return Blind(bt)
    if name == "goalcount":
        return GoalCount(bt)
    if name in ("hmax", "lmcut"):
        return (HMax if name == "hmax" else LMCut)(bt, kernel=kernel)
    table = {"hadd": HAdd, "hff": HFF}
    if name not in table:
        raise ValueError(f"unknown heuristic {name!r} (known: {', '.join(NAMES)})")
    return table[name](bt)
