"""What both Slugs formats share: the section layout, variable scopes, and building a ``GR1Spec``.

A Slugs file is a list of ``[SECTION]`` headers, each followed by one declaration or one
formula per line; ``#`` starts a comment line; a section may appear several times (its lines
add up). Slugs checks which variables each part may read (``src/synthesisContextBasics.cpp``):
``ENV_INIT`` only current inputs, ``SYS_INIT`` no next values, ``ENV_TRANS`` no next outputs.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

from ..errors import Diagnostic, LoadError
from ..expr import Formula, Var, flatten_chains
from ..gr1spec import GR1Spec, GR1Variable, Part
from ..pos import Pos

FORMULA_SECTIONS = ("ENV_INIT", "SYS_INIT", "ENV_TRANS", "SYS_TRANS", "ENV_LIVENESS", "SYS_LIVENESS")
VARIABLE_SECTIONS = ("INPUT", "OUTPUT")
READING = "loading: reading the Slugs file"
"""The phase a time limit names when it passes while a Slugs file is read."""
CHECK_EVERY = 4096
"""Tokens of a prefix line read between two checks of a limited ``Deadline``."""
SECTIONS = VARIABLE_SECTIONS + FORMULA_SECTIONS

REFUSED_SECTIONS = {
    "OBSERVABLE_INPUT": "Slugs' synthesis under incomplete information",
    "UNOBSERVABLE_INPUT": "Slugs' synthesis under incomplete information",
    "CONTROLLABLE_INPUT": "Slugs' synthesis under incomplete information",
    "OUTPUT_S": "Slugs' fast/slow synthesis (--IROSfastslow)",
    "OUTPUT_F": "Slugs' fast/slow synthesis (--IROSfastslow)",
    "OUTPUT_A": "Slugs' interleaving synthesis (--interleave)",
    "OUTPUT_B": "Slugs' interleaving synthesis (--interleave)",
}

# Which variables a part may read: (inputs now, outputs now, inputs next, outputs next).
SCOPES = {
    "ENV_INIT": (True, False, False, False),
    "SYS_INIT": (True, True, False, False),
    "ENV_TRANS": (True, True, True, False),
    "SYS_TRANS": (True, True, True, True),
    "ENV_LIVENESS": (True, True, True, True),
    "SYS_LIVENESS": (True, True, True, True),
}

_SECTION_RE = re.compile(r"^\[([A-Za-z_]+)\]$")


@dataclass(frozen=True)
class SourceLine:
    """One non-empty, non-comment line: its 1-based number and column, text, and comment above."""

    number: int
    col: int
    text: str
    comment: str = ""


@dataclass(frozen=True)
class RawFile:
    """A Slugs file split into sections (in file order) and ``#@`` annotation lines."""

    file: str
    lines: tuple[str, ...]
    sections: dict[str, tuple[SourceLine, ...]] = field(default_factory=dict)
    annotations: tuple[SourceLine, ...] = ()

    def pos(self, line: SourceLine, offset: int = 0) -> Pos:
        """The position of character ``offset`` of ``line.text``."""
        return Pos(self.file, line.number, line.col + offset)

    def error(self, line: SourceLine, offset: int, message: str, expected: str = "") -> LoadError:
        """A load error at character ``offset`` of ``line``."""
        return LoadError(Diagnostic("error", message, self.pos(line, offset), expected,
                                    self.lines[line.number - 1].rstrip()))


def split_sections(text: str, file: str) -> RawFile:
    """Split a Slugs file into its sections; refuse sections that change the game."""
    raw_lines = tuple(text.splitlines())
    sections: dict[str, list[SourceLine]] = {s: [] for s in SECTIONS}
    annotations: list[SourceLine] = []
    current: str | None = None
    comment = ""
    for number, raw in enumerate(raw_lines, 1):
        stripped = raw.strip()
        col = len(raw) - len(raw.lstrip()) + 1
        if not stripped:
            comment = ""
            continue
        if stripped.startswith("#@"):
            annotations.append(SourceLine(number, col, stripped[2:].strip()))
            continue
        if stripped.startswith("#"):
            comment = stripped.lstrip("#").strip()
            continue
        line = SourceLine(number, col, stripped, comment)
        comment = ""
        if stripped.startswith("["):
            m = _SECTION_RE.match(stripped)
            name = m.group(1) if m else ""
            if name in REFUSED_SECTIONS:
                raise LoadError.at(Pos(file, number, col),
                                   f"section [{name}] belongs to {REFUSED_SECTIONS[name]}, "
                                   "which this reader does not support",
                                   "one of " + ", ".join(f"[{s}]" for s in SECTIONS), raw.rstrip())
            if name not in SECTIONS:
                raise LoadError.at(Pos(file, number, col), f"unknown section {stripped}",
                                   "one of " + ", ".join(f"[{s}]" for s in SECTIONS), raw.rstrip())
            current = name
            continue
        if current is None:
            raise LoadError.at(Pos(file, number, col), "a line before the first [SECTION] header",
                               "a header such as [INPUT]", raw.rstrip())
        sections[current].append(line)
    return RawFile(file, raw_lines, {k: tuple(v) for k, v in sections.items()}, tuple(annotations))


NAME_RE = re.compile(r"[A-Za-z_@.][A-Za-z0-9_@.]*")


@dataclass
class SpecBuilder:
    """Collects declarations and parts while a file is read."""

    raw: RawFile
    inputs: list[GR1Variable] = field(default_factory=list)
    outputs: list[GR1Variable] = field(default_factory=list)
    parts: dict[str, list[Part]] = field(default_factory=lambda: {s: [] for s in FORMULA_SECTIONS})

    @property
    def variables(self) -> dict[str, GR1Variable]:
        """Declared variables by name."""
        return {v.name: v for v in self.inputs + self.outputs}

    @property
    def input_names(self) -> frozenset[str]:
        """Names of the inputs."""
        return frozenset(v.name for v in self.inputs)

    def declare(self, section: str, line: SourceLine, var: GR1Variable) -> None:
        """Add one input or output; two declarations of one name are an error."""
        if var.name in self.variables:
            raise self.raw.error(line, 0, f"variable {var.name} is declared twice",
                                 "each variable once, under [INPUT] or [OUTPUT]")
        (self.inputs if section == "INPUT" else self.outputs).append(var)

    def check_scope(self, section: str, line: SourceLine, refs: list[tuple[Var, int]]) -> None:
        """Slugs' rule of which variables (now/next, input/output) a part may read."""
        in_now, out_now, in_next, out_next = SCOPES[section]
        inputs = self.input_names
        for var, offset in refs:
            is_input = var.name in inputs
            allowed = {(True, False): in_now, (False, False): out_now,
                       (True, True): in_next, (False, True): out_next}[(is_input, var.primed)]
            if not allowed:
                kind = ("input" if is_input else "output") + (" next value" if var.primed else "")
                raise self.raw.error(line, offset,
                                     f"[{section}] may not read the {kind} {var.name}"
                                     + ("'" if var.primed else ""),
                                     _scope_text(section))

    def add(self, section: str, line: SourceLine, formula: Formula) -> None:
        """Add the formula of one line to its part."""
        origin = line.comment or f"{self.raw.file}:{line.number}"
        self.parts[section].append(Part(flatten_chains(formula), origin, self.raw.pos(line)))

    def build(self, name: str) -> GR1Spec:
        """The specification read."""
        p = self.parts
        return GR1Spec(tuple(self.inputs), tuple(self.outputs),
                       env_init=tuple(p["ENV_INIT"]), sys_init=tuple(p["SYS_INIT"]),
                       env_trans=tuple(p["ENV_TRANS"]), sys_trans=tuple(p["SYS_TRANS"]),
                       env_liveness=tuple(p["ENV_LIVENESS"]), sys_liveness=tuple(p["SYS_LIVENESS"]),
                       name=name)


def _scope_text(section: str) -> str:
    in_now, out_now, in_next, out_next = SCOPES[section]
    kinds = [k for k, ok in (("current inputs", in_now), ("current outputs", out_now),
                             ("next inputs", in_next), ("next outputs", out_next)) if ok]
    return "only " + ", ".join(kinds)
