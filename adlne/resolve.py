"""Resolving AST expressions (``adlne.parse``) to grounded ``adlne.expr`` trees.

Names are looked up (parameters, constants, array elements, variables), constants are folded,
quantifiers and ``s.t.`` bindings are expanded, and the left-side rule of spec section 5 puts
the primes on effect and safety clauses. Problems are recorded in a ``Reporter`` and abort the
current expression with ``Abort``.
"""

from __future__ import annotations

import difflib
import re
from dataclasses import dataclass, field, replace
from typing import Iterator, Mapping

from . import syntax as ast
from .bindings import compile_condition, offered
from .errors import Diagnostic
from .instances import Slow, compile_body
from .limits import Deadline
from .expr import (ARITH_OPS, CMP_OPS, FALSE, TRUE, Arith, BoolConst, Cmp, Const, Formula, Iff,
                   Implies, IntExpr, Not, Var, conj, disj)
from .model import Pos, Variable


class Abort(Exception):
    """The current statement cannot be loaded; its diagnostic has been recorded."""


@dataclass
class Reporter:
    """Collects diagnostics (each once) with their source lines."""

    doc: ast.Document
    diagnostics: list[Diagnostic] = field(default_factory=list)

    def error(self, pos: Pos, message: str, expected: str = "") -> Abort:
        """Record an error and return the ``Abort`` to raise."""
        self.add("error", pos, message, expected)
        return Abort(message)

    def add(self, severity: str, pos: Pos, message: str, expected: str = "") -> None:
        """Record a diagnostic unless the same one is already there."""
        d = Diagnostic(severity, message, pos, expected, self.doc.line(pos))
        if all((x.pos, x.message) != (d.pos, d.message) for x in self.diagnostics):
            self.diagnostics.append(d)


@dataclass(frozen=True)
class Array:
    """A declared array: its base name, index ranges and its elements' names by index (built once)."""

    name: str
    dims: tuple[tuple[int, int], ...]
    pos: Pos
    names: Mapping[tuple[int, ...], str] = field(default_factory=dict, compare=False, repr=False)


@dataclass(frozen=True)
class Scope:
    """Everything a name can mean: constants, variables and arrays."""

    consts: Mapping[str, int]
    variables: Mapping[str, Variable]
    arrays: Mapping[str, Array]
    var_names: frozenset[str] = frozenset()  # every name a var/input line declares


# mode: "const" (no variables), "current" (no primes), "literal" (primes as written),
# "leftside" (spec section 5: left sides of comparisons and bare literals are the next state)
@dataclass(frozen=True)
class Ctx:
    """How to resolve names in one place of the file."""

    mode: str
    where: str = ""
    env: Mapping[str, int] = field(default_factory=dict)
    writes: dict[str, Pos] | None = None
    in_index: bool = False
    params: frozenset[str] = frozenset()
    nxt: bool = False

    def bind(self, env: Mapping[str, int]) -> "Ctx":
        """The same context with more parameter values (its ``env`` a new dict of its own)."""
        return self._copy(env={**self.env, **env})

    def but(self, **changes) -> "Ctx":
        """This context with ``changes`` (itself where they change nothing).

        A context's variants are made once and kept on it (``_variants``), and share its ``env``
        object: a quantifier binds one context and updates its ``env`` in place per instance
        (``Resolver.formula``), so resolving a literal copies no context (was 4 copies a literal,
        1M for vault N=500)."""
        for key, value in changes.items():
            if getattr(self, key) != value:
                break
        else:
            return self
        key = tuple(changes.items())
        variants = self.__dict__.get("_variants")
        if variants is None:
            variants = self.__dict__["_variants"] = {}
        try:
            got = variants.get(key)
        except TypeError:       # an unhashable change (a ``writes`` dict): not kept
            return self._copy(**changes)
        if got is None:
            got = variants[key] = self._copy(**changes)
        return got

    def _copy(self, **changes) -> "Ctx":
        """A copy with ``changes``, without ``dataclasses.replace``'s generic path: that was a
        third of loading a big model (vault N=100: 44,654 calls). Ctx has no ``__post_init__``."""
        copy = object.__new__(Ctx)
        copy.__dict__.update(self.__dict__, **changes)
        copy.__dict__.pop("_variants", None)
        return copy


def has_prime(node) -> bool:
    """True when a primed name occurs anywhere in an AST expression or clause."""
    if isinstance(node, ast.Ref):
        return node.primed or any(has_prime(i) for i in node.indices)
    if isinstance(node, ast.Bin):
        return has_prime(node.left) or has_prime(node.right)
    if isinstance(node, (ast.Neg, ast.NotE)):
        return has_prime(node.arg)
    if isinstance(node, (ast.Group, ast.ClauseE)):
        return any(has_prime(i) for i in node.items)
    if isinstance(node, ast.Quant):
        return has_prime(node.body) or any(has_prime(i) for i in node.items
                                           if not isinstance(i, ast.Binding))
    return False


def ast_names(node) -> Iterator[ast.Ref]:
    """Every ``Ref`` in an AST expression."""
    if isinstance(node, ast.Ref):
        yield node
        for i in node.indices:
            yield from ast_names(i)
    elif isinstance(node, ast.Bin):
        yield from ast_names(node.left)
        yield from ast_names(node.right)
    elif isinstance(node, (ast.Neg, ast.NotE)):
        yield from ast_names(node.arg)
    elif isinstance(node, (ast.Group, ast.ClauseE)):
        for i in node.items:
            yield from ast_names(i)
    elif isinstance(node, ast.Quant):
        for i in node.items:
            if not isinstance(i, ast.Binding):
                yield from ast_names(i)
        yield from ast_names(node.body)


def element_name(base: str, index: tuple[int, ...]) -> str:
    """Grounded name of an array element or parametrised action: ``x[1][2]``."""
    return base + "".join(f"[{i}]" for i in index)


def splice(name: str, env: Mapping[str, int]) -> list[str]:
    """The thesis's spliced notation: ``at_cabinetX`` with X = 3 is ``at_cabinet3``."""
    out = []
    for p in sorted(env, key=len, reverse=True):
        pattern = re.compile(rf"(?<![A-Z]){re.escape(p)}(?![a-z0-9])")
        if pattern.search(name):
            out.append(pattern.sub(str(env[p]), name))
            if name.endswith(p):
                out.append(element_name(name[: -len(p)], (env[p],)))
    return out


def _leaf_tests(conds: list) -> list | None:
    """The tests of the last parameter's conditions when all compiled (its fast expansion), else None."""
    if all(c.compiled for c in conds):
        return [c.tree.test for c in conds]
    return None


def _index_name(e: ast.Ref, arr: Array, env: Mapping[str, int]) -> str | None:
    """The element ``e`` names when each index is a number or a bound parameter and in range
    (its name from the array's table); None: the general path decides (and reports)."""
    index = []
    for i in e.indices:
        kind = type(i)
        if kind is ast.Num:
            index.append(i.value)  # type: ignore[attr-defined]
        elif kind is ast.Ref and not i.indices and not i.primed and i.name in env:  # type: ignore[attr-defined]
            index.append(env[i.name])  # type: ignore[attr-defined]
        else:
            return None
    return arr.names.get(tuple(index))


class Resolver:
    """AST expressions to ``adlne.expr`` trees over the grounded variables of ``scope``."""

    def __init__(self, scope: Scope, report: Reporter, deadline: Deadline | None = None):
        self.scope = scope
        self.report = report
        self.deadline = deadline or Deadline.never()
        # one ``Var`` per name and prime, and one negation of each, shared by the IR: (primed, negated)
        self._literals: dict[tuple[bool, bool], dict[str, Formula]] = {
            (p, n): {} for p in (False, True) for n in (False, True)}

    # --- entry points ----------------------------------------------------------------------
    def const_int(self, e: ast.Expr, ctx: Ctx) -> int:
        """An integer that must be known at load time."""
        value = self.int(e, ctx.but(mode="const"))
        assert isinstance(value, Const)
        return value.value

    def const_bool(self, e: ast.Expr, ctx: Ctx) -> bool:
        """A condition that must be known at load time (``s.t.`` and quantifier conditions)."""
        value = self.formula(e, ctx.but(mode="const"))
        assert isinstance(value, BoolConst), value
        return value.value

    def clause(self, c: ast.ClauseE, ctx: Ctx) -> Formula:
        """A conjunctive clause ``{a, b}``."""
        return conj(*(self.formula(i, ctx) for i in c.items))

    def bindings(self, items: tuple, ctx: Ctx) -> list[dict[str, int]]:
        """All parameter values of ``s.t.``/quantifier items, the last parameter fastest.

        Each condition is compiled once (``compile_condition``) and tested as soon as the
        parameters it reads are bound, and a condition that fixes the next parameter
        (``A = 3 & B = 4 | ...``) offers only those values, so the expansion takes time near
        linear in the bindings kept (times the size of the conditions), not in the product of
        the domains. A condition that does not compile is resolved per binding as written.
        """
        binds = [i for i in items if isinstance(i, ast.Binding)]
        for b in binds:
            if b.name in self.scope.consts or b.name in self.scope.variables or b.name in self.scope.arrays:
                raise self.report.error(b.pos, f"parameter {b.name} has the name of a declared "
                                        "constant or variable", "a fresh parameter name")
        names = [b.name for b in binds]
        conds = [compile_condition(i, frozenset(names), ctx.env, self.scope.consts)
                 for i in items if not isinstance(i, ast.Binding)]
        level = {id(c): max((names.index(n) for n in c.reads), default=0) for c in conds}
        at = [[c for c in conds if level[id(c)] == k] for k in range(max(1, len(binds)))]
        offers = [[c for c in conds if c.compiled and names[k] in c.reads] for k in range(len(binds))]
        leaves: list[list | None] = [None] * len(binds)
        if binds:
            leaves[-1] = _leaf_tests(at[-1])
        out: list[dict[str, int]] = []
        env: dict[str, int] = {}
        visited = 0

        def ok(k: int) -> bool:
            inner = None
            for c in at[k]:
                if c.compiled:
                    if not c.test(env):
                        return False
                else:
                    inner = inner or ctx.bind(env)
                    if not self.const_bool(c.node, inner):
                        return False
            return True

        def rec(k: int) -> None:
            nonlocal visited
            if k == len(binds):
                out.append(dict(env))
                return
            values = self.domain_values(binds[k].domain, ctx.bind(env))
            allowed = offered(offers[k], env, names[k])
            if allowed is not None:
                values = [v for v in values if v in allowed]
            if leaves[k] is not None:
                visited = _leaf(names[k], values, env, leaves[k], out, visited)
                return
            for v in values:
                visited += 1
                if visited % 1024 == 0:
                    self.deadline.progress("loading: s.t. expansion", len(out))
                env[names[k]] = v
                if ok(k):
                    rec(k + 1)
            env.pop(names[k], None)

        def _leaf(name: str, values: list[int], env: dict[str, int], tests: list, out: list,
                  visited: int) -> int:
            """The last parameter, its conditions compiled: its bindings a chunk at a time."""
            for start in range(0, len(values), 1024):
                if start or visited % 1024 > 1024 - len(values):
                    self.deadline.progress("loading: s.t. expansion", len(out))
                made = ({**env, name: v} for v in values[start:start + 1024])
                if len(tests) == 1:
                    out.extend(filter(tests[0], made))
                else:
                    out.extend(b for b in made if all(t(b) for t in tests))
            return visited + len(values)

        if not binds:
            if ok(0):
                out.append({})
            return out
        rec(0)
        return out

    def domain_values(self, d: ast.DSet, ctx: Ctx) -> list[int]:
        """The sorted values of ``LO..HI``, ``{...}`` and ``A \\ B``."""
        values = set(self._set(d.base, ctx))
        for m in d.minus:
            values -= set(self._set(m, ctx.but(in_index=True)))
        return sorted(values)

    def _set(self, s, ctx: Ctx) -> list[int]:
        if isinstance(s, ast.RangeE):
            return list(range(self.const_int(s.lo, ctx), self.const_int(s.hi, ctx) + 1))
        if isinstance(s, ast.SetE):
            return [self.const_int(i, ctx) for i in s.items]
        return [self.const_int(s, ctx)]

    # --- integers --------------------------------------------------------------------------
    def int(self, e: ast.Expr, ctx: Ctx) -> IntExpr:
        """An integer expression."""
        if isinstance(e, ast.Num):
            return Const(e.value)
        if isinstance(e, ast.Bool):
            return Const(int(e.value))
        if isinstance(e, ast.Ref):
            return self.ref(e, ctx, want_bool=False)
        if isinstance(e, ast.Neg):
            arg = self.int(e.arg, ctx)
            return Const(-arg.value) if isinstance(arg, Const) else Arith("-", Const(0), arg)
        if isinstance(e, ast.Group) and len(e.items) == 1:
            return self.int(e.items[0], ctx)
        if isinstance(e, ast.Bin) and e.op in ARITH_OPS:
            left, right = self.int(e.left, ctx), self.int(e.right, ctx)
            if isinstance(left, Const) and isinstance(right, Const):
                return Const(ARITH_OPS[e.op](left.value, right.value))
            if e.op == "*" and not (isinstance(left, Const) or isinstance(right, Const)):
                raise self.report.error(e.op_pos, "'*' between two non-constant expressions",
                                        "a constant on one side of '*'")
            return Arith(e.op, left, right)
        raise self.report.error(e.pos, "a formula where an integer expression was expected",
                                "an integer expression")

    # --- formulas --------------------------------------------------------------------------
    def formula(self, e: ast.Expr, ctx: Ctx) -> Formula:
        """A Boolean formula."""
        if isinstance(e, ast.Bool):
            return TRUE if e.value else FALSE
        if isinstance(e, ast.Ref):
            f = self.ref(e, ctx.but(nxt=ctx.mode == "leftside"), want_bool=True)
            return f  # type: ignore[return-value]
        if isinstance(e, ast.NotE):
            arg = self.formula(e.arg, ctx)
            return BoolConst(not arg.value) if isinstance(arg, BoolConst) else Not(arg)
        if isinstance(e, ast.Group):
            return conj(*(self.formula(i, ctx) for i in e.items))
        if isinstance(e, ast.Quant):
            envs = self.bindings(e.items, ctx)
            return self._instances(e, envs, ctx)
        if isinstance(e, ast.Bin) and e.op in CMP_OPS:
            return self.compare(e, ctx)
        if isinstance(e, ast.Bin) and e.op in ("&", "|"):
            left, right = self.formula(e.left, ctx), self.formula(e.right, ctx)
            return conj(left, right) if e.op == "&" else disj(left, right)
        if isinstance(e, ast.Bin) and e.op in ("->", "<->"):
            left, right = self.formula(e.left, ctx), self.formula(e.right, ctx)
            if e.op == "->":
                if left == TRUE or right == TRUE or left == FALSE:
                    return right if left == TRUE else TRUE
                return Implies(left, right)
            if isinstance(left, BoolConst) and isinstance(right, BoolConst):
                return BoolConst(left.value == right.value)
            return Iff(left, right)
        raise self.report.error(e.pos, "an integer expression where a formula was expected",
                                "a formula (a comparison such as x = 1, or a Boolean variable)")

    def _instances(self, e: ast.Quant, envs: list[dict[str, int]], ctx: Ctx) -> Formula:
        """A quantifier's instances: the body compiled once (``adlne.instances``) where it is in
        the compiled subset, else resolved in one context whose ``env`` is updated in place."""
        inner = ctx.bind(envs[0] if envs else {})
        scratch = inner.env
        assert isinstance(scratch, dict)
        body = compile_body(e.body, inner, frozenset(envs[0]), self) if len(envs) > 1 else None
        parts = []
        for env in envs:
            if body is not None:
                try:
                    parts.append(body(env))
                    continue
                except Slow:
                    pass
            scratch.update(env)
            parts.append(self.formula(e.body, inner))
        return conj(*parts) if e.kind == "forall" else disj(*parts)

    def compare(self, e: ast.Bin, ctx: Ctx) -> Formula:
        """``l OP r``; under the left-side rule the left side is the next state."""
        left = self.int(e.left, ctx.but(nxt=ctx.mode == "leftside"))
        right = self.int(e.right, ctx.but(nxt=False))
        if isinstance(left, Const) and isinstance(right, Const):
            return BoolConst(CMP_OPS[e.op](left.value, right.value))
        if e.op == "=":
            for var, const, node in ((left, right, e.right), (right, left, e.left)):
                if isinstance(var, Var) and isinstance(const, Const):
                    v = self.scope.variables[var.name]
                    if not v.lo <= const.value <= v.hi:
                        raise self.report.error(
                            node.pos, f"value {const.value} is outside the domain of {v.name} "
                            f"({v.type_text()})", f"a value in {v.lo}..{v.hi}")
        return Cmp(e.op, left, right)

    # --- names -----------------------------------------------------------------------------
    def ref(self, e: ast.Ref, ctx: Ctx, want_bool: bool) -> Formula | IntExpr:
        """A name: a parameter, a constant, an array element or a variable."""
        scope = self.scope
        if not e.indices and (e.name in ctx.env or e.name in scope.consts):
            if e.primed:
                raise self.report.error(e.prime_pos or e.pos, f"a prime on {e.name}, which is not "
                                        "a variable", "no prime")
            if want_bool:
                raise self.report.error(e.pos, f"{e.name} is an integer constant; a formula was "
                                        "expected here", f"a comparison such as {e.name} = 1")
            return Const(ctx.env[e.name] if e.name in ctx.env else scope.consts[e.name])
        name = self._variable_name(e, ctx)
        if ctx.mode == "const":
            raise self.report.error(e.pos, f"{name} is a variable; a constant is needed here",
                                    "a constant expression")
        primed = e.primed if ctx.mode == "literal" else ctx.nxt
        if e.primed and ctx.mode == "current":
            raise self.report.error(e.prime_pos or e.pos, f"a prime cannot stand in {ctx.where}: "
                                    f"{ctx.where} speaks of the current state", f"{e.name} without '")
        var = scope.variables[name]
        if want_bool and not var.is_bool:
            raise self.report.error(e.pos, f"{name} is an integer variable ({var.type_text()}); a "
                                    "formula was expected here", f"a comparison such as {name} = {var.lo}")
        if primed and ctx.writes is not None:
            ctx.writes.setdefault(name, e.pos)
        return self.var(name, primed)

    def var(self, name: str, primed: bool) -> Var:
        """The one ``Var`` of ``name`` (primed or not) that every formula of the load shares."""
        table = self._literals[primed, False]
        got = table.get(name)
        if got is None:
            got = table[name] = Var(name, primed)
        return got  # type: ignore[return-value]

    def negation(self, name: str, primed: bool) -> Not:
        """The one ``Not(var(name, primed))`` of the load (a literal's negation, shared as ``var``)."""
        table = self._literals[primed, True]
        got = table.get(name)
        if got is None:
            got = table[name] = Not(self.var(name, primed))
        return got  # type: ignore[return-value]

    def literals(self, primed: bool, negated: bool) -> dict[str, Formula]:
        """The shared literals made so far by name (``var`` or ``negation`` adds to it)."""
        return self._literals[primed, negated]

    def _variable_name(self, e: ast.Ref, ctx: Ctx) -> str:
        scope = self.scope
        arr = scope.arrays.get(e.name)
        if arr is not None:
            fast = _index_name(e, arr, ctx.env)
            if fast is not None:
                return fast
            if len(e.indices) != len(arr.dims):
                raise self.report.error(e.pos, f"{e.name} has {len(arr.dims)} "
                                        f"ind{'ex' if len(arr.dims) == 1 else 'ices'}, "
                                        f"{len(e.indices)} given",
                                        element_name(e.name, tuple(lo for lo, _ in arr.dims)))
            index = []
            for i, (lo, hi) in zip(e.indices, arr.dims):
                value = self.const_int(i, ctx.but(in_index=True))
                if not lo <= value <= hi:
                    raise self.report.error(i.pos, f"index {value} of {e.name} is out of range",
                                            f"an index in {lo}..{hi}")
                index.append(value)
            return element_name(e.name, tuple(index))
        if e.name in scope.variables:
            if e.indices:
                raise self.report.error(e.indices[0].pos, f"{e.name} is not an array", "no index")
            return e.name
        if not e.indices:
            for candidate in splice(e.name, ctx.env):
                if candidate in scope.variables:
                    return candidate
        if ctx.mode == "const" and e.name in scope.var_names:
            raise self.report.error(e.pos, f"{e.name} is a variable; a constant is needed here",
                                    "a constant expression")
        if ctx.in_index or e.name in ctx.params:
            raise self.report.error(e.pos, f"parameter {e.name} has no range",
                                    f"a binding such as 's.t. {e.name} in 1..N'")
        if ctx.mode == "const":
            raise self.report.error(e.pos, f"unknown constant {e.name}", "a declared constant"
                                    + self._suggest(e.name, list(scope.consts) + list(ctx.env)))
        names = [n for n in scope.variables if "[" not in n] + list(scope.arrays) + list(scope.consts)
        raise self.report.error(e.pos, f"unknown variable {e.name}",
                                "a declared variable" + self._suggest(e.name, names))

    @staticmethod
    def _suggest(name: str, names: list[str]) -> str:
        close = difflib.get_close_matches(name, names, n=1, cutoff=0.6)
        return f"; did you mean {close[0]}?" if close else ""
