"""Partial evaluation of formulas: substitute known values or expressions, then fold constants.

The grounder substitutes static variables, frame equalities and assignments into an action's
transition formula and splits on the remaining variables (Shannon expansion); this module does
the substitution and simplification, keeping Boolean and integer positions apart.
"""

from __future__ import annotations

from typing import Mapping, Union

from ..expr import (ARITH_OPS, CMP_OPS, FALSE, TRUE, And, Arith, BoolConst, Cmp, Const, Formula,
                    Iff, Implies, IntExpr, Node, Not, Or, Var, conj, disj, walk)

# A replacement for ``(name, primed)``: an int constant or an integer expression (over current
# names, or primed names still to be split on).
Replacement = Union[int, IntExpr]
Env = Mapping[tuple[str, bool], Replacement]


def _rep(env: Env, v: Var) -> IntExpr | None:
    r = env.get((v.name, v.primed))
    if r is None:
        return None
    return Const(r) if isinstance(r, int) else r


def reduce_int(node: IntExpr, env: Env) -> IntExpr:
    """``node`` with ``env`` substituted and constant sub-expressions folded."""
    if isinstance(node, Const):
        return node
    if isinstance(node, BoolConst):
        return Const(int(node.value))
    if isinstance(node, Var):
        r = _rep(env, node)
        return node if r is None else r
    if isinstance(node, Arith):
        left = reduce_int(node.left, env)
        right = reduce_int(node.right, env)
        if isinstance(left, Const) and isinstance(right, Const):
            return Const(ARITH_OPS[node.op](left.value, right.value))
        if node.op in "+-" and isinstance(right, Const) and right.value == 0:
            return left
        if node.op == "+" and isinstance(left, Const) and left.value == 0:
            return right
        if node.op == "*" and ((isinstance(left, Const) and left.value == 0)
                               or (isinstance(right, Const) and right.value == 0)):
            return Const(0)
        return Arith(node.op, left, right)
    raise TypeError(f"not an integer expression: {node!r}")


def reduce_formula(node: Formula, env: Env) -> Formula:
    """``node`` with ``env`` substituted, simplified; TRUE/FALSE when it is decided."""
    if isinstance(node, BoolConst):
        return node
    if isinstance(node, Var):
        r = _rep(env, node)
        if r is None:
            return node
        if isinstance(r, Const):
            return TRUE if r.value != 0 else FALSE
        if isinstance(r, Var):
            return r
        return Cmp("!=", r, Const(0))
    if isinstance(node, Cmp):
        left = reduce_int(node.left, env)
        right = reduce_int(node.right, env)
        if isinstance(left, Const) and isinstance(right, Const):
            return TRUE if CMP_OPS[node.op](left.value, right.value) else FALSE
        if left == right:
            return TRUE if node.op in ("=", "<=", ">=") else FALSE
        return Cmp(node.op, left, right)
    if isinstance(node, Not):
        arg = reduce_formula(node.arg, env)
        if isinstance(arg, BoolConst):
            return FALSE if arg.value else TRUE
        if isinstance(arg, Not):
            return arg.arg
        return Not(arg)
    if isinstance(node, And):
        out: list[Formula] = []
        for a in node.args:
            r = reduce_formula(a, env)
            if r == FALSE:
                return FALSE
            out.append(r)
        return conj(*out)
    if isinstance(node, Or):
        out = []
        for a in node.args:
            r = reduce_formula(a, env)
            if r == TRUE:
                return TRUE
            out.append(r)
        return disj(*out)
    if isinstance(node, Implies):
        left = reduce_formula(node.left, env)
        if left == FALSE:
            return TRUE
        right = reduce_formula(node.right, env)
        if left == TRUE:
            return right
        if right == TRUE:
            return TRUE
        if right == FALSE:
            return reduce_formula(Not(left), {})
        return Implies(left, right)
    if isinstance(node, Iff):
        left = reduce_formula(node.left, env)
        right = reduce_formula(node.right, env)
        if isinstance(left, BoolConst) and isinstance(right, BoolConst):
            return TRUE if left.value == right.value else FALSE
        if left == TRUE:
            return right
        if right == TRUE:
            return left
        if left == FALSE:
            return reduce_formula(Not(right), {})
        if right == FALSE:
            return reduce_formula(Not(left), {})
        return Iff(left, right)
    raise TypeError(f"not a formula: {node!r}")


def keys(node: Node) -> frozenset[tuple[str, bool]]:
    """The ``(name, primed)`` pairs that ``node`` reads."""
    return frozenset((n.name, n.primed) for n in walk(node) if isinstance(n, Var))
