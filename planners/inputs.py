"""Input files to problems: ADLnE models, PDDL domain/problem pairs, and Slugs GR(1) specifications."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Mapping, Sequence

from adlne.errors import LoadError, PlannersError
from adlne.gr1spec import GR1Spec
from adlne.limits import Deadline, LimitLike
from adlne.pos import Pos

if TYPE_CHECKING:
    from adlne.model import Model

SLUGS_SUFFIXES = (".structuredslugs", ".structureslugs", ".slugsin")


@dataclass(frozen=True)
class Problem:
    """One problem named on the command line: a model, or a GR(1) specification read from Slugs."""

    file: str
    model: Model | None = None
    spec: GR1Spec | None = None

    def __post_init__(self) -> None:
        if (self.model is None) == (self.spec is None):
            raise PlannersError("a problem is a model or a GR(1) specification, exactly one")


def is_slugs_file(path: str) -> bool:
    """Slugs' formats by extension, or a ``.txt`` file whose content is a Slugs specification."""
    p = Path(path)
    if p.suffix in SLUGS_SUFFIXES:
        return True
    if p.suffix == ".txt" and p.is_file():
        head = p.read_text(encoding="utf-8", errors="replace")[:4000]
        return "[INPUT]" in head or "[OUTPUT]" in head or "[SYS_TRANS]" in head
    return False


def group_files(paths: Sequence[str]) -> list[tuple[str, ...]]:
    """Group the arguments: a ``.pddl`` domain goes with the ``.pddl`` problem after it.

    A PDDL problem named alone goes with the domain file found beside it (``adlne.pddl.discover``,
    as Fast Downward and pyperplan find it). A ``.pddl`` file that does not exist takes no partner
    (else the next input would be read as its problem and get no answer of its own), and one left
    without its partner stays a group of its own: ``load_problem`` reports either as an input
    error (the other inputs still run).
    """
    groups: list[tuple[str, ...]] = []
    i = 0
    while i < len(paths):
        p = paths[i]
        if p.endswith(".pddl") and _is_lone_problem(p):   # its domain beside it, as Fast Downward finds it
            from adlne.pddl.discover import find_domain

            domain = find_domain(p)
            groups.append((str(domain), p) if domain is not None else (p,))
            i += 1
            continue
        if p.endswith(".pddl") and i + 1 < len(paths) and paths[i + 1].endswith(".pddl") and Path(p).is_file():
            groups.append((p, paths[i + 1]))
            i += 2
        else:
            groups.append((p,))
            i += 1
    return groups


def _is_lone_problem(path: str) -> bool:
    """A PDDL problem file (``(define (problem``) named without its domain."""
    from adlne.pddl.discover import is_problem_file

    return is_problem_file(path)


PDDL_READER_OPTIONS = ("fairness", "fairness_window")   # --opt keys the PDDL reader takes (adlne.pddl)


def reader_options(files: tuple[str, ...], options: Mapping[str, str]) -> tuple[dict[str, str], dict[str, str]]:
    """``--opt`` split into the PDDL reader's options (for a DOMAIN PROBLEM pair) and the backend's."""
    if len(files) != 2:
        return {}, dict(options)
    return ({k: v for k, v in options.items() if k in PDDL_READER_OPTIONS},
            {k: v for k, v in options.items() if k not in PDDL_READER_OPTIONS})


def load_problem(files: tuple[str, ...], defines: Mapping[str, int] | None = None,
                 pddl_options: Mapping[str, str] | None = None, deadline: LimitLike = None) -> Problem:
    """Load one group of files (see ``group_files``) into a ``Problem`` under ``deadline``.

    Every problem with the input is a ``LoadError`` with a place: a missing file, a lone PDDL
    domain, a syntax or load error.
    """
    defines = dict(defines or {})
    limit = Deadline.of(deadline)
    for f in files:
        if not Path(f).is_file():
            raise LoadError.at(Pos(f, 0, 0), "no such file", "an existing file")
    if len(files) == 2:
        from adlne.pddl import load_pddl

        model = load_pddl(files[0], files[1], **dict(pddl_options or {}))
        limit.check("loading")
        return Problem(files[1], model=model)
    (path,) = files
    if path.endswith(".pddl"):
        if _is_lone_problem(path):
            raise LoadError.at(Pos(path, 0, 0), "no domain file found beside this PDDL problem",
                               "domain.pddl, PROBLEM-domain.pddl or domain_PROBLEM.pddl in its folder, "
                               "or name it: DOMAIN.pddl PROBLEM.pddl")
        raise LoadError.at(Pos(path, 0, 0), "a PDDL domain needs its problem file after it",
                           "DOMAIN.pddl PROBLEM.pddl")
    if is_slugs_file(path):
        if defines:
            raise PlannersError(f"{path}: -D overrides constants of ADLnE files only")
        from adlne.slugs import read_slugs_file

        return Problem(path, spec=read_slugs_file(path, deadline=limit))
    from adlne.load import load_file

    return Problem(path, model=load_file(path, defines, limit))


def parse_defines(items: Sequence[str]) -> dict[str, int]:
    """``-D NAME=INT`` items to a dictionary."""
    out: dict[str, int] = {}
    for item in items:
        name, sep, value = item.partition("=")
        name = name.strip()
        if not sep or not name.isidentifier():
            raise PlannersError(f"-D {item!r}: expected NAME=INT")
        try:
            out[name] = int(value.strip())
        except ValueError:
            raise PlannersError(f"-D {item!r}: {value.strip()!r} is not an integer") from None
    return out


def parse_opts(items: Sequence[str]) -> dict[str, str]:
    """``--opt KEY=VALUE`` items to a dictionary."""
    out: dict[str, str] = {}
    for item in items:
        key, sep, value = item.partition("=")
        if not sep or not key.strip():
            raise PlannersError(f"--opt {item!r}: expected KEY=VALUE")
        out[key.strip()] = value.strip()
    return out
