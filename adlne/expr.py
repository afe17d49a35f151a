"""Formula and integer-expression trees shared by the model, the GR(1) specification and every backend.

Nodes are frozen dataclasses. A variable reference is ``Var(name, primed)``: ``primed`` is
True for the value in the next state. Boolean variables are used directly as formulas and,
inside comparisons, as the integers 0 and 1. Evaluation takes two mappings, the current and
the next state, from variable names to ints (Booleans as 0/1).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Iterator, Mapping, TypeVar, Union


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


T = TypeVar("T")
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
        kind = type(a)     # exact types: a test per argument (a quantifier's conjunction has 250,000)
        if kind is And:
            out.extend(a.args)  # type: ignore[union-attr]
        elif kind is BoolConst:
            if not a.value:  # type: ignore[union-attr]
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
        kind = type(a)
        if kind is Or:
            out.extend(a.args)  # type: ignore[union-attr]
        elif kind is BoolConst:
            if a.value:  # type: ignore[union-attr]
                return TRUE
        else:
            out.append(a)
    if not out:
        return FALSE
    return out[0] if len(out) == 1 else Or(tuple(out))


def conjuncts(node: Formula) -> tuple[Formula, ...]:
    """The conjuncts of ``node``, nested ``And`` flattened and TRUE dropped (``()`` for TRUE).

    Iterative, so a formula nested thousands deep does not hit Python's recursion limit.
    """
    return _flatten(node, And, TRUE)


def disjuncts(node: Formula) -> tuple[Formula, ...]:
    """The disjuncts of ``node``, nested ``Or`` flattened and FALSE dropped (``()`` for FALSE)."""
    return _flatten(node, Or, FALSE)


def _flatten(node: Formula, kind: type, unit: Formula) -> tuple[Formula, ...]:
    out: list[Formula] = []
    stack = [node]
    while stack:
        x = stack.pop()
        if isinstance(x, kind):
            stack.extend(reversed(x.args))
        elif x != unit:
            out.append(x)
    return tuple(out)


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


def fold(node: Node, visit: Callable[[Node, list[T]], T],
         kids_of: Callable[[Node], tuple[Node, ...]] = children) -> T:
    """Bottom-up fold with an explicit stack: ``visit(n, values of n's children)``, for any depth
    (``kids_of`` says what a node's children are: ``children`` unless told)."""
    stack: list[tuple[Node, bool]] = [(node, False)]
    out: list[T] = []
    while stack:
        n, ready = stack.pop()
        kids = kids_of(n)
        if ready:
            args = out[len(out) - len(kids):]
            del out[len(out) - len(kids):]
            out.append(visit(n, args))
        else:
            stack.append((n, True))
            stack.extend((c, False) for c in reversed(kids))
    return out[0]


def flatten_chains(node: Node) -> Node:
    """``node`` with every ``And`` nested in an ``And`` (``Or`` in ``Or``) merged into one n-ary node,
    operands in order; nothing else changes. Linear time at any depth: a reader's chain of 100,000
    binary ``&`` becomes one node, which printers and writers then take in one step."""
    def chain_kids(n: Node) -> tuple[Node, ...]:
        if not isinstance(n, (And, Or)):
            return children(n)
        kind, out, stack = type(n), [], list(reversed(n.args))
        while stack:
            x = stack.pop()
            if type(x) is kind:
                stack.extend(reversed(x.args))
            else:
                out.append(x)
        return tuple(out)

    return fold(node, lambda n, args: type(n)(tuple(args)) if isinstance(n, (And, Or)) else rebuild(n, args),
                chain_kids)


def rebuild(node: Node, args: list[Node]) -> Node:
    """``node`` with its children replaced by ``args`` (same kind, same operator)."""
    if isinstance(node, (Arith, Cmp)):
        return type(node)(node.op, args[0], args[1])  # type: ignore[arg-type]
    if isinstance(node, Not):
        return Not(args[0])  # type: ignore[arg-type]
    if isinstance(node, (And, Or)):
        return type(node)(tuple(args))  # type: ignore[arg-type]
    if isinstance(node, (Implies, Iff)):
        return type(node)(args[0], args[1])  # type: ignore[arg-type]
    if isinstance(node, (Const, BoolConst, Var)):
        return node
    raise TypeError(f"not an expression node: {node!r}")


def map_vars(node: Node, fn: Callable[[Var], Node]) -> Node:
    """Rebuild ``node`` with every ``Var`` replaced by ``fn(var)`` (no recursion: any depth)."""
    return fold(node, lambda n, args: fn(n) if isinstance(n, Var) else rebuild(n, args))


def prime(node: Node) -> Node:
    """The same expression over the next state (every variable primed)."""
    return map_vars(node, lambda v: Var(v.name, True))


def unprime(node: Node) -> Node:
    """The same expression with every prime removed."""
    return map_vars(node, lambda v: Var(v.name, False))


def eval_int(node: IntExpr, cur: Mapping[str, int], nxt: Mapping[str, int] | None = None) -> int:
    """Value of an integer expression; a Boolean variable counts as 0/1 (any depth)."""
    try:
        return _eval_int(node, cur, nxt)
    except RecursionError:  # a tree deeper than the interpreter's stack: the explicit-stack fold
        return fold(node, lambda n, args: _value(n, args, cur, nxt))


def holds(node: Formula, cur: Mapping[str, int], nxt: Mapping[str, int] | None = None) -> bool:
    """Truth of a formula in the current state ``cur`` and next state ``nxt`` (any depth)."""
    try:
        return _holds(node, cur, nxt)
    except RecursionError:  # a tree deeper than the interpreter's stack: the explicit-stack fold
        return bool(fold(node, lambda n, args: _value(n, args, cur, nxt)))


def _value(n: Node, args: list[int], cur: Mapping[str, int], nxt: Mapping[str, int] | None) -> int:
    """One node's value (Booleans as 0/1) from its children's values: the step of the fold."""
    if isinstance(n, (Const, BoolConst)):
        return int(n.value)
    if isinstance(n, Var):
        env = nxt if n.primed else cur
        if env is None:
            raise KeyError(f"{n.name}' has no next-state value here")
        return int(env[n.name])
    if isinstance(n, Arith):
        return ARITH_OPS[n.op](args[0], args[1])
    if isinstance(n, Cmp):
        return int(CMP_OPS[n.op](args[0], args[1]))
    if isinstance(n, Not):
        return int(not args[0])
    if isinstance(n, And):
        return int(all(args))
    if isinstance(n, Or):
        return int(any(args))
    if isinstance(n, Implies):
        return int((not args[0]) or bool(args[1]))
    if isinstance(n, Iff):
        return int(bool(args[0]) == bool(args[1]))
    raise TypeError(f"not an expression node: {n!r}")


def _eval_int(node: IntExpr, cur: Mapping[str, int], nxt: Mapping[str, int] | None = None) -> int:
    """``eval_int`` by recursion (the fast path)."""
    if isinstance(node, Const):
        return node.value
    if isinstance(node, Var):
        env = nxt if node.primed else cur
        if env is None:
            raise KeyError(f"{node.name}' has no next-state value here")
        return int(env[node.name])
    if isinstance(node, Arith):
        return ARITH_OPS[node.op](_eval_int(node.left, cur, nxt), _eval_int(node.right, cur, nxt))
    if isinstance(node, BoolConst):
        return int(node.value)
    raise TypeError(f"not an integer expression: {node!r}")


def _holds(node: Formula, cur: Mapping[str, int], nxt: Mapping[str, int] | None = None) -> bool:
    """``holds`` by recursion (the fast path)."""
    if isinstance(node, BoolConst):
        return node.value
    if isinstance(node, Var):
        env = nxt if node.primed else cur
        if env is None:
            raise KeyError(f"{node.name}' has no next-state value here")
        return bool(env[node.name])
    if isinstance(node, Cmp):
        return CMP_OPS[node.op](_eval_int(node.left, cur, nxt), _eval_int(node.right, cur, nxt))
    if isinstance(node, Not):
        return not _holds(node.arg, cur, nxt)
    if isinstance(node, And):
        return all(_holds(a, cur, nxt) for a in node.args)
    if isinstance(node, Or):
        return any(_holds(a, cur, nxt) for a in node.args)
    if isinstance(node, Implies):
        return (not _holds(node.left, cur, nxt)) or _holds(node.right, cur, nxt)
    if isinstance(node, Iff):
        return _holds(node.left, cur, nxt) == _holds(node.right, cur, nxt)
    raise TypeError(f"not a formula: {node!r}")


_PREC = {Iff: 1, Implies: 2, Or: 3, And: 4, Not: 6}


def to_text(node: Node, parent: int = 0) -> str:
    """Readable infix text in ADLnE/structured-Slugs syntax (``x'`` for primed names), any depth."""
    text, kind, prec = fold(node, _text_step)
    return _wrap(text, kind, prec, parent)


def _text_step(n: Node, args: list[tuple[str, type, int]]) -> tuple[str, type, int]:
    """One node's text from its children's (text, kind, precedence): the step of ``to_text``."""
    kind = type(n)
    if isinstance(n, Const):
        return str(n.value), kind, 10
    if isinstance(n, BoolConst):
        return ("TRUE" if n.value else "FALSE"), kind, 10
    if isinstance(n, Var):
        return n.name + ("'" if n.primed else ""), kind, 10
    if isinstance(n, Arith):
        prec = 8 if n.op == "*" else 7
        right = _wrap(*args[1], prec + 1 if n.op != "*" else prec)
        return f"{_wrap(*args[0], prec)} {n.op} {right}", kind, prec
    if isinstance(n, Cmp):
        return f"{_wrap(*args[0], 7)} {n.op} {_wrap(*args[1], 7)}", kind, 5
    if isinstance(n, Not):
        return "!" + _wrap(*args[0], 9), kind, 6
    prec = _PREC[kind]
    if isinstance(n, (And, Or)):
        if not n.args:
            return ("TRUE" if isinstance(n, And) else "FALSE"), BoolConst, 10
        sep = " & " if isinstance(n, And) else " | "
        return sep.join(_wrap(*a, prec + 1) for a in args), kind, prec
    sym = " -> " if isinstance(n, Implies) else " <-> "
    return _wrap(*args[0], prec + 1) + sym + _wrap(*args[1], prec), kind, prec


def _wrap(text: str, kind: type, prec: int, parent: int) -> str:
    """``text`` in parentheses where its node binds less tightly than its place ``parent`` needs."""
    if kind in (Const, BoolConst, Var, Not):
        return text
    if kind is Cmp:
        return f"({text})" if parent > 5 else text
    if kind in (Arith, And, Or):
        return f"({text})" if prec < parent else text
    return f"({text})" if prec < parent or (parent and prec == parent) else text
