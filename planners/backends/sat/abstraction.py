"""Counter abstraction: plan without variables that only count, then check the plan against them.

A variable such as the navigation's ``step`` (``step' = step + 1``, ``PRECOND: step < STEPS``)
multiplies every grounded move by its domain, yet nothing else reads it: its only effect is a
bound on how often actions apply. A *counter* here is an integer variable written by ``SYS`` actions only
through assignments ``v' = v + c`` that all move it the same way (all ``c >= 0`` or all
``c <= 0``, some not 0), and read only by those assignments and by precondition and domain-guard
conjuncts that speak of ``v`` alone (never by a goal, guarantee, other effect or a mixed
condition). Dropping its conjuncts gives a relaxation (every plan of the model is a plan
of the abstraction, so refuted horizons, lower bounds and ``no_plan`` carry over) in which the
counter is irrelevant (Helmert's relevance analysis, AIJ 2009, removes such variables from
Fast Downward's tasks when no condition reads them). A plan of the abstraction is replayed
with the counters; if it keeps every dropped condition it is a plan of the model and, being
optimal for the relaxation, optimal for the model too; otherwise the caller plans on the model.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Mapping, Sequence

from adlne.expr import TRUE, Cmp, Const, Formula, Var, conj, current_names, eval_int, holds, next_names
from adlne.grounding.ground import assignment, sys_actions
from adlne.expr import conjuncts
from adlne.model import Action, Clause, Model, Outcome


@dataclass(frozen=True)
class Abstraction:
    """The model without its counters, and what is needed to replay a plan with them."""

    model: Model
    original: Model
    counters: tuple[str, ...]
    initial: Mapping[str, int]


def _names(f: Formula) -> frozenset[str]:
    return current_names(f) | next_names(f)


def _delta(e: object, v: str) -> int | None:
    """``c`` when ``e`` is ``v + c``, ``c + v`` or ``v - c`` (``v`` itself: 0), else None."""
    from adlne.expr import Arith
    if e == Var(v):
        return 0
    if isinstance(e, Arith) and e.op in "+-":
        if e.left == Var(v) and isinstance(e.right, Const):
            return e.right.value if e.op == "+" else -e.right.value
        if e.op == "+" and e.right == Var(v) and isinstance(e.left, Const):
            return e.left.value
    return None


def _counter_ok(model: Model, v: str, actions: Sequence[Action], kept: set[int], signs: set[int]) -> bool:
    if model.var[v].is_bool:
        return False
    if any(v in _names(g.formula) for g in (*model.guarantees, *model.goals)):
        return False
    for a in actions:
        for c in a.precondition:
            if any(v in _names(x) and _names(x) != {v} for x in conjuncts(c.formula)):
                return False
        if any(v in _names(x) and _names(x) != {v} for x in conjuncts(a.domain_guard)):
            return False
        for k, o in enumerate(a.outcomes):
            if k not in kept:
                continue
            assigned = False
            for x in conjuncts(o.formula):
                if v not in _names(x):
                    continue
                target = assignment(x, o.writes)
                if target is None or target[0] != v or assigned:
                    return False
                delta = _delta(target[1], v)
                if delta is None:
                    return False
                if delta:
                    signs.add(1 if delta > 0 else -1)
                assigned = True
            if v in o.writes and not assigned:
                return False
    return True


def abstract_counters(model: Model, initial: Mapping[str, int], determinisation: str) -> Abstraction | None:
    """The counter abstraction of the classical reading, or None when the model has no counter."""
    actions = sys_actions(model)
    written = frozenset().union(*(a.writes for a in actions)) if actions else frozenset()
    counters = []
    for var in model.variables:
        if var.name not in written:
            continue
        signs: set[int] = set()
        ok = all(_counter_ok(model, var.name, [a],
                             set(range(len(a.outcomes))) if determinisation != "first" else {0}, signs)
                 for a in actions)
        if ok and len(signs) == 1:
            counters.append(var.name)
    if not counters:
        return None
    drop = frozenset(counters)

    def keep(f: Formula) -> Formula:
        return conj(*(x for x in conjuncts(f) if not (_names(x) & drop)))

    new_actions = []
    for a in actions:
        outcomes = tuple(Outcome(keep(o.formula), o.writes - drop, o.pos) for o in a.outcomes)
        clauses = tuple(Clause(keep(c.formula), c.pos) for c in a.precondition)
        new_actions.append(replace(a, precondition=clauses, outcomes=outcomes,
                                   domain_guard=keep(a.domain_guard)))
    variables = tuple(v for v in model.variables if v.name not in drop)
    init = conj(*(_equals(v.name, initial[v.name], v.is_bool) for v in variables)) if variables else TRUE
    abstract = replace(model, variables=variables, actions=tuple(new_actions), init=init, assumptions=(),
                       fairness=(), penalties=(), agents=())
    return Abstraction(abstract, model, tuple(counters), dict(initial))


def _equals(name: str, value: int, is_bool: bool) -> Formula:
    from adlne.expr import Not
    if is_bool:
        return Var(name) if value else Not(Var(name))
    return Cmp("=", Var(name), Const(value))


def replay(abstraction: Abstraction, plan: Sequence[str], states: Sequence[Mapping[str, int]]
           ) -> tuple[str | None, list[dict[str, int]]]:
    """Replay the abstract plan with the counters: why it breaks a dropped condition (or None),
    and the states of the model (the abstract states with the counters' values)."""
    model = abstraction.original
    values = {v: abstraction.initial[v] for v in abstraction.counters}
    full = [{**states[0], **values}]
    for t, name in enumerate(plan):
        base, _, k = name.partition("#")
        action = model.action[base]
        outcome = action.outcomes[int(k) - 1 if k else 0]
        now = full[-1]
        if not holds(action.pre_star, now):
            return (f"step {t + 1}, {name}: PRE* is false once the counters "
                    f"{', '.join(values)} are kept"), full
        for v in abstraction.counters:
            if v not in outcome.writes:
                continue
            for x in conjuncts(outcome.formula):
                target = assignment(x, outcome.writes)
                if target is not None and target[0] == v:
                    value = eval_int(target[1], now)
                    var = model.var[v]
                    if not var.lo <= value <= var.hi:
                        return f"step {t + 1}, {name}: {v} would leave {var.type_text()}", full
                    values[v] = value
                    break
        full.append({**states[t + 1], **values})
    return None, full
