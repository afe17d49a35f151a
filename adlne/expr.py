"""Formula and integer-expression trees shared by the model, the GR(1) specification and every backend.

Nodes are frozen dataclasses. A variable reference is ``Var(name, primed)``: ``primed`` is
True for the value in the next state. Boolean variables are used directly as formulas and,
inside comparisons, as the integers 0 and 1. Evaluation takes two mappings, the current and
the next state, from variable names to ints (Booleans as 0/1).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Iterator, Mapping, Union


@dataclass(frozen=True)
class Const:
    """An integer constant."""

    value: int


@dataclass(frozen=True)
class BoolConst:
    """``TRUE`` or ``FALSE``."""

    value: bool


@dataclass(frozen=True)
class Var:
    """A (grounded) variable, in the current state or, when ``primed``, in the next."""

    name: str
    primed: bool = False


@dataclass(frozen=True)
class Arith:
    """``left OP right`` with OP in ``+ - *`` (``*`` has a constant side, checked on load)."""

    op: str
    left: "IntExpr"
    right: "IntExpr"


@dataclass(frozen=True)
class Cmp:
    """``left OP right`` with OP in ``= != < <= > >=``."""

    op: str
    left: "IntExpr"
    right: "IntExpr"


@dataclass(frozen=True)
class Not:
    """Negation."""

    arg: "Formula"


@dataclass(frozen=True)
class And:
    """Conjunction of any number of formulas (empty: TRUE)."""

    args: tuple["Formula", ...]


@dataclass(frozen=True)
class Or:
    """Disjunction of any number of formulas (empty: FALSE)."""

    args: tuple["Formula", ...]


@dataclass(frozen=True)
class Implies:
    """``left -> right``."""

    left: "Formula"
    right: "Formula"


@dataclass(frozen=True)
class Iff:
    """``left <-> right``."""

    left: "Formula"
    right: "Formula"


IntExpr = Union[Const, Var, Arith]
Formula = Union[BoolConst, Var, Cmp, Not, And, Or, Implies, Iff]
Node = Union[IntExpr, Formula]

TRUE = BoolConst(True)
FALSE = BoolConst(False)

CMP_OPS: dict[str, Callable[[int, int], bool]] = {
    "=": lambda a, b: a == b,
    "!=": lambda a, b: a != b,
    "<": lambda a, b: a < b,
    "<=": lambda a, b: a <= b,
    ">": lambda a, b: a > b,
    ">=": lambda a, b: a >= b,
}
ARITH_OPS: dict[str, Callable[[int, int], int]] = {
    "+": lambda a, b: a + b,
    "-": lambda a, b: a - b,
    "*": lambda a, b: a * b,
}


def conj(*args: Formula) -> Formula:
    """Flattening conjunction that drops TRUE and collapses on FALSE."""
    out: list[Formula] = []
    for a in args:
        if isinstance(a, And):
            out.extend(a.args)
        elif a == TRUE:
            continue
        elif a == FALSE:
            return FALSE
        else:
            out.append(a)
    if not out:
        return TRUE
    return out[0] if len(out) == 1 else And(tuple(out))


def disj(*args: Formula) -> Formula:
    """Flattening disjunction that drops FALSE and collapses on TRUE."""
    out: list[Formula] = []
    for a in args:
        if isinstance(a, Or):
            out.extend(a.args)
        elif a == FALSE:
            continue
        elif a == TRUE:
            return TRUE
        else:
            out.append(a)
    if not out:
        return FALSE
    return out[0] if len(out) == 1 else Or(tuple(out))


def children(node: Node) -> tuple[Node, ...]:
    """The direct sub-nodes of ``node``."""
    if isinstance(node, (Arith, Cmp, Implies, Iff)):
        return (node.left, node.right)
    if isinstance(node, Not):
        return (node.arg,)
    if isinstance(node, (And, Or)):
        return node.args
    return ()


def walk(node: Node) -> Iterator[Node]:
    """All nodes of the tree, pre-order."""
    stack = [node]
    while stack:
        n = stack.pop()
        yield n
        stack.extend(reversed(children(n)))


def var_refs(node: Node) -> frozenset[Var]:
    """Every ``Var`` occurring in ``node`` (with its prime flag)."""
    return frozenset(n for n in walk(node) if isinstance(n, Var))


def current_names(node: Node) -> frozenset[str]:
    """Names read in the current state."""
    return frozenset(v.name for v in var_refs(node) if not v.primed)


def next_names(node: Node) -> frozenset[str]:
    """Names read in the next state."""
    return frozenset(v.name for v in var_refs(node) if v.primed)


def has_prime(node: Node) -> bool:
    """True when some variable of ``node`` is primed."""
    return any(isinstance(n, Var) and n.primed for n in walk(node))


def map_vars(node: Node, fn: Callable[[Var], Node]) -> Node:
    """Rebuild ``node`` with every ``Var`` replaced by ``fn(var)``."""
    if isinstance(node, Var):
        return fn(node)
    if isinstance(node, (Const, BoolConst)):
        return node
    if isinstance(node, Arith):
        return Arith(node.op, map_vars(node.left, fn), map_vars(node.right, fn))  # type: ignore[arg-type]
    if isinstance(node, Cmp):
        return Cmp(node.op, map_vars(node.left, fn), map_vars(node.right, fn))  # type: ignore[arg-type]
    if isinstance(node, Not):
        return Not(map_vars(node.arg, fn))  # type: ignore[arg-type]
    if isinstance(node, And):
        return And(tuple(map_vars(a, fn) for a in node.args))  # type: ignore[misc]
    if isinstance(node, Or):
        return Or(tuple(map_vars(a, fn) for a in node.args))  # type: ignore[misc]
    if isinstance(node, Implies):
        return Implies(map_vars(node.left, fn), map_vars(node.right, fn))  # type: ignore[arg-type]
    if isinstance(node, Iff):
        return Iff(map_vars(node.left, fn), map_vars(node.right, fn))  # type: ignore[arg-type]
    raise TypeError(f"not an expression node: {node!r}")


def prime(node: Node) -> Node:
    """The same expression over the next state (every variable primed)."""
    return map_vars(node, lambda v: Var(v.name, True))


def unprime(node: Node) -> Node:
    """The same expression with every prime removed."""
    return map_vars(node, lambda v: Var(v.name, False))


def eval_int(node: IntExpr, cur: Mapping[str, int], nxt: Mapping[str, int] | None = None) -> int:
    """Value of an integer expression; a Boolean variable counts as 0/1."""
    if isinstance(node, Const):
        return node.value
    if isinstance(node, Var):
        env = nxt if node.primed else cur
        if env is None:
            raise KeyError(f"{node.name}' has no next-state value here")
        return int(env[node.name])
    if isinstance(node, Arith):
        return ARITH_OPS[node.op](eval_int(node.left, cur, nxt), eval_int(node.right, cur, nxt))
    if isinstance(node, BoolConst):
        return int(node.value)
    raise TypeError(f"not an integer expression: {node!r}")


def holds(node: Formula, cur: Mapping[str, int], nxt: Mapping[str, int] | None = None) -> bool:
    """Truth of a formula in the current state ``cur`` and next state ``nxt``."""
    if isinstance(node, BoolConst):
        return node.value
    if isinstance(node, Var):
        env = nxt if node.primed else cur
        if env is None:
            raise KeyError(f"{node.name}' has no next-state value here")
        return bool(env[node.name])
    if isinstance(node, Cmp):
        return CMP_OPS[node.op](eval_int(node.left, cur, nxt), eval_int(node.right, cur, nxt))
    if isinstance(node, Not):
        return not holds(node.arg, cur, nxt)
    if isinstance(node, And):
        return all(holds(a, cur, nxt) for a in node.args)
    if isinstance(node, Or):
        return any(holds(a, cur, nxt) for a in node.args)
    if isinstance(node, Implies):
        return (not holds(node.left, cur, nxt)) or holds(node.right, cur, nxt)
    if isinstance(node, Iff):
        return holds(node.left, cur, nxt) == holds(node.right, cur, nxt)
    raise TypeError(f"not a formula: {node!r}")


_PREC = {Iff: 1, Implies: 2, Or: 3, And: 4, Not: 6}


def to_text(node: Node, parent: int = 0) -> str:
    """Readable infix text in ADLnE/structured-Slugs syntax (``x'`` for primed names)."""
    if isinstance(node, Const):
        return str(node.value)
    if isinstance(node, BoolConst):
        return "TRUE" if node.value else "FALSE"
    if isinstance(node, Var):
        return node.name + ("'" if node.primed else "")
    if isinstance(node, Arith):
        prec = 8 if node.op == "*" else 7
        right = to_text(node.right, prec + 1 if node.op != "*" else prec)
        text = f"{to_text(node.left, prec)} {node.op} {right}"
        return f"({text})" if prec < parent else text
    if isinstance(node, Cmp):
        text = f"{to_text(node.left, 7)} {node.op} {to_text(node.right, 7)}"
        return f"({text})" if parent > 5 else text
    if isinstance(node, Not):
        return "!" + to_text(node.arg, 9)
    prec = _PREC[type(node)]
    if isinstance(node, (And, Or)):
        if not node.args:
            return "TRUE" if isinstance(node, And) else "FALSE"
        sep = " & " if isinstance(node, And) else " | "
        text = sep.join(to_text(a, prec + 1) for a in node.args)
    else:
        sym = " -> " if isinstance(node, Implies) else " <-> "
        text = to_text(node.left, prec + 1) + sym + to_text(node.right, prec)
    return f"({text})" if prec < parent or (parent and prec == parent and not isinstance(node, (And, Or))) else text
