"""A ``GroundTask`` as bit masks over Python integers, and a decision-tree successor generator.

A state is an ``int`` whose bit ``i`` is atom ``i``. An operator applies in ``s`` when
``s & pre_mask == pre_pos`` (``pre_mask`` holds the positive and the negative precondition
atoms) and leads to ``(s & keep) | add`` with ``keep = ~delete``. An operator with conditional
effects (``cond[op]``, ``(mask, value, add, delete)`` each) adds and deletes also what the
effects whose condition holds in ``s`` say, deletes first.

The successor generator follows the idea of Fast Downward's (Helmert 2006, "The Fast Downward
Planning System", JAIR 26, section 5.3.1), also used by pyperplan: operators are sorted into a
decision tree that tests one atom per inner node, so a query visits only the branches whose
tests the state passes instead of every operator. Here an inner node has three children,
for the operators that need the atom true, need it false, or do not mention it.
Operators come out in operator order, which the backend makes Fast Downward's successor order
(``fd_order``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Iterable, Sequence

from adlne.grounding.task import GroundTask


def mask(atoms: Iterable[int]) -> int:
    """The bit set of ``atoms``."""
    m = 0
    for a in atoms:
        m |= 1 << a
    return m


def bits(x: int) -> list[int]:
    """The indices of the set bits of ``x``, smallest first."""
    out = []
    while x:
        low = x & -x
        out.append(low.bit_length() - 1)
        x ^= low
    return out


@dataclass(frozen=True)
class BitTask:
    """A ``GroundTask`` with one precondition mask, value, keep mask and add mask per operator."""

    task: GroundTask
    n_atoms: int
    initial: int
    goal_pos: int
    goal_mask: int
    pre_mask: tuple[int, ...]
    pre_pos: tuple[int, ...]
    pre_neg: tuple[int, ...]
    add: tuple[int, ...]
    delete: tuple[int, ...]
    keep: tuple[int, ...]
    cost: tuple[int, ...]
    cond: tuple[tuple[tuple[int, int, int, int], ...] | None, ...] = ()

    @classmethod
    def of(cls, task: GroundTask, costs: Sequence[int] | None = None) -> "BitTask":
        """Compile ``task``; ``costs`` (one per operator) override the operators' own costs."""
        ops = task.operators
        pre_pos = tuple(mask(o.pre_pos) for o in ops)
        pre_neg = tuple(mask(o.pre_neg) for o in ops)
        delete = tuple(mask(o.delete) for o in ops)
        cost = tuple(costs) if costs is not None else tuple(o.cost for o in ops)
        assert len(cost) == len(ops)
        gpos = mask(task.goal_pos)
        return cls(
            task=task,
            n_atoms=len(task.atoms),
            initial=mask(task.initial),
            goal_pos=gpos,
            goal_mask=gpos | mask(task.goal_neg),
            pre_mask=tuple(p | n for p, n in zip(pre_pos, pre_neg)),
            pre_pos=pre_pos,
            pre_neg=pre_neg,
            add=tuple(mask(o.add) for o in ops),
            delete=delete,
            keep=tuple(~d for d in delete),
            cost=cost,
            cond=tuple(tuple((mask(e.cond_pos) | mask(e.cond_neg), mask(e.cond_pos), mask(e.add), mask(e.delete))
                             for e in o.effects) or None for o in ops),
        )

    @property
    def has_conditional_effects(self) -> bool:
        """True when some operator has conditional effects."""
        return any(c is not None for c in self.cond)

    def is_goal(self, s: int) -> bool:
        """True when ``s`` satisfies the goal."""
        return s & self.goal_mask == self.goal_pos

    def applicable(self, s: int, op: int) -> bool:
        """True when operator ``op`` applies in ``s``."""
        return s & self.pre_mask[op] == self.pre_pos[op]

    def apply(self, s: int, op: int) -> int:
        """The state that operator ``op`` leads to from ``s``."""
        effects = self.cond[op] if self.cond else None
        if effects is None:
            return (s & self.keep[op]) | self.add[op]
        return apply_conditional(s, self.keep[op], self.add[op], effects)

    def atoms_of(self, s: int) -> frozenset[int]:
        """The true atoms of ``s``."""
        return frozenset(bits(s))

    def state_of(self, atoms: Iterable[int]) -> int:
        """The state whose true atoms are ``atoms``."""
        return mask(atoms)


def apply_conditional(s: int, keep: int, add: int, effects: tuple[tuple[int, int, int, int], ...]) -> int:
    """``(s & keep) | add`` with the conditional effects whose condition holds in ``s``."""
    for m, v, a, d in effects:
        if s & m == v:
            add |= a
            keep &= ~d
    return (s & keep) | add


# A tree node is a list [immediate, bit, if_true, if_false, always]: ``immediate`` are the
# operators whose preconditions were all tested on the way here; ``bit`` is 0 at a leaf.
_Node = list


class SuccessorGenerator:
    """Applicable operators of a state, found through a decision tree over the atoms.

    Atoms are tested in one global order, most often used in preconditions first (Fast
    Downward orders by variable); each operator's conditions are sorted in that order, so the
    tree is built in one pass over the conditions.
    """

    def __init__(self, bt: BitTask):
        counts: dict[int, int] = {}
        for m in bt.pre_mask:
            for a in bits(m):
                counts[a] = counts.get(a, 0) + 1
        rank = {a: r for r, a in enumerate(sorted(counts, key=lambda a: (-counts[a], a)))}
        items = []
        for i, (m, v) in enumerate(zip(bt.pre_mask, bt.pre_pos)):
            conds = sorted(((rank[a], a, (v >> a) & 1) for a in bits(m)))
            items.append((i, tuple((a, val) for _, a, val in conds), 0))
        self.root = self._build(items, rank)

    @staticmethod
    def _build(items: list[tuple[int, tuple[tuple[int, int], ...], int]], rank: dict[int, int]) -> _Node:
        root: _Node = [(), 0, None, None, None]
        stack = [(root, items)]
        while stack:
            node, node_items = stack.pop()
            node[0] = tuple(i for i, conds, k in node_items if k == len(conds))
            rest = [it for it in node_items if it[2] < len(it[1])]
            if not rest:
                continue
            atom = min((it[1][it[2]][0] for it in rest), key=rank.__getitem__)
            on, off, other = [], [], []
            for i, conds, k in rest:
                a, val = conds[k]
                if a != atom:
                    other.append((i, conds, k))
                else:
                    (on if val else off).append((i, conds, k + 1))
            node[1] = 1 << atom
            for slot, part in ((2, on), (3, off), (4, other)):
                if part:
                    child: _Node = [(), 0, None, None, None]
                    node[slot] = child
                    stack.append((child, part))
        return root

    def __call__(self, s: int) -> list[int]:
        """The operators applicable in ``s``, in operator order."""
        found: list[int] = []
        stack = [self.root]
        pop, push = stack.pop, stack.append
        while stack:
            node = pop()
            while node is not None:
                imm, bit, on, off, node = node
                if imm:
                    found.extend(imm)
                if not bit:
                    break
                child = on if s & bit else off
                if child is not None:
                    push(child)
        found.sort()
        return found


class NaiveSuccessorGenerator:
    """Applicable operators found by testing every operator (the baseline)."""

    def __init__(self, bt: BitTask):
        self.tests = tuple(zip(bt.pre_mask, bt.pre_pos))

    def __call__(self, s: int) -> list[int]:
        """The operators applicable in ``s``, in operator order."""
        return [i for i, (m, v) in enumerate(self.tests) if s & m == v]
