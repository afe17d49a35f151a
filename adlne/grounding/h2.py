"""Layered h^2 reachability with one operator per step: Graphplan's mutexes for serial plans.

The planning graph of Blum & Furst (1997) with serial actions keeps, per layer ``t``, the literals
and the pairs of literals that some state reached in at most ``t`` steps may hold together
(Haslum & Geffner 2000, h^2 with unit costs, layer by layer). A literal is an atom being true
(``2a``) or false (``2a + 1``). A pair ``{l, m}`` holds at ``t + 1`` when it held at ``t`` (no
operator, or one that touches neither), when one operator applicable at ``t`` makes both true, or
when one makes ``l`` true and leaves ``m``, which held at ``t`` together with each of the
operator's preconditions. By induction every state reached in at most ``t`` steps holds only
pairs of layer ``t``, so a pair missing there is a mutex of step ``t`` of every plan (sound
clauses for a SAT encoding) and the first layer holding every goal pair is a lower bound on the
plan length. Operators with conditional effects are not modelled: such tasks get no layers.
"""

from __future__ import annotations

from dataclasses import dataclass

from adlne.limits import Deadline

from .task import GroundTask


@dataclass(frozen=True)
class PairLayers:
    """Per layer ``t``, ``pairs[t][l]``: the bit set of literals that may hold with literal ``l``
    after at most ``t`` steps (bit ``l`` itself: ``l`` may hold). Past the last layer the pairs no
    longer change (a fixpoint)."""

    pairs: tuple[tuple[int, ...], ...]

    def layer(self, t: int) -> tuple[int, ...]:
        """The pairs of layer ``t`` (the fixpoint for every ``t`` past the last layer)."""
        return self.pairs[min(t, len(self.pairs) - 1)]

    def holds(self, t: int, l: int, m: int) -> bool:
        """May literals ``l`` and ``m`` hold together after ``t`` steps?"""
        return bool(self.layer(t)[l] >> m & 1)

    def applicable(self, t: int, pre: list[int]) -> bool:
        """May a state after ``t`` steps hold every literal of ``pre`` (pairwise)?"""
        row = self.layer(t)
        return all(row[l] >> m & 1 for i, l in enumerate(pre) for m in pre[i:])

    def goal_layer(self, task: GroundTask) -> int | None:
        """The first layer holding every pair of goal literals (None: no layer does)."""
        goal = goal_literals(task)
        for t in range(len(self.pairs)):
            if self.applicable(t, goal):
                return t
        return None


def goal_literals(task: GroundTask) -> list[int]:
    """The goal as literals (``2a`` true, ``2a + 1`` false)."""
    return sorted([2 * a for a in task.goal_pos] + [2 * a + 1 for a in task.goal_neg])


def _operator_literals(task: GroundTask) -> list[tuple[list[int], int, int]]:
    """Per operator: its precondition literals, the bit set of its effect literals and of the
    literals its effects falsify."""
    out = []
    for op in task.operators:
        pre = sorted([2 * a for a in op.pre_pos] + [2 * a + 1 for a in op.pre_neg])
        eff = 0
        for a in op.add:
            eff |= 1 << (2 * a)
        for a in op.delete:
            eff |= 1 << (2 * a + 1)
        killed = 0
        for a in op.add:
            killed |= 1 << (2 * a + 1)
        for a in op.delete:
            killed |= 1 << (2 * a)
        out.append((pre, eff, killed))
    return out


def pair_layers(task: GroundTask, max_layers: int, deadline: Deadline | None = None) -> PairLayers | None:
    """The h^2 pair layers from the initial state, up to ``max_layers`` or the fixpoint (None for
    tasks with conditional effects, which this serial h^2 does not model)."""
    if task.has_conditional_effects:
        return None
    n = 2 * len(task.atoms)
    init = 0
    for a in range(len(task.atoms)):
        init |= 1 << (2 * a if a in task.initial else 2 * a + 1)
    row = tuple(init if init >> l & 1 else 0 for l in range(n))
    layers = [row]
    ops = _operator_literals(task)
    while len(layers) <= max_layers:
        if deadline is not None:
            deadline.check("h^2 layers")
        nxt = _step(row, ops, n)
        if nxt == row:
            break
        layers.append(nxt)
        row = nxt
    return PairLayers(tuple(layers))


def _step(row: tuple[int, ...], ops: list[tuple[list[int], int, int]], n: int) -> tuple[int, ...]:
    """The pairs one serial step after ``row``."""
    new = list(row)
    for pre, eff, killed in ops:
        compat = -1
        for i, l in enumerate(pre):
            r = row[l]
            if not r >> l & 1:
                compat = 0
                break
            compat &= r
        if not compat or any(not row[l] >> m & 1 for i, l in enumerate(pre) for m in pre[i + 1:]):
            continue
        if not pre:
            compat = 0
            for l in range(n):
                if row[l] >> l & 1:
                    compat |= 1 << l
        kept = (compat & ~killed) | eff
        e = eff
        while e:
            low = e & -e
            new[low.bit_length() - 1] |= kept
            e ^= low
    # symmetric closure: m joined l's row, so l joins m's
    for l in range(n):
        r = new[l] & ~row[l]
        while r:
            low = r & -r
            m = low.bit_length() - 1
            new[m] |= 1 << l
            r ^= low
    return tuple(new)
