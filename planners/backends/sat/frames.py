"""The clauses of the SAT encoding that the groups imply, so that ``Encoding`` leaves them out.

With ``g`` a group (an exactly-one group of ``task.groups`` or a mutex group of invariant
synthesis) and its at-most-one at ``t + 1``: an operator that adds ``b`` of ``g`` falsifies every
other atom ``a`` of ``g`` already, so its delete clause ``-o | -a'`` follows from ``-o | b'``; and
in the frame ``-a | a' | deleters of a`` the deleters that add an atom of ``g`` (the movers of
``g``) are one literal ``M_g`` with ``-M_g | movers of g``: a mover that does not delete ``a``
cannot run in a reachable state with ``a`` (its successor would hold ``a`` and the atom it adds,
against the invariant), so by induction from the initial state every state is the successor of
the one before and both formulas have the same plans of every length.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Iterable

from adlne.grounding.relaxed import Levels
from adlne.grounding.task import GroundTask


@dataclass(frozen=True)
class GroupFrames:
    """What the encoding leaves out or shortens."""

    implied_deletes: frozenset[tuple[int, int]]   # (operator, atom): the delete clause follows
    frame_group: tuple[int | None, ...]   # per atom: the group whose M_g stands for its movers
    frame_rest: tuple[list[int], ...]   # per atom: the deleters left in its frame
    movers: tuple[list[int], ...]   # per group: the operators that add one of its atoms


def group_frames(task: GroundTask, levels: Levels, groups: Iterable[frozenset[int]],
                 adders: list[list[int]], deleters: list[list[int]]) -> GroupFrames:
    """The implied delete clauses and the frame groups of ``task`` (``adders``/``deleters``: the
    reachable operators that add/delete each atom unconditionally)."""
    n = len(task.atoms)
    groups = [g for g in groups if len(g) > 1]
    member: list[list[int]] = [[] for _ in range(n)]
    for i, g in enumerate(groups):
        for a in g:
            member[a].append(i)
    movers = tuple(sorted({j for a in g for j in adders[a]}) for g in groups)
    implied: set[tuple[int, int]] = set()
    for j, op in enumerate(task.operators):
        if levels.ops[j] is None:
            continue
        cond_add = frozenset().union(*(e.add for e in op.effects))
        for a in op.delete:
            if a not in cond_add and any(b != a and b in groups[i] for b in op.add for i in member[a]):
                implied.add((j, a))
    frame_group: list[int | None] = [None] * n
    frame_rest = list(deleters)
    for a in range(n):
        best, covered = None, 1
        for i in member[a]:
            hit = len(set(deleters[a]) & set(movers[i]))
            if hit > covered:
                best, covered = i, hit
        if best is not None:
            moving = set(movers[best])
            frame_group[a] = best
            frame_rest[a] = [j for j in deleters[a] if j not in moving]
    return GroupFrames(frozenset(implied), tuple(frame_group), tuple(frame_rest), movers)
