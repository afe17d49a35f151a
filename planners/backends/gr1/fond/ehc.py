"""Enforced hill-climbing with helpful operators: the first attempt of a dive (``ExplicitSearch.dive``).

FF's search (Hoffmann & Nebel 2001, section 4): from the current state, a breadth-first search
over the successors of the helpful operators only, until a state of strictly lower heuristic
value; that state becomes the current one, until the goal. Here the successors are those of every
outcome of an operator (the all-outcomes determinisation), the climb also ends where it joins a
state the last fixpoint routes to the goal (``ExplicitSearch._joins``), and it gives up when the
breadth-first search runs out of helpful successors or past ``limit`` expansions (FF then falls
back to a complete best-first search; the dive does: its lazy greedy search). Every state it
expands is expanded in full (all operators, all outcomes) into the AND/OR graph, so the
fixpoint judges everything it found; the climb only chooses which states to expand.
"""

from __future__ import annotations

from collections import deque
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from .explicit import ExplicitSearch


def climb(search: "ExplicitSearch", start: int, limit: int) -> bool:
    """Hill-climb from frontier node ``start``; True when it reached the goal or joined a closed route."""
    from .explicit import DEAD, EXPANDED, FRONTIER, GOAL

    g = search.g
    if not search.evaluate(start):
        return False
    cur = start
    spent = 0
    while True:
        bound = g.h[cur]
        queue = deque([cur])
        seen = {cur}
        better = -1
        while queue and better < 0:
            i = queue.popleft()
            if g.kind[i] == FRONTIER:
                if spent >= limit:
                    return False
                search.deadline.check("FOND search (hill-climbing)")
                search.expand(i)
                spent += 1
            if g.kind[i] != EXPANDED:
                continue
            if _joined(search, i):
                return True
            helpful = g.helpful[i]
            for o, succ in g.acts[i]:
                if o not in helpful:
                    continue
                for t in succ:
                    if t in seen:
                        continue
                    seen.add(t)
                    k = g.kind[t]
                    if k == GOAL or (k == EXPANDED and search._joins(t)):
                        return True
                    if k == DEAD or (k == FRONTIER and not search.evaluate(t)):
                        continue
                    if g.h[t] < bound:
                        better = t
                        break
                    queue.append(t)
                if better >= 0:
                    break
        if better < 0:
            return False
        cur = better


def _joined(search: "ExplicitSearch", i: int) -> bool:
    """Some successor of expanded node ``i``, through any operator, is the goal, joins a closed
    route, or satisfies a regressed condition whose replay closes it (``regression``)."""
    from .explicit import EXPANDED, FRONTIER, GOAL

    g = search.g
    regression = search.regression
    for _, succ in g.acts[i]:
        for t in succ:
            k = g.kind[t]
            if k == GOAL or (k == EXPANDED and search._joins(t)):
                return True
            if k == FRONTIER and regression is not None:
                cond = regression.match(g.raw[t])
                if cond is not None and regression.follow(t, cond):
                    search.stats.replayed += 1
                    return True
    return False
