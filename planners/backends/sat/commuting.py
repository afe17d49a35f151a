"""Which operators commute: the dependence relation behind the ordering constraints (``order``).

Two operators commute when neither changes an atom that the other reads or changes, so either
order gives the same state; a sequential plan's trace can be put in a normal form by swapping
adjacent commuting operators (the ``order=lex|adjacent`` constraints of ``encode``).
"""

from __future__ import annotations

from adlne.grounding.relaxed import Levels
from adlne.grounding.task import GroundTask


def dependent(task: GroundTask, levels: Levels) -> list[frozenset[int]]:
    """Per reachable operator ``j``, the reachable operators that do not commute with it (``j``
    itself included): one changes an atom that the other reads or changes (preconditions, effect
    conditions, effects). Two operators that commute give the same state in either order."""
    n = len(task.atoms)
    writers: list[list[int]] = [[] for _ in range(n)]
    readers: list[list[int]] = [[] for _ in range(n)]
    writes, reads = [], []
    for j, op in enumerate(task.operators):
        w = set(op.add) | set(op.delete)
        r = set(op.pre_pos) | set(op.pre_neg)
        for e in op.effects:
            w |= e.add | e.delete
            r |= e.cond_pos | e.cond_neg
        r |= w
        writes.append(w)
        reads.append(r)
        if levels.ops[j] is None:
            continue
        for x in w:
            writers[x].append(j)
        for x in r:
            readers[x].append(j)
    out: list[frozenset[int]] = []
    for j in range(len(task.operators)):
        dep: set[int] = set()
        if levels.ops[j] is not None:
            dep.add(j)
            for x in writes[j]:
                dep.update(readers[x])
            for x in reads[j]:
                dep.update(writers[x])
        out.append(frozenset(dep))
    return out
