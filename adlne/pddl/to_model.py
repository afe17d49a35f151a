"""A ground PDDL task to the ADLnE ``Model``: the same IR that ``.adl`` files load into.

Reading (also in the ``adlne.pddl`` package docstring): each ground atom that some action writes, or that the
goal mentions, is a Boolean ``var`` named ``pred_arg1_arg2``; every other atom is a constant and
has been folded away. Every ground action is an action of the one tag ``SYS`` (numbered in the
order of the domain's schemas, then of the bindings); its precondition is the DNF computed at
grounding; each outcome of its effect is one clause that writes the atoms it may change:
``p'`` for an unconditional add, ``!p'`` for an unconditional delete, and for an atom that a
conditional effect changes ``p' <-> (A1 | ... | Ak | (p & !(D1 | ... | Dm)))`` where the ``A``
are the conditions that add it and the ``D`` those that delete it (an unconditional delete
drops the ``p & ...`` part): PDDL's delete-then-add. The environment picks the outcome, and
``FRAME(SYS, c)`` keeps every other atom some action writes (PDDL's inertia). ``COST`` is the
action cost (see ``instantiate``); ``source_name`` keeps the PDDL name ``(schema arg ...)`` for
plan files. ``Init`` is the closed world: every variable is fixed, true exactly when listed in
``:init``. The goal is one ``Goal``: reached and then held, which the idle action (0) can always do.
"""

from __future__ import annotations

from ..expr import TRUE, Const, Formula, Iff, Not, Var, conj, disj
from ..grounding.collector import paused_collection
from ..model import Action, Clause, Condition, Model, Outcome, Variable
from .instantiate import GAtom, GEffect, GroundProblem, Lit
from .names import Namer, ground_name, identifier


def to_model(gp: GroundProblem) -> Model:
    """Build the ``Model`` of a ground PDDL task."""
    with paused_collection():
        return _to_model(gp)


def _to_model(gp: GroundProblem) -> Model:
    t = gp.tables
    namer = Namer()
    var_name: dict[GAtom, str] = {a: namer.unique(ground_name(a[0], a[1])) for a in gp.atoms}
    variables = tuple(Variable(var_name[a], 0, 1, is_bool=True, pos=t.predicates[a[0]].pos,
                               source_name="(" + " ".join((a[0],) + tuple(a[1])) + ")") for a in gp.atoms)

    def lit(a: GAtom, value: bool, primed: bool = False) -> Formula:
        v = Var(var_name[a], primed)
        return v if value else Not(v)

    def clause(c: tuple[Lit, ...]) -> Formula:
        return conj(*(lit(a, v) for a, v in c))

    rank = {a: i for i, a in enumerate(gp.atoms)}

    def outcome(o: GEffect, pos) -> Outcome:
        atoms = sorted(o.atoms(), key=rank.__getitem__)
        parts = []
        for a in atoms:
            adds = [clause(ce.clause) for ce in o.conditional if a in ce.add]
            dels = [clause(ce.clause) for ce in o.conditional if a in ce.delete]
            if a in o.add:
                parts.append(lit(a, True, primed=True))
            elif a in o.delete and not adds:
                parts.append(lit(a, False, primed=True))
            elif a in o.delete:
                parts.append(Iff(lit(a, True, primed=True), disj(*adds)))
            else:
                keep = conj(lit(a, True), Not(disj(*dels))) if dels else lit(a, True)
                parts.append(Iff(lit(a, True, primed=True), disj(*adds, keep)))
        return Outcome(conj(*parts), frozenset(var_name[a] for a in atoms), pos)

    anamer = Namer()
    actions = []
    for number, g in enumerate(gp.actions, start=1):
        actions.append(Action(
            name=anamer.unique(ground_name(g.schema, g.args)), tag="SYS", number=number,
            precondition=tuple(Clause(clause(c), g.pos) for c in g.clauses),
            outcomes=tuple(outcome(o, g.pos) for o in g.outcomes), cost=Const(g.cost),
            schema=g.schema, pos=g.pos, source_name="(" + " ".join((g.schema,) + g.args) + ")"))
    init = conj(*(lit(a, a in gp.init) for a in gp.atoms)) if gp.atoms else TRUE
    goal = disj(*(clause(c) for c in gp.goal))
    prob = t.problem
    return Model(domain=identifier(t.domain.name), variables=variables, actions=tuple(actions),
                 init=init, goals=(Condition(goal, prob.goal_pos),), file=prob.file,
                 init_pos=prob.init_pos)
