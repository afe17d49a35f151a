"""Mutex groups of a grounded task: sets of atoms of which at most one is ever true.

The synthesis follows Fast Downward's translator (Helmert 2009, "Concise finite-domain
representations for PDDL planning tasks", AIJ 173, section 5, "invariant synthesis"): guess a
candidate, prove it *monotone* (true initially and kept by every operator), and when an operator
breaks the proof, *refine* the candidate with an atom that the operator deletes and needs, so
that the operator becomes balanced. Fast Downward guesses and proves over the schemas; here the
candidates are sets of ground atoms and the proof runs over the ground operators, which works
the same for every task that ``adlne.grounding.ground`` makes (PDDL or ADLnE, with conditional
effects) and only ever checks operators that relaxed reachability kept.

A set ``S`` is an invariant when at most one of its atoms is true initially and every operator
keeps it so. For an operator with precondition ``P`` (true atoms), ``N`` (false atoms), adds
``A`` and deletes ``D`` (a conditional effect is a separate *unit* whose condition joins
``P``/``N`` and whose ``D`` includes every delete that surely happens with it), in a state with
at most one atom of ``S`` true:

* the atoms of ``S`` that may be true before are ``P & S`` when that is not empty (then it is
  the one true atom; two of them mean the operator never applies), else ``S - N``;
* the unit is *too heavy* when it may add two atoms of ``S`` (also two conditional effects whose
  conditions can hold together), and *unbalanced* when it adds ``a`` in ``S`` while an atom of
  ``S`` other than ``a`` that may be true before is not deleted.

Refining an unbalanced unit adds one atom of ``P & D`` to the candidate (each choice is a new
candidate, as in Fast Downward); a too-heavy unit, or two initial atoms, rejects it. Candidates
start from the task's own exactly-one groups (integer variables), from every pair of atoms
that one operator exchanges (adds the one, needs and deletes the other), then from each atom
that an operator adds with the atoms it deletes, unless groups found so far cover the seed.
``exactly_one`` says where no "none of those" value is needed: the group is true initially and
every unit that may delete its true atom adds one of its atoms.
"""

from __future__ import annotations

import bisect
import logging
from dataclasses import dataclass
from functools import cached_property
from typing import AbstractSet, Iterable

from ..limits import Deadline
from .task import GroundTask

log = logging.getLogger(__name__)

#: candidates checked per seed atom (at least the task's atoms: a refinement adds one atom a
#: step, so a group of k atoms needs k - 1 steps from its seed; gripper with 200 balls has two of
#: 201), and in all (Fast Downward: 100,000 candidates in all)
SEED_BUDGET = 128
TOTAL_BUDGET = 100_000


@dataclass(frozen=True)
class _Unit:
    """An operator's unconditional part, or one conditional effect with its operator's part."""

    pre_pos: frozenset[int]
    pre_neg: frozenset[int]
    add: frozenset[int]
    delete: frozenset[int]   # deleted whenever the unit applies


def _units(task: GroundTask) -> list[tuple[_Unit, ...]]:
    """Per operator: its unconditional unit, then one unit per satisfiable conditional effect."""
    out = []
    for op in task.operators:
        base = _Unit(op.pre_pos, op.pre_neg, op.add,
                     op.delete.union(*(e.delete for e in op.effects
                                       if e.cond_pos <= op.pre_pos and e.cond_neg <= op.pre_neg)))
        units = [base]
        for e in op.effects:
            pos, neg = op.pre_pos | e.cond_pos, op.pre_neg | e.cond_neg
            if pos & neg:
                continue
            implied = [f for f in op.effects if f.cond_pos <= pos and f.cond_neg <= neg]
            units.append(_Unit(pos, neg, op.add.union(*(f.add for f in implied)),
                               op.delete.union(*(f.delete for f in implied))))
        out.append(tuple(units))
    return out


class _Prover:
    """The monotonicity proof and its refinement, over precomputed operator units."""

    incremental = True   # a refinement rechecks only what its new atom can change (``check``)

    def __init__(self, task: GroundTask):
        self.task = task
        self.units = _units(task)
        self.adders: list[list[int]] = [[] for _ in task.atoms]
        self.adds: list[frozenset[int]] = [frozenset().union(*(u.add for u in units)) for units in self.units]
        for j, adds in enumerate(self.adds):
            for a in adds:
                self.adders[a].append(j)
        self.exchanges = _exchanges(self.units)
        # at least as many atoms as any operator's units mention (``check``: a group larger has others)
        self.widest = max((sum(len(u.pre_pos) + len(u.pre_neg) + len(u.add) + len(u.delete) for u in units)
                           for units in self.units), default=0)
        self.broken: dict[frozenset[int], int | None] = {}   # a checked group's first breaking operator
        self._last: frozenset[int] | None = None              # the last group whose operators were listed
        self._last_ops: list[int] = []

    @cached_property
    def mentions(self) -> list[list[int]]:
        """The operators whose units mention each atom (made at the first refinement that uses it)."""
        out: list[list[int]] = [[] for _ in self.task.atoms]
        for j, units in enumerate(self.units):
            for a in frozenset().union(*(u.pre_pos | u.pre_neg | u.add | u.delete for u in units)):
                out[a].append(j)
        return out

    def operators_adding(self, group: AbstractSet[int]) -> list[int]:
        """The operators that add some atom of ``group``, in index order."""
        return sorted({j for a in group for j in self.adders[a]})

    def check(self, group: AbstractSet[int], covered: AbstractSet[int] = frozenset(),
              parent: frozenset[int] | None = None) -> tuple[int, ...] | None:
        """None when ``group`` is an invariant; else the atoms that may repair the first operator
        that breaks it (empty: it cannot be repaired), the likeliest first: atoms outside
        ``covered`` (the groups found so far), then those most often exchanged with the atom
        the operator adds.

        ``parent``: a checked group that ``group`` extends by one atom (a refinement). An
        operator's verdict depends only on the group's atoms it mentions and on whether the group
        has others, so the operators before the parent's first breaking one that
        do not mention the new atom are balanced still and not checked again: a refinement
        chain to a group of k atoms checks each operator about once, not k times."""
        if len(self.task.initial & group) > 1:
            return ()
        start = 0
        first = self.broken.get(parent) if parent is not None and self.incremental else None
        if first is not None and len(group) - len(parent) == 1 and len(parent) > self.widest:  # type: ignore[arg-type]
            (new,) = group - parent  # type: ignore[operator]
            ops = self._operators_after(group, parent, new)  # type: ignore[arg-type]
            start = bisect.bisect_left(ops, first)
            touched = sorted(j for j in self.mentions[new] if j < first and self.adds[j] & group)
            for j in touched:
                verdict = self._verdict(j, group, covered)
                if verdict is not None:
                    self.broken[frozenset(group)] = j
                    return verdict
        else:
            ops = self._last_ops = self.operators_adding(group)
            self._last = frozenset(group)
        for j in ops[start:]:
            verdict = self._verdict(j, group, covered)
            if verdict is not None:
                self.broken[frozenset(group)] = j
                return verdict
        self.broken[frozenset(group)] = None
        return None

    def _operators_after(self, group: AbstractSet[int], parent: frozenset[int], new: int) -> list[int]:
        """``operators_adding(group)``, from the parent's list when it was the last one made
        (a refinement checks its first child right after it: one merge, not a new set)."""
        if self._last is not parent:
            ops = self.operators_adding(group)
        else:
            ops = self._last_ops + [j for j in self.adders[new] if not self.adds[j] & parent]
            ops.sort()     # two sorted runs: a linear merge
        self._last_ops, self._last = ops, frozenset(group)
        return ops

    def _verdict(self, j: int, group: AbstractSet[int], covered: AbstractSet[int]) -> tuple[int, ...] | None:
        """None when operator ``j`` keeps ``group``; else its repairs (``check``)."""
        if self._heavy(self.units[j], group):
            return ()
        for u in self.units[j]:
            fix = _unbalanced(u, group)
            if fix is not None:
                added = u.add & group
                return tuple(sorted(fix, key=lambda c: (c in covered, -max(
                    self.exchanges.get(frozenset((c, a)), 0) for a in added))))
        return None

    @staticmethod
    def _heavy(units: tuple[_Unit, ...], group: AbstractSet[int]) -> bool:
        """Whether one application may add two atoms of ``group``."""
        adds = [(u, u.add & group) for u in units if u.add & group and len(u.pre_pos & group) <= 1]
        for k, (u, s) in enumerate(adds):
            if len(s) > 1:
                return True
            for v, t in adds[k + 1:]:
                if s != t and _compatible(u, v, group):
                    return True
        return False


def _compatible(u: _Unit, v: _Unit, group: AbstractSet[int]) -> bool:
    """Whether the conditions of two units may hold in one state that respects ``group``."""
    pos, neg = u.pre_pos | v.pre_pos, u.pre_neg | v.pre_neg
    return not (pos & neg) and len(pos & group) <= 1


def _unbalanced(u: _Unit, group: AbstractSet[int]) -> tuple[int, ...] | None:
    """None when ``u`` keeps at most one atom of ``group`` true; else the repairing atoms."""
    added = u.add & group
    if not added:
        return None
    known = u.pre_pos & group
    if len(known) > 1:
        return None                       # never applies in a state that respects the group
    for a in added:
        if known:
            kept = not (known - {a}) <= u.delete
        else:   # all of the group but ``u.pre_neg`` may be true: more of them than it deletes, surely kept
            kept = len(group) > len(u.pre_neg) + len(u.delete) + 1 or \
                not ({b for b in group if b not in u.pre_neg} - {a}) <= u.delete
        if kept:
            return tuple(sorted((u.pre_pos & u.delete) - group - u.add))
    return None


def is_mutex_group(task: GroundTask, group: Iterable[int]) -> bool:
    """Whether ``group`` is proven an invariant: at most one of its atoms is true in every state
    reachable from the initial state (the monotonicity proof of the module docstring)."""
    return _Prover(task).check(frozenset(group)) is None


def mutex_groups(task: GroundTask, deadline: Deadline | None = None) -> tuple[frozenset[int], ...]:
    """The mutex groups of ``task`` (each of at least two atoms, proven by monotonicity).

    Every group is an invariant of the reachable states (at most one atom true); together they
    cover every atom that some group can cover, in the order the seeds were tried. The search
    is bounded (``SEED_BUDGET`` candidates per seed or the number of atoms if larger,
    ``TOTAL_BUDGET`` in all) and checks
    ``deadline``.
    """
    deadline = deadline or Deadline.never()
    prover = _Prover(task)
    found: list[frozenset[int]] = []
    seen: set[frozenset[int]] = set()
    covered: set[int] = set()
    budget = [TOTAL_BUDGET]
    per_seed = max(SEED_BUDGET, len(task.atoms))
    seeds: list[frozenset[int]] = [frozenset(g) for g in task.groups if len(g) > 1]
    seeds += list(prover.exchanges)   # the ground form of Fast Downward's initial candidates
    seeds += _replacements(prover.units)
    for count, seed in enumerate(seeds):
        if not count & 31:
            deadline.check("invariant synthesis")
        if seed <= covered or budget[0] <= 0:
            continue
        for group in _refine(prover, seed, seen, covered, budget, deadline, per_seed):
            if len(group) > 1 and group not in found:
                found.append(group)
                covered |= group
    log.debug("invariant synthesis: %d mutex groups, %d candidates checked", len(found),
              TOTAL_BUDGET - budget[0])
    return tuple(_maximal(found))


def _exchanges(all_units: list[tuple[_Unit, ...]]) -> dict[frozenset[int], int]:
    """For each pair ``{a, b}`` that some unit exchanges (adds ``a``, not already true, and needs
    and deletes ``b``: what one operator moves from ``b`` to ``a``), how many units do, the
    pairs that more units exchange first, else in operator order."""
    count: dict[frozenset[int], int] = {}
    for units in all_units:
        for u in units:
            swapped = u.pre_pos & u.delete
            for a in sorted(u.add - u.pre_pos):
                for b in sorted(swapped - u.add):
                    pair = frozenset((a, b))
                    count[pair] = count.get(pair, 0) + 1
    order = {pair: k for k, pair in enumerate(count)}
    return {pair: count[pair] for pair in sorted(count, key=lambda pair: (-count[pair], order[pair]))}


def _replacements(all_units: list[tuple[_Unit, ...]]) -> list[frozenset[int]]:
    """For each unit that adds one atom and deletes others without needing them (the vault's
    ``moveTo``: at one cabinet, at no other place), the atom with what it deletes, in operator
    order: the candidates that exchanges miss where a precondition is negative or absent."""
    out: dict[frozenset[int], None] = {}
    for units in all_units:
        for u in units:
            if len(u.add) == 1 and len(u.delete) > 0:
                out.setdefault(u.add | u.delete, None)
    return list(out)


def _refine(prover: _Prover, seed: frozenset[int], seen: set[frozenset[int]], covered: AbstractSet[int],
            budget: list[int], deadline: Deadline, local: int = SEED_BUDGET) -> list[frozenset[int]]:
    """The first invariant reached from ``seed`` by refinement (or none) within ``local``
    candidates, depth first: each repair is a branch, in the order of ``_Prover.check``."""
    stack: list[tuple[frozenset[int], frozenset[int] | None]] = [(seed, None)]
    while stack and local > 0 and budget[0] > 0:
        group, parent = stack.pop()
        if group in seen:
            continue
        seen.add(group)
        local -= 1
        budget[0] -= 1
        if not budget[0] & 255:
            deadline.check("invariant synthesis")
        fix = prover.check(group, covered, parent)
        if fix is None:
            return [group]
        stack.extend((group | {a}, group) for a in reversed(fix))
    return []


def _maximal(groups: list[frozenset[int]]) -> list[frozenset[int]]:
    """The groups that are not a subset of another group (order kept)."""
    by_size = sorted(groups, key=len, reverse=True)
    kept: list[frozenset[int]] = []
    holding: dict[int, list[frozenset[int]]] = {}   # the kept groups with each atom: a superset holds them all
    for g in by_size:
        subsumed = any(g <= k for k in holding.get(min(g), ())) if g else bool(kept)
        if not subsumed:
            kept.append(g)
            for a in g:
                holding.setdefault(a, []).append(g)
    keep = set(kept)
    return [g for g in groups if g in keep]


def exactly_one(task: GroundTask, group: Iterable[int]) -> bool:
    """Whether the mutex group ``group`` always has exactly one true atom (no "none of those"
    value needed): one atom is true initially, and every unit that may delete the true atom
    adds an atom of the group."""
    g = frozenset(group)
    if len(task.initial & g) != 1:
        return False
    for units in _units(task):
        for u in units:
            known = u.pre_pos & g
            if len(known) > 1 or u.pre_pos & u.pre_neg:
                continue
            before = known if known else g - u.pre_neg
            if before & u.delete and not u.add & g:
                return False
    return True
