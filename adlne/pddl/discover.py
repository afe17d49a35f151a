"""The domain file of a PDDL problem named alone, found beside it as Fast Downward and pyperplan do.

Candidates, in order, in the problem's folder (Fast Downward's driver, ``driver/util.py``):
``domain.pddl``, ``PROBLEM-domain.pddl``, the first three characters of the problem's name and
``-domain.pddl`` (``p01-domain.pddl`` for ``p01-s2-n1-l2-f50.pddl``), ``domain_PROBLEM.pddl``
and ``domain-PROBLEM.pddl``; then, as pyperplan does, a file whose name contains ``domain`` and
the problem's number. A candidate counts only if its text starts ``(define (domain``.
"""

from __future__ import annotations

import re
from pathlib import Path

from .parse import file_kind

_NUMBER = re.compile(r"\d+")


def domain_candidates(problem: str | Path) -> list[Path]:
    """The file names tried for ``problem``, in order (they need not exist)."""
    p = Path(problem)
    folder, name, stem, ext = p.parent, p.name, p.stem, p.suffix or ".pddl"
    names = ["domain.pddl", f"{stem}-domain{ext}", f"{name[:3]}-domain.pddl", f"domain_{name}", f"domain-{name}"]
    out = [folder / n for n in dict.fromkeys(names)]
    number = _NUMBER.search(stem)
    if number is not None and folder.is_dir():
        out += sorted(f for f in folder.glob("*.pddl")
                      if "domain" in f.name and number.group(0) in f.name and f not in out)
    return out


def _kind_of(path: str | Path) -> str | None:
    """``domain`` or ``problem`` when the file exists and starts ``(define (domain`` / ``(define (problem``."""
    p = Path(path)
    if not p.is_file():
        return None
    try:
        head = p.read_text(encoding="utf-8", errors="replace")[:20000]
    except OSError:
        return None
    return file_kind(head.lstrip("\ufeff"))


def is_domain_file(path: str | Path) -> bool:
    """True when the file exists and starts ``(define (domain``."""
    return _kind_of(path) == "domain"


def is_problem_file(path: str | Path) -> bool:
    """True when the file exists and starts ``(define (problem``."""
    return _kind_of(path) == "problem"


def find_domain(problem: str | Path) -> Path | None:
    """The domain file of ``problem`` (see the module docstring), or None."""
    for candidate in domain_candidates(problem):
        if candidate != Path(problem) and is_domain_file(candidate):
            return candidate
    return None
