"""A ground PDDL task to the ADLnE ``Model``: the same IR that ``.adl`` files load into.

Reading (also in the ``adlne.pddl`` package docstring): each ground atom that some action writes, or that the
goal mentions, is a Boolean ``var`` named ``pred_arg1_arg2``; every other atom is a constant and
has been folded away. Every ground action is an action of the one tag ``SYS`` (numbered in the
order of the domain's schemas, then of the bindings); its precondition is the DNF computed at
grounding; each outcome of its effect is one clause assigning ``p' = 1`` for the added and
``q' = 0`` for the deleted atoms and writes exactly those. The environment picks the outcome,
and ``FRAME(SYS, c)`` keeps every other atom some action writes (PDDL's inertia). ``Init`` is
the closed world: every variable is fixed, true exactly when listed in ``:init``. The goal is
one ``Goal``: reached and then held, which the idle action (0) can always do.
"""

from __future__ import annotations

from ..expr import TRUE, Formula, Not, Var, conj, disj
from ..model import Action, Clause, Condition, Model, Outcome, Variable
from .instantiate import GAtom, GroundProblem, Lit
from .names import Namer, ground_name, identifier


def to_model(gp: GroundProblem) -> Model:
    """Build the ``Model`` of a ground PDDL task."""
    t = gp.tables
    namer = Namer()
    var_name: dict[GAtom, str] = {a: namer.unique(ground_name(a[0], a[1])) for a in gp.atoms}
    variables = tuple(Variable(var_name[a], 0, 1, is_bool=True, pos=t.predicates[a[0]].pos) for a in gp.atoms)

    def lit(a: GAtom, value: bool, primed: bool = False) -> Formula:
        v = Var(var_name[a], primed)
        return v if value else Not(v)

    def clause(c: tuple[Lit, ...]) -> Formula:
        return conj(*(lit(a, v) for a, v in c))

    rank = {a: i for i, a in enumerate(gp.atoms)}
    anamer = Namer()
    actions = []
    for number, g in enumerate(gp.actions, start=1):
        outcomes = []
        for add, dele in g.outcomes:
            atoms = sorted(add | dele, key=rank.__getitem__)
            formula = conj(*(lit(a, a in add, primed=True) for a in atoms))
            outcomes.append(Outcome(formula, frozenset(var_name[a] for a in atoms), g.pos))
        actions.append(Action(
            name=anamer.unique(ground_name(g.schema, g.args)), tag="SYS", number=number,
            precondition=tuple(Clause(clause(c), g.pos) for c in g.clauses),
            outcomes=tuple(outcomes), schema=g.schema, pos=g.pos))
    init = conj(*(lit(a, a in gp.init) for a in gp.atoms)) if gp.atoms else TRUE
    goal = disj(*(clause(c) for c in gp.goal))
    prob = t.problem
    return Model(domain=identifier(t.domain.name), variables=variables, actions=tuple(actions),
                 init=init, goals=(Condition(goal, prob.goal_pos),), file=prob.file,
                 init_pos=prob.init_pos)
