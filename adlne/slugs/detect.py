"""Which Slugs format a file is in, from its name or, where the name does not say, its content."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from ..gr1spec import GR1Spec
from .common import FORMULA_SECTIONS, VARIABLE_SECTIONS, split_sections
from .slugsin_reader import is_prefix_formula, read_slugsin_text, tokens

SLUGSIN = "slugsin"
STRUCTURED = "structuredslugs"
if TYPE_CHECKING:
    from ..limits import Deadline

_BY_SUFFIX = {".slugsin": SLUGSIN, ".structuredslugs": STRUCTURED}


def detect_format(text: str, file: str = "<text>") -> str:
    """``structuredslugs`` when a declaration has a domain or a formula is not in prefix form."""
    raw = split_sections(text, file)
    if any(":" in line.text for s in VARIABLE_SECTIONS for line in raw.sections[s]):
        return STRUCTURED
    for section in FORMULA_SECTIONS:
        for line in raw.sections[section]:
            if not is_prefix_formula([t for t, _ in tokens(line.text)]):
                return STRUCTURED
    return SLUGSIN


def read_slugs_text(text: str, file: str = "<text>", fmt: str | None = None,
                    deadline: Deadline | None = None) -> GR1Spec:
    """Read Slugs text in ``fmt`` (default: from the file name, else from the content); ``deadline``
    is checked while it is read (``TimeLimitExceeded`` past it)."""
    fmt = fmt or _BY_SUFFIX.get(Path(file).suffix.lower()) or detect_format(text, file)
    if fmt == SLUGSIN:
        return read_slugsin_text(text, file, deadline)
    if fmt == STRUCTURED:
        from .structured_reader import read_structuredslugs_text   # not needed for a .slugsin file

        return read_structuredslugs_text(text, file, deadline)
    raise ValueError(f"unknown Slugs format {fmt!r} (expected {SLUGSIN!r} or {STRUCTURED!r})")


def read_slugs_file(path: str | Path, fmt: str | None = None, deadline: Deadline | None = None) -> GR1Spec:
    """Read a ``.slugsin`` or ``.structuredslugs`` file (or a ``.txt`` of either)."""
    p = Path(path)
    return read_slugs_text(p.read_text(encoding="utf-8"), str(p), fmt, deadline)
