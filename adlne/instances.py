"""A quantifier's body compiled once to a closure over its parameters, so each instance is a few look-ups.

``forall Y in 1..N, Y != X: !at_cabinet[Y]`` has N instances; resolving each as written
(``Resolver.formula``: the node kinds tried in turn, a context per name, the index folded as a
constant, the element's name formatted) was about 20 us a literal, five seconds for vault
N = 500. Here the body is read once for the quantifier's context: a literal whose indices are
numbers, constants or bound parameters becomes a look-up in the array's table of names
(``Array.names``) and a shared ``Var`` (the resolver's ``var``). The subset is what the resolver
accepts without a question: Boolean literals, ``!``, ``&``, ``|``, parentheses and TRUE/FALSE.
Anything else (a comparison, a nested quantifier, a spliced name, a name the resolver would
refuse) leaves the whole body to the resolver (``compile_body`` gives None), and an instance
whose index leaves its array's range is resolved as written (``Slow``), so every error and
every result is the resolver's own.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Callable, Mapping

from . import syntax as ast
from .expr import FALSE, TRUE, BoolConst, Formula, Not, conj, disj

if TYPE_CHECKING:
    from .resolve import Ctx, Resolver

Env = Mapping[str, int]
Instance = Callable[[Env], Formula]


class Slow(Exception):
    """This instance leaves the compiled subset (an index out of range): resolve it as written."""


class _NotCompiled(Exception):
    """The body is outside the compiled subset."""


def compile_body(e: ast.Expr, ctx: "Ctx", own: frozenset[str], resolver: "Resolver") -> Instance | None:
    """``e`` (a quantifier's body in ``ctx``) as a function of the values of the quantifier's own
    parameters ``own`` (the enclosing ones are fixed: their values in ``ctx.env``), or None."""
    if ctx.mode == "const":
        return None
    try:
        return _Compiler(ctx, own, resolver).formula(e)
    except _NotCompiled:
        return None


class _Compiler:
    """The Boolean-literal subset of ``Resolver.formula``, as closures."""

    def __init__(self, ctx: "Ctx", own: frozenset[str], resolver: "Resolver"):
        self.ctx = ctx
        self.own = own
        self.res = resolver
        self.scope = resolver.scope

    def formula(self, e: ast.Expr) -> Instance:
        kind = type(e)
        if kind is ast.Bool:
            value = TRUE if e.value else FALSE  # type: ignore[attr-defined]
            return lambda env: value
        if kind is ast.Ref:
            return self._literal(e, negated=False)  # type: ignore[arg-type]
        if kind is ast.NotE:
            arg = e.arg  # type: ignore[attr-defined]
            if type(arg) is ast.Ref:
                return self._literal(arg, negated=True)
            inner = self.formula(arg)
            return lambda env: _negation(inner(env))
        if kind is ast.Group:
            parts = [self.formula(i) for i in e.items]  # type: ignore[attr-defined]
            return lambda env: conj(*[p(env) for p in parts])
        if kind is ast.Bin and e.op in ("&", "|"):  # type: ignore[attr-defined]
            left, right = self.formula(e.left), self.formula(e.right)  # type: ignore[attr-defined]
            join = conj if e.op == "&" else disj  # type: ignore[attr-defined]
            return lambda env: join(left(env), right(env))
        raise _NotCompiled()

    def _literal(self, e: ast.Ref, negated: bool) -> Instance:
        """A Boolean variable or array element (negated: its ``Not``), as ``Resolver.ref`` makes it."""
        ctx, scope = self.ctx, self.scope
        if e.primed and ctx.mode == "current":
            raise _NotCompiled()              # the resolver's error
        primed = e.primed if ctx.mode == "literal" else ctx.mode == "leftside"
        writes = ctx.writes if primed else None
        pos = e.pos
        make = self.res.negation if negated else self.res.var
        made = self.res.literals(primed, negated)

        def value(name: str) -> Formula:
            got = made.get(name)
            return make(name, primed) if got is None else got

        arr = scope.arrays.get(e.name)
        if arr is None:
            if e.indices or e.name in ctx.env or e.name in scope.consts or e.name not in scope.variables:
                raise _NotCompiled()          # a parameter, a constant, a spliced or unknown name
            if not scope.variables[e.name].is_bool:
                raise _NotCompiled()
            fixed = value(e.name)
            name = e.name
            if writes is None:
                return lambda env: fixed

            def written(env: Env) -> Formula:
                writes.setdefault(name, pos)
                return fixed
            return written
        if len(e.indices) != len(arr.dims) or not arr.names:
            raise _NotCompiled()
        if not scope.variables[next(iter(arr.names.values()))].is_bool:
            raise _NotCompiled()
        key = self._key([self._index(i) for i in e.indices])
        names = arr.names

        def element(env: Env) -> Formula:
            name = names.get(key(env))
            if name is None:
                raise Slow()
            if writes is not None:
                writes.setdefault(name, pos)
            got = made.get(name)
            return make(name, primed) if got is None else got
        return element

    def _index(self, i: ast.Expr) -> str | int:
        """An index: an own parameter's name (looked up per instance) or a number known now."""
        if type(i) is ast.Num:
            return i.value  # type: ignore[attr-defined]
        if type(i) is ast.Ref and not i.indices and not i.primed:  # type: ignore[attr-defined]
            if i.name in self.own:  # type: ignore[attr-defined]
                return i.name  # type: ignore[attr-defined]
            if i.name in self.ctx.env:  # type: ignore[attr-defined]
                return self.ctx.env[i.name]  # type: ignore[attr-defined]
            if i.name in self.scope.consts:  # type: ignore[attr-defined]
                return self.scope.consts[i.name]  # type: ignore[attr-defined]
        raise _NotCompiled()

    @staticmethod
    def _key(parts: list[str | int]) -> Callable[[Env], tuple[int, ...]]:
        if len(parts) == 1 and isinstance(parts[0], str):
            only = parts[0]
            return lambda env: (env[only],)
        if all(isinstance(p, int) for p in parts):
            fixed = tuple(parts)
            return lambda env: fixed  # type: ignore[return-value]
        return lambda env: tuple(env[p] if isinstance(p, str) else p for p in parts)


def _negation(arg: Formula) -> Formula:
    """``Resolver.formula``'s ``!``: a constant folded, else ``Not``."""
    return BoolConst(not arg.value) if isinstance(arg, BoolConst) else Not(arg)
