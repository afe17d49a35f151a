"""Checks that need the whole model: satisfiability of formulas and the lints of spec section 9.

``check_model`` returns warnings (an ``ENV`` tag with no enabled action in some state, a
``PRE*`` stricter than ``PRE``), searched among the states a play can be in (``possible_states``).
States are found by enumerating the valuations of the variables a formula reads when they are
few, and with z3 otherwise.
"""

from __future__ import annotations

import itertools
import math
from typing import Mapping

from .errors import Diagnostic
from .limits import Deadline
from .expr import (And, Arith, BoolConst, Cmp, Const, Formula, Iff, Implies, IntExpr, Not, Or, Var,
                   conj, conjuncts, current_names, disj, has_prime, holds, to_text, unprime, var_refs)
from .model import Model, Variable

ENUMERATION_LIMIT = 20_000


def interval(e: IntExpr, variables: Mapping[str, Variable]) -> tuple[int, int]:
    """Smallest and largest value of an integer expression over the variables' domains."""
    if isinstance(e, Const):
        return e.value, e.value
    if isinstance(e, BoolConst):
        return int(e.value), int(e.value)
    if isinstance(e, Var):
        v = variables[e.name]
        return v.lo, v.hi
    if isinstance(e, Arith):
        a, b = interval(e.left, variables)
        c, d = interval(e.right, variables)
        if e.op == "+":
            return a + c, b + d
        if e.op == "-":
            return a - d, b - c
        products = (a * c, a * d, b * c, b * d)
        return min(products), max(products)
    raise TypeError(f"not an integer expression: {e!r}")


def outcome_guard(formula: Formula, variables: Mapping[str, Variable]) -> list[Formula]:
    """Settled reading 2: ``lo <= e <= hi`` for every top-level ``x' = e`` (or ``e = x'``)."""
    guards: list[Formula] = []
    for c in formula.args if isinstance(formula, And) else (formula,):
        if not (isinstance(c, Cmp) and c.op == "="):
            continue
        for lhs, e in ((c.left, c.right), (c.right, c.left)):
            if isinstance(lhs, Var) and lhs.primed and not has_prime(e):
                v = variables[lhs.name]
                lo, hi = interval(e, variables)
                for g, needed in ((Cmp(">=", e, Const(v.lo)), lo < v.lo),
                                  (Cmp("<=", e, Const(v.hi)), hi > v.hi)):
                    if needed and g not in guards:
                        guards.append(g)
                break
    return guards


def satisfying_state(formula: Formula, variables: Mapping[str, Variable],
                     deadline: Deadline | None = None) -> dict[str, int] | None:
    """A valuation (of the variables ``formula`` reads, within their domains) where it holds.

    z3 decides the large cases within ``deadline``; when it cannot, the formula counts as
    satisfiable (no state is claimed impossible without a proof).
    """
    if any(v.primed for v in var_refs(formula)):
        raise ValueError("satisfying_state takes formulas over the current state")
    state: dict[str, int] = {}
    for part in _independent_parts(formula):
        found = _part_state(part, variables, deadline or Deadline.never())
        if found is None:
            return None
        state.update(found)
    return state


def _independent_parts(formula: Formula) -> list[Formula]:
    """The top-level conjuncts grouped by shared variables: each group is satisfiable on its own.

    A Goal such as ``docked & surveyed[1] & ... & surveyed[N]`` reads many variables, but every
    conjunct reads its own, so each is checked alone instead of enumerating (or asking z3 about)
    the product of all their domains.
    """
    parts = conjuncts(formula)
    parent: dict[str, str] = {}

    def find(n: str) -> str:
        while parent.setdefault(n, n) != n:
            parent[n] = parent[parent[n]]
            n = parent[n]
        return n

    reads = [sorted({v.name for v in var_refs(c)}) for c in parts]
    for names in reads:
        for n in names[1:]:
            parent[find(n)] = find(names[0])
    groups: dict[str, list[Formula]] = {}
    for c, names in zip(parts, reads):
        groups.setdefault(find(names[0]) if names else "", []).append(c)
    return [g[0] if len(g) == 1 else And(tuple(g)) for g in groups.values()]


def _part_state(formula: Formula, variables: Mapping[str, Variable],
                deadline: Deadline) -> dict[str, int] | None:
    names = sorted({v.name for v in var_refs(formula)})
    size = math.prod(variables[n].size for n in names)
    if size <= ENUMERATION_LIMIT:
        for values in itertools.product(*(variables[n].domain for n in names)):
            state = dict(zip(names, values))
            if holds(formula, state):
                return state
        return None
    return _z3_state(formula, names, variables, deadline)


def _z3_state(formula: Formula, names: list[str], variables: Mapping[str, Variable],
              deadline: Deadline) -> dict[str, int] | None:
    import z3

    syms = {n: z3.Int(n) for n in names}

    def num(e):
        if isinstance(e, Const):
            return z3.IntVal(e.value)
        if isinstance(e, BoolConst):
            return z3.IntVal(int(e.value))
        if isinstance(e, Var):
            return syms[e.name]
        left, right = num(e.left), num(e.right)
        return left + right if e.op == "+" else left - right if e.op == "-" else left * right

    def form(f):
        if isinstance(f, BoolConst):
            return z3.BoolVal(f.value)
        if isinstance(f, Var):
            return syms[f.name] == 1
        if isinstance(f, Cmp):
            a, b = num(f.left), num(f.right)
            return {"=": a == b, "!=": a != b, "<": a < b, "<=": a <= b, ">": a > b,
                    ">=": a >= b}[f.op]
        if isinstance(f, Not):
            return z3.Not(form(f.arg))
        if isinstance(f, And):
            return z3.And(*(form(a) for a in f.args)) if f.args else z3.BoolVal(True)
        if isinstance(f, Or):
            return z3.Or(*(form(a) for a in f.args)) if f.args else z3.BoolVal(False)
        if isinstance(f, Implies):
            return z3.Implies(form(f.left), form(f.right))
        if isinstance(f, Iff):
            return form(f.left) == form(f.right)
        raise TypeError(f"not a formula: {f!r}")

    solver = z3.Solver()
    for n in names:
        solver.add(syms[n] >= variables[n].lo, syms[n] <= variables[n].hi)
    solver.add(form(formula))
    if deadline.limited:
        solver.set("timeout", max(1, int(deadline.remaining() * 1000)))
    answer = solver.check()
    if answer == z3.unknown:
        deadline.check("loading: checking the Goals")
        return {n: variables[n].lo for n in names}  # undecided: not claimed unsatisfiable
    if answer != z3.sat:
        return None
    m = solver.model()
    return {n: m.eval(syms[n], model_completion=True).as_long() for n in names}


def _state_text(state: Mapping[str, int]) -> str:
    return ", ".join(f"{k}={v}" for k, v in state.items()) or "every state"


def possible_states(model: Model) -> Formula:
    """Where a play can be: an initial state, or a state every next-state-only safety formula allows.

    A ``Guarantee`` or ``Assume`` that reads no current value (``a_x' != 0``, ``battery' >= 8``)
    holds in every state entered while neither player has already lost.
    """
    invariant = conj(*(unprime(c.formula) for c in model.guarantees + model.assumptions
                       if not current_names(c.formula)))
    return disj(model.init, invariant)


def _find(bad: Formula, where: Formula, model: Model) -> dict[str, int] | None:
    state = satisfying_state(conj(where, bad), model.var)
    if state is None:
        return None
    shown = current_names(bad)
    return {k: v for k, v in state.items() if k in shown}


def check_model(model: Model) -> list[Diagnostic]:
    """The warnings of spec section 9 for a loaded model (over ``possible_states``)."""
    out: list[Diagnostic] = []
    where = possible_states(model)
    for tag in model.env_tags:
        actions = model.actions_of(tag)
        state = _find(Not(disj(*(a.pre for a in actions))), where, model)
        if state is not None:
            why = f"has no enabled action in state {_state_text(state)}"
        else:  # an ENV outcome outside the domains is not a possible next state (spec 6)
            moves = disj(*(conj(a.pre, disj(*(conj(*outcome_guard(o.formula, model.var))
                                              for o in a.outcomes))) for a in actions))
            state = _find(Not(moves), where, model)
            why = (f"has no possible move in state {_state_text(state or {})}: every outcome of "
                   "its enabled actions would leave a domain")
        if state is not None:
            out.append(Diagnostic(
                "warning", f"ENV tag {tag} {why}; the environment would be stuck there and every "
                "strategy would win by default", actions[0].pos,
                "some action of the tag enabled, with a possible outcome, in every state"))
    for a in model.actions:
        if not a.is_sys or a.domain_guard == BoolConst(True):
            continue
        state = _find(conj(a.pre, Not(a.domain_guard)), where, model)
        if state is not None:
            failed = [g for g in _conjuncts(a.domain_guard) if not holds(g, state)]
            out.append(Diagnostic(
                "warning", f"PRE* of {a.name} is stricter than its PRECOND: in state "
                f"{_state_text(state)} an outcome would leave a domain "
                f"({', '.join(to_text(g) for g in failed)} fails), so the action is not "
                "available there", a.pos, "a PRECOND that keeps every outcome in its domains"))
    return out


def _conjuncts(f: Formula) -> tuple[Formula, ...]:
    return f.args if isinstance(f, And) else (f,)
