"""A ``Model`` as a ``FondTask``, when it is a FOND problem written with literals.

That is: one ``SYS`` tag, no ``ENV`` tags, inputs, ``Assume``, ``Guarantee`` or ``Fairness``,
one ``Goal`` (a disjunction of conjunctions of literals), Boolean variables only, an ``Init`` that
fixes every variable, preconditions that are conjunctions of literals and outcomes that are
conjunctions of next-state literals (a PDDL problem read by ``adlne.pddl`` without conditional
effects, or an ``.adl`` file in that style). Anything else raises ``UnsupportedError`` naming
what breaks the form; the gr1 backend then solves the game itself (``planners.backends.gr1.fair``).
"""

from __future__ import annotations

from ..errors import UnsupportedError
from ..grounding.collector import paused_collection
from ..expr import BoolConst, Cmp, Const, Formula, Not, Var, conjuncts, disjuncts
from ..model import Model, VarKind
from .task import Effect, FondTask, Literals, Operator


def fond_task(model: Model, adversarial: bool = False, fair_outcomes: bool = False) -> FondTask:
    """The task of ``model``; ``adversarial`` treats every outcome as adversarial (strong plans).

    An action's outcomes are fair when the action is marked ``fair`` (an ADLnE model; unmarked
    outcomes are adversarial, spec section 4) or when ``fair_outcomes`` says so (FOND PDDL, whose
    ``oneof`` is read as fair: the strong-cyclic reading of Cimatti et al. 2003).
    """
    with paused_collection():
        return _fond_task(model, adversarial, fair_outcomes)


def _fond_task(model: Model, adversarial: bool, fair_outcomes: bool) -> FondTask:
    _check_shape(model)
    index = {v.name: i for i, v in enumerate(model.variables)}
    init = _initial(model, index)
    ops = []
    for a in model.actions_of(model.sys_tags[0]):
        pre = tuple(_literals(c.formula, index, False, f"the precondition of {a.name}") for c in a.precondition)
        outs = []
        for k, o in enumerate(a.outcomes, start=1):
            lits = _literals(o.formula, index, True, f"outcome {k} of {a.name}")
            outs.append(Effect(lits.pos, lits.neg - lits.pos))
        fair = (fair_outcomes or bool(getattr(a, "fair", False))) and not adversarial
        ops.append(Operator(a.name, pre, tuple(outs), fair=fair and len(outs) > 1,
                            cost=a.cost.value if isinstance(a.cost, Const) else 1,
                            source_name=a.source_name))
    goal = tuple(_literals(c, index, False, "the Goal") for c in disjuncts(model.goals[0].formula)
                 if not (isinstance(c, BoolConst) and not c.value))   # a Goal folded to false: no clause
    return FondTask(model.domain, tuple(v.name for v in model.variables), tuple(ops), init, goal, model.file)


def _check_shape(model: Model) -> None:
    why = None
    if model.env_tags:
        why = f"ENV tags act ({', '.join(model.env_tags)})"
    elif len(model.sys_tags) != 1:
        why = f"{len(model.sys_tags)} SYS tags with actions"
    elif model.assumptions or model.guarantees or model.fairness:
        why = "Assume, Guarantee or Fairness constraints"
    elif len(model.goals) != 1:
        why = f"{len(model.goals)} Goals"
    elif any(v.kind is VarKind.INPUT or not v.is_bool for v in model.variables):
        why = "integer variables or inputs"
    if why:
        raise UnsupportedError(f"not a FOND task of literals: {why}")


def _initial(model: Model, index: dict[str, int]) -> frozenset[int]:
    lits = _literals(model.init, index, False, "Init")
    if len(lits.pos) + len(lits.neg) != len(index):
        raise UnsupportedError("not a FOND task of literals: Init leaves some variable open")
    return lits.pos


def _literals(f: Formula, index: dict[str, int], primed: bool, where: str) -> Literals:
    pos: set[int] = set()
    neg: set[int] = set()
    for c in conjuncts(f):
        lit = _literal(c)
        if lit is None or lit[0].primed != primed or lit[0].name not in index:
            raise UnsupportedError(f"not a FOND task of literals: {where} is not a conjunction of "
                                   f"{'next-state ' if primed else ''}literals")
        (pos if lit[1] else neg).add(index[lit[0].name])
    if pos & neg:
        raise UnsupportedError(f"not a FOND task of literals: {where} is contradictory")
    return Literals(frozenset(pos), frozenset(neg))


def _literal(c: Formula) -> tuple[Var, bool] | None:
    if isinstance(c, Var):
        return c, True
    if isinstance(c, Not) and isinstance(c.arg, Var):
        return c.arg, False
    if isinstance(c, Cmp) and c.op == "=" and isinstance(c.left, Var) and isinstance(c.right, Const) \
            and c.right.value in (0, 1):
        return c.left, bool(c.right.value)
    return None
