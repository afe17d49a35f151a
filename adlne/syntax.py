"""The ADLnE abstract syntax tree: untyped, unresolved, every node with its source position.

``adlne.parse`` builds it from the text; ``adlne.load`` (with ``adlne.resolve`` and
``adlne.bindings``) resolves names, folds constants and expands quantifiers. Frozen dataclasses
and tuples only.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Union

from .model import Pos

@dataclass(frozen=True)
class Num:
    """An integer literal."""

    value: int
    pos: Pos


@dataclass(frozen=True)
class Bool:
    """``TRUE`` or ``FALSE``."""

    value: bool
    pos: Pos


@dataclass(frozen=True)
class Ref:
    """A name with optional indices ``x[1][J]`` and prime ``x'``."""

    name: str
    indices: tuple["Expr", ...]
    primed: bool
    pos: Pos
    prime_pos: Pos | None = None


@dataclass(frozen=True)
class Bin:
    """A binary operator: arithmetic ``+ - *``, comparison ``= != < <= > >=`` or ``& | -> <->``."""

    op: str
    left: "Expr"
    right: "Expr"
    pos: Pos
    op_pos: Pos


@dataclass(frozen=True)
class Neg:
    """Unary minus."""

    arg: "Expr"
    pos: Pos


@dataclass(frozen=True)
class NotE:
    """Negation ``!`` / ``¬``."""

    arg: "Expr"
    pos: Pos


@dataclass(frozen=True)
class Group:
    """Parentheses; a comma inside them is a conjunction, as the thesis writes it."""

    items: tuple["Expr", ...]
    pos: Pos


@dataclass(frozen=True)
class RangeE:
    """``LO..HI``."""

    lo: "Expr"
    hi: "Expr"
    pos: Pos


@dataclass(frozen=True)
class SetE:
    """``{1, 2, 3}``."""

    items: tuple["Expr", ...]
    pos: Pos


@dataclass(frozen=True)
class DSet:
    """A parameter domain: a range or set, minus the values or sets after ``\\``."""

    base: Union[RangeE, SetE]
    minus: tuple[Union["Expr", SetE], ...]
    pos: Pos


@dataclass(frozen=True)
class Binding:
    """``X in DOMAIN``."""

    name: str
    domain: DSet
    pos: Pos


@dataclass(frozen=True)
class Quant:
    """``forall``/``exists`` over bindings and conditions, with a body."""

    kind: str  # "forall" or "exists"
    items: tuple[Union[Binding, "Expr"], ...]
    body: "Expr"
    pos: Pos


Expr = Union[Num, Bool, Ref, Bin, Neg, NotE, Group, Quant]


@dataclass(frozen=True)
class ClauseE:
    """``{a, b, c}``: a conjunctive clause."""

    items: tuple[Expr, ...]
    pos: Pos


@dataclass(frozen=True)
class ClauseList:
    """A DNF: clauses, or the constant ``TRUE`` / ``FALSE`` (``constant`` is then set)."""

    clauses: tuple[ClauseE, ...]
    pos: Pos
    constant: bool | None = None


@dataclass(frozen=True)
class SuchThat:
    """``s.t.`` bindings and conditions, in written order."""

    items: tuple[Union[Binding, Expr], ...]
    pos: Pos


@dataclass(frozen=True)
class DomainDecl:
    """``domain NAME``."""

    name: str
    pos: Pos


@dataclass(frozen=True)
class ConstDecl:
    """``const NAME = EXPR``."""

    name: str
    value: Expr
    pos: Pos
    name_pos: Pos


@dataclass(frozen=True)
class VarDecl:
    """``var``/``input NAME[dims]: bool | LO..HI``."""

    kind: str  # "var" or "input"
    name: str
    dims: tuple[RangeE, ...]
    type: RangeE | None  # None: bool
    pos: Pos
    name_pos: Pos


@dataclass(frozen=True)
class AgentDecl:
    """``agent NAME = (XVAR, YVAR)``: a display hint."""

    name: str
    indices: tuple[Expr, ...]
    x: Ref
    y: Ref
    st: SuchThat | None
    pos: Pos


@dataclass(frozen=True)
class InitStmt:
    """``Init(...)``."""

    clauses: ClauseList
    pos: Pos


@dataclass(frozen=True)
class CondStmt:
    """``Goal``, ``Fairness``, ``Guarantee`` or ``Assume``."""

    kind: str
    clauses: ClauseList
    st: SuchThat | None
    pos: Pos


@dataclass(frozen=True)
class PenaltyStmt:
    """``Penalty(WEIGHT, {...})``."""

    weight: Expr
    clauses: ClauseList
    st: SuchThat | None
    pos: Pos


@dataclass(frozen=True)
class Section:
    """``PRECOND:``, ``EFFECT:`` or ``COST:`` inside an action."""

    kind: str  # "precond", "effect", "cost"
    value: Union[ClauseList, Expr]
    pos: Pos
    fair: bool = False  # ``EFFECT: fair ...`` (docs/fair.md)


@dataclass(frozen=True)
class ActionStmt:
    """``Action(NAME[PARAMS], TAG, sections) s.t. ...``."""

    name: str
    indices: tuple[Expr, ...]
    tag: str | None
    tag_pos: Pos | None
    sections: tuple[Section, ...]
    st: SuchThat | None
    pos: Pos
    name_pos: Pos


Stmt = Union[DomainDecl, ConstDecl, VarDecl, AgentDecl, InitStmt, CondStmt, PenaltyStmt, ActionStmt]


@dataclass(frozen=True)
class Document:
    """A parsed file."""

    statements: tuple[Stmt, ...]
    file: str
    lines: tuple[str, ...]

    def line(self, pos: Pos) -> str:
        """The source line of ``pos`` (empty when outside the file)."""
        return self.lines[pos.line - 1].rstrip() if 0 < pos.line <= len(self.lines) else ""
