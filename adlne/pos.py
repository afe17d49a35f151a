"""A place in a source file (``Pos``), on its own so that readers and errors need no model IR.

``adlne.model`` gives the same names; a ``.slugsin`` file is read, reported and solved without
importing the model's classes (``tests/test_startup.py``).
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True, order=True)
class Pos:
    """A place in a source file (1-based line and column)."""

    file: str
    line: int
    col: int

    def __str__(self) -> str:
        if self.line <= 0:  # the file as a whole (it is missing, or cannot be read)
            return self.file
        return f"{self.file}:{self.line}:{self.col}"


NOWHERE = Pos("<generated>", 0, 0)
