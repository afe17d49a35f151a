"""Pairs of operators that no shortest sequential plan takes one right after the other.

If ``o1`` then ``o2`` leads, from every state where the pair applies, to the state that one
operator ``o3`` (applicable there) leads to, or back to the same state, a plan with ``o1`` at step
``t`` and ``o2`` at ``t + 1`` has a shorter plan with the same start and end (``o3`` in their
place, or neither): elevators' ``move f1 f2; move f2 f3`` is ``move f1 f3``, ``board; leave`` on
one floor is nothing. The horizon grows one step at a time from an admissible lower bound, so when
horizon ``T`` is solved no plan is shorter, every plan of ``T`` steps is a shortest one and has
no such pair, nor ``o1 ... o2`` with every operator in between commuting with ``o1`` (``o1``
can move next to ``o2``): the clauses (``Encoding._redundancy_step``) lose no plan of the horizon
being solved, and a refuted horizon still proves that no plan of that length exists (a form of
the redundancy constraints of Rintanen, Heljanko & Niemelä 2006, for compositions instead of
reorderings).

What the pair leaves true and false is computed over every reachable state the pair applies in,
from the pair's preconditions and the mutex groups (an atom of a group with a true one is false) (STRIPS operators without conditional effects; tasks with them get
no pairs).
"""

from __future__ import annotations

from adlne.limits import Deadline
from adlne.grounding.task import GroundOperator, GroundTask


def _composes(o1: GroundOperator, o2: GroundOperator, others: dict[int, frozenset[int]]
              ) -> tuple[frozenset[int], frozenset[int], frozenset[int], frozenset[int]] | None:
    """What holds before the pair (true, false) and what it makes true and false, or None when
    ``o2`` never applies right after ``o1`` in a state that keeps the mutex groups (``others``:
    per atom, the atoms that cannot hold with it)."""
    if (o2.pre_pos & o1.delete) or (o2.pre_neg & o1.add):
        return None
    true = o1.pre_pos | (o2.pre_pos - o1.add)
    after = (o1.pre_pos - o1.delete) | o1.add | (o2.pre_pos - o1.add)
    if any(others.get(a, frozenset()) & after for a in after):
        return None   # the state after o1 would break a mutex group
    false = frozenset().union(o1.pre_neg | (o2.pre_neg - o1.delete), *(others.get(a, ()) for a in true))
    if true & false:
        return None
    made_true = (o1.add - o2.delete) | o2.add
    made_false = (o1.delete - o2.add) | o2.delete
    return true, false, made_true, made_false


def _same_effect(o3: GroundOperator, true: frozenset[int], false: frozenset[int],
                 made_true: frozenset[int], made_false: frozenset[int]) -> bool:
    """Does ``o3`` apply in every state with ``true``/``false`` and give there what the pair gives?"""
    if not (o3.pre_pos <= true and o3.pre_neg <= false):
        return False
    for a in o3.add:   # o3 makes a true: the pair must leave it true
        if a in made_false or (a not in made_true and a not in true):
            return False
    for a in o3.delete:
        if a in made_true or (a not in made_false and a not in false):
            return False
    # what the pair changes, o3 changes too (unless it already held)
    return all(a in o3.add or (a in true and a not in o3.delete) for a in made_true) and \
        all(a in o3.delete or (a in false and a not in o3.add) for a in made_false)


def redundant_pairs(task: GroundTask, usable: set[int], mutexes: tuple[frozenset[int], ...] = (),
                    deadline: Deadline | None = None) -> dict[int, frozenset[int]]:
    """Per operator ``o1`` of ``usable``, the operators ``o2`` that no shortest plan takes right
    after it (their composition is one operator of ``usable``, or changes nothing); ``mutexes``
    (invariants of every reachable state, with the task's exactly-one groups) tell what is false
    where an atom is true."""
    if task.has_conditional_effects:
        return {}
    others: dict[int, frozenset[int]] = {}
    for g in tuple(map(frozenset, task.groups)) + tuple(mutexes):
        for a in g:
            others[a] = others.get(a, frozenset()) | (g - {a})
    ops = task.operators
    adders: dict[int, list[int]] = {}
    deleters: dict[int, list[int]] = {}
    readers: dict[int, list[int]] = {}
    for j in sorted(usable):
        op = ops[j]
        for a in op.add:
            adders.setdefault(a, []).append(j)
        for a in op.delete:
            deleters.setdefault(a, []).append(j)
        for a in op.pre_pos | op.delete:
            readers.setdefault(a, []).append(j)
    out: dict[int, frozenset[int]] = {}
    for i, j1 in enumerate(sorted(usable)):
        if deadline is not None and i % 64 == 0:
            deadline.check("redundant operator pairs")
        o1 = ops[j1]
        after = {j2 for a in o1.add for j2 in readers.get(a, ())}
        after |= {j2 for a in o1.delete for j2 in adders.get(a, ())}
        found = set()
        for j2 in after:
            parts = _composes(o1, ops[j2], others)
            if parts is None:
                continue
            true, false, made_true, made_false = parts
            changed_t, changed_f = made_true - true, made_false - false
            if not changed_t and not changed_f:
                found.add(j2)   # the pair changes nothing
                continue
            a = min(changed_t) if changed_t else min(changed_f)
            candidates = adders.get(a, ()) if changed_t else deleters.get(a, ())
            if any(_same_effect(ops[j3], true, false, made_true, made_false) for j3 in candidates):
                found.add(j2)
        if found:
            out[j1] = frozenset(found)
    return out
