"""The grounded FOND task: Boolean atoms, operators with a DNF precondition and several outcomes.

This is the input of the FOND engines (``planners.backends.gr1.fond``): a fully observable
non-deterministic planning task in the STRIPS style of the FOND literature (Cimatti, Pistore,
Roveri & Traverso 2003; Muise, McIlraith & Beck 2012). It is built from a ``Model`` whose
conditions and effects are literals (``adlne.fond.model``; a PDDL pair read by ``adlne.pddl``);
names are the ``Model``'s (``on_a_b`` for ``(on a b)``), so a policy over a task reads back
against the model of the same files.

An outcome is applied PDDL's way: its conditional effects are evaluated in the state before the
step, every delete happens before every add (an atom both added and deleted is added). An
operator is ``fair`` when its outcomes are fair (docs/fair.md: taken infinitely often in a
state, each possible outcome occurs infinitely often there); otherwise the environment picks
its outcome adversarially.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property


@dataclass(frozen=True)
class Literals:
    """A conjunction of atom literals: ``pos`` true and ``neg`` false (atom indices)."""

    pos: frozenset[int] = frozenset()
    neg: frozenset[int] = frozenset()

    def holds(self, state: frozenset[int] | set[int]) -> bool:
        """True in ``state`` (the set of true atoms)."""
        return self.pos <= state and not (self.neg & state)


TRUE_LITERALS = Literals()


@dataclass(frozen=True)
class CondEffect:
    """``(when CONDITION (and ADD (not DELETE)))``: the condition is read before the step."""

    condition: Literals
    add: frozenset[int] = frozenset()
    delete: frozenset[int] = frozenset()


@dataclass(frozen=True)
class Effect:
    """One outcome of an operator: unconditional adds and deletes and conditional effects."""

    add: frozenset[int] = frozenset()
    delete: frozenset[int] = frozenset()
    conditional: tuple[CondEffect, ...] = ()

    def apply(self, state: frozenset[int]) -> frozenset[int]:
        """The successor of ``state`` (delete before add; conditions read in ``state``)."""
        add, delete = set(self.add), set(self.delete)
        for ce in self.conditional:
            if ce.condition.holds(state):
                add |= ce.add
                delete |= ce.delete
        return frozenset((state - delete) | add)

    @property
    def atoms(self) -> frozenset[int]:
        """Every atom this outcome may change."""
        out = set(self.add | self.delete)
        for ce in self.conditional:
            out |= ce.add | ce.delete
        return frozenset(out)


@dataclass(frozen=True)
class Operator:
    """A ground action: applicable where one precondition clause holds; the outcomes it may have."""

    name: str
    precondition: tuple[Literals, ...]
    outcomes: tuple[Effect, ...]
    fair: bool = False
    cost: int = 1
    source_name: str = field(default="", compare=False)   # PDDL's ``(pick-up b)``

    def __post_init__(self) -> None:
        assert self.precondition, f"{self.name}: a precondition has at least one clause"
        assert self.outcomes, f"{self.name}: an operator has at least one outcome"

    def applicable(self, state: frozenset[int]) -> bool:
        """Some precondition clause holds in ``state``."""
        return any(c.holds(state) for c in self.precondition)

    @property
    def nondeterministic(self) -> bool:
        """More than one outcome."""
        return len(self.outcomes) > 1


@dataclass(frozen=True)
class FondTask:
    """A grounded FOND task over atoms ``0..len(atoms)-1`` with one initial state and a DNF goal."""

    name: str
    atoms: tuple[str, ...]
    operators: tuple[Operator, ...]
    init: frozenset[int]
    goal: tuple[Literals, ...]
    file: str = ""
    notes: tuple[str, ...] = field(default=(), compare=False)

    def __post_init__(self) -> None:
        n = len(self.atoms)
        assert all(0 <= a < n for a in self.init)
        assert all(0 <= a < n for c in self.goal for a in c.pos | c.neg)

    @cached_property
    def atom_index(self) -> dict[str, int]:
        """Atom indices by name."""
        return {a: i for i, a in enumerate(self.atoms)}

    @cached_property
    def operator_index(self) -> dict[str, int]:
        """Operator indices by name."""
        return {o.name: i for i, o in enumerate(self.operators)}

    def goal_holds(self, state: frozenset[int]) -> bool:
        """Some goal clause holds in ``state``."""
        return any(c.holds(state) for c in self.goal)

    @property
    def nondeterministic(self) -> bool:
        """Some operator has several outcomes."""
        return any(o.nondeterministic for o in self.operators)

    def state_names(self, state: frozenset[int]) -> list[str]:
        """The true atoms of ``state`` by name, in atom order."""
        return [self.atoms[i] for i in sorted(state)]
