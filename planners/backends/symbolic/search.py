"""Bidirectional symbolic uniform-cost search, cost-optimal (SymBA*'s blind search).

As in Torralba et al. 2017 ("Efficient symbolic search for cost-optimal planning", AIJ 242),
without heuristics: each direction is Dijkstra's algorithm over sets of states (Edelkamp and
Reffel 1998): the states first reached at cost ``g`` are one BDD, closed under the zero-cost
operators before their successors are computed (one image per operator and cost). Forward
search starts from the initial state, backward search from the goal states with preimages;
each step expands the direction whose next layer has the smaller BDD. A state reached by both
directions gives a plan of cost ``g_f + g_b``; the search stops when the cheapest open layers
of both directions cost together at least the best plan found (the stopping rule of
bidirectional Dijkstra, Goldberg and Harrelson 2005), so that plan is optimal. The plan is
read back layer by layer: a predecessor in a cheaper layer, through one operator.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from adlne.limits import Deadline

from .encoding import SymbolicTask

INF = float("inf")
DIRECTIONS = ("bidirectional", "forward", "backward")


@dataclass
class Frontier:
    """One direction: per cost, the closed layer as zero-cost sublayers, and the open sets."""

    forward: bool
    layers: dict[int, list[Any]] = field(default_factory=dict)   # g -> sublayers (expanded)
    open: dict[int, Any] = field(default_factory=dict)           # g -> states reached, not expanded
    closed: Any = None

    def top(self) -> float:
        """The cheapest open cost (INF when nothing is open)."""
        return min(self.open, default=INF)


@dataclass
class SearchResult:
    """``status`` is plan, no_plan or timeout; ``ops`` index ``FDTask.operators``."""

    status: str
    ops: tuple[int, ...] | None = None
    cost: int | None = None
    stats: dict[str, Any] = field(default_factory=dict)


class SymbolicSearch:
    """The search of the module docstring over one ``SymbolicTask``."""

    def __init__(self, st: SymbolicTask, direction: str = "bidirectional", deadline: Deadline | None = None):
        if direction not in DIRECTIONS:
            raise ValueError(f"unknown direction {direction!r} (known: {', '.join(DIRECTIONS)})")
        self.st, self.direction = st, direction
        self.deadline = deadline or Deadline.never()
        self.zero = [op for op in st.operators if op.cost == 0]
        self.by_cost: dict[int, list] = {}
        for op in st.operators:
            if op.cost > 0:
                self.by_cost.setdefault(op.cost, []).append(op)
        self.best: float = INF
        self.meeting: tuple[Any, int, int] | None = None   # (states, g forward, g backward)
        self.steps = {"forward": 0, "backward": 0}

    def _step(self, fr: Frontier, op, states: Any) -> Any:
        self.deadline.check("symbolic search")
        return self.st.image(op, states) if fr.forward else self.st.preimage(op, states)

    def run(self) -> SearchResult:
        """Search until the stopping rule, a proof that no plan exists, or the deadline."""
        mgr = self.st.mgr
        fw = Frontier(True, open={0: self.st.initial}, closed=mgr.false)
        bw = Frontier(False, open={0: self.st.goal}, closed=mgr.false)
        use = {"forward": (fw,), "backward": (bw,), "bidirectional": (fw, bw)}[self.direction]
        self._meet(fw, 0, self.st.initial, bw)
        while True:
            if fw.top() + bw.top() >= self.best:     # with no plan yet: one side is exhausted
                break
            live = [f for f in use if f.open]
            if not live:
                break
            fr = min(live, key=lambda f: mgr.dag_size(f.open[f.top()]))
            self._expand(fr, bw if fr.forward else fw)
        stats = {**{f"{k}_layers": v for k, v in self.steps.items()}}
        if self.meeting is None:
            return SearchResult("no_plan", stats=stats)
        ops = self._plan(fw, bw)
        return SearchResult("plan", ops, int(self.best), stats)

    def _expand(self, fr: Frontier, other: Frontier) -> None:
        mgr = self.st.mgr
        g = int(fr.top())
        layer = fr.open.pop(g) & ~fr.closed
        if layer == mgr.false:
            return
        self.steps["forward" if fr.forward else "backward"] += 1
        subs = [layer]
        reached = fr.closed | layer
        new = layer
        while self.zero and new != mgr.false:         # close the layer under zero-cost operators
            nxt = mgr.false
            for op in self.zero:
                nxt |= self._step(fr, op, new)
            new = nxt & ~reached
            if new != mgr.false:
                subs.append(new)
                reached |= new
                self._meet(fr, g, new, other)
        fr.layers[g] = subs
        fr.closed = reached
        self._meet(fr, g, layer, other)
        full = mgr.false
        for s in subs:
            full |= s
        for c, ops in sorted(self.by_cost.items()):
            succ = mgr.false
            for op in ops:
                succ |= self._step(fr, op, full)
            succ &= ~fr.closed
            if succ != mgr.false:
                fr.open[g + c] = fr.open.get(g + c, mgr.false) | succ
                self._meet(fr, g + c, succ, other)

    def _meet(self, fr: Frontier, g: int, states: Any, other: Frontier) -> None:
        """Record a plan through ``states`` (at cost ``g`` in ``fr``) and a set of ``other``."""
        mgr = self.st.mgr
        seen = [(h, s) for h, subs in other.layers.items() for s in subs] + list(other.open.items())
        for h, s in seen:
            if g + h < self.best:
                both = states & s
                if both != mgr.false:
                    self.best = g + h
                    self.meeting = (both, g, h) if fr.forward else (both, h, g)

    # --- reading the plan back ---------------------------------------------------------------
    def _plan(self, fw: Frontier, bw: Frontier) -> tuple[int, ...]:
        assert self.meeting is not None
        both, gf, gb = self.meeting
        st = self.st
        t = st.state(st.pick(both))
        head = self._trace(fw, t, gf)
        tail = self._trace(bw, t, gb)
        return tuple(reversed(head)) + tuple(tail)

    def _trace(self, fr: Frontier, t: Any, g: int) -> list[int]:
        """Operators from ``t`` (at cost ``g`` of ``fr``) back to ``fr``'s start, nearest first."""
        st, mgr = self.st, self.st.mgr
        out: list[int] = []
        start = st.initial if fr.forward else st.goal
        while True:
            if g == 0 and t & start != mgr.false:
                return out
            subs = fr.layers.get(g, [])
            k = next((i for i, s in enumerate(subs) if t & s != mgr.false), 0)
            found = None
            if k > 0:
                earlier = mgr.false
                for s in subs[:k]:
                    earlier |= s
                found = self._predecessor(fr, t, self.zero, earlier, g)
            if found is None:
                for c, ops in self.by_cost.items():
                    below = mgr.false
                    for s in fr.layers.get(g - c, []):
                        below |= s
                    if below != mgr.false:
                        found = self._predecessor(fr, t, ops, below, g - c)
                        if found is not None:
                            break
            assert found is not None, "a reached state has a predecessor in a cheaper layer"
            op, t, g = found
            out.append(op)

    def _predecessor(self, fr: Frontier, t: Any, ops, within: Any, g: int):
        st, mgr = self.st, self.st.mgr
        for op in ops:
            # forward: a state of ``within`` that op takes to t; backward: op's successor of t
            u = (st.preimage(op, t) if fr.forward else st.image(op, t)) & within
            if u != mgr.false:
                return op.index, st.state(st.pick(u)), g
        return None
