"""The project's exception hierarchy and source diagnostics (``FILE:LINE:COL: error: ...``)."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from .pos import Pos


class PlannersError(Exception):
    """Base of every error this project raises on purpose."""


@dataclass(frozen=True)
class Diagnostic:
    """One error or warning about an input file, with what was expected."""

    severity: str  # "error" or "warning"
    message: str
    pos: Pos
    expected: str = ""
    source_line: str = field(default="", compare=False)

    def format(self) -> str:
        """Compiler-style text: location, message, the source line and a caret."""
        head = f"{self.pos}: {self.severity}: {self.message}"
        if self.expected:
            head += f" (expected {self.expected})"
        line = self.source_line or _read_line(self.pos)
        if not line:
            return head
        col = max(self.pos.col - 1, 0)
        if len(line) > _WIDTH:  # a generated file's long line: the part around the caret
            start = max(0, min(col - _WIDTH // 2, len(line) - _WIDTH))
            line = ("..." if start else "") + line[start:start + _WIDTH] + \
                ("..." if start + _WIDTH < len(line) else "")
            col = col - start + (3 if start else 0)
        return f"{head}\n    {line}\n    {' ' * col}^"

    def __str__(self) -> str:
        return self.format()


_WIDTH = 100  # widest source excerpt under a diagnostic


def _read_line(pos: Pos) -> str:
    try:
        lines = Path(pos.file).read_text(encoding="utf-8").splitlines()
    except (OSError, UnicodeDecodeError):
        return ""
    return lines[pos.line - 1].rstrip() if 0 < pos.line <= len(lines) else ""


class LoadError(PlannersError):
    """An input file could not be loaded; carries every diagnostic found."""

    def __init__(self, diagnostics: list[Diagnostic] | Diagnostic):
        if isinstance(diagnostics, Diagnostic):
            diagnostics = [diagnostics]
        self.diagnostics = list(diagnostics)
        super().__init__("\n".join(d.format() for d in self.diagnostics))

    @classmethod
    def at(cls, pos: Pos, message: str, expected: str = "", source_line: str = "") -> "LoadError":
        """A load error with a single diagnostic."""
        return cls(Diagnostic("error", message, pos, expected, source_line))


class InvalidModelError(PlannersError):
    """A model (IR) built in code breaks an invariant of ``adlne.model``."""


class OptionError(PlannersError):
    """A backend option that is unknown or has a bad value."""


class BackendError(PlannersError):
    """A backend failed for a reason of its own."""


class UnsupportedError(PlannersError):
    """A backend cannot represent the problem; the message says why."""


class TimeLimitExceeded(PlannersError):
    """The command's time limit (an ``adlne.limits.Deadline``) passed; ``phase`` says where."""

    def __init__(self, seconds: float, phase: str = ""):
        self.seconds = seconds
        self.phase = phase
        where = f" while {phase}" if phase else ""
        super().__init__(f"time limit of {seconds:g} s reached{where}")


class TooLargeError(UnsupportedError):
    """A problem too large to enumerate (a huge integer domain, too many bindings); says which part."""
