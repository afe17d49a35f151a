"""PDDL text to the syntax tree of ``ast.py`` with the lark grammar ``grammar.lark`` (LALR).

Keywords are case-insensitive and every name is lower-cased, as PDDL prescribes. Syntax errors
become ``LoadError`` diagnostics with file, line, column and the tokens that were expected.
"""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path

from lark import Lark, Token, Tree
from lark.exceptions import UnexpectedCharacters, UnexpectedEOF, UnexpectedInput, UnexpectedToken

from ..errors import Diagnostic, LoadError
from ..model import Pos
from . import ast as A

GRAMMAR = Path(__file__).with_name("grammar.lark")

_KEYWORDS = {"DEFINE", "DOMAIN", "PROBLEM", "AND", "OR", "NOT", "IMPLY", "EXISTS", "FORALL", "WHEN",
             "ONEOF", "EITHER", "PREFERENCE", "PROBABILISTIC", "EQUALS"}
_READABLE = {"LPAR": "(", "RPAR": ")", "NAME": "a name", "VARIABLE": "a ?variable",
             "REQUIREMENT": "a :requirement", "NUMBER": "a number", "MINUS": "-", "$END": "end of file"}


@lru_cache(maxsize=1)
def _parser() -> Lark:
    return Lark(GRAMMAR.read_text(encoding="utf-8"), parser="lalr",
                start=["start_domain", "start_problem"], propagate_positions=True,
                maybe_placeholders=False)


def parse_domain(text: str, file: str = "<memory>") -> A.Domain:
    """Parse a domain file's text."""
    _check_kind(text, file, "domain")
    return _Builder(file).domain(_parse(text, file, "start_domain"))


def parse_problem(text: str, file: str = "<memory>") -> A.Problem:
    """Parse a problem file's text."""
    _check_kind(text, file, "problem")
    return _Builder(file).problem(_parse(text, file, "start_problem"))


def file_kind(text: str) -> str | None:
    """``domain`` or ``problem`` from the head ``(define (domain|problem ...``, None if neither."""
    stripped = "\n".join(line.split(";", 1)[0] for line in text.splitlines()[:200])
    head = "".join(stripped.split()).lower()
    if head.startswith("(define(domain"):
        return "domain"
    if head.startswith("(define(problem"):
        return "problem"
    return None


def _check_kind(text: str, file: str, want: str) -> None:
    kind = file_kind(text)
    if kind is not None and kind != want:
        raise LoadError.at(Pos(file, 1, 1), f"this is a PDDL {kind} file, where a {want} file was expected",
                           "the domain file first, then the problem file")


def _parse(text: str, file: str, start: str) -> Tree:
    try:
        return _parser().parse(text, start=start)
    except UnexpectedInput as exc:
        raise LoadError(_syntax_diagnostic(exc, text, file)) from None


def _syntax_diagnostic(exc: UnexpectedInput, text: str, file: str) -> Diagnostic:
    line, col = max(getattr(exc, "line", 1) or 1, 1), max(getattr(exc, "column", 1) or 1, 1)
    if isinstance(exc, UnexpectedToken) and exc.token.type == "$END":
        msg = "syntax error: unexpected end of file (a parenthesis is not closed)"
        expected = _expected(exc.expected)
        lines = text.splitlines() or [""]
        line, col = len(lines), len(lines[-1]) + 1
    elif isinstance(exc, UnexpectedToken):
        msg = f"syntax error: unexpected {exc.token.value!r}"
        expected = _expected(exc.expected)
    elif isinstance(exc, UnexpectedCharacters):
        ch = text[exc.pos_in_stream] if 0 <= exc.pos_in_stream < len(text) else "?"
        msg = f"syntax error: unexpected character {ch!r}"
        expected = _expected(exc.allowed or set())
    elif isinstance(exc, UnexpectedEOF):
        msg = "syntax error: unexpected end of file (a parenthesis is not closed)"
        expected = _expected(exc.expected)
        lines = text.splitlines() or [""]
        line, col = len(lines), len(lines[-1]) + 1
    else:  # pragma: no cover - lark has no other kinds
        msg, expected = f"syntax error: {exc}", ""
    src = text.splitlines()[line - 1] if 0 < line <= len(text.splitlines()) else ""
    return Diagnostic("error", msg, Pos(file, line, col), expected, src.rstrip())


def _expected(names) -> str:
    out = set()
    terminals = {t.name: t for t in _parser().terminals}
    for n in names:
        if n in _READABLE:
            out.add(_READABLE[n])
        elif n.startswith("_K_"):
            out.add(repr(":" + n[3:].lower().replace("_", "-")))
        elif n in _KEYWORDS:
            out.add(repr(n.lower()))
        elif n in terminals and terminals[n].pattern.type == "str":
            out.add(repr(terminals[n].pattern.value))
        else:
            out.add(n.lower())
    return "one of " + ", ".join(sorted(out)) if len(out) > 1 else ", ".join(out)


class _Builder:
    """Walks the lark tree of one file into ``ast`` nodes."""

    def __init__(self, file: str):
        self.file = file

    # --- helpers ---------------------------------------------------------------------------
    def pos(self, node: Tree | Token) -> Pos:
        if isinstance(node, Token):
            return Pos(self.file, node.line or 0, node.column or 0)
        meta = node.meta
        return Pos(self.file, getattr(meta, "line", 0), getattr(meta, "column", 0))

    @staticmethod
    def name(tok: Token) -> str:
        return str(tok).lower()

    def typed_list(self, items: list[Tree], default: str = "object") -> tuple[A.Typed, ...]:
        """Group ``a b - t c`` into typed names; names after the last ``- t`` get ``default``."""
        out: list[A.Typed] = []
        pending: list[Token] = []
        for item in items:
            child = item.children[0]
            if isinstance(child, Tree) and child.data in ("type_name", "type_either"):
                types, tpos = self.type_of(child)
                out.extend(A.Typed(self.name(t), types, self.pos(t), tpos) for t in pending)
                pending = []
            else:
                pending.append(child)
        out.extend(A.Typed(self.name(t), (default,), self.pos(t), self.pos(t)) for t in pending)
        return tuple(out)

    def type_of(self, node: Tree) -> tuple[tuple[str, ...], Pos]:
        toks = [c for c in node.children if isinstance(c, Token) and c.type == "NAME"]
        return tuple(self.name(t) for t in toks), self.pos(toks[0])

    # --- files -----------------------------------------------------------------------------
    def domain(self, tree: Tree) -> A.Domain:
        name_tok = tree.children[2]
        reqs: list[str] = []
        types: tuple[A.Typed, ...] = ()
        consts: tuple[A.Typed, ...] = ()
        preds: list[A.Predicate] = []
        actions: list[A.ActionSchema] = []
        unsupported: list[A.Unsupported] = []
        has_types = False
        for item in tree.children[3:]:
            kind = item.data
            if kind == "requirements":
                reqs.extend(self.name(t) for t in item.children)
            elif kind == "types":
                types += self.typed_list(item.children)
                has_types = True
            elif kind == "constants":
                consts += self.typed_list(item.children)
            elif kind == "predicates":
                for sk in item.children:
                    preds.append(A.Predicate(self.name(sk.children[0]), self.typed_list(sk.children[1:]),
                                             self.pos(sk.children[0])))
            elif kind == "action":
                actions.append(self.action(item))
            elif kind == "unsupported_section":
                unsupported.append(self.section(item))
        return A.Domain(self.name(name_tok), tuple(reqs), types, consts, tuple(preds), tuple(actions),
                        tuple(unsupported), has_types, self.file, self.pos(name_tok))

    def problem(self, tree: Tree) -> A.Problem:
        name_tok = tree.children[2]
        domain_name, domain_pos = "", self.pos(name_tok)
        objects: tuple[A.Typed, ...] = ()
        init: list[A.Atom] = []
        goal: A.GD | None = None
        reqs: list[str] = []
        unsupported: list[A.Unsupported] = []
        init_pos = goal_pos = self.pos(tree)
        for item in tree.children[3:]:
            kind = item.data
            if kind == "problem_domain":
                domain_name, domain_pos = self.name(item.children[0]), self.pos(item.children[0])
            elif kind == "requirements":
                reqs.extend(self.name(t) for t in item.children)
            elif kind == "objects":
                objects += self.typed_list(item.children)
            elif kind == "init":
                init_pos = self.pos(item)
                for el in item.children:
                    if el.data == "atom":
                        init.append(self.atom(el))
                    elif el.data == "init_numeric":
                        unsupported.append(A.Unsupported("numeric fluents (an `(= ...)` fact in :init)",
                                                         self.pos(el)))
                    # (not ATOM) in :init states what the closed world already says
            elif kind == "goal":
                goal, goal_pos = self.gd(item.children[0]), self.pos(item)
            elif kind == "unsupported_section":
                unsupported.append(self.section(item))
        return A.Problem(self.name(name_tok), domain_name, objects, tuple(init), goal, tuple(unsupported),
                         tuple(reqs), self.file, self.pos(name_tok), domain_pos, init_pos, goal_pos)

    def section(self, item: Tree) -> A.Unsupported:
        tok = item.children[0]
        what = {":functions": "numeric fluents (:functions)", ":derived": "derived predicates (:derived)",
                ":durative-action": "durative actions (:durative-action)",
                ":constraints": "state-trajectory constraints (:constraints)",
                ":metric": "plan metrics (:metric)", ":length": "length constraints (:length)",
                ":timed-initial-literals": "timed initial literals"}.get(self.name(tok), f"{self.name(tok)} sections")
        return A.Unsupported(what, self.pos(tok))

    def action(self, node: Tree) -> A.ActionSchema:
        name_tok = node.children[0]
        params: tuple[A.Typed, ...] = ()
        pre: A.GD | None = None
        eff: A.Effect | None = None
        for field_ in node.children[1:]:
            if field_.data == "parameters":
                params = self.typed_list(field_.children)
            elif field_.data == "precondition":
                body = field_.children[0]
                pre = None if body.data == "empty" else self.gd(body)
            elif field_.data == "effect":
                body = field_.children[0]
                eff = None if body.data == "empty" else self.effect(body)
        return A.ActionSchema(self.name(name_tok), params, pre, eff, self.pos(name_tok))

    # --- formulas --------------------------------------------------------------------------
    def atom(self, node: Tree) -> A.Atom:
        toks = node.children
        return A.Atom(self.name(toks[0]), tuple(self.name(t) for t in toks[1:]), self.pos(toks[0]),
                      tuple(self.pos(t) for t in toks[1:]))

    def gd(self, node: Tree) -> A.GD:
        kind = node.data
        pos = self.pos(node)
        rest = [c for c in node.children if isinstance(c, Tree)]
        if kind == "atom":
            return self.atom(node)
        if kind == "gd_and":
            return A.GAnd(tuple(self.gd(c) for c in rest), pos)
        if kind == "gd_or":
            return A.GOr(tuple(self.gd(c) for c in rest), pos)
        if kind == "gd_not":
            return A.GNot(self.gd(rest[0]), pos)
        if kind == "gd_imply":
            return A.GImply(self.gd(rest[0]), self.gd(rest[1]), pos)
        if kind in ("gd_exists", "gd_forall"):
            params = self.typed_list([c for c in rest if c.data == "var_item"])
            return A.GQuant("exists" if kind == "gd_exists" else "forall", params, self.gd(rest[-1]), pos)
        if kind == "gd_equal":
            args = node.children[1:]
            if any(isinstance(a, Tree) for a in args):
                return A.Unsupported("numeric fluents (an `(= ...)` comparison of functions)", pos)
            return A.GEq(self.name(args[0]), self.name(args[1]), pos, tuple(self.pos(a) for a in args))
        if kind == "gd_numeric":
            return A.Unsupported(f"numeric comparisons (`{node.children[0]}`)", pos)
        if kind == "gd_preference":
            return A.Unsupported("preferences", pos)
        raise AssertionError(f"unexpected goal node {kind}")  # the grammar has no other kinds

    def effect(self, node: Tree) -> A.Effect:
        kind = node.data
        pos = self.pos(node)
        rest = [c for c in node.children if isinstance(c, Tree)]
        if kind == "atom":
            return self.atom(node)
        if kind == "eff_and":
            return A.EAnd(tuple(self.effect(c) for c in rest), pos)
        if kind == "eff_not":
            return A.ENot(self.atom(rest[0]), pos)
        if kind == "eff_oneof":
            return A.EOneOf(tuple(self.effect(c) for c in rest), pos)
        if kind == "eff_forall":
            params = self.typed_list([c for c in rest if c.data == "var_item"])
            return A.EForall(params, self.effect(rest[-1]), pos)
        if kind == "eff_when":
            return A.Unsupported("conditional effects (`when`)", pos)
        if kind == "eff_numeric":
            return A.Unsupported(f"numeric effects (`{str(node.children[0]).lower()}`)", pos)
        if kind == "eff_probabilistic":
            return A.Unsupported("probabilistic effects (`probabilistic`; FOND PDDL writes `oneof`)", pos)
        raise AssertionError(f"unexpected effect node {kind}")  # the grammar has no other kinds
