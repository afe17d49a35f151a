"""The classical initial state (docs/architecture.md reading 5): the smallest state allowed by ``Init``.

Variables are fixed in the order of declaration, each to its smallest value that still leaves
``Init`` satisfiable; a variable is *open* when ``Init`` allows another value for it.
"""

from __future__ import annotations

from typing import Mapping

from ..errors import UnsupportedError
from ..expr import FALSE, TRUE, Formula
from ..model import Model, Variable
from .simplify import keys, reduce_formula


def _satisfiable(formula: Formula, variables: Mapping[str, Variable]) -> bool:
    """Whether some valuation of the variables that ``formula`` still reads makes it true."""
    if formula == TRUE:
        return True
    if formula == FALSE:
        return False
    counts: dict[str, int] = {}
    for name, _ in keys(formula):
        counts[name] = counts.get(name, 0) + 1
    name = min(counts, key=lambda n: (variables[n].size, n))
    return any(_satisfiable(reduce_formula(formula, {(name, False): k}), variables)
               for k in variables[name].domain)


def classical_initial(model: Model, given: Mapping[str, int] | None = None
                      ) -> tuple[dict[str, int], tuple[str, ...]]:
    """The initial state and the names of the open variables whose value was chosen.

    ``given`` fixes some (or all) values, e.g. to replan from a state; the rest are completed with
    the smallest values allowed by ``Init`` (or, if ``Init`` contradicts ``given``, the smallest
    values of their domains).
    """
    given = dict(given or {})
    for name, value in given.items():
        if name not in model.var:
            raise UnsupportedError(f"initial state names an unknown variable {name!r}")
        v = model.var[name]
        if not v.lo <= int(value) <= v.hi:
            raise UnsupportedError(f"initial value {name} = {value} is outside {v.type_text()}")
    env = {(n, False): int(k) for n, k in given.items()}
    constraint = reduce_formula(model.init, env)
    if given and not _satisfiable(constraint, model.var):
        constraint = TRUE
    if not _satisfiable(constraint, model.var):
        raise UnsupportedError("Init allows no state")
    state: dict[str, int] = {}
    formula = constraint
    for v in model.variables:
        if v.name in given:
            state[v.name] = int(given[v.name])
            continue
        for k in v.domain:
            candidate = reduce_formula(formula, {(v.name, False): k})
            if _satisfiable(candidate, model.var):
                state[v.name] = k
                formula = candidate
                break
    open_vars = [v.name for v in model.variables if v.name not in given and any(
        _satisfiable(reduce_formula(constraint, {(v.name, False): k}), model.var)
        for k in v.domain if k != state[v.name])]
    return state, tuple(open_vars)
