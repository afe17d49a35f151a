"""``s.t.`` and quantifier conditions compiled once, so that grounding is near linear in what it keeps.

A condition over the parameters (``X != Y``, ``(A = 0 & B = 1) | (A = 1 & B = 2) | ...``) is
compiled to a Python closure over the parameter values, instead of being resolved again for
every binding. The same compiled tree tells which values a condition still allows for the next
parameter once the earlier ones are bound (``offered``): in a disjunction of equalities, only
the values the equalities name. A condition outside the compiled subset (a quantifier, an
indexed name, anything the resolver would report as an error) is left to the resolver.
"""

from __future__ import annotations

import operator
from dataclasses import dataclass, field
from typing import Callable, Mapping

from . import syntax as ast

Env = Mapping[str, int]
_CMP: dict[str, Callable[[int, int], bool]] = {
    "=": operator.eq, "!=": operator.ne, "<": operator.lt, "<=": operator.le, ">": operator.gt,
    ">=": operator.ge}
_ARITH: dict[str, Callable[[int, int], int]] = {"+": operator.add, "-": operator.sub, "*": operator.mul}


class _NotCompiled(Exception):
    """The condition is outside the compiled subset; the resolver handles it."""


@dataclass(frozen=True)
class _Node:
    """A compiled condition: ``test(env)``, the parameters it reads, and its shape for ``offered``."""

    kind: str                              # "and", "or", "eq" (param = expression) or "leaf"
    test: Callable[[Env], bool]
    reads: frozenset[str]
    parts: tuple["_Node", ...] = ()
    param: str = ""                        # "eq": the parameter it fixes
    value: Callable[[Env], int] | None = None  # "eq": the value, over ``value_reads``
    value_reads: frozenset[str] = frozenset()
    fixed: Mapping[str, int] = field(default_factory=dict)  # params this node sets to a constant
    by_value: Mapping[str, tuple[Mapping[int, tuple["_Node", ...]], tuple["_Node", ...]]] = \
        field(default_factory=dict)  # "or": its parts by the constant they give a parameter


@dataclass(frozen=True)
class Condition:
    """One ``s.t.`` condition: its AST, the parameters it reads, and its compiled form (or None)."""

    node: ast.Expr
    reads: frozenset[str]
    tree: _Node | None

    @property
    def compiled(self) -> bool:
        """True when ``test`` can be used instead of the resolver."""
        return self.tree is not None

    def test(self, env: Env) -> bool:
        """Truth of the condition for the bound parameters ``env``."""
        assert self.tree is not None
        return self.tree.test(env)


def compile_condition(e: ast.Expr, params: frozenset[str], outer: Env, consts: Env) -> Condition:
    """Compile ``e`` over ``params``; names of ``outer`` (enclosing parameters) and ``consts`` are fixed."""
    reads = frozenset(r.name for r in _refs(e) if r.name in params)
    try:
        tree = _Compiler(params, outer, consts).formula(e)
    except _NotCompiled:
        tree = None
    return Condition(e, reads, tree)


def offered(conds: list[Condition], env: Env, param: str) -> set[int] | None:
    """The values of ``param`` that every condition in ``conds`` still allows (None: any value)."""
    allowed: set[int] | None = None
    bound = frozenset(env)
    for c in conds:
        assert c.tree is not None
        got = _offer(c.tree, env, bound, param)
        if got is not None:
            allowed = got if allowed is None else allowed & got
    return allowed


def _offer(n: _Node, env: Env, bound: frozenset[str], param: str) -> set[int] | None:
    if n.reads <= bound:
        return None if n.test(env) else set()
    if n.kind == "eq" and n.param == param and n.value_reads <= bound:
        assert n.value is not None
        return {n.value(env)}
    if n.kind == "and":
        out: set[int] | None = None
        for p in n.parts:
            got = _offer(p, env, bound, param)
            if got is not None:
                out = got if out is None else out & got
                if not out:
                    return out
        return out
    if n.kind == "or":
        union: set[int] = set()
        parts = n.parts
        for q, (index, rest) in n.by_value.items():
            if q in bound:  # only the parts that agree with the value of a bound parameter
                parts = index.get(env[q], ()) + rest
                break
        for p in parts:
            got = _offer(p, env, bound, param)
            if got is None:
                return None
            union |= got
        return union
    return None


def _index(parts: list[_Node]) -> dict[str, tuple[dict[int, tuple[_Node, ...]], tuple[_Node, ...]]]:
    """For each parameter some part fixes: the parts by that constant, and the parts that do not fix it."""
    out = {}
    for q in {q for p in parts for q in p.fixed}:
        index: dict[int, list[_Node]] = {}
        rest = []
        for p in parts:
            if q in p.fixed:
                index.setdefault(p.fixed[q], []).append(p)
            else:
                rest.append(p)
        out[q] = ({v: tuple(ps) for v, ps in index.items()}, tuple(rest))
    return out


def _refs(e) -> list[ast.Ref]:
    """Every name in an AST expression, without recursion."""
    out, stack = [], [e]
    while stack:
        n = stack.pop()
        if isinstance(n, ast.Ref):
            out.append(n)
            stack.extend(n.indices)
        elif isinstance(n, ast.Bin):
            stack += (n.left, n.right)
        elif isinstance(n, (ast.Neg, ast.NotE)):
            stack.append(n.arg)
        elif isinstance(n, ast.Group):
            stack.extend(n.items)
        elif isinstance(n, ast.Quant):
            stack.append(n.body)
            stack.extend(i for i in n.items if not isinstance(i, ast.Binding))
            for b in n.items:
                if isinstance(b, ast.Binding):
                    stack.append(b.domain.base)
                    stack.extend(b.domain.minus)
        elif isinstance(n, ast.RangeE):
            stack += (n.lo, n.hi)
        elif isinstance(n, ast.SetE):
            stack.extend(n.items)
    return out


class _Compiler:
    """The subset the resolver's constant mode accepts without an error, as closures."""

    def __init__(self, params: frozenset[str], outer: Env, consts: Env):
        self.params = params
        self.outer = outer
        self.consts = consts

    def formula(self, e) -> _Node:
        if isinstance(e, ast.Bool):
            v = e.value
            return _Node("leaf", lambda env: v, frozenset())
        if isinstance(e, ast.NotE):
            inner = self.formula(e.arg)
            t = inner.test
            return _Node("leaf", lambda env: not t(env), inner.reads)
        if isinstance(e, ast.Group):
            return self._junction("and", [self.formula(i) for i in e.items])
        if isinstance(e, ast.Bin) and e.op in ("&", "|"):
            kind = "and" if e.op == "&" else "or"
            return self._junction(kind, [self.formula(e.left), self.formula(e.right)])
        if isinstance(e, ast.Bin) and e.op in ("->", "<->"):
            a, b = self.formula(e.left), self.formula(e.right)
            ta, tb = a.test, b.test
            test = (lambda env: (not ta(env)) or tb(env)) if e.op == "->" else \
                (lambda env: ta(env) == tb(env))
            return _Node("leaf", test, a.reads | b.reads)
        if isinstance(e, ast.Bin) and e.op in _CMP:
            return self._compare(e)
        raise _NotCompiled()

    def _junction(self, kind: str, parts: list[_Node]) -> _Node:
        flat: list[_Node] = []
        for p in parts:
            flat.extend(p.parts if p.kind == kind else (p,))
        tests = [p.test for p in flat]
        test = (lambda env: all(t(env) for t in tests)) if kind == "and" else \
            (lambda env: any(t(env) for t in tests))
        reads = frozenset().union(*(p.reads for p in flat))
        if kind == "and":
            fixed: dict[str, int] = {}
            for p in flat:
                fixed.update(p.fixed)
            return _Node(kind, test, reads, tuple(flat), fixed=fixed)
        return _Node(kind, test, reads, tuple(flat), by_value=_index(flat))

    def _compare(self, e: ast.Bin) -> _Node:
        (fl, rl), (fr, rr) = self.int(e.left), self.int(e.right)
        op = _CMP[e.op]
        node = _Node("leaf", self._test(e, op, fl, rl, fr, rr), rl | rr)
        if e.op == "=":
            for side, value, value_reads in ((e.left, fr, rr), (e.right, fl, rl)):
                if isinstance(side, ast.Ref) and not side.indices and side.name in self.params:
                    fixed = {} if value_reads else {side.name: value({})}
                    return _Node("eq", node.test, node.reads, (), side.name, value, value_reads,
                                 fixed)
        return node

    def _test(self, e: ast.Bin, op: Callable[[int, int], bool], fl: Callable[[Env], int],
              rl: frozenset[str], fr: Callable[[Env], int], rr: frozenset[str]) -> Callable[[Env], bool]:
        """``op(left, right)``; with a parameter on a side, read from ``env`` in the test itself
        (``Y != X`` is tested once per binding of an s.t. or quantifier: one call, not three)."""
        a, b = self._param(e.left), self._param(e.right)
        if a is not None and b is not None:
            return lambda env: op(env[a], env[b])
        if a is not None:
            if not rr:
                right = fr({})     # reads no parameter: a constant here (``Y != X``, X bound outside)
                return lambda env: op(env[a], right)
            return lambda env: op(env[a], fr(env))
        if b is not None:
            if not rl:
                left = fl({})
                return lambda env: op(left, env[b])
            return lambda env: op(fl(env), env[b])
        return lambda env: op(fl(env), fr(env))

    def _param(self, e) -> str | None:
        """The parameter ``e`` names, when it is one bare parameter (``int`` reads it from ``env``)."""
        if isinstance(e, ast.Ref) and not e.indices and not e.primed and e.name in self.params:
            return e.name
        return None

    def int(self, e) -> tuple[Callable[[Env], int], frozenset[str]]:
        if isinstance(e, ast.Num):
            v = e.value
            return (lambda env: v), frozenset()
        if isinstance(e, ast.Ref) and not e.indices and not e.primed:
            name = e.name
            if name in self.params:
                return (lambda env: env[name]), frozenset((name,))
            fixed = self.outer.get(name, self.consts.get(name))
            if fixed is not None:
                return (lambda env: fixed), frozenset()
            raise _NotCompiled()
        if isinstance(e, ast.Neg):
            f, r = self.int(e.arg)
            return (lambda env: -f(env)), r
        if isinstance(e, ast.Group) and len(e.items) == 1:
            return self.int(e.items[0])
        if isinstance(e, ast.Bin) and e.op in _ARITH:
            (fl, rl), (fr, rr) = self.int(e.left), self.int(e.right)
            op = _ARITH[e.op]
            return (lambda env: op(fl(env), fr(env))), rl | rr
        raise _NotCompiled()
