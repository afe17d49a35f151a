"""``fairness="outcomes"``: environment fairness over the outcomes of non-deterministic actions.

Strong-cyclic FOND solutions (Cimatti, Pistore, Roveri & Traverso 2003, "Weak, strong, and
strong cyclic planning via symbolic model checking") assume that an action retried forever in
a state eventually shows each of its outcomes. That is a compassion (Streett) condition,
``[]<>took_a -> []<>(took_a & outcome_k)``; GR(1) assumptions are justice ``[]<>p`` only. This
module adds the justice that is sound for it:

- a record ``last_outcome`` in ``0..R`` that the environment sets with its choice: outcome ``k``
  of the non-deterministic action ``a`` also assigns ``last_outcome' = code(a, k)``, and every
  deterministic action assigns ``last_outcome' = 0``;
- a toggle ``step_toggle`` that every action flips, and the ``Guarantee``
  ``step_toggle' != step_toggle | GOAL``: the system does not idle before the goal (idling there
  never helps it; forbidding it stops the system from freezing the record at a bad outcome and
  winning because an assumption then fails);
- one ``Fairness`` per non-deterministic action ``a`` and outcome ``k``: ``[]<>!(last_outcome in
  codes(a) \\ {code(a, k)})``, i.e. ``[]<>(!took_a | outcome_k)`` over the last step.

Sound: every run in which the environment is fair to outcomes meets these justices (a run that
violates one takes ``a`` at almost every step with another outcome than ``k``), and with the
outcomes drawn at random such runs have probability 1; the record does not change the planning
dynamics, so a winning GR(1) strategy gives a strong-cyclic policy. Realizable therefore means
strong-cyclic solvable. Not complete: a justice over the current state cannot say "``a`` is
taken infinitely often", so a policy that must do something else between two tries of ``a``
(reload water before unloading it again) is not covered: the environment meets
``[]<>!took_a`` at the steps in between and never grants outcome ``k``. Unrealizable with this
option therefore means "not strong-cyclic solvable by immediate retries", not "not strong-cyclic
solvable". Every action gets the record writes, so use this option with the GR(1) backend only.
"""

from __future__ import annotations

from dataclasses import replace

from ..errors import UnsupportedError
from ..expr import Cmp, Const, Formula, Not, Var, conj, disj
from ..model import Action, Condition, Constraint, Model, Outcome, Variable
from .names import Namer

RECORD = "last_outcome"
TOGGLE = "step_toggle"


def with_outcome_fairness(model: Model) -> Model:
    """The model with the outcome record, the no-idling guarantee and one Fairness per outcome."""
    if model.env_tags or len(model.sys_tags) > 1:
        raise UnsupportedError("outcome fairness needs one SYS tag and no ENV tags")
    if len(model.goals) != 1:
        raise UnsupportedError(f"outcome fairness needs exactly one Goal, the model has {len(model.goals)}")
    nondet = [a for a in model.actions if len(a.outcomes) > 1]
    if not nondet:
        return model
    namer = Namer({v.name for v in model.variables})
    rec, tog = namer.unique(RECORD), namer.unique(TOGGLE)
    codes: dict[tuple[str, int], int] = {}
    for a in nondet:
        for k in range(len(a.outcomes)):
            codes[(a.name, k)] = len(codes) + 1
    flip = Cmp("!=", Var(tog, True), Var(tog))
    actions: list[Action] = []
    for a in model.actions:
        outs = []
        for k, o in enumerate(a.outcomes):
            code = codes.get((a.name, k), 0)
            outs.append(Outcome(conj(o.formula, Cmp("=", Var(rec, True), Const(code)), flip),
                                o.writes | {rec, tog}, o.pos))
        actions.append(replace(a, outcomes=tuple(outs)))
    fairness: list[Condition] = []
    for a in nondet:
        lo, hi = codes[(a.name, 0)], codes[(a.name, len(a.outcomes) - 1)]
        for k in range(len(a.outcomes)):
            fairness.append(Condition(_not_other_outcome(rec, lo, hi, codes[(a.name, k)]), a.pos))
    goal = model.goals[0]
    no_idle = Constraint(disj(flip, goal.formula), "Guarantee", goal.pos)
    variables = model.variables + (Variable(rec, 0, len(codes)), Variable(tog, 0, 1, is_bool=True))
    init = conj(model.init, Cmp("=", Var(rec), Const(0)), Not(Var(tog)))
    return replace(model, variables=variables, actions=tuple(actions), init=init,
                   fairness=model.fairness + tuple(fairness), guarantees=model.guarantees + (no_idle,))


def _not_other_outcome(rec: str, lo: int, hi: int, code: int) -> Formula:
    """``rec`` is not the code of another outcome of the same action (codes ``lo..hi``)."""
    return disj(Cmp("<", Var(rec), Const(lo)), Cmp(">", Var(rec), Const(hi)), Cmp("=", Var(rec), Const(code)))

