"""Reader of Slugs' plain ``.slugsin`` format (Boolean variables, prefix formulas) into a ``GR1Spec``.

The format follows ``src/synthesisContextBasics.cpp`` and ``doc/input_formats.md`` of Slugs:
tokens are separated by white space; ``! a``, ``& a b``, ``| a b``, ``^ a b`` (exclusive or),
``1``, ``0``, a variable ``x`` or its next value ``x'``; ``$ N e0 ... e(N-1)`` is a memory
buffer whose value is its last element, and ``? i`` inside it recalls element ``i`` of the
innermost buffer (an element already read).
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Callable

from ..expr import FALSE, TRUE, And, Formula, Iff, Not, Or, Var
from ..gr1spec import GR1Spec, GR1Variable
from .common import (CHECK_EVERY, FORMULA_SECTIONS, READING, VARIABLE_SECTIONS, RawFile, SourceLine, SpecBuilder,
                     split_sections)

if TYPE_CHECKING:
    from ..limits import Deadline

_TOKEN = re.compile(r"\S+")
BINARY = {"&", "|", "^"}


@dataclass
class _Frame:
    """An operator or a memory buffer waiting for its operands."""

    op: str  # "!", "&", "|", "^" or "$"
    need: int
    args: list[Formula] = field(default_factory=list)


def tokens(text: str) -> list[tuple[str, int]]:
    """The white-space separated tokens of a line with their 0-based offsets."""
    return [(m.group(0), m.start()) for m in _TOKEN.finditer(text)]


def is_prefix_formula(toks: list[str], is_bool_name: Callable[[str], bool] = lambda name: True) -> bool:
    """True when the tokens form exactly one prefix formula whose names all pass ``is_bool_name``."""
    need = 1
    i = 0
    while i < len(toks):
        t = toks[i]
        if need <= 0:
            return False
        if t in BINARY:
            need += 1
        elif t == "!":
            pass
        elif t in ("$", "?"):
            if i + 1 >= len(toks) or not toks[i + 1].isdigit():
                return False
            n = int(toks[i + 1])
            if t == "$":
                if n == 0:
                    return False
                need += n - 1
            else:
                need -= 1
            i += 1
        elif t in ("0", "1"):
            need -= 1
        else:
            name = t[:-1] if t.endswith("'") else t
            if not name or not is_bool_name(name):
                return False
            need -= 1
        i += 1
    return need == 0


def parse_prefix(raw: RawFile, line: SourceLine, variables: dict[str, GR1Variable],
                 text: str | None = None, deadline: Deadline | None = None) -> tuple[Formula, list[tuple[Var, int]]]:
    """Parse one prefix formula (iteratively: lines may nest thousands of operators; ``deadline``
    checked every ``CHECK_EVERY`` tokens)."""
    toks = tokens(line.text if text is None else text)
    refs: list[tuple[Var, int]] = []
    stack: list[_Frame] = []
    result: Formula | None = None
    i = 0

    def deliver(value: Formula) -> None:
        nonlocal result
        while True:
            if not stack:
                result = value
                return
            top = stack[-1]
            top.args.append(value)
            if len(top.args) < top.need:
                return
            stack.pop()
            value = _combine(top)

    while i < len(toks):
        tok, off = toks[i]
        if deadline is not None and i % CHECK_EVERY == 0:
            deadline.check(READING)
        if result is not None:
            raise raw.error(line, off, f"stray text after the formula: {tok!r}",
                            "one prefix formula per line")
        if tok in BINARY:
            stack.append(_Frame(tok, 2))
        elif tok == "!":
            stack.append(_Frame(tok, 1))
        elif tok in ("$", "?"):
            if i + 1 >= len(toks) or not toks[i + 1][0].isdigit():
                raise raw.error(line, off, f"{tok!r} must be followed by a number",
                                "'$ N' (a buffer of N formulas) or '? i' (recall element i)")
            n, noff = int(toks[i + 1][0]), toks[i + 1][1]
            i += 1
            if tok == "$":
                if n == 0:
                    raise raw.error(line, noff, "a memory buffer of 0 elements", "'$ N' with N >= 1")
                stack.append(_Frame("$", n))
            else:
                buffer = next((f for f in reversed(stack) if f.op == "$"), None)
                if buffer is None:
                    raise raw.error(line, off, "'?' outside a memory buffer", "'? i' inside '$ N ...'")
                if n >= len(buffer.args):
                    raise raw.error(line, noff,
                                    f"'? {n}' recalls an element not read yet "
                                    f"({len(buffer.args)} read so far)",
                                    f"an index below {len(buffer.args)}")
                deliver(buffer.args[n])
        elif tok in ("0", "1"):
            deliver(TRUE if tok == "1" else FALSE)
        else:
            primed = tok.endswith("'")
            name = tok[:-1] if primed else tok
            var = variables.get(name)
            if var is None:
                raise raw.error(line, off, f"unknown variable {name!r}",
                                "a variable declared under [INPUT] or [OUTPUT], or an operator "
                                "! & | ^ $ ? 0 1")
            ref = Var(name, primed)
            refs.append((ref, off))
            deliver(ref)
        i += 1
    if result is None:
        end = len(line.text if text is None else text)
        raise raw.error(line, end, "the formula ends early", f"{sum(f.need - len(f.args) for f in stack)} "
                        "more operand(s)")
    return result, refs


def _combine(frame: _Frame) -> Formula:
    a = frame.args
    if frame.op == "!":
        return Not(a[0])
    if frame.op == "&":
        return And((a[0], a[1]))
    if frame.op == "|":
        return Or((a[0], a[1]))
    if frame.op == "^":
        return Not(Iff(a[0], a[1]))
    return a[-1]  # "$": the value of a memory buffer is its last element


def read_declarations(raw: RawFile, builder: SpecBuilder) -> None:
    """Every ``[INPUT]``/``[OUTPUT]`` line is one Boolean variable."""
    for section in VARIABLE_SECTIONS:
        for line in raw.sections[section]:
            name = line.text
            if any(c.isspace() for c in name) or name.endswith("'") or name in ("0", "1") \
                    or any(c in name for c in "!&|^$?"):
                raise raw.error(line, 0, f"bad variable name {name!r}",
                                "one name per line, without spaces, operators or a final \"'\"")
            builder.declare(section, line, GR1Variable(name))


def read_slugsin_text(text: str, file: str = "<text>", deadline: Deadline | None = None) -> GR1Spec:
    """Read ``.slugsin`` text into a GR(1) specification (``deadline``: checked while it is read)."""
    raw = split_sections(text, file)
    builder = SpecBuilder(raw)
    read_declarations(raw, builder)
    variables = builder.variables
    for section in FORMULA_SECTIONS:
        for line in raw.sections[section]:
            formula, refs = parse_prefix(raw, line, variables, deadline=deadline)
            builder.check_scope(section, line, refs)
            builder.add(section, line, formula)
    return builder.build(Path(file).stem)


def read_slugsin(path: str | Path) -> GR1Spec:
    """Read a ``.slugsin`` file."""
    p = Path(path)
    return read_slugsin_text(p.read_text(encoding="utf-8"), str(p))
