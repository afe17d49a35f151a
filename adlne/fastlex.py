"""The tokens of ADLnE for ``adlne.fastparse``: lark's terminals (``grammar.lark``), by one regular expression.

White space and comments (lark's ``WS`` and ``COMMENT``) are matched possessively before each
token, so nothing is given back to an unknown character; an empty match ends the text. Each
distinct word is classified once: a keyword's kind (a name where lark's state takes no keyword,
``_Reader.name_at``), ``NAME``, ``INT`` or ``BAD`` (a character lark has no terminal for).
"""

from __future__ import annotations

import re
from itertools import islice

from .limits import Deadline

CHECK_EVERY = 4096
"""Tokens lexed, or operands of one chain read, between two checks of a limited deadline."""

_TOKEN = re.compile(
    r"(?:[ \t\f\r\n]++|#[^\n]*+)*+"                      # lark's WS and COMMENT, never given back
    r"([sS]\.[tT]\.|[A-Za-z_][A-Za-z0-9_]*+|[0-9]++|<->|->|!=|<=|>=|\.\.|[^ \t\f\r\n]|\Z)")

_SYMBOLS = {
    "<->": "IFF", "↔": "IFF", "⇔": "IFF", "->": "IMP", "→": "IMP", "⇒": "IMP",
    "|": "OR", "∨": "OR", "&": "AND", "∧": "AND", "!": "NOT", "¬": "NOT",
    "!=": "CMPOP", "≠": "CMPOP", "<=": "CMPOP", "≤": "CMPOP", ">=": "CMPOP", "≥": "CMPOP",
    "<": "CMPOP", ">": "CMPOP", "=": "EQ", "+": "PLUS", "-": "MINUS", "*": "STAR",
    "..": "DOTDOT", "\\": "BACKSLASH", "∖": "BACKSLASH", "'": "PRIME", "’": "PRIME", "′": "PRIME",
    "s.t.": "ST", "s.T.": "ST", "S.t.": "ST", "S.T.": "ST",
    "(": "LPAR", ")": "RPAR", "{": "LBRACE", "}": "RBRACE", "[": "LSQB", "]": "RSQB",
    ",": "COMMA", ":": "COLON", "∀": "FORALL", "∃": "EXISTS", "∈": "IN", "": "$END",
}
_KEYWORDS = {w: w.upper() for w in (
    "domain", "const", "var", "input", "agent", "bool", "init", "action", "precond", "effect",
    "cost", "fair", "goal", "fairness", "guarantee", "assume", "penalty", "true", "false",
    "forall", "exists", "in")}
_KEYWORDS["effects"] = "EFFECT"


class Fallback(Exception):
    """This reader gives up; lark's parser reads the file (and reports its error, if any)."""


def _kind(value: str) -> str:
    """The terminal of a token that is not a symbol: a keyword, NAME, INT or BAD (unknown)."""
    first = value[0]
    if first.isascii() and (first.isalpha() or first == "_"):
        return _KEYWORDS.get(value.lower(), "NAME")
    if first.isascii() and first.isdigit():
        return "INT"
    return "BAD"


def _lex(text: str, deadline: Deadline | None) -> tuple[list[str], list[str], list[int]]:
    """The tokens' terminals, texts and offsets, ending with ``$END`` (checked against ``deadline``)."""
    values: list[str] = []
    offsets: list[int] = []
    matches = _TOKEN.finditer(text)
    limited = deadline is not None and deadline.limited
    while True:
        chunk = list(islice(matches, CHECK_EVERY))
        if not chunk:
            break
        values += [m[1] for m in chunk]
        offsets += [m.start(1) for m in chunk]
        if limited:
            deadline.check("loading: parsing")
    if not values or values[-1] != "":
        raise Fallback("the text does not end in the end token")
    if len(values) > 1 and values[-2] == "":        # white space at the end: an empty match after it
        del values[-1], offsets[-1]
    known = dict(_SYMBOLS)          # each distinct word classified once

    def classify(value: str) -> str:
        kind = known[value] = _kind(value)
        return kind

    kinds = [known.get(v) or classify(v) for v in values]
    kinds.append("$END")                    # one more: the reader looks one token ahead
    values.append("")
    offsets.append(len(text))
    return kinds, values, offsets


