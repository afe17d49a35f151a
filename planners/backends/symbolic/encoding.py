"""A finite-domain task (``adlne.grounding.fdr``) on BDDs, one image per operator.

Each finite-domain variable of ``k`` values is ``ceil(log2 k)`` BDD bits (at least one), in the
order of the variables; codes ``k`` and above are no state (``valid`` excludes them). An
operator without conditional effects assigns constants, so its image needs no primed copy:
``image(S) = (exists changed. S & pre) & eff`` and ``preimage(S) = (exists changed. S & eff) &
pre``, where ``changed`` are the bits of the variables it assigns — the partitioned transition
relation of symbolic planners (Torralba et al. 2017, "Efficient symbolic search for
cost-optimal planning", AIJ 242; Edelkamp and Helmert 2001's finite-domain encoding), one part
per operator. A delete whose value the operator does not know (``if v = x then v := none`` in
``fdr``) splits the operator into the cases ``v = x`` and ``v != x``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Sequence

from adlne.errors import UnsupportedError
from adlne.grounding.fdr import FDOperator, FDTask
from planners.bdd.manager import Manager

#: the most deletes of unknown values one operator may have (each doubles its parts)
MAX_CASES = 6


@dataclass(frozen=True)
class Part:
    """One case of an operator: where ``pre`` holds, the variables of ``changed`` become ``eff``."""

    pre: Any
    eff: Any
    changed: tuple[str, ...]


@dataclass(frozen=True)
class SymbolicOperator:
    """One operator's part of the transition relation: one ``Part`` per case of its deletes."""

    index: int           # in ``FDTask.operators``
    cost: int
    parts: tuple[Part, ...]


class SymbolicTask:
    """The BDDs of one ``FDTask`` in one ``Manager`` (see the module docstring)."""

    def __init__(self, fd: FDTask, mgr: Manager):
        self.fd, self.mgr = fd, mgr
        self.bits: list[tuple[str, ...]] = []
        for i, v in enumerate(fd.variables):
            width = max(1, (v.size - 1).bit_length())
            self.bits.append(tuple(f"v{i}_{k}" for k in range(width)))
        self.all_bits = tuple(b for bs in self.bits for b in bs)
        mgr.declare(self.all_bits)
        self._values: dict[tuple[int, int], Any] = {}
        valid = mgr.true
        for i, v in enumerate(fd.variables):
            if v.size < 1 << len(self.bits[i]):
                valid &= self._or(self.value(i, x) for x in range(v.size))
        self.valid = valid
        self.initial = self.state(fd.initial)
        self.goal = self.facts(fd.goal, fd.goal_not) & valid
        self.operators = tuple(self._operator(j, op) for j, op in enumerate(fd.operators))

    def _or(self, parts) -> Any:
        out = self.mgr.false
        for p in parts:
            out |= p
        return out

    def value(self, var: int, x: int) -> Any:
        """The BDD of ``var = x``."""
        key = (var, x)
        if key not in self._values:
            u = self.mgr.true
            for k, b in enumerate(self.bits[var]):
                u &= self.mgr.var(b) if x >> k & 1 else ~self.mgr.var(b)
            self._values[key] = u
        return self._values[key]

    def facts(self, pos: Sequence[tuple[int, int]], neg: Sequence[tuple[int, int]] = ()) -> Any:
        """The states where every fact of ``pos`` and no fact of ``neg`` holds."""
        u = self.mgr.true
        for v, x in pos:
            u &= self.value(v, x)
        for v, x in neg:
            u &= ~self.value(v, x)
        return u

    def state(self, values: Sequence[int]) -> Any:
        """The BDD of one state."""
        return self.facts(list(enumerate(values)))

    def decode(self, assignment: dict[str, bool]) -> tuple[int, ...]:
        """The variables' values of one full assignment of the bits."""
        return tuple(sum(1 << k for k, b in enumerate(bs) if assignment[b]) for bs in self.bits)

    def pick(self, u: Any) -> tuple[int, ...]:
        """One state of the non-empty set ``u``."""
        return self.decode(next(iter(self.mgr.pick_iter(u, self.all_bits))))

    def _operator(self, j: int, op: FDOperator) -> SymbolicOperator:
        """The parts of ``op``: its unconditional assignments, and per delete that is conditional
        on the deleted value itself (``if v = x then v := none``) the two cases."""
        assigned: dict[int, int] = {}
        deletes: dict[int, int] = {}
        for e in op.effects:
            none = self.fd.variables[e.var].none_value
            if e.cond_not or (e.cond and (e.cond != ((e.var, e.cond[0][1]),) or e.value != none)):
                raise UnsupportedError(f"symbolic: operator {op.name} has a conditional effect "
                                       "(the images assign constants only); use goap or sat")
            if e.cond:
                deletes[e.var] = e.cond[0][1]
                continue
            old = assigned.get(e.var)
            if old is None or old == none:
                assigned[e.var] = e.value
            elif e.value != none and e.value != old:
                raise UnsupportedError(f"symbolic: operator {op.name} assigns two values to one variable")
        cases = [(v, x) for v, x in sorted(deletes.items()) if v not in assigned]
        if len(cases) > MAX_CASES:
            raise UnsupportedError(f"symbolic: operator {op.name} deletes {len(cases)} values it does not "
                                   f"know (at most {MAX_CASES}: one image per case)")
        base = self.facts(op.pre, op.pre_not)
        parts = []
        for mask in range(1 << len(cases)):
            pre, eff = base, dict(assigned)
            for k, (v, x) in enumerate(cases):
                if mask >> k & 1:
                    pre &= self.value(v, x)
                    eff[v] = self.fd.variables[v].none_value   # type: ignore[assignment]
                else:
                    pre &= ~self.value(v, x)
            if pre != self.mgr.false:
                changed = tuple(b for v in sorted(eff) for b in self.bits[v])
                parts.append(Part(pre, self.facts(sorted(eff.items())), changed))
        return SymbolicOperator(j, op.cost, tuple(parts))

    def image(self, op: SymbolicOperator, states: Any) -> Any:
        """The states ``op`` leads to from ``states``."""
        out = self.mgr.false
        for p in op.parts:
            out |= self.mgr.and_exists(states, p.pre, p.changed) & p.eff
        return out

    def preimage(self, op: SymbolicOperator, states: Any) -> Any:
        """The valid states from which ``op`` leads into ``states``."""
        out = self.mgr.false
        for p in op.parts:
            out |= self.mgr.and_exists(states, p.eff, p.changed) & p.pre
        return out & self.valid
