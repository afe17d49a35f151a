"""Reader of Slugs' ``.structuredslugs`` format into a ``GR1Spec`` (lark, LALR).

As Slugs' ``tools/StructuredSlugsParser/compiler.py`` reads it: ``[INPUT]``/``[OUTPUT]`` declare
Booleans (``x``) and integers (``x:0...11``); every other line is one formula, either already
in Slugs' prefix form (``| ! a b'``) or infix, with Slugs' precedence (low to high: ``<->``,
``->``, ``^``, ``|``, ``&``, unary ``!``/``X``; ``->`` and ``<->`` group to the left) and
comparisons between integer expressions. Beyond Slugs we also accept ``-``, ``*`` by a
constant, and Booleans as 0/1 inside arithmetic. Our own exports add ``#@name``, ``#@offset``
and ``#@action`` comment lines (ignored by Slugs) that restore the original names.
"""

from __future__ import annotations

import os
import re
from functools import lru_cache
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ..errors import LoadError
from ..expr import (FALSE, TRUE, Arith, Cmp, Const, Formula, Iff, Implies, IntExpr, Not, Var,
                    And, Or, has_prime, map_vars, prime, var_refs)
from ..gr1spec import GR1Spec, GR1Variable, Part
from .common import (FORMULA_SECTIONS, READING, VARIABLE_SECTIONS, RawFile, SourceLine, SpecBuilder,
                     split_sections)
from .slugsin_reader import is_prefix_formula, parse_prefix, tokens

if TYPE_CHECKING:   # the infix parser is made at the first infix line (a .slugsin file needs none)
    from ..limits import Deadline
    from lark import Token, Tree
    from lark.exceptions import UnexpectedInput

GRAMMAR = r"""
?start: biimp
?biimp: imp
      | biimp BIIMP imp          -> iff
?imp: xor
    | imp IMP xor                -> implies
?xor: disj
    | xor XOR disj               -> xor
?disj: conj
     | disj OR conj              -> or_
?conj: unary
     | conj AND unary            -> and_
?unary: NOT unary                -> not_
      | (NEXT_X | NEXT_WORD) unary -> next_
      | cmp
?cmp: sum
    | sum CMPOP sum              -> cmp
?sum: prod
    | sum ADDOP prod             -> arith
?prod: neg
     | prod MULOP neg            -> arith
?neg: atom
    | ADDOP neg                  -> negate
?atom: NAME                      -> name
     | INT                       -> number
     | TRUE                      -> true
     | FALSE                     -> false
     | "(" biimp ")"
     | "[" biimp "]"

BIIMP: "<->" | "<-->"
IMP: "->" | "-->"
XOR: "^"
OR: "||" | "|" | "\\/"
AND: "&&" | "&" | "/\\"
NOT: "!" | "~"
NEXT_X: "X"
NEXT_WORD: "next"
CMPOP: "!=" | "<=" | ">=" | "=" | "<" | ">"
ADDOP: "+" | "-"
MULOP: "*"
TRUE: "TRUE"
FALSE: "FALSE"
NAME: /[A-Za-z_@.][A-Za-z0-9_@.]*'?/
INT: /[0-9]+/
%ignore /[ \t\f\r]+/
"""

_READABLE = {
    "NAME": "a variable", "INT": "a number", "LPAR": "'('", "RPAR": "')'", "LSQB": "'['",
    "RSQB": "']'", "CMPOP": "a comparison", "ADDOP": "'+' or '-'", "MULOP": "'*'", "AND": "'&'",
    "OR": "'|'", "IMP": "'->'", "BIIMP": "'<->'", "XOR": "'^'", "NOT": "'!'", "NEXT_X": "'X'", "NEXT_WORD": "'next'",
    "TRUE": "TRUE", "FALSE": "FALSE", "$END": "the end of the line",
}
_DECL = re.compile(r"^([A-Za-z_@.][A-Za-z0-9_@.]*)\s*(?::\s*(-?\d+)\s*\.\.\.\s*(-?\d+))?$")


def _cache_file() -> str | bool:
    """Where lark keeps the built LALR tables between runs: a user cache folder (False: none).

    Building the tables takes a quarter of a second; loading them takes milliseconds. lark
    checks the grammar's hash stored in the file, so a changed grammar is rebuilt. The folder
    is ``$XDG_CACHE_HOME/planners`` (default ``~/.cache/planners``), or ``PLANNERS_CACHE``.
    """
    from adlne.lalr_standalone import cache_folder

    folder = cache_folder()
    if folder is None:
        return False
    return os.path.join(folder, "structuredslugs-lalr.lark-cache")


@lru_cache(maxsize=1)
def _infix() -> tuple[Any, Any]:
    """The infix parser and the namespace of its exception classes.

    lark's standalone module of ``GRAMMAR`` (``adlne.lalr_standalone``: no import of lark after
    the first run), else lark itself with its table cache; both parse the same way.
    """
    from ..lalr_standalone import standalone

    module = standalone(GRAMMAR, "structuredslugs")
    if module is not None:
        return module.Lark_StandAlone(), module
    from lark import exceptions
    return _parser(), exceptions


@lru_cache(maxsize=1)
def _parser() -> Any:
    """lark's parser of ``GRAMMAR``, its tables cached in ``_cache_file()`` (where no standalone module can be made)."""
    from lark import Lark
    return Lark(GRAMMAR, parser="lalr", lexer="contextual", propagate_positions=True, maybe_placeholders=False,
                cache=_cache_file())


class _Typed:
    """A converted sub-tree: a formula (``f``), an integer (``i``) or a Boolean variable (``b``)."""

    __slots__ = ("kind", "node", "col")

    def __init__(self, kind: str, node, col: int):
        self.kind, self.node, self.col = kind, node, col


class _Converter:
    """Parse tree of one line to a typed ``adlne.expr`` tree, with errors at their column."""

    def __init__(self, raw: RawFile, line: SourceLine, variables: dict[str, GR1Variable]):
        self.raw, self.line, self.variables = raw, line, variables
        self.offsets: dict[str, int] = {}

    def fail(self, col: int, message: str, expected: str = "") -> LoadError:
        return self.raw.error(self.line, col - 1, message, expected)

    def formula(self, t: _Typed) -> Formula:
        if t.kind == "i":
            raise self.fail(t.col, "an integer expression stands where a formula is expected",
                            "a formula, e.g. a comparison 'x = 3'")
        return t.node

    def integer(self, t: _Typed) -> IntExpr:
        if t.kind == "f":
            raise self.fail(t.col, "a formula stands where an integer expression is expected",
                            "a number, an integer variable or a sum")
        return t.node

    def convert(self, tree: Tree | Token) -> _Typed:
        """The typed tree of ``tree``, bottom-up with a stack of its own: a generated line may chain
        100,000 operators, and lark's tree of a chain is as deep as the chain (past Python's recursion)."""
        done: list[_Typed] = []
        todo: list[tuple[Any, bool]] = [(tree, False)]
        while todo:
            node, ready = todo.pop()
            subtrees = [k for k in node.children if not isinstance(k, str)]
            if ready or not subtrees:
                args = done[len(done) - len(subtrees):]
                del done[len(done) - len(subtrees):]
                done.append(self._typed(node, iter(args)))
                continue
            todo.append((node, True))
            todo.extend((k, False) for k in reversed(subtrees))
        return done[0]

    def _typed(self, tree: Tree, converted: Any) -> _Typed:
        """One node of the tree, its sub-trees already typed (``converted``, in order)."""
        kind, kids, col = tree.data, tree.children, tree.meta.column
        if kind == "name":
            tok: Token = kids[0]
            primed = tok.endswith("'")
            name = tok[:-1] if primed else str(tok)
            var = self.variables.get(name)
            if var is None:
                raise self.fail(tok.column, f"unknown variable {name!r}",
                                "a variable declared under [INPUT] or [OUTPUT]")
            self.offsets.setdefault(name, tok.column - 1)
            return _Typed("b" if var.is_bool else "i", Var(name, primed), col)
        if kind == "number":
            return _Typed("i", Const(int(kids[0])), col)
        if kind in ("true", "false"):
            return _Typed("f", TRUE if kind == "true" else FALSE, col)
        if kind == "negate":
            op, arg = kids[0], self.integer(next(converted))
            if op == "+":
                return _Typed("i", arg, col)
            return _Typed("i", Const(-arg.value) if isinstance(arg, Const) else Arith("-", Const(0), arg), col)
        if kind == "arith":
            left, op, right = next(converted), str(kids[1]), next(converted)
            l, r = self.integer(left), self.integer(right)
            if op == "*" and var_refs(l) and var_refs(r):
                raise self.fail(kids[1].column, "a product of two variable expressions",
                                "'*' with a constant on one side")
            return _Typed("i", Arith(op, l, r), col)
        if kind == "cmp":
            l, r = self.integer(next(converted)), self.integer(next(converted))
            return _Typed("f", Cmp(str(kids[1]), l, r), col)
        if kind == "not_":
            return _Typed("f", Not(self.formula(next(converted))), col)
        if kind == "next_":
            sub = self.formula(next(converted))
            if has_prime(sub):
                raise self.fail(kids[0].column, "a next operator over a primed variable",
                                "'X' over current-state names only")
            return _Typed("f", prime(sub), col)
        left, right = self.formula(next(converted)), self.formula(next(converted))
        if kind == "and_":
            return _Typed("f", And((left, right)), col)
        if kind == "or_":
            return _Typed("f", Or((left, right)), col)
        if kind == "implies":
            return _Typed("f", Implies(left, right), col)
        if kind == "iff":
            return _Typed("f", Iff(left, right), col)
        if kind == "xor":
            return _Typed("f", Not(Iff(left, right)), col)
        raise AssertionError(f"grammar rule without conversion: {kind}")


def parse_infix(raw: RawFile, line: SourceLine, variables: dict[str, GR1Variable],
                deadline: Deadline | None = None) -> tuple[Formula, list[tuple[Var, int]]]:
    """Parse one infix line; the variables it reads come with their offsets (``deadline``
    checked while lark reads the line)."""
    from ..lalr_standalone import parse_within

    parser, errors = _infix()
    try:
        tree = parse_within(parser, line.text, deadline, READING)
    except errors.UnexpectedInput as e:
        raise _syntax_error(raw, line, e, errors) from None
    conv = _Converter(raw, line, variables)
    formula = conv.formula(conv.convert(tree))
    refs = [(v, conv.offsets.get(v.name, 0)) for v in sorted(var_refs(formula), key=lambda v: (v.name, v.primed))]
    return formula, refs


def _syntax_error(raw: RawFile, line: SourceLine, e: UnexpectedInput, errors: Any) -> LoadError:
    UnexpectedCharacters, UnexpectedEOF, UnexpectedToken = \
        errors.UnexpectedCharacters, errors.UnexpectedEOF, errors.UnexpectedToken  # noqa: N806
    if isinstance(e, UnexpectedCharacters):
        return raw.error(line, e.column - 1, f"unexpected character {line.text[e.column - 1]!r}",
                         "a name, a number, an operator or a parenthesis")
    if isinstance(e, UnexpectedEOF):
        return raw.error(line, len(line.text), "the formula ends early", _expected(e.expected))
    if isinstance(e, UnexpectedToken):
        if e.token.type == "$END":
            return raw.error(line, len(line.text), "the formula ends early", _expected(e.expected))
        return raw.error(line, e.token.column - 1, f"unexpected {str(e.token)!r}", _expected(e.expected))
    return raw.error(line, 0, str(e))  # pragma: no cover


def _expected(names) -> str:
    return "one of " + ", ".join(sorted({_READABLE.get(n, n) for n in names}))


def read_declarations(raw: RawFile, builder: SpecBuilder) -> None:
    """``x`` is a Boolean, ``x:LO...HI`` an integer of that domain."""
    for section in VARIABLE_SECTIONS:
        for line in raw.sections[section]:
            m = _DECL.match(line.text)
            if not m:
                raise raw.error(line, 0, f"bad declaration {line.text!r}",
                                "a Boolean 'name' or an integer 'name:LO...HI'")
            name, lo, hi = m.group(1), m.group(2), m.group(3)
            if lo is None:
                builder.declare(section, line, GR1Variable(name))
                continue
            if int(lo) > int(hi):
                raise raw.error(line, line.text.index(":") + 1, f"empty domain {lo}...{hi} for {name}",
                                "LO <= HI")
            builder.declare(section, line, GR1Variable(name, int(lo), int(hi), is_bool=False))


def read_structuredslugs_text(text: str, file: str = "<text>", deadline: Deadline | None = None) -> GR1Spec:
    """Read ``.structuredslugs`` text into a GR(1) specification (``deadline``: checked per line and
    inside long ones; past it ``TimeLimitExceeded``)."""
    raw = split_sections(text, file)
    builder = SpecBuilder(raw)
    read_declarations(raw, builder)
    variables = builder.variables
    bools = {n for n, v in variables.items() if v.is_bool}
    for section in FORMULA_SECTIONS:
        for line in raw.sections[section]:
            if deadline is not None:
                deadline.check(READING)
            toks = [t for t, _ in tokens(line.text)]
            if is_prefix_formula(toks, lambda n: n in bools):
                formula, refs = parse_prefix(raw, line, variables, deadline=deadline)
            else:
                formula, refs = parse_infix(raw, line, variables, deadline)
            builder.check_scope(section, line, refs)
            builder.add(section, line, formula)
    return apply_annotations(raw, builder.build(Path(file).stem))


def read_structuredslugs(path: str | Path) -> GR1Spec:
    """Read a ``.structuredslugs`` file."""
    p = Path(path)
    return read_structuredslugs_text(p.read_text(encoding="utf-8"), str(p))


def apply_annotations(raw: RawFile, spec: GR1Spec) -> GR1Spec:
    """Undo what our writer did for Slugs: names (``#@name``), shifted domains (``#@offset``), action names."""
    names: dict[str, str] = {}
    offsets: dict[str, int] = {}
    actions: dict[str, dict[int, str]] = {}
    title = spec.name
    declared = {v.name for v in spec.variables}
    for line in raw.annotations:
        words = line.text.split()
        if not words:
            continue
        key, args = words[0], words[1:]
        ok = True
        if key == "name" and len(args) == 2 and args[0] in declared:
            names[args[0]] = args[1]
        elif key == "offset" and len(args) == 2 and args[0] in declared and re.fullmatch(r"-?\d+", args[1]):
            offsets[args[0]] = int(args[1])
        elif key == "action" and len(args) == 3 and args[0] in declared and args[1].isdigit():
            actions.setdefault(args[0], {})[int(args[1])] = args[2]
        elif key == "spec" and len(args) == 1:
            title = args[0]
        else:
            ok = key not in ("name", "offset", "action", "spec")
        if not ok:
            raise raw.error(line, 0, f"bad annotation '#@{line.text}'",
                            "'#@name FILE_NAME NAME', '#@offset NAME INT', "
                            "'#@action OUTPUT NUMBER NAME' or '#@spec NAME'")
    if not (names or offsets or actions) and title == spec.name:
        return spec

    def fix(v: Var):
        node = Var(names.get(v.name, v.name), v.primed)
        k = offsets.get(v.name, 0)
        return Arith("-", node, Const(k)) if k else node

    def var(v: GR1Variable) -> GR1Variable:
        k = offsets.get(v.name, 0)
        return GR1Variable(names.get(v.name, v.name), v.lo + k, v.hi + k, v.is_bool)

    def parts(ps: tuple[Part, ...]) -> tuple[Part, ...]:
        return tuple(Part(map_vars(p.formula, fix), p.origin, p.pos) for p in ps)  # type: ignore[arg-type]

    return GR1Spec(
        tuple(var(v) for v in spec.inputs), tuple(var(v) for v in spec.outputs),
        env_init=parts(spec.env_init), sys_init=parts(spec.sys_init),
        env_trans=parts(spec.env_trans), sys_trans=parts(spec.sys_trans),
        env_liveness=parts(spec.env_liveness), sys_liveness=parts(spec.sys_liveness),
        name=title,
        action_names=tuple((names.get(out, out), tuple(sorted(table.items())))
                           for out, table in actions.items()),
    )
