"""A hand-written reader of well-formed ADLnE: lark's syntax tree, 10x faster (docs/performance/parse.md).

``adlne.parse.parse_text`` tries this reader first and falls back to lark's LALR parser and
its tree builder (``adlne.parse``) whenever this one gives up (``Fallback``): on any syntax
error (so every diagnostic is lark's, word for word), on a keyword spelled where a name is
expected (lark's contextual lexer reads ``goal`` as a name where the keyword cannot stand;
this reader does not try to tell), on characters it does not know, on nesting deeper than
``NESTING`` or past ``MAX_DEPTH`` (the builder then reports or collapses it). What it accepts
it builds exactly as ``_Builder`` does from lark's tree (``tests/test_parse_fast.py`` compares
both on the examples, the fixtures and random files): the same nodes, positions (line and
column of a token's first character, lines counted at ``\\n`` as lark does), runs of ``!`` and
unary minus collapsed, ``((x))`` read as ``(x)`` and long chains of one operator balanced.

The tokens are ``adlne.fastlex``'s; the reader is recursive descent, one function per
precedence level.
"""

from __future__ import annotations

import re
from bisect import bisect_left
from typing import Any

from .fastlex import _KEYWORDS, CHECK_EVERY, Fallback, _lex
from .limits import Deadline
from .parse import CHAIN, MAX_DEPTH, _OPS, _balanced, collector_paused
from .pos import Pos
from .syntax import (ActionStmt, AgentDecl, Bin, Binding, Bool, ClauseE, ClauseList, CondStmt,
                     ConstDecl, Document, DomainDecl, DSet, Expr, Group, InitStmt, Neg, NotE, Num,
                     PenaltyStmt, Quant, RangeE, Ref, Section, SetE, SuchThat, VarDecl)

_CONDITIONS = {"GOAL": "goal", "FAIRNESS": "fairness", "GUARANTEE": "guarantee", "ASSUME": "assume"}
NESTING = 40
"""Deepest nesting of parentheses, indices and quantifiers read here (deeper: lark's path, iterative)."""


def parse_fast(text: str, file: str, lines: tuple[str, ...], deadline: Deadline | None = None) -> Document:
    """The document of ``text`` (without a byte order mark), or ``Fallback``."""
    try:
        with collector_paused():
            kinds, values, offsets = _lex(text, deadline)
            statements = _Reader(kinds, values, offsets, text, file, deadline).document()
    except RecursionError:
        raise Fallback("nested too deeply for this reader") from None
    return Document(statements, file, lines)


class _Reader:
    """Recursive descent over the tokens, building ``adlne.syntax`` nodes (and their depths)."""

    def __init__(self, kinds: list[str], values: list[str], offsets: list[int], text: str,
                 file: str, deadline: Deadline | None):
        self.k, self.v, self.o = kinds, values, offsets
        self.i = 0
        self.file = file
        self.newlines = [m.start() for m in re.finditer("\n", text)]
        self.deadline = deadline if deadline is not None and deadline.limited else None
        self.nesting = 0

    # --- tokens ----------------------------------------------------------------------------
    def pos(self, i: int) -> Pos:
        """The place of token ``i``: lark's line (``\\n`` counted) and 1-based column."""
        off = self.o[i]
        n = bisect_left(self.newlines, off)
        return Pos(self.file, n + 1, off - self.newlines[n - 1] if n else off + 1)

    def name_at(self, i: int, keywords: frozenset[str] = frozenset()) -> bool:
        """Whether token ``i`` is a NAME for lark's contextual lexer where its parser state accepts
        NAME and ``keywords``: a keyword's word is a name wherever its keyword cannot stand."""
        kind = self.k[i]
        return kind == "NAME" or (kind in _WORDS and kind not in keywords and self.v[i].isascii())

    def take_name(self) -> int:
        """The index of the next token, which must be a name (where lark accepts no keyword)."""
        i = self.i
        if not self.name_at(i):
            raise Fallback(f"a name expected at token {i}")
        self.i = i + 1
        return i

    def take(self, kind: str) -> int:
        """The index of the next token, which must be ``kind``."""
        i = self.i
        if self.k[i] != kind:
            raise Fallback(f"{kind} expected at token {i}")
        self.i = i + 1
        return i

    def skip(self, kind: str) -> bool:
        """Take the next token if it is ``kind``."""
        if self.k[self.i] == kind:
            self.i += 1
            return True
        return False

    # --- statements ------------------------------------------------------------------------
    def document(self) -> tuple[Any, ...]:
        out = []
        k = self.k
        while k[self.i] != "$END":
            if self.deadline is not None:
                self.deadline.check("loading: parsing")
            kind = k[self.i]
            if kind in _CONDITIONS:
                out.append(self.cond_stmt())
            elif kind == "VAR" or kind == "INPUT":
                out.append(self.var_decl())
            elif kind == "ACTION":
                out.append(self.action_stmt())
            elif kind == "INIT":
                kw = self.take("INIT")
                out.append(InitStmt(self.enclosed_clauses(), self.pos(kw)))
            elif kind == "CONST":
                kw = self.take("CONST")
                name = self.take_name()
                self.take("EQ")
                out.append(ConstDecl(self.v[name], self.expr(), self.pos(kw), self.pos(name)))
            elif kind == "DOMAIN":
                kw = self.take("DOMAIN")
                out.append(DomainDecl(self.v[self.take_name()], self.pos(kw)))
            elif kind == "AGENT":
                out.append(self.agent_decl())
            elif kind == "PENALTY":
                kw = self.take("PENALTY")
                self.take("LPAR")
                weight = self.expr()
                self.take("COMMA")
                cl = self.clause_list()
                self.take("RPAR")
                out.append(PenaltyStmt(weight, cl, self.st(), self.pos(kw)))
            else:
                raise Fallback(f"a statement expected at token {self.i}")
        return tuple(out)

    def enclosed_clauses(self) -> ClauseList:
        """``( clause_list )``."""
        self.take("LPAR")
        cl = self.clause_list()
        self.take("RPAR")
        return cl

    def indices(self) -> tuple[Expr, ...]:
        """``[expr]*``, each read on its own (a declaration's or an action's indices)."""
        out = []
        while self.skip("LSQB"):
            out.append(self.expr())
            self.take("RSQB")
        return tuple(out)

    def cond_stmt(self) -> CondStmt:
        kw = self.i
        self.i += 1
        cl = self.enclosed_clauses()
        return CondStmt(_CONDITIONS[self.k[kw]], cl, self.st(), self.pos(kw))

    def var_decl(self) -> VarDecl:
        kw = self.i
        self.i += 1
        name = self.take_name()
        dims = []
        while self.skip("LSQB"):
            dims.append(self.range())
            self.take("RSQB")
        self.take("COLON")
        typ = None if self.skip("BOOL") else self.range()
        return VarDecl(self.v[kw].lower(), self.v[name], tuple(dims), typ, self.pos(kw), self.pos(name))

    def agent_decl(self) -> AgentDecl:
        kw = self.take("AGENT")
        name = self.take_name()
        indices = self.indices()
        self.take("EQ")
        self.take("LPAR")
        x = self.top_ref()
        self.take("COMMA")
        y = self.top_ref()
        self.take("RPAR")
        return AgentDecl(self.v[name], indices, x, y, self.st(), self.pos(kw))

    def top_ref(self) -> Expr:
        """A ``ref`` read as an expression of its own (``atom`` checks its depth)."""
        if not self.name_at(self.i):
            raise Fallback("a name expected")
        return self.ref(0)[0]

    def action_stmt(self) -> ActionStmt:
        kw = self.take("ACTION")
        self.take("LPAR")
        name = self.take_name()
        indices = self.indices()
        self.take("COMMA")
        tag = tag_pos = None
        if self.k[self.i] not in _SECTIONS and self.name_at(self.i):
            t = self.take_name()
            tag, tag_pos = self.v[t], self.pos(t)
            self.skip("COMMA")
        sections = []
        while True:
            kind = self.k[self.i]
            if kind == "PRECOND":
                s = self.take("PRECOND")
                self.take("COLON")
                sections.append(Section("precond", self.clause_list(), self.pos(s)))
            elif kind == "EFFECT":
                s = self.take("EFFECT")
                self.take("COLON")
                fair = self.skip("FAIR")
                sections.append(Section("effect", self.clause_list(), self.pos(s), fair))
            elif kind == "COST":
                s = self.take("COST")
                self.take("COLON")
                sections.append(Section("cost", self.expr(), self.pos(s)))
                self.skip("COMMA")
            else:
                break
        if not sections:
            raise Fallback("a section expected")
        self.take("RPAR")
        return ActionStmt(self.v[name], indices, tag, tag_pos, tuple(sections), self.st(),
                          self.pos(kw), self.pos(name))

    # --- clause lists and s.t. -------------------------------------------------------------
    def clause_list(self) -> ClauseList:
        k = self.k
        first = self.i
        kind = k[first]
        if kind == "TRUE" or kind == "FALSE":
            self.i += 1
            self.skip("COMMA")
            return ClauseList((), self.pos(first), kind == "TRUE")
        braced = kind == "LBRACE" and k[first + 1] == "LBRACE"
        if braced:
            self.i += 1
        clauses = [self.clause()]
        while k[self.i] == "COMMA":
            self.i += 1
            if k[self.i] != "LBRACE":
                break
            clauses.append(self.clause())
        if braced:
            self.take("RBRACE")
            self.skip("COMMA")
        return ClauseList(tuple(clauses), self.pos(first))

    def clause(self) -> ClauseE:
        brace = self.take("LBRACE")
        items = []
        if self.k[self.i] != "RBRACE":
            items.append(self.expr())
            while self.skip("COMMA"):
                items.append(self.expr())
        self.take("RBRACE")
        return ClauseE(tuple(items), self.pos(brace))

    def st(self) -> SuchThat | None:
        k = self.k
        first = self.i
        if k[first] == "ST":
            self.i += 1
            paren = self.skip("LPAR")
        elif k[first] == "LPAR":
            self.i += 1
            paren = True
        else:
            return None
        start = self.i
        items: list[Any] = [self.binding(0)]
        while self.skip("COMMA"):
            if k[self.i + 1] == "IN" and self.name_at(self.i, _EXPR_KEYWORDS):
                items.append(self.binding(0))
            else:
                items.append(self.expr())
        if paren:
            self.take("RPAR")
        return SuchThat(tuple(items), self.pos(first if k[first] == "ST" else start))

    def binding(self, base: int) -> Binding:
        name = self.take_name()
        self.take("IN")
        start = self.i
        base_set = self.set_e(base) if self.k[start] == "LBRACE" else self.range(base)
        minus = []
        while self.skip("BACKSLASH"):
            minus.append(self.set_e(base) if self.k[self.i] == "LBRACE" else self.expr(base))
        return Binding(self.v[name], DSet(base_set, tuple(minus), self.pos(start)), self.pos(name))

    def set_e(self, base: int) -> SetE:
        brace = self.take("LBRACE")
        items = [self.expr(base)]
        while self.skip("COMMA"):
            items.append(self.expr(base))
        self.take("RBRACE")
        return SetE(tuple(items), self.pos(brace))

    def range(self, base: int = 0) -> RangeE:
        start = self.i
        lo = self.expr(base)
        self.take("DOTDOT")
        return RangeE(lo, self.expr(base), self.pos(start))

    # --- expressions: (node, depth) as the builder counts it; past MAX_DEPTH: Fallback -----
    def expr(self, base: int = 0) -> Expr:
        """One expression read on its own (``_Builder.expr``: depth from 1 at ``base``)."""
        return self.expr_depth(base)[0]

    def expr_depth(self, base: int) -> tuple[Expr, int]:
        """``iff`` (right-associative over ``implies``); a lone name or number in one step."""
        k, i = self.k, self.i
        if k[i + 1] in _ENDS:
            kind = k[i]
            if kind == "NAME":
                self.i = i + 1
                return Ref(self.v[i], (), False, self.pos(i), None), 1
            if kind == "INT" and len(self.v[i]) <= _DIGITS:
                self.i = i + 1
                return Num(int(self.v[i]), self.pos(i)), 1
        left, depth = self.implies(base)
        return self._binary(left, depth, _IFF, self.expr_depth, base)

    def implies(self, base: int) -> tuple[Expr, int]:
        left, depth = self.disj(base)
        return self._binary(left, depth, _IMP, self.implies, base)

    def _binary(self, left: Expr, depth: int, ops: frozenset[str], right: Any,
                base: int) -> tuple[Expr, int]:
        """``left OP right`` when the next token is one of ``ops`` (``right`` reads the right side)."""
        op = self.i
        if self.k[op] not in ops:
            return left, depth
        self.i += 1
        right, rdepth = right(base)
        d = 1 + max(depth, rdepth)
        if base + d > MAX_DEPTH:
            raise Fallback("too deep")
        sym = self.v[op]
        return Bin(_OPS.get(sym, sym), left, right, left.pos, self.pos(op)), d

    def disj(self, base: int) -> tuple[Expr, int]:
        first, depth = self.conj(base)
        return self._operands(first, depth, "OR", "OR", self.conj, "or", base)

    def conj(self, base: int) -> tuple[Expr, int]:
        first, depth = self.neg(base)
        return self._operands(first, depth, "AND", "AND", self.neg, "and", base)

    def sum(self, base: int, first: Expr | None = None, depth: int = 0) -> tuple[Expr, int]:
        first, depth = self.prod(base, first, depth)
        return self._operands(first, depth, "PLUS", "MINUS", self.prod, "add", base)

    def prod(self, base: int, first: Expr | None = None, depth: int = 0) -> tuple[Expr, int]:
        if first is None:
            first, depth = self.unary(base)
        return self._operands(first, depth, "STAR", "STAR", self.unary, "mul", base)

    def _operands(self, first: Expr, depth: int, op: str, other: str, operand: Any, cls: str,
                  base: int) -> tuple[Expr, int]:
        """``first OP operand OP operand ...`` (``OP``: ``op`` or ``other``) as one chain of class ``cls``."""
        k = self.k
        if k[self.i] != op and k[self.i] != other:
            return first, depth
        terms, ops = [first], []
        while k[self.i] == op or k[self.i] == other:
            ops.append(self.i)
            self.i += 1
            term, d = operand(base)
            terms.append(term)
            if d > depth:
                depth = d
            self._tick(ops)
        return self._chain(cls, terms, ops, depth, base)

    def _tick(self, ops: list[int]) -> None:
        """Check a limited deadline every ``CHECK_EVERY`` operands of a chain."""
        if self.deadline is not None and not len(ops) % CHECK_EVERY:
            self.deadline.check("loading: parsing")

    def _chain(self, cls: str, terms: list[Expr], ops: list[int], depth: int,
               base: int) -> tuple[Expr, int]:
        """``_Builder._plan_chain``'s tree: left-deep up to ``CHAIN`` terms, else balanced."""
        v = self.v
        syms = [_OPS.get(v[o], v[o]) for o in ops]
        op_pos = [self.pos(o) for o in ops]
        if len(terms) <= CHAIN:
            depth += len(ops)
            e = terms[0]
            for sym, p, r in zip(syms, op_pos, terms[1:]):
                e = Bin(sym, e, r, e.pos, p)
        else:
            depth += 2 * max(1, (len(terms) - 1).bit_length())
            e = _balanced(cls, terms, syms, op_pos)
        if base + depth > MAX_DEPTH:
            raise Fallback("too deep")
        return e, depth

    def neg(self, base: int) -> tuple[Expr, int]:
        """A run of ``!`` (collapsed as ``_Builder._plan_unary``), a quantifier or a comparison."""
        k = self.k
        kind = k[self.i]
        if kind == "NOT":
            first = self.i
            while k[self.i] == "NOT":
                self.i += 1
            count = self.i - first
            inner, depth = self.quant(base) if k[self.i] in _QUANTIFIERS else self.compare(base)
            return self._run(NotE, count, first, inner, depth, base)
        if kind in _QUANTIFIERS:
            return self.quant(base)
        if kind == "NAME" or self.name_at(self.i, _EXPR_KEYWORDS):   # a reference, maybe compared
            left, depth = self.ref(base)
            if k[self.i] in _ARITHMETIC:
                return self.compare(base, left, depth)
            return left, depth
        return self.compare(base)

    def _run(self, make: Any, count: int, first: int, inner: Expr, depth: int,
             base: int) -> tuple[Expr, int]:
        if count > CHAIN:
            count = 2 - count % 2
        pos = self.pos(first)
        for _ in range(count):
            inner = make(inner, pos)
        depth += count
        if base + depth > MAX_DEPTH:
            raise Fallback("too deep")
        return inner, depth

    def compare(self, base: int, first: Expr | None = None, depth: int = 0) -> tuple[Expr, int]:
        left, depth = self.sum(base, first, depth)
        return self._binary(left, depth, _COMPARISONS, self.sum, base)

    def unary(self, base: int) -> tuple[Expr, int]:
        k = self.k
        if k[self.i] != "MINUS":
            return self.atom(base)
        first = self.i
        while k[self.i] == "MINUS":
            self.i += 1
        count = self.i - first
        inner, depth = self.atom(base)
        return self._run(Neg, count, first, inner, depth, base)

    def quant(self, base: int) -> tuple[Expr, int]:
        """``forall``/``exists``: bindings read on their own at ``base + 1``, conditions and body here."""
        kw = self.i
        self.i += 1
        self._enter()
        items: list[Any] = [self.binding(base + 1)]
        depth = 0
        k = self.k
        while self.skip("COMMA"):
            if k[self.i + 1] == "IN" and self.name_at(self.i, _EXPR_KEYWORDS):
                items.append(self.binding(base + 1))
            else:
                item, d = self.expr_depth(base)
                items.append(item)
                if d > depth:
                    depth = d
        self.take("COLON")
        body, d = self.expr_depth(base)
        self.nesting -= 1
        depth = 1 + max(depth, d)
        if base + depth > MAX_DEPTH:
            raise Fallback("too deep")
        return Quant("forall" if k[kw] == "FORALL" else "exists", tuple(items), body,
                     self.pos(kw)), depth

    def _enter(self) -> None:
        self.nesting += 1
        if self.nesting > NESTING:
            raise Fallback("nested too deeply for this reader")

    def atom(self, base: int) -> tuple[Expr, int]:
        """An atom where lark accepts TRUE and FALSE besides a name (``forall`` is a name here)."""
        i = self.i
        kind = self.k[i]
        if kind == "NAME" or self.name_at(i, _ATOM_KEYWORDS):
            return self.ref(base)
        if kind == "INT":
            if len(self.v[i]) > _DIGITS:
                raise Fallback("an integer too long for int()")
            self.i = i + 1
            return Num(int(self.v[i]), self.pos(i)), 1
        if kind == "TRUE" or kind == "FALSE":
            self.i = i + 1
            return Bool(kind == "TRUE", self.pos(i)), 1
        if kind == "LPAR":
            return self.paren(base)
        raise Fallback(f"an expression expected at token {i}")

    def ref(self, base: int) -> tuple[Expr, int]:
        """``NAME index* PRIME?`` (the current token is the name)."""
        k = self.k
        i = self.i
        self.i = i + 1
        indices, depth = [], 0
        if k[i + 1] == "LSQB":
            self._enter()
            while k[self.i] == "LSQB":
                j = self.i + 1
                if k[j + 1] == "RSQB" and k[j] == "NAME":          # x[X]: a leaf, depth 1
                    indices.append(Ref(self.v[j], (), False, self.pos(j), None))
                    depth = depth or 1
                    self.i = j + 2
                    continue
                self.i = j
                e, d = self.expr_depth(base)
                indices.append(e)
                if d > depth:
                    depth = d
                self.take("RSQB")
            self.nesting -= 1
        prime_pos = None
        if k[self.i] == "PRIME":
            prime_pos = self.pos(self.i)
            self.i += 1
        node = Ref(self.v[i], tuple(indices), prime_pos is not None, self.pos(i), prime_pos)
        if not indices:
            return node, 1
        depth += 1
        if base + depth > MAX_DEPTH:
            raise Fallback("too deep")
        return node, depth

    def paren(self, base: int) -> tuple[Expr, int]:
        """``( expr, ... )`` (the current token is the parenthesis)."""
        i = self.i
        self.i = i + 1
        self._enter()
        items, depth = [], 0
        while True:
            e, d = self.expr_depth(base)
            items.append(e)
            if d > depth:
                depth = d
            if not self.skip("COMMA"):
                break
        self.take("RPAR")
        self.nesting -= 1
        if len(items) == 1 and type(items[0]) is Group and len(items[0].items) == 1:
            return Group(items[0].items, self.pos(i)), depth    # ((x)) is (x): a Group is a parenthesis
        depth += 1
        if base + depth > MAX_DEPTH:
            raise Fallback("too deep")
        return Group(tuple(items), self.pos(i)), depth


_ENDS = frozenset({"RSQB", "COMMA", "RBRACE", "RPAR", "DOTDOT", "COLON"})
"""Tokens that end an expression: a name or number before one is the whole expression."""
_ARITHMETIC = frozenset({"CMPOP", "EQ", "PLUS", "MINUS", "STAR"})
"""Tokens that continue an operand of ``&`` into a comparison, a sum or a product."""
_QUANTIFIERS = frozenset({"FORALL", "EXISTS"})
_IFF, _IMP, _COMPARISONS = frozenset({"IFF"}), frozenset({"IMP"}), frozenset({"CMPOP", "EQ"})
_ATOM_KEYWORDS = frozenset({"TRUE", "FALSE"})
"""The keywords lark's states accept where an atom starts (after ``-``, a comparison, ``+`` or ``*``)."""
_EXPR_KEYWORDS = _ATOM_KEYWORDS | _QUANTIFIERS
"""The keywords lark's states accept where an operand of ``&`` starts (and ``bool`` in a type)."""
_SECTIONS = frozenset({"PRECOND", "EFFECT", "COST"})
_WORDS = frozenset(_KEYWORDS.values())
"""Keywords spelled as words: a name where lark's state does not accept them (``adlne/grammar.lark``)."""
_DIGITS = 4000
"""Longest integer literal read here (``int()`` refuses more than 4300 digits; lark's path reports it)."""
