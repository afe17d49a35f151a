"""A ``FondTask`` compiled for explicit search: states as bit masks, successor generation, relaxed analysis.

A state is a Python ``int`` whose bit ``i`` is atom ``i``. Applicable operators are found
through a trigger index (each precondition clause is filed under its rarest positive atom, so a
state only looks at the clauses one of its true atoms triggers). The relaxed analysis of a state
runs the delete relaxation of the all-outcomes determinisation (negative literals are facts of
their own, as in Fast Downward's translator): it gives FF's heuristic (Hoffmann & Nebel 2001:
the size of a relaxed plan extracted from the layered exploration; infinite when no goal clause
is relaxed-reachable, a proof that the state is a dead end), the helpful operators, and the
*live* atoms: those that some relaxed-reachable operator reads, or the goal reads. An atom that
is not live can never matter again from that state (relaxed reachability only shrinks along a
run), so two states that agree on their live atoms are bisimilar; ``key`` is that class.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path
from typing import Iterator

from adlne.fond import FondTask
from adlne.grounding.collector import paused_collection

INF = float("inf")

#: how the relaxed exploration runs: ``auto`` (Python until it has spent ``COMPILE_AFTER`` CPU
#: seconds, then the numba kernel of ``ff_kernel``, which gives the same answers), ``numba`` (the
#: kernel from the first state) or ``python``
KERNELS = ("auto", "numba", "python")
#: Python analysis seconds after which ``auto`` moves to the kernel: a fresh process pays about
#: 0.6 s CPU to import numba and load the kernel's cached code (``python -m benchmarks.fond_kernel``)
COMPILE_AFTER = 0.5
#: CPU seconds of a first compilation (no cached code yet): the Python budget of ``auto`` then,
#: and what the deadline must still leave for compiling at all (the compiler cannot be interrupted)
FRESH_COMPILE = 3.0


def kernel_cached() -> bool:
    """True when numba's cache holds ``ff_kernel.ff_analyse`` newer than ``ff_kernel.py`` (without importing numba)."""
    source = Path(__file__).with_name("ff_kernel.py")
    found = source.parent.glob("__pycache__/ff_kernel.ff_analyse-*.nbi")
    return any(p.stat().st_mtime >= source.stat().st_mtime for p in found)


def warm_kernel() -> bool:
    """Compile the kernel into numba's cache once, when it is not there (a campaign does it before
    its workers start, so none of them pays a first compilation); True when it compiled."""
    if kernel_cached():
        return False
    from adlne.fond.task import Effect, FondTask, Literals, Operator

    go = Operator("go", (Literals(),), (Effect(frozenset({0})),))
    c = Compiled(FondTask("warm-up", ("a",), (go,), frozenset(), (Literals(frozenset({0})),)), kernel="numba")
    c.analyse(0)
    c.applicable(0)
    return True


def bits(x: int) -> Iterator[int]:
    """The indices of the set bits of ``x``, lowest first."""
    while x:
        low = x & -x
        yield low.bit_length() - 1
        x ^= low


def mask(atoms) -> int:
    """The bit mask of a set of atom indices."""
    m = 0
    for a in atoms:
        m |= 1 << a
    return m


@dataclass(frozen=True)
class Outcome:
    """One outcome as masks: unconditional add and delete, and conditional ``(pos, neg, add, delete)``."""

    add: int
    delete: int
    conditional: tuple[tuple[int, int, int, int], ...] = ()

    def apply(self, s: int) -> int:
        """The successor of state ``s`` (delete before add)."""
        add, delete = self.add, self.delete
        for p, n, a, d in self.conditional:
            if s & p == p and not s & n:
                add |= a
                delete |= d
        return (s & ~delete) | add


@dataclass
class Analysis:
    """What the relaxed exploration of one state found."""

    h: float                     # FF's heuristic (INF: no goal clause is relaxed-reachable)
    live: int                    # atoms some relaxed-reachable operator or the goal reads
    helpful: frozenset[int]      # operators of the relaxed plan applicable in the state


class Compiled:
    """Masks, the trigger index and the relaxed-exploration tables of one task."""

    def __init__(self, task: FondTask, kernel: str = "auto"):
        if kernel not in KERNELS:
            raise ValueError(f"unknown kernel {kernel!r} (known: {', '.join(KERNELS)})")
        with paused_collection():
            self._compile(task)
        self.spent = 0.0                      # CPU seconds of Python analyses so far
        self.fresh = kernel == "auto" and not kernel_cached()
        self.budget = {"auto": FRESH_COMPILE if self.fresh else COMPILE_AFTER, "numba": 0.0,
                       "python": INF}[kernel]
        self.remaining = lambda: INF          # the search's time left (``auto`` compiles only within it)
        self.flat = None                      # the ``ff_kernel.FlatAnalysis`` once the kernel is bound
        if not self.budget:
            self.bind_kernel()

    def bind_kernel(self) -> None:
        """Flatten the relaxed tables and load the kernel (imports numba; compiles it if not cached)."""
        from .ff_kernel import FlatAnalysis

        self.flat = FlatAnalysis.of(self)

    def _compile(self, task: FondTask) -> None:
        self.task = task
        n = self.n = len(task.atoms)
        self.init = mask(task.init)
        self.clauses = [[(mask(c.pos), mask(c.neg)) for c in op.precondition] for op in task.operators]
        self.outcomes = [tuple(Outcome(mask(e.add), mask(e.delete),
                                       tuple((mask(ce.condition.pos), mask(ce.condition.neg), mask(ce.add),
                                              mask(ce.delete)) for ce in e.conditional))
                               for e in op.outcomes) for op in task.operators]
        self.fair = [op.fair and len(op.outcomes) > 1 for op in task.operators]
        self.goal = [(mask(c.pos), mask(c.neg)) for c in task.goal]
        self._index_triggers()
        self._relaxed_tables()
        reads = 0
        for r in self.reads:
            reads |= r
        self.goal_reads = mask(a for c in task.goal for a in c.pos | c.neg)
        self.readable = reads | self.goal_reads
        self.full = (1 << n) - 1

    # --- successor generation ----------------------------------------------------------------------
    def _index_triggers(self) -> None:
        freq = [0] * self.n
        for cl in self.clauses:
            for p, _ in cl:
                for a in bits(p):
                    freq[a] += 1
        self.trigger: dict[int, list[tuple[int, int, int]]] = {}
        self.untriggered: list[tuple[int, int, int]] = []
        for o, cl in enumerate(self.clauses):
            for p, q in cl:
                if p:
                    a = min(bits(p), key=lambda x: (freq[x], x))
                    self.trigger.setdefault(a, []).append((o, p, q))
                else:
                    self.untriggered.append((o, p, q))

    def applicable(self, s: int) -> list[int]:
        """The operators applicable in ``s``, in task order (the kernel's once it is bound)."""
        if self.flat is not None:
            return self.flat.applicable(s)
        return self.python_applicable(s)

    def python_applicable(self, s: int) -> list[int]:
        """``applicable`` in Python, through the trigger index."""
        found = set()
        for o, p, q in self.untriggered:
            if not s & q:
                found.add(o)
        trig = self.trigger
        for a in bits(s):
            for o, p, q in trig.get(a, ()):
                if s & p == p and not s & q:
                    found.add(o)
        return sorted(found)

    def is_goal(self, s: int) -> bool:
        """Some goal clause holds."""
        return any(s & p == p and not s & q for p, q in self.goal)

    # --- relaxed exploration ---------------------------------------------------------------------------
    def _relaxed_tables(self) -> None:
        """Relaxed units (an operator clause, or a conditional effect with its operator's clause) and facts.

        Fact ``a`` is atom ``a`` true, fact ``n + a`` atom ``a`` false.
        """
        n = self.n
        self.unit_pre: list[tuple[int, ...]] = []
        self.unit_add: list[tuple[int, ...]] = []
        self.unit_op: list[int] = []
        self.reads: list[int] = []
        for o, op in enumerate(self.task.operators):
            read = 0
            for c in op.precondition:
                read |= mask(c.pos | c.neg)
                pre = tuple(sorted(c.pos)) + tuple(n + a for a in sorted(c.neg))
                adds = set()
                for e in op.outcomes:
                    adds.update(e.add)
                    adds.update(n + a for a in e.delete)
                    for ce in e.conditional:
                        read |= mask(ce.condition.pos | ce.condition.neg)
                        self.unit_pre.append(pre + tuple(sorted(ce.condition.pos))
                                             + tuple(n + a for a in sorted(ce.condition.neg)))
                        self.unit_add.append(tuple(sorted(set(ce.add) | {n + a for a in ce.delete})))
                        self.unit_op.append(o)
                self.unit_pre.append(pre)
                self.unit_add.append(tuple(sorted(adds)))
                self.unit_op.append(o)
            self.reads.append(read)
        self.waiting: list[list[int]] = [[] for _ in range(2 * n)]
        for u, pre in enumerate(self.unit_pre):
            for f in set(pre):
                self.waiting[f].append(u)
        used = [bool(w) for w in self.waiting]
        for c in self.task.goal:
            for a in c.pos:
                used[a] = True
            for a in c.neg:
                used[n + a] = True
        self.unit_add = [tuple(f for f in adds if used[f]) for adds in self.unit_add]
        self.pos_used = mask(a for a in range(n) if used[a])
        self.neg_used = mask(a for a in range(n) if used[n + a])
        self.unit_need = [len(set(pre)) for pre in self.unit_pre]
        self.goal_units = [tuple(sorted(c.pos)) + tuple(n + a for a in sorted(c.neg)) for c in self.task.goal]
        self.free_units = [u for u, k in enumerate(self.unit_need) if k == 0]

    def analyse(self, s: int, liveness: bool = True) -> Analysis:
        """FF's heuristic, the helpful operators and (``liveness``) the live atoms of state ``s``.

        Without ``liveness`` the exploration stops once a goal clause is reached and every
        readable atom counts as live. Python or the kernel, as ``KERNELS`` says: the same answer.
        """
        if self.flat is not None:
            h, helpful, live = self.flat.analyse(s, liveness)
            return Analysis(INF if h < 0 else float(h), live if liveness else self.readable,
                            frozenset(helpful.tolist()))
        t = time.process_time()
        found = self.python_analyse(s, liveness)
        self.spent += time.process_time() - t
        if self.spent > self.budget:
            if self.fresh and self.remaining() < 2 * FRESH_COMPILE:
                self.budget = INF    # compiling now could overrun the deadline
            else:
                self.bind_kernel()
        return found

    def python_analyse(self, s: int, liveness: bool = True) -> Analysis:
        """``analyse`` in Python (dicts and sets): the formulation the kernel reproduces."""
        n = self.n
        level: dict[int, int] = {}
        achiever: dict[int, int] = {}
        layer = [a for a in bits(s & self.pos_used)] + [n + a for a in bits(~s & self.neg_used)]
        for f in layer:
            level[f] = 0
        need = self.unit_need[:]
        waiting, unit_add = self.waiting, self.unit_add
        fired: list[int] = []
        goal_units = self.goal_units
        depth = 0
        goal_at = -1
        pending = list(self.free_units)
        while True:
            if goal_at < 0 and any(all(f in level for f in g) for g in goal_units):
                goal_at = depth
                if not liveness:
                    break
            for f in layer:
                for u in waiting[f]:
                    need[u] -= 1
                    if not need[u]:
                        pending.append(u)
            if not pending:
                break
            depth += 1
            nxt = []
            for u in pending:
                fired.append(u)
                for f in unit_add[u]:
                    if f not in level:
                        level[f] = depth
                        achiever[f] = u
                        nxt.append(f)
            pending = []
            layer = nxt
        if liveness:
            live = self.goal_reads
            reads, unit_op = self.reads, self.unit_op
            for u in fired:
                live |= reads[unit_op[u]]
        else:
            live = self.readable
        if goal_at < 0:
            return Analysis(INF, live, frozenset())
        return self._relaxed_plan(s, level, achiever, live)

    def _relaxed_plan(self, s: int, level: dict[int, int], achiever: dict[int, int], live: int) -> Analysis:
        """Extract a relaxed plan backwards from the cheapest reached goal clause (FF)."""
        best = min((g for g in self.goal_units if all(f in level for f in g)),
                   key=lambda g: max((level[f] for f in g), default=0))
        plan: set[int] = set()
        stack = [f for f in best if level[f] > 0]
        done: set[int] = set()
        while stack:
            f = stack.pop()
            if f in done:
                continue
            done.add(f)
            u = achiever[f]
            if u in plan:
                continue
            plan.add(u)
            stack.extend(g for g in self.unit_pre[u] if level.get(g, 0) > 0)
        ops = {self.unit_op[u] for u in plan}
        helpful = frozenset(self.unit_op[u] for u in plan
                            if all(level.get(f, 1) == 0 for f in self.unit_pre[u]))
        return Analysis(float(len(ops)), live, helpful)
