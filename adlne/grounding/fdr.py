"""The finite-domain view of a grounded task: one variable per chosen mutex group.

As Fast Downward's translator does it (Helmert 2009, AIJ 173, section 6, "finite-domain
variables"): the mutex groups of ``invariants.mutex_groups`` are chosen greedily, the group that
covers most atoms not yet covered first; each chosen group (without the atoms an earlier group
took) becomes one variable whose values are its atoms, plus a last value "none of those" unless
the group is proven to have exactly one true atom; every atom no group covers is a binary
variable (the atom, then "none", which is "false"). Each atom is one value of one variable.

Operators translate as the atoms say: a positive precondition is ``var = value``; a negative
one is ``var != value`` (on a binary variable: ``var = none``); an add is ``var := value``; a
delete of an atom whose variable gets no value is ``var := none``, conditional on
``var = value`` unless the precondition already says so or the variable has no other atom. Where several effects fire on one
variable in one step, a value other than "none" wins (PDDL's delete-then-add); the mutex groups
make that value unique. Operators whose precondition needs two values of one variable never
apply and are dropped.

The variables' values are atom indices of the ``GroundTask``, so states translate both ways
(``values_of``, ``atoms_of``), and ``FDTask.apply`` agrees with ``adlne.grounding.apply``
on every reachable state (a test walks random plans on both).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import AbstractSet, Sequence

from ..limits import Deadline
from .invariants import exactly_one, mutex_groups
from .task import GroundTask

Fact = tuple[int, int]   # (variable, value)


@dataclass(frozen=True)
class FDVariable:
    """A finite-domain variable: value ``k < len(atoms)`` is atom ``atoms[k]`` of the ground task;
    with ``none`` one more value, ``len(atoms)``, says that none of them is true."""

    name: str
    atoms: tuple[int, ...]
    none: bool

    @property
    def size(self) -> int:
        """The number of values."""
        return len(self.atoms) + self.none

    @property
    def none_value(self) -> int | None:
        """The value "none of those", or None when the group always has a true atom."""
        return len(self.atoms) if self.none else None


@dataclass(frozen=True)
class FDEffect:
    """``var := value`` where ``cond`` holds and ``cond_not`` does not (in the state before)."""

    var: int
    value: int
    cond: tuple[Fact, ...] = ()
    cond_not: tuple[Fact, ...] = ()


@dataclass(frozen=True)
class FDOperator:
    """An operator over finite-domain variables; ``pre`` facts hold, ``pre_not`` facts do not."""

    name: str
    action: str
    pre: tuple[Fact, ...]
    pre_not: tuple[Fact, ...]
    effects: tuple[FDEffect, ...]
    cost: int = 1


@dataclass(frozen=True)
class FDTask:
    """A grounded task over finite-domain variables (see the module docstring)."""

    variables: tuple[FDVariable, ...]
    operators: tuple[FDOperator, ...]
    initial: tuple[int, ...]
    goal: tuple[Fact, ...]
    goal_not: tuple[Fact, ...] = ()
    fact_of: tuple[Fact, ...] = ()          # atom index -> (variable, value)
    name: str = ""
    task: GroundTask | None = field(default=None, compare=False, repr=False)

    def values_of(self, atoms: AbstractSet[int]) -> tuple[int, ...]:
        """The variables' values in the state whose true atoms are ``atoms``."""
        values = [v.none_value if v.none else -1 for v in self.variables]
        for a in atoms:
            var, value = self.fact_of[a]
            values[var] = value
        assert -1 not in values, "an exactly-one group has no true atom"
        return tuple(values)   # type: ignore[arg-type]

    def atoms_of(self, values: Sequence[int]) -> frozenset[int]:
        """The true atoms of a state given by its values."""
        return frozenset(v.atoms[x] for v, x in zip(self.variables, values) if x < len(v.atoms))

    @staticmethod
    def holds(values: Sequence[int], pos: Sequence[Fact], neg: Sequence[Fact] = ()) -> bool:
        """Whether every fact of ``pos`` and no fact of ``neg`` holds in ``values``."""
        return all(values[v] == x for v, x in pos) and not any(values[v] == x for v, x in neg)

    def applicable(self, op: FDOperator, values: Sequence[int]) -> bool:
        """Whether ``op``'s precondition holds in ``values``."""
        return self.holds(values, op.pre, op.pre_not)

    def apply(self, op: FDOperator, values: Sequence[int]) -> tuple[int, ...]:
        """The values after ``op``: conditions read before, a value other than "none" wins."""
        out = list(values)
        won: set[int] = set()
        for e in op.effects:
            if not self.holds(values, e.cond, e.cond_not):
                continue
            none = self.variables[e.var].none_value
            if e.value != none:
                out[e.var] = e.value
                won.add(e.var)
            elif e.var not in won:
                out[e.var] = e.value
        return tuple(out)

    def is_goal(self, values: Sequence[int]) -> bool:
        """Whether the goal holds in ``values``."""
        return self.holds(values, self.goal, self.goal_not)


def choose_groups(task: GroundTask, groups: Sequence[frozenset[int]]) -> list[tuple[int, ...]]:
    """Fast Downward's ``choose_groups``: greedily the group covering most uncovered atoms (the
    first of equals), without the atoms already covered, while one covers two or more; then
    each atom left over alone. Atoms keep index order inside a group.

    One change: exactly-one groups go before the others (by size among themselves), as their
    variables need no "none" value and a ground-level synthesis also proves invariants that
    cut across them (peg solitaire's "at most one of these holes is occupied" would otherwise
    take half of every hole's "occupied or free" variable).
    """
    uncovered = set(range(len(task.atoms)))
    # [atoms not yet covered, whole group still exactly one]
    pending = [[set(g), exactly_one(task, g)] for g in groups]
    chosen: list[tuple[int, ...]] = []
    while pending:
        best = max(range(len(pending)), key=lambda k: (pending[k][1], len(pending[k][0]), -k))
        group = pending.pop(best)[0]
        if len(group) < 2:
            break
        chosen.append(tuple(sorted(group)))
        uncovered -= group
        for item in pending:
            if item[0] & group:
                item[0] -= group
                item[1] = False
    chosen += [(a,) for a in sorted(uncovered)]
    return chosen


def finite_domain(task: GroundTask, groups: Sequence[frozenset[int]] | None = None,
                  deadline: Deadline | None = None) -> FDTask:
    """The finite-domain view of ``task`` over ``groups`` (default: ``mutex_groups(task)``).

    ``groups`` must be mutex groups of ``task`` (``invariants.is_mutex_group``): the view is
    exact on the reachable states only because they are.
    """
    deadline = deadline or Deadline.never()
    if groups is None:
        groups = mutex_groups(task, deadline)
    variables: list[FDVariable] = []
    fact_of: list[Fact] = [(-1, -1)] * len(task.atoms)
    for k, group in enumerate(choose_groups(task, groups)):
        none = len(group) == 1 or not exactly_one(task, group)
        name = task.atoms[group[0]] if len(group) == 1 else f"var{k}"
        variables.append(FDVariable(name, group, none))
        for value, a in enumerate(group):
            fact_of[a] = (k, value)
    deadline.check("finite-domain variables")
    tr = _Translator(tuple(variables), tuple(fact_of))
    operators = []
    for count, op in enumerate(task.operators):
        if not count & 1023:
            deadline.check("finite-domain operators")
        fd = tr.operator(op)
        if fd is not None:
            operators.append(fd)
    initial = FDTask(tuple(variables), (), (), (), fact_of=tuple(fact_of)).values_of(task.initial)
    goal = tr.facts(task.goal_pos, task.goal_neg)
    if goal is None:               # two values of one variable: a goal no state meets, kept as such
        goal = (tuple(sorted(fact_of[a] for a in task.goal_pos)),
                tuple(sorted(fact_of[a] for a in task.goal_neg)))
    return FDTask(tuple(variables), tuple(operators), initial, goal[0], goal[1], tuple(fact_of),
                  task.name, task)


@dataclass(frozen=True)
class _Translator:
    variables: tuple[FDVariable, ...]
    fact_of: tuple[Fact, ...]

    def facts(self, pos: AbstractSet[int], neg: AbstractSet[int]) -> tuple[tuple[Fact, ...], tuple[Fact, ...]] | None:
        """``pos`` as facts and ``neg`` as facts that must not hold; None when contradictory."""
        eq: dict[int, int] = {}
        for a in pos:
            var, value = self.fact_of[a]
            if eq.setdefault(var, value) != value:
                return None
        ne: set[Fact] = set()
        for a in neg:
            var, value = self.fact_of[a]
            if var in eq:
                if eq[var] == value:
                    return None
                continue               # implied by the value the variable must have
            v = self.variables[var]
            if v.size == 2:
                eq[var] = 1 - value
            else:
                ne.add((var, value))
        ne = {f for f in ne if f[0] not in eq}
        return tuple(sorted(eq.items())), tuple(sorted(ne))

    def operator(self, op) -> FDOperator | None:
        """The finite-domain operator of ``op``; None when it never applies."""
        pre = self.facts(op.pre_pos, op.pre_neg)
        if pre is None:
            return None
        pre_eq = dict(pre[0])
        effects = self._effects(pre_eq, (), (), op.add, op.delete)
        for e in op.effects:
            cond = self.facts(e.cond_pos, e.cond_neg)
            if cond is None:
                continue
            c_eq = dict(cond[0])
            if any(pre_eq.get(v, x) != x for v, x in c_eq.items()) or \
                    any(pre_eq.get(v) == x for v, x in cond[1]):
                continue               # the condition contradicts the precondition
            c_pos = tuple(f for f in cond[0] if f[0] not in pre_eq)
            c_neg = tuple(f for f in cond[1] if f not in pre[1])
            effects += self._effects({**pre_eq, **c_eq}, c_pos, c_neg, e.add, e.delete)
        return FDOperator(op.name, op.action, pre[0], pre[1], tuple(effects), op.cost)

    def _effects(self, known: dict[int, int], cond: tuple[Fact, ...], cond_not: tuple[Fact, ...],
                 add: AbstractSet[int], delete: AbstractSet[int]) -> list[FDEffect]:
        out = []
        assigned = set()
        for a in sorted(add):
            var, value = self.fact_of[a]
            assigned.add(var)
            if known.get(var) != value:
                out.append(FDEffect(var, value, cond, cond_not))
        for a in sorted(delete):
            var, value = self.fact_of[a]
            if var in assigned or var in known and known[var] != value:
                continue
            none = self.variables[var].none_value
            if none is None:
                continue               # exactly one: an add of this step takes its place
            if known.get(var) == value or len(self.variables[var].atoms) == 1:
                # (a variable of one atom is "none" after the delete whatever it was before)
                out.append(FDEffect(var, none, cond, cond_not))
            else:
                out.append(FDEffect(var, none, tuple(sorted(set(cond) | {(var, value)})), cond_not))
        return out
