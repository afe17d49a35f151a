"""Exact explicit-state strong and strong-cyclic search: the fixpoint on a growing AND/OR graph.

The algorithm is LAO*'s loop (Hansen & Zilberstein 2001) with the value revision replaced by
the exact fixpoints of the FOND literature on the explored graph:

- strong-cyclic (Cimatti, Pistore, Roveri & Traverso 2003): ``W = nu Z. mu Y. Goal | FairPre(Z, Y)``,
  where a state is in ``FairPre(Z, Y)`` when it has a fair operator whose outcomes all lie in
  ``Z`` and one of which lies in ``Y``, or an adversarial operator whose outcomes all lie in ``Y``
  (the fair predecessor of Banerjee, Majumdar, Mallik, Schmuck & Soudjani 2022, which mixes the
  two: "dual FOND");
- strong: ``mu Y. Goal | StrongPre(Y)`` (every outcome in ``Y``), an acyclic policy.

The least fixpoint (``mu Y``, as ranks) is computed level by level on arrays of the moves
(``ranks``), or by the compiled Dijkstra of ``ranks_kernel`` once the fixpoints have cost
``RANKS_COMPILE_AFTER``; the greatest one (``nu Z``) iterates it, from the last fixpoint's ``W``
(``fixpoint`` says why that is exact).

States not yet expanded (the frontier) count as winning, at their heuristic distance (FF) plus
``FRONTIER_RANK`` (so that a route closed to the goal is preferred to any open one), so the fixpoint over-approximates the winning region: an initial state outside it is a proof that
no policy exists (the expanded part is exact; a state whose goal is not even relaxed-reachable
is a dead end). Inside it, the least fixpoint's ranks give a policy (each state takes an
operator that leads, through some outcome, to a lower rank; for adversarial operators, through
all of them). When the states reachable under that policy contain no frontier state, it is a
solution; otherwise the graph grows from those frontier states (``dive``: a lazy greedy
best-first search with preferred operators until it joins the explored graph, as PRP finds a
weak plan for each open state; with few open states, ``_extend`` closes them one after the
other along a greedy policy before the next fixpoint) and the fixpoint is computed again. A dive
first replays a weak plan regressed to partial states (``regression``, PRP) and then climbs
with FF's enforced hill-climbing (``ehc``) before its greedy search.
``explore`` (``blind``) is the same fixpoint on the whole reachable graph, for small tasks.

States are identified up to their live atoms (``compiled``): those that some operator
relaxed-reachable from the state reads, or the goal reads. Two states that agree on their live
atoms have the same live atoms (relaxed reachability only depends on them), the same applicable
operators (they are relaxed-reachable, so their preconditions read live atoms only) and
successors that agree again on the successors' live atoms: the classes are a bisimulation, so
the search is exact on the quotient. Once the first ``LIVENESS_TRIAL`` states forgot nothing,
liveness is given up (every atom some operator or the goal reads counts) and states are
evaluated only when expanded.
"""

from __future__ import annotations

import heapq
import logging
import time
from collections import deque
from dataclasses import dataclass, field
from operator import itemgetter

import numpy as np

from adlne.limits import Deadline

from .compiled import INF, Compiled
from .ehc import climb
from .ranks import Moves, rank_arrays, ranks_kernel_cached
from .regression import Regression

log = logging.getLogger(__name__)

FRONTIER, EXPANDED, GOAL, DEAD = 0, 1, 2, 3
LIVENESS_TRIAL = 50       # states analysed before liveness is given up when it never forgets anything
DIVE_LIMIT = 5000
EXTEND_BELOW = 4          # fewer frontier nodes under the policy than this: extend greedily (``_extend``)
#: what a frontier node's rank adds to its heuristic: more than any rank through expanded nodes
#: only, so a policy that reaches the goal without the frontier is always preferred (PRP keeps
#: the weak plans it found); the fixpoint's sets do not depend on it, only its choice of moves
FRONTIER_RANK = 1e9
#: CPU seconds of fixpoints by levels after which they run compiled (``ranks_kernel``: the same
#: ranks in ``O(E + N log N)`` instead of ``O(E)`` per level; about 0.6 s to import numba)
RANKS_COMPILE_AFTER = 0.5
#: seconds the deadline must leave for a first compilation of ``ranks_kernel`` (about 2 s CPU)
RANKS_FRESH_COMPILE = 4.0
#: what a dive's preferred list gains in the alternation when h improves (Fast Downward's ``boost``)
BOOST = 1000


@dataclass
class SearchStats:
    """Counters of one search."""

    expanded: int = 0
    generated: int = 0
    analysed: int = 0
    dead_ends: int = 0
    fixpoints: int = 0
    z_rounds: int = 0
    liveness: bool = True
    replayed: int = 0        # dives closed by replaying a regressed route (``regression``)

    def as_dict(self) -> dict[str, int | bool]:
        """For ``details``."""
        return dict(self.__dict__)


@dataclass
class Solution:
    """A policy: for each node reachable under it (not a goal), its operator; nodes by id."""

    policy: dict[int, int]
    raw: list[int]
    live: list[int]
    init: int
    stats: SearchStats
    depth: int = 0           # the longest rank along the policy (strong: the longest run)


@dataclass
class Refutation:
    """No policy: the initial state is outside the fixpoint of the explored graph."""

    explored: int
    dead_ends: int
    stats: SearchStats
    reason: str = ""


@dataclass
class _Graph:
    raw: list[int] = field(default_factory=list)
    live: list[int] = field(default_factory=list)
    h: list[float] = field(default_factory=list)
    kind: list[int] = field(default_factory=list)
    acts: list[list[tuple[int, tuple[int, ...]]]] = field(default_factory=list)
    helpful: list[frozenset[int]] = field(default_factory=list)
    analysed: list[bool] = field(default_factory=list)


class ExplicitSearch:
    """One search on one compiled task (``strong``: acyclic policies, every outcome adversarial)."""

    def __init__(self, c: Compiled, deadline: Deadline, strong: bool = False, liveness: str = "auto",
                 lazy: bool = True, blind: bool = False, prefer_closed: bool = True, hill_climb: bool = True,
                 regress: bool = True):
        self.c = c
        self.hill_climb = hill_climb          # dives try enforced hill-climbing first (``ehc``)
        self.frontier_rank = FRONTIER_RANK if prefer_closed else 0.0
        self.boost = BOOST
        self.deadline = deadline
        self.strong = strong
        self.stats = SearchStats(liveness=liveness != "off")
        self.liveness_mode = liveness
        self.lazy = lazy
        self.blind = blind                    # no heuristic: ``explore`` builds the whole reachable graph
        if blind:
            self.stats.liveness = False
        self.g = _Graph()
        self.by_raw: dict[int, int] = {}
        self.by_key: dict[int, int] = {}
        self.forgot = False
        self.moves = Moves()                  # every move as numbered arrays, for the fixpoint (``ranks``)
        self._winning: np.ndarray | None = None   # the last fixpoint's W (``fixpoint`` starts from it)
        self._kinds = np.zeros(0, dtype=np.int8)  # ``_mirror``: each node's kind, its source rank ...
        self._sources = np.zeros(0, dtype=float)
        self._open = np.zeros(0, dtype=np.int64)  # ... and the frontier nodes among them
        self.fixpoint_seconds = 0.0           # CPU seconds in fixpoints (``_compiled_ranks``)
        self._ranks_cached = ranks_kernel_cached()
        self.goal_node = self._new(0, 0, 0.0, GOAL)
        self.fair = [f and not strong for f in c.fair]
        self.closed_ranks: list[float] = []   # the ranks of the last fixpoint followed (``_joins``)
        self.regression = Regression(self) if regress and not blind else None

    # --- nodes -----------------------------------------------------------------------------------
    def _new(self, raw: int, live: int, h: float, kind: int) -> int:
        g = self.g
        g.raw.append(raw)
        g.live.append(live)
        g.h.append(h)
        g.kind.append(kind)
        g.acts.append([])
        g.helpful.append(frozenset())
        g.analysed.append(True)
        return len(g.raw) - 1

    def node(self, s: int, h: float = 0.0) -> int:
        """The node of raw state ``s`` (created, analysed and classified on first sight).

        Once liveness is off (every readable atom counts), a new state is analysed only when it
        is expanded (deferred evaluation, as Fast Downward's lazy search): until then it enters
        the frontier at ``h``, its parent's estimate.
        """
        found = self.by_raw.get(s)
        if found is not None:
            return found
        c = self.c
        self.stats.generated += 1
        if c.is_goal(s):
            self.by_raw[s] = self.goal_node
            return self.goal_node
        if self.lazy and not self.stats.liveness:
            key = (c.readable << c.n) | (s & c.readable)
            found = self.by_key.get(key)
            if found is None:
                found = self._new(s, c.readable, h, FRONTIER)
                self.g.analysed[found] = False
                self.by_key[key] = found
            self.by_raw[s] = found
            return found
        a = c.analyse(s, self.stats.liveness)
        self.stats.analysed += 1
        live = a.live
        if self.stats.liveness and self.liveness_mode == "auto" and not self.forgot:
            if live & c.readable != c.readable:
                self.forgot = True
            elif self.stats.analysed >= LIVENESS_TRIAL:
                self.stats.liveness = False   # it never forgot anything: stop paying for it
        key = (live << c.n) | (s & live)
        found = self.by_key.get(key)
        if found is None:
            found = self._new(s, live, a.h, DEAD if a.h == INF else FRONTIER)
            self.g.helpful[found] = a.helpful
            self.by_key[key] = found
            if a.h == INF:
                self.stats.dead_ends += 1
        self.by_raw[s] = found
        return found

    def evaluate(self, i: int) -> bool:
        """Analyse node ``i`` if it was not yet (deferred evaluation): its h and helpful operators;
        False when it is a dead end (no goal clause relaxed-reachable) or was one already."""
        g = self.g
        if not g.analysed[i]:
            a = self.c.analyse(g.raw[i], False)
            self.stats.analysed += 1
            g.analysed[i] = True
            g.h[i], g.helpful[i] = a.h, a.helpful
            if a.h == INF:
                self._dead(i)
        return g.kind[i] != DEAD

    def expand(self, i: int, evaluate: bool = True) -> None:
        """Generate the operators of frontier node ``i`` and their successor nodes (``evaluate``:
        its heuristic first, unless blind; a replayed plan, ``regression``, needs none)."""
        g, c = self.g, self.c
        s = g.raw[i]
        if evaluate and not self.blind and not self.evaluate(i):
            return
        acts: list[tuple[int, tuple[int, ...]]] = []
        seen: set[tuple[bool, tuple[int, ...]]] = set()
        h = max(0.0, g.h[i] - 1.0)
        for o in c.applicable(s):
            succ = {self.node(out.apply(s), h) for out in c.outcomes[o]}
            if self.fair[o]:
                succ.discard(i)          # retrying is harmless under fairness
            elif i in succ:
                continue                 # an adversarial self-loop can repeat for ever
            if not succ or any(g.kind[t] == DEAD for t in succ):
                continue
            succ_key = tuple(sorted(succ))
            if (self.fair[o], succ_key) in seen:   # the same successors, the same fairness: the same move
                continue
            seen.add((self.fair[o], succ_key))
            acts.append((o, succ_key))
        self.stats.expanded += 1
        g.acts[i] = acts
        if not acts:
            self._dead(i)
            return
        g.kind[i] = EXPANDED
        for k, (o, succ) in enumerate(acts):
            self.moves.add(i, k, self.fair[o], succ)

    def _dead(self, i: int) -> None:
        """Frontier node ``i`` is a dead end."""
        self.g.kind[i] = DEAD
        self.stats.dead_ends += 1

    def dive(self, start: int) -> None:
        """A weak plan from frontier node ``start``, to the goal or to a closed route of the last fixpoint.

        Three attempts, cheapest first: replaying a regressed route whose condition ``start``
        satisfies (``regression``, as PRP's partial states); enforced hill-climbing with helpful
        operators (``ehc``, FF's search); then lazy greedy best-first search with preferred
        operators (Richter & Helmert 2009, Fast Downward's ``lazy_greedy``): a node is evaluated
        when it is expanded; its successors enter an open list at its heuristic value, those of
        helpful operators in a second list taken in turn with the first. The search stops at the
        goal or at an expanded node the last fixpoint routes to the goal (``_joins``; other
        expanded nodes are searched through), or after ``DIVE_LIMIT`` expansions; every node any
        attempt expands stays in the AND/OR graph, so the next fixpoint judges them all.
        """
        g = self.g
        if g.kind[start] != FRONTIER:
            return
        if self.regression is not None:
            cond = self.regression.match(g.raw[start])
            if cond is not None and self.regression.follow(start, cond):
                self.stats.replayed += 1
                return
            if g.kind[start] != FRONTIER:
                return
        if self.hill_climb and climb(self, start, DIVE_LIMIT):
            return
        if g.kind[start] != FRONTIER and g.kind[start] != EXPANDED:
            return
        lists: tuple[list, list] = ([], [(g.h[start], 0, start)])
        opened = {start}
        count = 0
        priority = [0, 0]          # Fast Downward's alternation: the list taken least so far, ...
        best_h = g.h[start]
        for _ in range(DIVE_LIMIT):
            if not lists[0] and not lists[1]:
                return
            q = (0 if priority[0] <= priority[1] else 1) if lists[0] and lists[1] else (0 if lists[0] else 1)
            priority[q] += 1
            _, _, cur = heapq.heappop(lists[q])
            if g.kind[cur] == FRONTIER:
                self.deadline.check("FOND search (expanding states)")
                self.expand(cur)
            if g.kind[cur] != EXPANDED:
                continue
            helpful, h = g.helpful[cur], g.h[cur]
            if h < best_h:         # ... and the preferred list boosted when h improves
                best_h = h
                priority[0] -= self.boost
            for o, succ in g.acts[cur]:
                for t in succ:
                    k = g.kind[t]
                    if k == GOAL or (k == EXPANDED and t not in opened and self._joins(t)):
                        return
                    if k != DEAD and t not in opened:
                        opened.add(t)
                        count += 1
                        heapq.heappush(lists[0 if o in helpful else 1],
                                       (g.h[t] if g.analysed[t] else h, count, t))

    def _joins(self, t: int) -> bool:
        """A dive that reaches expanded node ``t`` stops there: ``t`` has a route to the goal through
        expanded nodes in the last fixpoint (PRP stops where the policy already handles a state);
        a node off every such route is searched through (its moves, without a new expansion)."""
        if not self.frontier_rank:
            return True
        rank = self.closed_ranks
        return t < len(rank) and rank[t] < self.frontier_rank

    # --- the fixpoint ------------------------------------------------------------------------------
    def fixpoint(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(in_Z, rank, best operator index)`` of the (strong or strong-cyclic) fixpoint on the graph.

        The greatest fixpoint ``nu Z`` starts from the last one's ``W`` (on the nodes it knew; a
        new node starts inside): the graph only grows by expanding frontier nodes, which the last
        fixpoint counted as winning sinks, and an expanded node keeps its moves, so a node
        winning now was winning then (a policy now, stopped where it enters the old frontier, was
        a policy then) and ``W_now`` lies inside that start. The iteration from any superset of
        the greatest fixpoint ends on it (every set it passes contains it, and it stops on a set
        that is its own predecessor), so the answer is the same and only the rounds that removed
        the old losers again are saved.
        """
        g = self.g
        self.stats.fixpoints += 1
        spent = time.process_time()
        kind, base = self._mirror()
        in_z = kind != DEAD
        last = self._winning
        if last is not None and not self.strong:
            in_z[:len(last)] &= last
        compiled = self._compiled_ranks()
        while True:
            self.stats.z_rounds += 1
            self.deadline.check("FOND search (fixpoint)")
            rank, best = rank_arrays(self.moves, np.where(in_z, base, INF), in_z,
                                     lambda: self.deadline.check("FOND search (fixpoint)"), compiled)
            y = rank < INF
            if self.strong or not (in_z & ~y).any():
                break
            in_z &= y
        in_w = in_z & y
        self._winning = in_w
        self.fixpoint_seconds += time.process_time() - spent
        return in_w, rank, best

    def _mirror(self) -> tuple[np.ndarray, np.ndarray]:
        """``(kind, source rank)`` of every node as arrays, updated rather than rebuilt.

        Only the nodes added since the last call are read, and the kinds of those that were
        frontier nodes then: a node's kind changes only while it is on the frontier (``expand``
        makes it expanded or dead, for good), and its heuristic only when it leaves it (a lazy
        node is analysed when expanded), after which its source rank is INF
        (``test_fond_fixpoint`` checks the mirror against the graph).
        """
        g = self.g
        kind, base, old = self._kinds, self._sources, len(self._kinds)
        if len(self._open):
            now = np.array(itemgetter(*self._open.tolist(), 0)(g.kind)[:-1], dtype=np.int8)   # a tuple
            kind[self._open] = now
            base[self._open[now != FRONTIER]] = INF
        if len(g.raw) > old:
            new_kind = np.array(g.kind[old:], dtype=np.int8)
            new_h = np.array(g.h[old:], dtype=float)
            new_base = np.where(new_kind == GOAL, 0.0, np.where(new_kind == FRONTIER, self.frontier_rank + new_h, INF))
            kind = self._kinds = np.concatenate((kind, new_kind))
            base = self._sources = np.concatenate((base, new_base))
        self._open = np.flatnonzero(kind == FRONTIER)
        return kind, base

    def _compiled_ranks(self) -> bool:
        """Whether the least fixpoint runs compiled (``ranks_kernel``): once the fixpoints by
        levels have spent ``RANKS_COMPILE_AFTER`` CPU seconds, and a first compilation only when
        the deadline leaves ``RANKS_FRESH_COMPILE`` seconds for it (the compiler cannot be stopped)."""
        if self.fixpoint_seconds < RANKS_COMPILE_AFTER:
            return False
        if not self._ranks_cached:
            left = self.deadline.remaining()
            if left is not None and left < RANKS_FRESH_COMPILE:
                return False
            self._ranks_cached = True      # it compiles now, into numba's cache
        return True

    # --- the loop -----------------------------------------------------------------------------------
    def explore(self, limit: int, deadline: Deadline) -> Solution | Refutation | None:
        """Blind: expand every reachable node (at most ``limit``), then one exact fixpoint; None past the limit."""
        assert self.blind and self.lazy
        g = self.g
        init = self.node(self.c.init)
        if g.kind[init] == GOAL:
            return Solution({}, g.raw, g.live, init, self.stats)
        queue = deque([init])
        while queue:
            i = queue.popleft()
            if g.kind[i] != FRONTIER:
                continue
            if len(g.raw) > limit:
                return None
            if not self.stats.expanded & 31:
                deadline.check("FOND search (exploring every reachable state)")
            self.expand(i)
            for _, succ in g.acts[i]:
                queue.extend(t for t in succ if g.kind[t] == FRONTIER)
        return self._answer(init)

    def _answer(self, init: int) -> Solution | Refutation | None:
        in_w, rank, best = self.fixpoint()
        if not in_w[init]:
            return self._refutation()
        policy, frontier, depth = self._follow(init, rank, best)
        return None if frontier else Solution(policy, self.g.raw, self.g.live, init, self.stats, depth)

    def _refutation(self) -> Refutation:
        g = self.g
        return Refutation(len(g.raw), self.stats.dead_ends, self.stats,
                          f"the initial state is outside the {'strong' if self.strong else 'strong-cyclic'} "
                          f"fixpoint of the {len(g.raw)} states explored "
                          f"({self.stats.dead_ends} proven dead ends)")

    def run(self) -> Solution | Refutation:
        """Search until a policy is closed or the initial state leaves the fixpoint."""
        g = self.g
        init = self.node(self.c.init)
        if g.kind[init] == GOAL:
            return Solution({}, g.raw, g.live, init, self.stats)
        self.dive(init)
        while True:
            in_w, rank, best = self.fixpoint()
            if not in_w[init]:
                return self._refutation()
            policy, frontier, depth = self._follow(init, rank, best)
            if not frontier:
                return Solution(policy, g.raw, g.live, init, self.stats, depth)
            if len(frontier) > EXTEND_BELOW:
                for f in frontier:
                    self.dive(f)
            else:   # one open state at a time would cost a fixpoint per state
                self._extend(init, rank, best)

    def _extend(self, init: int, rank: np.ndarray, best: np.ndarray) -> None:
        """Grow the graph along the policy without a new fixpoint, as PRP closes open states one by one.

        From ``init``, each ranked node takes its ranked operator, each frontier node is dived
        into (``dive``) and then takes its greedy best operator (the lowest rank, or heuristic
        for nodes the last fixpoint did not see, over its successors: the lowest for a fair
        operator, the highest for an adversarial one), until the greedy policy is closed or a
        node has no operator left. Only the next fixpoint decides what the graph proves.
        """
        g = self.g
        known = len(rank)
        seen = {init}
        queue = deque([init])

        def value(t: int) -> float:
            if g.kind[t] == GOAL:
                return 0.0
            if t < known and rank[t] < INF:
                return rank[t]
            if g.kind[t] == DEAD:
                return INF
            guess = g.h[t] if g.analysed[t] else g.h[t] + 3.0   # a guess: worse than a known value
            return self.frontier_rank + guess

        while queue:
            i = queue.popleft()
            if g.kind[i] == FRONTIER:
                self.dive(i)
            if g.kind[i] == GOAL:
                continue
            if g.kind[i] != EXPANDED:
                return
            acts = g.acts[i]
            k = best[i] if i < known else -1
            if k < 0 or any(g.kind[t] == DEAD for t in acts[k][1]):
                scores = [(min if self.fair[o] else max)(value(t) for t in succ) for o, succ in acts]
                k = min(range(len(acts)), key=scores.__getitem__)
                if scores[k] == INF:
                    return
            for t in acts[k][1]:
                if t not in seen:
                    seen.add(t)
                    queue.append(t)

    def _follow(self, init: int, rank: np.ndarray, best: np.ndarray) -> tuple[dict[int, int], list[int], int]:
        """The policy from ``init`` under the ranks: its nodes and operators, and the frontier it reaches."""
        g = self.g
        self.closed_ranks = rank
        if self.regression is not None:
            self.regression.update(rank, best)
        policy: dict[int, int] = {}
        frontier: list[int] = []
        seen = {init}
        queue = deque([init])
        depth = 0
        while queue:
            i = queue.popleft()
            k = g.kind[i]
            if k == GOAL:
                continue
            if k == FRONTIER:
                frontier.append(i)
                continue
            assert k == EXPANDED and best[i] >= 0, "a node of the fixpoint has a ranked operator"
            o, succ = g.acts[i][best[i]]
            policy[i] = o
            depth = max(depth, int(rank[i]))
            for t in succ:
                if t not in seen:
                    seen.add(t)
                    queue.append(t)
        return policy, frontier, depth
