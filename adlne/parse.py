"""ADLnE text to an abstract syntax tree with source positions (grammar in ``grammar.lark``).

The tree's nodes are in ``adlne.syntax`` (re-exported here).

The AST is untyped and unresolved: names are not looked up, constants are not folded and
quantifiers are not expanded; ``adlne.load`` does all of that. Syntax errors become a
``LoadError`` whose diagnostic says, in words, what was expected.
"""

from __future__ import annotations

import gc
import os
import sys
from contextlib import contextmanager
from dataclasses import dataclass
from functools import cache
from typing import TYPE_CHECKING, Any, Callable, Iterator

from .errors import Diagnostic, LoadError
from .lalr_standalone import parse_within
from .limits import Deadline
from .model import Pos
from .syntax import (ActionStmt, AgentDecl, Bin, Binding, Bool, ClauseE, ClauseList,  # noqa: F401
                     CondStmt, ConstDecl, Document, DomainDecl, DSet, Expr, Group, InitStmt, Neg,
                     NotE, Num, PenaltyStmt, Quant, RangeE, Ref, Section, SetE, Stmt, SuchThat,
                     VarDecl)

if TYPE_CHECKING:   # the parser is lark's standalone module of the grammar, or lark itself (``_parser``)
    import lark
    from lark.exceptions import UnexpectedInput

MAX_DEPTH = 100
"""Deepest nesting of one expression (parentheses, ``!``, quantifiers, ``->``) that is read; deeper is refused."""
CHAIN = 32
"""Chains of one associative operator longer than this are regrouped as balanced trees."""

# ---------------------------------------------------------------------------------------------
# parsing


def _parser() -> Any:
    """The LALR parser (``_parsing``)."""
    return _parsing()[0]


def _errors() -> Any:
    """The namespace of the parser's exception classes (the standalone module, or ``lark.exceptions``)."""
    return _parsing()[1]


@cache
def _parsing() -> tuple[Any, Any]:
    """The LALR parser and its exception classes: lark's standalone module of the grammar, else lark.

    ``adlne.lalr_standalone`` makes the module once per user cache folder, so a process does not
    import lark at all (about 30 ms); where it cannot, lark's own parser is built once per user
    and lark version and then loaded from a cache file (``$XDG_CACHE_HOME/planners`` or
    ``~/.cache/planners``; lark checks the grammar's hash, so an edited grammar is rebuilt), and
    where no cache folder can be written (a read-only home) it is built each time. Trees and
    tokens are told apart as tokens are ``str`` in both (``_is_token``).
    """
    from .lalr_standalone import standalone

    module = standalone(_grammar(), "adlne", propagate_positions=False, maybe_placeholders=True)
    if module is not None:
        return module.Lark_StandAlone(), module
    import lark.exceptions

    return _lark_parser(), lark.exceptions


@cache
def _grammar() -> str:
    """The grammar's text (the package file beside this module; ``importlib.resources`` costs imports)."""
    with open(os.path.join(os.path.dirname(os.path.abspath(__file__)), "grammar.lark"), encoding="utf-8") as f:
        return f.read()


@cache
def _lark_parser() -> Any:
    """lark's own parser of the grammar (tables cached in ``_cache_file``)."""
    import lark

    text = _grammar()
    options = dict(parser="lalr", lexer="contextual", propagate_positions=False, maybe_placeholders=True)
    where = _cache_file(text)
    if where is not None:
        try:
            return lark.Lark(text, cache=where, **options)
        except OSError:
            pass
    return lark.Lark(text, **options)


def _is_token(item: Any) -> bool:
    """A token (lark's ``Token`` is a ``str``), not a tree or a placeholder's None."""
    return isinstance(item, str)


def _first_token(tree: Any) -> Any:
    """The first token under ``tree`` in source order (None: it has none), without recursion."""
    stack = [tree]
    while stack:
        node = stack.pop()
        if node is None:
            continue
        if _is_token(node):
            return node
        stack.extend(reversed(node.children))
    return None


def _is_tree(item: Any) -> bool:
    """A tree: neither a token nor a placeholder's None."""
    return item is not None and not isinstance(item, str)


def _cache_file(grammar: str) -> str | None:
    """Where the parser tables are cached (None: no writable cache folder)."""
    from .lalr_standalone import cache_folder

    folder = cache_folder()
    if folder is None:
        return None
    import hashlib

    import lark

    key = hashlib.sha256((grammar + lark.__version__ + sys.version).encode()).hexdigest()[:16]
    return os.path.join(folder, f"adlne-grammar-{key}.lark-cache")


def parse_text(text: str, file: str = "<text>", deadline: Deadline | None = None) -> Document:
    """Parse ADLnE source text; raise ``LoadError`` on a syntax error (``deadline``: checked while
    it reads). ``adlne.fastparse`` reads well-formed files; whatever it gives up on, lark reads
    (``parse_text_lark``: its errors, its collapsing of deep nesting)."""
    text = _unmarked(text)
    lines = tuple(text.splitlines())
    from .fastparse import Fallback, parse_fast

    try:
        return parse_fast(text, file, lines, deadline)
    except Fallback:
        return _lark_document(text, file, lines, deadline)


def parse_text_lark(text: str, file: str = "<text>", deadline: Deadline | None = None) -> Document:
    """``parse_text`` by lark's parser and ``_Builder`` only (what ``adlne.fastparse`` falls back to)."""
    text = _unmarked(text)
    return _lark_document(text, file, tuple(text.splitlines()), deadline)


def _unmarked(text: str) -> str:
    """The text without one leading UTF-8 byte order mark (it is not part of the text)."""
    return text[1:] if text.startswith("\ufeff") else text


def _lark_document(text: str, file: str, lines: tuple[str, ...], deadline: Deadline | None) -> Document:
    """lark's parse tree of ``text`` built into the document, or its syntax error as a ``LoadError``."""
    with collector_paused():
        try:
            tree = parse_within(_parser(), text, deadline, "loading: parsing")
        except _errors().UnexpectedInput as e:
            raise LoadError(_syntax_diagnostic(e, text, file, lines)) from None
        return Document(tuple(_Builder(file, lines).statements(tree)), file, lines)


@contextmanager
def collector_paused() -> Iterator[None]:
    """Python's cyclic garbage collector off while a syntax tree is built: the trees hold no
    cycles, and the collector's passes over their growing number of objects were about half of
    the parse (docs/performance/parse.md); it is on again after, as it was."""
    collecting = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if collecting:
            gc.enable()


_OPS = {"≠": "!=", "≤": "<=", "≥": ">=", "∧": "&", "∨": "|", "→": "->", "⇒": "->",
        "↔": "<->", "⇔": "<->"}

_WORDS = {
    "NAME": "a name", "INT": "an integer", "CMPOP": "a comparison", "EQ": "'='",
    "IFF": "'<->'", "IMP": "'->'", "OR": "'|'", "AND": "'&'", "NOT": "'!'", "PLUS": "'+'",
    "MINUS": "'-'", "STAR": "'*'", "DOTDOT": "'..'", "BACKSLASH": "'\\'", "PRIME": "\"'\"",
    "LPAR": "'('", "LBRACE": "'{'", "ST": "'s.t.'", "FORALL": "'forall'", "EXISTS": "'exists'",
    "IN": "'in'", "TRUE": "'TRUE'", "FALSE": "'FALSE'", "BOOL": "'bool'", "ACTION": "'Action'",
    "PRECOND": "'PRECOND:'", "EFFECT": "'EFFECT:'", "COST": "'COST:'", "DOMAIN": "'domain'",
    "CONST": "'const'", "VAR": "'var'", "INPUT": "'input'", "AGENT": "'agent'",
    "INIT": "'Init'", "GOAL": "'Goal'", "FAIRNESS": "'Fairness'", "GUARANTEE": "'Guarantee'",
    "ASSUME": "'Assume'", "PENALTY": "'Penalty'", "$END": "the end of the file",
}
_EXPR_START = {"NAME", "INT", "LPAR", "NOT", "MINUS", "TRUE", "FALSE", "FORALL", "EXISTS"}
_OPERATORS = {"IFF", "IMP", "OR", "AND", "CMPOP", "EQ", "PLUS", "MINUS", "STAR", "PRIME", "LSQB"}
_STATEMENTS = {"DOMAIN", "CONST", "VAR", "INPUT", "AGENT", "INIT", "ACTION", "GOAL", "FAIRNESS",
               "GUARANTEE", "ASSUME", "PENALTY"}


def _word(name: str) -> str:
    if name in _WORDS:
        return _WORDS[name]
    try:
        pattern = _parser().get_terminal(name).pattern
    except KeyError:
        return name
    return f"'{pattern.value}'" if pattern.type == "str" else name


def expected_words(names: set[str] | frozenset[str]) -> str:
    """Terminal names in words, with the long lists summarised (``an expression``, ...)."""
    names = set(names)
    words: list[str] = []
    if {"NAME", "INT", "LPAR"} <= names:
        names -= _EXPR_START
        words.append("an expression")
    if len(names & _OPERATORS) >= 3:
        names -= _OPERATORS
        words.append("an operator")
    if len(names & _STATEMENTS) >= 3:
        names -= _STATEMENTS
        words.append("a declaration or statement")
    words.extend(sorted({_word(n) for n in names}))
    if len(words) <= 1:
        return "".join(words)
    return ", ".join(words[:-1]) + " or " + words[-1]


def _acceptable(text: str, offset: int) -> set[str]:
    """The terminals the parser accepts after ``text[:offset]`` (empty when it cannot tell)."""
    interactive = _parser().parse_interactive(text[:offset])
    try:
        for _ in interactive.iter_parse():
            pass
        return set(interactive.accepts())
    except _errors().UnexpectedInput:
        return set()


def _syntax_diagnostic(e: UnexpectedInput, text: str, file: str,
                       lines: tuple[str, ...]) -> Diagnostic:
    errors = _errors()
    UnexpectedCharacters, UnexpectedEOF, UnexpectedToken = \
        errors.UnexpectedCharacters, errors.UnexpectedEOF, errors.UnexpectedToken  # noqa: N806
    line, col = getattr(e, "line", 0) or 0, getattr(e, "column", 0) or 0
    at_end = isinstance(e, UnexpectedEOF) or (
        isinstance(e, UnexpectedToken) and e.token.type == "$END")
    offset = len(text) if at_end else (e.pos_in_stream or 0)
    accepted = _acceptable(text, offset)
    if isinstance(e, UnexpectedCharacters):
        message = f"unexpected character {e.char!r}"
        accepted = accepted or set(e.allowed or ())
    elif not at_end:
        assert isinstance(e, UnexpectedToken)
        message = f"unexpected {e.token.value!r}"
        accepted = accepted or set(e.accepts or e.expected)
        line, col = e.token.line, e.token.column
    else:
        message = "unexpected end of file"
        accepted = accepted or set(getattr(e, "expected", None) or ())
        filled = [i for i, text_line in enumerate(lines) if text_line.strip()]
        line = filled[-1] + 1 if filled else 1
        col = len(lines[line - 1].rstrip()) + 1 if filled else 1
    if not at_end and len(accepted) > 1:
        accepted.discard("$END")
    pos = Pos(file, line, col)
    source = lines[line - 1].rstrip() if 0 < line <= len(lines) else ""
    return Diagnostic("error", f"syntax error: {message}", pos, expected_words(accepted), source)


class _Builder:
    """Parse tree to AST."""

    def __init__(self, file: str, lines: tuple[str, ...] = ()):
        self.file = file
        self.lines = lines

    def line(self, pos: Pos) -> str:
        return self.lines[pos.line - 1].rstrip() if 0 < pos.line <= len(self.lines) else ""

    def pos(self, item: lark.Tree | lark.Token) -> Pos:
        """A token's place, or a tree's: that of its first token (what lark's ``propagate_positions``
        puts in ``meta``, found here only for the trees asked about: propagating to every node
        was 60 % of the parse)."""
        if not _is_token(item):
            item = _first_token(item)
            if item is None:
                return Pos(self.file, 0, 0)
        return Pos(self.file, item.line or 0, item.column or 0)

    def statements(self, tree: lark.Tree):
        for child in tree.children:
            yield getattr(self, "s_" + child.data)(child)

    # --- statements ------------------------------------------------------------------------
    def s_domain_decl(self, t):
        return DomainDecl(str(t.children[1]), self.pos(t))

    def s_const_decl(self, t):
        _, name, _, value = t.children
        return ConstDecl(str(name), self.expr(value), self.pos(t), self.pos(name))

    def s_var_decl(self, t):
        kw, name, *rest = t.children
        vtype = rest[-1]
        dims = tuple(self.range(d.children[0]) for d in rest[:-1])
        inner = vtype.children[0]
        typ = None if _is_token(inner) else self.range(inner)
        return VarDecl(kw.lower(), str(name), dims, typ, self.pos(t), self.pos(name))

    def s_agent_decl(self, t):
        _, name, *indices, _, x, y, st = t.children
        index = tuple(self.expr(i.children[0]) for i in indices)
        return AgentDecl(str(name), index, self.expr(x), self.expr(y), self.st(st), self.pos(t))

    def s_init_stmt(self, t):
        return InitStmt(self.clause_list(t.children[1]), self.pos(t))

    def s_cond_stmt(self, t):
        kw, cl, st = t.children
        return CondStmt(kw.type.lower(), self.clause_list(cl), self.st(st), self.pos(t))

    def s_penalty_stmt(self, t):
        _, weight, cl, st = t.children
        return PenaltyStmt(self.expr(weight), self.clause_list(cl), self.st(st), self.pos(t))

    def s_action_stmt(self, t):
        kids = t.children
        name_tree = kids[1]
        name_tok = name_tree.children[0]
        indices = tuple(self.expr(i.children[0]) for i in name_tree.children[1:])
        tag, tag_pos, sections, st = None, None, [], None
        for k in kids[2:]:
            if k is None:
                continue
            if k.data == "tag":
                tag, tag_pos = str(k.children[0]), self.pos(k.children[0])
            elif k.data == "st":
                st = self.st(k)
            elif k.data == "cost":
                sections.append(Section("cost", self.expr(k.children[1]), self.pos(k)))
            elif k.data == "effect":
                fair = k.children[1] is not None            # EFFECT ":" [FAIR] clause_list
                sections.append(Section("effect", self.clause_list(k.children[2]), self.pos(k), fair))
            else:
                sections.append(Section(k.data, self.clause_list(k.children[1]), self.pos(k)))
        return ActionStmt(str(name_tok), indices, tag, tag_pos, tuple(sections), st,
                          self.pos(t), self.pos(name_tok))

    # --- clause lists and s.t. -------------------------------------------------------------
    def clause_list(self, t) -> ClauseList:
        first = t.children[0]
        if _is_token(first) and first.type in ("TRUE", "FALSE"):
            return ClauseList((), self.pos(first), first.type == "TRUE")
        clauses = tuple(self.clause(c) for c in t.children
                        if _is_tree(c) and c.data == "clause")
        return ClauseList(clauses, self.pos(t))

    def clause(self, t) -> ClauseE:
        items = tuple(self.expr(c) for c in t.children[1:] if c is not None)
        return ClauseE(items, self.pos(t.children[0]))

    def st(self, t) -> SuchThat | None:
        if t is None:
            return None
        items = tuple(self.st_item(c) for c in t.children
                      if not (_is_token(c) and c.type == "ST"))
        return SuchThat(items, self.pos(t))

    def st_item(self, t):
        if _is_tree(t) and t.data == "binding":
            return self.binding(t)
        return self.expr(t)

    def binding(self, t, base: int = 0) -> Binding:
        name, _, dset = t.children
        base_set, *rest = [c for c in dset.children
                           if not (_is_token(c) and c.type == "BACKSLASH")]
        minus = tuple(self.set_or_expr(c, base) for c in rest)
        return Binding(str(name), DSet(self.set_or_expr(base_set, base), minus, self.pos(dset)),
                       self.pos(name))

    def set_or_expr(self, t, base: int = 0):
        if _is_tree(t) and t.data == "set":
            return SetE(tuple(self.expr(c, base) for c in t.children[1:]), self.pos(t))
        if _is_tree(t) and t.data == "range":
            return self.range(t, base)
        return self.expr(t, base)

    def range(self, t, base: int = 0) -> RangeE:
        lo, _, hi = t.children
        return RangeE(self.expr(lo, base), self.expr(hi, base), self.pos(t))

    # --- expressions -----------------------------------------------------------------------
    def expr(self, root, base: int = 0) -> Expr:
        """An expression tree, built with an explicit stack (no recursion over its depth).

        Chains of one associative operator (``a | b | ...``, ``a & b & ...``, sums, products)
        longer than ``CHAIN`` operands are regrouped as balanced trees, and long runs of ``!``,
        unary minus or redundant parentheses are collapsed, so a 100,000-term chain is a
        shallow tree; real nesting deeper than ``MAX_DEPTH`` is refused at the node that
        passes it. ``base`` is the depth of the enclosing expression (for a quantifier's range).
        """
        values: list[tuple[Expr, int]] = []
        stack: list[tuple[Any, Any]] = [(root, None)]
        while stack:
            node, plan = stack.pop()
            if plan is None:
                plan = self._plan(node, base)
                if not plan.operands:
                    values.append((plan.make([]), 1))
                    continue
                stack.append((node, plan))
                stack.extend((c, None) for c in reversed(plan.operands))
                continue
            n = len(plan.operands)
            args = values[-n:]
            del values[-n:]
            built, depth = plan.make([a for a, _ in args]), plan.extra + max(d for _, d in args)
            if base + depth > MAX_DEPTH:
                raise self._too_deep(built)
            values.append((built, depth))
        (result, _), = values
        return result

    def _too_deep(self, node: Expr) -> LoadError:
        pos = node.pos
        return LoadError(Diagnostic(
            "error", f"expression nested more than {MAX_DEPTH} levels deep", pos,
            f"at most {MAX_DEPTH} nested levels (parentheses, '!', quantifiers, '->', '<->'); "
            "split the formula or name its parts", self.line(pos)))

    def _plan(self, t, base: int) -> "_Plan":
        """What to build for one parse-tree node: its operand trees and how to combine them."""
        kind = t.data
        if kind == "number":
            return _Plan((), lambda _: Num(int(t.children[0]), self.pos(t.children[0])))
        if kind == "boolean":
            tok = t.children[0]
            return _Plan((), lambda _: Bool(tok.type == "TRUE", self.pos(tok)))
        if kind == "ref":
            return self._plan_ref(t)
        if kind == "paren":
            return self._plan_paren(t)
        if kind in _CHAIN_OF:
            return self._plan_chain(t)
        if kind in ("compare", "implies", "iff"):
            left, op, right = t.children
            sym = _OPS.get(str(op), str(op))
            return _Plan((left, right), lambda a: Bin(sym, a[0], a[1], a[0].pos, self.pos(op)))
        if kind in ("uminus", "not_"):
            return self._plan_unary(t)
        if kind == "quant":
            return self._plan_quant(t, base)
        raise AssertionError(f"unexpected parse tree node {kind}")

    def _plan_ref(self, t) -> "_Plan":
        name, *rest = t.children
        indices = [c.children[0] for c in rest if _is_tree(c) and c.data == "index"]
        prime = next((c for c in rest if _is_token(c) and c.type == "PRIME"), None)
        prime_pos = self.pos(prime) if prime is not None else None
        return _Plan(tuple(indices), lambda a: Ref(str(name), tuple(a), prime is not None,
                                                   self.pos(name), prime_pos))

    def _plan_paren(self, t) -> "_Plan":
        inner = t
        while len(inner.children) == 2 and _is_tree(inner.children[1]) \
                and inner.children[1].data == "paren" and len(inner.children[1].children) == 2:
            inner = inner.children[1]  # ((x)) is (x)
        pos = self.pos(t.children[0])
        return _Plan(tuple(inner.children[1:]), lambda a: Group(tuple(a), pos))

    def _plan_unary(self, t) -> "_Plan":
        kind, count, inner = t.data, 0, t
        while _is_tree(inner) and inner.data == kind:
            count, inner = count + 1, inner.children[1]
        if count > CHAIN:
            count = 2 - count % 2  # !!!x is !x; an even run keeps two, for the type check
        make = NotE if kind == "not_" else Neg
        pos = self.pos(t.children[0])

        def build(a: list[Expr]) -> Expr:
            e = a[0]
            for _ in range(count):
                e = make(e, pos)
            return e

        return _Plan((inner,), build, count)

    def _plan_chain(self, t) -> "_Plan":
        """``a OP b OP c ...`` for one associative operator class, collected along the left spine."""
        cls = _CHAIN_OF[t.data](str(t.children[1]))
        rights, ops, node = [], [], t
        while _is_tree(node) and node.data in _CHAIN_OF \
                and _CHAIN_OF[node.data](str(node.children[1])) == cls:
            left, op, right = node.children
            rights.append(right)
            ops.append(op)
            node = left
        operands = (node, *reversed(rights))
        ops.reverse()
        syms = [_OPS.get(str(o), str(o)) for o in ops]
        op_pos = [self.pos(o) for o in ops]
        if len(operands) <= CHAIN:
            def left_deep(a: list[Expr]) -> Expr:
                e = a[0]
                for sym, p, r in zip(syms, op_pos, a[1:]):
                    e = Bin(sym, e, r, e.pos, p)
                return e

            return _Plan(operands, left_deep, len(ops))
        return _Plan(operands, lambda a: _balanced(cls, a, syms, op_pos),
                     2 * max(1, (len(operands) - 1).bit_length()))

    def _plan_quant(self, t, base: int) -> "_Plan":
        kw, *items, body = t.children
        kind = "forall" if kw.type == "FORALL" else "exists"
        bound = {i: self.binding(c, base + 1) for i, c in enumerate(items)
                 if _is_tree(c) and c.data == "binding"}
        exprs = [c for i, c in enumerate(items) if i not in bound]

        def build(a: list[Expr]) -> Expr:
            it = iter(a[:-1])
            built = tuple(bound[i] if i in bound else next(it) for i in range(len(items)))
            return Quant(kind, built, a[-1], self.pos(kw))

        return _Plan((*exprs, body), build)


@dataclass(frozen=True)
class _Plan:
    """How one expression node is built: its operand parse trees, a combiner, and its own depth."""

    operands: tuple[Any, ...]
    make: Callable[[list[Expr]], Expr]
    extra: int = 1


def _chain_class(kind: str) -> Callable[[str], str]:
    return lambda op: "mul" if op == "*" else "add" if op in ("+", "-") else kind


_CHAIN_OF = {"and_": _chain_class("and"), "or_": _chain_class("or"), "arith": _chain_class("arith")}


def _balanced(cls: str, terms: list[Expr], syms: list[str], op_pos: list[Pos]) -> Expr:
    """A long chain as a balanced tree with the same meaning (a sum: positive terms minus the others)."""
    if cls == "add":
        plus = [terms[0]] + [t for s, t in zip(syms, terms[1:]) if s == "+"]
        minus = [t for s, t in zip(syms, terms[1:]) if s == "-"]
        total = _tree("+", plus, op_pos[0])
        if not minus:
            return total
        return Bin("-", total, _tree("+", minus, op_pos[0]), total.pos, op_pos[0])
    return _tree(syms[0], terms, op_pos[0])


def _tree(sym: str, terms: list[Expr], op_pos: Pos) -> Expr:
    """``t1 SYM t2 SYM ...`` as a balanced tree, built bottom-up without recursion."""
    level = list(terms)
    while len(level) > 1:
        paired = [Bin(sym, level[i], level[i + 1], level[i].pos, op_pos)
                  for i in range(0, len(level) - 1, 2)]
        if len(level) % 2:
            paired.append(level[-1])
        level = paired
    return level[0]
