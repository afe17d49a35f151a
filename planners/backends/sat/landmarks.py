"""Disjunctive action landmarks of a grounded task and the plan-length bound they give.

A landmark is a set of operators of which every plan uses one (Hoffmann, Porteous & Sebastia,
JAIR 2004; Richter & Westphal, JAIR 2010). They are found by back-chaining on the literals a
landmark (or the goal) needs, with one ordering rule: if every operator of landmark ``L`` leaves
``p`` false and some occurrence of ``T`` after the last use of ``L`` needs ``p``, then an adder
of ``p`` occurs in between, so the adders of ``p`` are a landmark ordered after ``L``. The
initial state acts as a landmark that leaves false every atom it does not hold. With one
operator per step, ``k`` pairwise disjoint landmarks prove that no plan is shorter than ``k``
steps (Karpas & Domshlak's landmark count is admissible for disjoint sets, IJCAI 2009).
"""

from __future__ import annotations

import random
import time
from dataclasses import dataclass

from adlne.limits import Deadline

from adlne.grounding.task import GroundTask

START = -1
_MAX_LANDMARKS = 5000


@dataclass(frozen=True)
class Landmarks:
    """Landmark operator sets, and the pairwise disjoint ones chosen for the bound."""

    sets: tuple[frozenset[int], ...]
    disjoint: tuple[frozenset[int], ...]

    @property
    def bound(self) -> int:
        """Every sequential plan has at least this many steps."""
        return len(self.disjoint)


def find_landmarks(task: GroundTask, usable: frozenset[int] | None = None) -> Landmarks:
    """Landmarks over the operators in ``usable`` (default: all), by back-chaining from the goal."""
    finder = _Finder(task, frozenset(range(len(task.operators))) if usable is None else usable)
    finder.need_goal()
    finder.back_chain()
    return Landmarks(tuple(finder.sets), finder.disjoint())


class _Finder:
    """The back-chaining of ``find_landmarks``: landmark sets, what each must come after, a queue."""

    def __init__(self, task: GroundTask, usable: frozenset[int]):
        self.task, self.ops = task, task.operators
        self.adders: dict[int, set[int]] = {}
        self.deleters: dict[int, set[int]] = {}
        for j in usable:
            # a conditional effect may achieve its atoms: its operator is a possible achiever
            op = self.ops[j]
            for a in op.add.union(*(e.add for e in op.effects)):
                self.adders.setdefault(a, set()).add(j)
            for a in op.delete.union(*(e.delete for e in op.effects)):
                self.deleters.setdefault(a, set()).add(j)
        self.group_of = {a: g for g, members in enumerate(task.groups) for a in members}
        self.ids: dict[frozenset[int], int] = {}
        self.sets: list[frozenset[int]] = []
        self.after: list[set[int]] = []
        self.queue: list[int] = []

    def leaves_false(self, j: int, p: int) -> bool:
        """Operator ``j`` surely leaves ``p`` false."""
        op = self.ops[j]
        if p in op.add or any(p in e.add for e in op.effects):
            return False
        if p in op.delete or p in op.pre_neg:
            return True
        g = self.group_of.get(p)
        return g is not None and any(self.group_of.get(q) == g and q != p for q in op.pre_pos)

    def leaves_true(self, j: int, p: int) -> bool:
        """Operator ``j`` surely leaves ``p`` true."""
        op = self.ops[j]
        if p in op.add:
            return True
        return p in op.pre_pos and p not in op.delete and not any(p in e.delete for e in op.effects)

    def leavers(self, p: int, positive: bool, targets_after: set[int]) -> list[int]:
        """The landmarks (and ``START``) after which ``p`` is surely the wrong way round."""
        out = []
        if (p not in self.task.initial) if positive else (p in self.task.initial):
            out.append(START)
        test = self.leaves_false if positive else self.leaves_true
        for lid in targets_after:
            if all(test(j, p) for j in self.sets[lid]):
                out.append(lid)
        return out

    def need(self, p: int, positive: bool, targets_after: set[int]) -> None:
        """Some later step needs ``p`` (true when ``positive``): its achievers may be a landmark."""
        found = self.leavers(p, positive, targets_after)
        if not found:
            return
        achievers = frozenset((self.adders if positive else self.deleters).get(p, ()))
        if not achievers:
            return  # relaxed-unreachable: the caller has proven that already
        lid = self.ids.get(achievers)
        if lid is None:
            if len(self.sets) >= _MAX_LANDMARKS:
                return
            lid = len(self.sets)
            self.ids[achievers] = lid
            self.sets.append(achievers)
            self.after.append(set())
            self.queue.append(lid)
        new = {x for x in found if x != START} - self.after[lid]
        if new:
            self.after[lid] |= new
            if lid not in self.queue:
                self.queue.append(lid)

    def need_goal(self) -> None:
        everything = set(range(len(self.sets)))
        for p in self.task.goal_pos:
            self.need(p, True, everything)
        for p in self.task.goal_neg:
            self.need(p, False, everything)

    def back_chain(self) -> None:
        """Each landmark needs what all its operators need; the goal again once new ones appear."""
        done_for_goal = len(self.sets)
        while self.queue:
            lid = self.queue.pop(0)
            members = self.sets[lid]
            pos = frozenset.intersection(*(self.ops[j].pre_pos for j in members))
            neg = frozenset.intersection(*(self.ops[j].pre_neg for j in members))
            for p in pos:
                self.need(p, True, self.after[lid])
            for p in neg:
                self.need(p, False, self.after[lid])
            if not self.queue and len(self.sets) > done_for_goal:
                done_for_goal = len(self.sets)
                self.need_goal()

    def disjoint(self) -> tuple[frozenset[int], ...]:
        """Pairwise disjoint landmarks, smallest first (each adds one step to the bound)."""
        chosen: list[frozenset[int]] = []
        taken: set[int] = set()
        for s in sorted(self.sets, key=lambda s: (len(s), sorted(s))):
            if not (s & taken):
                chosen.append(s)
                taken |= s
        return tuple(chosen)


LMCUT_ORDERS = 256   # at most this many tie-breaking orders tried by best_lmcut_landmarks
LMCUT_WORK = 20_000_000   # ... and at most about this many (cuts x operator facts) of work
#: ... and within this share of the time left: the extra orders are a gain, not the answer (the
#: vault with 50 cabinets: 3.6 s of orders for no more cuts, where the plan takes 1.5 s in all)
LMCUT_TIME_SHARE = 0.25


def best_lmcut_landmarks(task: GroundTask, orders: int = LMCUT_ORDERS, deadline: Deadline | None = None,
                         beat: int = 0) -> tuple[frozenset[int], ...] | None:
    """The most cuts of LM-cut over ``orders`` tie-breaking orders of the facts (the order given,
    its reverse, then seeded shuffles; fewer on large tasks, ``LMCUT_WORK``, and within
    ``LMCUT_TIME_SHARE`` of the time left): which precondition of equal h^max an operator's cut
    follows decides how many cuts there are (on elevators/task03 10 to 13), and every order's
    cuts are disjoint landmarks. No order gives more cuts than a relaxed plan has operators
    (h^LM-cut <= h^+, Helmert & Domshlak 2009), so the orders stop there, and None comes at once
    when that ceiling is at most ``beat`` (the caller's bound, which the cuts cannot pass)."""
    facts = 2 * len(task.atoms) + 2
    ceiling = relaxed_plan_length(task)
    if ceiling is None or ceiling <= beat:
        return None
    best = lmcut_landmarks(task)
    if best is None:
        return None
    size = sum(len(op.pre_pos) + len(op.pre_neg) + len(op.add) + len(op.delete) + 1 for op in task.operators)
    orders = min(orders, max(2, LMCUT_WORK // (size * max(1, len(best)))))
    shuffler = random.Random(0)
    stop = None
    if deadline is not None and deadline.at is not None:
        stop = time.perf_counter() + LMCUT_TIME_SHARE * deadline.remaining()
    for k in range(1, orders):
        if deadline is not None:
            deadline.check("LM-cut landmarks")
        if (stop is not None and time.perf_counter() > stop) or len(best) >= ceiling:
            break
        rank = list(range(facts))[::-1]
        if k > 1:
            shuffler.shuffle(rank)
        cuts = lmcut_landmarks(task, rank)
        if cuts is not None and len(cuts) > len(best):
            best = cuts
    return best


def _relaxed_operators(task: GroundTask) -> tuple[list[tuple[list[int], list[int]]], list[int], int]:
    """The operators over relaxed facts (``2a`` true, ``2a + 1`` false, then the artificial
    start fact every precondition-free operator needs), the initial facts and the start fact."""
    ops = [(sorted([2 * a for a in op.pre_pos] + [2 * a + 1 for a in op.pre_neg]),
            sorted([2 * a for a in op.add] + [2 * a + 1 for a in op.delete])) for op in task.operators]
    start = 2 * len(task.atoms)
    ops = [(pre or [start], add) for pre, add in ops]
    init = [start] + [2 * a if a in task.initial else 2 * a + 1 for a in range(len(task.atoms))]
    return ops, init, start


def relaxed_plan_length(task: GroundTask) -> int | None:
    """The operators of one relaxed plan (each goal fact by an achiever of the earliest layer,
    its preconditions likewise): at least h^+. None with conditional effects or when the goal
    is relaxed-unreachable."""
    if task.has_conditional_effects:
        return None
    ops, init, start = _relaxed_operators(task)
    layer: dict[int, int] = {f: 0 for f in init}
    achiever: dict[int, int] = {}
    pending = [len(pre) for pre, _ in ops]
    users: dict[int, list[int]] = {}
    for j, (pre, _) in enumerate(ops):
        for f in pre:
            users.setdefault(f, []).append(j)
    frontier, depth = list(init), 0
    while frontier:
        depth += 1
        new: list[int] = []
        for f in frontier:
            for j in users.get(f, ()):
                pending[j] -= 1
                if pending[j] == 0:
                    for g in ops[j][1]:
                        if g not in layer:
                            layer[g], achiever[g] = depth, j
                            new.append(g)
        frontier = new
    goal = [2 * a for a in task.goal_pos] + [2 * a + 1 for a in task.goal_neg]
    if any(f not in layer for f in goal):
        return None
    chosen: set[int] = set()
    stack, seen = list(goal), set(goal)
    while stack:
        f = stack.pop()
        if layer[f] == 0:
            continue
        j = achiever[f]
        if j not in chosen:
            chosen.add(j)
            for p in ops[j][0]:
                if p not in seen:
                    seen.add(p)
                    stack.append(p)
    return len(chosen)


def lmcut_landmarks(task: GroundTask, rank: list[int] | None = None) -> tuple[frozenset[int], ...] | None:
    """The cuts of LM-cut (Helmert & Domshlak, ICAPS 2009) with unit costs, from the initial state.

    Each cut is a disjunctive action landmark; with unit costs every cut costs 1 and leaves its
    operators at cost 0, so no operator is in two cuts and their number is an admissible bound on
    the plan length. Literals (``2a`` true, ``2a + 1`` false) are the relaxed facts, so negative
    preconditions are facts too. None for tasks with conditional effects (not modelled) and when
    the goal is relaxed-unreachable. ``rank`` orders the facts of equal h^max (default: by index).
    """
    if task.has_conditional_effects:
        return None
    ops = [(sorted([2 * a for a in op.pre_pos] + [2 * a + 1 for a in op.pre_neg]),
            sorted([2 * a for a in op.add] + [2 * a + 1 for a in op.delete])) for op in task.operators]
    start = 2 * len(task.atoms)   # the artificial fact every precondition-free operator needs
    goal = start + 1
    ops = [(pre or [start], add) for pre, add in ops]
    ops.append((sorted([2 * a for a in task.goal_pos] + [2 * a + 1 for a in task.goal_neg]) or [start], [goal]))
    init = [start] + [2 * a if a in task.initial else 2 * a + 1 for a in range(len(task.atoms))]
    cost = [1] * len(task.operators) + [0]
    users: list[list[int]] = [[] for _ in range(goal + 1)]
    for j, (pre, _) in enumerate(ops):
        for f in pre:
            users[f].append(j)
    cuts: list[frozenset[int]] = []
    while True:
        h, pcf = _hmax(ops, users, cost, init, goal + 1, rank)
        if h[goal] is None:
            return None if not cuts else tuple(cuts)
        if h[goal] == 0:
            return tuple(cuts)
        cut = _cut(ops, cost, pcf, h, init, goal)
        for j in cut:
            cost[j] = 0
        cuts.append(frozenset(cut))


def _hmax(ops: list[tuple[list[int], list[int]]], users: list[list[int]], cost: list[int], init: list[int],
          facts: int, rank: list[int] | None = None) -> tuple[list[int | None], list[int]]:
    """h^max of every fact (None: unreachable) and each operator's precondition choice (a
    precondition of the largest h^max), by Dijkstra's algorithm on 0/1 costs."""
    import heapq
    h: list[int | None] = [None] * facts
    missing = [len(pre) for pre, _ in ops]
    pcf = [-1] * len(ops)
    rank = rank or list(range(facts))
    heap = [(0, rank[f], f) for f in init]
    heapq.heapify(heap)
    while heap:
        d, _, f = heapq.heappop(heap)
        if h[f] is not None:
            continue
        h[f] = d
        for j in users[f]:
            missing[j] -= 1
            if missing[j] == 0:
                pcf[j] = f   # popped last: a precondition of the largest h^max
                nd = d + cost[j]
                for g in ops[j][1]:
                    if h[g] is None:
                        heapq.heappush(heap, (nd, rank[g], g))
    return h, pcf


def _cut(ops: list[tuple[list[int], list[int]]], cost: list[int], pcf: list[int], h: list[int | None],
         init: list[int], goal: int) -> list[int]:
    """The operators from the before-goal zone into the goal zone of the justification graph."""
    zone = {goal}   # facts that reach the goal through cost-0 justification edges
    into: dict[int, list[int]] = {}
    for j, (_, add) in enumerate(ops):
        if pcf[j] >= 0:
            for g in add:
                into.setdefault(g, []).append(j)
    stack = [goal]
    while stack:
        g = stack.pop()
        for j in into.get(g, ()):
            if cost[j] == 0 and pcf[j] not in zone:
                zone.add(pcf[j])
                stack.append(pcf[j])
    out_of: dict[int, list[int]] = {}
    for j in range(len(ops)):
        if pcf[j] >= 0:
            out_of.setdefault(pcf[j], []).append(j)
    before, stack, cut = set(init), list(init), set()
    while stack:
        f = stack.pop()
        for j in out_of.get(f, ()):
            for g in ops[j][1]:
                if g in zone:
                    cut.add(j)
                elif g not in before:
                    before.add(g)
                    stack.append(g)
    return sorted(cut)
