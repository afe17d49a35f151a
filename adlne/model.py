"""The typed, immutable model (IR) of a loaded ADLnE problem; no backend mutates it.

Everything here is grounded: constants, arrays, quantifiers and ``s.t.`` parameters have been
expanded by the loader. Effect and safety formulas carry explicit primes (the left-side rule
of spec section 5 has been applied), so ``Outcome.formula`` and ``Constraint.formula`` are
read literally over the current and the next state.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from enum import Enum
from functools import cached_property
from types import MappingProxyType
from typing import Any, Iterator, Mapping

from .expr import TRUE, Const, Formula, IntExpr, conj, disj
from .pos import NOWHERE, Pos  # noqa: F401 - model's names since before adlne.pos


def _invalid(message: str) -> Exception:
    """``adlne.errors.InvalidModelError`` (imported here: ``adlne.errors`` imports ``Pos``)."""
    from .errors import InvalidModelError

    return InvalidModelError(message)




class VarKind(str, Enum):
    """``var`` (inertial state variable) or ``input`` (free environment input)."""

    STATE = "var"
    INPUT = "input"


@dataclass(frozen=True)
class Variable:
    """A grounded variable with its integer domain ``lo..hi`` (Booleans are ``0..1``)."""

    name: str
    lo: int
    hi: int
    is_bool: bool = False
    kind: VarKind = VarKind.STATE
    pos: Pos = field(default=NOWHERE, compare=False, repr=False)
    # the atom as its source language names it, e.g. PDDL's ``(on b a)`` (Fast Downward's order)
    source_name: str = field(default="", compare=False, repr=False)

    def __post_init__(self) -> None:
        if self.lo > self.hi:  # the loader reports this with its place; here for other builders
            raise _invalid(f"empty domain {self.lo}..{self.hi} for {self.name}")

    @property
    def domain(self) -> range:
        """All values of the variable, smallest first."""
        return range(self.lo, self.hi + 1)

    @property
    def size(self) -> int:
        """Number of values."""
        return self.hi - self.lo + 1

    def type_text(self) -> str:
        """``bool`` or ``LO..HI``."""
        return "bool" if self.is_bool else f"{self.lo}..{self.hi}"


@dataclass(frozen=True)
class Clause:
    """One conjunctive clause of a DNF precondition (a formula over the current state)."""

    formula: Formula
    pos: Pos = field(default=NOWHERE, compare=False, repr=False)


@dataclass(frozen=True)
class Outcome:
    """One possible effect of an action: a formula over current and next state, and what it writes."""

    formula: Formula
    writes: frozenset[str]
    pos: Pos = field(default=NOWHERE, compare=False, repr=False)


def is_sys_tag(tag: str) -> bool:
    """``SYS`` or ``SYS_k``."""
    return tag == "SYS" or tag.startswith("SYS_")


def is_env_tag(tag: str) -> bool:
    """``ENV`` or ``ENV_k``."""
    return tag == "ENV" or tag.startswith("ENV_")


@dataclass(frozen=True)
class Action:
    """A grounded action: DNF precondition clauses and outcome clauses chosen by the environment."""

    name: str
    tag: str
    number: int
    precondition: tuple[Clause, ...]
    outcomes: tuple[Outcome, ...]
    cost: IntExpr = Const(1)
    domain_guard: Formula = TRUE
    schema: str = ""
    params: tuple[tuple[str, int], ...] = ()
    pos: Pos = field(default=NOWHERE, compare=False, repr=False)
    # the action as its source language names it, e.g. PDDL's ``(pick-up b)``: plan files print it
    source_name: str = field(default="", compare=False)
    # ``EFFECT: fair ...``: each outcome recurs when the action is taken forever in a state (docs/fair.md)
    fair: bool = False

    def __post_init__(self) -> None:
        if not self.precondition:
            raise _invalid(f"{self.name}: a precondition has at least one clause")
        if not self.outcomes:
            raise _invalid(f"{self.name}: an action has at least one outcome")
        if self.number < 1:
            raise _invalid(f"{self.name}: actions are numbered from 1, not {self.number}")

    @property
    def is_sys(self) -> bool:
        """True for actions of a ``SYS`` tag."""
        return is_sys_tag(self.tag)

    @cached_property
    def writes(self) -> frozenset[str]:
        """Every variable some outcome writes."""
        return frozenset().union(*(o.writes for o in self.outcomes))

    @cached_property
    def pre(self) -> Formula:
        """``PRE(a)``: the disjunction of the precondition clauses."""
        return disj(*(c.formula for c in self.precondition))

    @cached_property
    def pre_star(self) -> Formula:
        """``PRE*(a)``: ``PRE(a)`` strengthened so that every outcome stays in the domains."""
        return conj(self.pre, self.domain_guard)


@dataclass(frozen=True)
class Condition:
    """A ``Goal`` or ``Fairness`` formula over the current state."""

    formula: Formula
    pos: Pos = field(default=NOWHERE, compare=False, repr=False)


@dataclass(frozen=True)
class Constraint:
    """A safety formula over current and next state: ``Guarantee``, ``Assume`` or a law-3 tag."""

    formula: Formula
    origin: str = "Guarantee"
    pos: Pos = field(default=NOWHERE, compare=False, repr=False)


@dataclass(frozen=True)
class Penalty:
    """A soft cost ``weight`` added to every step that enters a state satisfying ``formula``."""

    weight: int
    formula: Formula
    pos: Pos = field(default=NOWHERE, compare=False, repr=False)


@dataclass(frozen=True)
class Agent:
    """A display hint: the variables that hold the grid position of one agent."""

    name: str
    x: str
    y: str
    pos: Pos = field(default=NOWHERE, compare=False, repr=False)


@dataclass(frozen=True)
class Model:
    """A whole grounded ADLnE problem."""

    domain: str
    variables: tuple[Variable, ...]
    actions: tuple[Action, ...]
    init: Formula = TRUE
    goals: tuple[Condition, ...] = ()
    fairness: tuple[Condition, ...] = ()
    guarantees: tuple[Constraint, ...] = ()
    assumptions: tuple[Constraint, ...] = ()
    penalties: tuple[Penalty, ...] = ()
    agents: tuple[Agent, ...] = ()
    constants: tuple[tuple[str, int], ...] = ()
    file: str = "<memory>"
    init_pos: Pos = field(default=NOWHERE, compare=False, repr=False)
    unsatisfiable_goals: tuple[Pos, ...] = field(default=(), compare=False)  # Goals no state meets
    warnings: tuple[Any, ...] = field(default=(), compare=False, repr=False)  # the loader's Diagnostics

    def __post_init__(self) -> None:
        for what, names in (("variable", [v.name for v in self.variables]),
                            ("action", [a.name for a in self.actions])):
            if len(names) != len(set(names)):
                twice = next(n for n in names if names.count(n) > 1)
                raise _invalid(f"{what} {twice} is declared twice; names are unique")

    def __getstate__(self) -> dict[str, Any]:
        """The fields only: the cached look-ups are rebuilt after unpickling (a worker's copy)."""
        return {k: v for k, v in self.__dict__.items()
                if not isinstance(getattr(type(self), k, None), cached_property)}

    # --- look-ups -------------------------------------------------------------------------
    @cached_property
    def var(self) -> Mapping[str, Variable]:
        """Variables by name (read-only: the IR is frozen)."""
        return MappingProxyType({v.name: v for v in self.variables})

    @cached_property
    def action(self) -> Mapping[str, Action]:
        """Actions by grounded name (read-only)."""
        return MappingProxyType({a.name: a for a in self.actions})

    @cached_property
    def tags(self) -> tuple[str, ...]:
        """Action tags in order of first appearance."""
        seen: dict[str, None] = {}
        for a in self.actions:
            seen.setdefault(a.tag, None)
        return tuple(seen)

    @property
    def sys_tags(self) -> tuple[str, ...]:
        """The ``SYS`` tags that have actions (each owns an action variable)."""
        return tuple(t for t in self.tags if is_sys_tag(t))

    @property
    def env_tags(self) -> tuple[str, ...]:
        """The ``ENV`` tags (no action variable; choice and outcome happen in one step)."""
        return tuple(t for t in self.tags if is_env_tag(t))

    def actions_of(self, tag: str) -> tuple[Action, ...]:
        """The actions of one tag, by number."""
        return tuple(sorted((a for a in self.actions if a.tag == tag), key=lambda a: a.number))

    @cached_property
    def tag_writes(self) -> dict[str, frozenset[str]]:
        """For each tag, every variable that some of its actions writes."""
        out: dict[str, frozenset[str]] = {}
        for a in self.actions:
            out[a.tag] = out.get(a.tag, frozenset()) | a.writes
        return out

    @cached_property
    def writer(self) -> dict[str, str]:
        """For each written variable, the one tag that writes it."""
        return {v: t for t, ws in self.tag_writes.items() for v in ws}

    def frame(self, tag: str, outcome: Outcome | None) -> frozenset[str]:
        """``FRAME(TAG, c)``: state variables of ``tag`` that outcome ``c`` leaves unchanged."""
        written = outcome.writes if outcome is not None else frozenset()
        return frozenset(
            v for v in self.tag_writes.get(tag, frozenset())
            if v not in written and self.var[v].kind is VarKind.STATE
        )

    @cached_property
    def inertial(self) -> tuple[str, ...]:
        """``var``s that no action tag writes: they keep their value for ever."""
        return tuple(v.name for v in self.variables
                     if v.kind is VarKind.STATE and v.name not in self.writer)

    @property
    def inputs(self) -> tuple[Variable, ...]:
        """The ``input`` variables."""
        return tuple(v for v in self.variables if v.kind is VarKind.INPUT)

    @property
    def has_environment(self) -> bool:
        """True when something other than the system can change the world."""
        return bool(self.env_tags or self.inputs or self.assumptions or self.fairness
                    or any(len(a.outcomes) > 1 for a in self.actions))

    @property
    def fair_actions(self) -> tuple[Action, ...]:
        """The actions whose outcomes are fair (``EFFECT: fair ...``, docs/fair.md)."""
        return tuple(a for a in self.actions if a.fair)

    def iter_actions(self) -> Iterator[Action]:
        """Actions tag by tag, by number."""
        for t in self.tags:
            yield from self.actions_of(t)

    def with_init(self, init: Formula) -> "Model":
        """The same model from another initial condition (used to replan)."""
        return replace(self, init=init)
