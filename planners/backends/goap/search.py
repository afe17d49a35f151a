"""Best-first search on bit-set states: A*, weighted A* and greedy best-first search.

A* (Hart, Nilsson and Raphael 1968) with a closed set and a decrease-key-free open list: a
``heapq`` of ``OpenEntry`` records ``(priority, h, order, g, state)``, where an entry whose
``g`` is no longer the state's best is skipped when popped (lazy deletion). A state's best
``g``, its parent, the operator that reached it and its ``h`` are one ``Node`` record,
replaced together. Every new state is evaluated from scratch, as Fast Downward does (its LM-cut
values are the reference of ``tests/test_lmcut_fd.py``). The goal test is
on expansion, so with an admissible heuristic the first goal expanded is cheapest; a closed
state reached again more cheaply is reopened (LM-cut is admissible but not consistent).
Ties on the priority go to the smaller ``h``, then to the older entry (as in pyperplan).
Dead ends (``h = inf``) are pruned. ``expansions`` counts popped states including the goal (as
pyperplan does). Weighted A* orders by ``g + w*h`` (Pohl 1970); greedy
best-first search by ``h`` alone.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path
from heapq import heappop, heappush
from typing import Callable, NamedTuple

from .bitset import BitTask, SuccessorGenerator, apply_conditional
from .heuristics import INF, KERNEL_COST_LIMIT, Heuristic

SEARCHES = ("astar", "gbfs", "wastar")
#: the heuristics that the search kernel (``search_kernel``) evaluates itself
KERNEL_HEURISTICS = ("blind", "goalcount", "hmax", "lmcut")


def kernel_unsupported(bt: BitTask, heuristic: str) -> str | None:
    """None when the search kernel can run A*/GBFS/wA* on ``bt`` with ``heuristic``, else why not
    (then the Python loop runs; checked without importing numba)."""
    if bt.has_conditional_effects:
        return "conditional effects"
    if heuristic not in KERNEL_HEURISTICS:
        return f"no kernel for heuristic {heuristic}"
    if sum(bt.cost) >= KERNEL_COST_LIMIT:
        return "operator costs too large for the kernels"
    return None


def loop_cached() -> bool:
    """True when numba's cache holds the search kernel newer than ``search_kernel.py`` and
    ``kernels.py`` (whose code it contains), looked up without importing numba."""
    here = Path(__file__).parent
    newest = max((here / f).stat().st_mtime for f in ("search_kernel.py", "kernels.py"))
    return any(p.stat().st_mtime >= newest for p in here.glob("__pycache__/search_kernel.run-*.nbi"))


@dataclass(frozen=True)
class SearchStats:
    """Counters of one search."""

    expansions: int = 0
    generated: int = 0
    evaluated: int = 0
    reopened: int = 0
    h_init: float | int | None = None
    seconds: float = 0.0
    #: expansions before the last rise of the popped priority (Fast Downward's "Expanded until
    #: last jump": with A*, what the last f-layer's tie-breaking does not change)
    until_last_jump: int = 0
    #: the search kernel's deferred evaluation (``search_kernel.run``): kept to the end, the
    #: states opened unevaluated and those of them popped (None: every state evaluated when made)
    deferred: dict[str, object] | None = None

    def as_dict(self) -> dict[str, object]:
        """Plain dictionary for ``Result.details``."""
        return {"expansions": self.expansions, "generated": self.generated,
                "evaluated": self.evaluated, "reopened": self.reopened,
                "h_init": self.h_init, "seconds": round(self.seconds, 6),
                "until_last_jump": self.until_last_jump,
                **({"deferred": self.deferred} if self.deferred is not None else {})}


@dataclass(frozen=True)
class SearchOutcome:
    """``status`` is ``plan``, ``no_plan``, ``timeout`` or ``handoff`` (see ``best_first``);
    ``ops`` are operator indices."""

    status: str
    ops: tuple[int, ...] | None = None
    cost: int | None = None
    stats: SearchStats = field(default_factory=SearchStats)


class Node(NamedTuple):
    """What the search knows of a state: its best ``g``, the parent and operator that gave it
    (None and -1 at the start), and its heuristic value."""

    g: int
    parent: int | None
    op: int
    h: float | int


class OpenEntry(NamedTuple):
    """An entry of the open list, ordered by priority, then ``h``, then age (``order``)."""

    priority: float | int
    h: float | int
    order: int
    g: int
    state: int


def extract(info: dict[int, Node], s: int) -> tuple[int, ...]:
    """The operators on the recorded path from the initial state to ``s``."""
    ops = []
    while True:
        node = info[s]
        if node.parent is None:
            break
        ops.append(node.op)
        s = node.parent
    ops.reverse()
    return tuple(ops)


def best_first(bt: BitTask, h: Heuristic, search: str = "astar", weight: float = 1.0,
               deadline: float | None = None, initial: int | None = None,
               successors: Callable[[int], list[int]] | None = None,
               handoff: Callable[[], bool] | None = None) -> SearchOutcome:
    """Search ``bt`` from ``initial`` (default: the task's) with heuristic ``h``.

    ``handoff`` (checked with the deadline) ends the search with status ``handoff`` when it
    returns True: the caller continues in the search kernel (``search_kernel``)."""
    if search not in SEARCHES:
        raise ValueError(f"unknown search {search!r} (known: {', '.join(SEARCHES)})")
    succ = successors or SuccessorGenerator(bt)
    t0 = time.perf_counter()
    s0 = bt.initial if initial is None else initial
    gmask, gpos = bt.goal_mask, bt.goal_pos
    keep, add, cost = bt.keep, bt.add, bt.cost
    cond = bt.cond or (None,) * len(add)
    w = 1 if search == "astar" else weight
    greedy = search == "gbfs"
    h0 = h(s0)
    if h0 == INF:
        return SearchOutcome("no_plan", stats=SearchStats(0, 0, 1, 0, h0, time.perf_counter() - t0))
    # state -> (g, parent state, operator, h): replaced as a whole, never in parts
    info: dict[int, Node] = {s0: Node(0, None, -1, h0)}
    closed: set[int] = set()
    open_list = [OpenEntry(h0 if greedy else w * h0, h0, 0, 0, s0)]
    counter = expansions = generated = reopened = jump = 0
    evaluated = 1
    layer = open_list[0].priority
    clock = time.perf_counter

    def stats() -> SearchStats:
        return SearchStats(expansions, generated, evaluated, reopened, h0, clock() - t0, jump)

    while open_list:
        entry = heappop(open_list)
        g, s = entry.g, entry.state
        if info[s].g != g:
            continue  # a cheaper path to s was found after this entry was pushed
        if entry.priority > layer:
            layer, jump = entry.priority, expansions
        if s in closed:
            reopened += 1
        else:
            closed.add(s)
        expansions += 1
        if s & gmask == gpos:
            ops = extract(info, s)
            return SearchOutcome("plan", ops, g, stats())
        if not expansions & 15:
            if deadline is not None and clock() > deadline:
                return SearchOutcome("timeout", stats=stats())
            if handoff is not None and handoff():
                return SearchOutcome("handoff", stats=stats())
        for o in succ(s):
            ce = cond[o]
            t = (s & keep[o]) | add[o] if ce is None else apply_conditional(s, keep[o], add[o], ce)
            generated += 1
            ng = g + cost[o]
            old = info.get(t)
            if old is None:
                ht = h(t)
                evaluated += 1
            elif ng < old.g:
                ht = old.h
            else:
                continue
            info[t] = Node(ng, s, o, ht)
            if ht == INF:
                continue
            counter += 1
            heappush(open_list, OpenEntry(ht if greedy else ng + w * ht, ht, counter, ng, t))
    return SearchOutcome("no_plan", stats=stats())


def kernel_best_first(ks, search: str = "astar", weight: float = 1.0, deadline: float | None = None,
                      initial: int | None = None, ties: int = 0, deferred: bool = False) -> SearchOutcome:
    """``best_first`` in the search kernel ``ks`` (a ``search_kernel.KernelSearch``): the same
    plans, costs and counters (with ``ties`` 0 and ``deferred`` false; otherwise LM-cut's maximum
    over those tie orders and, with ``deferred``, each state evaluated when first popped, see
    ``search_kernel.run``: the same costs under A*, other counters)."""
    if search not in SEARCHES:
        raise ValueError(f"unknown search {search!r} (known: {', '.join(SEARCHES)})")
    s0 = ks.bt.initial if initial is None else initial
    w = 1.0 if search == "astar" else float(weight)
    status, ops, cost, (ex, gen, ev, reo, jump), h0, seconds = ks.search(
        s0, search == "gbfs", w, deadline, ties, deferred)
    return SearchOutcome(status, ops, cost, SearchStats(ex, gen, ev, reo, h0, seconds, jump))
