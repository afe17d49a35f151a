"""A finite-domain task (``adlne.grounding.fdr``) on BDDs, one image per operator.

Each finite-domain variable of ``k`` values is ``ceil(log2 k)`` BDD bits (at least one), in the
order of the variables; codes ``k`` and above are no state (``valid`` excludes them). An
operator without conditional effects assigns constants, so its image needs no primed copy:
``image(S) = (exists changed. S & pre) & eff`` and ``preimage(S) = (exists changed. S & eff) &
pre``, where ``changed`` are the bits of the variables it assigns — the partitioned transition
relation of symbolic planners (Torralba et al. 2017, "Efficient symbolic search for
cost-optimal planning", AIJ 242; Edelkamp and Helmert 2001's finite-domain encoding), one part
per operator.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Sequence

from adlne.errors import UnsupportedError
from adlne.grounding.fdr import FDOperator, FDTask
from planners.bdd.manager import Manager


@dataclass(frozen=True)
class SymbolicOperator:
    """One operator's part of the transition relation."""

    index: int           # in ``FDTask.operators``
    cost: int
    pre: Any             # BDD over current bits
    eff: Any             # BDD: the assigned variables' new values
    changed: tuple[str, ...]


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
        assigned: dict[int, int] = {}
        for e in op.effects:
            if e.cond or e.cond_not:
                raise UnsupportedError(f"symbolic: operator {op.name} has a conditional effect "
                                       "(the images assign constants only); use goap or sat")
            none = self.fd.variables[e.var].none_value
            old = assigned.get(e.var)
            if old is None or old == none:
                assigned[e.var] = e.value
            elif e.value != none and e.value != old:
                raise UnsupportedError(f"symbolic: operator {op.name} assigns two values to one "
                                       "variable")
        eff = self.facts(sorted(assigned.items()))
        changed = tuple(b for v in sorted(assigned) for b in self.bits[v])
        return SymbolicOperator(j, op.cost, self.facts(op.pre, op.pre_not), eff, changed)

    def image(self, op: SymbolicOperator, states: Any) -> Any:
        """The states ``op`` leads to from ``states``."""
        return self.mgr.and_exists(states, op.pre, op.changed) & op.eff

    def preimage(self, op: SymbolicOperator, states: Any) -> Any:
        """The valid states from which ``op`` leads into ``states``."""
        return self.mgr.and_exists(states, op.eff, op.changed) & op.pre & self.valid
