"""Bit-blasting of ``adlne.gr1spec.GR1Spec`` formulas to BDDs: exact bounded integers, primes, order.

A variable with domain ``lo..hi`` is stored as the unsigned offset ``v - lo`` in
``ceil(log2(hi - lo + 1))`` bits (a one-value domain needs none). When the domain size is not a
power of two, ``v - lo <= hi - lo`` is conjoined for ``v`` (initial conditions) and ``v'``
(transition relations), so no strategy ever uses a value outside the declared domain.

Variable order, chosen on purpose (``order.variable_blocks``): hub variables first, the others
by FORCE on the formulas' variable sets; integer variables with the same domain that share a
formula form a block whose bits are interleaved by significance; each variable's bits most
significant first, and each bit directly followed by its primed copy (dynamic reordering moves
such pairs together). The interleaving keeps
frame conditions ``x' = x`` and increments ``x' = x + c`` linear in size, and renaming between
a set and its primed copy swaps adjacent levels only.

Integer expressions are two's-complement bit vectors whose width follows from interval
arithmetic, so ``+``, ``-`` and ``*`` by a constant never overflow; comparisons subtract and
read the sign bit. Comparisons of a variable with a constant and equalities of two variables
with the same domain take direct bitwise forms.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping

from adlne.errors import BackendError, UnsupportedError
from adlne.expr import (And, Arith, BoolConst, Cmp, Const, Formula, Iff, Implies, IntExpr, Not, Or,
                        Var, children)
from adlne.gr1spec import GR1Spec
from adlne.limits import Deadline

from planners.bdd.manager import Manager
from .order import variable_blocks


@dataclass(frozen=True)
class BitVar:
    """One game variable and its BDD bits (current and primed, most significant first)."""

    name: str
    lo: int
    hi: int
    is_bool: bool
    is_input: bool
    bits: tuple[str, ...]
    next_bits: tuple[str, ...]

    @property
    def width(self) -> int:
        """Number of bits."""
        return len(self.bits)

    @property
    def exact(self) -> bool:
        """True when every bit pattern is a value of the domain."""
        return self.hi - self.lo + 1 == 1 << self.width

    def slugs_bits(self) -> tuple[str, ...]:
        """Bit names as Slugs writes them, least significant first (``x@0.lo.hi``, ``x@1``, ...)."""
        if self.is_bool:
            return (self.name,)
        return tuple(f"{self.name}@0.{self.lo}.{self.hi}" if k == 0 else f"{self.name}@{k}"
                     for k in range(self.width))


def conjoin(mgr: Manager, items: list[Any]) -> Any:
    """The conjunction of ``items``, as a balanced tree.

    Conjoining one by one costs the size of the growing result at every step (quadratic for
    a frame over every variable, or a transition relation of many actions); pairing the
    operands costs the total size times the depth, ``log2(len(items))``.
    """
    if not items:
        return mgr.true
    while len(items) > 1:
        items = [items[k] & items[k + 1] if k + 1 < len(items) else items[k]
                 for k in range(0, len(items), 2)]
    return items[0]


def disjoin(mgr: Manager, items: list[Any]) -> Any:
    """The disjunction of ``items``, as a balanced tree (see ``conjoin``)."""
    return ~conjoin(mgr, [~u for u in items]) if items else mgr.false


def bit_width(size: int) -> int:
    """Bits needed for ``size`` values (1 value: 0 bits)."""
    return (size - 1).bit_length()


def _signed_width(lo: int, hi: int) -> int:
    """Smallest two's-complement width holding every integer of ``lo..hi``."""
    w = 1
    while not (-(1 << (w - 1)) <= lo and hi <= (1 << (w - 1)) - 1):
        w += 1
    return w


@dataclass
class _Vec:
    """An integer expression: two's-complement bits (least significant first) and its value range."""

    bits: list[Any]
    lo: int
    hi: int


class Encoding:
    """The BDD variables of a specification and the translation of its formulas."""

    def __init__(self, spec: GR1Spec, mgr: Manager, heuristic_order: bool = True,
                 deadline: Deadline | None = None):
        self.spec = spec
        self.mgr = mgr
        variables: list[BitVar] = []
        order: list[str] = []
        input_names = {v.name for v in spec.inputs}
        for block in variable_blocks(spec, heuristic_order, deadline):
            members = []
            for name in block:
                v, is_input = spec.variable(name), name in input_names
                w = bit_width(v.hi - v.lo + 1)
                cur = tuple(f"{v.name}@{k}" for k in reversed(range(w)))
                nxt = tuple(b + "'" for b in cur)
                members.append(BitVar(v.name, v.lo, v.hi, v.is_bool, is_input, cur, nxt))
            variables.extend(members)
            top = max((m.width for m in members), default=0)
            for k in reversed(range(top)):          # bit k of every member, most significant first
                for m in members:
                    if k < m.width:
                        c = m.bits[m.width - 1 - k]
                        order.extend((c, c + "'"))
        mgr.size_for(len(order))
        mgr.declare(order)
        self.order = tuple(order)
        self.vars: dict[str, BitVar] = {v.name: v for v in variables}
        by_name = {v.name: v for v in variables}
        self.inputs = tuple(by_name[v.name] for v in spec.inputs)     # declaration order
        self.outputs = tuple(by_name[v.name] for v in spec.outputs)
        self.cur_inputs = tuple(b for v in self.inputs for b in v.bits)
        self.cur_outputs = tuple(b for v in self.outputs for b in v.bits)
        self.next_inputs = tuple(b for v in self.inputs for b in v.next_bits)
        self.next_outputs = tuple(b for v in self.outputs for b in v.next_bits)
        self.cur_bits = self.cur_inputs + self.cur_outputs
        self.next_bits = self.next_inputs + self.next_outputs
        self.prime_pairs = dict(zip(self.cur_bits, self.next_bits))
        self.unprime_names = dict(zip(self.next_bits, self.cur_bits))
        self._memo: dict[int, tuple[Any, Any]] = {}
        self._var_vec: dict[tuple[str, bool], _Vec] = {}
        self._atoms: dict[tuple[str, Any, Any], Any] = {}

    # --- domains ---------------------------------------------------------------------------
    def domain(self, v: BitVar, primed: bool) -> Any:
        """``lo <= v <= hi`` (or on ``v'``); TRUE when the domain is a power of two."""
        if v.exact:
            return self.mgr.true
        bits = v.next_bits if primed else v.bits
        return self._ule_const([self.mgr.var(b) for b in reversed(bits)], v.hi - v.lo)

    def domains(self, which: tuple[BitVar, ...], primed: bool) -> Any:
        """The conjunction of the domain constraints of ``which``."""
        u = self.mgr.true
        for v in which:
            u &= self.domain(v, primed)
        return u

    # --- values ----------------------------------------------------------------------------
    def cube(self, values: Mapping[str, int], primed: bool = False) -> dict[str, bool]:
        """Bit assignment of the given variable values (current or primed bits)."""
        out: dict[str, bool] = {}
        for name, value in values.items():
            v = self.vars[name]
            off = int(value) - v.lo
            if not 0 <= off <= v.hi - v.lo:
                raise ValueError(f"{name} = {value} is outside {v.lo}..{v.hi}")
            bits = v.next_bits if primed else v.bits
            w = len(bits)
            for k, b in enumerate(bits):
                out[b] = bool((off >> (w - 1 - k)) & 1)
        return out

    def decode(self, assignment: Mapping[str, bool], which: tuple[BitVar, ...],
               primed: bool = False) -> dict[str, int]:
        """Variable values from a bit assignment."""
        out: dict[str, int] = {}
        for v in which:
            off = 0
            for b in (v.next_bits if primed else v.bits):
                off = (off << 1) | int(bool(assignment[b]))
            out[v.name] = v.lo + off
        return out

    # --- formulas --------------------------------------------------------------------------
    def formula(self, f: Formula, deadline: Deadline | None = None) -> Any:
        """The BDD of a formula over current and next values (iterative: deep trees are fine)."""
        memo = self._memo
        stack: list[tuple[Any, bool]] = [(f, False)]
        steps = 0
        while stack:
            steps += 1
            if deadline is not None and steps % 1024 == 0:
                deadline.check("gr1 encoding")
            node, expanded = stack.pop()
            if id(node) in memo:
                continue
            if isinstance(node, (Not, And, Or, Implies, Iff)) and not expanded:
                stack.append((node, True))
                stack.extend((c, False) for c in children(node) if id(c) not in memo)
                continue
            memo[id(node)] = (node, self._node(node))
        return memo[id(f)][1]

    def clear_cache(self) -> None:
        """Forget the BDDs of sub-formulas (they keep nodes alive)."""
        self._memo.clear()
        self._var_vec.clear()
        self._atoms.clear()

    def _sub(self, node: Any) -> Any:
        return self._memo[id(node)][1]

    def _node(self, node: Any) -> Any:
        mgr = self.mgr
        if isinstance(node, BoolConst):
            return mgr.true if node.value else mgr.false
        if isinstance(node, Var):
            v = self._lookup(node.name)
            if not v.is_bool and not (v.lo == 0 and v.hi == 1):
                raise BackendError(f"integer variable {node.name} ({v.lo}..{v.hi}) used as a formula")
            if v.width == 0:
                return mgr.true if v.lo else mgr.false
            return mgr.var((v.next_bits if node.primed else v.bits)[0])
        if isinstance(node, Not):
            return ~self._sub(node.arg)
        if isinstance(node, And):
            return conjoin(mgr, [self._sub(a) for a in node.args])
        if isinstance(node, Or):
            return disjoin(mgr, [self._sub(a) for a in node.args])
        if isinstance(node, Implies):
            return ~self._sub(node.left) | self._sub(node.right)
        if isinstance(node, Iff):
            return self._sub(node.left).equiv(self._sub(node.right))
        if isinstance(node, Cmp):
            if isinstance(node.left, (Var, Const)) and isinstance(node.right, (Var, Const)):
                key = (node.op, node.left, node.right)   # frames repeat `x' = x` once per action
                u = self._atoms.get(key)
                if u is None:
                    u = self._atoms[key] = self._cmp(node)
                return u
            return self._cmp(node)
        raise BackendError(f"not a formula: {node!r}")

    def _lookup(self, name: str) -> BitVar:
        try:
            return self.vars[name]
        except KeyError:
            raise BackendError(f"unknown variable {name!r} in the specification") from None

    # --- comparisons -----------------------------------------------------------------------
    def _cmp(self, node: Cmp) -> Any:
        op, left, right = node.op, node.left, node.right
        if isinstance(left, Const) and isinstance(right, Var):
            op, left, right = _FLIP[op], right, left
        if isinstance(left, Var) and isinstance(right, Const):
            return self._var_const(op, left, right.value)
        if isinstance(left, Var) and isinstance(right, Var) and op in ("=", "!="):
            a, b = self._lookup(left.name), self._lookup(right.name)
            if a.lo == b.lo and a.width == b.width:
                u = self.mgr.true
                for x, y in zip(a.next_bits if left.primed else a.bits,
                                b.next_bits if right.primed else b.bits):
                    u &= self.mgr.var(x).equiv(self.mgr.var(y))
                return u if op == "=" else ~u
        d = self._sub_vec(self._int(left), self._int(right))
        return self._sign_test(op, d)

    def _var_const(self, op: str, var: Var, c: int) -> Any:
        v = self._lookup(var.name)
        bits = [self.mgr.var(b) for b in reversed(v.next_bits if var.primed else v.bits)]
        t = c - v.lo
        top = (1 << v.width) - 1
        if op == "=":
            return self._eq_const(bits, t) if 0 <= t <= top else self.mgr.false
        if op == "!=":
            return ~self._eq_const(bits, t) if 0 <= t <= top else self.mgr.true
        if op == "<":
            return self._ule_const(bits, t - 1) if t > 0 else self.mgr.false
        if op == "<=":
            return self._ule_const(bits, t) if t >= 0 else self.mgr.false
        if op == ">":
            return ~self._ule_const(bits, t) if t >= 0 else self.mgr.true
        if op == ">=":
            return ~self._ule_const(bits, t - 1) if t > 0 else self.mgr.true
        raise BackendError(f"unknown comparison {op!r}")

    def _eq_const(self, bits_lsb: list[Any], t: int) -> Any:
        u = self.mgr.true
        for k, b in enumerate(bits_lsb):
            u &= b if (t >> k) & 1 else ~b
        return u

    def _ule_const(self, bits_lsb: list[Any], t: int) -> Any:
        """Unsigned ``bits <= t``."""
        if t < 0:
            return self.mgr.false
        if t >= (1 << len(bits_lsb)) - 1:
            return self.mgr.true
        u = self.mgr.true
        for k, b in enumerate(bits_lsb):
            u = (~b | u) if (t >> k) & 1 else (~b & u)
        return u

    def _sign_test(self, op: str, d: _Vec) -> Any:
        """Compare ``d`` with 0."""
        t, f = self.mgr.true, self.mgr.false
        zero = t
        for b in d.bits:
            zero &= ~b
        neg = d.bits[-1]
        if d.lo > 0 or d.hi < 0:
            zero = f
        if d.lo >= 0:
            neg = f
        if d.hi < 0:
            neg = t
        if op == "=":
            return zero
        if op == "!=":
            return ~zero
        if op == "<":
            return neg
        if op == "<=":
            return neg | zero
        if op == ">":
            return ~(neg | zero)
        if op == ">=":
            return ~neg
        raise BackendError(f"unknown comparison {op!r}")

    # --- integer vectors -------------------------------------------------------------------
    def _int(self, e: IntExpr) -> _Vec:
        if isinstance(e, Const):
            return self._const(e.value)
        if isinstance(e, BoolConst):
            return self._const(int(e.value))
        if isinstance(e, Var):
            key = (e.name, e.primed)
            if key not in self._var_vec:
                v = self._lookup(e.name)
                bits = [self.mgr.var(b) for b in reversed(v.next_bits if e.primed else v.bits)]
                raw = _Vec(bits + [self.mgr.false], 0, (1 << v.width) - 1)
                self._var_vec[key] = self._add(raw, self._const(v.lo)) if v.lo else raw
            return self._var_vec[key]
        if isinstance(e, Arith):
            a, b = self._int(e.left), self._int(e.right)
            if e.op == "+":
                return self._add(a, b)
            if e.op == "-":
                return self._sub_vec(a, b)
            if e.op == "*":
                if b.lo == b.hi:
                    return self._mul_const(a, b.lo)
                if a.lo == a.hi:
                    return self._mul_const(b, a.lo)
                raise UnsupportedError("multiplication of two variables cannot be bit-blasted here "
                                       "(one side of * must be a constant)")
        raise BackendError(f"not an integer expression: {e!r}")

    def _const(self, c: int) -> _Vec:
        w = _signed_width(c, c)
        return _Vec([self.mgr.true if (c >> k) & 1 else self.mgr.false for k in range(w)], c, c)

    @staticmethod
    def _extend(a: _Vec, w: int) -> list[Any]:
        return a.bits + [a.bits[-1]] * (w - len(a.bits))

    def _ripple(self, xs: list[Any], ys: list[Any], carry: Any) -> list[Any]:
        """Sum of two equal-width bit lists modulo ``2**width``."""
        xor = self.mgr.xor
        out = []
        for x, y in zip(xs, ys):
            half = xor(x, y)
            out.append(xor(half, carry))
            carry = (x & y) | (carry & half)
        return out

    def _add(self, a: _Vec, b: _Vec) -> _Vec:
        lo, hi = a.lo + b.lo, a.hi + b.hi
        if lo == hi:
            return self._const(lo)
        w = max(_signed_width(lo, hi), len(a.bits), len(b.bits))
        return _Vec(self._ripple(self._extend(a, w), self._extend(b, w), self.mgr.false), lo, hi)

    def _sub_vec(self, a: _Vec, b: _Vec) -> _Vec:
        lo, hi = a.lo - b.hi, a.hi - b.lo
        if lo == hi:
            return self._const(lo)
        w = max(_signed_width(lo, hi), len(a.bits), len(b.bits))
        ys = [~y for y in self._extend(b, w)]
        return _Vec(self._ripple(self._extend(a, w), ys, self.mgr.true), lo, hi)

    def _mul_const(self, a: _Vec, k: int) -> _Vec:
        """``a * k`` by shifts and adds, modulo a width where every partial sum fits."""
        lo, hi = sorted((a.lo * k, a.hi * k))
        if lo == hi:
            return self._const(lo)
        m = abs(k)
        bound = max(abs(a.lo), abs(a.hi)) * m
        w = max(_signed_width(-bound, bound), len(a.bits))
        xs = self._extend(a, w)
        acc = [self.mgr.false] * w
        for s in range(m.bit_length()):
            if (m >> s) & 1:
                acc = self._ripple(acc, [self.mgr.false] * s + xs[: w - s], self.mgr.false)
        if k < 0:
            acc = self._ripple([self.mgr.false] * w, [~x for x in acc], self.mgr.true)
        return _Vec(acc, lo, hi)


_FLIP = {"=": "=", "!=": "!=", "<": ">", "<=": ">=", ">": "<", ">=": "<="}
