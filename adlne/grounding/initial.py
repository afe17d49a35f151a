"""The classical initial state (docs/architecture.md reading 5): the smallest state allowed by ``Init``.

Variables are fixed in the order of declaration, each to its smallest value that still leaves
``Init`` satisfiable; a variable is *open* when ``Init`` allows another value for it. ``Init``
is split into conjuncts; single-variable conjuncts become sets of allowed values, and only the
conjuncts that link several variables need a (backtracking) satisfiability check.
"""

from __future__ import annotations

from typing import Mapping

from ..errors import TooLargeError, UnsupportedError
from ..expr import FALSE, TRUE, Cmp, Const, Formula, Var
from ..model import Model
from ..expr import conjuncts
from .simplify import keys, reduce_formula

Allowed = dict[str, "frozenset[int] | range"]
MAX_SCAN = 1 << 16   # values of one variable scanned; a huge domain is narrowed by `x = k` only


def _equality(c: Formula, name: str) -> int | None:
    """``k`` when ``c`` is ``name = k`` (or ``k = name``)."""
    if isinstance(c, Cmp) and c.op == "=":
        for lhs, rhs in ((c.left, c.right), (c.right, c.left)):
            if lhs == Var(name) and isinstance(rhs, Const):
                return rhs.value
    return None


def _values(allowed: Allowed, name: str):
    """The allowed values of ``name``, refusing to scan a huge range."""
    vals = allowed[name]
    if len(vals) > MAX_SCAN:
        raise TooLargeError(f"variable {name} has {len(vals)} values and Init does not fix it with "
                            f"`{name} = k`; the classical initial state scans at most {MAX_SCAN}")
    return vals


def _narrow(formulas: list[Formula], allowed: Allowed) -> tuple[list[Formula], Allowed] | None:
    """Fold single-variable conjuncts into ``allowed``; None when some variable has no value left."""
    allowed = dict(allowed)
    multi: list[Formula] = []
    for f in formulas:
        for c in conjuncts(f):
            if c == FALSE:
                return None
            names = {n for n, _ in keys(c)}
            if len(names) != 1:
                multi.append(c)
                continue
            (name,) = names
            k0 = _equality(c, name)
            if k0 is not None:
                vals = frozenset((k0,)) if k0 in allowed[name] else frozenset()
            else:
                vals = frozenset(k for k in _values(allowed, name) if reduce_formula(c, {(name, False): k}) == TRUE)
            if not vals:
                return None
            allowed[name] = vals
    return multi, allowed


def _satisfiable(formulas: list[Formula], allowed: Allowed) -> bool:
    """Whether some valuation within ``allowed`` makes every formula true."""
    narrowed = _narrow(formulas, allowed)
    if narrowed is None:
        return False
    multi, allowed = narrowed
    if not multi:
        return True
    counts: dict[str, int] = {}
    for f in multi:
        for n, _ in keys(f):
            counts[n] = counts.get(n, 0) + 1
    name = min(counts, key=lambda n: (len(allowed[n]), -counts[n], n))
    for k in sorted(_values(allowed, name)):
        env = {(name, False): k}
        if _satisfiable([reduce_formula(f, env) for f in multi], {**allowed, name: frozenset((k,))}):
            return True
    return False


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
    domains: Allowed = {v.name: v.domain for v in model.variables}
    for name, value in given.items():
        domains[name] = frozenset((int(value),))
    init = [model.init]
    if given and not _satisfiable(init, domains):
        init = []
    narrowed = _narrow(init, domains)
    if narrowed is None or not _satisfiable(*narrowed):
        raise UnsupportedError("Init allows no state")
    multi, allowed = narrowed
    linked = {n for f in multi for n, _ in keys(f)}
    state: dict[str, int] = {}
    open_vars: list[str] = []
    fixed = dict(allowed)
    for v in model.variables:
        if v.name not in linked:
            state[v.name] = min(fixed[v.name])
        else:
            for k in sorted(_values(fixed, v.name)):
                if _satisfiable(multi, {**fixed, v.name: frozenset((k,))}):
                    state[v.name] = k
                    break
        fixed[v.name] = frozenset((state[v.name],))
        if v.name in given:
            continue
        if len(allowed[v.name]) > 1 and (v.name not in linked or _satisfiable(
                multi, {**allowed, v.name: frozenset(_values(allowed, v.name)) - {state[v.name]}})):
            open_vars.append(v.name)
    return state, tuple(open_vars)
