"""Steps past the relaxed layers as one template: the clauses of a step with its block of
variables, and the block of the step before, moved to a later step's (``Encoding.extend``).

Past the last relaxed layer every step has the same operators, atoms and auxiliaries, made in
the same order, so step ``t + 1``'s clauses are step ``t``'s with the variables of ``t``'s block
moved to ``t + 1``'s and those of ``t - 1``'s block to ``t``'s (the goal literals between the
steps take variables of their own, so the blocks are not evenly spaced). ``Template.of`` makes
the template only when two logged steps agree literal by literal.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np


@dataclass(frozen=True)
class Step:
    """One logged step: its block of variables ``(top, end]``, the block start of the step before,
    its clauses and its variable maps."""

    prev: int
    top: int
    end: int
    clauses: list[list[int]]
    ops: dict[int, int]
    atoms: dict[int, int]
    occ: list[int]
    repeat: int | None


def _moved(prev: tuple[int, int], cur: tuple[int, int], size: int) -> Callable[[int], int]:
    """A literal's image when the step block ``prev[0]`` moves to ``prev[1]`` and the block
    ``cur[0]`` to ``cur[1]`` (blocks of ``size`` variables; the rest stays)."""
    def image(x: int) -> int:
        v = abs(x)
        if cur[0] < v <= cur[0] + size:
            v += cur[1] - cur[0]
        elif prev[0] < v <= prev[0] + size:
            v += prev[1] - prev[0]
        return v if x > 0 else -v
    return image


@dataclass(frozen=True)
class Template:
    """A step whose successors are itself with its own block of variables moved to theirs and
    the block of the step before moved to the step before theirs (the goal literals between
    steps take variables too): its clauses as one flat numpy array."""

    prev: int
    top: int
    size: int
    flat: np.ndarray
    bounds: list[tuple[int, int]]
    ops: dict[int, int]
    atoms: dict[int, int]
    occ: list[int]
    repeat: int | None

    @staticmethod
    def of(a: Step, b: Step) -> Template | None:
        """The template of step ``b`` when it is step ``a`` with its blocks moved (else None)."""
        size = a.end - a.top
        if size != b.end - b.top or size != a.top - a.prev or len(a.clauses) != len(b.clauses):
            return None
        if a.ops.keys() != b.ops.keys() or a.atoms.keys() != b.atoms.keys():
            return None
        f = _moved((a.prev, b.prev), (a.top, b.top), size)
        if any(f(v) != b.ops[j] for j, v in a.ops.items()) or \
                any(f(v) != b.atoms[x] for x, v in a.atoms.items()):
            return None
        if [f(v) for v in a.occ] != b.occ or (a.repeat is not None and f(a.repeat) != b.repeat):
            return None
        if any([f(x) for x in c] != c2 for c, c2 in zip(a.clauses, b.clauses)):
            return None
        if b.top - b.prev != size:   # the step before ``b`` must have been its own block too
            return None
        flat = np.fromiter((x for c in b.clauses for x in c), dtype=np.int64)
        ends = np.cumsum([len(c) for c in b.clauses]).tolist()
        bounds = list(zip([0] + ends[:-1], ends))
        return Template(b.prev, b.top, size, flat, bounds, b.ops, b.atoms, b.occ, b.repeat)

    def moved(self, prev: int, top: int) -> list[list[int]]:
        """The clauses for a step whose block starts at ``top`` after a step at ``prev``."""
        v = np.abs(self.flat)
        out = np.where(v > self.top, v + (top - self.top), np.where(v > self.prev, v + (prev - self.prev), v))
        lits = np.where(self.flat > 0, out, -out).tolist()
        return [lits[i:j] for i, j in self.bounds]
