"""Weak plans regressed to partial states, as PRP does (Muise, McIlraith & Beck 2012).

A closed route of the last fixpoint (``ExplicitSearch._follow``: nodes whose rank comes from
the goal through expanded nodes only) is a weak plan: each node's ranked operator, through the
outcome that gives the rank, leads to a node of lower rank, down to the goal. Regressing the
goal clause the route ends in through those steps gives, for each node ``n`` of the route, a
*condition*: a partial state (atoms that must be true, atoms that must be false) under which
the route's suffix from ``n`` reaches the goal in the all-outcomes determinisation
(``regress``: ``P' = (P - add) | pre+``, ``N' = (N - delete) | pre-``). A new state that satisfies
the condition of ``n`` is closed by that suffix without search: ``follow`` replays it, expanding
every state on the way in full into the AND/OR graph, so the next fixpoint judges it (the replay
only chooses what to expand; the other outcomes of its steps are frontier states as usual).
Outcomes with conditional effects and adversarial operators with several outcomes are not
regressed (their routes get no condition).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from .compiled import INF, bits, mask

if TYPE_CHECKING:
    from .explicit import ExplicitSearch

#: the most conditions ``match`` scans (the lowest ranks first: the shortest suffixes)
MAX_CONDITIONS = 4000
GOAL_STEP = -1
#: the conditions are rebuilt when the expanded nodes grew by this share, and by at least REFRESH_MIN
REFRESH_GROWTH = 0.125
REFRESH_MIN = 16


@dataclass(frozen=True)
class Condition:
    """The partial state under which the route from ``node`` works, and the route's next step."""

    pos: int
    neg: int
    node: int
    operator: int
    outcome: int
    next: int           # the next node of the route, or ``GOAL_STEP``


class Regression:
    """The conditions of the closed routes of one fixpoint (``update``) and their use in dives."""

    def __init__(self, search: "ExplicitSearch"):
        self.search = search
        self.by_node: dict[int, Condition] = {}
        self.order: list[Condition] = []
        self.buckets: dict[int, list[tuple[int, Condition]]] = {}
        self.untriggered: list[tuple[int, Condition]] = []
        self.keys = 0
        self.expanded_at = 0    # the search's expanded nodes at the last rebuild (``update``)

    def update(self, rank: list[float], best: list[int]) -> None:
        """The conditions of every closed node of the fixpoint with ``rank`` and ``best``, lowest rank first.

        Rebuilt only once the expanded nodes grew by ``REFRESH_GROWTH`` (at least
        ``REFRESH_MIN``) since the last rebuild: a rebuild reads every closed node, and a search
        with a fixpoint every few expansions (spiky-tireworld p03: 1,051 fixpoints for 7,185
        expansions) spent most of its time here. Older conditions only guide dives (a replay
        checks every step and the fixpoint judges what it expands), so the engine stays exact.
        """
        s = self.search
        grown = s.stats.expanded - self.expanded_at
        if self.order and grown < max(REFRESH_MIN, REFRESH_GROWTH * self.expanded_at):
            return
        self.expanded_at = s.stats.expanded
        self._rebuild(rank, best)

    def _rebuild(self, rank: list[float], best: list[int]) -> None:
        from .explicit import EXPANDED, GOAL

        s = self.search
        g, c = s.g, s.c
        far = s.frontier_rank or INF
        closed = sorted((i for i, r in enumerate(rank) if r < far and g.kind[i] == EXPANDED and best[i] >= 0),
                        key=rank.__getitem__)
        by_node: dict[int, Condition] = {}
        for n in closed[:MAX_CONDITIONS]:
            o, succ = g.acts[n][best[n]]
            if len(succ) > 1 and not s.fair[o]:
                continue
            target = min(succ, key=lambda t: 0.0 if g.kind[t] == GOAL else rank[t])
            found = self._step(n, o, target, by_node)
            if found is not None:
                by_node[n] = found
        self.by_node = by_node
        self.order = list(by_node.values())
        self._index()

    def _index(self) -> None:
        """File each condition under its positive atom that the fewest conditions need (as the
        trigger index of ``compiled``), so ``match`` looks only at those a true atom of the state triggers."""
        freq: dict[int, int] = {}
        for cond in self.order:
            for a in bits(cond.pos):
                freq[a] = freq.get(a, 0) + 1
        self.buckets: dict[int, list[tuple[int, Condition]]] = {}
        self.untriggered: list[tuple[int, Condition]] = []
        for k, cond in enumerate(self.order):
            if cond.pos:
                a = min(bits(cond.pos), key=lambda x: (freq[x], x))
                self.buckets.setdefault(a, []).append((k, cond))
            else:
                self.untriggered.append((k, cond))
        self.keys = mask(self.buckets)

    def _step(self, n: int, o: int, target: int, by_node: dict[int, Condition]) -> Condition | None:
        """The condition of ``n``: the target's condition (or the goal clause) regressed through ``o``."""
        from .explicit import GOAL

        s = self.search
        g, c = s.g, s.c
        state = g.raw[n]
        for j, out in enumerate(c.outcomes[o]):
            if out.conditional:
                return None
            after = out.apply(state)
            if s.by_raw.get(after) != target:
                continue
            if g.kind[target] == GOAL:
                clause = next(((p, q) for p, q in c.goal if after & p == p and not after & q), None)
                if clause is None:
                    return None
                pos, neg, nxt = clause[0], clause[1], GOAL_STEP
            else:
                later = by_node.get(target)
                if later is None:
                    return None
                pos, neg, nxt = later.pos, later.neg, target
            if pos & out.delete & ~out.add or neg & out.add:
                return None
            pre = next(((p, q) for p, q in c.clauses[o] if state & p == p and not state & q), None)
            if pre is None:
                return None
            return Condition((pos & ~out.add) | pre[0], (neg & ~out.delete) | pre[1], n, o, j, nxt)
        return None

    def match(self, state: int) -> Condition | None:
        """The first condition (lowest rank) that ``state`` satisfies, or None."""
        found: tuple[int, Condition] | None = None
        for k, cond in self.untriggered:
            if not state & cond.neg:
                found = (k, cond)
                break
        buckets = self.buckets
        for a in bits(state & self.keys):
            for k, cond in buckets[a]:
                if found is not None and k >= found[0]:
                    break
                if state & cond.pos == cond.pos and not state & cond.neg:
                    found = (k, cond)
                    break
        return None if found is None else found[1]

    def follow(self, t: int, cond: Condition) -> bool:
        """Replay the route of ``cond`` from node ``t`` (which satisfies it); True when it reached
        the goal or joined a closed route (``ExplicitSearch._joins``)."""
        from .explicit import EXPANDED, FRONTIER, GOAL

        s = self.search
        g, c = s.g, s.c
        while True:
            k = g.kind[t]
            if k == GOAL or (k == EXPANDED and s._joins(t)):
                return True
            if k == FRONTIER:
                s.deadline.check("FOND search (replaying a regressed plan)")
                s.expand(t, evaluate=False)
                k = g.kind[t]
            if k != EXPANDED or all(o != cond.operator for o, _ in g.acts[t]):
                return False
            t = s.node(c.outcomes[cond.operator][cond.outcome].apply(g.raw[t]))
            if cond.next == GOAL_STEP:
                return g.kind[t] == GOAL
            nxt = self.by_node.get(cond.next)
            if nxt is None:
                return False
            cond = nxt
